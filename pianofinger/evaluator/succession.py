"""Finger successions between consecutive single notes: the classes the learned succession prices are
kept for.

Kim's cost is the discomfort of the hand alone.  What it leaves out is what a
pianist has learned to prefer among equally comfortable hands: the habits of a
school, the coupling of the ring finger to its neighbours that the hand model
does not simulate.  So a fingering may also pay a price for each succession of
one finger to the next between two consecutive single notes, by class: the
ordered finger pair and the interval moved, bucketed.  The prices are learned
(``pianofinger fit``, docs/learning.md) and are 0 in Kim's model.

The interval is counted in semitones away from the thumb's side of the hand:
up for the right hand, down for the left (the left hand plays on the mirrored
keyboard), so both hands share the classes.
"""

from __future__ import annotations

#: Buckets of the interval (semitones, positive away from the thumb): (name, lowest, highest).
INTERVAL_BUCKETS = (
    ("-5+", -200, -5),
    ("-4..-3", -4, -3),
    ("-2..-1", -2, -1),
    ("0", 0, 0),
    ("+1..+2", 1, 2),
    ("+3..+4", 3, 4),
    ("+5+", 5, 200),
)
#: Every succession class, named "<finger><finger> <interval bucket>", e.g. "24 +3..+4".
SUCCESSION_CLASSES = tuple(
    f"{a}{b} {name}" for a in range(1, 6) for b in range(1, 6) for name, _, _ in INTERVAL_BUCKETS
)
_INDEX = {name: i for i, name in enumerate(SUCCESSION_CLASSES)}


def interval_bucket(semitones: int) -> int:
    """Index in :data:`INTERVAL_BUCKETS` of an interval (semitones away from the thumb)."""
    for i, (_, low, high) in enumerate(INTERVAL_BUCKETS):
        if low <= semitones <= high:
            return i
    return 0 if semitones < 0 else len(INTERVAL_BUCKETS) - 1


def succession_class(finger_from: int, pitch_from: int, finger_to: int, pitch_to: int, mirrored: bool) -> int:
    """Index in :data:`SUCCESSION_CLASSES` of one finger (1-5) on MIDI pitch ``pitch_from``
    followed by another on ``pitch_to``; ``mirrored`` for the left hand."""
    semitones = (pitch_from - pitch_to) if mirrored else (pitch_to - pitch_from)
    return ((finger_from - 1) * 5 + (finger_to - 1)) * len(INTERVAL_BUCKETS) + interval_bucket(semitones)


def class_index(name: str) -> int:
    """Index of a succession class given by name; KeyError if there is none."""
    return _INDEX[name]
