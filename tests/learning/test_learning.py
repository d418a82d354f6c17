"""Learning the weights: features linear in the weights, the choice loss, the fit, the file split."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianofinger import load_piece
from pianofinger.evaluator.params import DEFAULT_PARAMS, ModelParams
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.hand import hand_model
from pianofinger.evaluator.succession import SUCCESSION_CLASSES
from pianofinger.learning.contrasts import (
    FEATURE_NAMES,
    FINGER_FEATURES,
    Contrast,
    hand_contrasts,
    run_contrasts,
    step_features,
)
from pianofinger.learning.fit import params_with, split_validation, theta_of, training_files
from pianofinger.learning.objective import Stacked, choice_loss, fit_theta, human_cheapest, window_losses
from pianofinger.timeline import group_members
from pianofinger.touches import Hand


@pytest.fixture
def scales(fixtures):
    """Two-octave C major scales, both hands, with the textbook fingering."""
    return load_piece(fixtures / "fingered_scales.txt")


@pytest.mark.parametrize("hand", list(Hand))
def test_step_cost_is_linear_in_the_learned_parameters(scales, hand):
    """cost = theta . features + fixed, step by step, so the fit sees the costs the search does."""
    params = ModelParams(weak_finger_penalty=(0.2, 0.1, 0.3, 1.0, 1.5), weights={"path": 0.7},
                         cost_weights={"weak_finger": 2.0, "posture": 0.1, "reach": 3e4, "succession": 3.0},
                         succession_prices={name: 0.1 * (i % 7 + 1) for i, name in enumerate(SUCCESSION_CLASSES)})
    touches = scales.touches(hand)
    evaluator = PassageEvaluator(touches, hand, hand_model("M"), params)
    state = evaluator.start()
    priced = 0
    for group in group_members(touches)[:8]:
        step = evaluator.extend(state, tuple(t.finger for t in group))
        features, fixed = step_features(step, evaluator.solver.cost_weights)
        assert step.cost == pytest.approx(theta_of(params) @ features + fixed, rel=1e-9, abs=1e-12)
        priced += step.succession is not None
        state = step.state
    assert priced == 7  # every group after the first is a single note after a single note


def test_params_with_round_trips_theta():
    theta = np.arange(1.0, len(FEATURE_NAMES) + 1)
    learned = params_with(DEFAULT_PARAMS, theta, touch_cost_ratio=2.0)
    assert np.allclose(theta_of(learned), theta)
    assert learned.average_touch_cost == pytest.approx(2 * DEFAULT_PARAMS.average_touch_cost)


def test_contrasts_of_a_fingered_scale(scales):
    contrasts = hand_contrasts(scales.touches(Hand.RIGHT), Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS, count=5)
    assert len(contrasts) == 5
    for contrast in contrasts:
        assert contrast.human.shape == (len(FEATURE_NAMES),)
        assert 1 <= len(contrast.others) <= 4  # single notes: the other four fingers, less the infeasible
        assert np.all(np.isfinite(contrast.others))
        # the same touches are played either way, so the fingers' total time on keys is close
        on_keys = [FEATURE_NAMES.index(name) for name in FINGER_FEATURES]
        assert contrast.others[:, on_keys].sum(axis=1) == pytest.approx(contrast.human[on_keys].sum(), rel=0.3)
        # and the same number of single-note successions
        successions = slice(len(FEATURE_NAMES) - len(SUCCESSION_CLASSES), None)
        assert np.all(contrast.others[:, successions].sum(axis=1) == contrast.human[successions].sum())


def test_a_contrast_for_every_run_where_the_search_disagrees(scales):
    touches = scales.touches(Hand.RIGHT)
    human = [t.finger for t in touches]
    searched = list(human)
    # two runs of disagreement: notes 3-4 (F G as 2 3 instead of 1 2) and note 10 (B as 4)
    searched[3], searched[4] = 2, 3
    searched[10] = 4 if human[10] != 4 else 3
    contrasts = run_contrasts(touches, Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS, searched)
    assert [c.where for c in contrasts] == [" groups 4-5", " groups 11-11"]
    assert all(len(c.others) == 1 for c in contrasts)
    assert not run_contrasts(touches, Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS, human)


def _random_stacked(seed: int, contrasts: int = 40, alternatives: int = 4, features: int = 5) -> Stacked:
    rng = np.random.default_rng(seed)
    items = []
    for _ in range(contrasts):
        others = rng.random((rng.integers(1, alternatives + 1), features))
        items.append(Contrast(rng.random(features), others, 0.1, np.full(len(others), 0.2), "random"))
    return Stacked.of(items)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([None, 0.5, 3.0]))
def test_choice_loss_gradient_matches_finite_differences(seed, robust):
    stacked = _random_stacked(seed)
    theta = np.random.default_rng(seed + 1).random(5) * 3
    loss, grad = choice_loss(stacked, theta, robust)
    step = 1e-6
    numeric = [(choice_loss(stacked, theta + step * e, robust)[0]
                - choice_loss(stacked, theta - step * e, robust)[0]) / (2 * step) for e in np.eye(5)]
    assert np.allclose(grad, numeric, rtol=1e-5, atol=1e-7)
    assert 0 < loss <= choice_loss(stacked, theta)[0] + 1e-12  # c log(1 + l / c) <= l
    assert window_losses(stacked, theta).mean() == pytest.approx(choice_loss(stacked, theta)[0])


HIDDEN = np.array([5.0, 0.2, 1.0, 3.0, 0.1])


def _hidden_choices(seed: int, count: int, outlier_every: int = 0, signed: tuple[float, ...] = ()) -> Stacked:
    """Synthetic contrasts of 5 options each whose human choice is the cheapest under HIDDEN;
    with ``outlier_every`` n, every n-th human choice costs 40 more on feature 0; ``signed``
    adds a 0/1 feature per hidden weight given, after the five."""
    rng = np.random.default_rng(seed)
    hidden = np.concatenate([HIDDEN, signed])
    items = []
    for k in range(count):
        options = rng.random((5, 5))
        if signed:
            options = np.concatenate([options, rng.integers(0, 2, (5, len(signed)))], axis=1)
        best = int(np.argmin(options @ hidden))
        outlier = outlier_every and k % outlier_every == 0
        human = options[best] + (np.eye(len(hidden))[0] * 40.0 if outlier else 0.0)
        others = np.delete(options, best, axis=0)
        items.append(Contrast(human, others, 0.0, np.zeros(len(others)), "synthetic"))
    return Stacked.of(items)


def test_the_robust_loss_keeps_a_few_outlying_windows_from_setting_the_weights():
    """2 % of the human choices cost far more on feature 0 than their alternatives: the plain mean
    loss lowers feature 0's weight to explain them and misranks the rest; the robust loss does not."""
    stacked = _hidden_choices(5, 500, outlier_every=50)
    plain, _ = fit_theta(stacked, np.ones(5), spread=3.0, robust=None)
    robust, _ = fit_theta(stacked, np.ones(5), spread=3.0, robust=1.0)
    assert human_cheapest(stacked, robust) > human_cheapest(stacked, plain) + 0.05
    assert robust[0] / robust[2] > 2 * plain[0] / plain[2]


def test_fit_finds_the_weights_that_make_human_choices_cheapest():
    """Synthetic contrasts whose human choice is cheapest under hidden weights far from the start."""
    stacked = _hidden_choices(3, 300)
    start = np.ones(5)
    theta, _ = fit_theta(stacked, start, spread=3.0)
    assert human_cheapest(stacked, start) < 0.6
    assert human_cheapest(stacked, theta) > 0.9
    assert choice_loss(stacked, theta)[0] < choice_loss(stacked, start)[0]


def test_fit_learns_signed_plain_weights_beside_the_positive_ones():
    """Two extra features whose hidden weights are -2 and +2 (a bonus and a price), fitted as plain
    numbers after the five positive weights; without_last fits the positive ones alone."""
    stacked = _hidden_choices(11, 400, signed=(-2.0, 2.0))
    start = np.concatenate([np.ones(5), np.zeros(2)])
    theta, _ = fit_theta(stacked, start, spread=3.0, linear=2, linear_spread=10.0)
    assert theta[5] < -0.5 < 0.5 < theta[6] and np.all(theta[:5] > 0)
    alone, _ = fit_theta(stacked.without_last(2, start), start[:5], spread=3.0)
    assert human_cheapest(stacked, theta) > human_cheapest(stacked, np.concatenate([alone, [0.0, 0.0]])) + 0.1
    assert np.allclose(stacked.without_last(2, theta).margins(theta[:5]), stacked.margins(theta))


def test_training_files_leave_out_the_pig_test_set(tmp_path):
    for name in ("001-1_fingering.txt", "030-2_fingering.txt", "031-1_fingering.txt", "031-2_fingering.txt",
                 "150-1_fingering.txt", "notes.md"):
        (tmp_path / name).write_text("", encoding="utf-8")
    files, skipped = training_files([tmp_path])
    assert [f.name for f in files] == ["031-1_fingering.txt", "031-2_fingering.txt", "150-1_fingering.txt"]
    assert skipped == 2


def test_validation_split_keeps_a_piece_together(tmp_path):
    files = [tmp_path / f"{n:03d}-{a}_fingering.txt" for n in range(31, 61) for a in (1, 2)]
    train, held = split_validation(files, 0.2)
    assert len(held) == 12 and len(train) == 48
    assert {f.name[:3] for f in train}.isdisjoint({f.name[:3] for f in held})
    assert split_validation(files, 0.0) == (files, [])


def test_search_rounds_keep_the_runs_of_every_round(fixtures, tmp_path):
    from pianofinger.learning.fit import fit_params

    source = tmp_path / "031-1_fingering.txt"
    source.write_text((fixtures / "fingered_scales.txt").read_text())
    options = dict(windows=3, search_pieces=1, validation=0.0, jobs=1)
    one = fit_params([tmp_path], search_rounds=1, **options)
    two = fit_params([tmp_path], search_rounds=2, **options)
    assert one.search_contrasts > 0  # the search does not play the textbook scale
    assert two.search_contrasts >= one.search_contrasts
