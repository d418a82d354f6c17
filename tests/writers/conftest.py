"""Fingerings built by hand for the writers' tests: the writers never run the search."""

from __future__ import annotations

import pytest

from pianofinger import Hand
from pianofinger.fingering import Fingering, HandFingering


def stand_in_finger(touch) -> int:
    """A deterministic finger 1-5 for any touch, varied enough to catch a finger on the wrong note."""
    return 1 + (touch.index + touch.pitch) % 5


@pytest.fixture
def fingering_of():
    """Return ``build(piece, finger=stand_in_finger)``: the Fingering with ``finger(touch)`` on every touch.

    ``finger`` may return None (an unfingered touch). Each touch costs 0.01 * (index + 1).
    """

    def build(piece, finger=stand_in_finger) -> Fingering:
        def hand(side: Hand) -> HandFingering:
            touches = piece.touches(side)
            costs = tuple(0.01 * (t.index + 1) for t in touches)
            return HandFingering(side, touches, tuple(finger(t) for t in touches), costs, sum(costs))

        return Fingering(piece, hand(Hand.RIGHT), hand(Hand.LEFT))

    return build
