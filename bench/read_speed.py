"""Time reading a whole score: music21's corpus copy of Joplin's Maple Leaf Rag (best of 3),
and, when the PIG dataset is at ``../shared/data/pig`` (or ``--pig-dir``), all its 309 files.

Run from the repository root: ``python bench/read_speed.py [--pig-dir DIR]``. Prints the
best times in seconds; music21 is imported before the clock starts (its import takes about
0.4 s once per process). The result goes into docs/benchmarks.md, section "Reading scores".
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from music21 import corpus

from pianofinger import load_piece

WORK = "joplin/maple_leaf_rag"
RUNS = 3
PIG_DIR = Path(__file__).resolve().parents[2] / "shared" / "data" / "pig"


def read_pig(folder: Path) -> None:
    """Time reading every PIG fingering file in ``folder`` (best of RUNS)."""
    files = sorted((folder / "FingeringFiles").glob("*_fingering.txt"))
    times = []
    for _ in range(RUNS):
        began = time.perf_counter()
        notes = sum(load_piece(path).note_count for path in files)
        times.append(time.perf_counter() - began)
    sys.stdout.write(f"PIG: {len(files)} files, {notes} touches, best of {RUNS}: {min(times):.3f} s\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--pig-dir", type=Path, default=PIG_DIR, help="folder holding FingeringFiles/")
    args = parser.parse_args()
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
    if (args.pig_dir / "FingeringFiles").is_dir():
        read_pig(args.pig_dir)


if __name__ == "__main__":
    main()
