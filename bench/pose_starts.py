"""How close the pose solver's default start comes to the best pose found from several starts
(not a test; results go to docs/benchmarks.md).

Collects the contact configurations the evaluator meets while the demo minuet's
right hand is extended by every finger for 20 onset groups (what
``bench/evaluator_speed.py`` times), solves each as the evaluator does
(``PoseSolver.solve``), and again from the relaxed hand placed by the fingers
on their keys, level and turned by each of ``RESTART_AZIMUTHS``, and from the
hand turned by the least-squares azimuth that fits its relaxed fingertips
onto the targets (``PoseSolver.fitted_azimuth``, the evaluator's second
start).  Reports, over the configurations whose keys are reached, how often
a flying fingertip stays off its path and the minimised G of each start
against the best found.

    python bench/pose_starts.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from evaluator_speed import SCORE, segment_evaluations  # noqa: E402

from pianofinger import load_piece  # noqa: E402
from pianofinger.evaluator import passage  # noqa: E402
from pianofinger.evaluator.pose import RESTART_AZIMUTHS, PoseSolver  # noqa: E402


def recorded_configurations() -> tuple[list, PoseSolver]:
    """The distinct configurations whose poses the segment-evaluation run solves."""
    seen = {}
    solve = passage.PassageEvaluator.shape_pose

    def record(self, config):
        seen.setdefault(config.shape, config)
        return solve(self, config)

    passage.PassageEvaluator.shape_pose = record
    try:
        _, _, evaluator = segment_evaluations(load_piece(SCORE).right, 20)
    finally:
        passage.PassageEvaluator.shape_pose = solve
    return list(seen.values()), evaluator.solver


def main() -> None:
    configs, solver = recorded_configurations()
    tolerance = solver.params.reach_tolerance
    ratios = {"default": [], "fitted azimuth": []}
    off_path = 0
    for c in configs:
        nonidle, touching, hard = c.nonidle, c.touching, c.hard
        default = solver.solve(c.shape_targets, nonidle, touching, hard)
        if default.residual > tolerance:
            continue
        off_path += default.residuals[nonidle].max(initial=0.0) > tolerance
        anchored = hard if hard.any() else nonidle
        starts = [solver.start_guess(c.shape_targets, anchored, az) for az in (0.0,) + RESTART_AZIMUTHS]
        fitted = solver.start_guess(c.shape_targets, nonidle, solver.fitted_azimuth(c.shape_targets, nonidle))
        solutions = [solver.solve(c.shape_targets, nonidle, touching, hard, start=s) for s in starts + [fitted]]
        reached = [s.cost for s in solutions if s.residual <= tolerance]
        best = min(reached + [default.cost])
        ratios["default"].append(default.cost / best)
        fit = solutions[-1]
        ratios["fitted azimuth"].append(fit.cost / best if fit.residual <= tolerance else np.inf)
    count = len(ratios["default"])
    print(f"{count} configurations with their keys reached; a flying fingertip more than "
          f"{tolerance * 1000:.1f} mm off its path from the default start in {off_path}")
    for name, values in ratios.items():
        r = np.array(values)
        finite = r[np.isfinite(r)]
        print(f"{name:15s} G / best: mean {finite.mean():.2f}, median {np.median(finite):.3f}, "
              f"p90 {np.percentile(finite, 90):.2f}, max {finite.max():.1f}; within 5 % of the best "
              f"in {np.mean(r < 1.05) * 100:.0f} %")


if __name__ == "__main__":
    main()
