"""Onset groups: the touches of one hand that are struck together."""

from __future__ import annotations

from collections.abc import Sequence

#: Onsets closer than this (seconds) form one group.  Performed MIDI spreads a
#: chord by up to ~30 ms at the hammer but ~0 ms at the key (Goebl 2001); 20 ms
#: keeps chords together while the fastest playable notes (~50 ms apart) stay apart.
ONSET_TOLERANCE_S = 0.02


def group_onsets(starts: Sequence[float], tolerance: float = ONSET_TOLERANCE_S) -> list[list[int]]:
    """Group indices of time-sorted onsets (seconds) into chords.

    A new group begins when an onset lies more than ``tolerance`` after the
    first onset of the current group.

    Returns
    -------
    list of list of int
        Indices into ``starts``, group by group, in time order.
    """
    groups: list[list[int]] = []
    group_start = None
    for i, start in enumerate(starts):
        if group_start is None or start - group_start > tolerance:
            groups.append([i])
            group_start = start
        else:
            groups[-1].append(i)
    return groups


def group_members(touches) -> list[tuple]:
    """Return the touches of one hand as a list of onset groups (tuples, low to high pitch)."""
    groups: dict[int, list] = {}
    for touch in touches:
        groups.setdefault(touch.group, []).append(touch)
    return [tuple(sorted(groups[g], key=lambda t: t.pitch)) for g in sorted(groups)]
