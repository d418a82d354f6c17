"""Forward kinematics of the hand's digits (compiled with numba).

A wrist pose is ``(x, y, z, azimuth, pitch, roll)``: the wrist joint centre in
the keyboard frame (m) and the hand's orientation ``Rz(azimuth) Rx(pitch)
Ry(roll)`` (rad).  A digit's posture is its three effective DOFs ``q``
(see :mod:`pianofinger.hand`).  Each digit is a chain of four points: its
first joint (thumb CMC, finger MCP), the next two joints, and the fingertip.
The inverse kinematics is in :mod:`pianofinger.evaluator.ik`.
"""

from __future__ import annotations

import numba
import numpy as np

from pianofinger.hand import HandModel

_jit = numba.njit(cache=True, fastmath=False)


@_jit
def _turn_z(frame, angle, out):
    """out = frame @ Rz(angle), by columns (no temporaries)."""
    c, s = np.cos(angle), np.sin(angle)
    for i in range(3):
        a, b = frame[i, 0], frame[i, 1]
        out[i, 0] = c * a + s * b
        out[i, 1] = -s * a + c * b
        out[i, 2] = frame[i, 2]


@_jit
def _turn_x(frame, angle, out):
    """out = frame @ Rx(angle), by columns."""
    c, s = np.cos(angle), np.sin(angle)
    for i in range(3):
        a, b = frame[i, 1], frame[i, 2]
        out[i, 0] = frame[i, 0]
        out[i, 1] = c * a + s * b
        out[i, 2] = -s * a + c * b


@_jit
def rotation_into(wrist, out):
    """Fill ``out`` (3, 3) with the hand's orientation Rz(azimuth) Rx(pitch) Ry(roll) for a wrist pose."""
    ca, sa = np.cos(wrist[3]), np.sin(wrist[3])
    cb, sb = np.cos(wrist[4]), np.sin(wrist[4])
    cc, sc = np.cos(wrist[5]), np.sin(wrist[5])
    # columns of Rz Rx, then the roll about its y axis
    m0 = (ca, sa, 0.0)
    m1 = (-sa * cb, ca * cb, sb)
    m2 = (sa * sb, -ca * sb, cb)
    for i in range(3):
        out[i, 0] = m0[i] * cc - m2[i] * sc
        out[i, 1] = m1[i]
        out[i, 2] = m0[i] * sc + m2[i] * cc


@_jit
def wrist_rotation(wrist):
    """Return the hand's orientation Rz(azimuth) Rx(pitch) Ry(roll), shape (3, 3), for a wrist pose (6,)."""
    out = np.empty((3, 3))
    rotation_into(wrist, out)
    return out


@_jit
def _advance(point, frame, length, out):
    """out = point + length * (y axis of frame)."""
    for i in range(3):
        out[i] = point[i] + length * frame[i, 1]


@_jit
def chain(origin, frame, segments, couplings, thumb, q, points, frames):
    """Fill ``points`` (4, 3) with the joint points of one digit and ``frames`` (6, 3, 3) with
    its successive joint frames: base, after lateral, after first flexion, (thumb: after MCP
    abduction), after second flexion, distal."""
    frames[0] = frame
    points[0] = origin
    _turn_z(frames[0], q[0] if thumb else -q[0], frames[1])
    _turn_x(frames[1], -q[1], frames[2])
    _advance(points[0], frames[2], segments[0], points[1])
    if thumb:
        _turn_z(frames[2], couplings[2] * q[0], frames[3])
        ratio = couplings[1]
    else:
        frames[3] = frames[2]
        ratio = couplings[0]
    _turn_x(frames[3], -q[2], frames[4])
    _advance(points[1], frames[4], segments[1], points[2])
    _turn_x(frames[4], -ratio * q[2], frames[5])
    _advance(points[2], frames[5], segments[2], points[3])


@_jit
def base_into(wrist, rotation, base, base_rotation, origin, frame):
    """Fill ``origin`` (3,) and ``frame`` (3, 3): a digit's first joint in the keyboard frame."""
    for i in range(3):
        origin[i] = wrist[i] + rotation[i, 0] * base[0] + rotation[i, 1] * base[1] + rotation[i, 2] * base[2]
        for j in range(3):
            frame[i, j] = rotation[i, 0] * base_rotation[0, j] + rotation[i, 1] * base_rotation[1, j] + \
                rotation[i, 2] * base_rotation[2, j]


@_jit
def digit_base(wrist, rotation, base, base_rotation):
    origin = np.empty(3)
    frame = np.empty((3, 3))
    base_into(wrist, rotation, base, base_rotation, origin, frame)
    return origin, frame


@_jit
def digit_pose(wrist, rotation, base, base_rotation, segments, couplings, thumb, q):
    """Joint points (4, 3) of one digit in the keyboard frame, and the unit vector along its
    distal phalanx toward the tip (3,)."""
    points = np.empty((4, 3))
    frames = np.empty((6, 3, 3))
    origin, frame = digit_base(wrist, rotation, base, base_rotation)
    chain(origin, frame, segments, couplings, thumb, q, points, frames)
    return points, frames[5][:, 1].copy()


@_jit
def _cross_add(axis, point, tip, scale, jac, col):
    """jac[:, col] += scale * axis x (tip - point)."""
    dx, dy, dz = tip[0] - point[0], tip[1] - point[1], tip[2] - point[2]
    jac[0, col] += scale * (axis[1] * dz - axis[2] * dy)
    jac[1, col] += scale * (axis[2] * dx - axis[0] * dz)
    jac[2, col] += scale * (axis[0] * dy - axis[1] * dx)


@_jit
def chain_jacobian(points, frames, couplings, thumb, jac):
    tip = points[3]
    jac[:, :] = 0.0
    if thumb:
        _cross_add(frames[0][:, 2], points[0], tip, 1.0, jac, 0)
        _cross_add(frames[2][:, 2], points[1], tip, couplings[2], jac, 0)
        _cross_add(frames[1][:, 0], points[0], tip, -1.0, jac, 1)
        axis = frames[3][:, 0]
        _cross_add(axis, points[1], tip, -1.0, jac, 2)
        _cross_add(axis, points[2], tip, -couplings[1], jac, 2)
    else:
        _cross_add(frames[0][:, 2], points[0], tip, -1.0, jac, 0)
        axis = frames[1][:, 0]
        _cross_add(axis, points[0], tip, -1.0, jac, 1)
        _cross_add(axis, points[1], tip, -1.0, jac, 2)
        _cross_add(axis, points[2], tip, -couplings[0], jac, 2)


@_jit
def digit_jacobian(wrist, rotation, base, base_rotation, segments, couplings, thumb, q):
    """Fingertip (3,) and its Jacobian (3, 3) with respect to the digit's effective DOFs."""
    points = np.empty((4, 3))
    frames = np.empty((6, 3, 3))
    origin, frame = digit_base(wrist, rotation, base, base_rotation)
    chain(origin, frame, segments, couplings, thumb, q, points, frames)
    jac = np.empty((3, 3))
    chain_jacobian(points, frames, couplings, thumb, jac)
    return points[3].copy(), jac


@_jit
def hand_points(wrist, bases, base_rotations, segments, couplings, postures):
    """Joint points of all five digits in the keyboard frame, shape (5, 4, 3)."""
    rotation = wrist_rotation(wrist)
    out = np.empty((5, 4, 3))
    for digit in range(5):
        out[digit], _ = digit_pose(
            wrist, rotation, bases[digit], base_rotations[digit], segments[digit], couplings, digit == 0, postures[digit]
        )
    return out


def digit_arguments(model: HandModel, digit: int, wrist: np.ndarray) -> tuple:
    """The leading arguments of the compiled digit functions for one digit of ``model``."""
    return (wrist, wrist_rotation(wrist), model.bases[digit], model.base_rotations[digit], model.segments[digit],
            model.couplings, digit == 0)


def digit_chain(model: HandModel, digit: int, q, wrist=None) -> np.ndarray:
    """Joint points of digit ``digit`` (0 thumb ... 4 little), shape (4, 3), in metres.

    With ``wrist`` None the points are in the hand frame, else in the keyboard frame.
    """
    wrist = np.zeros(6) if wrist is None else np.asarray(wrist, dtype=float)
    points, _ = digit_pose(*digit_arguments(model, digit, wrist), np.asarray(q, dtype=float))
    return points


def fingertips_from_pose(model: HandModel, wrist, postures) -> np.ndarray:
    """Fingertip positions of all digits in the keyboard frame, shape (5, 3), metres."""
    points = hand_points(
        np.asarray(wrist, dtype=float),
        model.bases,
        model.base_rotations,
        model.segments,
        model.couplings,
        np.asarray(postures, dtype=float),
    )
    return points[:, 3, :].copy()
