"""Accuracy against human fingerings: finger the PIG test pieces and score them (docs/accuracy.md).

The PIG test set is pieces 001-030, each fingered by 4-6 annotators in
``FingeringFiles/NNN-A_fingering.txt``.  The benchmark fingers every piece once, from the
notes of its annotator file ``NNN-1`` alone (the annotated fingers are ignored), writes
the estimate as PIG text ``OUTDIR/NNN-1_fingering.txt``, and scores it with
:mod:`pianofinger.metrics` against all annotators of the piece.

Estimates already in the output folder are kept, so an interrupted run resumes where it
stopped.  ``OUTDIR/settings.json`` records the hand size and model parameters the
estimates were made with; a run with other settings refuses the folder rather than mix
estimates of two models.
"""

from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pianofinger.errors import ScoreError, located
from pianofinger.metrics import HANDS, METRICS, PieceScore, confusion, mean_rates, read_fingers, score_files

#: The PIG test set (the paper's pieces 001-030); pieces 031-150 are for training.
TEST_PIECES = tuple(range(1, 31))
#: Largest piece number of the PIG dataset.
LAST_PIECE = 150
#: Where a run records the settings its estimates were made with.
SETTINGS_FILE = "settings.json"

_RANGE = re.compile(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?")


def parse_pieces(text: str) -> list[int]:
    """``"1-30"``, ``"3"``, ``"1-5,12,20-22"`` -> sorted piece numbers (1-150).

    Raises
    ------
    ValueError
        If the text is not ranges of piece numbers 1-150 separated by commas.
    """
    pieces: set[int] = set()
    for part in text.split(","):
        match = _RANGE.fullmatch(part)
        if match is None:
            raise ValueError(f"expected piece numbers like 1-30 or 1,4,7-9, got {text!r}")
        first = int(match.group(1))
        last = int(match.group(2)) if match.group(2) is not None else first
        if not 1 <= first <= last <= LAST_PIECE:
            raise ValueError(f"expected pieces from 1 to {LAST_PIECE}, first <= last, got {part.strip()!r}")
        pieces.update(range(first, last + 1))
    return sorted(pieces)


def fingering_folder(pig_dir) -> Path:
    """The folder of the annotator files: ``PIG_DIR/FingeringFiles``, or ``PIG_DIR`` itself
    when it holds ``NNN-A_fingering.txt`` files.

    Raises
    ------
    ScoreError
        If neither holds PIG fingering files.
    """
    pig_dir = Path(pig_dir)
    for folder in (pig_dir / "FingeringFiles", pig_dir):
        if folder.is_dir() and any(folder.glob("[0-9][0-9][0-9]-*_fingering.txt")):
            return folder
    raise ScoreError(located(pig_dir, "not the PIG dataset: no FingeringFiles/NNN-A_fingering.txt files"))


def annotator_files(folder: Path, piece: int) -> list[Path]:
    """The annotator files ``NNN-A_fingering.txt`` of a piece, by annotator number.

    Raises
    ------
    ScoreError
        If the piece has none.
    """
    found = []
    for path in folder.glob(f"{piece:03d}-*_fingering.txt"):
        annotator = path.name[4:-len("_fingering.txt")]
        if annotator.isdigit():
            found.append((int(annotator), path))
    if not found:
        raise ScoreError(located(folder, f"no annotator files {piece:03d}-A_fingering.txt for piece {piece:03d}"))
    return [path for _, path in sorted(found)]


def estimate_file(folder: Path, piece: int) -> Path:
    """The estimate of a piece in a folder of estimates: the one ``.txt`` file whose name starts
    with the piece number and a character that is not a digit (``001-1_fingering.txt``,
    ``001.txt``, ``001_pianoplayer.txt``).

    Raises
    ------
    ScoreError
        If there is none, or more than one.
    """
    prefix = f"{piece:03d}"
    found = sorted(p for p in folder.glob(f"{prefix}*.txt")
                   if p.is_file() and not p.name[len(prefix):len(prefix) + 1].isdigit())
    if not found:
        raise ScoreError(located(folder, f"no estimate for piece {prefix} (expected a file {prefix}-1_fingering.txt)"))
    if len(found) > 1:
        names = ", ".join(p.name for p in found)
        raise ScoreError(located(folder, f"more than one estimate for piece {prefix}: {names}"))
    return found[0]


@dataclass(frozen=True)
class Estimated:
    """A piece fingered in this run: its estimate file, or why the search failed."""

    piece: int
    output: Path
    ok: bool
    message: str = ""
    notes: int = 0
    seconds: float = 0.0


def plan_estimates(pig_dir, pieces, out_dir) -> tuple[list[tuple[int, Path, Path]], list[int]]:
    """What a run has to do: ``(piece, source, output)`` of every piece without an estimate
    yet, and the pieces whose estimate is already in ``out_dir``."""
    folder = fingering_folder(pig_dir)
    out_dir = Path(out_dir)
    todo, done = [], []
    for piece in pieces:
        source = annotator_files(folder, piece)[0]  # NNN-1, the first annotator's file
        output = out_dir / source.name
        (done.append(piece) if output.is_file() else todo.append((piece, source, output)))
    return todo, done


def settings_record(hand_size, params) -> dict:
    """The settings an estimate depends on, as JSON-ready data (see :data:`SETTINGS_FILE`)."""
    from pianofinger.evaluator.params import DEFAULT_PARAMS

    chosen = dataclasses.asdict(params if params is not None else DEFAULT_PARAMS)
    return json.loads(json.dumps({"hand_size": hand_size, "params": chosen}))


def check_settings(out_dir, record: dict, has_estimates: bool) -> None:
    """Refuse an output folder whose estimates were made with other settings; otherwise
    record ``record`` there.

    Raises
    ------
    ScoreError
        If ``out_dir/settings.json`` records other settings, is unreadable, or is missing
        while the folder already holds estimates.
    """
    path = Path(out_dir) / SETTINGS_FILE
    if path.is_file():
        try:
            saved = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
            raise ScoreError(located(path, f"not a readable settings file ({err})")) from None
        if saved != record:
            changed = sorted(key for key in ("hand_size", "params") if saved.get(key) != record[key])
            raise ScoreError(located(Path(out_dir), "holds estimates made with another "
                                     f"{' and '.join(c.replace('_', ' ') for c in changed) or 'settings'}; "
                                     "choose another -o or empty the folder"))
        return
    if has_estimates:
        raise ScoreError(located(Path(out_dir), f"holds estimates but no {SETTINGS_FILE}, so their settings are "
                                                "unknown; choose another -o or empty the folder"))
    from pianofinger.writers import write_atomic

    write_atomic(path, json.dumps(record, indent=1, sort_keys=True) + "\n")


def run_estimates(todo, *, jobs: int | None = None, hand_size="M", params=None) -> Iterator[Estimated]:
    """Finger every ``(piece, source, output)`` of ``todo`` from its notes alone, in worker
    processes, yielding the pieces as they finish (in any order)."""
    from pianofinger.batch import run_batch

    pieces = {output: piece for piece, _, output in todo}
    # the estimates are fingers only: the search's own costs need not be worked out again
    options = {"format": "pig", "hand_size": hand_size, "params": params, "respect_printed": False,
               "exact_costs": False}
    for item in run_batch([(source, output) for _, source, output in todo], jobs=jobs, options=options):
        yield Estimated(pieces[item.output], item.output, item.ok, item.message, item.notes, item.seconds)


def score_estimates(pig_dir, estimates_dir, pieces) -> list[tuple[PieceScore, Path]]:
    """Score the estimate of every piece in ``estimates_dir`` against all its annotators.

    Raises
    ------
    ScoreError
        If an estimate or the annotator files are missing, unreadable, or not of the
        same notes.
    """
    folder = fingering_folder(pig_dir)
    estimates_dir = Path(estimates_dir)
    if not estimates_dir.is_dir():
        raise ScoreError(located(estimates_dir, "not a folder"))
    scored = []
    for piece in pieces:
        estimate = estimate_file(estimates_dir, piece)
        scored.append((score_files(estimate, annotator_files(folder, piece), f"{piece:03d}"), estimate))
    return scored


def confusion_counts(pig_dir, estimates_dir, pieces) -> dict[str, list[list[int]]]:
    """Finger confusion summed over ``pieces``: ``{"right", "left"} -> 6 x 6`` counts, rows the
    estimated finger (0: none or the other hand), columns the annotators' (0 unused), one
    count per note and annotator (:func:`pianofinger.metrics.confusion`)."""
    folder = fingering_folder(pig_dir)
    total = {hand: np.zeros((6, 6), dtype=int) for hand in HANDS}
    for piece in pieces:
        estimate = read_fingers(estimate_file(Path(estimates_dir), piece))
        counts = confusion(estimate, [read_fingers(p) for p in annotator_files(folder, piece)])
        for hand in HANDS:
            total[hand] += counts[hand]
    return {hand: total[hand].tolist() for hand in HANDS}


def results_document(scored, failed=(), seconds=None) -> dict:
    """The ``--json`` document of a benchmark (docs/cli.md): per piece, the mean, the failures.

    Parameters
    ----------
    scored : list of (PieceScore, Path)
    failed : iterable of Estimated
        Pieces the search could not finger.
    seconds : dict, optional
        Piece number -> seconds its search took in this run.
    """
    seconds = seconds or {}
    scores = [score for score, _ in scored]
    means = mean_rates(scores)
    pieces = []
    for score, path in scored:
        pieces.append({
            "piece": score.name,
            "estimate": str(path),
            "annotators": score.annotators,
            "notes": score.notes,
            "rates": score.rates,
            "hands": {h: {"notes": score.hand_notes[h], "rates": score.hand_rates[h]} for h in HANDS},
            "seconds": seconds.get(int(score.name)),
        })
    mean_hands = {h: {"notes": sum(s.hand_notes[h] for s in scores), "rates": means["hand_rates"][h]} for h in HANDS}
    return {
        "metrics": list(METRICS),
        "pieces": pieces,
        "mean": {"pieces": len(scores), "notes": sum(s.notes for s in scores), "rates": means["rates"],
                 "hands": mean_hands},
        "failed": [{"piece": f"{item.piece:03d}", "message": item.message} for item in failed],
    }
