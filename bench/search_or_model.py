"""Search error or model error? The annotators' fingerings priced by the model beside the search's (not a test).

For each piece with estimates in a folder (as ``pianofinger benchmark`` writes them)
and each hand, every annotator's fingering is played through the evaluator with the
same parameters: if it costs less than the estimate, the search missed a cheaper
fingering (a search error); if it costs more, the model prefers its own (a model
error); or the model cannot play it at all (the reason is printed).  The summary adds
up, per hand and term, what the annotators' fingerings cost more than the search's.

    python bench/search_or_model.py ../shared/data/pig val-estimates --pieces 35,45,55 [--params FILE.toml]
"""

from __future__ import annotations

import argparse
from collections import Counter, defaultdict
from pathlib import Path

from pianofinger.benchmark import annotator_files, estimate_file, fingering_folder, parse_pieces
from pianofinger.evaluator import evaluate_fingering
from pianofinger.evaluator.params import DEFAULT_PARAMS, load_params
from pianofinger.score.pig import read_pig
from pianofinger.touches import Hand


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pig_dir", type=Path)
    parser.add_argument("estimates", type=Path)
    parser.add_argument("--pieces", type=parse_pieces, required=True, help="as for pianofinger benchmark")
    parser.add_argument("--params", type=Path, default=None, help="the parameters the estimates were made with")
    args = parser.parse_args()
    params = load_params(args.params) if args.params else DEFAULT_PARAMS
    folder = fingering_folder(args.pig_dir)
    verdicts = Counter()
    excess = {hand: defaultdict(float) for hand in Hand}
    for piece in args.pieces:
        estimate = read_pig(estimate_file(args.estimates, piece))
        annotators = [(path, read_pig(path)) for path in annotator_files(folder, piece)]
        for hand in Hand:
            touches = estimate.touches(hand)
            fingers = [t.finger for t in touches]
            if not touches or None in fingers:
                continue  # the search left notes of this hand unfingered
            searched = evaluate_fingering(touches, fingers, hand=hand, params=params)
            for annotator, fingered in annotators:
                human = [t.finger for t in fingered.touches(hand)]
                if None in human or len(human) != len(fingers):
                    continue
                theirs = evaluate_fingering(touches, human, hand=hand, params=params)
                agree = sum(a == b for a, b in zip(fingers, human)) / len(fingers)
                if not theirs.feasible:
                    verdict = f"unplayable in the model: {theirs.reason}"
                    verdicts["unplayable"] += 1
                elif theirs.cost < searched.cost:
                    verdict = "annotator cheaper: search error"
                    verdicts["search error"] += 1
                else:
                    verdict = "search cheaper: model error"
                    verdicts["model error"] += 1
                    for name, value in theirs.terms.items():
                        excess[hand][name] += value - searched.terms[name]
                print(f"{annotator.name} {hand.name.lower():5} agree {agree:4.0%}  search {searched.cost:8.2f}  "
                      f"annotator {theirs.cost:8.2f}  {verdict}", flush=True)
    print(", ".join(f"{kind}: {n}" for kind, n in verdicts.items()))
    for hand in Hand:
        terms = {name: round(value, 2) for name, value in excess[hand].items() if abs(value) >= 0.01}
        print(f"{hand.name.lower()} hand, what the annotators' playable fingerings cost more, by term: {terms}")


if __name__ == "__main__":
    main()
