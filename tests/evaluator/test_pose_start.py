"""The pose solve's second start: a flying finger left off its path by a level start."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pianofinger.evaluator.objective import pose_terms
from pianofinger.evaluator.params import DEFAULT_PARAMS
from pianofinger.evaluator.passage import PassageEvaluator, PendingStep, configuration_at
from pianofinger.evaluator.pose import RETRY_RESIDUAL, PoseSolver
from pianofinger.hand import hand_model
from pianofinger.touches import Hand, Touch, check_touches


def c_to_g_evaluator() -> PassageEvaluator:
    """An evaluator of C D E F G in the right hand, legato sixteenths at 60 qpm."""
    touches = check_touches([Touch(0, p, i * 0.25, (i + 1) * 0.25, 0.6, 1.0, Hand.RIGHT)
                             for i, p in enumerate([60, 62, 64, 65, 67])])
    return PassageEvaluator(touches, Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS)


def thumb_under_configurations():
    """Contact configurations of C D E F G played 1 2 3 1 2, legato: the thumb passes under
    the middle finger to F while the middle finger flies up from E."""
    evaluator = c_to_g_evaluator()
    state = evaluator.start()
    configs = []
    for finger in (1, 2, 3, 1, 2):
        step = evaluator.extend(state, (finger,))
        configs += [configuration_at(t, step.plans) for t, _ in step.samples]
        state = step.state
    return evaluator.solver, configs


def test_solve_is_never_worse_than_the_level_start_and_rescues_the_thumb_passing_under():
    solver, configs = thumb_under_configurations()
    tolerance = DEFAULT_PARAMS.reach_tolerance
    rescued = 0
    for c in configs:
        level = solver.solve(c.targets, c.nonidle, c.touching, c.hard, start=solver.start_guess(c.targets, c.nonidle))
        solved = solver.solve(c.targets, c.nonidle, c.touching, c.hard)
        assert solved.residual <= tolerance
        assert solved.cost <= level.cost
        off_path = level.residuals[c.nonidle].max() > 5e-3
        if off_path and solved.cost < 0.5 * level.cost:
            rescued += 1
            assert np.abs(solved.wrist[3]) > 0.05  # the hand turned to let the thumb under
    assert rescued >= 1


def test_pose_terms_do_not_depend_on_where_along_the_keyboard_the_hand_is():
    # what lets the evaluator solve every configuration at x = 0 and move the pose
    solver, configs = thumb_under_configurations()
    for c in configs:
        solution = solver.solve(c.shape_targets, c.nonidle, c.touching, c.hard)
        for dx in (c.shift, 0.3187, -0.25):
            variables, moved_points = solution.variables.copy(), solution.points.copy()
            variables[0] += dx
            moved_points[..., 0] += dx
            targets = c.shape_targets.copy()
            targets[c.nonidle, 0] += dx
            args = solver.reduced_problem(variables, targets, c.nonidle, c.touching, c.hard)[0]
            terms, _, _, points = pose_terms(variables, args)
            np.testing.assert_allclose(terms, solution.terms, rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(points, moved_points, atol=1e-12)


def test_the_thumb_passing_under_the_middle_finger_is_solved_from_half_the_fitted_turn():
    # C D E F played 1 2 3 1, as the search samples it: at the instant the thumb pushes F while
    # the middle finger lets E rise, Powell from a level hand leaves the middle finger off its
    # key, and from the full fitted turn it stops with the hand turned 30 deg
    evaluator = c_to_g_evaluator()
    solver, state, passing = evaluator.solver, evaluator.start(), []
    for finger in (1, 2, 3, 1):
        step = evaluator.prepare(state, (finger,))
        if isinstance(step, PendingStep):
            passing += [c for _, c, _ in step.samples if c.hard[0] and c.touching[2] and not c.hard[2]]
            step = evaluator.complete(step)
        state = step.state
    assert passing
    for c in passing:
        fitted = solver.fitted_azimuth(c.shape_targets, c.nonidle)
        full = solver.solve(c.shape_targets, c.nonidle, c.touching, c.hard,
                            start=solver.start_guess(c.shape_targets, c.nonidle, fitted))
        solved = solver.solve(c.shape_targets, c.nonidle, c.touching, c.hard)
        assert solved.cost < 0.9 * full.cost
        assert abs(solved.wrist[3]) < abs(full.wrist[3]) - 0.1


def test_a_solve_continuing_a_looser_one_gives_the_same_pose():
    # the search solves its poses to a looser tolerance; costing what it found continues those runs
    solver, configs = thumb_under_configurations()
    looser = PoseSolver(hand_model("M"), replace(DEFAULT_PARAMS, pose_ftol=1e-2))
    with_extra_starts = 0
    for c in configs:
        rough = looser.solve(c.shape_targets, c.nonidle, c.touching, c.hard, keep_runs=True)
        continued = solver.solve(c.shape_targets, c.nonidle, c.touching, c.hard, resume=rough.runs, keep_runs=True)
        fresh = solver.solve(c.shape_targets, c.nonidle, c.touching, c.hard, keep_runs=True)
        np.testing.assert_array_equal(continued.variables, fresh.variables)
        np.testing.assert_array_equal(continued.terms, fresh.terms)
        assert (continued.cost, continued.evaluations) == (fresh.cost, fresh.evaluations)
        assert set(continued.runs) == set(fresh.runs) and set(rough.runs) & set(continued.runs)
        assert solver.solve(c.shape_targets, c.nonidle, c.touching, c.hard).runs == {}  # kept only when asked
        with_extra_starts += len(rough.runs) > 1
    assert with_extra_starts >= 1  # some solve tried more than the level start


def test_keys_reached_only_just_are_solved_again_from_the_other_starts():
    # F#4 A#4 F#5 with 1 2 5, a common chord: from the level start Powell stops against the limits
    # of the stretched hand with its fingertips 0.2-0.4 mm off their keys, within the tolerance
    # but at about 1,600 a second in the reach term; a start turned away finds them exactly
    touches = check_touches([Touch(0, p, 0.0, 0.4, 0.6, 1.0, Hand.RIGHT) for p in (66, 70, 78)])
    evaluator = PassageEvaluator(touches, Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS)
    step = evaluator.extend(evaluator.start(), (1, 2, 5))
    held = configuration_at(evaluator.finish(step.state).samples[0][0], step.plans)
    solver = evaluator.solver
    level = solver.solve(held.shape_targets, held.nonidle, held.touching, held.hard,
                         start=solver.start_guess(held.shape_targets, held.hard))
    assert RETRY_RESIDUAL < level.residual <= DEFAULT_PARAMS.reach_tolerance
    assert solver.cost_rate(level) > 1000
    solved = solver.solve(held.shape_targets, held.nonidle, held.touching, held.hard)
    assert solved.residual <= RETRY_RESIDUAL
    assert solver.cost_rate(solved) < 10
