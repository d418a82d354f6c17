"""Time reading a whole score: music21's corpus copy of Joplin's Maple Leaf Rag (best of 3).

Run from the repository root: ``python bench/read_speed.py``. Prints the best time in
seconds; music21 is imported before the clock starts (its import takes about 0.4 s once
per process). The result goes into docs/benchmarks.md, section "Reading scores".
"""

from __future__ import annotations

import sys
import time

from music21 import corpus

from pianofinger import load_piece

WORK = "joplin/maple_leaf_rag"
RUNS = 3


def main() -> None:
    path = corpus.getWork(WORK)
    times = []
    for _ in range(RUNS):
        began = time.perf_counter()
        piece = load_piece(path)
        times.append(time.perf_counter() - began)
    sys.stdout.write(
        f"{WORK}: {piece.note_count} touches, best of {RUNS}: {min(times):.3f} s "
        f"(runs: {', '.join(f'{t:.3f}' for t in times)})\n"
    )


if __name__ == "__main__":
    main()
