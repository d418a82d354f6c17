"""The fingering problem: A* against exhaustive search, constraints, unplayable passages."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pianofinger import keyboard as kb
from pianofinger.errors import NoFingeringError
from pianofinger.evaluator import evaluate_fingering
from pianofinger.evaluator.params import DEFAULT_PARAMS
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.evaluator.pose_cache import reset_shared_pose_cache
from pianofinger.evaluator.spans import flat_pair_spans
from pianofinger.evaluator.succession import SKIP_CLASSES, SUCCESSION_CLASSES
from pianofinger.hand import hand_model
from pianofinger.search import SEARCH_POSE_FTOL, find_fingering, find_hand_fingering
from pianofinger.search.astar import Deferred, SearchCounts, best_first
from pianofinger.search.fallback import spread_by_pitch
from pianofinger.search.problem import FingeringProblem
from pianofinger.touches import Hand, Touch, check_touches, make_piece

MODEL = hand_model("M")


def passage(notes, hand=Hand.RIGHT, rest: float = 0.0):
    """Touches from (pitches, duration s, liaison) per onset group, one after another, with
    ``rest`` seconds of silence after each group."""
    touches, t = [], 0.0
    for pitches, duration, liaison in notes:
        touches += [Touch(0, p, t, t + duration, 0.6, liaison, hand) for p in pitches]
        t += duration + rest
    return check_touches(touches)


def exhaustive_minimum(touches, hand=Hand.RIGHT, params=DEFAULT_PARAMS):
    """The cheapest complete fingering by trying every action sequence (shared pose cache)."""
    evaluator = PassageEvaluator(touches, hand, MODEL, params)
    actions = FingeringProblem(touches, hand, MODEL, params, evaluator=evaluator)._actions
    best = math.inf

    def walk(state, cost):
        nonlocal best
        if state.groups == len(actions):
            final = evaluator.finish(state)
            if final.state is not None:
                best = min(best, cost + final.cost)
            return
        for fingers in actions[state.groups]:
            step = evaluator.extend(state, fingers)
            if step.state is not None:
                walk(step.state, cost + step.cost)

    walk(evaluator.start(), 0.0)
    return best


group = st.tuples(
    st.lists(st.integers(57, 72), min_size=1, max_size=2, unique=True).map(sorted),
    st.sampled_from([0.2, 0.3, 0.5]),
    st.sampled_from([0.0, 0.5, 1.0]),
)


@settings(max_examples=6, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(group, min_size=2, max_size=3))
def test_the_exact_search_finds_the_exhaustive_minimum(notes):
    touches = passage(notes)
    expected = exhaustive_minimum(touches)
    problem = FingeringProblem(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS, heuristic_weight=0.0)
    if math.isinf(expected):
        return  # nothing playable: the search must fail too, tested below
    (best,) = best_first(problem, budget=None)
    assert math.isclose(best.cost, expected, rel_tol=1e-12, abs_tol=1e-12)


@settings(max_examples=5, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.integers(57, 72), min_size=3, max_size=4), st.integers(0, 2**32 - 1))
def test_the_exact_search_prices_successions_and_skips_after_rests_exactly(pitches, seed):
    # rests longer than REST_HORIZON_S: the fingers on the last two notes drop out of the merge
    # key's recent plans, but the next succession's and skip's prices still depend on them (the
    # last sampled configuration, in the key too, still shows the finger two notes back)
    rng = np.random.default_rng(seed)
    params = dataclasses.replace(
        DEFAULT_PARAMS,
        succession_prices=dict(zip(SUCCESSION_CLASSES, rng.uniform(0.0, 0.05, len(SUCCESSION_CLASSES)))),
        skip_prices=dict(zip(SKIP_CLASSES, rng.uniform(0.0, 0.5, len(SKIP_CLASSES)))),
    )
    touches = passage([([p], 0.2, 0.0) for p in pitches], rest=1.3)
    expected = exhaustive_minimum(touches, params=params)
    (best,) = best_first(FingeringProblem(touches, Hand.RIGHT, MODEL, params, heuristic_weight=0.0), budget=None)
    assert math.isclose(best.cost, expected, rel_tol=1e-12, abs_tol=1e-12)


@settings(max_examples=4, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.lists(st.integers(57, 69), min_size=2, max_size=3, unique=True).map(sorted), min_size=2, max_size=3))
def test_the_exact_search_finds_the_minimum_for_chords_before_long_rests(chords):
    # a chord released long before the next onset drops out of the merge key's recent plans,
    # but the next stretch's poses hold it with the fingers chosen for it: states that differ
    # only in those fingers must not merge
    touches = passage([(pitches, 0.3, 0.5) for pitches in chords], rest=1.3)
    expected = exhaustive_minimum(touches)
    if math.isinf(expected):
        return
    (best,) = best_first(FingeringProblem(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS, heuristic_weight=0.0),
                         budget=None)
    assert math.isclose(best.cost, expected, rel_tol=1e-12, abs_tol=1e-12)


class RecordingProblem(FingeringProblem):
    """The fingering problem, recording the merge key of every state it expands; unless
    ``defer``, it works out every successor's cost at once."""

    defer = True

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.expanded = []

    def successors(self, state):
        self.expanded.append(self.key(state))
        for fingers, child, step in super().successors(state):
            if isinstance(child, Deferred) and not self.defer:
                done = child.complete()
                if done is None:
                    continue
                child, step = done
            yield fingers, child, step


class EagerProblem(RecordingProblem):
    defer = False


@settings(max_examples=3, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(group, min_size=4, max_size=5))
def test_deferred_poses_change_nothing_but_the_work(notes):
    touches = passage(notes)
    runs = []
    for kind in (RecordingProblem, EagerProblem):
        counts = SearchCounts()
        problem = kind(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS)
        try:
            (best,) = best_first(problem, budget=2, counts=counts)
        except NoFingeringError:
            runs.append(None)
            continue
        runs.append((problem.expanded, best.path(), best.cost, counts.skipped))
    if runs[0] is not None:
        assert runs[1][3] == 0
        assert runs[0][:3] == runs[1][:3]  # the same nodes expanded in the same order
    else:
        assert runs[1] is None


def test_a_scale_leaves_poses_unsolved_that_the_search_drops():
    touches = passage([([p], 0.25, 1.0) for p in (60, 62, 64, 65, 67, 69, 71, 72, 71, 69, 67, 65, 64, 62, 60)])
    counts = SearchCounts()
    best_first(FingeringProblem(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS), budget=12, counts=counts)
    assert counts.skipped > 0


def test_a_prepared_step_knows_a_lower_bound_and_its_merge_key():
    touches = passage([([p], 0.25, 1.0) for p in (60, 64, 62, 65)])
    evaluator = PassageEvaluator(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS)
    problem = FingeringProblem(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS, evaluator=evaluator)
    state = evaluator.extend(evaluator.start(), (1,)).state
    for fingers in [(2,), (3,)]:
        state = evaluator.extend(state, fingers).state
    for fingers in [(1,), (2,), (4,), (5,)]:
        pending = evaluator.prepare(state, fingers)
        step = evaluator.complete(pending)
        assert 0.0 < pending.known <= step.cost
        assert problem.key(pending.state) == problem.key(step.state)


def test_k_best_are_distinct_and_ordered():
    touches = passage([([60], 0.3, 1.0), ([62], 0.3, 1.0), ([64], 0.3, 1.0)])
    result = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS, alternatives=3, budget=None)
    costs = [result.cost] + [cost for _, cost in result.alternatives]
    assert costs == sorted(costs) and len(result.alternatives) == 3
    fingerings = {result.fingers} | {fingers for fingers, _ in result.alternatives}
    assert len(fingerings) == 4


#: The parameters with the search's looser pose tolerance throughout.
LOOSE = dataclasses.replace(DEFAULT_PARAMS, pose_ftol=SEARCH_POSE_FTOL)


def steps_and_a_chord():
    """Single notes around a two-note chord, whose poses the two tolerances solve differently."""
    return passage([([60], 0.2, 1.0), ([64], 0.2, 1.0), ([62, 67], 0.3, 0.5), ([65], 0.2, 1.0), ([59], 0.2, 1.0)])


def test_the_fingering_found_is_costed_as_the_evaluator_costs_it():
    # the search prices its steps at the looser SEARCH_POSE_FTOL, then costs what it found with
    # the parameters' own tolerance, as evaluate_fingering does
    # (continuing the search's Powell runs: the poses are those of a solve from scratch, which
    # the evaluator makes here with the process's caches emptied)
    touches = steps_and_a_chord()
    found = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS, alternatives=2)
    reset_shared_pose_cache()
    for fingers, cost in [(found.fingers, found.cost), *found.alternatives]:
        exact = evaluate_fingering(touches, fingers, Hand.RIGHT, MODEL, DEFAULT_PARAMS)
        assert cost == exact.cost
    assert found.costs == evaluate_fingering(touches, found.fingers, Hand.RIGHT, MODEL, DEFAULT_PARAMS).shares
    assert math.isclose(sum(found.costs), found.cost)
    priced = evaluate_fingering(touches, found.fingers, Hand.RIGHT, MODEL, LOOSE).cost
    assert not math.isclose(priced, found.cost, rel_tol=1e-3)  # the two tolerances do differ here


def test_without_exact_costs_the_search_keeps_its_own():
    touches = steps_and_a_chord()
    exact = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS)
    rough = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS, exact_costs=False)
    assert rough.fingers == exact.fingers  # one fingering found: costing it again changes no finger
    assert math.isclose(rough.cost, evaluate_fingering(touches, rough.fingers, Hand.RIGHT, MODEL, LOOSE).cost,
                        rel_tol=1e-12)
    assert rough.cost != exact.cost
    assert rough.stats.pose_lookups < exact.stats.pose_lookups


def test_printed_fingers_are_kept():
    touches = passage([([60], 0.3, 1.0), ([62], 0.3, 1.0), ([64], 0.3, 1.0), ([65], 0.3, 1.0)])
    touches = check_touches([t if t.pitch != 64 else Touch(0, 64, t.start, t.end, 0.6, 1.0, Hand.RIGHT, finger=1)
                             for t in touches])
    kept = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS)
    assert kept.fingers[2] == 1
    free = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS, respect_printed=False)
    assert free.cost <= kept.cost


def test_chord_fingers_follow_pitch_order_in_each_hand():
    right = find_hand_fingering(passage([([60, 64, 67], 0.5, 0.5)]), Hand.RIGHT, MODEL, DEFAULT_PARAMS)
    left = find_hand_fingering(passage([([48, 52, 55], 0.5, 0.5)], Hand.LEFT), Hand.LEFT, MODEL, DEFAULT_PARAMS)
    assert list(right.fingers) == sorted(right.fingers)
    assert list(left.fingers) == sorted(left.fingers, reverse=True)


def test_unplayable_chords_are_fingered_outside_the_search_with_a_warning(caplog):
    # two octaves no hand spans get their fingers by pitch order; six notes at once stay unfingered
    notes = [([60], 0.3, 0.5), ([48, 72], 0.5, 0.5), ([60, 62, 64, 65, 67, 69], 0.5, 0.5), ([64], 0.3, 0.5)]
    touches = passage(notes)
    piece = make_piece(touches, None, "test")
    with caplog.at_level("WARNING", logger="pianofinger"):
        result = find_fingering(piece, hands=(Hand.RIGHT,)).right
    by_pitch = {(t.start, t.pitch): f for t, f in zip(result.touches, result.fingers)}
    assert by_pitch[(0.3, 48)] == 1 and by_pitch[(0.3, 72)] == 5
    assert all(by_pitch[(0.8, p)] is None for p in (60, 62, 64, 65, 67, 69))
    assert by_pitch[(0.0, 60)] is not None and by_pitch[(1.3, 64)] is not None
    assert result.warnings == ("0.300 s: C3-C5 fingered by pitch order: wider than the hand can span",
                               "0.800 s: C4-D4-E4-F4-G4-A4 left unfingered: 6 notes at once in one hand")


def test_a_chord_wider_than_the_hand_is_fingered_for_a_large_hand():
    # C4-F5, an eleventh: beyond the medium hand's thumb and little finger, within the large one's
    touches = check_touches([Touch(0, 60, 0.0, 0.5, 0.6, 0.5, Hand.RIGHT), Touch(0, 77, 0.0, 0.5, 0.6, 0.5, Hand.RIGHT),
                             Touch(0, 64, 0.5, 1.0, 0.6, 0.5, Hand.RIGHT)])
    width = kb.key_center_x(77) - kb.key_center_x(60)
    assert flat_pair_spans(hand_model("M"))[0, 4] < width < flat_pair_spans(hand_model("L"))[0, 4]
    result = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS, alternatives=1)
    assert result.fingers[:2] == (1, 5) and result.fingers[2] in range(1, 6)
    assert result.warnings == ("0.000 s: C4-F5 fingered for a large hand: wider than the hand can span",)
    assert [fingers[:2] for fingers, _ in result.alternatives] == [(1, 5)]  # alternatives carry it too


def printed_chord(fingers, pitches=(57, 62, 66), hand=Hand.RIGHT):
    """A chord with a printed finger on every note (``fingers`` in pitch order), then a single note."""
    chord = [Touch(0, p, 0.0, 0.5, 0.6, 0.5, hand, finger=f) for p, f in zip(pitches, fingers)]
    return check_touches(chord + [Touch(0, 64, 0.5, 1.0, 0.6, 0.5, hand)])


@pytest.mark.parametrize("printed, how, why", [
    ((1, 5, 4), "kept as printed", "the printed fingers 1 5 4 are not in pitch order"),
    ((1, 1, 2), "kept as printed", "the printed fingers 1 1 2 put finger 1 on two keys"),
    ((2, 3, 4), "fingered for a large hand", "the printed fingers 2 3 4 span more than the hand can"),
])
def test_printed_fingers_the_model_cannot_play_are_kept_and_named(printed, how, why):
    # A3 D4 F#4: the medium hand spans it (1 2 5, say), but not with every printed fingering; the
    # editor's fingers stay, and the warning says which ones and why, not that the chord is too wide
    result = find_hand_fingering(printed_chord(printed), Hand.RIGHT, MODEL, DEFAULT_PARAMS)
    assert result.fingers[:3] == printed and result.fingers[3] in range(1, 6)
    assert result.warnings == (f"0.000 s: A3-D4-F#4 {how}: {why}",)


def test_a_chord_wider_than_the_hand_with_printed_fingers_on_some_notes_only_stays_unfingered():
    touches = printed_chord((None, 1, None), pitches=(48, 60, 72))  # nothing below the thumb
    result = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS)
    assert result.fingers[:3] == (None, None, None)
    assert result.warnings == ("0.000 s: C3-C4-C5 left unfingered: wider than the hand can span",)


@pytest.mark.parametrize("pitches, right, left", [
    ([48, 72], (1, 5), (5, 1)),
    ([60, 64, 67], (1, 3, 5), (5, 3, 1)),
    ([45, 51, 54, 60], (1, 2, 3, 5), (5, 4, 3, 1)),
    ([57, 59, 63, 66, 71], (1, 2, 3, 4, 5), (5, 4, 3, 2, 1)),
])
def test_fingers_spread_by_pitch_follow_the_keys(pitches, right, left):
    assert spread_by_pitch(pitches, Hand.RIGHT) == right
    assert spread_by_pitch(pitches, Hand.LEFT) == left


def test_a_spread_by_pitch_keeps_the_printed_fingers():
    assert spread_by_pitch([48, 60, 72], Hand.RIGHT, (None, 2, None)) == (1, 2, 5)
    assert spread_by_pitch([48, 60, 72], Hand.LEFT, (None, 4, None)) == (5, 4, 1)
    assert spread_by_pitch([48, 60, 72], Hand.RIGHT, (None, 1, None)) is None  # nothing below the thumb


def test_the_search_is_deterministic():
    touches = passage([([60], 0.25, 1.0), ([64], 0.25, 1.0), ([62], 0.25, 1.0), ([67], 0.25, 1.0), ([65], 0.5, 0.5)])
    first = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS)
    second = find_hand_fingering(touches, Hand.RIGHT, MODEL, DEFAULT_PARAMS)
    assert first.fingers == second.fingers and first.cost == second.cost


def test_the_hands_in_two_processes_finger_as_in_one(monkeypatch):
    from pianofinger import load_piece

    monkeypatch.setattr("pianofinger.search.PARALLEL_MIN_TOUCHES", 1)
    whole = load_piece(Path(__file__).resolve().parents[2] / "fixtures" / "bach_invention_opening.musicxml")
    piece = make_piece([t for t in whole.touches(Hand.RIGHT) + whole.touches(Hand.LEFT) if t.start < 2.0], None, "test")
    assert all(piece.touches(hand) for hand in Hand)
    calls = []
    serial = find_fingering(piece)
    both = find_fingering(piece, jobs=2, progress=lambda hand, done, total: calls.append((hand, done, total)))
    for hand in Hand:
        assert both.hand(hand).fingers == serial.hand(hand).fingers
        assert both.hand(hand).cost == serial.hand(hand).cost
        groups = max(total for h, _, total in calls if h is hand)
        assert (hand, groups, groups) in calls  # each hand's progress reaches its end


def test_flat_pair_spans_reach_an_octave_with_thumb_and_little_finger():
    spans = flat_pair_spans(MODEL)
    assert np.allclose(spans, spans.T)
    assert spans[0, 4] > 0.1645  # an octave between key centres
    assert spans[3, 4] < spans[0, 4]


def test_a_group_the_hand_cannot_play_on_from_is_left_out_not_the_groups_after_it(monkeypatch):
    # the search stands in for one whose frontier dies right after the chord C4-E4-G4 (the
    # hand can play it but nothing after it): leaving out the next note does not help, so
    # that note is put back and the chord is left out instead
    import pianofinger.search as search

    real = search.best_first

    def dies_after_the_chord(problem, **options):
        starts = [group[0].start for group in problem.groups]
        if 0.5 in starts:
            problem._reasons[starts.index(0.5) + 1] = "stand-in reason"
            raise NoFingeringError("frontier died")
        return real(problem, **options)

    monkeypatch.setattr(search, "best_first", dies_after_the_chord)
    notes = [((60,), 0.0), ((60, 64, 67), 0.5), ((62,), 1.0), ((64,), 1.5), ((65,), 2.0)]
    touches = check_touches([Touch(0, p, t, t + 0.5, 0.6, 1.0, Hand.RIGHT) for ps, t in notes for p in ps])
    result = find_hand_fingering(touches, Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS)
    fingered = {t.pitch if t.start != 0.5 else "chord": f for t, f in zip(result.touches, result.fingers)}
    chord = [f for t, f in zip(result.touches, result.fingers) if t.start == 0.5]
    assert None not in chord and chord == sorted(chord)  # fingered on its own, outside the search
    assert all(f is not None for t, f in zip(result.touches, result.fingers) if t.start != 0.5), fingered
    assert len(result.warnings) == 1 and "C4-E4-G4 fingered on its own" in result.warnings[0]
