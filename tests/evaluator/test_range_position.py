"""Where a note lies among the notes around it: the range classes, and their prices in the cost."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pianofinger.evaluator.costs import COST_TERMS
from pianofinger.evaluator.params import HAND_SET_PARAMS
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.evaluator.range_position import (
    RANGE_CLASSES,
    RANGE_PARTS,
    RANGE_WIDTHS,
    RANGE_WINDOW,
    range_class,
    range_contexts,
)
from pianofinger.hand import hand_model
from pianofinger.touches import Hand, Touch, check_touches

TERM = COST_TERMS["range_position"].index


def names(pitches, fingers, mirrored):
    """Class names of each note of single-note groups ``pitches`` played with ``fingers``."""
    contexts = range_contexts([[p] for p in pitches], mirrored)
    return [RANGE_CLASSES[range_class(f, row[0])] for f, row in zip(fingers, contexts)]


def test_classes_are_named_uniquely_by_finger_place_width_and_hand():
    assert len(RANGE_CLASSES) == len(set(RANGE_CLASSES)) == 5 * RANGE_PARTS * len(RANGE_WIDTHS) * 2
    assert RANGE_CLASSES[0] == "1 at 1/5 of 0-4 right"
    assert RANGE_CLASSES[-1] == "5 at 5/5 of 13+ left"


def test_a_note_is_placed_from_the_thumbs_side_of_the_range_of_its_neighbours():
    # C D E F G: a fifth wide; the right hand's thumb side is low, the left hand's high
    right = names([60, 62, 64, 65, 67], [1, 2, 3, 4, 5], mirrored=False)
    assert right == ["1 at 1/5 of 5-7 right", "2 at 2/5 of 5-7 right", "3 at 3/5 of 5-7 right",
                     "4 at 4/5 of 5-7 right", "5 at 5/5 of 5-7 right"]
    left = names([60, 62, 64, 65, 67], [5, 4, 3, 2, 1], mirrored=True)
    assert left == ["5 at 5/5 of 5-7 left", "4 at 4/5 of 5-7 left", "3 at 3/5 of 5-7 left",
                    "2 at 2/5 of 5-7 left", "1 at 1/5 of 5-7 left"]


def test_a_repeated_key_sits_in_the_middle_of_a_narrow_range():
    assert names([60, 60, 60], [3, 3, 3], mirrored=False) == ["3 at 3/5 of 0-4 right"] * 3


def test_only_the_groups_within_the_window_make_a_notes_range():
    near = [60, 62] * RANGE_WINDOW + [61]
    far = near + [90]  # just beyond the window of group RANGE_WINDOW, within that of the next
    before, after = range_contexts([[p] for p in near], False), range_contexts([[p] for p in far], False)
    assert after[:RANGE_WINDOW + 1] == before[:RANGE_WINDOW + 1]
    assert after[RANGE_WINDOW + 1] != before[RANGE_WINDOW + 1]


def test_every_note_of_a_chord_gets_its_own_place():
    contexts = range_contexts([[48, 60, 64, 67]], mirrored=False)[0]
    places = [RANGE_CLASSES[range_class(1, c)].split()[2] for c in contexts]
    assert places == ["1/5", "4/5", "5/5", "5/5"]  # 0, 12, 16 and 19 of 19 semitones
    assert "13+" in RANGE_CLASSES[range_class(1, contexts[0])]


@given(st.lists(st.integers(40, 90), min_size=1, max_size=12), st.integers(1, 5))
def test_a_left_hand_note_has_the_left_hand_class_of_the_mirrored_right_hand_note(pitches, finger):
    right = names(pitches, [finger] * len(pitches), mirrored=False)
    left = names([120 - p for p in pitches], [finger] * len(pitches), mirrored=True)
    assert left == [name.replace(" right", " left") for name in right]


def _touches(pitches, hand):
    touches = []
    for k, group in enumerate(pitches):
        for p in group:
            touches.append(Touch(index=len(touches), pitch=p, start=0.5 * k, end=0.5 * k + 0.4, intensity=0.6,
                                 liaison=0.0, hand=hand))
    return check_touches(touches)


@pytest.mark.parametrize("hand", list(Hand))
def test_each_note_adds_the_price_of_its_class_times_the_cost_weight(hand):
    mirrored = hand is Hand.LEFT
    pitches = [[60], [64], [62, 67]] if hand is Hand.RIGHT else [[60], [56], [53, 58]]
    fingering = [(1,), (3,), (2, 5)] if hand is Hand.RIGHT else [(1,), (3,), (5, 2)]
    touches = _touches(pitches, hand)
    contexts = range_contexts(pitches, mirrored)
    prices = {RANGE_CLASSES[range_class(f, c)]: 0.125 * (i + 1)
              for i, (f, c) in enumerate((f, c) for fs, row in zip(fingering, contexts) for f, c in zip(fs, row))}
    assert len(prices) == 4
    plain = HAND_SET_PARAMS
    priced = dataclasses.replace(plain, range_prices=prices, cost_weights={"range_position": 2.0})
    steps = {}
    for params in (plain, priced):
        evaluator = PassageEvaluator(touches, hand, hand_model("M"), params)
        state, steps[params is priced] = evaluator.start(), []
        for fingers in fingering:
            step = evaluator.extend(state, fingers)
            steps[params is priced].append(step)
            state = step.state
    assert [s.raw[TERM] for s in steps[True]] == pytest.approx([0.125, 0.25, 0.375 + 0.5])  # the first group too
    assert [s.cost - p.cost for s, p in zip(steps[True], steps[False])] == pytest.approx([0.25, 0.5, 1.75])
    others = np.arange(len(COST_TERMS)) != TERM
    assert all(np.allclose(s.raw[others], p.raw[others]) for s, p in zip(steps[True], steps[False]))
