"""Learn the cost weights from fingered scores: ``pianofinger fit`` (docs/learning.md).

The method: evaluate the human fingering of many windows of every training
score, and each window's local alternatives, with the model's poses
(:mod:`~pianofinger.learning.contrasts`); then find the cost weights that make
the human choices most probable, each window's loss counted robustly so that
the few the model cannot explain do not set them
(:mod:`~pianofinger.learning.objective`).  The
poses are found with the pose weights, which the fit leaves alone, so the
features do not move with the learned weights and one pass is exact.
Optionally (``search_pieces``) some training scores are then fingered by the
search with those weights, every run of notes where it disagrees with the
human becomes one more contrast (the human run against the searched one), and
the weights are fitted again: the search's own mistakes, which local
alternatives cannot show; ``search_rounds`` repeats this with the latest
weights, keeping every round's runs.  The chord, skip and range prices are
counted on the training scores and put beside the fitted weights
(:mod:`~pianofinger.learning.counted`).  A held-out part of the scores (whole
pieces) measures the fit.  The PIG test pieces 001-030 are never read.
"""

from __future__ import annotations

import dataclasses
import logging
import re
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pianofinger.errors import PianofingerError, ScoreError, located
from pianofinger.evaluator.params import HAND_SET_PARAMS, ModelParams
from pianofinger.evaluator.succession import SUCCESSION_CLASSES
from pianofinger.learning.counted import chord_prices, class_counts, range_prices, skip_prices
from pianofinger.learning.contrasts import (
    FEATURE_NAMES,
    LEARNED_TERMS,
    POSITIVE_FEATURES,
    Contrast,
    hand_contrasts,
    run_contrasts,
)
from pianofinger.learning.objective import ROBUST_SCALE, Stacked, fit_theta, human_cheapest, window_losses
from pianofinger.score import FORMAT_BY_SUFFIX
from pianofinger.touches import Hand

#: PIG annotator files, ``NNN-A_fingering.txt``.
PIG_NAME = re.compile(r"^(\d{3})-(\d+)_fingering\.txt$")
#: The PIG test set, never used for fitting.
TEST_PIECES = range(1, 31)
#: Smallest starting weight of a positive feature (the fit moves those by factors, so none may be 0).
_FLOOR = 0.05
#: Prior width (nats) of each succession price; chosen on the held-out training pieces
#: (docs/learning.md).
SUCCESSION_SPREAD = 0.1

log = logging.getLogger("pianofinger")


@dataclass(frozen=True)
class FitResult:
    """The learned parameters and how the fit went.

    ``before`` and ``after`` hold the mean and the median choice loss (plain, not the
    robust loss the fit minimises) and the share of windows in which the human
    fingering is the cheapest, on the training and the held-out
    windows, with the starting and the learned weights; ``weights`` the learned
    values by feature name; ``search_contrasts`` how many of the training
    contrasts are runs where the search disagreed with the human.
    """

    params: ModelParams
    train_files: list[Path]
    validation_files: list[Path]
    train_contrasts: int
    validation_contrasts: int
    before: dict
    after: dict
    weights: dict
    seconds: float = 0.0
    search_contrasts: int = 0


def training_files(paths) -> tuple[list[Path], int]:
    """Fingered score files under ``paths`` (files or folders, searched at any depth), and how
    many PIG test-set files (pieces 001-030) were left out.

    Raises
    ------
    ScoreError
        If a path does not exist or no usable file is found.
    """
    found, skipped = [], 0
    for path in map(Path, paths):
        if not path.exists():
            raise ScoreError(located(path, "no such file or folder"))
        candidates = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
        for candidate in candidates:
            if candidate.suffix.lower() not in FORMAT_BY_SUFFIX or ".fingered." in candidate.name:
                continue
            match = PIG_NAME.match(candidate.name)
            if match and int(match.group(1)) in TEST_PIECES:
                skipped += 1
                continue
            found.append(candidate)
    if not found:
        raise ScoreError(located(Path(paths[0]), "holds no fingered scores to learn from (PIG pieces 031-150, "
                                                 "MusicXML with fingerings)"))
    return sorted(set(found)), skipped


def split_validation(files: list[Path], share: float) -> tuple[list[Path], list[Path]]:
    """(train, validation): every n-th piece held out, n = round(1 / share); the annotator
    files of one PIG piece stay together."""
    if share <= 0:
        return list(files), []
    pieces = sorted({_piece_key(f) for f in files})
    every = max(2, round(1 / share))
    held = {p for i, p in enumerate(pieces) if i % every == every - 1}
    return [f for f in files if _piece_key(f) not in held], [f for f in files if _piece_key(f) in held]


def theta_of(params: ModelParams) -> np.ndarray:
    """The learned parameters as one vector in FEATURE_NAMES order: the cost weights of
    LEARNED_TERMS, each finger's weak-finger penalty times that term's cost weight, then
    each succession class's price times that term's cost weight."""
    weak, succession = params.cost_weight("weak_finger"), params.cost_weight("succession")
    return np.array([params.cost_weight(n) for n in LEARNED_TERMS] + [weak * p for p in params.weak_finger_penalty]
                    + [succession * params.succession_prices.get(name, 0.0) for name in SUCCESSION_CLASSES])


def params_with(params: ModelParams, theta: np.ndarray, touch_cost_ratio: float = 1.0) -> ModelParams:
    """``params`` with the cost weights of ``theta`` (its succession prices must not be
    negative); the search's average cost per touch is scaled by ``touch_cost_ratio`` so its
    heuristic keeps step with the new costs."""
    cost_weights = dict(params.cost_weights)
    cost_weights.update({name: float(v) for name, v in zip(LEARNED_TERMS, theta)})
    cost_weights["weak_finger"] = cost_weights["succession"] = 1.0
    fingers = len(LEARNED_TERMS)
    penalties = tuple(float(v) for v in theta[fingers:fingers + 5])
    prices = {name: float(v) for name, v in zip(SUCCESSION_CLASSES, theta[len(POSITIVE_FEATURES):]) if v != 0.0}
    if any(v < 0 for v in prices.values()):
        raise ValueError("succession prices must not be negative")
    return dataclasses.replace(params, cost_weights=cost_weights, weak_finger_penalty=penalties,
                               succession_prices=prices,
                               average_touch_cost=params.average_touch_cost * touch_cost_ratio)


def file_contrasts(path: Path, hand_size, params: ModelParams, windows: int) -> list[Contrast]:
    """Contrasts of both hands of one fingered score (files without fingers give none)."""
    from pianofinger import load_piece
    from pianofinger.hand import hand_model

    piece = load_piece(path)
    model = hand_model(hand_size)
    found = []
    for hand in Hand:
        touches = piece.touches(hand)
        if any(t.finger is not None for t in touches):
            found += hand_contrasts(touches, hand, model, params, count=windows, name=f"{path.name} {hand.value}")
    return found


def searched_contrasts(path: Path, hand_size, search_params: ModelParams, params: ModelParams) -> list[Contrast]:
    """Finger one score with the search (its written fingers ignored) under ``search_params``
    and contrast every run where the search and the human disagree (features under ``params``)."""
    from pianofinger import load_piece
    from pianofinger.hand import hand_model
    from pianofinger.search import find_fingering

    piece = load_piece(path)
    model = hand_model(hand_size)
    found = find_fingering(piece, model=model, params=search_params, respect_printed=False, exact_costs=False)
    contrasts = []
    for hand in Hand:
        touches = piece.touches(hand)
        if any(t.finger is not None for t in touches):
            contrasts += run_contrasts(touches, hand, model, params, found.hand(hand).fingers,
                                       name=f"{path.name} {hand.value}")
    return contrasts


def collect(function, files, *args, jobs=None, progress=None) -> dict[Path, list[Contrast]]:
    """``function(file, *args)`` (a list of contrasts) for every file, in worker processes;
    ``progress(done, total)`` after each.  A file that fails with a user error (unreadable,
    unplayable) is skipped with a warning and gives no contrasts."""
    found: dict[Path, list[Contrast]] = {}
    with ProcessPoolExecutor(max_workers=jobs, initializer=_quiet_worker) as pool:
        futures = {pool.submit(function, f, *args): f for f in files}
        for done, future in enumerate(as_completed(futures), start=1):
            try:
                found[futures[future]] = future.result()
            except PianofingerError as err:
                log.warning("skipped: %s", err)
                found[futures[future]] = []
            if progress is not None:
                progress(done, len(files))
    return found


def fit_params(paths, *, hand_size="M", params: ModelParams | None = None, windows: int = 20,
               search_pieces: int = 0, search_rounds: int = 1, validation: float = 0.2, spread: float = 1.0,
               robust: float | None = ROBUST_SCALE, successions: bool = True,
               succession_spread: float = SUCCESSION_SPREAD, counted: bool = True, jobs: int | None = None,
               progress=None) -> FitResult:
    """Learn cost weights from the fingered scores under ``paths`` (see the module docstring).

    Parameters
    ----------
    paths : sequence of path
        Files or folders; PIG pieces 001-030 are left out.
    params : ModelParams, optional
        Starting parameters, the centre of the prior, and the pose weights; default
        the hand-set ones (so the default fit on PIG 031-150 remakes the shipped file).
    windows : int
        Windows per hand of each file.
    search_pieces : int
        After the first fit, finger this many training scores (spread evenly) with
        the search and the first fit's weights, add a contrast for every run where
        the search and the human disagree, and fit again.
    search_rounds : int
        How many times to do that, each time with the latest weights, keeping the
        runs of every round (a cutting-plane scheme: the weights must make the
        human fingering beat every searched run found so far).
    validation : float
        Share of pieces held out.
    spread : float
        Prior width in log units (see :func:`~pianofinger.learning.objective.fit_theta`).
    robust : float or None
        Scale (nats) of the robust loss; None fits the plain mean loss
        (:mod:`pianofinger.learning.objective`).
    successions : bool
        Learn the prices of the finger successions; if false they keep their
        starting values (0 for the hand-set parameters: Kim's cost alone).
    succession_spread : float
        Prior width (nats) of each succession price around its start.
    counted : bool
        Count the chord, skip and range prices on the training scores
        (:mod:`~pianofinger.learning.counted`) and put them beside the fitted weights (which
        are fitted with the starting counted prices, none for the hand-set start); if
        false they keep their starting values.
    progress : callable, optional
        ``progress(stage, done, total)`` as the scores are worked through; stage is
        ``"windows"`` or ``"search"``.

    Raises
    ------
    ScoreError
        If no file gives a usable window.
    """
    began = time.perf_counter()
    start = params or HAND_SET_PARAMS
    files, _ = training_files(paths)
    train, held = split_validation(files, validation)
    positive = len(POSITIVE_FEATURES)  # theta holds these weights, then the succession prices
    theta0 = theta_of(start)
    theta0[:positive] = np.maximum(theta0[:positive], _FLOOR)
    start = params_with(start, theta0)

    def fit(stacked):
        if not successions:
            fixed = stacked.without_last(len(SUCCESSION_CLASSES), theta0)
            theta, _ = fit_theta(fixed, theta0[:positive], spread, robust)
            return np.concatenate([theta, theta0[positive:]])
        theta, _ = fit_theta(stacked, theta0, spread, robust, linear=len(SUCCESSION_CLASSES),
                             linear_spread=succession_spread)
        # every single-note succession pays one price, so a common shift changes no choice
        theta[positive:] -= theta[positive:].min()
        return theta

    def report(stage):
        return None if progress is None else (lambda done, total: progress(stage, done, total))

    found = collect(file_contrasts, train + held, hand_size, start, windows, jobs=jobs, progress=report("windows"))
    local = [c for f in train for c in found[f]]
    train_set = _stacked(local)
    held_set = _stacked([c for f in held for c in found[f]])
    if train_set is None:
        raise ScoreError(located(Path(paths[0]), "gave no usable windows (are the fingers written?)"))
    theta = fit(train_set)
    runs: list[Contrast] = []
    searched_pieces = _spread_pieces(train, search_pieces) if search_pieces > 0 else []
    for _ in range(search_rounds if searched_pieces else 0):
        current = _learned(start, theta, theta0, train_set)
        searched = collect(searched_contrasts, searched_pieces, hand_size, current, start, jobs=jobs,
                           progress=report("search"))
        runs += [c for found_runs in searched.values() for c in found_runs]
        if runs:
            train_set = Stacked.of(local + runs)
            theta = fit(train_set)
    learned = _learned(start, theta, theta0, train_set)
    if counted:
        counts = class_counts(train)
        learned = dataclasses.replace(learned, chord_prices=chord_prices(counts.chords),
                                      skip_prices=skip_prices(counts.skips), range_prices=range_prices(counts.ranges))
    return FitResult(
        learned, train, held, len(train_set.human),
        0 if held_set is None else len(held_set.human),
        _measure(train_set, held_set, theta0), _measure(train_set, held_set, theta),
        dict(zip(FEATURE_NAMES, map(float, theta))), time.perf_counter() - began, len(runs),
    )


def _spread_pieces(files: list[Path], count: int) -> list[Path]:
    """The first file of ``count`` pieces spread evenly over ``files``."""
    firsts, seen = [], set()
    for f in files:
        if _piece_key(f) not in seen:
            seen.add(_piece_key(f))
            firsts.append(f)
    if count >= len(firsts):
        return firsts
    return [firsts[i] for i in np.linspace(0, len(firsts) - 1, count).round().astype(int)]


def _quiet_worker() -> None:
    """Reading warnings (such as zero-length PIG notes) would repeat every round; keep errors only."""
    logging.getLogger("pianofinger").setLevel(logging.ERROR)


def _stacked(contrasts: list[Contrast]) -> Stacked | None:
    return Stacked.of(contrasts) if contrasts else None


def _measure(train: Stacked, held: Stacked | None, theta) -> dict:
    """Mean and median window loss (plain, in nats) and the share of windows in which the
    human fingering is the cheapest, on the training and the held-out windows."""
    out = {}
    for part, stacked in (("train", train), ("validation", held)):
        if stacked is not None:
            losses = window_losses(stacked, theta)
            out.update({f"{part}_loss": float(losses.mean()), f"{part}_median": float(np.median(losses)),
                        f"{part}_cheapest": human_cheapest(stacked, theta)})
    return out


def _learned(start: ModelParams, theta, theta0, stacked: Stacked) -> ModelParams:
    """``start`` with weights ``theta``, the heuristic's cost per touch scaled by the human
    fingerings' mean cost under ``theta`` against ``theta0``."""
    return params_with(start, theta, _mean_cost(stacked, theta) / _mean_cost(stacked, theta0))


def _mean_cost(stacked: Stacked, theta) -> float:
    return float((stacked.human @ theta + stacked.fixed_human).mean())


def _piece_key(path: Path) -> str:
    match = PIG_NAME.match(path.name)
    return match.group(1) if match else str(path)
