"""The JSON report of a fingering: every note with its finger and cost, totals, search statistics.

The schema is documented field by field, with units, in docs/report.md.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

from pianofinger.fingering import Fingering, HandFingering
from pianofinger.touches import pitch_name
from pianofinger.writers import write_atomic


def report_document(fingering: Fingering, seconds: float | None = None, hand_size: str | float | None = None) -> dict:
    """Return the report of a fingering as JSON-ready data (docs/report.md).

    Parameters
    ----------
    fingering : Fingering
        The fingering of both hands.
    seconds : float, optional
        Wall-clock time of the whole run (reading, search, writing), in seconds.
    hand_size : str or float, optional
        The hand the search used: a preset ("S", "M", "L") or a thumb-little span in cm.

    Returns
    -------
    dict
        Keys ``file``, ``format``, ``title``, ``hand_size`` (if given), ``seconds``
        (if given), ``notes``, ``totals``, ``search``, ``warnings``, ``alternatives``.
        Non-finite costs are written as null.
    """
    piece = fingering.piece
    hands = {"right": fingering.right, "left": fingering.left}
    document: dict = {
        "file": str(piece.path) if piece.path is not None else None,
        "format": piece.format,
        "title": piece.title,
    }
    if hand_size is not None:
        document["hand_size"] = hand_size
    if seconds is not None:
        document["seconds"] = round(seconds, 3)
    document["notes"] = [note for name, hand in hands.items() for note in _notes(name, hand)]
    totals = {name: _totals(hand) for name, hand in hands.items()}
    document["totals"] = {
        "notes": sum(t["notes"] for t in totals.values()),
        "fingered": sum(t["fingered"] for t in totals.values()),
        "cost": _number(fingering.right.cost + fingering.left.cost),
        **totals,
    }
    document["search"] = {name: _stats(hand) for name, hand in hands.items()}
    searched = [f"{name} hand, {warning}" for name, hand in hands.items() for warning in hand.warnings]
    document["warnings"] = [*piece.warnings, *searched]
    document["alternatives"] = {
        name: [{"fingers": list(fingers), "cost": _number(cost)} for fingers, cost in hand.alternatives]
        for name, hand in hands.items()
    }
    return document


def write_report(fingering: Fingering, output: Path, seconds: float | None = None,
                 hand_size: str | float | None = None) -> None:
    """Write :func:`report_document` to ``output`` as indented JSON, atomically."""
    text = json.dumps(report_document(fingering, seconds, hand_size), indent=2, ensure_ascii=False, allow_nan=False)
    write_atomic(Path(output), text + "\n")


def _notes(name: str, hand: HandFingering) -> list[dict]:
    return [
        {
            "hand": name,
            "index": touch.index,
            "part": touch.source.part if touch.source else None,
            "measure": touch.source.measure if touch.source else None,
            "note": touch.source.note if touch.source else None,
            "pitch": touch.pitch,
            "name": pitch_name(touch.pitch),
            "start": round(touch.start, 6),
            "end": round(touch.end, 6),
            "finger": finger,
            "cost": _number(cost),
        }
        for touch, finger, cost in zip(hand.touches, hand.fingers, hand.costs, strict=True)
    ]


def _totals(hand: HandFingering) -> dict:
    return {
        "notes": len(hand.touches),
        "fingered": sum(finger is not None for finger in hand.fingers),
        "cost": _number(hand.cost),
    }


def _stats(hand: HandFingering) -> dict:
    stats = dataclasses.asdict(hand.stats)
    stats["seconds"] = round(stats["seconds"], 3)
    stats["cache_hit_rate"] = round(hand.stats.cache_hit_rate, 4)
    return stats


def _number(value: float) -> float | None:
    """A cost for JSON: rounded to 6 decimals, None if it is not finite."""
    return round(float(value), 6) if math.isfinite(value) else None
