"""Chord and skip prices counted from fingered scores, and their place in the fit."""

from __future__ import annotations

import numpy as np
import pytest

from pianofinger import load_piece
from pianofinger.evaluator.costs import COST_TERMS
from pianofinger.evaluator.params import ModelParams
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.evaluator.range_position import RANGE_CLASSES, range_class, range_contexts
from pianofinger.evaluator.succession import CHORD_CLASSES, SKIP_CLASSES, chord_class, skip_class
from pianofinger.hand import hand_model
from pianofinger.learning.counted import (
    CHORD_PRICE_SCALE,
    RANGE_PRICE_SCALE,
    SKIP_PRICE_SCALE,
    SMOOTHING,
    chord_prices,
    class_counts,
    range_prices,
    skip_prices,
)
from pianofinger.learning.contrasts import step_features
from pianofinger.learning.fit import theta_of
from pianofinger.timeline import group_members
from pianofinger.touches import Hand


@pytest.fixture
def chords(fixtures):
    """Triads in the right hand (135 on C-E-G twice, on D-F-A; 125 on E-G-C), octaves in the
    left (15 twice, 14 once, one with G3 unfingered) and D5 struck twice by finger 2."""
    return fixtures / "fingered_chords.txt"


def test_counts_take_neighbouring_fingers_thumb_side_first(chords):
    counts = class_counts([chords]).chords
    expected = {"13 chord 4 right": 2, "35 chord 3 right": 2, "13 chord 3 right": 1, "35 chord 4 right": 1,
                "12 chord 3 right": 1, "25 chord 5 right": 1, "15 chord 12 left": 2, "14 chord 12 left": 1}
    assert {CHORD_CLASSES[i]: int(c) for i, c in enumerate(counts) if c} == expected  # G3 unfingered, D5 twice: none


def test_the_commonest_pair_at_an_interval_in_a_hand_is_free_and_rarer_ones_cost_more():
    counts = np.zeros(len(CHORD_CLASSES))
    counts[chord_class(1, 5, 12, mirrored=False)] = 30
    counts[chord_class(1, 4, 12, mirrored=False)] = 10
    counts[chord_class(1, 4, 12, mirrored=True)] = 5  # the left hand counts its own octaves
    prices = chord_prices(counts)
    assert "15 chord 12 right" not in prices and "14 chord 12 left" not in prices  # free
    assert prices["14 chord 12 right"] == pytest.approx(CHORD_PRICE_SCALE * np.log((30 + SMOOTHING) / (10 + SMOOTHING)))
    assert prices["15 chord 12 left"] == pytest.approx(CHORD_PRICE_SCALE * np.log((5 + SMOOTHING) / SMOOTHING))
    assert prices["14 chord 12 right"] < prices["25 chord 12 right"] == prices["12 chord 12 right"]  # never seen
    assert min(prices.values()) > 0
    assert chord_prices(counts, scale=2.0)["14 chord 12 right"] == pytest.approx(2.0 / CHORD_PRICE_SCALE
                                                                                  * prices["14 chord 12 right"])


@pytest.fixture
def melody(fixtures):
    """Single notes in both hands: 123 1 up and, mirrored, down; then a chord, and single notes
    with one unfingered (A4 in the right hand, G2 in the left)."""
    return fixtures / "fingered_melody.txt"


def test_skips_count_single_notes_two_apart_around_any_single_note(melody):
    counts = class_counts([melody]).skips
    # left hand mirrored: E3-C3 with 1-3 is "13 skip +4 left" as C4-E4 is "13 skip +4 right";
    # B2-A2 with 1-2 counts (the unfingered G2 between them), G2-B2 does not
    expected = {"13 skip +4 right": 1, "13 skip +4 left": 1, "21 skip +3 right": 1, "21 skip +3 left": 1,
                "55 skip +4 right": 1, "12 skip +2 left": 1}
    assert {SKIP_CLASSES[i]: int(c) for i, c in enumerate(counts) if c} == expected


def test_skip_prices_are_counted_per_interval_like_chord_prices():
    counts = np.zeros(len(SKIP_CLASSES))
    counts[skip_class(1, 60, 3, 64, mirrored=False)] = 40
    counts[skip_class(2, 60, 4, 64, mirrored=False)] = 10
    counts[skip_class(1, 60, 1, 62, mirrored=False)] = 5  # another interval: its own context
    prices = skip_prices(counts)
    # the commonest at each interval is free; the left hand, which played none, pays nothing
    assert "13 skip +4 right" not in prices and "11 skip +2 right" not in prices
    assert not [name for name in prices if name.endswith(" left")]
    assert prices["24 skip +4 right"] == pytest.approx(SKIP_PRICE_SCALE * np.log((40 + SMOOTHING) / (10 + SMOOTHING)))
    assert prices["24 skip +4 right"] < prices["11 skip +4 right"] == prices["55 skip +4 right"]
    assert prices["12 skip +2 right"] == pytest.approx(SKIP_PRICE_SCALE * np.log((5 + SMOOTHING) / SMOOTHING))


def test_ranges_count_every_fingered_note_in_its_hands_context(melody):
    counts = class_counts([melody]).ranges
    assert counts.sum() == 14  # 8 of the right hand's 9 notes, 6 of the left hand's 7
    left = [RANGE_CLASSES[i] for i, c in enumerate(counts) if c and RANGE_CLASSES[i].endswith(" left")]
    assert sum(counts[RANGE_CLASSES.index(name)] for name in left) == 6


def test_range_prices_free_the_commonest_finger_in_each_context():
    context = range_contexts([[60], [62], [64]], mirrored=False)[0][0]  # the bottom of a narrow figure
    counts = np.zeros(len(RANGE_CLASSES))
    counts[range_class(1, context)] = 30
    counts[range_class(2, context)] = 10
    prices = range_prices(counts)
    assert RANGE_CLASSES[range_class(1, context)] not in prices
    assert prices[RANGE_CLASSES[range_class(2, context)]] == pytest.approx(
        RANGE_PRICE_SCALE * np.log((30 + SMOOTHING) / (10 + SMOOTHING)))
    assert len(prices) == 4  # the other three fingers there; contexts never seen cost nothing


@pytest.mark.parametrize("hand", list(Hand))
@pytest.mark.parametrize("score, term", [("fingered_chords.txt", "chord_shape"),
                                         ("fingered_melody.txt", "skip_succession"),
                                         ("fingered_melody.txt", "range_position")])
def test_step_cost_stays_linear_in_the_learned_parameters_with_counted_prices(fixtures, score, term, hand):
    piece = load_piece(fixtures / score)
    counts = class_counts([fixtures / "fingered_chords.txt", fixtures / "fingered_melody.txt"])
    for mirrored in (False, True):  # so that the melody's 13 up a third costs, in either hand
        counts.skips[skip_class(2, 60, 4, 60 + (-4 if mirrored else 4), mirrored)] += 10
    groups = group_members(piece.touches(hand))
    first = range_contexts([[t.pitch for t in g] for g in groups], hand is Hand.LEFT)[0][0]
    counts.ranges[range_class(groups[0][0].finger % 5 + 1, first)] += 10  # so that the first note's finger costs
    params = ModelParams(chord_prices=chord_prices(counts.chords), skip_prices=skip_prices(counts.skips),
                         range_prices=range_prices(counts.ranges),
                         cost_weights={"chord_shape": 2.0, "skip_succession": 3.0, "range_position": 0.5})
    touches = piece.touches(hand)
    evaluator = PassageEvaluator(touches, hand, hand_model("M"), params)
    state, charged = evaluator.start(), 0.0
    for group in group_members(touches)[:4]:
        fingers = tuple(t.finger or 0 for t in group)
        if 0 in fingers:
            break
        step = evaluator.extend(state, fingers)
        features, fixed = step_features(step, evaluator.solver.cost_weights)
        assert step.cost == pytest.approx(theta_of(params) @ features + fixed, rel=1e-9, abs=1e-12)
        charged += step.terms[COST_TERMS[term].index]
        state = step.state
    assert charged > 0  # the rarer fingerings paid their prices, as a fixed part of the cost
