"""Kim's Table 2: the written fingerings of two Chopin excerpts (Cortot's edition) ranked by the evaluator.

Right hand, legato (liaison 1.0), four double notes of 0.2 s each at intensity 0.6.

- Piece A, Etude Op. 25 No. 8, m. 32: (F3,Db4) (F#3,D4) (G3,Eb4) (G#3,E4).
  Kim's costs: (14)(25)(14)(25) 1636 [his result], (14)(25)(13)(24) 2161,
  (25)(14)(25)(14) 3018, (13)(14)(13)(14) infinite (his program could not
  play successive touches of one finger).
- Piece B, Etude Op. 25 No. 6, m. 5: (B3,D#4) (C#4,E4) (Cx4=D4,E#4=F4) (Dx4=E4,F#4).
  Kim's costs: (13)(24)(15)(23) 1312 [his result], (13)(24)(15)(24) 1509,
  (13)(24)(13)(24) 2001, (24)(35)(14)(23) 2572.

Our cost units differ from Kim's; what must agree is that his result costs least.
Kim's cost is the integral of the minimised G, so these tests use the hand-set
parameters (cost weights = pose weights); further tests check that the shipped cost
weights, learned from human fingerings, also put his result first, and run the whole
search (as ``pianofinger annotate`` does) on both excerpts.
Run with ``-s`` to see the table.
"""

from __future__ import annotations

import functools
import math

import pytest

from pianofinger.evaluator import DEFAULT_PARAMS, HAND_SET_PARAMS, evaluate_fingering, fingers_from_groups
from pianofinger.hand import hand_model
from pianofinger.search import find_hand_fingering
from pianofinger.touches import Hand, Touch, check_touches

STEP = 0.2
PIECES = {
    "A": [(53, 61), (54, 62), (55, 63), (56, 64)],
    "B": [(59, 63), (61, 64), (62, 65), (64, 66)],
}
WRITTEN = {
    "A": ["(14)(25)(14)(25)", "(14)(25)(13)(24)", "(25)(14)(25)(14)", "(13)(14)(13)(14)"],
    "B": ["(13)(24)(15)(23)", "(13)(24)(15)(24)", "(13)(24)(13)(24)", "(24)(35)(14)(23)"],
}
KIM = {
    "A": {"(14)(25)(14)(25)": 1636, "(14)(25)(13)(24)": 2161, "(25)(14)(25)(14)": 3018, "(13)(14)(13)(14)": math.inf},
    "B": {"(13)(24)(15)(23)": 1312, "(13)(24)(15)(24)": 1509, "(13)(24)(13)(24)": 2001, "(24)(35)(14)(23)": 2572},
}
RESULT = {"A": "(14)(25)(14)(25)", "B": "(13)(24)(15)(23)"}


def touches(piece: str):
    return check_touches(
        [
            Touch(0, pitch, i * STEP, (i + 1) * STEP, 0.6, 1.0, Hand.RIGHT)
            for i, pair in enumerate(PIECES[piece])
            for pitch in pair
        ]
    )


def groups(fingering: str) -> list[tuple[int, ...]]:
    return [tuple(int(c) for c in group) for group in fingering.strip("()").split(")(")]


@functools.cache
def evaluate(piece: str, fingering: str, learned: bool = False):
    """The evaluation with Kim's cost (the hand-set parameters) or, with ``learned``, the shipped ones."""
    t = touches(piece)
    params = DEFAULT_PARAMS if learned else HAND_SET_PARAMS
    return evaluate_fingering(t, fingers_from_groups(t, groups(fingering)), params=params)


def table(piece: str, extra=()) -> str:
    rows = [f"Piece {piece}: {'fingering':<18} {'ours':>10} {'Kim':>6}  verdict"]
    for fingering in [*WRITTEN[piece], *extra]:
        e = evaluate(piece, fingering)
        kim = KIM[piece].get(fingering)
        kim_text = "" if kim is None else ("inf" if kim == math.inf else str(kim))
        rows.append(f"         {fingering:<18} {e.cost:>10.3f} {kim_text:>6}  {e.reason or 'feasible'}")
    return "\n".join(rows)


@pytest.mark.parametrize("piece", ["A", "B"])
def test_the_papers_result_costs_least(piece):
    text = table(piece)
    print("\n" + text)  # noqa: T201 - the table is this test's report
    best = evaluate(piece, RESULT[piece])
    assert best.feasible, text
    for fingering in WRITTEN[piece]:
        if fingering != RESULT[piece]:
            assert best.cost < evaluate(piece, fingering).cost, text


def test_the_hand_turned_round_costs_far_more():
    text = table("A", extra=["(41)(52)(41)(52)"])
    print("\n" + text)  # noqa: T201
    turned = evaluate("A", "(41)(52)(41)(52)")
    best = evaluate("A", RESULT["A"])
    assert turned.cost == math.inf or turned.cost > 3 * best.cost, text


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="not reproduced: Kim ranks (13)(24)(15)(24) (1509) and (13)(24)(13)(24) (2001) above (24)(35)(14)(23) "
    "(2572); ours puts (24)(35)(14)(23) third (15.66, between 15.26 and 29.91, all above the result's 13.15)",
)
def test_piece_b_ranking_follows_kim():
    costs = [evaluate("B", f).cost for f in WRITTEN["B"]]
    assert costs == sorted(costs), table("B")


def test_piece_a_ranking_follows_kim():
    # among Kim's finite costs; his infinite (13)(14)(13)(14) was a limit of his program (footnote 4)
    costs = [evaluate("A", f).cost for f in WRITTEN["A"][:3]]
    assert costs == sorted(costs), table("A")


@pytest.mark.parametrize("piece", ["A", "B"])
def test_the_papers_result_costs_least_with_the_learned_weights(piece):
    best = evaluate(piece, RESULT[piece], learned=True)
    others = [evaluate(piece, f, learned=True) for f in WRITTEN[piece] if f != RESULT[piece]]
    assert all(best.cost < other.cost for other in others), [(f, evaluate(piece, f, learned=True).cost)
                                                             for f in WRITTEN[piece]]


def searched(piece: str) -> str:
    """The fingering the whole search (as ``pianofinger annotate`` runs it) gives the excerpt."""
    fingers = [str(f) for f in find_hand_fingering(touches(piece), Hand.RIGHT, hand_model("M"), DEFAULT_PARAMS).fingers]
    return "".join(f"({''.join(fingers[i:i + 2])})" for i in range(0, len(fingers), 2))


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="not reproduced with the shipped parameters: the search gives (13)(24)(35)(34), 4.73 against 6.25 for "
    "Kim's (13)(24)(15)(23), whose thumb and little finger on the minor third D4-F4 the annotators of PIG 031-150 "
    "never chose in the right hand (chord price 2.00; docs/learning.md)",
)
def test_the_search_gives_piece_b_kims_fingering():
    assert searched("B") == RESULT["B"]


def test_the_search_gives_piece_a_kims_fingering():
    assert searched("A") == RESULT["A"]
