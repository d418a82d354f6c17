"""Powell's direction-set method (pianofinger.evaluator.powell) against scipy on the pose objective."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

from pianofinger.evaluator.objective import pose_objective
from pianofinger.evaluator.params import DEFAULT_PARAMS
from pianofinger.evaluator.pose import PoseSolver
from pianofinger.evaluator.powell import minimize_powell, powell_continue, powell_start
from pianofinger.evaluator.states import contact_point
from pianofinger.hand import hand_model

SOLVER = PoseSolver(hand_model("M"), DEFAULT_PARAMS)


def configuration(keys: dict[int, int], flying: dict[int, tuple[float, float, float]] | None = None):
    """Targets and masks: ``keys`` finger -> pitch held down (sound-generate); ``flying`` finger -> point."""
    targets = np.zeros((5, 3))
    nonidle = np.zeros(5, dtype=bool)
    hard = np.zeros(5, dtype=bool)
    for finger, pitch in keys.items():
        x, y, z = contact_point(pitch, finger, DEFAULT_PARAMS, mirrored=False)
        dip = 0.008 if pitch % 12 in (1, 3, 6, 8, 10) else 0.010
        targets[finger - 1] = (x, y, z - dip)
        nonidle[finger - 1] = hard[finger - 1] = True
    for finger, point in (flying or {}).items():
        targets[finger - 1] = point
        nonidle[finger - 1] = True
    return targets, nonidle, hard.copy(), hard


def problem(keys, flying=None, azimuth=0.0):
    """The reduced problem PoseSolver._solve_from hands to Powell: (args, x0, lower, upper, scales)."""
    targets, nonidle, touching, hard = configuration(keys, flying)
    full = SOLVER.start_guess(targets, nonidle, azimuth)
    args, x0, lower, upper, scales = SOLVER.reduced_problem(full, targets, nonidle, touching, hard)
    return args, x0.copy(), lower, upper, scales


CASES = {
    "index on C4": ({2: 60}, None),
    "middle on E4": ({3: 64}, None),
    "triad C4 E4 G4 with 1 3 5": ({1: 60, 3: 64, 5: 67}, None),
    "octave C4 C5 with 1 5": ({1: 60, 5: 72}, None),
    "fifth C4 G4 with 1 5": ({1: 60, 5: 67}, None),
    "black keys C#4 D#4 with 2 3": ({2: 61, 3: 63}, None),
    "black keys D#4 F#4 G#4 with 2 3 4": ({2: 63, 3: 66, 4: 68}, None),
    "thumb on C#4, 3 on F4": ({1: 61, 3: 65}, None),
    "2 on C4, 4 on F4": ({2: 60, 4: 65}, None),
    "seventh chord G3 B3 D4 F4 with 1 2 4 5": ({1: 55, 2: 59, 4: 62, 5: 65}, None),
    "five fingers C4-G4": ({1: 60, 2: 62, 3: 64, 4: 65, 5: 67}, None),
    "thumb under: 1 on F4, 3 flying from E4": ({1: 65}, {3: (0.62, 0.044, 0.01)}),
    "1 on D4, 2 flying to E4": ({1: 62}, {2: (0.62, 0.04, 0.01)}),
    "4 on F#4, 5 flying": ({4: 66}, {5: (0.70, 0.03, 0.015)}),
}


@functools.cache
def comparison(name: str):
    """(our cost, scipy's cost, our evaluations, scipy's) for one configuration, from the same start."""
    keys, flying = CASES[name]
    args, x0, lower, upper, scales = problem(keys, flying)
    x, fx, _, nfev = minimize_powell(args, x0, lower, upper, scales, DEFAULT_PARAMS.pose_ftol,
                                     DEFAULT_PARAMS.pose_max_iterations)
    assert fx == pytest.approx(pose_objective(x, args), rel=1e-12)
    reference = minimize(lambda v: pose_objective(np.asarray(v), args), x0, method="Powell",
                         bounds=list(zip(lower, upper, strict=True)))
    return fx, float(reference.fun), nfev, reference.nfev


def comparison_table() -> tuple[list[str], str]:
    """Configurations where ours is more than 2 % worse than scipy, and the table of all."""
    rows, worse = [], []
    for name in CASES:
        ours, theirs, nfev, scipy_nfev = comparison(name)
        ok = ours <= theirs * 1.02 + 1e-9
        worse += [] if ok else [name]
        rows.append(f"{name:<42} ours {ours:10.4f} ({nfev:5d})  scipy {theirs:12.4f} ({scipy_nfev:5d})"
                    f"  {'' if ok else 'WORSE'}")
    return worse, "\n".join(rows)


def test_reaches_scipy_powell_cost_on_most_configurations():
    worse, text = comparison_table()
    assert len(worse) <= len(CASES) // 2, "\n" + text


def test_converges_on_an_easy_configuration():
    args, x0, lower, upper, scales = problem({2: 60})
    x, fx, converged, nfev = minimize_powell(args, x0, lower, upper, scales, DEFAULT_PARAMS.pose_ftol,
                                             DEFAULT_PARAMS.pose_max_iterations)
    assert converged
    assert fx < pose_objective(x0, args)
    assert 0 < nfev < 20000


def test_respects_bounds_even_from_outside():
    rng = np.random.default_rng(0)
    for keys, flying in CASES.values():
        args, x0, lower, upper, scales = problem(keys, flying)
        for _ in range(3):
            start = x0 + rng.normal(size=x0.size) * (upper - lower)  # mostly outside the box
            x, fx, _, _ = minimize_powell(args, start, lower, upper, scales, DEFAULT_PARAMS.pose_ftol,
                                          DEFAULT_PARAMS.pose_max_iterations)
            assert np.all(x >= lower) and np.all(x <= upper)
            assert np.isfinite(fx)


def test_never_worse_than_its_start():
    rng = np.random.default_rng(1)
    for keys, flying in CASES.values():
        args, x0, lower, upper, scales = problem(keys, flying)
        start = np.clip(x0 + rng.normal(size=x0.size) * 0.1 * (upper - lower), lower, upper)
        _, fx, _, _ = minimize_powell(args, start, lower, upper, scales, DEFAULT_PARAMS.pose_ftol,
                                      DEFAULT_PARAMS.pose_max_iterations)
        assert fx <= pose_objective(start, args)


def test_is_deterministic():
    args, x0, lower, upper, scales = problem({1: 60, 3: 64, 5: 67})
    settings = (DEFAULT_PARAMS.pose_ftol, DEFAULT_PARAMS.pose_max_iterations)
    first = minimize_powell(args, x0, lower, upper, scales, *settings)
    second = minimize_powell(args, x0, lower, upper, scales, *settings)
    np.testing.assert_array_equal(first[0], second[0])
    assert first[1] == second[1]


@settings(max_examples=60, deadline=None)
@given(case=st.sampled_from(sorted(CASES)), idle=st.lists(st.floats(-0.2, 0.2), min_size=6, max_size=6),
       wrist=st.lists(st.floats(-0.01, 0.01), min_size=6, max_size=6))
def test_the_remembered_inverse_kinematics_gives_the_same_cost(case, idle, wrist):
    # G with the wrist of the previous call (its IK read from the memo) equals G computed afresh
    args, x0, lower, upper, _ = problem(*CASES[case])
    moved = x0.copy()
    moved[:6] = np.clip(x0[:6] + np.array(wrist), lower[:6], upper[:6])
    other = moved.copy()
    other[6:] = np.clip(other[6:] + np.array(idle)[:other.size - 6], lower[6:], upper[6:])
    pose_objective(moved, args)  # fills the memo with this wrist
    remembered = pose_objective(other, args)
    fresh_args, *_ = problem(*CASES[case])
    assert remembered == pose_objective(other, fresh_args)


@settings(max_examples=40, deadline=None)
@given(case=st.sampled_from(sorted(CASES)), loose=st.sampled_from([3e-2, 1e-2, 3e-3]),
       nudge=st.lists(st.floats(-0.05, 0.05), min_size=12, max_size=12))
def test_a_run_continued_to_a_tighter_tolerance_equals_one_run_to_it(case, loose, nudge):
    # the tolerance only moves the stop test: continuing the looser run repeats nothing and ends
    # exactly where the tighter run from the start ends, evaluation for evaluation
    args, x0, lower, upper, scales = problem(*CASES[case])
    start = np.clip(x0 + np.array(nudge)[:x0.size] * (upper - lower), lower, upper)
    tight, iterations = DEFAULT_PARAMS.pose_ftol, DEFAULT_PARAMS.pose_max_iterations
    stopped = powell_continue(args, powell_start(args, start, lower, upper, scales), lower, upper, loose, iterations)
    continued = powell_continue(args, stopped, lower, upper, tight, iterations)
    x, fx, converged, nfev = minimize_powell(args, start, lower, upper, scales, tight, iterations)
    np.testing.assert_array_equal(continued[0], x)
    assert (continued[1], continued[2], continued[3]) == (fx, converged, nfev)
    assert stopped[3] <= nfev


def test_a_run_stopped_by_its_sweep_limit_goes_no_further():
    args, x0, lower, upper, scales = problem({1: 60, 3: 64, 5: 67})
    stopped = powell_continue(args, powell_start(args, x0, lower, upper, scales), lower, upper, 1e-9, 2)
    assert not stopped[2]
    again = powell_continue(args, stopped, lower, upper, 1e-9, 2)
    np.testing.assert_array_equal(again[0], stopped[0])
    assert again[3] == stopped[3]
