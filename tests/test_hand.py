"""Tests of the hand model (pianofinger.hand): sizes, spans, segments, limits."""

from __future__ import annotations

import numpy as np
import pytest

from pianofinger.hand import (
    HAND_LENGTH_PRESETS,
    SEGMENT_RATIOS,
    flat_span,
    hand_from_length,
    hand_model,
)

# Buchholz, Armstrong & Goldstein (1992) segment lengths as fractions of hand length,
# typed in again from the reference sheet (section 2.1), so the test does not read the
# table it checks: thumb metacarpal / proximal / distal; fingers proximal / middle / distal.
BUCHHOLZ = {
    0: (0.251, 0.196, 0.158),
    1: (0.265, 0.143, 0.097),
    2: (0.277, 0.170, 0.108),
    3: (0.259, 0.165, 0.107),
    4: (0.206, 0.117, 0.093),
}

# The M column of the reference sheet's section 2.2 (L = 185 mm), in mm.
M_SEGMENTS_MM = {
    0: (46.4, 36.3, 29.2),
    1: (49.0, 26.5, 17.9),
    2: (51.2, 31.5, 20.0),
    3: (47.9, 30.5, 19.8),
    4: (38.1, 21.6, 17.2),
}


def test_medium_hand_span_lies_between_the_female_and_male_means():
    # Boyle, Boyle & Booker (2015): adult pianists' flat 1-5 span, female mean 20.1 cm,
    # male mean 22.6 cm; the reference sheet asks the M hand for 20-22.6 cm.
    span = flat_span(hand_model("M"))
    assert 0.200 <= span <= 0.226, f"M span {span * 100:.2f} cm"


def test_sizes_are_ordered():
    spans = [flat_span(hand_model(size)) for size in ("S", "M", "L")]
    assert spans[0] < spans[1] < spans[2], spans
    lengths = [hand_model(size).length for size in ("S", "M", "L")]
    assert lengths == sorted(lengths) and len(set(lengths)) == 3
    for size in ("S", "M", "L"):
        assert hand_model(size).length == HAND_LENGTH_PRESETS[size]


def test_medium_hand_reaches_a_ninth_flat():
    # A ninth needs a flat span of about 19.3 cm (188 mm between key centres).
    assert flat_span(hand_model("M")) > 0.193


def test_preset_names_are_case_insensitive():
    assert hand_model("m").length == hand_model("M").length
    assert hand_model().length == hand_model("M").length


@pytest.mark.parametrize("span_cm", [15.0, 18.5, 21.0, 24.0, 29.0])
def test_a_span_in_cm_reproduces_itself(span_cm):
    assert flat_span(hand_model(span_cm)) == pytest.approx(span_cm / 100, abs=1e-6)


def test_span_given_as_text_or_int():
    assert flat_span(hand_model("21")) == pytest.approx(0.21, abs=1e-6)
    assert flat_span(hand_model(21)) == pytest.approx(0.21, abs=1e-6)


@pytest.mark.parametrize("bad", ["XL", "", "medium", 10.0, 13.9, 30.1, -21.0, None, float("nan"), [21.0]])
def test_bad_sizes_raise_value_error(bad):
    with pytest.raises(ValueError):
        hand_model(bad)


@pytest.mark.parametrize("bad", [0.05, 0.31, -0.185])
def test_bad_hand_lengths_raise_value_error(bad):
    with pytest.raises(ValueError):
        hand_from_length(bad)


@pytest.mark.parametrize("size", ["S", "M", "L", 21.0])
def test_segments_are_buchholz_ratios_times_length(size):
    model = hand_model(size)
    expected = np.array([BUCHHOLZ[d] for d in range(5)]) * model.length
    np.testing.assert_allclose(model.segments, expected, rtol=1e-12)
    np.testing.assert_allclose(SEGMENT_RATIOS, [BUCHHOLZ[d] for d in range(5)])


def test_medium_segments_match_the_reference_table():
    model = hand_model("M")
    for digit, lengths in M_SEGMENTS_MM.items():
        np.testing.assert_allclose(model.segments[digit] * 1000, lengths, atol=0.06)


@pytest.mark.parametrize("size", ["S", "M", "L"])
def test_limits_are_proper_intervals(size):
    model = hand_model(size)
    assert model.limits.shape == (5, 3, 2)
    assert np.all(model.limits[:, :, 0] < model.limits[:, :, 1])
    # the neutral posture lies inside them
    assert np.all(model.neutral >= model.limits[:, :, 0])
    assert np.all(model.neutral <= model.limits[:, :, 1])


def test_limits_are_in_radians_and_anatomical():
    limits = np.degrees(hand_model("M").limits)
    fingers = limits[1:]
    assert np.all(fingers[:, 2, 0] >= 0.0) and np.all(fingers[:, 2, 1] <= 110.0)  # PIP 0..100
    assert np.all(fingers[:, 1, 1] <= 90.0)  # MCP flexion at most 90
    assert np.all(np.abs(fingers[:, 0]) <= 40.0)  # lateral deviation


def test_couplings():
    model = hand_model("M")
    assert model.couplings[0] == pytest.approx(2.0 / 3.0)  # DIP = 2/3 PIP (Rijpkema & Girard 1991)
    assert 0.0 < model.couplings[1] <= 1.0 and 0.0 <= model.couplings[2] <= 1.0


@pytest.mark.parametrize("size", ["S", "M", "L"])
def test_relaxed_fingertips_lie_on_one_plane_below_the_wrist(size):
    # a hand resting on the keys: every fingertip of the level relaxed hand at one height
    from pianofinger.evaluator.kinematics import fingertips_from_pose

    model = hand_model(size)
    tips = fingertips_from_pose(model, np.zeros(6), model.neutral)
    np.testing.assert_allclose(tips[:, 2], tips[4, 2], atol=1e-6)
    assert tips[4, 2] < -0.3 * model.length


def test_relaxed_fingers_stay_curved():
    # the plane is reached by curling less or more, never by a straight or hyperextended finger
    q = np.degrees(hand_model("M").neutral)
    assert np.all(q[1:, 1] > 15.0) and np.all(q[1:, 2] > 30.0)


def test_palm_arches_toward_the_little_finger():
    bases = hand_model("M").bases
    assert bases[1, 2] == bases[2, 2] == 0.0
    assert 0.0 > bases[3, 2] > bases[4, 2]


def test_a_plane_out_of_reach_is_an_error():
    from pianofinger.evaluator.relaxed import postures_on_plane

    model = hand_model("M")
    flat = np.zeros((5, 3))
    flat[2, 1] = np.radians(90.0)  # the middle finger pointing straight down: the shorter index cannot follow
    with pytest.raises(ValueError, match="Digit 2 cannot reach"):
        postures_on_plane(model, flat, plane_digit=2)


@pytest.mark.parametrize("size", ["S", "M", "L"])
def test_the_relaxed_posture_is_the_nearest_on_the_plane(size):
    # at the constrained minimum of |q - curl|^2 with the tip's height fixed, q - curl is
    # parallel to the gradient of the height (no joint of these postures is at a limit)
    from pianofinger.evaluator.kinematics import digit_chain
    from pianofinger.hand import RELAXED_CURL_DEG

    model = hand_model(size)
    curl = np.clip(np.radians(RELAXED_CURL_DEG), model.limits[:, :, 0], model.limits[:, :, 1])
    for digit in range(4):
        q = model.neutral[digit]
        assert np.all((model.limits[digit, :, 0] < q) & (q < model.limits[digit, :, 1]))
        gradient = np.array([(digit_chain(model, digit, q + e)[-1, 2] - digit_chain(model, digit, q - e)[-1, 2]) / 2e-7
                             for e in np.eye(3) * 1e-7])
        away = q - curl[digit]
        across = away - away @ gradient / (gradient @ gradient) * gradient
        assert np.abs(across).max() < 1e-8, (digit, across)
