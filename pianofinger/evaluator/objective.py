"""The pose cost G as a function of the pose unknowns: what Powell's method minimises.

The unknowns are the wrist pose S_W (x, y, z in m; azimuth, pitch, roll in
rad), the joints shared by the idle fingers 2-5 and those of an idle thumb:
``N_VARIABLES`` in all, of which the solver frees those that are in use.
``args`` is the tuple built by :meth:`pianofinger.evaluator.pose.PoseSolver.solve`:
(full, free, bases, base_rotations, segments, couplings, limits, nonidle,
touching, hard, targets, q_start, neutral, weights, orientation weights,
weak-finger penalties, tip clearance, key clearance, anchor, anchor_rate, memo).
``memo`` (:data:`MEMO_SIZE`) keeps the last wrist pose and what the inverse
kinematics of the non-idle digits made of it (:func:`_posture`).

When ``anchor_rate`` (1/s) is positive, G also counts the hand-motion term
for moving the wrist from the pose ``anchor`` of the previous frame, which
keeps the animated wrist continuous when the set of touching fingers changes,
and for turning the joints of the fingers on their keys away from their
previous posture ``q_start``, which keeps the wrist from moving where a small
motion would turn a held finger's joints a lot (near a straight finger, MCP
and PIP trade flexion).

"""

from __future__ import annotations

import numba
import numpy as np

from pianofinger.arithmetic import weighted_sum
from pianofinger.evaluator.costs import COST_TERMS, term_kernel
from pianofinger.evaluator.ik import ik_into
from pianofinger.evaluator.kinematics import base_into, chain, rotation_into

#: Number of unknowns before sharing: wrist 6, idle fingers 2-5 (shared) 3, idle thumb 3.
N_VARIABLES = 12
#: Floats in the memo of the last inverse kinematics: a valid flag, the wrist (6), and the
#: postures (5, 3), IK residuals (5), joint points (5, 4, 3) and tip directions (5, 3).
MEMO_SIZE = 1 + 6 + 15 + 5 + 60 + 15
#: Lever (m) at which wrist rotations count as displacement in the hand-motion term.
WRIST_LEVER = 0.05
HAND_MOTION = COST_TERMS["hand_motion"].index


@numba.njit(cache=True)
def expand(reduced, full, free):
    """Full variables (12,) from the free ones: ``full`` with ``reduced`` at indices ``free``."""
    z = full.copy()
    for i in range(free.size):
        z[free[i]] = reduced[i]
    return z


@numba.njit(cache=True)
def _posture(z, args):
    """Postures, IK residuals, points and tip directions of the hand for full variables z.

    Non-idle digits are solved by IK from the warm start ``q_start`` every
    time, so G is a pure function of z.  Their IK depends on the wrist alone,
    so when the wrist is the one of the last call (Powell moving only idle
    joints) it is read from the memo instead, which gives the same bits.  All
    scratch space is allocated once per call: at a few microseconds per call,
    allocation would dominate.
    """
    (_, _, bases, rotations, segments, couplings, limits, nonidle, _, hard, targets, q_start,
     _, _, _, _, _, _, _, _, memo) = args
    wrist = z[:6]
    remembered = memo[0] == 1.0
    for i in range(6):
        remembered = remembered and memo[1 + i] == wrist[i]
    rotation = np.empty((3, 3))
    rotation_into(wrist, rotation)
    origin = np.empty(3)
    frame = np.empty((3, 3))
    frames = np.empty((6, 3, 3))
    jac = np.empty((3, 3))
    work = np.empty((6, 3))
    postures = np.empty((5, 3))
    residuals = np.zeros(5)
    points = np.empty((5, 4, 3))
    tip_dirs = np.empty((5, 3))
    for d in range(5):
        if nonidle[d] and remembered:
            _recall(memo, d, postures, residuals, points, tip_dirs)
            continue
        thumb = d == 0
        base_into(wrist, rotation, bases[d], rotations[d], origin, frame)
        if nonidle[d]:
            # a fingertip that must be on its key is retried from a second start when it misses
            residuals[d] = ik_into(origin, frame, segments[d], couplings, thumb, limits[d], targets[d], q_start[d],
                                   postures[d], points[d], frames, jac, work, hard[d])
        else:
            first = 9 if thumb else 6
            for k in range(3):
                postures[d, k] = z[first + k]
            chain(origin, frame, segments[d], couplings, thumb, postures[d], points[d], frames)
        for k in range(3):
            tip_dirs[d, k] = frames[5, k, 1]
    if not remembered:
        _remember(memo, wrist, nonidle, postures, residuals, points, tip_dirs)
    return postures, residuals, points, tip_dirs


@numba.njit(cache=True)
def _remember(memo, wrist, nonidle, postures, residuals, points, tip_dirs):
    """Store the wrist and the non-idle digits' IK results in ``memo`` (layout: MEMO_SIZE)."""
    memo[0] = 1.0
    for i in range(6):
        memo[1 + i] = wrist[i]
    for d in range(5):
        if nonidle[d]:
            for k in range(3):
                memo[7 + 3 * d + k] = postures[d, k]
                memo[27 + 3 * d + k] = tip_dirs[d, k]
            memo[22 + d] = residuals[d]
            for j in range(4):
                for k in range(3):
                    memo[42 + 12 * d + 3 * j + k] = points[d, j, k]


@numba.njit(cache=True)
def _recall(memo, d, postures, residuals, points, tip_dirs):
    """Read digit ``d``'s IK results from ``memo`` (see :func:`_remember`)."""
    for k in range(3):
        postures[d, k] = memo[7 + 3 * d + k]
        tip_dirs[d, k] = memo[27 + 3 * d + k]
    residuals[d] = memo[22 + d]
    for j in range(4):
        for k in range(3):
            points[d, j, k] = memo[42 + 12 * d + 3 * j + k]


@numba.njit(cache=True)
def pose_terms(z, args):
    """Raw cost terms, postures, IK residuals and joint points for full variables z."""
    (_, _, _, _, _, _, _, nonidle, touching, hard, _, _, neutral, _, orient_w, weak_w, tip_clear, key_clear, _, _,
     _) = args
    postures, residuals, points, tip_dirs = _posture(z, args)
    terms = term_kernel(
        points, tip_dirs, touching, nonidle, hard, z[:6], postures, neutral, residuals, orient_w, weak_w, tip_clear, key_clear
    )
    return terms, postures, residuals, points


@numba.njit(cache=True)
def pose_objective(reduced, args):
    """G for the free variables ``reduced`` (the function Powell minimises)."""
    z = expand(reduced, args[0], args[1])
    terms, postures, _, _ = pose_terms(z, args)
    weights = args[13]
    cost = weighted_sum(weights, terms)
    if args[19] > 0.0:
        moved = wrist_displacement(z[:6], args[18]) + held_joint_displacement(postures, args[11], args[9])
        cost += weights[HAND_MOTION] * args[19] * moved
    return cost


@numba.njit(cache=True)
def held_joint_displacement(postures, previous, hard):
    """Squared displacement (m^2) of the ``hard`` digits' joints from their ``previous``
    postures (5, 3), each rotation counted at a lever of WRIST_LEVER metres."""
    total = 0.0
    for d in range(5):
        if hard[d]:
            for k in range(3):
                total += (WRIST_LEVER * (postures[d, k] - previous[d, k])) ** 2
    return total


@numba.njit(cache=True)
def wrist_displacement(wrist, previous):
    """Squared displacement (m^2) of the wrist between two poses; angles count at a lever of
    WRIST_LEVER metres."""
    total = 0.0
    for i in range(3):
        total += (wrist[i] - previous[i]) ** 2
    for i in range(3, 6):
        total += (WRIST_LEVER * (wrist[i] - previous[i])) ** 2
    return total
