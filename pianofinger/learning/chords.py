"""Chord prices counted from fingered scores: how the annotators finger neighbouring chord notes.

For every pair of neighbouring notes in a chord of a fingered score, the class
is the two fingers (thumb's side first) and the interval
(:data:`~pianofinger.evaluator.succession.CHORD_CLASSES`).  Among the pairs a
given interval is played with, the price of a finger pair is
``CHORD_PRICE_SCALE * -log P(pair | interval)``, with P counted with
:data:`SMOOTHING` added to every class, and shifted so the commonest pair at
each interval costs 0: every fingering of a chord pays for the same intervals,
so a shift by interval changes no choice.

Counting rather than fitting in the conditional logit of
:mod:`~pianofinger.learning.objective` is a shortcut: the counts give the
annotators' habits directly.  ``pianofinger fit`` puts the counted prices
beside the weights it fits (without them); fitting the weights with the
prices in the cost matched the held-out pieces a little worse.  The scale
and that order were chosen on the held-out training pieces (docs/learning.md).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from pianofinger.errors import PianofingerError
from pianofinger.evaluator.succession import CHORD_CLASSES, CHORD_WIDEST, chord_classes
from pianofinger.timeline import group_members
from pianofinger.touches import Hand

#: Cost units per nat of -log P(pair | interval); chosen on the held-out training pieces.
CHORD_PRICE_SCALE = 0.3
#: Count added to every class before the probabilities are taken (additive smoothing).
SMOOTHING = 0.5

log = logging.getLogger("pianofinger")


def chord_counts(files) -> np.ndarray:
    """How often each class of :data:`CHORD_CLASSES` is played in the fingered scores ``files``:
    pairs of neighbouring notes, both fingered, in hand order (one finger on two keys and
    crossed chord fingers are not counted).  A file that cannot be read is skipped with a
    warning."""
    from pianofinger import load_piece

    counts = np.zeros(len(CHORD_CLASSES))
    for path in files:
        try:
            piece = load_piece(Path(path))
        except PianofingerError as err:
            log.warning("skipped: %s", err)
            continue
        for hand in Hand:
            for group in group_members(piece.touches(hand)):
                fingers = [t.finger for t in group]
                if len(group) < 2 or None in fingers:
                    continue
                for index in chord_classes(fingers, [t.pitch for t in group], hand is Hand.LEFT):
                    counts[index] += 1
    return counts


def chord_prices(counts: np.ndarray, scale: float = CHORD_PRICE_SCALE) -> dict[str, float]:
    """Prices by class name from class counts (see the module docstring); classes priced 0
    are left out."""
    table = (np.asarray(counts, dtype=float) + SMOOTHING).reshape(-1, CHORD_WIDEST)  # finger pair x interval
    prices = -np.log(table / table.sum(axis=0, keepdims=True))
    prices -= prices.min(axis=0, keepdims=True)
    return {name: float(scale * value) for name, value in zip(CHORD_CLASSES, prices.reshape(-1)) if value > 0.0}
