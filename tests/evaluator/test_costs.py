"""The cost terms of G (pianofinger.evaluator.costs): compiled kernel vs numpy reference, signs, docs."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianofinger.evaluator.costs import (
    COST_TERMS,
    N_POSE_TERMS,
    TERM_NAMES,
    cost_terms,
    default_weights,
    key_surface_height,
    term_kernel,
)
from pianofinger.evaluator.kinematics import digit_pose, wrist_rotation
from pianofinger.evaluator.params import DEFAULT_PARAMS, ModelParams
from pianofinger.hand import hand_model
from pianofinger.keyboard import BLACK_KEY_HEIGHT, BLACK_KEY_SETBACK

ROOT = Path(__file__).resolve().parents[2]
MODEL = hand_model("M")
POSE_TERMS = TERM_NAMES[:N_POSE_TERMS]


def random_case(rng, synthetic: bool):
    """Inputs of one call: a real hand posed at random, or arbitrary points crowded near the keys."""
    lower, upper = MODEL.limits[:, :, 0], MODEL.limits[:, :, 1]
    postures = rng.uniform(lower, upper)
    wrist = np.concatenate([[rng.uniform(0.4, 0.7), rng.uniform(-0.12, 0.0), rng.uniform(0.0, 0.08)],
                            rng.uniform(-0.7, 0.7, 3)])
    if synthetic:
        points = rng.normal(size=(5, 4, 3)) * 0.05
        # tips within a few cm of each other, around the key tops and the black-key setback
        points[:, 3] = np.column_stack([rng.uniform(0.50, 0.54, 5), rng.uniform(-0.015, 0.07, 5),
                                        rng.uniform(-0.01, 0.03, 5)])
        tip_dirs = rng.normal(size=(5, 3))
        tip_dirs /= np.linalg.norm(tip_dirs, axis=1, keepdims=True)
    else:
        rotation = wrist_rotation(wrist)
        points = np.empty((5, 4, 3))
        tip_dirs = np.empty((5, 3))
        for d in range(5):
            points[d], tip_dirs[d] = digit_pose(wrist, rotation, MODEL.bases[d], MODEL.base_rotations[d],
                                                MODEL.segments[d], MODEL.couplings, d == 0, postures[d])
    nonidle = rng.random(5) < 0.5
    touching = nonidle & (rng.random(5) < 0.7)
    hard = touching & (rng.random(5) < 0.7)
    residuals = np.where(nonidle, rng.exponential(1e-3, 5), 0.0)
    params = ModelParams(
        orientation_weights=tuple(rng.uniform(0.0, 2.0, 5)),
        weak_finger_penalty=tuple(rng.uniform(0.0, 2.0, 5)),
        tip_clearance=float(rng.uniform(0.005, 0.03)),
        key_clearance=float(rng.uniform(0.005, 0.03)),
    )
    return points, tip_dirs, touching, nonidle, hard, wrist, postures, MODEL.neutral, residuals, params


def kernel(points, tip_dirs, touching, nonidle, hard, wrist, postures, neutral, residuals, params):
    return term_kernel(points, tip_dirs, touching, nonidle, hard, wrist, postures, neutral, residuals,
                       np.asarray(params.orientation_weights), np.asarray(params.weak_finger_penalty),
                       float(params.tip_clearance), float(params.key_clearance))


def test_table_is_consistent():
    assert [term.index for term in COST_TERMS.values()] == list(range(len(COST_TERMS)))
    assert TERM_NAMES == tuple(COST_TERMS)
    assert default_weights().tolist() == [term.default_weight for term in COST_TERMS.values()]
    assert all(term.default_weight > 0 for term in COST_TERMS.values())
    assert N_POSE_TERMS <= len(COST_TERMS)
    assert set(TERM_NAMES[N_POSE_TERMS:]) == {"legato_break", "hand_motion", "succession", "chord_shape",
                                            "skip_succession", "range_position", "chord_legato_break"}


def test_kernel_equals_numpy_reference_on_random_postures():
    rng = np.random.default_rng(42)
    seen_positive = dict.fromkeys(POSE_TERMS, 0)
    for k in range(400):
        case = random_case(rng, synthetic=k % 2 == 1)
        compiled = kernel(*case)
        reference = cost_terms(*case)
        assert list(reference) == list(POSE_TERMS)
        np.testing.assert_allclose(compiled, [reference[name] for name in POSE_TERMS], rtol=1e-9, atol=1e-12)
        for name, value in reference.items():
            seen_positive[name] += value > 0
    # every branch of every term was exercised, so the comparison means something
    assert all(count >= 10 for count in seen_positive.values()), seen_positive


@settings(max_examples=100, derandomize=True, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_every_term_is_non_negative(seed):
    rng = np.random.default_rng(seed)
    for synthetic in (False, True):
        case = random_case(rng, synthetic)
        assert np.all(kernel(*case) >= 0.0)
        assert all(value >= 0.0 for value in cost_terms(*case).values())


def _level_hand():
    """Tips in a row over the white keys, 23.5 mm apart, distal phalanges vertical."""
    points = np.zeros((5, 4, 3))
    points[:, 3] = np.column_stack([0.5 + 0.0235 * np.arange(5), np.full(5, 0.04), np.full(5, 0.03)])
    tip_dirs = np.tile([0.0, 0.0, -1.0], (5, 1))
    return points, tip_dirs


def _terms(points, tip_dirs, touching=(False,) * 5, wrist=(0.0,) * 6, postures=None, residuals=(0.0,) * 5,
           nonidle=None, hard=None):
    touching = np.asarray(touching)
    residuals = np.asarray(residuals, dtype=float)
    nonidle = touching if nonidle is None else np.asarray(nonidle)
    hard = touching if hard is None else np.asarray(hard)
    postures = MODEL.neutral if postures is None else postures
    return cost_terms(points, tip_dirs, touching, nonidle, hard, np.asarray(wrist, dtype=float), postures,
                      MODEL.neutral, residuals, DEFAULT_PARAMS)


def test_a_relaxed_level_hand_costs_nothing_but_its_weak_fingers():
    points, tip_dirs = _level_hand()
    terms = _terms(points, tip_dirs, touching=(True,) * 5)
    assert terms.pop("weak_finger") == pytest.approx(sum(DEFAULT_PARAMS.weak_finger_penalty))
    assert all(value == pytest.approx(0.0, abs=1e-12) for value in terms.values()), terms


def test_crossings_are_linear_in_the_overlap():
    points, tip_dirs = _level_hand()
    playing = dict(touching=(True,) * 5)  # every finger on a key
    thumb_over = points.copy()
    thumb_over[0, 3, 0] = points[1, 3, 0] + 0.01  # thumb 10 mm beyond the index
    assert _terms(thumb_over, tip_dirs, **playing)["thumb_crossing"] == pytest.approx(0.01)
    thumb_over[0, 3, 0] = points[1, 3, 0] + 0.02
    assert _terms(thumb_over, tip_dirs, **playing)["thumb_crossing"] == pytest.approx(0.02)
    three_over_four = points.copy()
    three_over_four[2, 3, 0] = points[3, 3, 0] + 0.005
    terms = _terms(three_over_four, tip_dirs, **playing)
    assert terms["finger_crossing"] == pytest.approx(0.005) and terms["thumb_crossing"] == 0.0
    assert COST_TERMS["finger_crossing"].default_weight > COST_TERMS["thumb_crossing"].default_weight  # Kim 4.1.1


def test_wrist_azimuth_and_tip_orientation():
    points, tip_dirs = _level_hand()
    assert _terms(points, tip_dirs, wrist=[0, 0, 0, 0.3, 0, 0])["wrist_azimuth"] == pytest.approx(np.sin(0.3) ** 2)
    tilted = tip_dirs.copy()
    tilted[2] = [np.sin(0.4), 0.0, -np.cos(0.4)]
    touching = (False, False, True, False, False)
    expected = DEFAULT_PARAMS.orientation_weights[2] * np.sin(0.4) ** 2
    assert _terms(points, tilted, touching=touching)["tip_orientation"] == pytest.approx(expected)
    # only fingers in a touch state count
    assert _terms(points, tilted)["tip_orientation"] == 0.0


def test_collision_potentials():
    points, tip_dirs = _level_hand()
    close = points.copy()
    close[1, 3, 0] = points[0, 3, 0] + DEFAULT_PARAMS.tip_clearance / 2
    assert _terms(close, tip_dirs)["tip_collision"] == pytest.approx(0.25)
    low = points.copy()
    low[4, 3, 2] = DEFAULT_PARAMS.key_clearance / 2  # idle, half the clearance over a white key
    assert _terms(low, tip_dirs)["key_collision"] == pytest.approx(0.25)
    # a non-idle finger may be low: it is meant to be on its key
    busy = (False, False, False, False, True)
    assert _terms(low, tip_dirs, nonidle=busy, touching=(False,) * 5, hard=(False,) * 5)["key_collision"] == 0.0


def test_key_surface_height_is_a_continuous_step_at_the_black_keys():
    ys = np.linspace(-0.01, 0.15, 1601)
    heights = np.array([key_surface_height(y) for y in ys])
    assert np.all(heights[ys <= BLACK_KEY_SETBACK - 0.005] == 0.0)
    assert np.all(heights[ys >= BLACK_KEY_SETBACK + 0.005] == pytest.approx(BLACK_KEY_HEIGHT))
    assert np.all(np.diff(heights) >= 0.0)
    assert np.max(np.abs(np.diff(heights))) < 0.0005  # no jump at 0.1 mm steps


def test_reach_and_path_split_the_ik_errors_by_hardness():
    points, tip_dirs = _level_hand()
    residuals = np.array([0.001, 0.002, 0.0, 0.0, 0.0])
    terms = _terms(points, tip_dirs, touching=(True, True, False, False, False), residuals=residuals,
                   nonidle=(True, True, False, False, False), hard=(True, False, False, False, False))
    assert terms["reach"] == pytest.approx(1.0)  # 1 mm squared
    assert terms["path"] == pytest.approx(4.0)


# --- docs/cost-terms.md ---------------------------------------------------------------------------

DOC = (ROOT / "docs" / "cost-terms.md").read_text(encoding="utf-8")


def doc_section(name: str) -> str:
    match = re.search(rf"^##+ `{re.escape(name)}`\s*$(.*?)(?=^##+ |\Z)", DOC, re.MULTILINE | re.DOTALL)
    assert match, f"docs/cost-terms.md has no heading for `{name}`"
    return match.group(1)


@pytest.mark.parametrize("name", TERM_NAMES)
def test_every_term_has_a_documented_section(name):
    text = doc_section(name)
    term = COST_TERMS[name]
    weight = re.search(r"^\*\*Default weight\*\*:\s*([0-9.eE+-]+)", text, re.MULTILINE)
    assert weight and float(weight.group(1)) == term.default_weight, f"{name}: weight not documented"
    unit = re.search(r"^\*\*Unit\*\*:\s*`([^`]*)`", text, re.MULTILINE)
    assert unit and unit.group(1) == term.unit, f"{name}: unit not documented"
    assert re.search(r"^\*\*Formula\*\*:", text, re.MULTILINE), f"{name}: no formula"
    assert re.search(r"^\*\*Source\*\*:\s*(Kim|ours)", text, re.MULTILINE), f"{name}: no source"


def test_doc_names_no_term_that_does_not_exist():
    documented = re.findall(r"^##+ `(\w+)`\s*$", DOC, re.MULTILINE)
    assert set(documented) <= set(TERM_NAMES)
    assert documented[: len(TERM_NAMES)] == list(TERM_NAMES)  # in kernel order


def test_doc_explains_sampling_approximations_and_the_numba_cache():
    for heading in ("How the integral is sampled", "Our choices", "Numba cache"):
        assert re.search(rf"^## {heading}", DOC, re.MULTILINE), heading
    assert ".nbi" in DOC and ".nbc" in DOC
