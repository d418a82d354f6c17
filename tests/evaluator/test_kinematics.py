"""Forward and inverse kinematics of the digits (pianofinger.evaluator.kinematics and .ik)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianofinger.evaluator.ik import IK_TOLERANCE, _thumb_ik_into, joint_angles_from_target
from pianofinger.evaluator.kinematics import (
    base_into,
    digit_chain,
    digit_jacobian,
    fingertips_from_pose,
    wrist_rotation,
)
from pianofinger.hand import hand_model

MODEL = hand_model("M")
LOWER, UPPER = MODEL.limits[:, :, 0], MODEL.limits[:, :, 1]
#: What "on target" means in these tests: a tenth of a millimetre.
ROUND_TRIP = 1e-4

unit = st.floats(0.0, 1.0, allow_nan=False)


def random_posture(rng, digit):
    return rng.uniform(LOWER[digit], UPPER[digit])


def random_wrist(rng):
    """A wrist anywhere near the keys, turned up to about 35 degrees each way."""
    return np.concatenate([rng.uniform(-0.2, 0.2, 3), rng.uniform(-0.6, 0.6, 3)])


def posture_from(digit, fractions):
    return LOWER[digit] + np.asarray(fractions) * (UPPER[digit] - LOWER[digit])


def wrist_from(values):
    """Map six numbers in [0, 1] to a wrist pose (m, rad)."""
    v = np.asarray(values)
    return np.concatenate([0.4 * v[:3] - 0.2, 1.2 * v[3:] - 0.6])


def angle(u, v):
    cos = np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))
    return np.arccos(np.clip(cos, -1.0, 1.0))


# --- forward kinematics -------------------------------------------------------------------------


@settings(max_examples=100, derandomize=True, deadline=None)
@given(st.integers(0, 4), st.tuples(unit, unit, unit), st.tuples(*[unit] * 6))
def test_segments_keep_their_lengths(digit, fractions, wrist_values):
    points = digit_chain(MODEL, digit, posture_from(digit, fractions), wrist_from(wrist_values))
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    np.testing.assert_allclose(lengths, MODEL.segments[digit], rtol=1e-12)


@settings(max_examples=100, derandomize=True, deadline=None)
@given(st.integers(0, 4), st.tuples(unit, unit, unit), st.tuples(*[unit] * 6))
def test_wrist_pose_is_a_rigid_motion_of_the_hand_frame(digit, fractions, wrist_values):
    q = posture_from(digit, fractions)
    wrist = wrist_from(wrist_values)
    rotation = wrist_rotation(wrist)
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    local = digit_chain(MODEL, digit, q)
    np.testing.assert_allclose(digit_chain(MODEL, digit, q, wrist), local @ rotation.T + wrist[:3], atol=1e-12)


def test_rotation_order_is_azimuth_pitch_roll():
    a, b, c = 0.3, -0.2, 0.4
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    ry = np.array([[np.cos(c), 0, np.sin(c)], [0, 1, 0], [-np.sin(c), 0, np.cos(c)]])
    np.testing.assert_allclose(wrist_rotation(np.array([0, 0, 0, a, b, c])), rz @ rx @ ry, atol=1e-12)


def test_fingertips_from_pose_agrees_with_digit_chain():
    rng = np.random.default_rng(11)
    for _ in range(20):
        wrist = random_wrist(rng)
        postures = np.array([random_posture(rng, d) for d in range(5)])
        tips = fingertips_from_pose(MODEL, wrist, postures)
        for d in range(5):
            np.testing.assert_allclose(tips[d], digit_chain(MODEL, d, postures[d], wrist)[-1], atol=1e-12)


def test_neutral_hand_points_forward_with_the_thumb_on_the_radial_side():
    tips = fingertips_from_pose(MODEL, np.zeros(6), MODEL.neutral)
    assert np.all(np.diff(tips[1:, 0]) > 0)  # index ... little toward +x (the little-finger side)
    assert tips[0, 0] < tips[1, 0]  # thumb on the other side of the index
    assert np.all(tips[:, 1] > 0)  # fingertips toward +y
    assert np.all(tips[1:, 2] < 0)  # curved fingers reach below the wrist


@settings(max_examples=100, derandomize=True, deadline=None)
@given(st.integers(1, 4), st.tuples(unit, unit, unit), st.tuples(*[unit] * 6))
def test_dip_follows_two_thirds_of_pip(digit, fractions, wrist_values):
    # Rijpkema & Girard 1991: the angle between middle and distal phalanx is 2/3 of the
    # angle between proximal and middle phalanx, read from the joint points themselves.
    points = digit_chain(MODEL, digit, posture_from(digit, fractions), wrist_from(wrist_values))
    proximal, middle, distal = np.diff(points, axis=0)
    pip = angle(proximal, middle)
    dip = angle(middle, distal)
    assert abs(np.degrees(dip - 2.0 / 3.0 * pip)) < 0.5


@settings(max_examples=100, derandomize=True, deadline=None)
@given(st.tuples(unit, unit, unit), st.tuples(*[unit] * 6))
def test_thumb_ip_follows_its_coupling_to_the_mcp(fractions, wrist_values):
    q = posture_from(0, fractions)
    points = digit_chain(MODEL, 0, q, wrist_from(wrist_values))
    _, proximal, distal = np.diff(points, axis=0)
    ip = angle(proximal, distal)
    assert abs(np.degrees(ip - MODEL.couplings[1] * abs(q[2]))) < 0.5


# --- Jacobian ------------------------------------------------------------------------------------


@settings(max_examples=150, derandomize=True, deadline=None)
@given(st.integers(0, 4), st.tuples(unit, unit, unit), st.tuples(*[unit] * 6))
def test_analytic_jacobian_matches_finite_differences(digit, fractions, wrist_values):
    q = posture_from(digit, fractions)
    wrist = wrist_from(wrist_values)
    rotation = wrist_rotation(wrist)
    m = MODEL
    args = (wrist, rotation, m.bases[digit], m.base_rotations[digit], m.segments[digit], m.couplings, digit == 0)
    tip, jac = digit_jacobian(*args, q)
    np.testing.assert_allclose(tip, digit_chain(m, digit, q, wrist)[-1], atol=1e-12)
    h = 1e-6
    numeric = np.empty((3, 3))
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = h
        numeric[:, k] = (digit_jacobian(*args, q + dq)[0] - digit_jacobian(*args, q - dq)[0]) / (2 * h)
    np.testing.assert_allclose(jac, numeric, atol=1e-8)


# --- inverse kinematics --------------------------------------------------------------------------


def round_trip_failures(rng, digits, samples, start):
    """Targets from FK of random postures at random wrists; IK from ``start(q, digit)``.

    Returns the failures as (digit, true posture, residual) and checks every output
    against the joint limits and the target.
    """
    failures = []
    for k in range(samples):
        digit = digits[k % len(digits)]
        q_true = random_posture(rng, digit)
        wrist = random_wrist(rng)
        target = digit_chain(MODEL, digit, q_true, wrist)[-1]
        q, residual = joint_angles_from_target(MODEL, digit, wrist, target, start(rng, q_true, digit))
        assert np.all(q >= LOWER[digit]) and np.all(q <= UPPER[digit])
        tip = digit_chain(MODEL, digit, q, wrist)[-1]
        assert np.linalg.norm(tip - target) == pytest.approx(residual, abs=1e-12)
        if residual >= ROUND_TRIP:
            failures.append((digit, np.degrees(q_true).round(1).tolist(), residual))
    return failures


def test_ik_round_trip_fingers_from_neutral():
    rng = np.random.default_rng(2024)
    failures = round_trip_failures(rng, [1, 2, 3, 4], 800, lambda rng, q, d: None)
    assert not failures, failures


def warm_start(step_deg):
    """IK start: the true posture moved by up to ``step_deg`` per joint, clipped to the limits."""
    step = np.radians(step_deg)

    def start(rng, q, digit):
        return np.clip(q + rng.uniform(-step, step, 3), LOWER[digit], UPPER[digit])

    return start


def test_ik_round_trip_from_a_warm_start_inside_the_limits():
    # As between animation frames (a joint moves a few degrees per frame), for postures
    # at least 10 degrees inside every joint limit.
    rng = np.random.default_rng(7)
    inset = np.radians(10.0)
    start = warm_start(5.0)
    failures = []
    for k in range(2000):
        digit = k % 5
        q_true = rng.uniform(LOWER[digit] + inset, UPPER[digit] - inset)
        wrist = random_wrist(rng)
        target = digit_chain(MODEL, digit, q_true, wrist)[-1]
        q, residual = joint_angles_from_target(MODEL, digit, wrist, target, start(rng, q_true, digit))
        np.testing.assert_allclose(digit_chain(MODEL, digit, q, wrist)[-1], target, atol=ROUND_TRIP)
        if residual >= ROUND_TRIP:
            failures.append((digit, residual))
    assert not failures, failures


def test_ik_round_trip_from_a_warm_start_anywhere_within_the_limits():
    start = warm_start(5.0)
    failures = []
    for digit in range(5):
        rng = np.random.default_rng(7)
        failures += round_trip_failures(rng, [digit], 1000, start)
    assert not failures, failures


def test_ik_round_trip_thumb_from_neutral():
    rng = np.random.default_rng(5)
    failures = round_trip_failures(rng, [0], 200, lambda rng, q, d: None)
    assert not failures, failures


@settings(max_examples=300, derandomize=True, deadline=None)
@given(st.integers(1, 4), st.tuples(unit, unit, unit), st.tuples(*[unit] * 6), st.tuples(unit, unit, unit))
def test_finger_ik_reaches_every_reachable_target_from_any_start(digit, fractions, wrist_values, start):
    # fingers 2-5 are solved in closed form: no start, however far, can lead it astray
    wrist = wrist_from(wrist_values)
    target = digit_chain(MODEL, digit, posture_from(digit, fractions), wrist)[-1]
    q, residual = joint_angles_from_target(MODEL, digit, wrist, target, posture_from(digit, start))
    assert residual < IK_TOLERANCE
    assert np.all(q >= LOWER[digit]) and np.all(q <= UPPER[digit])


def test_ik_converges_to_its_own_tolerance_when_started_on_the_answer():
    rng = np.random.default_rng(3)
    for k in range(50):
        digit = k % 5
        q_true = random_posture(rng, digit)
        wrist = random_wrist(rng)
        target = digit_chain(MODEL, digit, q_true, wrist)[-1]
        q, residual = joint_angles_from_target(MODEL, digit, wrist, target, q_true)
        assert residual < IK_TOLERANCE
        np.testing.assert_allclose(q, q_true, atol=1e-6)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(
    st.integers(0, 4),
    st.tuples(*[unit] * 6),
    st.tuples(st.floats(-0.4, 0.4), st.floats(-0.4, 0.4), st.floats(-0.4, 0.4)),
    st.tuples(unit, unit, unit),
)
def test_ik_stays_within_joint_limits_for_any_target(digit, wrist_values, offset, start):
    wrist = wrist_from(wrist_values)
    target = wrist[:3] + np.asarray(offset)
    q, residual = joint_angles_from_target(MODEL, digit, wrist, target, posture_from(digit, start))
    assert np.all(q >= LOWER[digit]) and np.all(q <= UPPER[digit])
    assert np.linalg.norm(digit_chain(MODEL, digit, q, wrist)[-1] - target) == pytest.approx(residual, abs=1e-12)


def test_unreachable_targets_report_their_distance():
    rng = np.random.default_rng(9)
    for k in range(100):
        digit = k % 5
        wrist = random_wrist(rng)
        base = digit_chain(MODEL, digit, MODEL.neutral[digit], wrist)[0]
        reach = MODEL.segments[digit].sum()
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        target = base + direction * (reach + rng.uniform(0.01, 0.2))
        q, residual = joint_angles_from_target(MODEL, digit, wrist, target)
        assert np.all(q >= LOWER[digit]) and np.all(q <= UPPER[digit])
        # the tip can be no nearer than the target's distance beyond the digit's full length
        assert residual >= np.linalg.norm(target - base) - reach - 1e-9
        assert residual > 1e-3


@settings(max_examples=300, derandomize=True, deadline=None)
@given(st.tuples(unit, unit, unit), st.tuples(*[unit] * 6))
def test_thumb_ik_reaches_every_reachable_target_from_the_neutral_posture(fractions, wrist_values):
    # Newton-Raphson, with its second start from the straight thumb when it stops near a limit
    wrist = wrist_from(wrist_values)
    target = digit_chain(MODEL, 0, posture_from(0, fractions), wrist)[-1]
    q, residual = joint_angles_from_target(MODEL, 0, wrist, target)
    assert residual < ROUND_TRIP
    assert np.all(q >= LOWER[0]) and np.all(q <= UPPER[0])


def _thumb_two_unknowns(wrist, target, start):
    """Run the thumb's two-unknown solver alone: (answered, q, tip)."""
    rotation = wrist_rotation(wrist)
    origin, frame = np.empty(3), np.empty((3, 3))
    base_into(wrist, rotation, MODEL.bases[0], MODEL.base_rotations[0], origin, frame)
    q, points, frames = np.empty(3), np.empty((4, 3)), np.empty((6, 3, 3))
    answered = _thumb_ik_into(origin, frame, MODEL.segments[0], MODEL.couplings, MODEL.limits[0],
                              np.asarray(target, dtype=float), np.asarray(start, dtype=float), q, points, frames)
    return answered, q, points[3]


@settings(max_examples=300, derandomize=True, deadline=None)
@given(st.tuples(unit, unit, unit), st.tuples(*[unit] * 6))
def test_thumb_two_unknown_solver_answers_only_on_target_and_within_the_limits(fractions, wrist_values):
    wrist = wrist_from(wrist_values)
    target = digit_chain(MODEL, 0, posture_from(0, fractions), wrist)[-1]
    answered, q, tip = _thumb_two_unknowns(wrist, target, MODEL.neutral[0])
    if answered:
        np.testing.assert_allclose(tip, target, atol=1e-9)
        assert np.all(q >= LOWER[0]) and np.all(q <= UPPER[0])


def test_thumb_two_unknown_solver_answers_most_reachable_targets_and_keeps_the_start_side():
    # the fallback (three-joint Newton-Raphson) keeps answers right; this keeps the fast path in use
    rng = np.random.default_rng(11)
    answered = 0
    for _ in range(400):
        q_true = rng.uniform(LOWER[0] + 0.05, UPPER[0] - 0.05)
        wrist = random_wrist(rng)
        target = digit_chain(MODEL, 0, q_true, wrist)[-1]
        found, q, _ = _thumb_two_unknowns(wrist, target, q_true)
        if found:
            answered += 1
            np.testing.assert_allclose(q, q_true, atol=1e-7)  # started on an answer, it returns that one
    assert answered >= 0.9 * 400, answered
