"""Motion: the hand sampled at a frame rate while it plays a fingering, for plots and animation.

Plots and animation only read a Motion; they never recompute physics.  Every
frame is a pose optimisation warm-started from the previous frame (Kim 4.2),
so the motion is continuous where the fingertip targets are.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace

import numpy as np

from pianofinger.evaluator.passage import configuration_at
from pianofinger.evaluator.pose import PoseSolver
from pianofinger.evaluator.states import PUSH, SOUND, STATE_NAMES, TouchPlan
from pianofinger.touches import Hand

#: Seconds shown before the first prefly and after the last touch is released.
MARGIN_S = 0.1
#: Fastest the joints of a finger that holds no key move toward their optimised
#: posture (rad/s; about 800 deg/s, near the 570-820 deg/s of a fingertip at 1 m/s on
#: a 70-100 mm lever, reference sheet G9).
FREE_JOINT_SPEED = 14.0
#: How far ahead (s) a rested finger may start its flight.
LOOKAHEAD_S = 2.0


@dataclass(frozen=True, eq=False)
class Motion:
    """The hand over time, in the keyboard frame (metres, radians, seconds).

    Attributes
    ----------
    fps : float
        Frames per second.
    hand : Hand
    touches : tuple of dict
        ``index, pitch, finger, start, end`` of every touch played.
    times : ndarray, shape (n,)
    wrist : ndarray, shape (n, 6)
        x, y, z, azimuth, pitch, roll of the wrist.
    postures : ndarray, shape (n, 5, 3)
        Effective DOFs of every digit (see :mod:`pianofinger.hand`).
    points : ndarray, shape (n, 5, 4, 3)
        Joint points of every digit; the last is the fingertip.
    states : ndarray of int, shape (n, 5)
        Finger state per frame, an index into ``STATE_NAMES``.
    cost_rate : ndarray, shape (n,)
        The integrand of the cost at each frame (per second): the pose terms with their
        cost weights, the minimised G itself when those equal the pose weights.
    couplings : ndarray, shape (3,)
        The hand's joint couplings, to expand postures into all joints.
    """

    fps: float
    hand: Hand
    touches: tuple[dict, ...]
    times: np.ndarray
    wrist: np.ndarray
    postures: np.ndarray
    points: np.ndarray
    states: np.ndarray
    cost_rate: np.ndarray
    couplings: np.ndarray

    @property
    def tips(self) -> np.ndarray:
        """Fingertip positions, shape (n, 5, 3)."""
        return self.points[:, :, 3, :]

    def joints(self, frame: int) -> list[list[float]]:
        """All joint angles of one frame (rad): thumb CMC abduction, CMC flexion, MCP
        abduction, MCP flexion, IP; fingers MCP lateral, MCP flexion, PIP, DIP."""
        dip, ip, mcp_abd = self.couplings
        q = self.postures[frame]
        thumb = [q[0, 0], q[0, 1], mcp_abd * q[0, 0], q[0, 2], ip * q[0, 2]]
        fingers = [[q[d, 0], q[d, 1], q[d, 2], dip * q[d, 2]] for d in range(1, 5)]
        return [[float(a) for a in thumb]] + [[float(a) for a in f] for f in fingers]

    def to_json(self) -> dict:
        """The documented ``--motion`` document (docs/motion.md)."""
        frames = []
        for i, t in enumerate(self.times):
            frames.append(
                {
                    "t": round(float(t), 6),
                    "wrist": [round(float(v), 6) for v in self.wrist[i]],
                    "joints": [[round(a, 6) for a in j] for j in self.joints(i)],
                    "tips": [[round(float(v), 6) for v in tip] for tip in self.tips[i]],
                    "states": [STATE_NAMES[s] for s in self.states[i]],
                    "cost": round(float(self.cost_rate[i]), 6),
                }
            )
        return {"fps": self.fps, "hand": self.hand.value, "touches": list(self.touches), "frames": frames}

    def write_json(self, path) -> None:
        """Write :meth:`to_json` to ``path``."""
        with open(path, "w", encoding="utf-8") as handle:
            json.dump(self.to_json(), handle)


def _mirror(points: np.ndarray, wrist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reflect right-hand-model results into the left hand's true coordinates (x -> -x)."""
    points = points.copy()
    points[..., 0] *= -1.0
    wrist = wrist.copy()
    wrist[:, 0] *= -1.0
    wrist[:, 3] *= -1.0
    wrist[:, 5] *= -1.0
    return points, wrist


def build_motion(plans: list[TouchPlan], touches, solver: PoseSolver, hand: Hand, fps: float = 60.0) -> Motion:
    """Sample the hand at ``fps`` frames per second while it plays ``plans``.

    ``touches`` are the touches the plans belong to (for their timing).  Two
    things follow the paper more closely here than the search's sampled
    integral can: a finger that rests before its next touch starts its prefly
    from where its tip actually is, when the time left at the fingertip speed
    just covers the distance (Kim, Table 1); and an idle finger moves toward
    its optimised posture no faster than :data:`FREE_JOINT_SPEED` while it
    holds no key (push, sound-generate), so the switch to the shared idle
    angles, or a flight near a joint limit, does not make it jump; the same
    limit applied backwards in time makes a flying finger set off early enough
    to reach the posture it lands with.  Its tip then leaves the planned path
    for a few frames, which the Motion shows as it is.
    """
    if not plans:
        raise ValueError("Expected at least one touch plan")
    params = solver.params
    begin = min(p.t_prefly for p in plans) - MARGIN_S
    end = max(p.t_idle for p in plans) + MARGIN_S
    times = begin + np.arange(int(np.floor((end - begin) * fps)) + 1) / fps
    ordered = sorted(plans, key=lambda p: p.t_push)
    n = len(times)
    wrist = np.empty((n, 6))
    postures = np.empty((n, 5, 3))
    points = np.empty((n, 5, 4, 3))
    states = np.zeros((n, 5), dtype=np.int64)
    cost_rate = np.empty(n)
    first = configuration_at(ordered[0].t_push, ordered[:1], rounded=False)
    settled = solver.solve(first.targets, first.nonidle, first.touching, first.hard)
    start, postures_start = settled.variables, settled.postures  # the hand waits over its first key
    tips = settled.points[:, 3, :].copy()
    launched: dict[int, TouchPlan] = {}
    max_step = FREE_JOINT_SPEED / fps
    for i, t in enumerate(times):
        active = _active_plans(float(t), ordered, launched, tips, params.tip_speed)
        config = configuration_at(float(t), active, rounded=False)
        solution = solver.solve(
            config.targets, config.nonidle, config.touching, config.hard, start, postures_start, anchor_rate=fps
        )
        start, postures_start = solution.variables, solution.postures
        shown = solution.postures.copy()
        if i > 0:
            for d in np.flatnonzero(~config.hard):
                shown[d] = postures[i - 1, d] + np.clip(shown[d] - postures[i - 1, d], -max_step, max_step)
        wrist[i], postures[i] = solution.wrist, shown
        points[i] = solver.hand_points(solution.wrist, shown)
        tips = points[i, :, 3, :]
        states[i] = config.states
        cost_rate[i] = solver.cost_rate(solution)
    _arrive_in_time(postures, points, wrist, states, max_step, solver)
    if hand is Hand.LEFT:
        points, wrist = _mirror(points, wrist)
    by_index = {t.index: t for t in touches}
    played = tuple(
        {"index": p.index, "pitch": p.pitch, "finger": p.finger, "start": by_index[p.index].start,
         "end": by_index[p.index].end}
        for p in sorted(plans, key=lambda p: p.index)
    )
    return Motion(fps, hand, played, times, wrist, postures, points, states, cost_rate, solver.model.couplings)


def _arrive_in_time(postures, points, wrist, states, max_step: float, solver: PoseSolver) -> None:
    """Rate-limit the free digits backwards in time too, in place, so a lagging finger sets
    off early enough to reach the posture it lands with (push, sound-generate) without a
    jump; the frames where a digit holds its key are left as solved."""
    hard = np.isin(states, (PUSH, SOUND))
    for i in range(len(postures) - 2, -1, -1):
        free = np.flatnonzero(~hard[i])
        if free.size == 0:
            continue
        limited = postures[i + 1, free] + np.clip(postures[i, free] - postures[i + 1, free], -max_step, max_step)
        if np.array_equal(limited, postures[i, free]):
            continue
        postures[i, free] = limited
        points[i] = solver.hand_points(wrist[i], postures[i])


def _active_plans(t: float, ordered: list[TouchPlan], launched: dict, tips: np.ndarray, speed: float):
    """Plans under way at ``t``; a rested finger is launched from its tip once the time
    left at the fingertip speed just covers the distance to its key."""
    active = []
    for plan in ordered:
        if plan.index in launched:
            plan = launched[plan.index]
        elif plan.rested and t < plan.t_push:
            if plan.t_push - t > LOOKAHEAD_S:
                break
            tip = tips[plan.finger - 1]
            distance = math.dist(plan.key_point, tip)
            busy = any(p.finger == plan.finger for p in active)
            if (plan.t_push - t) * speed > distance or busy:
                continue
            plan = replace(plan, start_point=tuple(float(v) for v in tip), t_prefly=t)
            launched[plan.index] = plan
        if plan.t_prefly <= t < plan.t_idle:
            active.append(plan)
    return active
