"""Evaluating a fingering of a passage (evaluate_fingering, PassageEvaluator): verdicts, terms, symmetry."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pianofinger import keyboard as kb
from pianofinger.evaluator import (
    COST_TERMS,
    DEFAULT_PARAMS,
    HAND_SET_PARAMS,
    ModelParams,
    PassageEvaluator,
    evaluate_fingering,
    fingers_from_groups,
)
from pianofinger.evaluator import pose as pose_module
from pianofinger.evaluator.pose_cache import reset_shared_pose_cache
from pianofinger.hand import flat_span, hand_model
from pianofinger.touches import Hand, Touch, check_touches

C_MAJOR = [60, 62, 64, 65, 67, 69, 71, 72]


def line(pitches, hand=Hand.RIGHT, step=0.25, intensity=0.6, liaison=1.0):
    """One note after another, ``step`` seconds each."""
    return check_touches(
        [Touch(0, p, i * step, (i + 1) * step, intensity, liaison, hand) for i, p in enumerate(pitches)]
    )


def chord(pitches, hand=Hand.RIGHT, start=0.0, end=1.0):
    return check_touches([Touch(0, p, start, end, 0.6, 0.5, hand) for p in pitches])


def fingers(text: str) -> list[int]:
    return [int(c) for c in text]


# --- infeasible fingerings ----------------------------------------------------------------------


def assert_infeasible(evaluation, *words):
    assert not evaluation.feasible
    assert evaluation.cost == math.inf
    assert evaluation.reason and all(w in evaluation.reason for w in words), evaluation.reason
    assert set(evaluation.terms) == set(COST_TERMS)


def test_one_finger_on_two_simultaneous_keys():
    evaluation = evaluate_fingering(chord([60, 64]), [1, 1])
    assert_infeasible(evaluation, "one finger on two simultaneous keys", "C4")
    assert evaluation.failed_group == 0


def test_a_repeated_finger_with_no_time_to_lift():
    touches = line([60, 62], step=0.05)
    evaluation = evaluate_fingering(touches, [2, 2])
    assert_infeasible(evaluation, "finger 2", "no time to lift", "C4", "D4")
    assert evaluation.failed_group == 1  # the second note cannot follow the first
    repeated = line([60, 60], step=0.05)
    assert_infeasible(evaluate_fingering(repeated, [3, 3]), "no time to lift")
    # the same at a walking pace is fine
    assert evaluate_fingering(line([60, 60], step=0.4), [3, 3]).feasible


def test_a_span_too_wide_for_the_medium_hand():
    # C4 + A5, a thirteenth (282 mm between key centres), is beyond any posture of the M hand
    assert_infeasible(evaluate_fingering(chord([60, 81]), [1, 5]), "span too wide", "fingers [1, 5]", "C4")


@pytest.mark.parametrize("top", [72, 74])
def test_octave_and_ninth_are_within_the_medium_hand(top):
    # reference sheet 2.3: the M hand should reach a ninth (188 mm between key centres)
    assert evaluate_fingering(chord([60, top]), [1, 5]).feasible


@pytest.mark.parametrize(("size", "top", "interval"), [("M", 77, "eleventh"), ("S", 76, "tenth")])
def test_a_chord_wider_than_the_flat_span_is_infeasible(size, top, interval):
    # Boyle et al.: a hand whose flat 1-5 span is below the distance between the key centres
    # cannot play the interval (a tenth needs about 21.6 cm), though the model's joint limits
    # would let a hyperextended thumb and little finger reach a little further
    model = hand_model(size)
    assert flat_span(model) < kb.key_center_x(top) - kb.key_center_x(60)
    assert_infeasible(evaluate_fingering(chord([60, top]), [1, 5], model=model), "span too wide")


def test_larger_hands_reach_further():
    # the largest span (in semitones above C4) that each hand can play with 1 and 5
    def widest(size):
        model = hand_model(size)
        return max(top for top in range(72, 82) if evaluate_fingering(chord([60, top]), [1, 5], model=model).feasible)

    small, medium, large = widest("S"), widest("M"), widest("L")
    assert small <= medium <= large and small < large, (small, medium, large)


def test_a_key_out_of_reach():
    # a wrist kept 45-50 cm in front of the keys cannot bring a fingertip onto one
    params = ModelParams(wrist_y=(-0.5, -0.45))
    assert_infeasible(evaluate_fingering(line([60]), [3], params=params), "key out of reach", "C4")


def test_infeasible_reasons_name_the_measure(fixtures):
    from pianofinger import load_piece

    touches = load_piece(fixtures / "chord_progression.musicxml").right
    groups = [(1, 1, 5), (1, 3, 5), (1, 2, 5), (1, 3, 5)]
    evaluation = evaluate_fingering(touches, fingers_from_groups(touches, groups))
    assert_infeasible(evaluation, "one finger on two simultaneous keys", "measure 1")


# --- argument errors -----------------------------------------------------------------------------


def test_wrong_number_of_fingers_raises():
    touches = line(C_MAJOR[:3])
    with pytest.raises(ValueError, match="Expected 3 fingers"):
        evaluate_fingering(touches, [1, 2])
    with pytest.raises(ValueError):
        evaluate_fingering(touches, [1, 2, 3, 4])


@pytest.mark.parametrize("bad", [0, 6, -1])
def test_fingers_outside_1_to_5_raise(bad):
    with pytest.raises(ValueError, match="1-5"):
        evaluate_fingering(line([60, 62]), [1, bad])


def test_fingers_from_groups():
    touches = chord([67, 60, 64])
    assert fingers_from_groups(touches, [(1, 3, 5)]) == (1, 3, 5)
    with pytest.raises(ValueError):
        fingers_from_groups(touches, [(1, 3)])
    with pytest.raises(ValueError):
        fingers_from_groups(touches, [(1, 3, 5), (1,)])


def test_no_touches_cost_nothing():
    evaluation = evaluate_fingering((), ())
    assert evaluation.feasible and evaluation.cost == 0.0


# --- the verdict on feasible fingerings ----------------------------------------------------------


def test_terms_sum_to_cost_and_are_non_negative():
    evaluation = evaluate_fingering(line(C_MAJOR), fingers("12312345"))
    assert evaluation.feasible and evaluation.reason is None
    assert list(evaluation.terms) == list(COST_TERMS)
    assert sum(evaluation.terms.values()) == pytest.approx(evaluation.cost, rel=1e-12)
    assert all(value >= 0.0 for value in evaluation.terms.values()), evaluation.terms
    assert 0.0 < evaluation.cost < math.inf
    assert evaluation.terms["reach"] < 0.01 * evaluation.cost  # every key was reached


def test_a_finger_hopping_along_a_line_pays_legato_break_and_a_chord_moved_as_a_block_chord_legato_break():
    # the thumb plays C4 then D4 legato, 0.15 s apart: the line loses legato
    hop = evaluate_fingering(line([60, 62], step=0.15), [1, 1], params=HAND_SET_PARAMS)
    assert hop.terms["legato_break"] > 0.0 and hop.terms["chord_legato_break"] == 0.0
    # the sixth C4-A4 moved up a step with the same fingers, 1-5 and 1-5
    block = check_touches([Touch(0, p, start, start + 0.15, 0.6, 1.0, Hand.RIGHT)
                           for start, pair in ((0.0, (60, 69)), (0.15, (62, 71))) for p in pair])
    moved = evaluate_fingering(block, [1, 5, 1, 5], params=HAND_SET_PARAMS)
    assert moved.terms["chord_legato_break"] > 0.0 and moved.terms["legato_break"] == 0.0
    # the hand-set weights are equal, so the split changes no hand-set cost
    assert HAND_SET_PARAMS.cost_weight("legato_break") == HAND_SET_PARAMS.cost_weight("chord_legato_break")


def test_samples_are_the_integrand():
    evaluation = evaluate_fingering(line(C_MAJOR), fingers("12312345"))
    times = [t for t, _ in evaluation.samples]
    assert times == sorted(times) and len(times) >= len(C_MAJOR)
    assert all(g >= 0.0 for _, g in evaluation.samples)


def test_evaluation_is_deterministic():
    touches = line(C_MAJOR + C_MAJOR[-2::-1])
    fs = fingers("123123454321321")
    first = evaluate_fingering(touches, fs)
    second = evaluate_fingering(touches, fs)
    assert first.cost == second.cost
    assert first.terms == second.terms


def test_evaluation_does_not_depend_on_what_ran_before():
    touches = line([60, 64, 67, 72])
    before = evaluate_fingering(touches, [1, 2, 3, 5]).cost
    evaluate_fingering(line([53, 61, 70, 80]), [1, 2, 4, 5])
    assert evaluate_fingering(touches, [1, 2, 3, 5]).cost == before


def test_continuing_the_poses_of_a_looser_tolerance_changes_nothing(monkeypatch):
    # costing a fingering whose poses a looser solve (the search's) began gives the costs of a
    # solve from scratch, with fewer Powell runs begun
    touches = line(C_MAJOR + C_MAJOR[-2::-1])
    fs = fingers("123123454321321")
    looser = dataclasses.replace(DEFAULT_PARAMS, pose_ftol=1e-2)
    begun = []
    start = pose_module.powell_start
    monkeypatch.setattr(pose_module, "powell_start", lambda *args: begun.append(1) or start(*args))

    def evaluation(**options):
        begun.clear()
        found = evaluate_fingering(touches, fs, **options)
        return found, len(begun)

    reset_shared_pose_cache()
    evaluator = PassageEvaluator(touches, Hand.RIGHT, hand_model("M"), looser, keep_runs=True)
    state = evaluator.start()
    for finger in fs:
        state = evaluator.extend(state, (finger,)).state
    continued, continued_begun = evaluation(looser=looser)
    reset_shared_pose_cache()
    fresh, fresh_begun = evaluation()
    assert (continued.cost, continued.terms, continued.shares) == (fresh.cost, fresh.terms, fresh.shares)
    assert continued.solves == fresh.solves > 0
    assert continued_begun < fresh_begun


@pytest.mark.parametrize("change", [{"tip_speed": 0.5}, {"pose_ftol": 1e-4}])
def test_looser_parameters_must_differ_only_by_a_looser_pose_tolerance(change):
    with pytest.raises(ValueError, match="looser"):
        evaluate_fingering(line([60, 62]), [1, 2], looser=dataclasses.replace(DEFAULT_PARAMS, **change))


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="model limitation: with the hand-set weights (hand_motion 100) the wrist jumps between the "
    "independently solved poses where the thumb passes under: the textbook 123 12345 costs 12.98 (hand_motion "
    "11.46) against 11.35 for 1234 1234 (9.83); the learned weights rank them right (the next test). Which one "
    "costs less turns on local minima of the pose: with BLAS's rounding on an AMD machine 1234 1234 cost 45.5",
)
def test_textbook_c_major_fingering_is_cheapest():
    touches = line(C_MAJOR)
    costs = {f: evaluate_fingering(touches, fingers(f), params=HAND_SET_PARAMS).cost
             for f in ("12312345", "12341234", "11111111")}
    assert costs["12312345"] < costs["12341234"], costs
    assert costs["12312345"] < costs["11111111"], costs


def test_textbook_c_major_fingering_is_cheapest_with_the_learned_weights():
    touches = line(C_MAJOR)
    costs = {f: evaluate_fingering(touches, fingers(f)).cost for f in ("12312345", "12341234")}
    assert costs["12312345"] < costs["12341234"], costs


def test_neighbouring_fingers_hold_neighbouring_keys_more_cheaply():
    # C4+D4 held: 1-2 and 2-3 are the natural fingers, 1-3 spreads the hand; with the relaxed
    # fingertips at different depths the model had it the other way round
    dyad = check_touches([Touch(0, p, 0.0, 0.5, 0.6, 1.0, Hand.RIGHT) for p in (60, 62)])
    cost = {f: evaluate_fingering(dyad, fingers(f)).cost for f in ("12", "23", "13")}
    assert cost["12"] < cost["13"] and cost["23"] < cost["13"], cost


def test_incremental_extension_equals_the_whole_evaluation():
    touches = line([60, 62, 64, 65, 67])
    fs = [1, 2, 3, 1, 2]
    evaluator = PassageEvaluator(touches, Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS)
    state = evaluator.start()
    total = 0.0
    for f in fs:
        step = evaluator.extend(state, (f,))
        assert step.state is not None
        total += step.cost
        state = step.state
    total += evaluator.finish(state).cost
    assert total == pytest.approx(evaluate_fingering(touches, fs).cost, rel=1e-9)


# --- the left hand is the mirror image of the right ----------------------------------------------


def test_keyboard_is_mirror_symmetric_about_d():
    # C#/D# lie 9.40/37.60 mm from C, symmetric about D at 23.5 mm; F#/G#/A# likewise about G#,
    # and the white keys are equally spaced: reflecting about any D maps keys onto keys.
    d4 = kb.key_center_x(62)
    for pitch in range(21, 109):
        image = 124 - pitch
        if not 21 <= image <= 108:
            continue
        assert kb.is_black(image) == kb.is_black(pitch)
        assert kb.key_center_x(image) == pytest.approx(2 * d4 - kb.key_center_x(pitch), abs=1e-12)
        if 22 <= image <= 107 and 22 <= pitch <= 107:  # the end keys lack a neighbour
            polygon = kb.key_top_polygon(pitch)
            mirrored = np.column_stack([2 * d4 - polygon[:, 0], polygon[:, 1]])
            image_polygon = kb.key_top_polygon(image)
            assert sorted(map(tuple, mirrored.round(9))) == sorted(map(tuple, image_polygon.round(9)))


@pytest.mark.parametrize(
    ("right", "fs"),
    [
        pytest.param([62, 64, 65, 67, 69], "12345", id="D-A 12345"),  # D4 E4 F4 G4 A4 against D4 C4 B3 A3 G3
        pytest.param([62, 64, 65, 67, 69], "12312", id="D-A 12312"),
    ],
)
def test_left_hand_mirror_costs_about_the_same(right, fs):
    left = [124 - p for p in right]
    cost_right = evaluate_fingering(line(right), fingers(fs)).cost
    cost_left = evaluate_fingering(line(left, Hand.LEFT), fingers(fs)).cost
    assert cost_left == pytest.approx(cost_right, rel=0.10), (cost_right, cost_left)


def test_left_hand_mirror_chord():
    # fingers are given per touch, in pitch order: the left thumb takes the top note
    right = evaluate_fingering(chord([62, 66, 69]), [1, 3, 5])
    left = evaluate_fingering(chord([55, 58, 62], Hand.LEFT), [5, 3, 1])
    assert left.feasible and right.feasible
    assert left.cost == pytest.approx(right.cost, rel=0.10)
    # the same chord with the left hand turned round (thumb on the bottom note) is out of reach
    assert not evaluate_fingering(chord([55, 58, 62], Hand.LEFT), [1, 3, 5]).feasible


def test_left_hand_infeasibility_mirrors_the_right():
    right = evaluate_fingering(chord([60, 81]), [1, 5])
    left = evaluate_fingering(chord([124 - 81, 124 - 60], Hand.LEFT), [5, 1])
    assert not right.feasible and not left.feasible
    assert "span too wide" in left.reason


SYMMETRIC_PASSAGES = [
    ([62, 64, 65, 67, 69], "12345"),
    ([62, 64, 65, 67, 69], "12312"),
    ([62, 64, 66, 67, 69, 70], "123123"),  # with black keys
    ([64, 62, 60, 59], "3213"),  # 3 crossing over the thumb
    (C_MAJOR, "12312345"),
]


def symmetric_costs(right, fs, params=None):
    """Costs of a right-hand passage and of its left-hand mirror about D4, each an octave down, as is and up."""
    costs = []
    for octave in (-12, 0, 12):
        costs.append(evaluate_fingering(line([p + octave for p in right]), fingers(fs), params=params))
        costs.append(evaluate_fingering(line([124 - p - octave for p in right], Hand.LEFT), fingers(fs),
                                        params=params))
    return costs


def priced_alike_in_both_hands(params):
    """``params`` with the right hand's chord, skip and range prices given to the left hand too."""
    def alike(prices):
        right = {name.removesuffix(" right"): price for name, price in prices.items() if name.endswith(" right")}
        return {f"{name} {hand}": price for name, price in right.items() for hand in ("right", "left")}

    return dataclasses.replace(params, chord_prices=alike(params.chord_prices), skip_prices=alike(params.skip_prices),
                               range_prices=alike(params.range_prices))


def test_cost_is_invariant_under_octave_transposition_and_mirroring():
    # an exact symmetry of the keyboard and of G, kept exactly: every configuration's pose
    # is solved with its first target at x = 0 and moved to its place (passage.py); the hands
    # mirror each other exactly where their counted prices are the same
    alike = priced_alike_in_both_hands(DEFAULT_PARAMS)
    for right, fs in SYMMETRIC_PASSAGES:
        evaluations = symmetric_costs(right, fs, alike)
        assert all(e.feasible for e in evaluations)
        costs = [e.cost for e in evaluations]
        assert max(costs) == pytest.approx(min(costs), rel=1e-9), (right, fs, costs)


def test_with_the_shipped_prices_each_hand_is_invariant_under_octave_transposition():
    for right, fs in SYMMETRIC_PASSAGES:
        costs = [e.cost for e in symmetric_costs(right, fs)]
        for hand_costs in (costs[0::2], costs[1::2]):
            assert max(hand_costs) == pytest.approx(min(hand_costs), rel=1e-9), (right, fs, costs)
