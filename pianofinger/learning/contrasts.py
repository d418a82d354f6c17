"""Contrasts between a human fingering and its local alternatives: what the weights are fitted to.

Given one hand's touches fingered by a person, a *window* at onset group k holds
a few groups of context before k (which place the hand), group k, and a few
groups after it.  The human fingering is evaluated through the window; every
other assignment the search could give group k (in pitch order, within the
flat span) is evaluated with the human's fingers before and after it.  The
cost of the stretches from group k on is linear in the cost weights (the poses
are found with the pose weights, which the fit leaves alone):
``cost = theta . features + fixed``, where the features are the unweighted
integrals of the learned terms, the time each finger spends on a key (the
weak-finger term, split by finger) and how often each class of finger
succession occurs (its price is learned).  A contrast keeps the features of the
human window and of each alternative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pianofinger.evaluator.costs import COST_TERMS, TERM_NAMES
from pianofinger.evaluator.params import ModelParams
from pianofinger.evaluator.passage import PassageEvaluator, Step
from pianofinger.evaluator.succession import SUCCESSION_CLASSES
from pianofinger.hand import HandModel
from pianofinger.search.problem import FingeringProblem
from pianofinger.timeline import group_members
from pianofinger.touches import Hand

#: Terms whose weights are learned.  ``reach`` stays fixed (it keeps the touching
#: fingertips on their keys, a constraint rather than a preference), ``chord_shape``,
#: ``skip_succession`` and ``range_position`` too (their prices are counted, :mod:`~pianofinger.learning.counted`);
#: ``weak_finger`` is learned per finger, as the penalties of FINGER_FEATURES; ``succession``
#: is learned per class, as the prices of SUCCESSION_FEATURES.
FIXED_TERMS = ("reach", "chord_shape", "skip_succession", "range_position")
LEARNED_TERMS = tuple(name for name in TERM_NAMES if name not in (*FIXED_TERMS, "weak_finger", "succession"))
#: Time (s) each finger, thumb first, spends touching a key.
FINGER_FEATURES = tuple(f"finger_{d}" for d in range(1, 6))
#: How many times each class of finger succession occurs.
SUCCESSION_FEATURES = tuple(f"succession {name}" for name in SUCCESSION_CLASSES)
#: Features whose weights must stay positive (the fit moves them by factors); the succession
#: prices after them are fitted as plain numbers.
POSITIVE_FEATURES = LEARNED_TERMS + FINGER_FEATURES
FEATURE_NAMES = POSITIVE_FEATURES + SUCCESSION_FEATURES
_LEARNED_INDEX = np.array([COST_TERMS[name].index for name in LEARNED_TERMS])
_FIXED_INDEX = np.array([COST_TERMS[name].index for name in FIXED_TERMS])


@dataclass(frozen=True)
class Contrast:
    """The human fingering of one window against the alternatives at its group k.

    ``human`` (F,) and ``others`` (A, F) are features in :data:`FEATURE_NAMES`
    order; ``fixed_human`` and ``fixed_others`` (A,) the weighted cost of the
    terms that are not learned; ``where`` names the source and onset group.
    """

    human: np.ndarray
    others: np.ndarray
    fixed_human: float
    fixed_others: np.ndarray
    where: str


def step_features(step: Step, cost_weights: np.ndarray) -> tuple[np.ndarray, float]:
    """Features (FEATURE_NAMES order) and fixed-term cost of one evaluator step, given the
    cost weights in kernel order."""
    successions = np.zeros(len(SUCCESSION_CLASSES))
    if step.succession is not None:
        successions[step.succession] = 1.0
    features = np.concatenate([step.raw[_LEARNED_INDEX], step.touch_time, successions])
    return features, float((cost_weights[_FIXED_INDEX] * step.raw[_FIXED_INDEX]).sum())


def window_positions(groups, count: int, window: int) -> list[int]:
    """Up to ``count`` onset groups spread evenly over a hand, every one fully fingered with
    its ``window`` following groups and in the pitch order the search assigns."""
    usable = [
        k for k in range(1, len(groups))
        if all(_human_fingers(groups[j]) is not None for j in range(max(0, k - 1), min(len(groups), k + window + 1)))
    ]
    if len(usable) <= count:
        return usable
    picks = np.linspace(0, len(usable) - 1, count).round().astype(int)
    return [usable[i] for i in sorted(set(picks))]


def hand_contrasts(touches, hand: Hand, model: HandModel, params: ModelParams, *, count: int = 30,
                   context: int = 3, window: int = 2, name: str = "") -> list[Contrast]:
    """Contrasts at up to ``count`` windows of one hand's fingered touches (see the module
    docstring); windows where the human fingering is infeasible in the model are skipped."""
    touches = tuple(touches)
    problem = FingeringProblem(touches, hand, model, params, respect_printed=False)  # the search's choices
    groups = problem.groups
    contrasts = []
    for k in window_positions(groups, count, window):
        placed = _placed(groups, k, k + window, context, hand, model, params)
        if placed is None:
            continue
        evaluator, state, human, at = placed
        others = [[choice] + human[at + 1:] for choice in problem.choices(k) if choice != human[at]]
        contrast = _contrast(evaluator, state, human[at:], others, f"{name} group {k + 1}")
        if contrast is not None:
            contrasts.append(contrast)
    return contrasts


def run_contrasts(touches, hand: Hand, model: HandModel, params: ModelParams, searched, *, context: int = 3,
                  after: int = 2, name: str = "") -> list[Contrast]:
    """A contrast for every run of onset groups in which a searched fingering differs from
    the human one: the human run against the searched run, the human's fingers around both.

    ``searched`` holds a finger (or None) per touch, in ``touches`` order, as
    :class:`~pianofinger.fingering.HandFingering` gives them.
    """
    touches = tuple(touches)
    groups = group_members(touches)
    finger_of = {t.index: f for t, f in zip(touches, searched)}
    found = [tuple(finger_of[t.index] for t in g) for g in groups]
    human = [_human_fingers(g) for g in groups]
    differs = [h is not None and None not in f and f != h for h, f in zip(human, found)]
    contrasts = []
    k = 0
    while k < len(groups):
        if not differs[k] or k == 0:
            k += 1
            continue
        end = k
        while end + 1 < len(groups) and differs[end + 1]:
            end += 1
        placed = _placed(groups, k, end + after, context, hand, model, params)
        if placed is not None:
            evaluator, state, window_human, at = placed
            tail = window_human[at + end - k + 1:]
            contrast = _contrast(evaluator, state, window_human[at:], [found[k:end + 1] + tail],
                                 f"{name} groups {k + 1}-{end + 1}")
            if contrast is not None:
                contrasts.append(contrast)
        k = end + 1
    return contrasts


def _placed(groups, k: int, last: int, context: int, hand, model, params):
    """The human fingering played up to group ``k`` in a window of the groups from ``context``
    before ``k`` to ``last``: (evaluator, state, human fingers of the window, k's place in
    it), or None if the human fingering is missing or infeasible there."""
    first, last = max(0, k - context), min(len(groups) - 1, last)
    while first < k and _human_fingers(groups[first]) is None:
        first += 1
    part = [t for g in groups[first:last + 1] for t in g]
    evaluator = PassageEvaluator(part, hand, model, params)
    human = [_human_fingers(g) for g in evaluator.groups]
    at = k - first
    if None in human[:at + 1]:
        return None
    state = evaluator.start()
    for fingers in human[:at]:
        step = evaluator.extend(state, fingers)
        if step.state is None:
            return None
        state = step.state
    return evaluator, state, human, at


def _contrast(evaluator: PassageEvaluator, state, human, alternatives, where: str) -> Contrast | None:
    """The human continuation from ``state`` against each alternative continuation."""
    weights = evaluator.solver.cost_weights
    mine = _continue(evaluator, state, human, weights)
    if mine is None:
        return None
    others = [found for other in alternatives if (found := _continue(evaluator, state, other, weights)) is not None]
    if not others:
        return None
    return Contrast(mine[0], np.array([o[0] for o in others]), mine[1], np.array([o[1] for o in others]), where)


def _continue(evaluator: PassageEvaluator, state, fingerings, weights) -> tuple[np.ndarray, float] | None:
    """Features and fixed cost of playing ``fingerings`` from ``state``; None if infeasible."""
    features, fixed = np.zeros(len(FEATURE_NAMES)), 0.0
    for fingers in fingerings:
        if fingers is None:
            return None
        step = evaluator.extend(state, fingers)
        if step.state is None:
            return None
        more, cost = step_features(step, weights)
        features += more
        fixed += cost
        state = step.state
    return features, fixed


def _human_fingers(group) -> tuple[int, ...] | None:
    """The group's written fingers low to high, if every touch has one and they are in the
    order the search assigns (rising for the right hand, falling for the left)."""
    fingers = tuple(t.finger for t in group)
    if any(f is None for f in fingers):
        return None
    rising = group[0].hand is Hand.RIGHT
    ordered = all((a < b) if rising else (a > b) for a, b in zip(fingers, fingers[1:]))
    return fingers if ordered else None
