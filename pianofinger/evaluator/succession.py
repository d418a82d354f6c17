"""Finger successions between consecutive single notes, and neighbouring fingers in a chord: the
classes the learned succession and chord prices are kept for.

Kim's cost is the discomfort of the hand alone.  What it leaves out is what a
pianist has learned to prefer among equally comfortable hands: the habits of a
school, the coupling of the ring finger to its neighbours that the hand model
does not simulate.  So a fingering may also pay a price for each succession of
one finger to the next between two consecutive single notes, by class: the
ordered finger pair, the interval moved, bucketed, and the colours of the two
keys (a thumb from a white key onto a black one is not the same habit as
between two white keys).  The prices are learned (``pianofinger fit``,
docs/learning.md) and are 0 in Kim's model.

The interval is counted in semitones away from the thumb's side of the hand:
up for the right hand, down for the left (the left hand plays on the mirrored
keyboard), so both hands share the classes.

A chord may likewise pay a price for each pair of neighbouring notes, by
class: the two fingers (thumb's side first) and the interval between the
notes in semitones.  It prices what the annotators choose among chord
fingerings the hand can span about equally well (an octave with 1-5 or 1-4,
a sixth with 1-4 or 1-5); the prices are counted from fingered scores
(:mod:`pianofinger.learning.counted`) and are 0 in Kim's model.

A single note after two single notes may also pay a price for the fingers on
it and on the note two before, by class: that ordered finger pair and the
interval between those two notes in semitones, away from the thumb's side.  A
succession sees one step; the skip sees where the hand is over three notes
(1-2-3 against 1-2-1 up a third, where the middle step alone does not decide).
These prices are counted too, and are 0 in Kim's model.

The chord and skip classes are kept per hand (the last word of their names):
the left hand's habits are not the right's mirrored (a bass octave, an
accompaniment figure under a melody), and counting them apart matched the
held-out pianists better (docs/learning.md).  The succession classes are
shared: fitted per hand they did no better.
"""

from __future__ import annotations

import functools

from pianofinger.keyboard import is_black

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
#: The colours of the two keys of a succession, from and to (w white, b black).
KEY_COLOURS = ("ww", "wb", "bw", "bb")
#: Every succession class, named "<finger><finger> <interval bucket> <colours>", e.g. "24 +3..+4 wb".
SUCCESSION_CLASSES = tuple(
    f"{a}{b} {name} {colours}"
    for a in range(1, 6) for b in range(1, 6) for name, _, _ in INTERVAL_BUCKETS for colours in KEY_COLOURS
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
    pair = (finger_from - 1) * 5 + (finger_to - 1)
    colours = 2 * is_black(pitch_from) + is_black(pitch_to)
    return (pair * len(INTERVAL_BUCKETS) + interval_bucket(semitones)) * len(KEY_COLOURS) + colours


def class_index(name: str) -> int:
    """Index of a succession class given by name; KeyError if there is none."""
    return _INDEX[name]


#: The hands of the chord and skip classes, the last word of their names (right, then left).
HANDS = ("right", "left")

#: Widest interval (semitones) between neighbouring chord notes with a class of its own; wider
#: ones share the class of this one and up (named "13+").
CHORD_WIDEST = 13
#: Every class of neighbouring fingers in a chord, named "<finger><finger> chord <semitones> <hand>",
#: thumb's side first, e.g. "15 chord 12 left" (an octave with thumb and little finger).
CHORD_CLASSES = tuple(
    f"{a}{b} chord {iv}{'+' if iv == CHORD_WIDEST else ''} {hand}"
    for a in range(1, 6) for b in range(a + 1, 6) for iv in range(1, CHORD_WIDEST + 1) for hand in HANDS
)
_CHORD_PAIR = {(a, b): i for i, (a, b) in enumerate((a, b) for a in range(1, 6) for b in range(a + 1, 6))}


def chord_class(finger_low: int, finger_high: int, semitones: int, mirrored: bool) -> int:
    """Index in :data:`CHORD_CLASSES` of two neighbouring chord notes ``semitones`` apart,
    ``finger_low`` on the one nearer the thumb, in the left hand if ``mirrored``; a unison
    counts as 1 semitone.  KeyError if the fingers are not in hand order
    (``finger_low < finger_high``)."""
    interval = _CHORD_PAIR[finger_low, finger_high] * CHORD_WIDEST + min(max(semitones, 1), CHORD_WIDEST) - 1
    return interval * len(HANDS) + int(mirrored)


def chord_classes(fingers, pitches, mirrored: bool) -> tuple[int, ...]:
    """Classes (:data:`CHORD_CLASSES`) of the neighbouring notes of a chord, given its
    ``fingers`` and MIDI ``pitches`` from low to high; ``mirrored`` for the left hand, whose
    thumb plays the high side.  Empty for a single note; neighbours whose fingers are not in
    hand order (a crossed chord, which the search never tries) have no class."""
    pairs = list(zip(fingers, pitches))
    if mirrored:
        pairs.reverse()
    return tuple(chord_class(fa, fb, abs(pb - pa), mirrored) for (fa, pa), (fb, pb) in zip(pairs, pairs[1:])
                 if fa < fb)


#: Widest interval (semitones) between notes two apart with a class of its own; wider ones
#: share the class of this one and beyond (named "+12+" and "-12-").
SKIP_WIDEST = 12
_SKIP_SPAN = 2 * SKIP_WIDEST + 1


def _skip_interval_name(semitones: int) -> str:
    if semitones == 0:
        return "0"
    beyond = "" if abs(semitones) < SKIP_WIDEST else ("+" if semitones > 0 else "-")
    return f"{semitones:+d}{beyond}"


#: Every class of fingers on two single notes with one single note between, named
#: "<finger><finger> skip <semitones> <hand>", earlier note first, the interval signed away
#: from the thumb, e.g. "13 skip +4 right" (thumb, then the middle finger a major third up).
SKIP_CLASSES = tuple(
    f"{a}{b} skip {_skip_interval_name(iv)} {hand}"
    for a in range(1, 6) for b in range(1, 6) for iv in range(-SKIP_WIDEST, SKIP_WIDEST + 1) for hand in HANDS
)


def skip_class(finger_from: int, pitch_from: int, finger_to: int, pitch_to: int, mirrored: bool) -> int:
    """Index in :data:`SKIP_CLASSES` of one finger (1-5) on MIDI pitch ``pitch_from`` and,
    two single notes later, another on ``pitch_to``; ``mirrored`` for the left hand."""
    semitones = (pitch_from - pitch_to) if mirrored else (pitch_to - pitch_from)
    clamped = min(max(semitones, -SKIP_WIDEST), SKIP_WIDEST)
    interval = ((finger_from - 1) * 5 + (finger_to - 1)) * _SKIP_SPAN + clamped + SKIP_WIDEST
    return interval * len(HANDS) + int(mirrored)


@functools.cache
def _short_names(classes: tuple[str, ...], core: int) -> dict[str, tuple[str, ...]]:
    """Every name that is a class name less some of its words after the first ``core``, with
    the classes it begins."""
    begun: dict[str, list[str]] = {}
    for name in classes:
        words = name.split(" ")
        for cut in range(core, len(words)):
            begun.setdefault(" ".join(words[:cut]), []).append(name)
    return {short: tuple(names) for short, names in begun.items()}


def spelled_out(prices: dict[str, float], classes: tuple[str, ...], core: int) -> dict[str, float]:
    """``prices`` by full class name: a name that gives the first ``core`` words of some of
    ``classes`` but leaves out the words after them (as files written before the key colours or
    the hands did, e.g. "24 +3..+4" or "15 chord 12") stands for every class it begins; a class
    named more fully keeps its own price.  Names that begin no class are kept as they are (for
    the caller to report)."""
    short = _short_names(classes, core)
    out: dict[str, float] = {}
    for name in sorted(prices, key=lambda n: n.count(" ")):  # the fuller names win
        for full in short.get(name, (name,)):
            out[full] = prices[name]
    return out
