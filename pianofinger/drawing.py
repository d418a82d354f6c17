"""What the height plot and the animation draw: a passage, its fingering and the hands' Motions.

``pianofinger plot`` and ``pianofinger animate`` share all of this; only the
picture differs (:mod:`pianofinger.plotting`, :mod:`pianofinger.animation`).
No matplotlib here, so that the CLI can check its arguments before loading it.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

from pianofinger.errors import FingeringError, NoFingeringError, ScoreError, located
from pianofinger.touches import Hand, Piece, check_touches

log = logging.getLogger(__name__)

#: Output suffixes of the height plot (matplotlib's savefig formats).
PLOT_SUFFIXES = (".png", ".svg", ".pdf")
#: Output suffixes of the animation: MP4 (ffmpeg), GIF (Pillow), a self-contained HTML player.
ANIMATION_SUFFIXES = (".mp4", ".gif", ".html", ".htm")

#: Where each hand's fingering came from.
GIVEN, PRINTED, SEARCHED = "given", "printed", "searched"

_RANGE = re.compile(r"^\s*(\d+)\s*(?:[-\u2013:]\s*(\d+)\s*)?$")


@dataclass(frozen=True, eq=False)
class Drawing:
    """A passage ready to be drawn.

    Attributes
    ----------
    piece : Piece
        The touches drawn (restricted to the measures asked for), re-indexed.
    motions : dict of Hand to Motion
        The simulated hand for each hand drawn, right first.
    fingers : dict of Hand to tuple of int
        The finger of every touch drawn, in touch order.
    sources : dict of Hand to str
        ``"given"``, ``"printed"`` or ``"searched"``.
    measures : tuple of (int, float)
        Measure number and its start (s), for the measures drawn.
    title : str
    """

    piece: Piece
    motions: dict
    fingers: dict
    sources: dict
    measures: tuple
    title: str

    @property
    def span(self) -> tuple[float, float]:
        """First and last time (s) of the Motions."""
        return (min(m.times[0] for m in self.motions.values()), max(m.times[-1] for m in self.motions.values()))


def parse_measures(text: str) -> tuple[int, int]:
    """Parse ``"3"`` or ``"1-4"`` into the first and last measure, both included.

    Raises
    ------
    ValueError
        If the text is not a measure number or a range ``A-B`` with ``A <= B`` (a pickup
        measure may be numbered 0).
    """
    match = _RANGE.match(str(text))
    if not match:
        raise ValueError(f"expected a measure or a range such as 1-4, got {text!r}")
    first = int(match.group(1))
    last = int(match.group(2)) if match.group(2) is not None else first
    if last < first:
        raise ValueError(f"expected the first measure before the last, got {text!r}")
    return first, last


def measure_starts(piece: Piece, hands=(Hand.RIGHT, Hand.LEFT)) -> list[tuple[int, float]]:
    """Measure numbers and their start times (s): the first touch start of each measure.

    Touches of the given hands only; measures with no touch (rests) and touches
    with no measure (MIDI, PIG) are absent.  In time order.
    """
    first: dict[int, float] = {}
    for hand in hands:
        for touch in piece.touches(hand):
            if touch.measure is not None and (touch.measure not in first or touch.start < first[touch.measure]):
                first[touch.measure] = touch.start
    return sorted(first.items(), key=lambda item: (item[1], item[0]))


def restrict_to_measures(piece: Piece, first: int, last: int) -> Piece:
    """The piece with only the touches of measures ``first`` to ``last`` (printed numbers), re-indexed.

    Raises
    ------
    ScoreError
        If the score has no measure numbers (MIDI, PIG) or no note lies in those measures.
    """
    every = piece.right + piece.left
    if every and all(t.measure is None for t in every):
        raise ScoreError(located(piece.path, f"--measures {first}-{last}: the score has no measures "
                                             f"({piece.format or 'this format'}); use a MusicXML score"))
    kept = {hand: [t for t in piece.touches(hand) if t.measure is not None and first <= t.measure <= last]
            for hand in Hand}
    if not kept[Hand.RIGHT] and not kept[Hand.LEFT]:
        numbers = sorted({t.measure for t in every if t.measure is not None})
        have = f"{numbers[0]}-{numbers[-1]}" if numbers else "none"
        raise ScoreError(located(piece.path, f"no notes in measures {first}-{last} (the score has measures {have})"))
    return replace(piece, right=check_touches(kept[Hand.RIGHT], piece.path),
                   left=check_touches(kept[Hand.LEFT], piece.path))


def choose_fingers(piece: Piece, hands, fingering: str | None = None, *, whole: Piece | None = None, model=None,
                   params=None, progress=None) -> tuple[dict, dict]:
    """A finger for every touch of ``hands``: given, printed in the score, or searched.

    In that order: ``fingering`` (text, one hand only); else the score's own
    fingers for a hand whose every note carries one; else a search
    (:func:`pianofinger.search.find_fingering`, which keeps any printed finger).

    Parameters
    ----------
    piece : Piece
        The touches to finger (perhaps restricted to some measures).
    hands : tuple of Hand
    fingering : str, optional
        One group per onset, as ``evaluate --fingering``: for ``piece`` or, when
        ``piece`` is a restriction of ``whole``, for the whole hand.
    whole : Piece, optional
        The unrestricted piece ``piece`` was cut from.
    progress : callable, optional
        The search's ``progress(hand, done, total)``.

    Returns
    -------
    fingers, sources : dict, dict
        Per hand: a finger or None (a note the search left unfingered) per touch,
        and ``"given"``, ``"printed"`` or ``"searched"``.

    Raises
    ------
    FingeringError
        If ``fingering`` is unreadable or does not fit the touches.
    """
    from pianofinger.evaluator import fingers_from_groups
    from pianofinger.fingering import parse_fingering

    hands = tuple(hands)
    fingers: dict = {}
    sources: dict = {}
    if fingering is not None:
        if len(hands) != 1:
            raise ValueError("a fingering given as text is for one hand only")
        hand = hands[0]
        groups = parse_fingering(fingering)
        fingers[hand] = _given_fingers(piece.touches(hand), whole.touches(hand) if whole else None, groups,
                                       fingers_from_groups)
        sources[hand] = GIVEN
        return fingers, sources
    to_search = []
    for hand in hands:
        touches = piece.touches(hand)
        if all(t.finger is not None for t in touches):
            fingers[hand] = tuple(t.finger for t in touches)
            sources[hand] = PRINTED
        else:
            to_search.append(hand)
    if to_search:
        from pianofinger.search import find_fingering

        found = find_fingering(piece, hands=tuple(to_search), model=model, params=params, progress=progress)
        for hand in to_search:
            fingers[hand] = tuple(found.right.fingers if hand is Hand.RIGHT else found.left.fingers)
            sources[hand] = SEARCHED
    return fingers, sources


def _given_fingers(touches, whole, groups, fingers_from_groups) -> tuple[int, ...]:
    """Fingers of ``touches`` from groups for them or, failing that, for the whole hand."""
    try:
        return fingers_from_groups(touches, groups)
    except ValueError as err:
        first_error = err
    if whole is not None and len(whole) != len(touches):
        try:
            every = fingers_from_groups(whole, groups)
        except ValueError:
            pass
        else:
            keys = [(t.start, t.pitch, t.end) for t in touches]
            by_key = {(t.start, t.pitch, t.end): f for t, f in zip(whole, every, strict=True)}
            return tuple(by_key[k] for k in keys)
        raise FingeringError(f"{first_error} (the measures drawn; the whole hand has "
                             f"{len({t.group for t in whole})} onsets)") from None
    raise FingeringError(str(first_error)) from None


def build_motions(piece: Piece, fingers: dict, *, model=None, params=None, fps: float = 60.0,
                  strict: tuple = ()) -> tuple[dict, dict]:
    """Simulate each hand of ``fingers`` playing its touches of ``piece``.

    Touches whose finger is None (left unfingered by the search) are not
    played, with a warning.  Nor are, in a hand not in ``strict``, the onset
    groups the hand cannot play in turn with their fingers (a chord the search
    fingered for a large hand, say), also with a warning.

    Returns
    -------
    motions, fingers : dict, dict
        Per hand the Motion (right first) and the fingers of the touches played.

    Raises
    ------
    NoFingeringError
        If a hand in ``strict`` cannot play its fingering (the message says why).
    """
    from pianofinger.evaluator import evaluate_fingering
    from pianofinger.timeline import group_members

    motions, played = {}, {}
    for hand in (Hand.RIGHT, Hand.LEFT):
        if hand not in fingers:
            continue
        touches = piece.touches(hand)
        chosen = fingers[hand]
        if any(f is None for f in chosen):
            missing = sum(f is None for f in chosen)
            log.warning(f"{piece.path}, {hand.value} hand: {missing} unfingered notes are not drawn")
            touches, chosen = _kept(touches, chosen, lambda t, f: f is not None, piece.path)
        if not touches:
            continue
        result = evaluate_fingering(touches, chosen, hand, model, params, motion_fps=fps)
        left_out = 0
        while not result.feasible and hand not in strict and touches:
            # leave out the group the hand cannot play after the ones before it, and try again
            dropped = {t.index for t in group_members(touches)[result.failed_group]}
            left_out += len(dropped)
            touches, chosen = _kept(touches, chosen, lambda t, f: t.index not in dropped, piece.path)
            if touches:
                result = evaluate_fingering(touches, chosen, hand, model, params, motion_fps=fps)
        if left_out:
            log.warning(f"{piece.path}, {hand.value} hand: {left_out} notes the hand cannot play with their "
                        f"fingers are not drawn")
        if not touches:
            continue
        if not result.feasible:
            raise NoFingeringError(located(piece.path, f"the {hand.value} hand cannot play this fingering: "
                                                       f"{result.reason}"))
        motions[hand] = result.motion
        played[hand] = tuple(chosen)
    return motions, played


def _kept(touches, chosen, keep, path) -> tuple:
    """``(touches, fingers)`` of the touches and their ``chosen`` fingers for which
    ``keep(touch, finger)`` holds, the touches checked (indexed) again."""
    kept = [(t, f) for t, f in zip(touches, chosen, strict=True) if keep(t, f)]
    return check_touches([t for t, _ in kept], path), tuple(f for _, f in kept)


def prepare(piece: Piece, hands=(Hand.RIGHT, Hand.LEFT), *, measures: tuple[int, int] | None = None,
            fingering: str | None = None, model=None, params=None, fps: float = 60.0, progress=None) -> Drawing:
    """Everything a plot or an animation of ``piece`` needs.

    Parameters
    ----------
    piece : Piece
    hands : tuple of Hand
        The hands to draw; a hand with no notes (in those measures) is left out.
    measures : (int, int), optional
        First and last measure to draw, both included.
    fingering : str, optional
        A fingering as text, for a single hand (see :func:`choose_fingers`).
    fps : float
        Frame rate of the Motions.
    progress : callable, optional
        The search's ``progress(hand, done, total)``.

    Raises
    ------
    ScoreError
        If no hand asked for has notes (in those measures).
    FingeringError, NoFingeringError
        If the fingering does not fit or cannot be played.
    """
    whole = piece
    if measures is not None:
        piece = restrict_to_measures(piece, *measures)
    drawn = tuple(h for h in (Hand.RIGHT, Hand.LEFT) if h in tuple(hands) and piece.touches(h))
    if not drawn:
        where = f" in measures {measures[0]}-{measures[1]}" if measures else ""
        names = " and ".join(h.value for h in hands)
        raise ScoreError(located(piece.path, f"the {names} hand{'s have' if len(hands) > 1 else ' has'} "
                                             f"no notes{where}"))
    if fingering is not None and len(drawn) != 1:
        raise ValueError("a fingering given as text is for one hand only")
    fingers, sources = choose_fingers(piece, drawn, fingering, whole=whole if measures else None, model=model,
                                      params=params, progress=progress)
    motions, played = build_motions(piece, fingers, model=model, params=params, fps=fps,
                                    strict=tuple(h for h in drawn if sources[h] == GIVEN))
    if not motions:
        raise NoFingeringError(located(piece.path, "no note could be fingered"))
    title = piece.title or (piece.path.name if piece.path else "")
    if measures is not None:
        title += f", measure {measures[0]}" if measures[0] == measures[1] else f", measures {measures[0]}-{measures[1]}"
    return Drawing(piece=piece, motions=motions, fingers=played, sources={h: sources[h] for h in motions},
                   measures=tuple(measure_starts(piece, tuple(motions))), title=title)


def measure_at(measures, t: float) -> int | None:
    """The measure being played at ``t`` (s): the last one started by then, else the first."""
    current = None
    for number, start in measures:
        if start <= t + 1e-9:
            current = number
        elif current is None:
            return number
        else:
            break
    return current


@contextlib.contextmanager
def atomic_output(path):
    """Yield a temporary path beside ``path`` (same suffix) to write to; on success it replaces ``path``.

    A reader never sees a half-written file and a failure leaves nothing behind.
    The file gets the usual permissions (0666 less the umask), not mkstemp's 0600.
    """
    path = Path(path)
    handle, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
