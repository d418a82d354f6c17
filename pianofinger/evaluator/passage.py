"""The cost of a passage, built onset group by onset group: the evaluation the search extends.

The cost of a fingering is the time integral of the minimised G.  We sample G
at the instants that matter: for the stretch between two onsets T_k and
T_k+1, when the fingers of group k have reached key bottom (sound-generate),
standing for the stretch, and, when the keys of group k are still rising as
those of group k+1 go down, the middle of that overlap, standing for the
overlap.  The last group is sampled once, for the time until its keys are
released.  Extending a state by one group needs only the
hand's state at the end of its prefix (each finger's latest touch plan), so
the search pays for the new stretch alone.

Pose solutions are cached by the shape of their contact configuration (which
digits are on or flying to which points, rounded to :data:`TARGET_GRID`, with x
taken from the first non-idle digit's target): G does not depend on where along
the keyboard the hand is, so a configuration is solved once, moved to x = 0,
and the pose moved back to every place the same shape recurs.  Solves start
from a relaxed hand over the targets, so equal shapes cost the same wherever
they occur.  The left hand plays on the mirrored keyboard with the right-hand
model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from pianofinger.arithmetic import weighted_sum
from pianofinger.evaluator.costs import COST_TERMS, N_POSE_TERMS
from pianofinger.evaluator.objective import wrist_displacement
from pianofinger.evaluator.params import ModelParams
from pianofinger.evaluator.pose import PoseSolution, PoseSolver
from pianofinger.evaluator.pose_cache import PoseCache, shared_pose_cache
from pianofinger.evaluator.range_position import RANGE_CLASSES, range_class, range_contexts
from pianofinger.evaluator.spans import flat_pair_spans, overspread_pair
from pianofinger.evaluator.states import IDLE, PUSH, SOUND, TOUCH_STATES, InfeasibleTouch, TouchPlan, plan_touch
from pianofinger.evaluator.succession import (
    CHORD_CLASSES,
    SKIP_CLASSES,
    SUCCESSION_CLASSES,
    chord_classes,
    skip_class,
    succession_class,
)
from pianofinger.hand import HandModel
from pianofinger.keyboard import key_center_x
from pianofinger.timeline import group_members
from pianofinger.touches import Hand, Touch, pitch_name

#: Grid (m) to which fingertip targets are rounded for solving and caching poses.
TARGET_GRID = 2.5e-4

#: The terms a step pays as prices of its fingers (:meth:`PassageEvaluator.priced_terms`).
PRICED_TERMS = ("chord_shape", "range_position", "succession", "skip_succession")
_CHORD, _RANGE, _SUCCESSION, _SKIP = (COST_TERMS[name].index for name in PRICED_TERMS)


@dataclass(frozen=True, slots=True)
class HandState:
    """The hand after the first ``groups`` onset groups.

    ``plans`` holds each finger's latest touch plan; ``last_sample`` the time (s),
    wrist pose (6,) and configuration key of the last sampled instant, for the
    hand-motion term.
    """

    groups: int
    plans: tuple[TouchPlan | None, ...]
    last_sample: tuple[float, np.ndarray, tuple] | None = None


@dataclass(frozen=True, slots=True)
class Step:
    """Result of extending a state by one group (or of finishing the passage).

    ``cost`` is the integral of G over the new stretch; ``terms`` the weighted
    integral of each term; ``reason`` says why the extension is infeasible
    (then ``state`` is None and ``cost`` infinite); ``samples`` the sampled
    (time, G) pairs; ``plans`` the touch plans of the stretch as they now stand
    (earlier touches may have had their release moved).  ``raw`` holds the
    unweighted integral of each term and ``touch_time`` the time (s) each digit,
    thumb first, spends touching a key over the sampled stretch: what the cost
    is linear in, for learning the weights (:mod:`pianofinger.learning`);
    ``succession`` the class of the finger succession into a single note from a
    single note before it (:mod:`~pianofinger.evaluator.succession`), else None.
    """

    state: HandState | None
    cost: float
    terms: np.ndarray
    reason: str | None = None
    samples: tuple[tuple[float, float], ...] = ()
    plans: tuple[TouchPlan, ...] = ()
    raw: np.ndarray | None = None
    touch_time: np.ndarray | None = None
    succession: int | None = None


@dataclass(frozen=True, slots=True)
class PendingStep:
    """A step worked out up to its poses (:meth:`PassageEvaluator.prepare`).

    ``state`` is the next state but for the wrist of its last sample (None): its
    merge key and number of groups are already final.  ``known`` (a lower bound of
    the step's cost) is what needs no new pose: the prices and lost legato in
    ``extra``, the poses of the samples the cache holds and the weak-finger time of
    the others; the hand-motion term and the other samples' pose terms, never
    negative, are left out (minus infinity if some cost weight is negative).
    ``plans`` are the touch plans the stretch is integrated over and ``samples`` the
    (time s, configuration, weight s) triples of its sampled instants.
    """

    before: HandState
    state: HandState
    known: float
    plans: list
    samples: list
    extra: np.ndarray
    succession: int | None


@dataclass(frozen=True, slots=True)
class Configuration:
    """What the pose optimisation is given at one instant: targets of the non-idle digits.

    ``key`` is its hashable identity: each non-idle digit, its kind of state and
    its target in cells of :data:`TARGET_GRID`.  ``shape`` is the same with x
    counted from ``shift`` (m), the first non-idle digit's target x: the key of
    the pose cache, equal for configurations that differ only by a move along
    the keyboard.  Unless ``rounded`` is false, targets are on the grid.
    """

    targets: np.ndarray
    nonidle: np.ndarray
    touching: np.ndarray
    hard: np.ndarray
    states: tuple[int, ...]
    key: tuple
    shape: tuple
    shift: float
    #: the targets moved along x by ``-shift`` (m): the shape at x = 0, what the pose is solved for
    shape_targets: np.ndarray


def configuration_at(t: float, plans, rounded: bool = True) -> Configuration:
    """The non-idle digits, their states and fingertip targets at time ``t`` (s)."""
    states = [IDLE] * 5
    tips: list = [None] * 5
    for plan in plans:
        state = plan.state_at(t)
        if state == IDLE:
            continue
        digit = plan.finger - 1
        if states[digit] != IDLE:
            continue  # the earlier plan still holds the finger
        states[digit] = state
        tips[digit] = plan.tip_in(state, t)
    playing = [d for d in range(5) if states[d] != IDLE]
    cells = {d: tuple(round(v / TARGET_GRID) for v in tips[d]) for d in playing}
    origin = cells[playing[0]][0] if playing else 0
    kinds = {d: (states[d] in TOUCH_STATES) + (states[d] in (PUSH, SOUND)) for d in playing}
    key = tuple((d, kinds[d], cells[d]) for d in playing)
    shape = tuple((d, kinds[d], (cells[d][0] - origin, cells[d][1], cells[d][2])) for d in playing)
    targets = np.zeros((5, 3))
    shape_targets = np.zeros((5, 3))
    for d, _, cell in shape:
        shape_targets[d] = cell
        targets[d] = cells[d] if rounded else tips[d]
    shape_targets *= TARGET_GRID
    if rounded:
        targets *= TARGET_GRID
    nonidle = np.array([s != IDLE for s in states])
    touching = np.array([s in TOUCH_STATES for s in states])
    hard = np.array([s in (PUSH, SOUND) for s in states])
    return Configuration(targets, nonidle, touching, hard, tuple(states), key, shape, origin * TARGET_GRID,
                         shape_targets)


class PassageEvaluator:
    """Incremental evaluation of fingerings of one hand's touches.

    Parameters
    ----------
    touches : sequence of Touch
        One hand's touches (``check_touches`` order).
    hand : Hand
        Which hand plays them (the left is mirrored).
    model : HandModel
    params : ModelParams
    cache : PoseCache, optional
        Pose solutions to share between evaluators of the same model and
        parameters (either hand); by default the process's shared cache.
    looser : ModelParams, optional
        ``params`` with a looser ``pose_ftol``, whose poses (the process's shared
        cache of them) were solved first: a shape solved there is solved here by
        continuing those Powell runs, which gives the same poses for fewer evaluations.
    keep_runs : bool
        Keep the end states of the Powell runs with the poses in the cache, for an
        evaluator given these parameters as its ``looser`` to continue (1-3 kB a pose).
    """

    def __init__(self, touches, hand: Hand, model: HandModel, params: ModelParams, cache: PoseCache | None = None,
                 looser: ModelParams | None = None, keep_runs: bool = False):
        self.hand = hand
        self.mirrored = hand is Hand.LEFT
        self.params = params
        self.solver = PoseSolver(model, params)
        #: flat span (m) of every pair of digits, the widest chord they may play
        self.spans = flat_pair_spans(model)
        self.groups: list[tuple[Touch, ...]] = group_members(touches)
        self.onsets = [group[0].start for group in self.groups]
        self.cache = shared_pose_cache(model, params) if cache is None else cache
        self.keep_runs = keep_runs
        self.looser_cache = None
        if looser is not None:
            if looser.pose_ftol < params.pose_ftol or replace(looser, pose_ftol=params.pose_ftol) != params:
                raise ValueError("looser must be these parameters with a looser pose_ftol")
            self.looser_cache = shared_pose_cache(model, looser)
        self.succession_prices = np.array([params.succession_prices.get(name, 0.0) for name in SUCCESSION_CLASSES])
        self.chord_prices = np.array([params.chord_prices.get(name, 0.0) for name in CHORD_CLASSES])
        self.skip_prices = np.array([params.skip_prices.get(name, 0.0) for name in SKIP_CLASSES])
        self.range_prices = np.array([params.range_prices.get(name, 0.0) for name in RANGE_CLASSES])
        #: each note's place among the notes around it (range_position), per group in pitch order
        self.range_contexts = range_contexts([[t.pitch for t in group] for group in self.groups], self.mirrored)
        #: touches struck alone, whose lost legato is the line's (legato_break) and not a chord's
        self._single_notes = {group[0].index for group in self.groups if len(group) == 1}
        #: whether no cost weight is negative: then a step's known part, and the prices of the
        #: groups ahead, are lower bounds of its cost (no other term can lower it)
        self.nonnegative = bool((self.solver.cost_weights >= 0).all())
        self.solves = 0
        self.lookups = 0

    def start(self) -> HandState:
        """The hand before its first touch."""
        return HandState(groups=0, plans=(None,) * 5)

    def shape_pose(self, config: Configuration) -> PoseSolution:
        """The optimised pose of a configuration's shape, at x = 0: solved the first time the
        shape is seen, from the cache after that."""
        self.lookups += 1
        solution = self.cache.get(config.shape)
        if solution is None:
            earlier = self.looser_cache.get(config.shape) if self.looser_cache is not None else None
            solution = self.solver.solve(config.shape_targets, config.nonidle, config.touching, config.hard,
                                         resume=earlier.runs if earlier is not None else None,
                                         keep_runs=self.keep_runs)
            self.cache.put(config.shape, solution)
            self.solves += 1
        return solution

    def extend(self, state: HandState, fingers) -> Step:
        """Play the next onset group with ``fingers`` (one per touch, low to high pitch)."""
        step = self.prepare(state, fingers)
        return step if isinstance(step, Step) else self.complete(step)

    def prepare(self, state: HandState, fingers) -> Step | PendingStep:
        """:meth:`extend` up to the poses: the touch plans, the sampled configurations and the
        prices of the step, and a lower bound of its cost (:class:`PendingStep`), or the
        whole ``Step`` when it needs no pose (the first group) or is infeasible already."""
        k = state.groups
        group = self.groups[k]
        if len(fingers) != len(group):
            raise ValueError(f"Expected {len(group)} fingers for group {k}, got {len(fingers)}")
        if len(set(fingers)) != len(fingers):
            return _infeasible(f"one finger on two simultaneous keys at {_where(group[0])}")
        pair = overspread_pair([t.pitch for t in group], fingers, self.spans)
        if pair is not None:
            return _infeasible(self._overspread(group, fingers, *pair))
        plans = list(state.plans)
        earliest = self.onsets[k - 1] if k > 0 else group[0].start - 1.0
        held = [p for p in plans if p is not None and p.state_at(group[0].start) in TOUCH_STATES]
        previous_plans = list(plans)
        legato_lost = {"legato_break": 0.0, "chord_legato_break": 0.0}
        try:
            for touch, finger in zip(group, fingers):
                crossing = _crosses(finger, touch.pitch, held, self.mirrored)
                plan, changed = plan_touch(
                    touch, finger, plans[finger - 1], earliest, crossing, self.params, self.mirrored
                )
                if changed is not None:
                    old = previous_plans[finger - 1]
                    line = len(group) == 1 and old.index in self._single_notes
                    legato_lost["legato_break" if line else "chord_legato_break"] += (
                        old.liaison * (old.t_pull - changed.t_pull))
                    previous_plans[finger - 1] = changed
                plans[finger - 1] = plan
        except InfeasibleTouch as err:
            return _infeasible(f"{err} at {_where(group[0])}")
        new_state = HandState(groups=k + 1, plans=tuple(plans))
        extra, succession = self.priced_terms(k, fingers, *self.succession_fingers(state))
        if k == 0:
            terms = self.solver.cost_weights * extra
            return Step(new_state, float(terms.sum()), terms, plans=tuple(p for p in plans if p), raw=extra,
                        touch_time=np.zeros(5))
        for name, lost in legato_lost.items():
            extra[COST_TERMS[name].index] = lost
        window = [p for p in previous_plans if p is not None] + [plans[f - 1] for f in fingers]
        samples = [(t, configuration_at(t, window), weight) for t, weight in self._stretch_samples(k, previous_plans)]
        last_t, last_config, _ = samples[-1]
        stand_in = HandState(new_state.groups, new_state.plans, (last_t, None, last_config.key))
        known = self._known_cost(extra, samples) if self.nonnegative else -math.inf
        return PendingStep(state, stand_in, known, window, samples, extra, succession)

    def complete(self, pending: PendingStep) -> Step:
        """Solve the poses of a prepared step and integrate its cost."""
        group = self.groups[pending.before.groups]
        return self._integrate(pending.before, pending.state, pending.plans, pending.samples, group, pending.extra,
                               pending.succession)

    def _known_cost(self, extra: np.ndarray, samples) -> float:
        """The part of a step's cost that needs no new pose (:attr:`PendingStep.known`)."""
        known = float(weighted_sum(self.solver.cost_weights, extra))
        for _, config, weight in samples:
            solution = self.cache.get(config.shape)
            if solution is not None:
                known += weight * self.solver.cost_rate(solution)
            else:
                known += weight * self.solver.touch_rate(config.touching)
        return known

    def finish(self, state: HandState) -> Step:
        """Integrate the last stretch: from the last onset until its keys are released."""
        k = state.groups - 1
        plans = [p for p in state.plans if p is not None]
        last = [p for p in plans if p.index in self._indices(k)]
        landed = max(p.t_sound for p in last)
        released = max(t.end for t in self.groups[k])
        t = min(landed, released)
        samples = [(t, configuration_at(t, plans), released - self.onsets[k])]
        return self._integrate(state, state, plans, samples, self.groups[k], np.zeros_like(self.solver.weights))

    def priced_terms(self, k: int, fingers, two_back: int | None, finger_before: int | None):
        """The priced terms (raw, in :data:`COST_TERMS` order; the rest 0) of placing group ``k``
        with ``fingers``: its chord and range prices, and its succession and skip prices from
        ``finger_before`` on the last group and ``two_back`` on the one before (None where no
        such price applies, as :meth:`succession_fingers` gives them); and the succession
        class (or None)."""
        extra = np.zeros_like(self.solver.weights)
        extra[_CHORD], extra[_RANGE] = self.group_prices(k, fingers)
        succession = None
        if finger_before is not None:
            succession, extra[_SUCCESSION] = self.succession_price(k, finger_before, fingers[0])
        if two_back is not None:
            extra[_SKIP] = self.skip_price(k, two_back, fingers[0])
        return extra, succession

    def group_prices(self, k: int, fingers) -> tuple[float, float]:
        """The chord and range prices (raw) of group ``k`` played with ``fingers``."""
        pitches = [t.pitch for t in self.groups[k]]
        chord = self.chord_prices[list(chord_classes(fingers, pitches, self.mirrored))].sum()
        places = self.range_prices[[range_class(f, c) for f, c in zip(fingers, self.range_contexts[k])]].sum()
        return float(chord), float(places)

    def succession_price(self, k: int, finger_before: int, finger: int) -> tuple[int, float]:
        """The class and price (raw) of the succession into single note ``k`` played by
        ``finger`` from the single note before it played by ``finger_before``."""
        succession = succession_class(finger_before, self.groups[k - 1][0].pitch, finger, self.groups[k][0].pitch,
                                      self.mirrored)
        return succession, float(self.succession_prices[succession])

    def skip_price(self, k: int, two_back: int, finger: int) -> float:
        """The skip price (raw) of single note ``k`` played by ``finger`` when the single note
        two before it was played by ``two_back``."""
        return float(self.skip_prices[skip_class(two_back, self.groups[k - 2][0].pitch, finger,
                                                 self.groups[k][0].pitch, self.mirrored)])

    def price_links(self, k: int) -> tuple[bool, bool]:
        """Whether placing group ``k`` pays a skip price (on the finger two groups back) and a
        succession price (on the last group's): when those groups and group ``k`` are single
        notes."""
        def single(j: int) -> bool:
            return 0 <= j < len(self.groups) and len(self.groups[j]) == 1

        succession = k >= 1 and single(k) and single(k - 1)
        return succession and k >= 2 and single(k - 2), succession

    def succession_fingers(self, state: HandState) -> tuple[int | None, int | None]:
        """The fingers the next step's succession and skip prices depend on: on the group two
        back, when it, the last group and the next are single notes, and on the last group,
        when it and the next are single notes (each None otherwise)."""
        k = state.groups
        skip, succession = self.price_links(k)
        if not succession:
            return None, None
        last = self._finger_on(state, self.groups[k - 1][0].index)
        if not skip:
            return None, last
        # a finger keeps its latest plan, so the note two back has none left only if the last
        # note was played by the same finger
        return self._finger_on(state, self.groups[k - 2][0].index) or last, last

    @staticmethod
    def _finger_on(state: HandState, index: int) -> int | None:
        """The finger whose latest plan is touch ``index``, if any."""
        return next((p.finger for p in state.plans if p is not None and p.index == index), None)

    def _stretch_samples(self, k: int, previous_plans) -> list[tuple[float, float]]:
        """Sampled instants (s) and their weights (s) for the stretch from onset k-1 to onset k.

        One instant when group k-1 has reached key bottom stands for the
        stretch less the overlap; one at the middle of the overlap, when the
        keys of group k-1 rise while those of group k go down, for the overlap.
        """
        begin, end = self.onsets[k - 1], self.onsets[k]
        stretch = end - begin
        last_group = self._indices(k - 1)
        old = [p for p in previous_plans if p is not None and p.index in last_group]
        landed = min(max(p.t_sound for p in old), begin + 0.5 * stretch)
        releasing = [p.t_postfly for p in previous_plans if p is not None and p.state_at(end) in TOUCH_STATES]
        overlap = min(max(releasing, default=end) - end, 0.5 * stretch)
        if overlap <= 0.0:
            return [(landed, stretch)]
        return [(landed, stretch - overlap), (end + 0.5 * overlap, overlap)]

    def _indices(self, k: int) -> set[int]:
        return {t.index for t in self.groups[k]}

    def _integrate(self, before: HandState, after: HandState, plans, samples, group, raw: np.ndarray,
                   succession: int | None = None) -> Step:
        """Sum G over ``samples`` ((time, configuration, weight) triples, in s) and the terms of the
        wrist's path."""
        n = N_POSE_TERMS
        motion = COST_TERMS["hand_motion"].index
        last = before.last_sample
        seen = []
        touch_time = np.zeros(5)
        for t, config, weight in samples:
            solution = self.shape_pose(config)
            if solution.residual > self.params.reach_tolerance:
                return _infeasible(self._unreachable(config, solution, group))
            raw[:n] += weight * solution.terms
            touch_time[config.touching] += weight
            wrist = solution.wrist.copy()
            wrist[0] += config.shift  # the shape's pose moved to the configuration's place
            if last is not None and t > last[0]:
                raw[motion] += wrist_displacement(wrist, last[1]) / max(t - last[0], 1e-3)
            last = (t, wrist, config.key)
            seen.append((t, self.solver.cost_rate(solution)))
        terms = self.solver.cost_weights * raw
        state = HandState(after.groups, after.plans, last)
        return Step(state, float(terms.sum()), terms, None, tuple(seen), tuple(plans), raw, touch_time, succession)

    def _unreachable(self, config: Configuration, solution: PoseSolution, group) -> str:
        digits = [d + 1 for d in range(5) if config.hard[d]]
        short = solution.residual * 1000
        what = "key out of reach" if len(digits) == 1 else f"span too wide for fingers {digits}"
        return f"{what} ({short:.1f} mm short) at {_where(group[0])}"

    def _overspread(self, group, fingers, a: int, b: int) -> str:
        low, high = group[a], group[b]
        apart = abs(key_center_x(high.pitch) - key_center_x(low.pitch)) * 1000
        flat = self.spans[fingers[a] - 1, fingers[b] - 1] * 1000
        pair = sorted((fingers[a], fingers[b]))
        return (f"span too wide for fingers {pair} ({pitch_name(low.pitch)} to {pitch_name(high.pitch)}: "
                f"{apart:.0f} mm between key centres, flat span {flat:.0f} mm) at {_where(group[0])}")


def _where(touch: Touch) -> str:
    measure = f"measure {touch.measure}, " if touch.measure is not None else ""
    return f"{measure}{pitch_name(touch.pitch)} at {touch.start:.3f} s"


def _infeasible(reason: str) -> Step:
    return Step(None, float("inf"), np.zeros(0), reason)


def _crosses(finger: int, pitch: int, held: list[TouchPlan], mirrored: bool) -> bool:
    """Whether ``finger`` landing on ``pitch`` passes over a finger that is holding a key.

    In the right hand finger order follows pitch; in the left it is reversed.
    A thumb passes under the others, so its arc is never raised.
    """
    if finger == 1:
        return False
    for plan in held:
        if plan.finger == finger or plan.pitch == pitch:
            continue
        lower_finger = plan.finger < finger
        lower_pitch = plan.pitch > pitch if mirrored else plan.pitch < pitch
        if lower_finger != lower_pitch:
            return True
    return False
