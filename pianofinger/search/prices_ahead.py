"""A lower bound of the cost still to come: the cheapest prices of the onset groups not yet placed.

The step cost of placing an onset group is its priced terms (chord shape,
range position, and, between single notes, succession and skip; see
:meth:`~pianofinger.evaluator.passage.PassageEvaluator.priced_terms`) plus
terms that are never negative when no cost weight is (the hand's discomfort,
lost legato, weak fingers).  The prices of group k depend only on its fingers
and on the fingers of the two groups before it, so the cheapest sum of prices
from group k to the end, over every finger assignment the search may try, is a
dynamic programme backwards over (finger two groups back, finger on the last
group): exact for the prices, a lower bound of the whole cost to go, and
consistent (it never drops by more than a step's prices), so A* stays exact
with it.
"""

from __future__ import annotations

from pianofinger.evaluator.costs import COST_TERMS
from pianofinger.evaluator.passage import PRICED_TERMS, PassageEvaluator

#: The fingers a price may depend on, or None where no price links the groups.
Link = int | None


class PricesAhead:
    """The cheapest prices of groups ``k`` … end from a state, by :meth:`bound`.

    ``choices[k]`` are the finger assignments (low to high pitch) tried for group
    ``k``.  If some cost weight is negative the other terms could lower a cost,
    and the bound is 0 throughout.
    """

    def __init__(self, evaluator: PassageEvaluator, choices: list[list[tuple[int, ...]]]):
        count = len(choices)
        weights = evaluator.solver.cost_weights
        chord_w, range_w, succession_w, skip_w = (float(weights[COST_TERMS[name].index]) for name in PRICED_TERMS)
        self._valid = evaluator.nonnegative
        self._tables: list[dict[tuple[Link, Link], float]] = [{} for _ in range(count + 1)]
        self._tables[count][(None, None)] = 0.0
        if not self._valid:
            return
        for k in range(count - 1, -1, -1):
            skip, succession = evaluator.price_links(k)
            next_skip, next_succession = evaluator.price_links(k + 1)
            befores = sorted({f[0] for f in choices[k - 1]}) if succession else [None]
            two_backs = sorted({f[0] for f in choices[k - 2]}) if skip else [None]
            after = self._tables[k + 1]
            own = []  # each assignment's own prices plus the cheapest prices after it, by the finger before it
            for fingers in choices[k]:
                chord, places = evaluator.group_prices(k, fingers)
                base = chord_w * chord + range_w * places
                own.append((fingers[0], {before: base + after[(before if next_skip else None,
                                                               fingers[0] if next_succession else None)]
                                         for before in befores}))
            firsts = sorted({finger for finger, _ in own})
            succession_cost = {(b, f): succession_w * evaluator.succession_price(k, b, f)[1]
                               for b in befores if b is not None for f in firsts}
            skip_cost = {(a, f): skip_w * evaluator.skip_price(k, a, f) for a in two_backs if a is not None
                         for f in firsts}
            table = self._tables[k]
            for two_back in two_backs:
                for before in befores:
                    table[(two_back, before)] = min(
                        rest[before] + succession_cost.get((before, first), 0.0) + skip_cost.get((two_back, first), 0.0)
                        for first, rest in own)

    def bound(self, k: int, two_back: Link, before: Link) -> float:
        """Cheapest prices of groups ``k`` to the end when the fingers the prices of group ``k``
        depend on are ``two_back`` and ``before`` (as ``succession_fingers`` gives them)."""
        if not self._valid:
            return 0.0
        return self._tables[k][(two_back, before)]
