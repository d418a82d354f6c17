"""The kinematic evaluation of a fingering (Kim Secs. 3-4): cost, feasibility, terms and Motion."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pianofinger.evaluator.costs import COST_TERMS, TERM_NAMES
from pianofinger.evaluator.motion import Motion, build_motion
from pianofinger.evaluator.params import DEFAULT_PARAMS, HAND_SET_PARAMS, ModelParams, load_params
from pianofinger.evaluator.passage import HandState, PassageEvaluator, Step
from pianofinger.hand import HandModel, hand_model
from pianofinger.timeline import group_members
from pianofinger.touches import Hand

__all__ = [
    "COST_TERMS",
    "DEFAULT_PARAMS",
    "Evaluation",
    "HAND_SET_PARAMS",
    "HandState",
    "ModelParams",
    "Motion",
    "PassageEvaluator",
    "Step",
    "evaluate_fingering",
    "fingers_from_groups",
    "load_params",
]


@dataclass(frozen=True, eq=False)
class Evaluation:
    """The verdict on one fingering of one hand.

    Attributes
    ----------
    cost : float
        Integral of the minimised G over the passage (inf when infeasible).
    feasible : bool
    reason : str or None
        Why not, naming the measure and key.
    terms : dict
        Weighted integral of each cost term (sums to ``cost``).
    motion : Motion or None
        The hand sampled at a frame rate, when asked for.
    solves, lookups : int
        Pose optimisations run and asked for (the rest came from the cache).
    samples : tuple of (float, float)
        The sampled instants (s) and the cost rate at each.
    failed_group : int or None
        When infeasible, the onset group (0 the first, in ``group_members`` order) the
        hand could not play after the ones before it.
    shares : tuple of float
        Each touch's share of the cost, in touch order: the cost of the stretch its onset
        group is played over, split evenly among the group's touches (the end of the
        passage goes to the last group).  Empty when infeasible.
    """

    cost: float
    feasible: bool
    reason: str | None
    terms: dict[str, float]
    motion: Motion | None = None
    solves: int = 0
    lookups: int = 0
    samples: tuple[tuple[float, float], ...] = field(default=())
    failed_group: int | None = None
    shares: tuple[float, ...] = field(default=())


def evaluate_fingering(
    touches,
    fingers,
    hand: Hand | None = None,
    model: HandModel | None = None,
    params: ModelParams | None = None,
    motion_fps: float | None = None,
    looser: ModelParams | None = None,
) -> Evaluation:
    """Simulate one hand playing ``touches`` with ``fingers`` and integrate its discomfort.

    Parameters
    ----------
    touches : sequence of Touch
        One hand's touches, as in a Piece.
    fingers : sequence of int
        A finger (1 thumb ... 5 little) for each touch, in touch order.
    hand : Hand, optional
        Defaults to the touches' own hand.
    model : HandModel, optional
        Defaults to the medium hand.
    params : ModelParams, optional
    motion_fps : float, optional
        If given, also sample the Motion at this frame rate.
    looser : ModelParams, optional
        ``params`` with a looser ``pose_ftol`` whose poses were solved first (as the
        search's are): their Powell runs are continued, not begun again; same result.

    Raises
    ------
    ValueError
        If the number of fingers does not match, or a finger is not 1-5.
    """
    touches = tuple(touches)
    fingers = tuple(int(f) for f in fingers)
    if len(fingers) != len(touches):
        raise ValueError(f"Expected {len(touches)} fingers, got {len(fingers)}")
    if any(f not in (1, 2, 3, 4, 5) for f in fingers):
        raise ValueError(f"Expected fingers 1-5, got {fingers}")
    if not touches:
        return Evaluation(0.0, True, None, dict.fromkeys(TERM_NAMES, 0.0))
    hand = hand or touches[0].hand
    evaluator = PassageEvaluator(touches, hand, model or hand_model("M"), params or DEFAULT_PARAMS, looser=looser)
    finger_of = {t.index: f for t, f in zip(touches, fingers)}
    state = evaluator.start()
    total = np.zeros(len(TERM_NAMES))
    plans = {}
    samples: list[tuple[float, float]] = []
    share_of: dict[int, float] = {}
    groups = group_members(touches)
    for k, group in enumerate(groups):
        step = evaluator.extend(state, tuple(finger_of[t.index] for t in group))
        if step.state is None:
            return _infeasible(step.reason, evaluator, k)
        total += step.terms
        samples += step.samples
        plans.update({p.index: p for p in step.plans})
        state = step.state
        share_of.update((t.index, step.cost / len(group)) for t in group)
    final = evaluator.finish(state)
    if final.state is None:
        return _infeasible(final.reason, evaluator, len(groups) - 1)
    total += final.terms
    samples += final.samples
    share_of.update((t.index, share_of[t.index] + final.cost / len(groups[-1])) for t in groups[-1])
    motion = None
    if motion_fps is not None:
        motion = build_motion(list(plans.values()), touches, evaluator.solver, hand, motion_fps)
    return Evaluation(
        cost=float(total.sum()),
        feasible=True,
        reason=None,
        terms={name: float(v) for name, v in zip(TERM_NAMES, total)},
        motion=motion,
        solves=evaluator.solves,
        lookups=evaluator.lookups,
        samples=tuple(samples),
        shares=tuple(share_of[t.index] for t in touches),
    )


def _infeasible(reason: str, evaluator: PassageEvaluator, group: int) -> Evaluation:
    return Evaluation(float("inf"), False, reason, dict.fromkeys(TERM_NAMES, 0.0), None, evaluator.solves,
                      evaluator.lookups, failed_group=group)


def fingers_from_groups(touches, groups) -> tuple[int, ...]:
    """Per-touch fingers from per-onset-group fingers (each group low to high pitch).

    Raises
    ------
    ValueError
        If the number of groups or of fingers in a group does not match the touches.
    """
    members = group_members(touches)
    if len(groups) != len(members):
        raise ValueError(f"Expected {len(members)} finger groups (one per onset), got {len(groups)}")
    finger_of = {}
    for number, (group, chosen) in enumerate(zip(members, groups), start=1):
        if len(chosen) != len(group):
            raise ValueError(f"Expected {len(group)} fingers in group {number}, got {len(chosen)}")
        finger_of.update({t.index: f for t, f in zip(group, chosen)})
    return tuple(finger_of[t.index] for t in touches)


