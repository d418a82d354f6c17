"""PIG reader: a fingering file of the PIG dataset becomes the touches of both hands.

One note a line, whitespace separated: ``id onset offset spelled-pitch
onset-velocity offset-velocity channel [finger]``, times in seconds; lines
starting with ``//`` (the ``//Version:`` header) and blank lines are skipped.

- Pitch: a letter A-G, up to two ``#`` or ``b``, an octave (C4 = MIDI 60).
- Hand: channel 0 is the right hand, 1 the left.
- Finger: the first finger of the column, its sign dropped (``-3`` -> 3); a
  substitution ``a_b`` (pressed with a, held by b) gives a, a truncated ``4_``
  gives 4; ``0``, a missing column or anything else gives no finger.
- Intensity: onset velocity / 127, clamped into [1/127, 1] (the range of a
  sounding MIDI note), so velocity 0 reads as the softest touch.
- A note whose offset is not after its onset (35 in the dataset) lasts
  ``MIN_DURATION_S`` (10 ms) instead, with a warning.
- Liaison comes from the timing (:mod:`pianofinger.score.timing`); the offset
  velocity is not used.

The source of a touch is ``NoteRef("pig", None, <id column>)``.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import numpy as np

from pianofinger.errors import ScoreError, located
from pianofinger.score.timing import MIN_DURATION_S, lengthen_empty, liaisons_from_timing
from pianofinger.touches import Hand, NoteRef, Piece, Touch, make_piece

log = logging.getLogger(__name__)

_STEPS = {"C": 0, "D": 2, "E": 4, "F": 5, "G": 7, "A": 9, "B": 11}
_PITCH = re.compile(r"([A-G])(#{1,2}|b{1,2})?(-?\d+)")
_FINGER = re.compile(r"-?([1-5])(?:_|$)")
_HANDS = {"0": Hand.RIGHT, "1": Hand.LEFT}

#: Softest intensity, that of MIDI velocity 1.
MIN_INTENSITY = 1 / 127


def read_pig(path: Path) -> Piece:
    """Read a PIG fingering file into a :class:`~pianofinger.touches.Piece`.

    Parameters
    ----------
    path : Path
        A PIG text file (format in the module docstring).

    Raises
    ------
    ScoreError
        If a line cannot be parsed (the message names the line) or the file
        holds no notes.
    """
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()
    except (OSError, UnicodeDecodeError) as err:
        raise ScoreError(located(path, f"not a readable PIG file ({err})")) from None
    rows = [
        _parse_line(line, path, number)
        for number, line in enumerate(lines, start=1)
        if line.strip() and not line.startswith("//")
    ]
    starts = np.array([row[1] for row in rows])
    ends, lengthened = lengthen_empty(starts, [row[2] for row in rows])
    warnings = []
    if lengthened:
        warnings.append(f"{lengthened} notes with offset <= onset were given {MIN_DURATION_S:g} s")
        log.warning("%s: %s", path, warnings[-1])
    liaisons = np.empty(len(rows))
    for hand in Hand:
        mine = np.flatnonzero([row[4] is hand for row in rows])
        liaisons[mine] = liaisons_from_timing(starts[mine], ends[mine])
    touches = [
        Touch(0, pitch, float(starts[i]), float(ends[i]), intensity, float(liaisons[i]), hand,
              source=NoteRef("pig", None, note_id), finger=finger)
        for i, (note_id, _, _, pitch, hand, intensity, finger) in enumerate(rows)
    ]
    return make_piece(touches, path, "pig", tempo_source="timed", warnings=tuple(warnings))


def _parse_line(line: str, path: Path, number: int) -> tuple:
    """Return (id, onset, offset, pitch, hand, intensity, finger) of one note line."""
    fields = line.split()
    if len(fields) not in (7, 8):
        message = f"line {number}: expected 7 or 8 columns, got {len(fields)}"
        raise ScoreError(located(path, message))
    note_id, onset, offset, spelled, velocity, _, channel = fields[:7]
    try:
        start, end, loudness = float(onset), float(offset), int(velocity)
    except ValueError:
        raise ScoreError(
            located(path, f"line {number}: expected numbers for onset, offset and velocity, "
                          f"got {onset!r} {offset!r} {velocity!r}")
        ) from None
    if channel not in _HANDS:
        raise ScoreError(located(path, f"line {number}: expected channel 0 or 1, got {channel!r}"))
    pitch = pitch_from_spelling(spelled, path, number)
    intensity = min(max(loudness / 127, MIN_INTENSITY), 1.0)
    finger = _finger_from_text(fields[7]) if len(fields) == 8 else None
    return note_id, start, end, pitch, _HANDS[channel], intensity, finger


def pitch_from_spelling(spelled: str, path: object = "<pig>", number: int | None = None) -> int:
    """Return the MIDI key of a spelled pitch such as ``C4`` (60), ``Bb3``, ``F##2``.

    Raises
    ------
    ScoreError
        If the text is not a letter, at most two sharps or flats, and an octave.
    """
    match = _PITCH.fullmatch(spelled)
    if match is None:
        where = f"line {number}: " if number is not None else ""
        raise ScoreError(located(path, f"{where}expected a pitch like C4 or Bb3, got {spelled!r}"))
    letter, accidental, octave = match.groups()
    alteration = 0 if accidental is None else len(accidental) * (1 if accidental[0] == "#" else -1)
    return 12 * (int(octave) + 1) + _STEPS[letter] + alteration


def _finger_from_text(text: str) -> int | None:
    """Return the first finger (1-5) of a PIG finger column, or None if it names none."""
    match = _FINGER.match(text)
    return int(match.group(1)) if match else None
