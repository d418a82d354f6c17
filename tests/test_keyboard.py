"""Tests of the 88-key geometry (pianofinger.keyboard)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pianofinger import keyboard as kb

ALL = [int(p) for p in kb.PITCHES]
WHITE = [p for p in ALL if not kb.is_black(p)]
BLACK = [p for p in ALL if kb.is_black(p)]
GAP = kb.WHITE_KEY_PITCH - kb.WHITE_KEY_TOP_WIDTH


def test_middle_c_centre():
    assert kb.key_center_x(60) == pytest.approx(0.55225, abs=1e-12)


def test_key_counts_and_ends():
    assert len(ALL) == 88 and len(WHITE) == 52 and len(BLACK) == 36
    assert kb.white_index(21) == 0 and kb.white_index(60) == 23 and kb.white_index(108) == 51
    assert [kb.white_index(p) for p in WHITE] == list(range(52))
    assert kb.key_center_x(21) - kb.WHITE_KEY_PITCH / 2 == pytest.approx(0.0)
    assert kb.key_center_x(108) + kb.WHITE_KEY_PITCH / 2 == pytest.approx(52 * 0.0235)


def test_centres_strictly_increasing_and_vectorised():
    xs = kb.key_centers_x(kb.PITCHES)
    assert np.all(np.diff(xs) > 0)
    assert xs.tolist() == [kb.key_center_x(p) for p in ALL]
    assert kb.key_centers_x([[60, 61]]).shape == (1, 2)


@pytest.mark.parametrize(
    ("pitch_class", "offset_mm"), [(1, 9.40), (3, 37.60), (6, 78.89), (8, 105.75), (10, 132.61)]
)
def test_black_offsets_match_reference_table(pitch_class, offset_mm):
    assert kb.BLACK_KEY_OFFSETS[pitch_class] * 1000 == pytest.approx(offset_mm, abs=0.01)
    for c in range(24, 108, 12):  # every C that has this black key above it
        if c + pitch_class <= 108:
            got = kb.key_center_x(c + pitch_class) - kb.key_center_x(c)
            assert got * 1000 == pytest.approx(offset_mm, abs=0.01)
    assert kb.key_center_x(22) - kb.key_center_x(21) == pytest.approx(0.13261 - 0.1175, abs=1e-5)


def test_octave_span():
    for p in range(21, 97):
        assert kb.key_center_x(p + 12) - kb.key_center_x(p) == pytest.approx(0.1645, abs=1e-12)


@pytest.mark.parametrize("bad", [20, 109, -1])
def test_pitch_out_of_range(bad):
    with pytest.raises(ValueError, match="21-108"):
        kb.key_center_x(bad)
    with pytest.raises(ValueError):
        kb.key_centers_x([60, bad])


def test_non_integer_pitch_rejected():
    with pytest.raises(TypeError):
        kb.is_black(60.0)
    with pytest.raises(ValueError):
        kb.key_centers_x([60.5])
    with pytest.raises(ValueError, match="white key"):
        kb.white_index(61)


def test_key_top_z_and_dip():
    assert kb.key_dip(60) == 0.010 and kb.key_dip(61) == 0.008
    assert kb.key_top_z(60) == 0.0
    assert kb.key_top_z(60, 1.0) == pytest.approx(-0.010)
    assert kb.key_top_z(60, 0.5) == pytest.approx(-0.005)
    assert kb.key_top_z(61) == pytest.approx(0.012)
    assert kb.key_top_z(61, 1.0) == pytest.approx(0.004)
    with pytest.raises(ValueError, match="depressed"):
        kb.key_top_z(60, 1.5)


def test_playing_points():
    np.testing.assert_allclose(kb.playing_point(60), [0.55225, 0.040, 0.0])
    np.testing.assert_allclose(kb.playing_point(61), [0.55225 + 0.0094, 0.080, 0.012])
    assert kb.playing_point(21).shape == (3,)


def _signed_area(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


@pytest.mark.parametrize(
    ("pitch", "vertices"),
    [(60, 6), (62, 8), (64, 6), (65, 6), (67, 8), (69, 8), (71, 6), (61, 4), (21, 6), (108, 4)],
)
def test_polygon_shape(pitch, vertices):
    poly = kb.key_top_polygon(pitch)
    assert poly.shape == (vertices, 2)
    assert _signed_area(poly) > 0  # counter-clockwise


def test_notch_sides():
    def back_edges(pitch):
        back = kb.key_top_polygon(pitch)
        back = back[back[:, 1] == kb.WHITE_KEY_LENGTH, 0]
        cx, half = kb.key_center_x(pitch), kb.WHITE_KEY_TOP_WIDTH / 2
        return np.isclose(back.min(), cx - half), np.isclose(back.max(), cx + half)

    assert back_edges(60) == (True, False)  # C: notch only on the right
    assert back_edges(62) == (False, False)  # D: both sides
    assert back_edges(64) == (False, True)  # E: only on the left
    assert back_edges(21) == (True, False)  # A0: only A#0 to its right
    assert back_edges(108) == (True, True)  # C8: no black neighbour


def test_back_part_of_d_is_narrower_than_front():
    poly = kb.key_top_polygon(62)
    front = np.ptp(poly[poly[:, 1] == 0.0, 0])
    back = np.ptp(poly[poly[:, 1] == kb.WHITE_KEY_LENGTH, 0])
    assert front == pytest.approx(kb.WHITE_KEY_TOP_WIDTH)
    assert 0 < back < front
    expected = kb.WHITE_KEY_TOP_WIDTH * kb.BLACK_KEY_SETBACK + back * (
        kb.WHITE_KEY_LENGTH - kb.BLACK_KEY_SETBACK
    )
    assert _signed_area(poly) == pytest.approx(expected)


def test_playing_point_on_own_key_only():
    for p in ALL:
        x, y, _ = kb.playing_point(p)
        assert kb.point_on_key_top(p, x, y, inset=0.001), p
        others = [q for q in ALL if q != p and kb.point_on_key_top(q, x, y)]
        assert others == [], p


def test_inset_and_vectorised_points():
    x = kb.key_center_x(60)
    half = kb.WHITE_KEY_TOP_WIDTH / 2
    assert kb.point_on_key_top(60, x + half - 1e-6, 0.02)
    assert not kb.point_on_key_top(60, x + half - 1e-6, 0.02, inset=1e-4)
    assert not kb.point_on_key_top(60, x + half + 5e-4, 0.02)
    assert kb.point_on_key_top(60, x + half + 5e-4, 0.02, inset=-6e-4)
    assert not kb.point_on_key_top(60, x + half - 1e-3, 0.1)  # in the notch by C#
    got = kb.point_on_key_top(60, [x, x, x + 0.05], [0.02, 0.16, 0.02])
    assert got.tolist() == [True, False, False]


def test_neighbouring_polygons_do_not_overlap():
    # Interiors only: a white key's front part and a black key's front end
    # share the line y = setback.
    for p in ALL[:-1]:
        for q in (p + 1, p + 2):
            if q > 108:
                continue
            lo = kb.key_center_x(p) - kb.WHITE_KEY_PITCH / 2
            hi = kb.key_center_x(q) + kb.WHITE_KEY_PITCH / 2
            gx, gy = np.meshgrid(np.arange(lo, hi, 2.5e-4), np.arange(0.0, 0.151, 2.5e-3))
            both = kb.point_on_key_top(p, gx, gy, 1e-9) & kb.point_on_key_top(q, gx, gy, 1e-9)
            assert not both.any(), (p, q)


@given(st.floats(min_value=0.0, max_value=52 * kb.WHITE_KEY_PITCH))
def test_front_part_point_is_on_one_white_key_or_in_a_gap(x):
    count = sum(kb.point_on_key_top(p, x, 0.02) for p in WHITE)
    black = sum(kb.point_on_key_top(p, x, 0.02) for p in BLACK)
    k = round(x / kb.WHITE_KEY_PITCH)
    to_boundary = abs(x - k * kb.WHITE_KEY_PITCH)
    assert black == 0 and count <= 1
    if count == 0:
        assert to_boundary <= GAP / 2 + 1e-12
    else:
        assert to_boundary >= GAP / 2 - 1e-12


def test_key_boxes():
    boxes = kb.key_boxes()
    assert boxes.shape == (88, 7)
    assert boxes[:, 0].tolist() == [float(p) for p in ALL]
    white = np.isin(boxes[:, 0], WHITE)
    assert np.all(boxes[:, 1] < boxes[:, 2]) and np.all(boxes[:, 5] < boxes[:, 6])
    w = boxes[white]
    assert np.all(w[1:, 1] > w[:-1, 2])  # white bodies separated by the gap
    np.testing.assert_allclose(w[:, 3:], [[0.0, 0.150, -0.022, 0.0]] * 52)
    np.testing.assert_allclose(boxes[~white, 3:], [[0.050, 0.145, 0.0, 0.012]] * 36)
