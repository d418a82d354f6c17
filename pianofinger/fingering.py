"""Fingerings: the search's result types, and fingerings written as text (one group per onset)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from pianofinger.errors import FingeringError
from pianofinger.touches import Hand, Piece, Touch

_GROUP = re.compile(r"\(([^()]*)\)|([^\s()]+)")


def parse_fingering(text: str) -> list[tuple[int, ...]]:
    """Parse ``"14 25 14 25"``, ``"(14)(25)(14)(25)"`` or ``"1,4 2,5"`` into finger groups.

    Returns
    -------
    list of tuple of int
        One tuple per onset group, fingers 1 (thumb) to 5 (little).

    Raises
    ------
    FingeringError
        If a character is not a finger 1-5 or the text holds no fingers.
    """
    groups = []
    for match in _GROUP.finditer(text):
        body = match.group(1) if match.group(1) is not None else match.group(2)
        digits = body.replace(",", "").replace(" ", "")
        if not digits or not all(c in "12345" for c in digits):
            raise FingeringError(f"expected fingers 1-5 in each group, got {match.group(0)!r}")
        groups.append(tuple(int(c) for c in digits))
    if not groups:
        raise FingeringError(f"expected at least one finger, got {text!r}")
    return groups


def format_fingering(groups) -> str:
    """Write finger groups as ``"14 25 3"`` (the inverse of :func:`parse_fingering`)."""
    return " ".join("".join(str(f) for f in group) for group in groups)


@dataclass(frozen=True)
class SearchStats:
    """What a search did: nodes expanded and generated, states merged, pose solves and cache use."""

    expanded: int = 0
    generated: int = 0
    merged: int = 0
    pruned: int = 0
    skipped: int = 0
    pose_solves: int = 0
    pose_lookups: int = 0
    seconds: float = 0.0

    @property
    def cache_hit_rate(self) -> float:
        """Share of pose lookups answered from the cache."""
        return 1.0 - self.pose_solves / self.pose_lookups if self.pose_lookups else 0.0


@dataclass(frozen=True)
class HandFingering:
    """The fingering found for one hand.

    Attributes
    ----------
    hand : Hand
    touches : tuple of Touch
        The hand's touches, in order.
    fingers : tuple of (int or None)
        A finger 1-5 per touch; None for a touch left unfingered (unplayable).
    costs : tuple of float
        Each touch's share of the cost: the cost of the step that placed its
        onset group, split evenly among the group's touches.
    cost : float
        Total cost (integral of G) of the fingered touches.
    warnings : tuple of str
        Unplayable passages, naming the measure.
    alternatives : tuple of (fingers, cost)
        The next best complete fingerings, cheapest first (``--alternatives``).
    stats : SearchStats
    """

    hand: Hand
    touches: tuple[Touch, ...]
    fingers: tuple[int | None, ...]
    costs: tuple[float, ...]
    cost: float
    warnings: tuple[str, ...] = ()
    alternatives: tuple[tuple[tuple[int | None, ...], float], ...] = ()
    stats: SearchStats = field(default_factory=SearchStats)


@dataclass(frozen=True)
class Fingering:
    """The fingering of a whole piece: both hands."""

    piece: Piece
    right: HandFingering
    left: HandFingering

    def hand(self, hand: Hand) -> HandFingering:
        """The fingering of one hand."""
        return self.right if hand is Hand.RIGHT else self.left

    def fingered(self):
        """Yield ``(touch, finger)`` for every touch of both hands (finger None if unfingered)."""
        for hand_fingering in (self.right, self.left):
            yield from zip(hand_fingering.touches, hand_fingering.fingers)
