"""Effect of the per-depth budget, the heuristic and the search's looser pose tolerance against
the exact search on short passages (not a test; results go to docs/benchmarks.md).

    python bench/budget_effect.py [--passages N] [--notes K]

Every cost is the evaluator's (at the parameters' own pose tolerance), whatever the search
priced its steps at.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pianofinger.evaluator.params import DEFAULT_PARAMS
from pianofinger.hand import hand_model
from pianofinger.search import DEFAULT_BUDGET, SEARCH_POSE_FTOL, find_hand_fingering
from pianofinger.touches import Hand, Touch, check_touches

#: name: (heuristic weight, budget, the search's pose tolerance; None = the evaluator's)
SETTINGS = {"exact (weight 0, no budget)": (0.0, None, None), "weight 1, no budget": (1.0, None, None)}
SETTINGS.update({f"weight 1, budget {b}": (1.0, b, None) for b in sorted({12, DEFAULT_BUDGET, 4}, reverse=True)})
SETTINGS[f"weight 1, budget {DEFAULT_BUDGET}, poses to {SEARCH_POSE_FTOL:g} (default)"] = (
    1.0, DEFAULT_BUDGET, SEARCH_POSE_FTOL)


def random_passage(rng, notes: int):
    """A right-hand melody of ``notes`` eighths at 120 bpm within an octave and a fifth of C4."""
    pitches = np.clip(60 + np.cumsum(rng.integers(-4, 5, size=notes)), 55, 79)
    return check_touches([Touch(0, int(p), 0.25 * i, 0.25 * (i + 1), 0.6, 1.0, Hand.RIGHT)
                          for i, p in enumerate(pitches)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--passages", type=int, default=8)
    parser.add_argument("--notes", type=int, default=8)
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    model = hand_model("M")
    rows = {name: [] for name in SETTINGS}
    for _ in range(args.passages):
        touches = random_passage(rng, args.notes)
        for name, (weight, budget, pose_ftol) in SETTINGS.items():
            began = time.perf_counter()
            found = find_hand_fingering(touches, Hand.RIGHT, model, DEFAULT_PARAMS, heuristic_weight=weight,
                                        budget=budget, search_pose_ftol=pose_ftol)
            rows[name].append((found.cost, found.fingers, found.stats.expanded, time.perf_counter() - began))
    exact = rows["exact (weight 0, no budget)"]
    print(f"{args.passages} random passages of {args.notes} notes")
    print("| search | mean cost above exact | same fingering | mean expansions | mean s |")
    print("|---|---:|---:|---:|---:|")
    for name, results in rows.items():
        excess = np.mean([100 * (r[0] / e[0] - 1) for r, e in zip(results, exact)])
        same = sum(r[1] == e[1] for r, e in zip(results, exact))
        print(f"| {name} | {excess:.2f} % | {same}/{len(results)} | {np.mean([r[2] for r in results]):.0f} | "
              f"{np.mean([r[3] for r in results]):.1f} |")


if __name__ == "__main__":
    main()
