"""Fingers for the onset groups the search had to leave out.

A chord wider than the hand spans, or a group the hand cannot go on from, is
left out of a hand's search so that the rest can be fingered.  Its notes still
get fingers, chosen outside the search: the group alone, searched for the
user's hand (a group the hand can play but not go on from), then for the
large hand (many pianists span a ninth or a tenth, which the medium hand
cannot); if neither can play it, the fingers spread over the chord by pitch
(:func:`spread_by_pitch`), keeping the fingers printed in the score.  A group
whose every note has a printed finger that no spread by pitch can keep (a
thumb on two keys, fingers crossed within a chord) keeps the printed fingers:
the editor knows a hand that the model's does not.  Six or more notes at once
in one hand stay unfingered (no hand plays them) unless every one has a printed
finger, which it keeps; so does a group whose printed fingers, on some of its
notes, no spread by pitch can keep.
"""

from __future__ import annotations

import functools
from itertools import combinations

from pianofinger.errors import NoFingeringError
from pianofinger.evaluator.params import ModelParams
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.evaluator.pose_cache import PoseCache
from pianofinger.hand import HandModel, hand_model
from pianofinger.keyboard import key_center_x
from pianofinger.search.astar import best_first
from pianofinger.search.problem import FingeringProblem
from pianofinger.touches import Hand

#: The hand a left-out group is searched for when the user's hand is smaller.
LARGE_HAND = "L"
#: How a left-out group got its fingers, as the warnings say it.
ON_ITS_OWN = "fingered on its own"
FOR_A_LARGE_HAND = "fingered for a large hand"
BY_PITCH = "fingered by pitch order"
AS_PRINTED = "kept as printed"


def fallback_fingers(group, hand: Hand, model: HandModel, params: ModelParams, budget: int | None,
                     respect_printed: bool) -> tuple[tuple[int, ...], str] | None:
    """Fingers for the touches of ``group`` (low to high pitch) and how they were chosen
    (:data:`ON_ITS_OWN`, :data:`FOR_A_LARGE_HAND`, :data:`BY_PITCH`), or the printed fingers
    (:data:`AS_PRINTED`) when every note has one and nothing else keeps them (also for more
    than five notes); None when neither: more than five notes not all printed, or printed
    fingers on some notes that no spread by pitch keeps (the score's fingers stay)."""
    printed = tuple(t.finger if respect_printed else None for t in group)
    as_printed = (printed, AS_PRINTED) if all(f is not None for f in printed) else None
    if len(group) > 5:
        return as_printed
    fingers = _searched_alone(group, hand, model, params, budget, respect_printed)
    if fingers is not None:
        return fingers, ON_ITS_OWN
    large = _large_hand()
    if large.length > model.length:
        # a cache of its own: the process's shared cache belongs to the user's hand
        fingers = _searched_alone(group, hand, large, params, budget, respect_printed, PoseCache())
        if fingers is not None:
            return fingers, FOR_A_LARGE_HAND
    fingers = spread_by_pitch([t.pitch for t in group], hand, printed)
    if fingers is not None:
        return fingers, BY_PITCH
    return as_printed  # an editor's fingers the model cannot play (a thumb on two keys), or None


@functools.cache
def _large_hand() -> HandModel:
    """The :data:`LARGE_HAND` model, built once per process (its relaxed posture takes a solve)."""
    return hand_model(LARGE_HAND)


def _searched_alone(group, hand, model, params, budget, respect_printed, cache=None) -> tuple[int, ...] | None:
    """The search's fingers of ``group`` played on its own by ``model``, or None if it cannot."""
    evaluator = PassageEvaluator(group, hand, model, params, cache=cache)
    problem = FingeringProblem(group, hand, model, params, 1.0, respect_printed, evaluator)
    if problem.unplayable_groups():
        return None
    try:
        nodes = best_first(problem, k=1, budget=budget)
    except NoFingeringError:
        return None
    fingers, _ = problem.read_path(nodes[0])
    return tuple(fingers[t.index] for t in group)


def spread_by_pitch(pitches, hand: Hand, fixed=None) -> tuple[int, ...] | None:
    """Fingers for keys ``pitches`` (MIDI, ascending, at most five) spread as the keys are:
    of the fingerings in pitch order, the one whose fingers, counted from the thumb, lie
    nearest (least squares) to the keys' places between the outer two scaled onto 1-5.
    The right hand's thumb takes the lowest key, the left hand's the highest.  ``fixed``
    (a finger or None per key) keeps the fingers given; None if no fingering in pitch
    order does."""
    xs = [key_center_x(p) for p in pitches]
    width = xs[-1] - xs[0]
    ideal = [1.0 + 4.0 * (x - xs[0]) / width if width > 0.0 else 3.0 for x in xs]
    fixed = list(fixed) if fixed is not None else [None] * len(pitches)
    if hand is Hand.LEFT:  # counted from the thumb, the highest key first
        ideal = [6.0 - v for v in reversed(ideal)]
        fixed.reverse()
    allowed = [c for c in combinations(range(1, 6), len(pitches))
               if all(f is None or f == g for f, g in zip(fixed, c))]
    if not allowed:
        return None
    best = min(allowed, key=lambda c: sum((f - v) ** 2 for f, v in zip(c, ideal)))
    return best if hand is Hand.RIGHT else tuple(reversed(best))
