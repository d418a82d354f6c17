"""Finger states and fingertip paths (pianofinger.evaluator.states): Kim's Table 1."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianofinger import keyboard as kb
from pianofinger.evaluator.params import DEFAULT_PARAMS
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.evaluator.states import (
    IDLE,
    POSTFLY,
    PREFLY,
    PULL,
    PUSH,
    SOUND,
    STATE_NAMES,
    InfeasibleTouch,
    contact_point,
    plan_touch,
    push_duration,
)
from pianofinger.hand import hand_model
from pianofinger.touches import Hand, Touch, check_touches

P = DEFAULT_PARAMS
EARLY = -10.0  # an earliest prefly that never binds


def touch(pitch=60, start=1.0, end=1.5, intensity=0.6, liaison=0.5, index=0):
    return Touch(index, pitch, start, end, intensity, liaison, Hand.RIGHT)


def plan(t, finger=2, previous=None, crossing=False):
    return plan_touch(t, finger, previous, EARLY, crossing, P)


def test_state_names():
    assert STATE_NAMES == ("idle", "prefly", "push", "sound-generate", "pull", "postfly")


@pytest.mark.parametrize("intensity", [0.2, 0.6, 1.0])
@pytest.mark.parametrize("liaison", [0.0, 0.5, 1.0])
def test_table_1_timing_of_a_single_touch(intensity, liaison):
    t = touch(start=1.0, end=1.6, intensity=intensity, liaison=liaison)
    p, changed = plan(t)
    assert changed is None
    dt_push = P.push_constant / intensity
    assert push_duration(intensity, P) == pytest.approx(dt_push)
    assert p.t_push == 1.0  # push starts at the onset
    assert p.t_sound == pytest.approx(1.0 + dt_push)  # sound-generate after the push
    assert p.t_pull == pytest.approx(1.6 - (1.0 - liaison) * dt_push)
    assert p.t_postfly - p.t_pull == pytest.approx(dt_push)  # pull lasts as long as the push
    assert p.t_postfly == pytest.approx(1.6 + liaison * dt_push)  # Table 1's form: end + liaison x pull
    assert p.t_idle - p.t_postfly == pytest.approx(P.postfly_duration)
    assert p.t_prefly < p.t_push < p.t_sound < p.t_pull < p.t_postfly < p.t_idle


def test_states_follow_each_other_in_order():
    p, _ = plan(touch())
    times = np.linspace(p.t_prefly - 0.1, p.t_idle + 0.1, 2001)
    states = [p.state_at(t) for t in times]
    runs = [s for i, s in enumerate(states) if i == 0 or s != states[i - 1]]
    assert runs == [IDLE, PREFLY, PUSH, SOUND, PULL, POSTFLY, IDLE]


def test_push_duration_is_monotone_and_in_the_measured_range():
    # reference sheet G10: key descent 20-200 ms over the dynamic range, faster when louder
    intensities = np.arange(1, 128) / 127  # every MIDI velocity
    durations = np.array([push_duration(v, P) for v in intensities])
    assert np.all(np.diff(durations) <= 0)
    assert np.all(np.diff(durations[intensities >= 16 / 127]) < 0)  # strictly, above the softest
    assert 0.020 <= durations.min() and durations.max() <= 0.200


def test_prefly_starts_when_the_time_left_just_covers_the_distance():
    # a rested finger hovers fly_height above its key and flies down at the fingertip speed
    p, _ = plan(touch(start=1.0))
    distance = np.linalg.norm(np.subtract(p.start_point, p.key_point))
    assert distance == pytest.approx(P.fly_height)
    assert (p.t_push - p.t_prefly) * P.tip_speed == pytest.approx(distance)


def test_prefly_never_starts_before_the_previous_onset():
    t = touch(start=1.0)
    p, _ = plan_touch(t, 2, None, 0.99, False, P)
    assert p.t_prefly == pytest.approx(0.99)


@pytest.mark.parametrize("pitch", [60, 61, 64, 66, 70, 71])
@pytest.mark.parametrize("finger", [1, 2, 3, 4, 5])
def test_tip_path_push_down_pull_up(pitch, finger):
    t = touch(pitch=pitch, start=1.0, end=1.4, liaison=0.5)
    p, _ = plan(t, finger)
    dip = 0.008 if kb.is_black(pitch) else 0.010
    assert p.dip == dip == kb.key_dip(pitch)
    top = np.array(p.key_point)
    assert top[2] == pytest.approx(kb.key_top_z(pitch))
    assert kb.point_on_key_top(pitch, top[0], top[1], inset=0.001)
    # prefly ends on the key top
    np.testing.assert_allclose(p.tip_at(p.t_push - 1e-9), top, atol=1e-6)
    np.testing.assert_allclose(p.tip_at(p.t_push), top, atol=1e-12)
    # push goes straight down by the dip
    push_times = np.linspace(p.t_push, p.t_sound - 1e-9, 20)
    push = np.array([p.tip_at(s) for s in push_times])
    np.testing.assert_allclose(push[:, :2], np.tile(top[:2], (20, 1)), atol=1e-12)
    assert np.all(np.diff(push[:, 2]) < 0)
    assert push[-1, 2] == pytest.approx(kb.key_top_z(pitch, 1.0), abs=1e-6)
    # sound-generate holds the key at its bottom
    for s in np.linspace(p.t_sound, p.t_pull - 1e-9, 10):
        assert p.state_at(s) == SOUND
        np.testing.assert_allclose(p.tip_at(s), [top[0], top[1], kb.key_top_z(pitch, 1.0)], atol=1e-12)
    # pull goes straight up to the key top
    pull = np.array([p.tip_at(s) for s in np.linspace(p.t_pull, p.t_postfly - 1e-9, 20)])
    np.testing.assert_allclose(pull[:, :2], np.tile(top[:2], (20, 1)), atol=1e-12)
    assert np.all(np.diff(pull[:, 2]) > 0)
    assert pull[0, 2] == pytest.approx(kb.key_top_z(pitch, 1.0), abs=1e-12)
    assert pull[-1, 2] == pytest.approx(top[2], abs=1e-6)
    # postfly goes straight up from there
    post = np.array([p.tip_at(s) for s in np.linspace(p.t_postfly, p.t_idle - 1e-9, 10)])
    np.testing.assert_allclose(post[:, :2], np.tile(top[:2], (10, 1)), atol=1e-12)
    assert np.all(np.diff(post[:, 2]) > 0) and post[0, 2] == pytest.approx(top[2])


def test_idle_finger_has_no_tip_target():
    p, _ = plan(touch())
    with pytest.raises(ValueError, match="idle"):
        p.tip_at(p.t_idle + 1.0)


def test_contact_points_lie_on_the_key_tops_and_mirror_for_the_left_hand():
    for pitch in range(21, 109):
        for finger in range(1, 6):
            x, y, z = contact_point(pitch, finger, P, mirrored=False)
            assert kb.point_on_key_top(pitch, x, y, inset=0.001), (pitch, finger)
            assert z == kb.key_top_z(pitch)
            assert contact_point(pitch, finger, P, mirrored=True) == (-x, y, z)


def test_prefly_parabola_is_higher_when_crossing():
    t = touch()
    plain, _ = plan(t, 3, crossing=False)
    crossing, _ = plan(t, 3, crossing=True)
    assert plain.arc_height == P.fly_height
    assert crossing.arc_height == P.cross_fly_height > P.fly_height
    for p in (plain, crossing):
        middle = 0.5 * (p.t_prefly + p.t_push)
        straight = 0.5 * (np.asarray(p.start_point) + np.asarray(p.key_point))
        assert p.tip_at(middle)[2] - straight[2] == pytest.approx(p.arc_height)


def crossing_plan(held_pitch, held_finger, pitch, finger):
    """The plan of ``finger`` on ``pitch`` at 0.5 s while ``held_finger`` holds ``held_pitch`` from 0 to 1 s."""
    touches = check_touches([Touch(0, held_pitch, 0.0, 1.0, 0.6, 1.0, Hand.RIGHT),
                             Touch(0, pitch, 0.5, 0.8, 0.6, 1.0, Hand.RIGHT)])
    evaluator = PassageEvaluator(touches, Hand.RIGHT, hand_model("M"), P)
    state = evaluator.extend(evaluator.start(), (held_finger,)).state
    step = evaluator.extend(state, (finger,))
    return next(p for p in step.plans if p.pitch == pitch and p.finger == finger)


def test_the_passage_raises_the_arc_of_a_finger_crossing_over_a_held_one():
    assert crossing_plan(65, 1, 64, 3).arc_height == P.cross_fly_height  # 3 over the thumb on F4
    assert crossing_plan(65, 1, 67, 3).arc_height == P.fly_height  # no crossing
    assert crossing_plan(64, 3, 67, 1).arc_height == P.fly_height  # the thumb passes under
    assert crossing_plan(64, 4, 62, 3).arc_height == P.fly_height  # 3 below 4: in order
    assert crossing_plan(62, 3, 64, 2).arc_height == P.cross_fly_height  # 2 over 3


# --- the same finger on successive touches -------------------------------------------------------


def needed_gap(first, second, finger=2, speed=P.max_tip_speed):
    """Push + pull of the first touch plus the flight between the keys at ``speed`` (m/s; by
    default the fastest tip speed)."""
    a = np.array(contact_point(first.pitch, finger, P, False))
    b = np.array(contact_point(second.pitch, finger, P, False))
    dt = push_duration(first.intensity, P)
    return 2 * dt + np.linalg.norm(b - a) / speed


@pytest.mark.parametrize("second_pitch", [60, 62, 67, 61])
def test_same_finger_feasible_when_the_gap_allows_push_pull_and_flight(second_pitch):
    first = touch(pitch=60, start=0.0, end=0.3, liaison=1.0)
    gap = needed_gap(first, touch(pitch=second_pitch)) * 1.05
    second = touch(pitch=second_pitch, start=gap, end=gap + 0.3, index=1)
    previous, _ = plan(first)
    p, changed = plan(second, previous=previous)
    assert changed is not None  # the slurred first note had to be released early
    assert changed.t_pull < previous.t_pull
    assert changed.t_pull >= changed.t_sound  # its key still went down fully
    assert changed.t_idle <= p.t_push
    assert p.state_at(gap) == PUSH


@pytest.mark.parametrize("second_pitch", [60, 62, 67, 61])
def test_same_finger_infeasible_when_the_gap_is_too_short(second_pitch):
    first = touch(pitch=60, start=0.0, end=0.3, liaison=1.0)
    gap = needed_gap(first, touch(pitch=second_pitch)) * 0.95
    second = touch(pitch=second_pitch, start=gap, end=gap + 0.3, index=1)
    previous, _ = plan(first)
    with pytest.raises(InfeasibleTouch, match="no time to lift"):
        plan(second, previous=previous)


def test_same_finger_unchanged_when_the_first_note_ends_in_time():
    first = touch(pitch=60, start=0.0, end=0.2, liaison=0.0)
    previous, _ = plan(first)
    p, changed = plan(touch(pitch=62, start=1.0, end=1.2, index=1), previous=previous)
    assert changed is None and p.rested


def test_same_finger_on_two_simultaneous_keys_is_infeasible():
    previous, _ = plan(touch(pitch=60, start=0.0))
    with pytest.raises(InfeasibleTouch, match="simultaneous"):
        plan(touch(pitch=64, start=0.0, index=1), previous=previous)


#: The first of two touches of one finger: its pitch, the interval to the second, its intensity and liaison.
FIRST_TOUCH = (st.integers(48, 84), st.integers(-7, 7), st.floats(0.15, 1.0), st.floats(0.0, 1.0))


@settings(max_examples=150, derandomize=True, deadline=None)
@given(*FIRST_TOUCH, st.floats(0.02, 0.4), st.integers(1, 5), st.floats(0.01, 0.5))
def test_same_finger_feasible_exactly_when_the_gap_suffices(pitch, interval, intensity, liaison, gap, finger, end):
    # the first note may end after the second starts (it is released early), just as it
    # starts, or before
    first = touch(pitch=pitch, start=0.0, end=end, intensity=intensity, liaison=liaison)
    second = touch(pitch=pitch + interval, start=gap, end=gap + 0.3, index=1)
    needed = needed_gap(first, second, finger)
    if abs(gap - needed) < 1e-6:
        return
    previous, _ = plan(first, finger)
    if gap > needed:
        p, changed = plan(second, finger, previous=previous)
        held = changed or previous
        assert held.t_sound <= held.t_pull <= held.t_postfly <= p.t_push + 1e-12
        assert p.t_prefly <= p.t_push
    else:
        with pytest.raises(InfeasibleTouch):
            plan(second, finger, previous=previous)


def test_a_staccato_note_repeated_at_once_by_the_same_finger_is_feasible():
    # A detached note (liaison 0) released exactly as the same key is struck again: its pull
    # ends at the next onset, so the finger presses again from the key top, with no flight.
    first = touch(pitch=64, start=0.0, end=0.3, intensity=0.3, liaison=0.0)
    second = touch(pitch=64, start=0.3, end=0.6, intensity=0.3, index=1)
    previous, _ = plan(first, 1)
    assert previous.t_postfly == pytest.approx(0.3)
    p, changed = plan(second, 1, previous=previous)
    assert changed.t_idle == pytest.approx(0.3)  # the postfly is cut where it begins
    assert p.start_point == previous.key_point
    assert p.state_at(0.3) == PUSH


def test_a_flight_at_exactly_the_fastest_tip_speed_is_feasible():
    # The thumb holds D#5 (staccato) and plays F5 just as soon as push and pull of D#5 and the
    # 56 mm flight at max_tip_speed allow: the planned flight is then at exactly that speed,
    # and must not be rejected when rounding puts distance / flight a few ulps above it.
    first = touch(pitch=75, start=0.0, end=0.5, intensity=0.5, liaison=0.0)
    gap = needed_gap(first, touch(pitch=77), finger=1)
    second = touch(pitch=77, start=gap, end=gap + 0.3, intensity=0.5, index=1)
    previous, _ = plan(first, 1)
    p, _ = plan(second, 1, previous=previous)
    assert p.t_push == gap


def held_down(first, second, finger):
    """How long (s) the first touch's key is held before its pull when ``finger`` plays both."""
    previous, _ = plan(first, finger)
    _, changed = plan(second, finger, previous=previous)
    return (changed or previous).t_pull - first.start


def test_a_finger_hurrying_to_its_next_key_holds_the_last_no_longer_when_the_next_comes_sooner():
    # Thumb on C4, slurred, then on E4. Below the tempo where the comfortable flight (at
    # tip_speed) still lets C4 sound, the thumb lets go right after C4 sounds and hurries;
    # before, it flew at max_tip_speed from as late as that allowed, so playing faster
    # kept the note longer (and cost less lost legato).
    def pair(ioi):
        return (touch(pitch=60, start=0.0, end=ioi, liaison=1.0),
                touch(pitch=64, start=ioi, end=ioi + 0.3, index=1))
    boundary = needed_gap(*pair(1.0), finger=1, speed=P.tip_speed)  # push, pull and the comfortable flight
    slower, faster = held_down(*pair(1.02 * boundary), 1), held_down(*pair(0.98 * boundary), 1)
    assert faster <= slower
    assert faster == pytest.approx(push_duration(0.6, P))  # released as soon as it sounded


@settings(max_examples=150, derandomize=True, deadline=None)
@given(*FIRST_TOUCH, st.integers(1, 5), st.floats(0.02, 0.6), st.floats(0.02, 0.6))
def test_the_same_finger_never_holds_a_key_longer_when_its_next_touch_comes_sooner(
        pitch, interval, intensity, liaison, finger, gap_a, gap_b):
    sooner, later = sorted((gap_a, gap_b))
    held = []
    for gap in (sooner, later):
        first = touch(pitch=pitch, start=0.0, end=gap, intensity=intensity, liaison=liaison)
        second = touch(pitch=pitch + interval, start=gap, end=gap + 0.3, index=1)
        try:
            held.append(held_down(first, second, finger))
        except InfeasibleTouch:
            return
    assert held[0] <= held[1] + 1e-12
