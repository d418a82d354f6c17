"""Best-first search over fingerings (Kim, Sec. 2): find_fingering() for both hands of a piece."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import replace

from pianofinger.errors import NoFingeringError
from pianofinger.evaluator import evaluate_fingering
from pianofinger.evaluator.params import DEFAULT_PARAMS, ModelParams
from pianofinger.evaluator.passage import PassageEvaluator
from pianofinger.fingering import Fingering, HandFingering, SearchStats
from pianofinger.hand import HandModel, hand_model
from pianofinger.search.astar import SearchCounts, best_first
from pianofinger.search.fallback import fallback_fingers
from pianofinger.search.problem import FingeringProblem
from pianofinger.timeline import group_members
from pianofinger.touches import Hand, Piece, pitch_name

log = logging.getLogger(__name__)

#: Default bound on the nodes expanded per onset group: keeps the work linear in the
#: length of a piece (docs/benchmarks.md measures what it costs against the exact search).
DEFAULT_BUDGET = 6
#: Passages given up on (at least; or a tenth of the onset groups) before the search of a hand fails.
MAX_UNPLAYABLE = 50
#: A note still sounding this long (s) after an onset is held over it: if the hand cannot
#: play on while holding it, it is let go at that onset instead.
HELD_OVER_S = 0.05
#: Shortest a let-go note is held (s).
MIN_HOLD_S = 0.02
#: Fewest touches in each hand for the hands to be searched in two processes.
PARALLEL_MIN_TOUCHES = 150
#: Powell's stopping tolerance (relative fall of G in a sweep) while the search prices the
#: steps it tries: looser than the evaluator's ``pose_ftol``, since most of those poses
#: are never used; the fingerings found are then costed at the evaluator's own tolerance
#: (docs/benchmarks.md, "The search: poses to a looser tolerance").
SEARCH_POSE_FTOL = 1e-2

__all__ = ["DEFAULT_BUDGET", "PARALLEL_MIN_TOUCHES", "SEARCH_POSE_FTOL", "find_fingering", "find_hand_fingering"]


def find_fingering(
    piece: Piece,
    *,
    hands: tuple[Hand, ...] = (Hand.RIGHT, Hand.LEFT),
    model: HandModel | None = None,
    params: ModelParams | None = None,
    alternatives: int = 0,
    heuristic_weight: float = 1.0,
    budget: int | None = DEFAULT_BUDGET,
    respect_printed: bool = True,
    progress: Callable[[Hand, int, int], None] | None = None,
    jobs: int = 1,
    search_pose_ftol: float | None = SEARCH_POSE_FTOL,
    exact_costs: bool = True,
) -> Fingering:
    """Decide a finger for every note of ``piece``.

    Parameters
    ----------
    piece : Piece
    hands : tuple of Hand
        The hands to finger; the others are left unfingered.
    model : HandModel, optional
        The hand (default: medium).
    params : ModelParams, optional
    alternatives : int
        Also report this many next-best complete fingerings per hand.
    heuristic_weight : float
        Weight of the heuristic's estimate per touch left; 0 leaves only the prices
        ahead, a lower bound, so that without a budget the search is exact for the
        costs it prices (with ``search_pose_ftol=None``, the parameters' own).
    budget : int or None
        Most nodes expanded per onset group; None for the exact search.
    respect_printed : bool
        Keep fingers printed in the score (constraints of the search).
    progress : callable, optional
        Called as ``progress(hand, groups_done, groups_total)``.
    jobs : int
        With 2 or more, the left hand is searched in a worker process while this
        one searches the right (when both hands have at least
        :data:`PARALLEL_MIN_TOUCHES` touches; a worker takes about a second to start).
    search_pose_ftol : float or None
        Powell's stopping tolerance while the search prices its steps, when looser than
        ``params.pose_ftol``; the fingerings found are costed again at ``params``' own.
        None prices them at ``params``' tolerance throughout.
    exact_costs : bool
        Cost the fingerings found again at ``params``' tolerance (and rank the
        alternatives by it).  False keeps the search's own costs, for callers that
        use only the fingers (``pianofinger benchmark``): 10-20 % less time.
    """
    model = model or hand_model("M")
    params = params or DEFAULT_PARAMS
    options = {"alternatives": alternatives, "heuristic_weight": heuristic_weight, "budget": budget,
               "respect_printed": respect_printed, "search_pose_ftol": search_pose_ftol, "exact_costs": exact_costs}
    wanted = [hand for hand in Hand if hand in hands]
    parallel = jobs >= 2 and len(wanted) == 2 and all(len(piece.touches(h)) >= PARALLEL_MIN_TOUCHES for h in wanted)
    results = {hand: _unfingered(hand, piece.touches(hand)) for hand in Hand if hand not in hands}
    if parallel:
        results.update(_both_hands_at_once(piece, model, params, options, progress))
    else:
        for hand in wanted:
            report = (lambda done, total, h=hand: progress(h, done, total)) if progress else None
            results[hand] = find_hand_fingering(piece.touches(hand), hand, model, params, progress=report, **options)
    for hand in Hand:
        for message in results[hand].warnings:
            log.warning(f"{piece.path}, {hand.value} hand, {message}")
    return Fingering(piece, results[Hand.RIGHT], results[Hand.LEFT])


def _unfingered(hand: Hand, touches) -> HandFingering:
    """A hand the caller did not ask for: no fingers, no cost."""
    return HandFingering(hand, touches, (None,) * len(touches), (0.0,) * len(touches), 0.0)


def _both_hands_at_once(piece, model, params, options, progress) -> dict:
    """The left hand in a worker process, the right here; progress of both is passed on."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    manager = multiprocessing.Manager() if progress else None
    queue = manager.Queue() if manager else None

    def relay():
        while queue is not None and not queue.empty():
            progress(Hand.LEFT, *queue.get())

    try:
        with ProcessPoolExecutor(max_workers=1) as pool:
            left = pool.submit(_hand_in_worker, piece.touches(Hand.LEFT), model, params, options, queue)

            def report_right(done, total):
                relay()
                progress(Hand.RIGHT, done, total)

            right = find_hand_fingering(piece.touches(Hand.RIGHT), Hand.RIGHT, model, params,
                                        progress=report_right if progress else None, **options)
            while progress is not None and not left.done():
                relay()
                time.sleep(0.1)
            result = {Hand.RIGHT: right, Hand.LEFT: left.result()}
            relay()
            return result
    finally:
        if manager is not None:
            manager.shutdown()


def _hand_in_worker(touches, model, params, options, queue) -> HandFingering:
    report = (lambda done, total: queue.put((done, total))) if queue is not None else None
    return find_hand_fingering(touches, Hand.LEFT, model, params, progress=report, **options)


def find_hand_fingering(touches, hand: Hand, model: HandModel, params: ModelParams, *, alternatives: int = 0,
                        heuristic_weight: float = 1.0, budget: int | None = DEFAULT_BUDGET,
                        respect_printed: bool = True, progress=None,
                        search_pose_ftol: float | None = SEARCH_POSE_FTOL, exact_costs: bool = True) -> HandFingering:
    """Finger one hand's touches (arguments as :func:`find_fingering`).

    Onset groups the hand cannot play (or cannot go on from) are left out of the
    search, fingered on their own (:mod:`pianofinger.search.fallback`) and named
    in a warning; six or more notes at once stay unfingered.  When the search
    prices its steps at a looser pose tolerance than ``params``', the fingerings it
    finds (the best and the ``alternatives``) are evaluated again with ``params``
    and ranked by that cost, unless ``exact_costs`` is false.

    Raises
    ------
    NoFingeringError
        If more than :data:`MAX_UNPLAYABLE` passages had to be given up.
    """
    began = time.perf_counter()
    touches = tuple(touches)
    groups = group_members(touches)
    played = {t.index: t for t in touches}  # as the hand plays them: a held note may be let go early
    skipped: dict[int, str] = {}  # groups left out of the search, and why
    warnings: list[str] = []  # notes let go early
    for k, group in enumerate(groups):
        if len(group) > 5:
            skipped[k] = f"{len(group)} notes at once in one hand"
    counts = SearchCounts()
    work = [0, 0]  # pose solves and lookups over all attempts
    left_out = None  # (group left out last, the group before it)
    priced = params
    if search_pose_ftol is not None and search_pose_ftol > params.pose_ftol:
        priced = replace(params, pose_ftol=search_pose_ftol)
    while True:
        kept = [played[t.index] for k, g in enumerate(groups) if k not in skipped for t in g]
        if not kept:
            fingers = _fallbacks(groups, skipped, warnings, hand, model, params, budget, respect_printed)
            return _hand_result(hand, touches, fingers, {}, 0.0, warnings, (), counts, work, began)
        costed_again = priced is not params and exact_costs
        evaluator = PassageEvaluator(kept, hand, model, priced, keep_runs=costed_again)
        problem = FingeringProblem(kept, hand, model, priced, heuristic_weight, respect_printed, evaluator)
        empty = problem.unplayable_groups()
        if empty:
            for k in empty:
                skipped[_original_group(groups, problem.groups[k])] = problem.unplayable_reason(k)
            continue
        try:
            report = (lambda depth: progress(min(depth, len(groups)), len(groups))) if progress else None
            nodes = best_first(problem, k=1 + alternatives, budget=budget, counts=counts, progress=report)
        except NoFingeringError as err:
            work[0] += evaluator.solves
            work[1] += evaluator.lookups
            failed = problem.deepest_failure()
            if failed is None or len(skipped) >= max(MAX_UNPLAYABLE, len(groups) // 10):
                raise NoFingeringError(f"{hand.value} hand: {err}") from None
            group = problem.groups[min(failed, len(problem.groups) - 1)]
            before = _original_group(groups, problem.groups[failed - 1]) if 0 < failed < len(problem.groups) else None
            held = _held_over(kept, group)
            if held:
                # a note held on while the hand must go elsewhere: let it go (the pedal holds it)
                for touch in held:
                    played[touch.index] = replace(touch, end=max(group[0].start, touch.start + MIN_HOLD_S))
                warnings.append(_released(held, group))
            elif left_out is not None and before is not None and before == left_out[1]:
                # the search died again right after the same group: that group, not the ones
                # after it, is what the hand cannot play; put back the one left out in vain
                del skipped[left_out[0]]
                skipped[before] = f"the hand cannot play on from it ({err})"
                left_out = None
            else:
                left_out = (_original_group(groups, group), before)
                skipped[left_out[0]] = str(err)
            continue
        if progress is not None:
            progress(len(groups), len(groups))
        found = [(*problem.read_path(node), node.cost) for node in nodes]
        work[0] += evaluator.solves
        work[1] += evaluator.lookups
        if costed_again:
            found = _costed_again(found, kept, hand, model, params, priced, work)
        fingers, shares, cost = found[0]
        outside = _fallbacks(groups, skipped, warnings, hand, model, params, budget, respect_printed)
        fingers.update(outside)
        others = tuple((_fingers_in_order(touches, {**other, **outside}), c) for other, _, c in found[1:])
        return _hand_result(hand, touches, fingers, shares, cost, warnings, others, counts, work, began)


def _costed_again(found, kept, hand, model, params, priced, work) -> list:
    """The search's fingerings ``(fingers by touch index, shares, cost)`` costed with
    ``params`` and sorted by that cost, continuing the Powell runs of the search's poses
    (at ``priced``); the pose solves are added to ``work``.  One that
    ``params`` finds unplayable (a pose only the looser tolerance reached) is dropped;
    should that be all of them, the search's own costs stand."""
    costed = []
    for fingers, _, _ in found:
        evaluation = evaluate_fingering(kept, [fingers[t.index] for t in kept], hand, model, params, looser=priced)
        work[0] += evaluation.solves
        work[1] += evaluation.lookups
        if evaluation.feasible:
            costed.append((fingers, dict(zip((t.index for t in kept), evaluation.shares)), evaluation.cost))
    return sorted(costed, key=lambda candidate: candidate[2]) or found


def _fallbacks(groups, skipped, warnings, hand, model, params, budget, respect_printed) -> dict:
    """Fingers by touch index for the ``skipped`` groups (index: why), each named in a warning
    added to ``warnings``, in the order of the music."""
    fingers = {}
    for k in sorted(skipped):
        chosen = fallback_fingers(groups[k], hand, model, params, budget, respect_printed)
        if chosen is None:
            warnings.append(_left_out_warning(groups[k], "left unfingered", skipped[k]))
            continue
        fingers.update((t.index, f) for t, f in zip(groups[k], chosen[0]))
        warnings.append(_left_out_warning(groups[k], chosen[1], skipped[k]))
    return fingers


def _held_over(kept, group) -> list:
    """Touches of earlier groups still sounding well after ``group`` is struck."""
    onset = group[0].start
    members = {t.index for t in group}
    return [t for t in kept if t.index not in members and t.start < onset and t.end > onset + HELD_OVER_S]


def _released(held, group) -> str:
    names = "-".join(pitch_name(t.pitch) for t in held)
    where = f"measure {held[0].measure}" if held[0].measure is not None else f"{held[0].start:.3f} s"
    return (f"{where}: {names} let go at {group[0].start:.3f} s: the hand cannot hold "
            f"{'it' if len(held) == 1 else 'them'} and play on (the pedal must)")


def _fingers_in_order(touches, fingers: dict) -> tuple:
    return tuple(fingers.get(t.index) for t in touches)


def _hand_result(hand, touches, fingers, shares, cost, warnings, others, counts, work, began):
    stats = SearchStats(
        expanded=counts.expanded, generated=counts.generated, merged=counts.merged, pruned=counts.pruned,
        skipped=counts.skipped,
        pose_solves=work[0], pose_lookups=work[1],
        seconds=time.perf_counter() - began,
    )
    return HandFingering(
        hand=hand,
        touches=touches,
        fingers=_fingers_in_order(touches, fingers),
        costs=tuple(shares.get(t.index, 0.0) for t in touches),
        cost=float(cost),
        warnings=tuple(warnings),
        alternatives=others,
        stats=stats,
    )


def _original_group(groups, group) -> int:
    first = group[0].index
    return next(k for k, g in enumerate(groups) if any(t.index == first for t in g))


def _left_out_warning(group, what: str, why: str) -> str:
    """The warning for a group left out of the search: where, which notes, ``what`` became of
    them and ``why``."""
    names = "-".join(pitch_name(t.pitch) for t in group)
    measure = group[0].measure
    where = f"measure {measure}" if measure is not None else f"{group[0].start:.3f} s"
    return f"{where}: {names} {what}: {why}"
