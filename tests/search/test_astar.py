"""The generic best-first search on toy graphs (no piano knowledge)."""

from functools import partial

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pianofinger.errors import NoFingeringError
from pianofinger.search.astar import Deferred, SearchCounts, best_first


class Graph:
    """A weighted directed graph as a search problem: states are node names."""

    def __init__(self, edges, start, goal, h=None, depth=None, defer=False):
        self.edges = edges
        self._start = start
        self.goal = goal
        self.h = h or {}
        self._depth = depth or {}
        self.defer = defer  # deferred successors come with half their cost as the lower bound (goals never:
        # the protocol says a stand-in state is never a goal)
        self.evaluated = []
        self.expanded = []

    def start(self):
        return self._start

    def successors(self, state):
        self.expanded.append(state)
        for target, cost in self.edges.get(state, []):
            action = f"{state}->{target}"
            if self.defer and target != self.goal:
                yield action, Deferred(target, partial(self._evaluate, action, target, cost)), cost / 2
            else:
                yield action, *self._evaluate(action, target, cost)

    def _evaluate(self, action, target, cost):
        self.evaluated.append(action)
        return target, cost

    def is_goal(self, state):
        return state == self.goal

    def heuristic(self, state):
        return self.h.get(state, 0.0)

    def key(self, state):
        return state

    def depth(self, state):
        return self._depth.get(state, 0)

    def dead_end(self):
        return f"{self.goal} cannot be reached"


def path_of(node):
    return [action.split("->")[1] for action in node.path()]


def test_cheapest_path_beats_fewest_edges():
    graph = Graph({"a": [("b", 1), ("d", 10)], "b": [("c", 1)], "c": [("d", 1)]}, "a", "d")
    (best,) = best_first(graph)
    assert path_of(best) == ["b", "c", "d"]
    assert best.cost == 3


def test_admissible_heuristic_keeps_the_optimum():
    edges = {"s": [("a", 2), ("b", 1)], "a": [("g", 2)], "b": [("g", 5)]}
    graph = Graph(edges, "s", "g", h={"a": 2, "b": 1})
    (best,) = best_first(graph)
    assert path_of(best) == ["a", "g"] and best.cost == 4


def test_k_best_paths_in_order():
    edges = {"s": [("a", 1), ("b", 2), ("c", 3)], "a": [("g", 1)], "b": [("g", 1)], "c": [("g", 1)]}
    nodes = best_first(Graph(edges, "s", "g"), k=3)
    assert [n.cost for n in nodes] == [2, 3, 4]
    assert [path_of(n) for n in nodes] == [["a", "g"], ["b", "g"], ["c", "g"]]


def test_states_with_one_key_are_expanded_once():
    # a diamond: "m" is reached twice; its successors are generated once
    edges = {"s": [("a", 1), ("b", 2)], "a": [("m", 1)], "b": [("m", 1)], "m": [("g", 1)]}
    counts = SearchCounts()
    (best,) = best_first(Graph(edges, "s", "g"), counts=counts)
    assert best.cost == 3
    assert counts.merged == 1


def test_no_path_raises_with_the_reason():
    with pytest.raises(NoFingeringError, match="z cannot be reached"):
        best_first(Graph({"a": [("b", 1)]}, "a", "z"))


def test_budget_bounds_expansions_per_depth():
    # the cheap first steps lead to dear endings: the exact search finds x4, a budget of 2 cannot
    edges = {"s": [(f"x{i}", i + 1) for i in range(5)], **{f"x{i}": [("g", 10 - 2 * i)] for i in range(5)}}
    depth = {"s": 0, **{f"x{i}": 1 for i in range(5)}, "g": 2}
    exact = best_first(Graph(edges, "s", "g", depth=depth))[0]
    counts = SearchCounts()
    bounded = best_first(Graph(edges, "s", "g", depth=depth), budget=2, counts=counts)[0]
    assert exact.cost == 7 and path_of(exact) == ["x4", "g"]
    assert bounded.cost == 10 and counts.expanded == 3 and counts.pruned == 3


def test_deferred_successors_the_budget_drops_are_never_worked_out():
    # budget 2: c1 (f 2) and c2 (f 2.5) are expanded at depth 2 before b's child c5 (f 3.5,
    # at least 2.75) comes off the heap, so c5 is dropped unevaluated; c4 (f 2.7, at least
    # 2.35) is worked out first, then dropped
    edges = {"s": [("a", 1), ("b", 2)], "a": [("c1", 1), ("c2", 1.5), ("c3", 3)], "b": [("c4", 0.7), ("c5", 1.5)],
             **{f"c{i}": [("g", 1)] for i in range(1, 6)}}
    depth = {"s": 0, "a": 1, "b": 1, **{f"c{i}": 2 for i in range(1, 6)}, "g": 3}
    counts = SearchCounts()
    graph = Graph(edges, "s", "g", depth=depth, defer=True)
    (best,) = best_first(graph, budget=2, counts=counts)
    assert "b->c5" not in graph.evaluated and "b->c4" in graph.evaluated
    assert counts.skipped == 1 and counts.pruned == 2
    assert path_of(best) == ["a", "c1", "g"] and best.cost == 3


def test_a_deferred_successor_whose_state_was_expanded_is_merged_unevaluated():
    # m is reached through a (cost 2) and, dearer, through b (3.5, at least 2.75, so it comes
    # off the heap before the goal at 3): the second is never worked out
    edges = {"s": [("a", 1), ("b", 2)], "a": [("m", 1)], "b": [("m", 1.5)], "m": [("g", 1)]}
    counts = SearchCounts()
    graph = Graph(edges, "s", "g", defer=True)
    (best,) = best_first(graph, counts=counts)
    assert best.cost == 3 and "b->m" not in graph.evaluated
    assert counts.merged == 1 and counts.skipped == 1


layered = st.lists(  # edges between successive layers of up to 4 nodes: (from, to, cost) per layer
    st.lists(st.tuples(st.integers(0, 3), st.integers(0, 3), st.integers(1, 9)), min_size=1, max_size=10),
    min_size=2, max_size=4,
)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(layered, st.sampled_from([None, 1, 2, 3]), st.lists(st.integers(0, 5), min_size=4, max_size=4),
       st.integers(1, 2))
def test_deferring_changes_the_work_not_the_result(layers, budget, h, k):
    edges, depth = {}, {"s": 0, "g": len(layers) + 1}
    for i in range(4):
        edges.setdefault("s", []).append((f"0.{i}", 1 + i / 8))
    for layer, links in enumerate(layers):
        for a, b, cost in links:  # costs made distinct, so no two paths tie
            edges.setdefault(f"{layer}.{a}", []).append((f"{layer + 1}.{b}", cost + (a + 4 * b) / 64 / 4 ** layer))
    for i in range(4):
        edges.setdefault(f"{len(layers)}.{i}", []).append(("g", 1))
    for name in ({n for targets in edges.values() for n, _ in targets} | set(edges)) - set(depth):
        depth[name] = int(name.split(".")[0]) + 1
    heuristic = {name: (len(layers) + 1 - depth[name]) * h[depth[name] % 4] for name in depth}
    runs = []
    for defer in (True, False):
        graph = Graph(edges, "s", "g", heuristic, depth, defer)
        try:
            nodes = best_first(graph, k=k, budget=budget)
            runs.append((graph.expanded, [(path_of(n), n.cost) for n in nodes]))
        except NoFingeringError:
            runs.append(None)
    assert runs[0] == runs[1]
