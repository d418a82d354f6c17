"""Touch properties derived from onset and release times, shared by the readers.

Files that carry only timing (MIDI, PIG) say nothing about slurs or staccato
dots, so a touch's liaison (Kim, Sec. 3) is read from how it joins the next
onset of the same hand:

- legato, ``LIAISON_SLUR`` (1.0): the touch is held until at least
  ``LEGATO_GAP_S`` (10 ms) before the next onset, or overlaps it;
- staccato, ``LIAISON_STACCATO`` (0.0): it sounds for less than
  ``STACCATO_FRACTION`` (half) of the time to the next onset;
- otherwise, and for the last onset group of the hand, ``LIAISON_NORMAL`` (0.5).

"The next onset" is the first onset of the next onset group
(:func:`pianofinger.timeline.group_onsets`), so notes of one chord never count
as each other's successors.

A key is pressed once at a time (:func:`one_press_per_key`, MusicXML and MIDI):
two voices or tracks sounding one key of one hand at once are one touch.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pianofinger.timeline import group_onsets
from pianofinger.touches import LIAISON_NORMAL, LIAISON_SLUR, LIAISON_STACCATO, Hand, Touch

#: A release at most this long (seconds) before the next onset still counts as legato.
#: Synthesised playback (PIG) leaves gaps just under 10 ms between slurred notes.
LEGATO_GAP_S = 0.010
#: Slack (seconds) on that comparison: times read from text or ticks carry rounding errors, and a
#: gap of exactly ``LEGATO_GAP_S`` (common in PIG) must not turn on the last bit.
_TIME_SLACK_S = 1e-6

#: A touch sounding less than this fraction of the time to the next onset is staccato.
STACCATO_FRACTION = 0.5

#: Duration (seconds) given to notes whose release is not after their onset.
MIN_DURATION_S = 0.010


def liaisons_from_timing(starts, ends) -> np.ndarray:
    """Return the liaison of each touch of one hand from its timing.

    Parameters
    ----------
    starts, ends : array-like, shape (n,)
        Onsets and releases in seconds, in any order.

    Returns
    -------
    ndarray, shape (n,)
        Liaison in {0.0, 0.5, 1.0} for each touch, in the input order.
    """
    starts = np.asarray(starts, dtype=float)
    ends = np.asarray(ends, dtype=float)
    order = np.argsort(starts, kind="stable")
    groups = group_onsets(starts[order].tolist())
    next_onset = np.full(len(starts), np.nan)
    for this, following in zip(groups, groups[1:], strict=False):
        next_onset[order[this]] = starts[order[following[0]]]
    liaison = np.full(len(starts), LIAISON_NORMAL)
    has_next = ~np.isnan(next_onset)
    legato = has_next & (ends >= next_onset - LEGATO_GAP_S - _TIME_SLACK_S)
    staccato = has_next & ~legato & (ends - starts < STACCATO_FRACTION * (next_onset - starts))
    liaison[legato] = LIAISON_SLUR
    liaison[staccato] = LIAISON_STACCATO
    return liaison


def lengthen_empty(starts, ends) -> tuple[np.ndarray, int]:
    """Give touches that end at or before their onset a duration of ``MIN_DURATION_S``.

    Parameters
    ----------
    starts, ends : array-like, shape (n,)
        Onsets and releases in seconds.

    Returns
    -------
    ends : ndarray, shape (n,)
        Releases in seconds, each after its onset.
    count : int
        Number of touches lengthened.
    """
    starts = np.asarray(starts, dtype=float)
    ends = np.asarray(ends, dtype=float)
    empty = ends <= starts
    return np.where(empty, starts + MIN_DURATION_S, ends), int(empty.sum())


def one_press_per_key(touches: list[Touch], simultaneous: float) -> list[Touch]:
    """Merge presses of one key by one hand that begin within ``simultaneous`` seconds of each
    other into one touch (the longer, from the first onset, with the louder intensity and any
    printed finger), and release a held key where it is struck again.

    Returns the touches in the order of their keys, then their onsets.
    """
    by_key: dict[tuple[Hand, int], list[Touch]] = {}
    for touch in touches:
        by_key.setdefault((touch.hand, touch.pitch), []).append(touch)
    result = []
    for presses in by_key.values():
        presses.sort(key=lambda t: t.start)
        kept = [presses[0]]
        for touch in presses[1:]:
            previous = kept[-1]
            if touch.start - previous.start < simultaneous:
                longer, other = (touch, previous) if touch.end > previous.end else (previous, touch)
                kept[-1] = replace(
                    longer, start=previous.start, finger=longer.finger or other.finger,
                    intensity=max(touch.intensity, previous.intensity),
                )
                continue
            if previous.end > touch.start:
                kept[-1] = replace(previous, end=touch.start)
            kept.append(touch)
        result.extend(kept)
    return result
