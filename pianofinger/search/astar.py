"""Generic best-first (A*) search over a problem protocol; it knows nothing of pianos.

A node is a state reached by a path; ``f = g + h``.  The open list is a heap
ordered by ``(f, counter)`` so ties break by insertion order and states are
never compared.  States with the same ``problem.key`` are interchangeable for
the future: each key is expanded at most ``k`` times (once for the single best
path, k times for the k best), which turns the search tree into a lattice.
An optional budget bounds the expansions at each depth (the approximation that
keeps the work linear in the length of the input).  Once a depth holds ``budget``
merge keys cheaper than some f, no node at that depth with that f or more will
ever be expanded; the problem is told so (``limit``) and may leave such
successors unevaluated, which changes nothing but the work.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Hashable, Iterable
from dataclasses import dataclass
from itertools import count
from typing import Any, Protocol

from pianofinger.errors import NoFingeringError


class Problem(Protocol):
    """What :func:`best_first` needs of a problem."""

    def start(self) -> Any:
        """The initial state."""

    def successors(self, state, limit: float = math.inf) -> Iterable[tuple[Any, Any, float]]:
        """``(action, next_state, step_cost)`` for every feasible action.

        An action whose step cost plus its next state's heuristic is surely at least
        ``limit`` will never be expanded: the problem may yield ``(action, None, inf)``
        for it instead of working out its state.
        """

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
class Node:
    """A state and the path that reached it."""

    state: Any
    cost: float
    parent: Node | None
    action: Any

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
        are dropped (counted in ``counts.pruned``); successors that could only be
        dropped so are not evaluated (``counts.skipped``).  None: the exact search.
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
    # the least f pushed for each merge key at each depth (goals left out), for the limit
    least_f: dict[int, dict[Hashable, float]] = {}
    bounded = budget is not None and k == 1
    goals: list[Node] = []
    while open_list:
        _, _, node = heapq.heappop(open_list)
        key = problem.key(node.state)
        if expansions.get(key, 0) >= k:
            counts.merged += 1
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
        limit = _expansion_limit(least_f.get(depth + 1), budget) - node.cost if bounded else math.inf
        for action, child, step in problem.successors(node.state, limit):
            if child is None:
                counts.skipped += 1
                continue
            counts.generated += 1
            g = node.cost + step
            f = g + problem.heuristic(child)
            if bounded and not problem.is_goal(child):
                level = least_f.setdefault(problem.depth(child), {})
                child_key = problem.key(child)
                level[child_key] = min(f, level.get(child_key, math.inf))
            heapq.heappush(open_list, (f, next(tie), Node(child, g, node, action)))
    if not goals:
        raise NoFingeringError(problem.dead_end())
    return goals


def _expansion_limit(level: dict[Hashable, float] | None, budget: int) -> float:
    """The f from which a node at a depth is never expanded: the ``budget``-th least f of the
    depth's merge keys (infinite while fewer keys are known).

    Each of those keys is expanded once before any node of that f or more comes off the
    heap (ties go to the node pushed first), which uses up the depth's budget.
    """
    if level is None or len(level) < budget:
        return math.inf
    return heapq.nsmallest(budget, level.values())[-1]
