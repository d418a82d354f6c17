"""How far apart two digits can reach: the hand's flat spans, a hard limit on chords.

The widest stretch of a hand is measured with the fingers straight and
spread flat (Boyle et al. 2015, the reference sheet's flat span).  The model's
joint limits would let a pose solve spread the tips a little further by
hyperextending the thumb's CMC and the little finger's MCP, a posture no
pianist plays a chord in; so a chord whose keys lie farther apart than the
two fingers' flat span is infeasible however the pose solve fares, and the
search prunes such fingerings before any kinematics.
"""

from __future__ import annotations

import math

import numpy as np

from pianofinger.evaluator.kinematics import digit_chain
from pianofinger.hand import HandModel
from pianofinger.keyboard import key_center_x


def flat_pair_spans(model: HandModel) -> np.ndarray:
    """Widest x distance (m) between the tips of each pair of digits, shape (5, 5).

    Straight fingers, the lower digit turned to its radial lateral limit and the
    higher to its ulnar one, measured in the plane of the hand (the wrist may
    turn that distance onto the keyboard).  The thumb-little entry is the flat
    span of :func:`pianofinger.hand.flat_span`, which sizes the hand.
    """
    radial = np.empty((5, 2))
    ulnar = np.empty((5, 2))
    for d in range(5):
        low, high = model.limits[d, 0]
        # positive lateral angle is ulnar for fingers 2-5, radial for the thumb
        radial_q, ulnar_q = (high, low) if d == 0 else (low, high)
        radial[d] = digit_chain(model, d, [radial_q, 0.0, 0.0])[-1][:2]
        ulnar[d] = digit_chain(model, d, [ulnar_q, 0.0, 0.0])[-1][:2]
    spans = np.zeros((5, 5))
    for i in range(5):
        for j in range(i + 1, 5):
            spans[i, j] = spans[j, i] = math.dist(ulnar[j], radial[i])
    return spans


def overspread_pair(pitches, fingers, spans: np.ndarray):
    """The first pair ``(a, b)`` of indices into ``pitches`` (MIDI) whose keys' centres lie
    farther apart than the flat span of ``fingers[a]`` and ``fingers[b]`` (1-5), or None."""
    xs = [key_center_x(p) for p in pitches]
    for a in range(len(xs)):
        for b in range(a + 1, len(xs)):
            if abs(xs[b] - xs[a]) > spans[fingers[a] - 1, fingers[b] - 1]:
                return a, b
    return None
