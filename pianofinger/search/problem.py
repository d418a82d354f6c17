"""The fingering problem of one hand, as a best-first search problem over onset groups.

A node is a fingering of the first k onset groups; expanding it assigns
fingers to group k+1 (a chord's fingers in pitch order, so the fingers of a
chord never cross), and the step cost is the evaluator's integral of G over the
new stretch only, from the hand's state carried in the node.  Assignments
whose keys lie farther apart than the two fingers can span flat are pruned
before any kinematics.  The heuristic is ``weight * touches left * average
cost per touch`` (Kim, Sec. 2) plus the cheapest prices of the groups still to
place (:mod:`~pianofinger.search.prices_ahead`), a lower bound of their cost
that never lets A* miss the optimum: weight 0 gives the exact search.

Successors come :class:`~pianofinger.search.astar.Deferred`: their touch plans,
sampled configurations and merge key are worked out at once, their poses
(nearly all of the work) only if the search takes them up, and until then the
part of their cost known without new poses stands in as a lower bound
(:meth:`~pianofinger.evaluator.passage.PassageEvaluator.prepare`).

Two nodes merge when their futures are the same: same number of groups
placed, the same recent touch plan of every finger (plans that ended more
than :data:`REST_HORIZON_S` before the next onset no longer matter: the finger
has rested and hovers above its next key; but a plan still going on at the
onset of the last group placed always does, since the next stretch is sampled
while that group sounds) and the same configuration at the
last sampled instant (which fixes the wrist the hand-motion term starts from),
and, when the last groups and the next are single notes, the same fingers on the
last two (which fix the prices of the next succession and skip).
"""

from __future__ import annotations

from functools import partial
from itertools import combinations

import numpy as np

from pianofinger.evaluator.params import ModelParams
from pianofinger.evaluator.passage import HandState, PassageEvaluator, PendingStep
from pianofinger.evaluator.spans import overspread_pair
from pianofinger.hand import HandModel
from pianofinger.search.astar import Deferred
from pianofinger.search.prices_ahead import PricesAhead
from pianofinger.touches import Hand, Touch

#: A finger's last touch still shapes the future if it ended less than this long (s)
#: before the next onset: long enough to fly 0.3 m at the default fingertip speed.
REST_HORIZON_S = 0.9


class FingeringProblem:
    """Best-first search problem for one hand's touches (see the module docstring)."""

    def __init__(self, touches, hand: Hand, model: HandModel, params: ModelParams, heuristic_weight: float = 1.0,
                 respect_printed: bool = True, evaluator: PassageEvaluator | None = None):
        self.hand = hand
        self.params = params
        self.evaluator = evaluator or PassageEvaluator(touches, hand, model, params)
        self.groups = self.evaluator.groups
        self.weight = heuristic_weight
        self.respect_printed = respect_printed
        self._left = [sum(len(g) for g in self.groups[k:]) for k in range(len(self.groups) + 1)]
        self._actions = [self._chord_fingerings(group, respect_printed) for group in self.groups]
        self._prices_ahead: PricesAhead | None = None  # built when the search first asks
        self._reasons: dict[int, str] = {}

    # -- the Problem protocol -------------------------------------------------------------

    def start(self) -> HandState:
        return self.evaluator.start()

    def successors(self, state: HandState):
        k = state.groups
        if k == len(self.groups):
            step = self.evaluator.finish(state)
            if step.state is not None:
                yield None, _Finished(step.state), step.cost
            else:
                self._reasons[k] = step.reason
            return
        for fingers in self.choices(k):
            step = self.evaluator.prepare(state, fingers)
            if isinstance(step, PendingStep):
                # the poses wait until the search takes the step up (it may drop it before)
                yield fingers, Deferred(step.state, partial(self._complete, step)), step.known
            elif step.state is None:
                self._reasons.setdefault(k, step.reason)
            else:
                yield fingers, step.state, step.cost

    def _complete(self, pending: PendingStep):
        step = self.evaluator.complete(pending)
        if step.state is None:
            self._reasons.setdefault(pending.before.groups, step.reason)
            return None
        return step.state, step.cost

    def is_goal(self, state) -> bool:
        return isinstance(state, _Finished)

    def heuristic(self, state) -> float:
        if isinstance(state, _Finished):
            return 0.0
        if self._prices_ahead is None:
            self._prices_ahead = PricesAhead(self.evaluator, self._actions)
        k = state.groups
        prices = self._prices_ahead.bound(k, *self.evaluator.succession_fingers(state))
        return prices + self.weight * self._left[k] * self.params.average_touch_cost

    def depth(self, state) -> int:
        return len(self.groups) + 1 if isinstance(state, _Finished) else state.groups

    def key(self, state):
        if isinstance(state, _Finished):
            return ("done", id(state))
        k = state.groups
        horizon = self.groups[k][0].start - REST_HORIZON_S if k < len(self.groups) else -np.inf
        if k > 0:  # the next stretch's samples see every plan still going on when group k-1 is struck
            horizon = min(horizon, self.groups[k - 1][0].start)
        recent = tuple(
            p.index if p is not None and p.t_idle > horizon else None for p in state.plans
        )
        last = state.last_sample[2] if state.last_sample is not None else None
        return (k, recent, last, self.evaluator.succession_fingers(state))

    def dead_end(self) -> str:
        if not self._reasons:
            return "no fingering satisfies the printed fingers"
        deepest = max(self._reasons)
        return self._reasons[deepest]

    def deepest_failure(self) -> int | None:
        """Index of the deepest onset group at which some extension failed."""
        return max(self._reasons) if self._reasons else None

    def unplayable_groups(self) -> list[int]:
        """Indices of the onset groups no fingering in pitch order lets the hand span."""
        return [k for k, options in enumerate(self._actions) if not options]

    def unplayable_reason(self, k: int) -> str:
        """Why onset group ``k`` (one of :meth:`unplayable_groups`) has no fingering to try:
        too wide for the hand, or printed fingers that rule out every one it can span."""
        group = self.groups[k]
        printed = [t.finger for t in group if t.finger is not None]
        if not (self.respect_printed and printed and self._chord_fingerings(group, respect_printed=False)):
            return "wider than the hand can span"
        named = " ".join(str(f) for f in printed)
        repeated = next((f for f in printed if printed.count(f) > 1), None)
        if repeated is not None:
            return f"the printed fingers {named} put finger {repeated} on two keys"
        rising = printed if self.hand is Hand.RIGHT else printed[::-1]
        if rising != sorted(rising):
            return f"the printed fingers {named} are not in pitch order"
        return f"the printed fingers {named} span more than the hand can"

    def read_path(self, node) -> tuple[dict, dict]:
        """Fingers by touch index and each touch's share of the cost, from a goal node."""
        chain = []
        while node is not None:
            chain.append(node)
            node = node.parent
        chain.reverse()  # start, group 0 placed, ..., last group placed, finished
        fingers, shares = {}, {}
        for k, group in enumerate(self.groups):
            action = chain[k + 1].action
            stretch = chain[k + 2].cost - chain[k + 1].cost  # the time this group is being played
            for touch, finger in zip(group, action):
                fingers[touch.index] = finger
                shares[touch.index] = stretch / len(group)
        return fingers, shares

    # -- actions ----------------------------------------------------------------------------

    def choices(self, k: int) -> list[tuple[int, ...]]:
        """The finger assignments the search tries for onset group ``k``."""
        return self._actions[k]

    def _chord_fingerings(self, group: tuple[Touch, ...], respect_printed: bool) -> list[tuple[int, ...]]:
        """Finger assignments of a group in pitch order that the hand can span flat (and that keep
        its printed fingers, if ``respect_printed``)."""
        options = []
        for chosen in combinations(range(1, 6), len(group)):
            fingers = chosen if self.hand is Hand.RIGHT else tuple(reversed(chosen))
            if respect_printed and any(t.finger is not None and t.finger != f for t, f in zip(group, fingers)):
                continue
            if not self._spannable(group, fingers):
                continue
            options.append(fingers)
        return options

    def _spannable(self, group, fingers) -> bool:
        return overspread_pair([t.pitch for t in group], fingers, self.evaluator.spans) is None


class _Finished:
    """A goal: every group placed and the last stretch integrated."""

    __slots__ = ("state",)

    def __init__(self, state: HandState):
        self.state = state
