"""Finger successions, skips and chord fingerings: their classes, and their prices in the cost of a passage."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pianofinger.evaluator.costs import COST_TERMS
from pianofinger.evaluator.params import HAND_SET_PARAMS
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.evaluator.succession import (
    CHORD_CLASSES,
    CHORD_WIDEST,
    INTERVAL_BUCKETS,
    SKIP_CLASSES,
    SKIP_WIDEST,
    SUCCESSION_CLASSES,
    chord_class,
    chord_classes,
    class_index,
    interval_bucket,
    skip_class,
    succession_class,
)
from pianofinger.hand import hand_model
from pianofinger.touches import Hand, Touch, check_touches

MODEL = hand_model("M")


def test_classes_are_named_uniquely_by_finger_pair_interval_and_key_colours():
    assert len(SUCCESSION_CLASSES) == len(set(SUCCESSION_CLASSES)) == 25 * len(INTERVAL_BUCKETS) * 4
    assert [class_index(name) for name in SUCCESSION_CLASSES] == list(range(len(SUCCESSION_CLASSES)))


def test_the_class_knows_the_colours_of_both_keys():
    # the thumb passing under finger 3, up a semitone or a tone, between each pair of key colours
    for low, high, colours in [(64, 65, "ww"), (60, 61, "wb"), (61, 62, "bw"), (61, 63, "bb")]:
        assert SUCCESSION_CLASSES[succession_class(3, low, 1, high, mirrored=False)] == f"31 +1..+2 {colours}"
    # colours are the keys', in either hand
    assert SUCCESSION_CLASSES[succession_class(2, 63, 3, 61, mirrored=True)] == "23 +1..+2 bb"
    assert SUCCESSION_CLASSES[succession_class(2, 62, 3, 61, mirrored=True)] == "23 +1..+2 wb"


@given(st.integers(-100, 100))
def test_every_interval_falls_in_the_one_bucket_that_holds_it(semitones):
    name, low, high = INTERVAL_BUCKETS[interval_bucket(semitones)]
    assert low <= semitones <= high


def test_the_left_hand_counts_intervals_away_from_its_thumb():
    # a minor third from finger 2 to finger 4: up in the right hand, down in the left
    right = succession_class(2, 60, 4, 63, mirrored=False)
    left = succession_class(2, 60, 4, 57, mirrored=True)
    assert SUCCESSION_CLASSES[right] == "24 +3..+4 wb" and SUCCESSION_CLASSES[left] == "24 +3..+4 ww"
    assert SUCCESSION_CLASSES[succession_class(3, 64, 1, 65, mirrored=False)] == "31 +1..+2 ww"  # thumb under
    assert SUCCESSION_CLASSES[succession_class(3, 64, 1, 65, mirrored=True)] == "31 -2..-1 ww"


def _touches(groups, hand=Hand.RIGHT):
    touches, t = [], 0.0
    for pitches in groups:
        touches += [Touch(0, p, t, t + 0.3, 0.6, 1.0, hand) for p in pitches]
        t += 0.3
    return check_touches(touches)


def _play(touches, fingering, params, hand=Hand.RIGHT):
    evaluator = PassageEvaluator(touches, hand, MODEL, params)
    state, steps = evaluator.start(), []
    for fingers in fingering:
        steps.append(evaluator.extend(state, fingers))
        state = steps[-1].state
    return steps


@pytest.mark.parametrize("hand", list(Hand))
def test_a_succession_adds_its_price_times_the_cost_weight_to_the_step(hand):
    pitches = [[60], [64], [62, 67]] if hand is Hand.RIGHT else [[60], [57], [48, 53]]
    fingering = [(1,), (3,), (2, 4)] if hand is Hand.RIGHT else [(1,), (3,), (4, 2)]
    touches = _touches(pitches, hand)
    plain = _play(touches, fingering, HAND_SET_PARAMS, hand)
    name = "13 +3..+4 ww"
    priced = dataclasses.replace(HAND_SET_PARAMS, succession_prices={name: 0.25},
                                 cost_weights={"succession": 2.0})
    steps = _play(touches, fingering, priced, hand)
    assert [s.succession for s in steps] == [None, class_index(name), None]  # chords have no succession
    assert steps[1].cost == pytest.approx(plain[1].cost + 0.5, rel=1e-12)
    assert steps[2].cost == pytest.approx(plain[2].cost, rel=1e-12)
    others = np.arange(len(COST_TERMS)) != COST_TERMS["succession"].index
    assert np.allclose(steps[1].raw[others], plain[1].raw[others])


def test_chord_classes_are_named_uniquely_by_finger_pair_in_hand_order_interval_and_hand():
    assert len(CHORD_CLASSES) == len(set(CHORD_CLASSES)) == 10 * CHORD_WIDEST * 2
    assert CHORD_CLASSES[chord_class(1, 5, 12, mirrored=False)] == "15 chord 12 right"
    assert CHORD_CLASSES[chord_class(1, 5, 12, mirrored=True)] == "15 chord 12 left"
    assert CHORD_CLASSES[chord_class(2, 4, 30, False)] == CHORD_CLASSES[chord_class(2, 4, CHORD_WIDEST, False)] \
        == "24 chord 13+ right"
    assert CHORD_CLASSES[chord_class(3, 4, 0, True)] == "34 chord 1 left"


@given(st.lists(st.integers(0, 11), min_size=1, max_size=4), st.integers(30, 60))
def test_a_left_hand_chord_has_the_left_hand_classes_of_the_mirrored_right_hand_chord(steps, low):
    pitches = [low + sum(steps[:i]) for i in range(len(steps) + 1)]  # up to five notes
    fingers = list(range(1, len(pitches) + 1))
    mirrored = [2 * low - p for p in reversed(pitches)]  # the same chord reflected about the lowest note
    right = [CHORD_CLASSES[i] for i in chord_classes(fingers, pitches, mirrored=False)]
    left = [CHORD_CLASSES[i] for i in chord_classes(list(reversed(fingers)), mirrored, mirrored=True)]
    assert len(right) == len(pitches) - 1
    assert left == [name.replace(" right", " left") for name in right]


def test_crossed_chord_fingers_have_no_class():
    assert chord_classes((3, 2), (60, 64), mirrored=False) == ()
    assert chord_classes((2, 3), (60, 64), mirrored=True) == ()


@pytest.mark.parametrize("hand", list(Hand))
def test_a_chord_adds_the_prices_of_its_neighbouring_fingers_times_the_cost_weight(hand):
    pitches = [[60, 64, 67], [62], [60, 72]] if hand is Hand.RIGHT else [[53, 57, 60], [59], [48, 60]]
    fingering = [(1, 3, 5), (2,), (1, 5)] if hand is Hand.RIGHT else [(5, 3, 1), (2,), (5, 1)]
    touches = _touches(pitches, hand)
    plain = _play(touches, fingering, HAND_SET_PARAMS, hand)
    first = ("13 chord 4", "35 chord 3") if hand is Hand.RIGHT else ("13 chord 3", "35 chord 4")
    other = Hand.LEFT if hand is Hand.RIGHT else Hand.RIGHT
    prices = {f"{first[0]} {hand.value}": 0.25, f"{first[1]} {hand.value}": 0.5, f"15 chord 12 {hand.value}": 1.0,
              f"14 chord 12 {hand.value}": 8.0, f"15 chord 12 {other.value}": 16.0}  # the other hand's: not paid
    priced = dataclasses.replace(HAND_SET_PARAMS, chord_prices=prices, cost_weights={"chord_shape": 2.0})
    steps = _play(touches, fingering, priced, hand)
    assert steps[0].cost == pytest.approx(plain[0].cost + 2.0 * 0.75, rel=1e-12)  # the first group pays too
    assert steps[1].cost == pytest.approx(plain[1].cost, rel=1e-12)  # a single note pays no chord price
    assert steps[2].cost == pytest.approx(plain[2].cost + 2.0 * 1.0, rel=1e-12)
    index = COST_TERMS["chord_shape"].index
    assert [s.raw[index] for s in steps] == pytest.approx([0.75, 0.0, 1.0])


def test_skip_classes_are_named_uniquely_by_finger_pair_signed_interval_and_hand():
    assert len(SKIP_CLASSES) == len(set(SKIP_CLASSES)) == 25 * (2 * SKIP_WIDEST + 1) * 2
    assert SKIP_CLASSES[skip_class(1, 60, 3, 64, mirrored=False)] == "13 skip +4 right"
    assert SKIP_CLASSES[skip_class(1, 64, 3, 60, mirrored=True)] == "13 skip +4 left"
    assert SKIP_CLASSES[skip_class(2, 60, 1, 60, mirrored=False)] == "21 skip 0 right"
    assert SKIP_CLASSES[skip_class(5, 80, 1, 60, mirrored=False)] == SKIP_CLASSES[skip_class(5, 72, 1, 60, False)]
    assert SKIP_CLASSES[skip_class(5, 72, 1, 60, mirrored=False)] == "51 skip -12- right"
    assert SKIP_CLASSES[skip_class(1, 60, 5, 90, mirrored=False)] == "15 skip +12+ right"


@given(st.integers(1, 5), st.integers(1, 5), st.integers(30, 90), st.integers(-20, 20))
def test_a_left_hand_skip_has_the_left_hand_class_of_the_mirrored_right_hand_skip(a, b, pitch, semitones):
    right = SKIP_CLASSES[skip_class(a, pitch, b, pitch + semitones, mirrored=False)]
    assert SKIP_CLASSES[skip_class(a, pitch, b, pitch - semitones, mirrored=True)] == right.replace(" right", " left")


@pytest.mark.parametrize("hand", list(Hand))
def test_a_skip_adds_its_price_times_the_cost_weight_to_the_third_single_note_only(hand):
    # C E D F, then a chord and two single notes: skips at the third and fourth notes only
    pitches = [[60], [64], [62], [65], [60, 67], [62], [64]]
    fingering = [(1,), (3,), (2,), (4,), (1, 5), (2,), (3,)]
    if hand is Hand.LEFT:
        pitches = [[120 - p for p in reversed(group)] for group in pitches]
        fingering = [tuple(reversed(f)) for f in fingering]
    touches = _touches(pitches, hand)
    plain = _play(touches, fingering, HAND_SET_PARAMS, hand)
    prices = {f"12 skip +2 {hand.value}": 0.25, f"34 skip +1 {hand.value}": 0.5, f"23 skip +2 {hand.value}": 8.0}
    priced = dataclasses.replace(HAND_SET_PARAMS, skip_prices=prices, cost_weights={"skip_succession": 2.0})
    steps = _play(touches, fingering, priced, hand)
    index = COST_TERMS["skip_succession"].index
    assert [s.raw[index] for s in steps] == pytest.approx([0.0, 0.0, 0.25, 0.5, 0.0, 0.0, 0.0])
    assert [s.cost - p.cost for s, p in zip(steps, plain)] == pytest.approx([0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0])


def test_a_skip_over_a_repeated_finger_is_priced_from_that_finger():
    # 2 on D, 2 again on C, then E: the finger two back is the one that played the middle note too
    touches = _touches([[62], [60], [64]])
    priced = dataclasses.replace(HAND_SET_PARAMS, skip_prices={"23 skip +2 right": 0.25})
    steps = _play(touches, [(2,), (2,), (3,)], priced)
    assert steps[2].raw[COST_TERMS["skip_succession"].index] == pytest.approx(0.25)
