"""Inverse kinematics of one digit (compiled with numba): the posture that puts its tip on a target.

Fingers 2-5 in closed form (their abduction and flexion axes meet at the MCP
and DIP is tied to PIP, so the solution is unique and needs no start; 0.7 us
a finger against 1.9 us by Newton-Raphson); the thumb, whose coupled MCP
abduction takes the tip out of one plane, by Newton-Raphson on two equations
in its abduction and MCP flexion (the CMC flexion then follows in closed
form), and where that finds no answer within the joint limits by
Newton-Raphson on the 3x3 system with an active set.  Frames and postures as
in :mod:`pianofinger.evaluator.kinematics`.
"""

from __future__ import annotations

import numba
import numpy as np

from pianofinger.evaluator.kinematics import digit_arguments, digit_base, chain_jacobian, chain
from pianofinger.hand import HandModel

#: Inverse kinematics converges when the fingertip is this close to its target (m).
IK_TOLERANCE = 1e-6
#: Newton-Raphson iterations before the inverse kinematics gives up.
IK_MAX_ITERATIONS = 20
#: A Newton solve that ends closer than this (m) but not on its target stopped in a local
#: minimum near a joint limit and is tried once more from the straight digit.
IK_NEAR_MISS = 0.02
#: Newton-Raphson iterations of the thumb's two-unknown system before the three-joint one takes over.
THUMB_ITERATIONS = 12

_jit = numba.njit(cache=True, fastmath=False)


@_jit
def _damped_step(jac, error, free, step, a, b):
    """Solve (Jf^T Jf + eps I) step = Jf^T error over the free columns (3x3, closed form);
    ``a`` (3, 3) and ``b`` (3,) are scratch."""
    for i in range(3):
        for j in range(3):
            if free[i] and free[j]:
                a[i, j] = jac[0, i] * jac[0, j] + jac[1, i] * jac[1, j] + jac[2, i] * jac[2, j]
            else:
                a[i, j] = 0.0
        a[i, i] += 1e-8 if free[i] else 1.0
        b[i] = (jac[0, i] * error[0] + jac[1, i] * error[1] + jac[2, i] * error[2]) if free[i] else 0.0
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    inv = 1.0 / det
    step[0] = inv * (c00 * b[0] + (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) * b[1] + (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) * b[2])
    step[1] = inv * (c01 * b[0] + (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) * b[1] + (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) * b[2])
    step[2] = inv * (c02 * b[0] + (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) * b[1] + (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) * b[2])


@_jit
def _newton_ik_into(origin, frame, segments, couplings, thumb, limits, target, q0, q, points, frames, jac, work):
    """Inverse kinematics of one digit in place by damped Newton-Raphson with an active set;
    arguments as :func:`ik_into`."""
    error, step, rhs = work[0], work[1], work[2]
    scratch = work[3:6]
    for i in range(3):
        q[i] = min(max(q0[i], limits[i, 0]), limits[i, 1])
    distance = np.sqrt((target[0] - origin[0]) ** 2 + (target[1] - origin[1]) ** 2 + (target[2] - origin[2]) ** 2)
    # a target beyond the straight digit cannot be reached: a few steps find the nearest pose
    iterations = IK_MAX_ITERATIONS if distance < segments[0] + segments[1] + segments[2] else 4
    for _ in range(iterations):
        chain(origin, frame, segments, couplings, thumb, q, points, frames)
        for i in range(3):
            error[i] = target[i] - points[3, i]
        residual = np.sqrt(error[0] ** 2 + error[1] ** 2 + error[2] ** 2)
        if residual < IK_TOLERANCE:
            return residual
        chain_jacobian(points, frames, couplings, thumb, jac)
        free_mask = np.ones(3, dtype=np.bool_)
        for _attempt in range(3):
            _damped_step(jac, error, free_mask, step, scratch, rhs)
            blocked = False
            for i in range(3):
                if free_mask[i] and ((q[i] <= limits[i, 0] and step[i] < 0) or (q[i] >= limits[i, 1] and step[i] > 0)):
                    free_mask[i] = False
                    blocked = True
            if not blocked:
                break
        norm = np.sqrt(step[0] ** 2 + step[1] ** 2 + step[2] ** 2)
        scale = 0.5 / norm if norm > 0.5 else 1.0
        moved = 0.0
        for i in range(3):
            new = min(max(q[i] + scale * step[i], limits[i, 0]), limits[i, 1])
            moved += (new - q[i]) ** 2
            q[i] = new
        if moved < 1e-24:
            break
    chain(origin, frame, segments, couplings, thumb, q, points, frames)
    for i in range(3):
        error[i] = target[i] - points[3, i]
    return np.sqrt(error[0] ** 2 + error[1] ** 2 + error[2] ** 2)


@_jit
def _curled_tip(segments, ratio, flex):
    """A finger's tip relative to its MCP at PIP flexion ``flex`` (DIP = ratio * flex), in the
    plane of the finger: (along the proximal phalanx, below it), metres."""
    k = 1.0 + ratio
    along = segments[0] + segments[1] * np.cos(flex) + segments[2] * np.cos(k * flex)
    below = segments[1] * np.sin(flex) + segments[2] * np.sin(k * flex)
    return along, below


@_jit
def _curled_reach(segments, ratio, flex):
    """Distance (m) from a finger's MCP to its tip at PIP flexion ``flex``, and its derivative
    with respect to ``flex``."""
    k = 1.0 + ratio
    along, below = _curled_tip(segments, ratio, flex)
    reach = np.sqrt(along * along + below * below)
    d_along = -segments[1] * np.sin(flex) - k * segments[2] * np.sin(k * flex)
    d_below = segments[1] * np.cos(flex) + k * segments[2] * np.cos(k * flex)
    return reach, (along * d_along + below * d_below) / reach


@_jit
def _wrapped(angle):
    """``angle`` (rad, a difference of two angles in (-pi, pi]) moved into (-pi, pi]."""
    if angle > np.pi:
        return angle - 2.0 * np.pi
    if angle <= -np.pi:
        return angle + 2.0 * np.pi
    return angle


@_jit
def _finger_ik_into(origin, frame, segments, couplings, limits, target, q, points, frames):
    """Closed-form inverse kinematics of a finger 2-5; returns False when the MCP flexion
    would leave its limits (the caller then falls back to Newton-Raphson).

    The abduction axis (the base frame's z) and the flexion axes meet at the MCP,
    so the finger lies in the plane through the MCP turned by the abduction:
    abduction = the target's azimuth about z.  With DIP tied to PIP the MCP-tip
    distance depends on the PIP flexion alone and decreases over its range
    (while PIP + DIP stay under 180 deg), so PIP is the root of one equation
    (safeguarded Newton); the MCP flexion turns the curled finger onto the
    target's direction.  A target off the plane (abduction at a limit) or
    beyond the reach range is replaced by the nearest point the finger can
    touch with the clamped joints.
    """
    ratio = couplings[0]
    dx, dy, dz = target[0] - origin[0], target[1] - origin[1], target[2] - origin[2]
    u = dx * frame[0, 0] + dy * frame[1, 0] + dz * frame[2, 0]
    v = dx * frame[0, 1] + dy * frame[1, 1] + dz * frame[2, 1]
    w = dx * frame[0, 2] + dy * frame[1, 2] + dz * frame[2, 2]
    # a tip curled back behind the MCP (v < 0) lies in the plane of the opposite azimuth
    azimuth = np.arctan2(u, v) if v >= 0.0 else np.arctan2(-u, -v)
    q[0] = min(max(azimuth, limits[0, 0]), limits[0, 1])
    forward = u * np.sin(q[0]) + v * np.cos(q[0])
    wanted = np.sqrt(forward * forward + w * w)
    low, high = limits[2, 0], limits[2, 1]
    longest, _ = _curled_reach(segments, ratio, low)
    shortest, _ = _curled_reach(segments, ratio, high)
    if wanted >= longest:
        flex = low
    elif wanted <= shortest:
        flex = high
    else:
        # reach falls from `longest` at `low` to `shortest` at `high`: start by linear interpolation
        flex = low + (high - low) * (longest - wanted) / (longest - shortest)
        for _ in range(30):
            reach, slope = _curled_reach(segments, ratio, flex)
            error = reach - wanted
            if abs(error) < 1e-10:
                break
            if error > 0.0:
                low = flex
            else:
                high = flex
            step = flex - error / slope if slope < 0.0 else 0.5 * (low + high)
            flex = step if low < step < high else 0.5 * (low + high)
    q[2] = flex
    along, below = _curled_tip(segments, ratio, flex)
    mcp = _wrapped(np.arctan2(-w, forward) - np.arctan2(below, along))
    if mcp < limits[1, 0] - 1e-9 or mcp > limits[1, 1] + 1e-9:
        return False
    q[1] = min(max(mcp, limits[1, 0]), limits[1, 1])
    chain(origin, frame, segments, couplings, False, q, points, frames)
    return True


@_jit
def _sinc(x):
    """sin(x) / x, 1 at 0."""
    return np.sin(x) / x if abs(x) > 1e-4 else 1.0 - x * x / 6.0


@_jit
def _thumb_ik_into(origin, frame, segments, couplings, limits, target, q0, q, points, frames):
    """Inverse kinematics of the thumb by Newton-Raphson on two equations in two unknowns;
    returns False when it finds no answer within the joint limits (the caller then falls back
    to the Newton-Raphson of all three joints, which also handles the limits).

    In the thumb's base frame, with ``u`` the target from the CMC, the CMC flexion
    q1 turns about the x axis of the frame after the CMC abduction q0, so it changes
    neither the tip's x there nor its distance from the CMC.  The tip relative to
    the CMC before that turn is ``v = (-sin(c q0) A, s0 + cos(c q0) A, -B)``, with
    (A, B) the curl of the two distal phalanges at MCP flexion q2 (IP tied to it)
    and c the MCP-abduction coupling, so q0 and q2 solve ``x(Rz(-q0) u) = v_x`` and
    ``|u|^2 = |v|^2``; q1 is then the angle that turns v onto Rz(-q0) u about x.
    Both equations are even in q2 (a thumb bent as far back as forward reaches the
    same point), so the unknown is s = q2^2: near a straight MCP, where the thumb
    often is, the equations are then regular and Newton converges in a few steps.
    Of the two mirror roots, the one on the start's side of a straight MCP is taken
    if its CMC flexion is within the limits, else the other.
    """
    s0, s1, s2 = segments[0], segments[1], segments[2]
    ip = couplings[1]
    k = 1.0 + ip
    c = couplings[2]
    dx, dy, dz = target[0] - origin[0], target[1] - origin[1], target[2] - origin[2]
    ux = dx * frame[0, 0] + dy * frame[1, 0] + dz * frame[2, 0]
    uy = dx * frame[0, 1] + dy * frame[1, 1] + dz * frame[2, 1]
    uz = dx * frame[0, 2] + dy * frame[1, 2] + dz * frame[2, 2]
    uu = ux * ux + uy * uy + uz * uz
    if uu >= (s0 + s1 + s2) ** 2:
        return False  # beyond the straight thumb: no root
    a = q0[0]
    b = max(q0[2], 0.0)
    sq = b * b
    converged = False
    clamped = False
    for _ in range(THUMB_ITERATIONS):
        b = np.sqrt(sq)
        curl_a = s1 * np.cos(b) + s2 * np.cos(k * b)
        # d(curl_a)/d(s) and d(curl_a^2 + curl_b^2)/d(s), regular at s = 0
        da = -0.5 * (s1 * _sinc(b) + k * k * s2 * _sinc(k * b))
        dreach = -s1 * s2 * ip * ip * _sinc(ip * b)
        ca, sa, cca, sca = np.cos(a), np.sin(a), np.cos(c * a), np.sin(c * a)
        f1 = ca * ux + sa * uy + sca * curl_a
        f2 = s0 * s0 + s1 * s1 + s2 * s2 + 2.0 * s1 * s2 * np.cos(ip * b) + 2.0 * s0 * cca * curl_a - uu
        j11 = -sa * ux + ca * uy + c * cca * curl_a
        j12 = sca * da
        j21 = -2.0 * s0 * c * sca * curl_a
        j22 = dreach + 2.0 * s0 * cca * da
        det = j11 * j22 - j12 * j21
        if abs(det) < 1e-14:
            return False
        step_a = (f1 * j22 - f2 * j12) / det
        step_s = (j11 * f2 - j21 * f1) / det
        if abs(step_a) > 0.5:
            step_s *= 0.5 / abs(step_a)
            step_a = 0.5 if step_a > 0.0 else -0.5
        a -= step_a
        sq -= step_s
        if sq < 0.0:
            if clamped:
                return False  # pushed past the straight MCP twice: the target is out of reach
            clamped = True
            sq = 0.0
        if abs(step_a) < 1e-10 and abs(step_s) < 1e-12:
            converged = True
            break
    if not converged or not limits[0, 0] <= a <= limits[0, 1]:
        return False
    b = np.sqrt(sq)
    ty = -np.sin(a) * ux + np.cos(a) * uy
    first = 1.0 if q0[2] >= 0.0 else -1.0
    for sign in (first, -first):  # the root on the start's side first, then its mirror
        mcp = sign * b
        if not limits[2, 0] <= mcp <= limits[2, 1]:
            continue
        curl_a = s1 * np.cos(mcp) + s2 * np.cos(k * mcp)
        curl_b = s1 * np.sin(mcp) + s2 * np.sin(k * mcp)
        flex = _wrapped(np.arctan2(-curl_b, s0 + np.cos(c * a) * curl_a) - np.arctan2(uz, ty))
        if limits[1, 0] <= flex <= limits[1, 1]:
            q[0], q[1], q[2] = a, flex, mcp
            chain(origin, frame, segments, couplings, True, q, points, frames)
            return True
    return False


@_jit
def ik_into(origin, frame, segments, couplings, thumb, limits, target, q0, q, points, frames, jac, work, retry):
    """Inverse kinematics of one digit in place (see :func:`solve_digit_ik`).

    Fingers 2-5 are solved in closed form (:func:`_finger_ik_into`) unless their
    MCP flexion would leave its limits, the thumb on two unknowns
    (:func:`_thumb_ik_into`) unless that finds no answer within the limits;
    those cases by Newton-Raphson of the three joints from ``q0``; with
    ``retry``, once more from the straight digit when that stops within
    :data:`IK_NEAR_MISS` of the target without reaching it.
    Writes the posture into ``q`` (3,) and the joint points into ``points``
    (4, 3); ``frames`` (6, 3, 3), ``jac`` (3, 3) and ``work`` (6, 3) are
    scratch.  Returns the remaining distance to the target (m).
    """
    if thumb:
        solved = _thumb_ik_into(origin, frame, segments, couplings, limits, target, q0, q, points, frames)
    else:
        solved = limits[2, 0] >= 0.0 and _finger_ik_into(origin, frame, segments, couplings, limits, target, q,
                                                          points, frames)
    if solved:
        return np.sqrt((target[0] - points[3, 0]) ** 2 + (target[1] - points[3, 1]) ** 2 +
                       (target[2] - points[3, 2]) ** 2)
    residual = _newton_ik_into(origin, frame, segments, couplings, thumb, limits, target, q0, q, points, frames, jac,
                               work)
    if not retry or residual < IK_TOLERANCE or residual > IK_NEAR_MISS:
        return residual
    # stopped near the target at a joint limit (the box makes local minima): once more from the
    # straight digit (zero clipped into the limits), keeping the better answer
    first = q.copy()
    straight = np.minimum(np.maximum(np.zeros(3), limits[:, 0]), limits[:, 1])
    again = _newton_ik_into(origin, frame, segments, couplings, thumb, limits, target, straight, q, points, frames,
                            jac, work)
    if again < residual:
        return again
    q[:] = first
    chain(origin, frame, segments, couplings, thumb, q, points, frames)
    return residual


@_jit
def solve_digit_ik(wrist, rotation, base, base_rotation, segments, couplings, thumb, limits, target, q0):
    """Place one fingertip on ``target`` within joint limits (see :func:`ik_into`).

    The thumb (and a finger whose MCP flexion the closed form would take
    beyond its limits) is solved by Newton-Raphson on the 3x3 system: each
    step solves J dq = e (lightly damped against singularities) for the joints
    that are free; a joint at a limit that the step would push further is held
    there and the system solved again for the others (an active set).  Newton
    starts from ``q0`` (the previous solution); the closed form needs no start.

    Returns
    -------
    q : ndarray, shape (3,)
        Effective DOFs (rad), always within ``limits``.
    residual : float
        Remaining distance from the tip to the target (m); the solve failed
        when it exceeds the caller's tolerance.
    points : ndarray, shape (4, 3)
        The digit's joint points at ``q``.
    direction : ndarray, shape (3,)
        Unit vector along the distal phalanx.
    """
    origin, frame = digit_base(wrist, rotation, base, base_rotation)
    q = np.empty(3)
    points = np.empty((4, 3))
    frames = np.empty((6, 3, 3))
    residual = ik_into(origin, frame, segments, couplings, thumb, limits, target, q0, q, points, frames,
                       np.empty((3, 3)), np.empty((6, 3)), True)
    return q, residual, points, frames[5][:, 1].copy()


def joint_angles_from_target(model: HandModel, digit: int, wrist, target, q0=None):
    """Inverse kinematics of one digit: ``(q, residual)`` in rad and m, see :func:`solve_digit_ik`."""
    wrist = np.asarray(wrist, dtype=float)
    q0 = model.neutral[digit] if q0 is None else np.asarray(q0, dtype=float)
    q, residual, _, _ = solve_digit_ik(
        *digit_arguments(model, digit, wrist), model.limits[digit], np.asarray(target, dtype=float), q0
    )
    return q, residual
