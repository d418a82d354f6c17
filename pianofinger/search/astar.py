"""Generic best-first (A*) search over a problem protocol; it knows nothing of pianos.

A node is a state reached by a path; ``f = g + h``.  The open list is a heap
ordered by ``(f, counter)`` so ties break by insertion order and states are
never compared.  States with the same ``problem.key`` are interchangeable for
the future: each key is expanded at most ``k`` times (once for the single best
path, k times for the k best), which turns the search tree into a lattice.
An optional budget bounds the expansions at each depth (the approximation that
keeps the work linear in the length of the input).

A successor may come :class:`Deferred`: a stand-in state and a lower bound of its
step cost, its real cost worked out only when it first reaches the top of the heap
(and then pushed again).  One dropped by a merge or the budget before that is never
worked out.  Deferring changes the work, not the result: nodes are expanded in the
same order (up to equal costs), since a deferred node comes off the heap before its
real cost could.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass
from itertools import count
from typing import Any, Protocol

from pianofinger.errors import NoFingeringError


class Problem(Protocol):
    """What :func:`best_first` needs of a problem."""

    def start(self) -> Any:
        """The initial state."""

    def successors(self, state) -> Iterable[tuple[Any, Any, float]]:
        """``(action, next_state, step_cost)`` for every feasible action; ``next_state`` may
        be :class:`Deferred`, and then ``step_cost`` is its lower bound."""

    def is_goal(self, state) -> bool:
        """Whether ``state`` is complete."""

    def heuristic(self, state) -> float:
        """Estimate of the cost still to come (0 gives uniform-cost search)."""

    def key(self, state) -> Hashable:
        """Identity of a state for merging: equal keys have the same futures."""

    def depth(self, state) -> int:
        """How many steps the state is from the start (for the per-depth budget)."""

    def dead_end(self) -> str:
        """Why the search found nothing (asked only when it fails)."""


@dataclass(frozen=True, slots=True)
class Deferred:
    """A successor whose step cost is not yet worked out.

    ``state`` stands in for the next state: its key, depth and heuristic must be the
    real one's, and it is never a goal.  ``complete()`` returns the real
    ``(next_state, step_cost)``, or None if the action turns out infeasible.
    """

    state: Any
    complete: Callable[[], tuple[Any, float] | None]


@dataclass(frozen=True, slots=True)
class Node:
    """A state and the path that reached it (``cost``, a lower bound while ``pending``)."""

    state: Any
    cost: float
    parent: Node | None
    action: Any
    pending: Callable[[], tuple[Any, float] | None] | None = None

    def path(self) -> list:
        """The actions from the start to this node."""
        actions = []
        node = self
        while node.parent is not None:
            actions.append(node.action)
            node = node.parent
        return actions[::-1]


@dataclass
class SearchCounts:
    """Work done by one search."""

    expanded: int = 0
    generated: int = 0
    merged: int = 0
    pruned: int = 0
    #: deferred successors merged or pruned before their cost was worked out
    skipped: int = 0


def best_first(problem: Problem, k: int = 1, budget: int | None = None, counts: SearchCounts | None = None,
               progress=None):
    """Return the ``k`` cheapest goal nodes (cheapest first) by A* search.

    Parameters
    ----------
    problem : Problem
    k : int
        Number of complete solutions wanted.
    budget : int, optional
        Most nodes expanded at one depth; beyond it a depth's remaining nodes
        are dropped (counted in ``counts.pruned``).  None: the exact search.
        Deferred successors merged or dropped before their cost was worked out are
        also counted in ``counts.skipped``.
    counts : SearchCounts, optional
        Filled with the work done.
    progress : callable, optional
        Called with each new greatest depth expanded.

    Raises
    ------
    NoFingeringError
        If the open list empties before any goal is reached, with the
        problem's reason.
    """
    counts = counts if counts is not None else SearchCounts()
    tie = count()
    start = problem.start()
    open_list = [(problem.heuristic(start), next(tie), Node(start, 0.0, None, None))]
    expansions: dict[Hashable, int] = {}
    per_depth: dict[int, int] = {}
    goals: list[Node] = []
    while open_list:
        _, _, node = heapq.heappop(open_list)
        key = problem.key(node.state)
        if expansions.get(key, 0) >= k:
            counts.merged += 1
            counts.skipped += node.pending is not None
            continue
        if node.pending is not None:
            if budget is not None and per_depth.get(problem.depth(node.state), 0) >= budget:
                counts.pruned += 1
                counts.skipped += 1
                continue
            done = node.pending()
            if done is not None:
                child, step = done
                g = node.parent.cost + step
                worked_out = Node(child, g, node.parent, node.action)
                heapq.heappush(open_list, (g + problem.heuristic(child), next(tie), worked_out))
            continue
        expansions[key] = expansions.get(key, 0) + 1
        if problem.is_goal(node.state):
            goals.append(node)
            if len(goals) == k:
                break
            continue
        depth = problem.depth(node.state)
        if budget is not None and per_depth.get(depth, 0) >= budget:
            counts.pruned += 1
            continue
        if progress is not None and depth not in per_depth:
            progress(depth)
        per_depth[depth] = per_depth.get(depth, 0) + 1
        counts.expanded += 1
        for action, child, step in problem.successors(node.state):
            counts.generated += 1
            g = node.cost + step
            if isinstance(child, Deferred):
                successor = Node(child.state, g, node, action, child.complete)
            else:
                successor = Node(child, g, node, action)
            heapq.heappush(open_list, (g + problem.heuristic(successor.state), next(tie), successor))
    if not goals:
        raise NoFingeringError(problem.dead_end())
    return goals
