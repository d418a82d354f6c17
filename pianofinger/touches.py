"""Key touches, hands and pieces: the values every later stage reads."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from pianofinger.errors import ScoreError, located

LOWEST_PITCH = 21  # A0
HIGHEST_PITCH = 108  # C8

#: Liaison of a touch slurred to the next one, of a plain touch, of a staccato (Kim, Sec. 3).
LIAISON_SLUR = 1.0
LIAISON_NORMAL = 0.5
LIAISON_STACCATO = 0.0


class Hand(enum.Enum):
    """The hand a touch belongs to."""

    RIGHT = "right"
    LEFT = "left"

    @classmethod
    def parse(cls, text: str) -> Hand:
        """Return the hand named ``"right"``/``"left"`` (also ``"r"``/``"l"``)."""
        key = text.strip().lower()
        for hand in cls:
            if key in (hand.value, hand.value[0]):
                return hand
        raise ValueError(f"Expected 'right' or 'left', got {text!r}")


@dataclass(frozen=True, slots=True)
class NoteRef:
    """Where a touch came from in its source file, so writers can annotate it.

    ``part`` is the part id (MusicXML) or the track/channel (MIDI) or the file
    (PIG); ``measure`` the measure number as printed (None where the format has
    no measures); ``note`` a key unique inside the measure whose form depends on
    the reader (documented in docs/touches.md).
    """

    part: str
    measure: int | None
    note: str


@dataclass(frozen=True, slots=True)
class Touch:
    """One key touch of Kim's model (Sec. 3): a key pressed and released once.

    Attributes
    ----------
    index : int
        Position of the touch in its hand's time order (0-based).
    pitch : int
        MIDI key number, 21 (A0) to 108 (C8).
    start, end : float
        Onset and release in seconds, ``end > start``.
    intensity : float
        Loudness in (0, 1]; 1 is the strongest touch.
    liaison : float
        Smoothness into the next touch of the same voice, in [0, 1]: 1.0 slurred,
        0.5 plain, 0.0 staccato.
    hand : Hand
        The hand that plays it.
    group : int
        Onset group: index of the set of touches of this hand struck together.
    source : NoteRef or None
        The note in the source score.
    finger : int or None
        Finger printed in the score (1 thumb ... 5 little), if any.
    """

    index: int
    pitch: int
    start: float
    end: float
    intensity: float
    liaison: float
    hand: Hand
    group: int = 0
    source: NoteRef | None = None
    finger: int | None = None

    @property
    def duration(self) -> float:
        """Length of the touch in seconds."""
        return self.end - self.start

    @property
    def measure(self) -> int | None:
        """Measure number in the source score, if known."""
        return self.source.measure if self.source is not None else None


@dataclass(frozen=True)
class Piece:
    """The touches of both hands of a score, each hand in time order.

    ``tempo_source`` says where the seconds came from: ``"score"`` (tempo marks
    or MIDI tempo events), ``"override"`` (``--tempo``), ``"default"`` (none in
    the file, the documented default was used) or ``"timed"`` (the file carries
    seconds, as PIG does).
    """

    right: tuple[Touch, ...]
    left: tuple[Touch, ...]
    path: Path | None = None
    format: str = ""
    title: str = ""
    tempo_source: str = "score"
    warnings: tuple[str, ...] = field(default=())

    def touches(self, hand: Hand) -> tuple[Touch, ...]:
        """Return the touches of one hand."""
        return self.right if hand is Hand.RIGHT else self.left

    @property
    def note_count(self) -> int:
        """Number of touches of both hands."""
        return len(self.right) + len(self.left)


def check_touch_values(touch: Touch, path: object) -> None:
    """Raise :class:`ScoreError` naming file and measure if a touch is out of range."""
    where = touch.measure
    if not LOWEST_PITCH <= touch.pitch <= HIGHEST_PITCH:
        raise ScoreError(
            located(path, f"expected a pitch in A0-C8 (MIDI 21-108), got MIDI {touch.pitch}", where)
        )
    if not (math.isfinite(touch.start) and math.isfinite(touch.end)) or touch.end <= touch.start:
        raise ScoreError(
            located(path, f"expected end > start, got {touch.start:.6g} s to {touch.end:.6g} s", where)
        )
    if not 0.0 < touch.intensity <= 1.0:
        raise ScoreError(located(path, f"expected intensity in (0, 1], got {touch.intensity}", where))
    if not 0.0 <= touch.liaison <= 1.0:
        raise ScoreError(located(path, f"expected liaison in [0, 1], got {touch.liaison}", where))
    if touch.finger is not None and touch.finger not in (1, 2, 3, 4, 5):
        raise ScoreError(located(path, f"expected a finger 1-5, got {touch.finger}", where))


def check_touches(touches, path: object = "<touches>") -> tuple[Touch, ...]:
    """Validate touches of one hand and return them sorted, indexed and grouped.

    Touches are ordered by (start, pitch); ``index`` is rewritten to that order
    and ``group`` to the onset group (see :mod:`pianofinger.timeline`).

    Raises
    ------
    ScoreError
        If a pitch, time, intensity, liaison or finger is out of range.
    """
    from pianofinger.timeline import group_onsets

    ordered = sorted(touches, key=lambda t: (t.start, t.pitch, t.end))
    for touch in ordered:
        check_touch_values(touch, path)
    groups = group_onsets([t.start for t in ordered])
    result = []
    for group_index, members in enumerate(groups):
        for i in members:
            result.append(replace(ordered[i], index=i, group=group_index))
    result.sort(key=lambda t: t.index)
    return tuple(result)


def make_piece(touches, path: Path | None, format: str, **metadata) -> Piece:
    """Split touches by hand, validate them and build a :class:`Piece`.

    Raises
    ------
    ScoreError
        If there are no touches at all, or one is out of range.
    """
    touches = list(touches)
    if not touches:
        raise ScoreError(located(path, "the score has no notes to play"))
    right = check_touches([t for t in touches if t.hand is Hand.RIGHT], path)
    left = check_touches([t for t in touches if t.hand is Hand.LEFT], path)
    return Piece(right=right, left=left, path=path, format=format, **metadata)


_NAMES = ("C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B")


def pitch_name(pitch: int) -> str:
    """Return the scientific name of a MIDI key number (60 -> ``"C4"``, sharps for black keys)."""
    return f"{_NAMES[pitch % 12]}{pitch // 12 - 1}"


def touches_as_dicts(touches) -> list[dict]:
    """Return touches as JSON-ready dicts (the ``touches --json`` schema, docs/cli.md)."""
    return [
        {
            "index": t.index,
            "group": t.group,
            "pitch": t.pitch,
            "name": pitch_name(t.pitch),
            "start": round(t.start, 6),
            "end": round(t.end, 6),
            "intensity": round(t.intensity, 4),
            "liaison": t.liaison,
            "measure": t.measure,
            "finger": t.finger,
            "part": t.source.part if t.source else None,
            "note": t.source.note if t.source else None,
        }
        for t in touches
    ]
