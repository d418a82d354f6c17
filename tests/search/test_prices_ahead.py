"""The prices still to come: exact for the prices, and what it does to the search."""

import dataclasses
import itertools
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pianofinger.arithmetic import weighted_sum
from pianofinger.evaluator.params import DEFAULT_PARAMS
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.evaluator.range_position import RANGE_CLASSES
from pianofinger.evaluator.succession import CHORD_CLASSES, SKIP_CLASSES, SUCCESSION_CLASSES
from pianofinger.hand import hand_model
from pianofinger.search.astar import SearchCounts, best_first
from pianofinger.search.prices_ahead import PricesAhead
from pianofinger.search.problem import FingeringProblem
from pianofinger.touches import Hand, Touch, check_touches

MODEL = hand_model("M")


def random_prices(seed: int, scale: float = 1.0):
    """The shipped parameters with every price drawn at random (0 to ``scale``)."""
    rng = np.random.default_rng(seed)

    def table(classes):
        return dict(zip(classes, rng.uniform(0.0, scale, len(classes))))

    return dataclasses.replace(DEFAULT_PARAMS, succession_prices=table(SUCCESSION_CLASSES),
                               skip_prices=table(SKIP_CLASSES), chord_prices=table(CHORD_CLASSES),
                               range_prices=table(RANGE_CLASSES))


def groups_passage(groups, hand=Hand.RIGHT):
    """Touches for onset groups of pitches, 0.25 s apart."""
    return check_touches([Touch(0, p, 0.25 * k, 0.25 * (k + 1), 0.6, 1.0, hand)
                          for k, pitches in enumerate(groups) for p in pitches])


def cheapest_prices(evaluator, choices, k, chosen):
    """Cheapest sum of the prices of groups k... by trying every assignment, after the
    assignments ``chosen`` of groups 0..k-1."""
    weights = evaluator.solver.cost_weights
    best = math.inf
    for rest in itertools.product(*choices[k:]):
        fingers = list(chosen) + list(rest)
        total = 0.0
        for j in range(k, len(choices)):
            skip, succession = evaluator.price_links(j)
            two_back = fingers[j - 2][0] if skip else None
            before = fingers[j - 1][0] if succession else None
            extra, _ = evaluator.priced_terms(j, fingers[j], two_back, before)
            total += weighted_sum(weights, extra)
        best = min(best, total)
    return best


group_pitches = st.lists(st.integers(57, 70), min_size=1, max_size=2, unique=True).map(sorted)


@settings(max_examples=20, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(group_pitches, min_size=1, max_size=4), st.integers(0, 2**32 - 1),
       st.sampled_from([Hand.RIGHT, Hand.LEFT]))
def test_the_bound_is_the_cheapest_sum_of_prices_from_every_state(groups, seed, hand):
    touches = groups_passage(groups, hand)
    params = random_prices(seed)
    evaluator = PassageEvaluator(touches, hand, MODEL, params)
    choices = FingeringProblem(touches, hand, MODEL, params, evaluator=evaluator)._actions
    ahead = PricesAhead(evaluator, choices)
    for k in range(len(choices) + 1):
        for chosen in itertools.product(*choices[:k]):
            skip, succession = evaluator.price_links(k)
            two_back = chosen[k - 2][0] if skip else None
            before = chosen[k - 1][0] if succession else None
            assert math.isclose(ahead.bound(k, two_back, before), cheapest_prices(evaluator, choices, k, chosen),
                                rel_tol=1e-12, abs_tol=1e-12)


def test_the_bound_is_zero_when_a_cost_weight_is_negative():
    params = random_prices(1)
    params = dataclasses.replace(params, cost_weights={**params.cost_weights, "posture": -1.0})
    touches = groups_passage([[60], [62], [64]])
    evaluator = PassageEvaluator(touches, Hand.RIGHT, MODEL, params)
    problem = FingeringProblem(touches, Hand.RIGHT, MODEL, params, evaluator=evaluator)
    assert PricesAhead(evaluator, problem._actions).bound(0, None, None) == 0.0


def test_the_bound_spares_the_search_work_where_prices_decide(monkeypatch):
    # prices that dwarf the hand's discomfort: with the bound, the exact search goes
    # almost straight to the cheapest prices; without it, it tries far more fingerings
    params = random_prices(7, scale=50.0)
    touches = groups_passage([[60], [62], [64], [65], [67], [69]])
    with_bound, without = SearchCounts(), SearchCounts()
    (found,) = best_first(FingeringProblem(touches, Hand.RIGHT, MODEL, params, heuristic_weight=0.0),
                          counts=with_bound)
    monkeypatch.setattr(PricesAhead, "bound", lambda self, k, two_back, before: 0.0)
    (plain,) = best_first(FingeringProblem(touches, Hand.RIGHT, MODEL, params, heuristic_weight=0.0), counts=without)
    assert math.isclose(found.cost, plain.cost, rel_tol=1e-12)
    assert with_bound.expanded * 2 < without.expanded
