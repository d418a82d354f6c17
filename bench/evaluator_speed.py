"""Speed of the kinematic evaluator: segment evaluations per second from a cold pose cache and a
100-touch passage end to end, both on the demo minuet's right hand, and segment evaluations per
second inside a whole search of the k545 exposition (not a test; results go to docs/benchmarks.md).

    python bench/evaluator_speed.py [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time
from dataclasses import replace
from itertools import combinations
from pathlib import Path

from pianofinger import load_piece
from pianofinger.evaluator import evaluate_fingering
from pianofinger.evaluator.params import DEFAULT_PARAMS
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.evaluator.pose_cache import PoseCache, reset_shared_pose_cache
from pianofinger.hand import hand_model
from pianofinger.search import find_fingering
from pianofinger.touches import Hand, check_touches

ROOT = Path(__file__).resolve().parents[1]
SCORE = ROOT / "fixtures" / "demo_minuet.musicxml"


def segment_evaluations(touches, groups: int) -> tuple[int, float, PassageEvaluator]:
    """Extend the cheapest state by every finger, group after group (what a search does), from a
    cold pose cache."""
    evaluator = PassageEvaluator(touches, Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS, cache=PoseCache())
    state = evaluator.start()
    count = 0
    began = time.perf_counter()
    for k in range(groups):
        size = len(evaluator.groups[k])
        steps = [evaluator.extend(state, tuple(range(f, f + size))) for f in range(1, 7 - size)]
        count += len(steps)
        state = min((s for s in steps if s.state is not None), key=lambda s: s.cost).state
    return count, time.perf_counter() - began, evaluator


def search_segment_rate(piece) -> tuple[int, float]:
    """Segment evaluations (``PassageEvaluator.complete`` calls: the steps whose poses the
    search worked out) and seconds of a whole search of both hands of ``piece`` in one
    process, from a cold pose cache."""
    calls = [0]
    complete = PassageEvaluator.complete

    def counted(self, pending):
        calls[0] += 1
        return complete(self, pending)

    reset_shared_pose_cache()
    PassageEvaluator.complete = counted
    try:
        began = time.perf_counter()
        find_fingering(piece, respect_printed=False, jobs=1)
        return calls[0], time.perf_counter() - began
    finally:
        PassageEvaluator.complete = complete


def greedy_fingering(touches, evaluator: PassageEvaluator) -> list[int]:
    """A feasible fingering to time the end-to-end evaluation with (cheapest next step)."""
    state = evaluator.start()
    fingers = []
    for group in evaluator.groups:
        steps = [(evaluator.extend(state, chord), chord) for chord in combinations(range(1, 6), len(group))]
        step, chord = min(((s, c) for s, c in steps if s.state is not None), key=lambda sc: sc[0].cost)
        fingers += list(chord)
        state = step.state
    return fingers


def repeated(touches):
    """The touches played twice in a row (the minuet's right hand has 64)."""
    length = max(t.end for t in touches)
    again = [replace(t, start=t.start + length, end=t.end + length) for t in touches]
    return check_touches(list(touches) + again)


def first_touches(touches, count: int):
    """The first ``count`` touches, extended to the end of the onset group they stop in."""
    last_group = touches[count - 1].group
    return tuple(t for t in touches if t.group <= last_group)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--profile", action="store_true", help="print the profile's top entries")
    args = parser.parse_args()
    touches = load_piece(SCORE).right
    segment_evaluations(touches, 2)  # compile (or load the cached kernels) first
    count, seconds, evaluator = segment_evaluations(touches, 20)
    print(f"segment evaluations: {count} in {seconds:.2f} s = {count / seconds:.0f}/s "
          f"(pose solves {evaluator.solves}, lookups {evaluator.lookups})")
    passage = first_touches(repeated(touches), 100)
    fingers = greedy_fingering(passage, PassageEvaluator(passage, Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS,
                                                         cache=PoseCache()))
    reset_shared_pose_cache()  # the cache evaluate_fingering uses
    began = time.perf_counter()
    if args.profile:
        profiler = cProfile.Profile()
        profiler.enable()
    result = evaluate_fingering(passage, fingers)
    seconds = time.perf_counter() - began
    if args.profile:
        profiler.disable()
        pstats.Stats(profiler).sort_stats("tottime").print_stats(8)
    print(f"passage of {len(passage)} touches end to end: {seconds:.2f} s, cost {result.cost:.2f}, "
          f"pose solves {result.solves} of {result.lookups} lookups")
    from music21 import corpus

    k545 = load_piece(Path(str(corpus.getWork("mozart/k545/movement1_exposition"))))
    count, seconds = search_segment_rate(k545)
    print(f"inside a search of the k545 exposition ({k545.note_count} notes): {count} segment evaluations "
          f"in {seconds:.1f} s = {count / seconds:.0f}/s")


if __name__ == "__main__":
    main()
