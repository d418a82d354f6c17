"""Whole pieces end to end: seconds, notes per second, pose solves and cache hit rate, growth
with length, and pianoplayer 3.0.2 on the same scores (not a test; results go to
docs/benchmarks.md).

    python bench/search_speed.py [--pianoplayer PATH] [--pig-dir DIR] [--pieces NAME ...] [--jobs 2]

``--pianoplayer`` is the ``pianoplayer`` script of a separate virtual environment
(``python -m venv /tmp/ppvenv && /tmp/ppvenv/bin/pip install pianoplayer==3.0.2``);
pianoplayer is never a dependency of ours.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pianofinger import annotate_file, load_piece
from pianofinger.evaluator.pose_cache import reset_shared_pose_cache
from pianofinger.search import find_fingering
from pianofinger.touches import check_touches, make_piece

ROOT = Path(__file__).resolve().parents[1]
CORPUS = {
    "maple_leaf_rag": "joplin/maple_leaf_rag",
    "k545_exposition": "mozart/k545/movement1_exposition",
    "polonaise_op1n1": "schumann_clara/polonaise_op1n1",
}


def corpus_path(work: str) -> Path:
    """A score bundled with music21."""
    from music21 import corpus

    return Path(str(corpus.getWork(work)))


def time_pianofinger(path: Path, out_dir: Path, jobs: int = 1) -> dict:
    """Annotate ``path`` with pianofinger from a cold pose cache; seconds and search statistics."""
    reset_shared_pose_cache()
    began = time.perf_counter()
    result = annotate_file(path, out_dir / f"{path.stem}.pf{'.txt' if path.suffix == '.txt' else '.musicxml'}",
                           respect_printed=path.suffix != ".txt", jobs=jobs)
    seconds = time.perf_counter() - began
    right, left = result.fingering.right.stats, result.fingering.left.stats
    solves, lookups = right.pose_solves + left.pose_solves, right.pose_lookups + left.pose_lookups
    return {"notes": result.notes, "fingered": result.fingered, "seconds": seconds,
            "solves": solves, "lookups": lookups, "hit": 1 - solves / lookups if lookups else 0.0}


def time_pianoplayer(executable: str, path: Path, out_dir: Path) -> float | None:
    """Seconds pianoplayer takes on ``path`` (None if it fails)."""
    began = time.perf_counter()
    done = subprocess.run([executable, str(path), "-o", str(out_dir / f"{path.stem}.pp.xml"), "--quiet", "-z"],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        print(f"pianoplayer failed on {path}: {done.stderr.strip()[-300:]}", file=sys.stderr)
        return None
    return time.perf_counter() - began


def growth(path: Path, shares=(0.25, 0.5, 1.0)) -> list[tuple[float, int, float]]:
    """(share, notes, seconds) of the search on the first quarter, half and all of a piece:
    new music at each length, not a repeat."""
    piece = load_piece(path)
    length = max(t.end for t in piece.right + piece.left)
    rows = []
    for share in shares:
        touches = [t for t in piece.right + piece.left if t.start < share * length]
        part = make_piece(check_touches(touches), path, piece.format)
        reset_shared_pose_cache()
        began = time.perf_counter()
        find_fingering(part, respect_printed=False)
        rows.append((share, part.note_count, time.perf_counter() - began))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pianoplayer", help="pianoplayer executable of a separate venv")
    parser.add_argument("--pig-dir", type=Path, default=ROOT.parent / "shared" / "data" / "pig")
    parser.add_argument("--pieces", nargs="*", default=list(CORPUS) + ["pig_001", "growth"])
    parser.add_argument("--jobs", type=int, default=1, help="annotate's --jobs (2: the hands in two processes)")
    args = parser.parse_args()
    scores = {name: corpus_path(work) for name, work in CORPUS.items()}
    pig = args.pig_dir / "FingeringFiles" / "001-1_fingering.txt"
    if pig.exists():
        scores["pig_001"] = pig
    find_fingering(load_piece(ROOT / "fixtures" / "chords.musicxml"))  # load the compiled kernels first
    print("| piece | notes | pianofinger s | notes/s | pose solves | cache hits | pianoplayer s |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        for name, path in scores.items():
            if name not in args.pieces:
                continue
            ours = time_pianofinger(path, out, args.jobs)
            theirs = time_pianoplayer(args.pianoplayer, path, out) if args.pianoplayer and path.suffix != ".txt" else None
            theirs_text = f"{theirs:.1f}" if theirs is not None else "n/a"
            print(f"| {name} | {ours['notes']} | {ours['seconds']:.1f} | {ours['notes'] / ours['seconds']:.1f} | "
                  f"{ours['solves']} | {100 * ours['hit']:.0f} % | {theirs_text} |", flush=True)
    if "growth" in args.pieces and pig.exists():
        print("\n| part of PIG 001 | notes | seconds | ms per note |")
        print("|---:|---:|---:|---:|")
        for share, notes, seconds in growth(pig):
            print(f"| {share:g} | {notes} | {seconds:.1f} | {1000 * seconds / notes:.0f} |", flush=True)


if __name__ == "__main__":
    main()
