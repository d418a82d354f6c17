"""The PIG evaluation metrics: an estimated fingering scored against several human ones.

Nakamura, Saito & Yoshii, "Statistical learning and estimation of piano fingering",
Information Sciences 517 (2020), Sec. 6.2.  All files of one piece hold the same notes in
the same order; they differ in the finger column (and sometimes in the channel, the hand
an annotator chose).  Fingers are signed (left hand negative).

- ``gen`` (M_gen): the share of notes whose finger column equals the annotator's, as a
  string (so a substitution ``3_1`` matches only ``3_1``), averaged over the annotators of
  the piece.
- ``high`` (M_high), ``soft`` (M_soft), ``rec`` (M_rec): per hand, a Viterbi path chooses
  which annotator explains each note.  Only the first finger of a substitution counts
  (``3_1`` is 3).  A note whose finger differs from the chosen annotator's costs 1;
  changing annotator from i to j between notes n-1 and n of the hand costs ``soft`` if
  annotators i and j gave note n-1 the same finger, else ``hard``.  :data:`SWITCH_COSTS`
  gives (soft, hard) for each metric.  Rate = (N - cost) / N.

These definitions reproduce the published rates of the authors' HMM estimates to the
last digit (docs/accuracy.md).  Comparing only first fingers in M_gen as well would give
Result_FHMM3 64.62 instead of the published 64.48.

Decisions where the paper leaves room:

- The hand of a note is the sign of the *estimated* finger; an estimated finger that
  names none (``0``, the writer's mark for an unfingered note) falls back to the estimate
  file's channel, and matches nobody.
- The Viterbi runs once per hand over that hand's notes in file order; the piece's cost is
  the sum of both hands' costs and its rate is (N - cost) / N with N the notes of both
  hands.  The per-hand rates divide each hand's cost by that hand's notes.
- The path starts with any annotator at no cost.  Ties between equally cheap paths do not
  change the cost, so they do not change any rate; the path reported breaks them towards
  keeping the annotator of the previous note, then towards the annotator listed first.
- Over several pieces the rate is the plain mean of the per-piece rates (as the paper
  reports it), not a rate over the pooled notes; a hand's mean is over the pieces that
  have notes in that hand.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pianofinger.errors import ScoreError, located
from pianofinger.score.pig import pitch_from_spelling

#: (soft, hard) switching costs of the Viterbi metrics.
SWITCH_COSTS = {"high": (1e4, 1e4), "soft": (0.0, 0.0), "rec": (1.0, 1e4)}
#: The metrics in the order they are reported.
METRICS = ("gen", "high", "soft", "rec")
#: Hand names, as :class:`pianofinger.touches.Hand` values spell them.
HANDS = ("right", "left")

_SIGNED_FINGER = re.compile(r"(-?[1-5])(?:_|$)")


def signed_finger(text: str) -> int:
    """Return the first finger of a PIG finger column, signed: ``"-3_1"`` -> -3, ``"4_"`` -> 4.

    A column that names no finger (``"0"``, ``"x"``) gives 0, which matches no annotator.
    """
    match = _SIGNED_FINGER.match(text.strip())
    return int(match.group(1)) if match else 0


@dataclass(frozen=True)
class PigFingers:
    """The notes of one PIG file as the metrics see them.

    Attributes
    ----------
    path : Path
    pitches : tuple of int
        MIDI key of every note, in file order (used to check that files align).
    channels : tuple of int
        0 right hand, 1 left, as written in the file.
    fingers : tuple of int
        Signed first finger of every note; 0 where the file names none.
    columns : tuple of str
        The finger column of every note as written (``"-3_1"``); ``"0"`` if it is missing.
    """

    path: Path
    pitches: tuple[int, ...]
    channels: tuple[int, ...]
    fingers: tuple[int, ...]
    columns: tuple[str, ...]


def read_fingers(path) -> PigFingers:
    """Read the notes and raw finger column of a PIG file.

    Raises
    ------
    ScoreError
        If the file is unreadable, a line has other than 7 or 8 columns or a bad pitch or
        channel, or the file holds no notes.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()
    except (OSError, UnicodeDecodeError) as err:
        raise ScoreError(located(path, f"not a readable PIG file ({err})")) from None
    pitches, channels, columns = [], [], []
    for number, line in enumerate(lines, start=1):
        if not line.strip() or line.startswith("//"):
            continue
        fields = line.split()
        if len(fields) not in (7, 8):
            raise ScoreError(located(path, f"line {number}: expected 7 or 8 columns, got {len(fields)}"))
        if fields[6] not in ("0", "1"):
            raise ScoreError(located(path, f"line {number}: expected channel 0 or 1, got {fields[6]!r}"))
        pitches.append(pitch_from_spelling(fields[3], path, number))
        channels.append(int(fields[6]))
        columns.append(fields[7] if len(fields) == 8 else "0")
    if not pitches:
        raise ScoreError(located(path, "the file holds no notes"))
    fingers = tuple(signed_finger(column) for column in columns)
    return PigFingers(path, tuple(pitches), tuple(channels), fingers, tuple(columns))


@dataclass(frozen=True)
class PieceScore:
    """The rates of one estimate against the annotators of its piece.

    Attributes
    ----------
    name : str
        The piece, e.g. ``"001"``.
    notes : int
        N, the notes of both hands.
    annotators : int
    rates : dict
        ``{"gen", "high", "soft", "rec"}`` -> rate in [0, 1] over the whole piece.
    hand_notes : dict
        ``{"right", "left"}`` -> notes of that hand (by the sign of the estimated finger).
    hand_rates : dict
        ``{"right", "left"}`` -> the four rates over that hand's notes, or None for a hand
        without notes.
    """

    name: str
    notes: int
    annotators: int
    rates: dict[str, float]
    hand_notes: dict[str, int]
    hand_rates: dict[str, dict[str, float] | None]


def viterbi_cost(estimate: Sequence[int], truths: Sequence[Sequence[int]], soft: float,
                 hard: float) -> tuple[float, list[int]]:
    """Cheapest explanation of ``estimate`` by annotators that may change from note to note.

    Parameters
    ----------
    estimate : sequence of int
        The estimated finger of each note of one hand.
    truths : sequence of sequences of int
        Each annotator's finger for the same notes.
    soft, hard : float
        Cost of changing annotator between notes n-1 and n when the two annotators agreed on
        note n-1 (soft) or did not (hard).

    Returns
    -------
    cost : float
        Mismatches plus switching costs along the cheapest path (0 for no notes).
    path : list of int
        The annotator (index into ``truths``) chosen for every note.
    """
    est = np.asarray(estimate, dtype=np.int64)
    gt = np.asarray(truths, dtype=np.int64).reshape(len(truths), -1)
    if gt.shape[0] == 0 or gt.shape[1] != est.size:
        raise ValueError(f"Expected annotators with {est.size} notes each, got shape {gt.shape}")
    if est.size == 0:
        return 0.0, []
    count = gt.shape[0]
    miss = ((gt != est) | (est == 0)).astype(float)  # (annotators, notes); 0 names no finger
    order = np.arange(count)
    total = miss[:, 0].copy()
    back = np.zeros((est.size, count), dtype=np.int64)
    for n in range(1, est.size):
        agree = gt[:, n - 1][:, None] == gt[:, n - 1][None, :]
        switch = np.where(agree, soft, hard)
        switch[order, order] = 0.0
        through = total[:, None] + switch  # from annotator i (row) to j (column)
        best = through.min(axis=0)
        # ties: stay with j if it is among the cheapest, else the first cheapest annotator
        stay = through[order, order] == best
        back[n] = np.where(stay, order, np.argmin(through, axis=0))
        total = best + miss[:, n]
    last = int(np.argmin(total))
    path = [last]
    for n in range(est.size - 1, 0, -1):
        path.append(int(back[n, path[-1]]))
    return float(total[last]), path[::-1]


def score_piece(estimate: PigFingers, annotators: Sequence[PigFingers], name: str = "") -> PieceScore:
    """Score an estimate against the annotators of the same piece.

    Raises
    ------
    ScoreError
        If there are no annotators, or a file does not hold the estimate's notes in the
        same order (the message names the file and the first note that differs).
    """
    if not annotators:
        raise ScoreError(located(estimate.path, "no annotator files to score against"))
    for other in annotators:
        _check_aligned(estimate, other)
    est = np.array(estimate.fingers)
    gt = np.array([a.fingers for a in annotators])
    # M_gen compares whole columns; a column that names no finger matches nothing
    gen_miss = (np.array([a.columns for a in annotators]) != np.array(estimate.columns)) | (est == 0)
    right = np.where(est != 0, est > 0, np.array(estimate.channels) == 0)
    hands = {"right": np.flatnonzero(right), "left": np.flatnonzero(~right)}
    costs = {hand: {} for hand in HANDS}
    for hand, notes in hands.items():
        costs[hand]["gen"] = float(gen_miss[:, notes].sum(axis=1).mean()) if notes.size else 0.0
        for metric, (soft, hard) in SWITCH_COSTS.items():
            costs[hand][metric] = viterbi_cost(est[notes], gt[:, notes], soft, hard)[0]
    total = est.size
    rates = {m: (total - costs["right"][m] - costs["left"][m]) / total for m in METRICS}
    hand_rates = {
        hand: {m: (notes.size - costs[hand][m]) / notes.size for m in METRICS} if notes.size else None
        for hand, notes in hands.items()
    }
    return PieceScore(name, total, len(annotators), rates, {h: int(n.size) for h, n in hands.items()}, hand_rates)


def score_files(estimate, annotators, name: str = "") -> PieceScore:
    """:func:`score_piece` on files: an estimate file and the annotator files of its piece."""
    return score_piece(read_fingers(estimate), [read_fingers(path) for path in annotators], name)


def confusion(estimate: PigFingers, annotators: Sequence[PigFingers]) -> dict[str, np.ndarray]:
    """Finger confusion counts per hand: ``{"right", "left"} -> (6, 6)`` array whose entry
    [e, a] counts (note, annotator) pairs where the annotator wrote finger a (1-5, first
    finger of a substitution) and the estimate finger e, with e = 0 when the estimate names
    no finger or one of the other hand.  The hand is the annotator's.
    """
    for other in annotators:
        _check_aligned(estimate, other)
    est = np.array(estimate.fingers)
    counts = {hand: np.zeros((6, 6), dtype=int) for hand in HANDS}
    for other in annotators:
        truth = np.array(other.fingers)
        for hand, sign in (("right", 1), ("left", -1)):
            mine = np.flatnonzero(truth * sign > 0)
            guessed = np.where(est[mine] * sign > 0, np.abs(est[mine]), 0)
            np.add.at(counts[hand], (guessed, np.abs(truth[mine])), 1)
    return counts


def mean_rates(scores: Sequence[PieceScore]) -> dict:
    """The plain means over pieces: ``{"rates": {...}, "hand_rates": {"right": {...}, "left": {...}}}``.

    A hand's mean is over the pieces with notes in that hand (None if there are none);
    the overall mean is over all pieces (None for no pieces).
    """
    def mean(rows):
        rows = [r for r in rows if r is not None]
        return {m: float(np.mean([r[m] for r in rows])) for m in METRICS} if rows else None

    return {
        "rates": mean([s.rates for s in scores]),
        "hand_rates": {hand: mean([s.hand_rates[hand] for s in scores]) for hand in HANDS},
    }


def _check_aligned(estimate: PigFingers, other: PigFingers) -> None:
    if len(other.pitches) != len(estimate.pitches):
        raise ScoreError(located(other.path, f"holds {len(other.pitches)} notes, but {estimate.path} holds "
                                             f"{len(estimate.pitches)}; the files are not of the same piece"))
    if other.pitches != estimate.pitches:
        first = next(i for i, (a, b) in enumerate(zip(estimate.pitches, other.pitches, strict=True)) if a != b)
        raise ScoreError(located(other.path, f"note {first} (in file order) is MIDI {other.pitches[first]}, but "
                                             f"MIDI {estimate.pitches[first]} in {estimate.path}; the files do "
                                             "not hold the same notes in the same order"))
