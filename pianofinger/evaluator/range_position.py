"""Where a note lies among the notes around it: the classes of the counted range prices.

A pianist places the hand over the notes to come and those just played: the
lowest note of a figure tends to get the thumb (right hand), the highest the
little finger, and a note in the middle of a narrow figure a middle finger.
The kinematic model finds much of this by itself, but over a few notes, and
among hand positions that are about equally comfortable it cannot tell which
one a pianist takes.  So each note may also pay a price for its finger, by
class: where its pitch lies within the range of the notes of the onset groups
around it (:data:`RANGE_WINDOW` each way), counted in fifths of that range from
the thumb's side (up in the right hand, down in the left), how wide the range
is, and the hand.  The prices are counted from fingered scores
(:mod:`pianofinger.learning.counted`) and are 0 in Kim's model.
"""

from __future__ import annotations

from collections.abc import Sequence

from pianofinger.evaluator.succession import HANDS

#: Onset groups on each side of a note whose pitches make its range.
RANGE_WINDOW = 4
#: Parts of the range a note's place is counted in, from the thumb's side.
RANGE_PARTS = 5
#: Widths of the range (semitones), as (name, widest): up to a major third, a fifth, an octave, wider.
RANGE_WIDTHS = (("0-4", 4), ("5-7", 7), ("8-12", 12), ("13+", 200))
#: Contexts of a note (part, width, hand): each finger's classes span this many.
RANGE_CONTEXTS = RANGE_PARTS * len(RANGE_WIDTHS) * len(HANDS)
#: Every range class, named "<finger> at <part>/5 of <width> <hand>", e.g. "1 at 1/5 of 8-12 right":
#: the thumb on a note in the lowest fifth of a range of 8-12 semitones, in the right hand.
RANGE_CLASSES = tuple(
    f"{finger} at {part}/{RANGE_PARTS} of {width} {hand}"
    for finger in range(1, 6) for part in range(1, RANGE_PARTS + 1) for width, _ in RANGE_WIDTHS for hand in HANDS
)


def range_contexts(pitches: Sequence[Sequence[int]], mirrored: bool) -> list[tuple[int, ...]]:
    """The context of every note: for each onset group (its MIDI ``pitches``), one number per
    note, in the group's order, that :func:`range_class` combines with a finger.  ``mirrored``
    for the left hand, whose thumb plays the high side."""
    contexts = []
    for k, group in enumerate(pitches):
        around = [p for nearby in pitches[max(0, k - RANGE_WINDOW):k + RANGE_WINDOW + 1] for p in nearby]
        low, high = min(around), max(around)
        width = next(i for i, (_, widest) in enumerate(RANGE_WIDTHS) if high - low <= widest)
        row = []
        for pitch in group:
            from_thumb = (high - pitch) if mirrored else (pitch - low)  # semitones from the thumb's end
            part = RANGE_PARTS // 2 if high == low else min(from_thumb * RANGE_PARTS // (high - low), RANGE_PARTS - 1)
            row.append((part * len(RANGE_WIDTHS) + width) * len(HANDS) + int(mirrored))
        contexts.append(tuple(row))
    return contexts


def range_class(finger: int, context: int) -> int:
    """Index in :data:`RANGE_CLASSES` of ``finger`` (1-5) on a note of the given context."""
    return (finger - 1) * RANGE_CONTEXTS + context
