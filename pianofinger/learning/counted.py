"""Prices counted from fingered scores: how the annotators finger neighbouring chord notes, two
single notes with one single note between, and a note by where it lies among the notes around it.

Each counted class is a finger pair, or one finger, in a context that every
fingering of a score shares: the interval between two neighbouring notes of a
chord (:data:`~pianofinger.evaluator.succession.CHORD_CLASSES`, the fingers
thumb's side first), or between two single notes with one single note between
(:data:`~pianofinger.evaluator.succession.SKIP_CLASSES`, the earlier note's
finger first), or a note's place in the range of the notes around it
(:data:`~pianofinger.evaluator.range_position.RANGE_CLASSES`); each in one
hand.  Within a context the price of a class is ``scale * -log P(class |
context)``, with P counted with :data:`SMOOTHING` added to every class, and
shifted so the commonest class in each context costs 0: every fingering of a
score pays for the same contexts, so a shift by context changes no choice.

Counting rather than fitting in the conditional logit of
:mod:`~pianofinger.learning.objective` is a shortcut: the counts give the
annotators' habits directly.  ``pianofinger fit`` puts the counted prices
beside the weights it fits (without them); fitting the weights with the
chord prices in the cost matched the held-out pieces a little worse.  The
scales and that order were chosen on the held-out training pieces
(docs/learning.md).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pianofinger.errors import PianofingerError
from pianofinger.evaluator.range_position import RANGE_CLASSES, RANGE_CONTEXTS, range_class, range_contexts
from pianofinger.evaluator.succession import (
    CHORD_CLASSES,
    CHORD_WIDEST,
    HANDS,
    SKIP_CLASSES,
    SKIP_WIDEST,
    chord_classes,
    skip_class,
)
from pianofinger.timeline import group_members
from pianofinger.touches import Hand

#: Cost units per nat of -log P(pair | interval) of chord notes; chosen on the held-out training pieces.
CHORD_PRICE_SCALE = 0.3
#: Cost units per nat of -log P(pair | interval) of skips; chosen on the held-out training pieces.
SKIP_PRICE_SCALE = 0.1
#: Cost units per nat of -log P(finger | place in the range); chosen on the held-out training pieces.
RANGE_PRICE_SCALE = 0.3
#: Count added to every class before the probabilities are taken (additive smoothing).
SMOOTHING = 0.5

log = logging.getLogger("pianofinger")


@dataclass(frozen=True)
class ClassCounts:
    """How often each class is played: ``chords`` by :data:`CHORD_CLASSES`, ``skips`` by
    :data:`SKIP_CLASSES`, ``ranges`` by :data:`RANGE_CLASSES`."""

    chords: np.ndarray
    skips: np.ndarray
    ranges: np.ndarray


def class_counts(files) -> ClassCounts:
    """Count the classes in the fingered scores ``files``.

    Chords: pairs of neighbouring notes, both fingered, in hand order (one finger on
    two keys and crossed chord fingers are not counted).  Skips: each single note
    two single notes after another, both fingered (the note between may be
    unfingered).  Ranges: every fingered note.  A file that cannot be read is skipped
    with a warning.
    """
    from pianofinger import load_piece

    chords, skips, ranges = np.zeros(len(CHORD_CLASSES)), np.zeros(len(SKIP_CLASSES)), np.zeros(len(RANGE_CLASSES))
    for path in files:
        try:
            piece = load_piece(Path(path))
        except PianofingerError as err:
            log.warning("skipped: %s", err)
            continue
        for hand in Hand:
            mirrored = hand is Hand.LEFT
            groups = group_members(piece.touches(hand))
            contexts = range_contexts([[t.pitch for t in group] for group in groups], mirrored)
            for group, row in zip(groups, contexts):
                for touch, context in zip(group, row):
                    if touch.finger:
                        ranges[range_class(touch.finger, context)] += 1
            for group in groups:
                fingers = [t.finger for t in group]
                if len(group) >= 2 and None not in fingers:
                    for index in chord_classes(fingers, [t.pitch for t in group], mirrored):
                        chords[index] += 1
            for first, between, last in zip(groups, groups[1:], groups[2:]):
                if len(first) == len(between) == len(last) == 1 and first[0].finger and last[0].finger:
                    skips[skip_class(first[0].finger, first[0].pitch, last[0].finger, last[0].pitch, mirrored)] += 1
    return ClassCounts(chords, skips, ranges)


def chord_prices(counts: np.ndarray, scale: float = CHORD_PRICE_SCALE) -> dict[str, float]:
    """Chord prices by class name from counts of :data:`CHORD_CLASSES` (see the module
    docstring); classes priced 0 are left out."""
    return _prices(counts, CHORD_CLASSES, CHORD_WIDEST * len(HANDS), scale)


def skip_prices(counts: np.ndarray, scale: float = SKIP_PRICE_SCALE) -> dict[str, float]:
    """Skip prices by class name from counts of :data:`SKIP_CLASSES` (see the module
    docstring); classes priced 0 are left out."""
    return _prices(counts, SKIP_CLASSES, (2 * SKIP_WIDEST + 1) * len(HANDS), scale)


def range_prices(counts: np.ndarray, scale: float = RANGE_PRICE_SCALE) -> dict[str, float]:
    """Range prices by class name from counts of :data:`RANGE_CLASSES`: scale * -log P(finger |
    place, width, hand), the commonest finger in each context free (see the module docstring);
    classes priced 0 are left out."""
    return _prices(counts, RANGE_CLASSES, RANGE_CONTEXTS, scale)


def _prices(counts, names, contexts: int, scale: float) -> dict[str, float]:
    """Prices of classes numbered finger pair by finger pair (or finger by finger), ``contexts``
    to each (an interval or a place in one hand: the hands are counted apart)."""
    table = (np.asarray(counts, dtype=float) + SMOOTHING).reshape(-1, contexts)  # finger pair x context
    prices = -np.log(table / table.sum(axis=0, keepdims=True))
    prices -= prices.min(axis=0, keepdims=True)
    return {name: float(scale * value) for name, value in zip(names, prices.reshape(-1)) if value > 0.0}
