"""Textbook scale fingerings: two-octave C, G, F and B-flat major, hands together (not a test).

Each scale runs up two octaves and down again in sixteenths at 60 qpm (0.25 s a
note), legato, the left hand an octave below the right; the search's fingering
is compared note by note with the standard fingering taught for these scales
(C and G major RH 123 1234 123 12345, LH 54321 321 4321 321; F major RH
1234 123 1234 1234, LH as C; B-flat major RH 2123 1234 123 1234, LH
3214 321 3214 3213; the same fingers back down).

    python bench/scales.py [--params FILE.toml] [--budget N]
"""

from __future__ import annotations

import argparse
import time

from pianofinger import load_params
from pianofinger.search import DEFAULT_BUDGET, find_fingering
from pianofinger.touches import Hand, Touch, make_piece

#: Tonic (MIDI, right hand), fingering of the right hand and of the left hand, two octaves up.
SCALES = {
    "C": (60, "123123412312345", "543213214321321"),
    "G": (67, "123123412312345", "543213214321321"),
    "F": (65, "123412312341234", "543213214321321"),
    "Bb": (70, "212312341231234", "321432132143213"),
}
MAJOR_STEPS = (2, 2, 1, 2, 2, 2, 1)
NOTE_S = 0.25


def scale_piece(tonic: int):
    """Both hands up two octaves and down, as a Piece; returns (piece, right-hand pitches)."""
    up = [tonic]
    for i in range(14):
        up.append(up[-1] + MAJOR_STEPS[i % 7])
    pitches = up + up[-2::-1]
    touches = []
    for i, pitch in enumerate(pitches):
        liaison = 1.0 if i < len(pitches) - 1 else 0.5
        for hand, shift in ((Hand.RIGHT, 0), (Hand.LEFT, -12)):
            touches.append(Touch(0, pitch + shift, i * NOTE_S, (i + 1) * NOTE_S, 0.6, liaison, hand))
    return make_piece(touches, None, "scale"), pitches


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--params", default=None, help="model parameters (TOML); default the shipped ones")
    parser.add_argument("--budget", type=int, default=DEFAULT_BUDGET)
    args = parser.parse_args()
    params = load_params(args.params) if args.params else None
    total = agree = 0
    for name, (tonic, right, left) in SCALES.items():
        piece, _ = scale_piece(tonic)
        began = time.perf_counter()
        found = find_fingering(piece, params=params, budget=args.budget)
        seconds = time.perf_counter() - began
        for hand, book in ((found.right, right), (found.left, left)):
            want = [int(c) for c in book + book[-2::-1]]
            got = list(hand.fingers)
            same = sum(a == b for a, b in zip(got, want))
            total, agree = total + len(want), agree + same
            print(f"{name:<3} {hand.hand.value:<5} {''.join(map(str, got))}  book {''.join(map(str, want))}  "
                  f"{same}/{len(want)}  {seconds:.1f} s")
    print(f"agreement with the textbook: {agree}/{total} = {100 * agree / total:.1f} %")


if __name__ == "__main__":
    main()
