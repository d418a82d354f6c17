"""Where estimates and the PIG annotators disagree (not a test; results in docs/accuracy.md).

For the estimates of pieces 001-030 in a folder (as ``pianofinger benchmark`` writes
them), against every annotator of each piece, counted per (note, annotator) pair of
the annotator's hand:

- how often each finger is used, by the estimate and by the annotators;
- the match rate of single notes and of notes struck with others (chords, dyads);
- the match rate by the interval from the hand's previous onset (repeated key,
  step of 1-2 semitones, 3-4, 5-7, wider);
- the thumb on a black key, in the estimate and in the annotators' fingerings;
- melodic steps between single notes, as (interval, fingers from the lower note to the
  higher): the annotators' commonest pairs with how often the estimate has the same, and the
  commonest pairs the estimate puts in their place.

    python bench/pig_errors.py ../shared/data/pig pig-estimates [--pieces 35,45,...]
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np

from pianofinger.benchmark import TEST_PIECES, annotator_files, estimate_file, fingering_folder, parse_pieces
from pianofinger.metrics import read_fingers
from pianofinger.score.pig import read_pig
from pianofinger.timeline import group_members
from pianofinger.touches import Hand

BLACK = {1, 3, 6, 8, 10}
INTERVALS = ((0, 0, "repeated key"), (1, 2, "1-2 semitones"), (3, 4, "3-4"), (5, 7, "5-7"), (8, 127, "8 or more"))


def note_contexts(path: Path) -> tuple[list[bool], list[int | None]]:
    """Per note of a PIG file (file order): struck with another note of its hand, and the
    interval (semitones) from the nearest note of the hand's previous onset (None for the first)."""
    piece = read_pig(path)
    chord, interval = {}, {}
    for hand in Hand:
        groups = group_members(piece.touches(hand))
        for k, group in enumerate(groups):
            for touch in group:
                chord[touch.source.note] = len(group) > 1
                previous = groups[k - 1] if k else None
                interval[touch.source.note] = min(abs(touch.pitch - p.pitch) for p in previous) if previous else None
    ids = note_ids(path)
    return [chord[i] for i in ids], [interval[i] for i in ids]


def note_ids(path: Path) -> list[str]:
    """The note ids of a PIG file, in file order."""
    return [line.split()[0] for line in path.read_text(encoding="utf-8-sig").splitlines()
            if line.strip() and not line.startswith("//")]


def melodic_steps(path: Path) -> list[tuple[int, int, int]]:
    """(lower note, higher note, semitones) for every step between two single-note onsets in
    one hand of a PIG file, the notes as indices in file order; repeated keys left out."""
    piece = read_pig(path)
    where = {note: i for i, note in enumerate(note_ids(path))}
    steps = []
    for hand in Hand:
        groups = group_members(piece.touches(hand))
        for before, after in zip(groups, groups[1:]):
            if len(before) == 1 and len(after) == 1 and before[0].pitch != after[0].pitch:
                low, high = sorted((before[0], after[0]), key=lambda t: t.pitch)
                steps.append((where[low.source.note], where[high.source.note], high.pitch - low.pitch))
    return steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pig_dir", type=Path)
    parser.add_argument("estimates", type=Path)
    parser.add_argument("--pieces", type=parse_pieces, default=list(TEST_PIECES),
                        help="pieces to count, as for pianofinger benchmark (default: the test set 1-30)")
    args = parser.parse_args()
    folder = fingering_folder(args.pig_dir)
    usage = {"estimate": Counter(), "annotators": Counter()}
    kinds = {"single notes": [0, 0], "notes with others": [0, 0]}
    by_interval = {label: [0, 0] for *_, label in INTERVALS}
    thumb_black = {"estimate": [0, 0], "annotators": [0, 0]}
    pairs, pairs_kept, pairs_instead = Counter(), Counter(), Counter()
    for piece in args.pieces:
        estimate = read_fingers(estimate_file(args.estimates, piece))
        chord, interval = note_contexts(annotator_files(folder, piece)[0])
        steps = melodic_steps(annotator_files(folder, piece)[0])
        est = np.array(estimate.fingers)
        black = np.array([p % 12 in BLACK for p in estimate.pitches])
        for annotator in annotator_files(folder, piece):
            truth = np.array(read_fingers(annotator).fingers)
            same = est == truth
            for low, high, semitones in steps:
                if truth[low] and truth[high]:
                    human = (semitones, abs(int(truth[low])), abs(int(truth[high])))
                    mine = (abs(int(est[low])), abs(int(est[high])))
                    pairs[human] += 1
                    if mine == human[1:]:
                        pairs_kept[human] += 1
                    else:
                        pairs_instead[human + mine] += 1
            for i in np.flatnonzero(truth != 0):
                usage["estimate"][abs(int(est[i]))] += 1
                usage["annotators"][abs(int(truth[i]))] += 1
                kind = kinds["notes with others" if chord[i] else "single notes"]
                kind[0] += int(same[i])
                kind[1] += 1
                if interval[i] is not None:
                    label = next(lab for low, high, lab in INTERVALS if low <= interval[i] <= high)
                    by_interval[label][0] += int(same[i])
                    by_interval[label][1] += 1
                if black[i]:
                    for who, fingers in (("estimate", est), ("annotators", truth)):
                        thumb_black[who][0] += int(abs(int(fingers[i])) == 1)
                        thumb_black[who][1] += 1
    print("finger use (% of note-annotator pairs):")
    for who, counts in usage.items():
        total = sum(counts.values())
        print(f"  {who:<11}" + "".join(f"  {f}: {100 * counts[f] / total:5.1f}" for f in range(1, 6)))
    print("first-finger match rate:")
    for label, (hit, n) in {**kinds, **by_interval}.items():
        print(f"  {label:<18} {100 * hit / n:5.1f} %  of {n}")
    print("thumb on a black key (% of black-key notes):")
    for who, (hit, n) in thumb_black.items():
        print(f"  {who:<11} {100 * hit / n:5.1f} %")
    print("melodic steps, fingers from the lower note to the higher; the annotators' commonest:")
    for (semitones, a, b), n in pairs.most_common(12):
        print(f"  {semitones:2d} semitones, {a}-{b}: {n:4d} pairs, the estimate the same in "
              f"{100 * pairs_kept[(semitones, a, b)] / n:5.1f} %")
    print("  the estimate's commonest other choice:")
    for (semitones, a, b, c, d), n in pairs_instead.most_common(12):
        print(f"  {semitones:2d} semitones, {a}-{b} played {c}-{d}: {n:4d} pairs")


if __name__ == "__main__":
    main()
