"""The wrist pose and idle-finger joints that minimise G at one instant (Kim Sec. 4.2).

Given the fingertip targets X_C of the non-idle fingers, the unknowns are the
wrist pose S_W (6) and the joints Theta_R of the idle fingers, where idle
fingers 2-5 share one set of three angles and an idle thumb has its own: at
most 12 unknowns.  For every trial S_W the non-idle fingers are placed by
inverse kinematics, Theta_C = f^-1(X_C, S_W), and G is the weighted sum of the
cost terms; Powell's direction-set method finds the minimum.

Coordinates are those of the right hand; the left hand is posed on the
mirrored keyboard (see :mod:`pianofinger.evaluator.passage`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from pianofinger.arithmetic import matrix_product, weighted_sum
from pianofinger.evaluator.costs import COST_TERMS, default_weights
from pianofinger.evaluator.kinematics import digit_pose, hand_points
from pianofinger.evaluator.objective import MEMO_SIZE, N_VARIABLES, expand, pose_terms
from pianofinger.evaluator.params import ModelParams
from pianofinger.evaluator.powell import powell_continue, powell_start
from pianofinger.hand import HandModel


@dataclass(frozen=True, eq=False)
class PoseSolution:
    """The optimised pose at one instant.

    Attributes
    ----------
    wrist : ndarray, shape (6,)
        x, y, z (m) and azimuth, pitch, roll (rad), right-hand frame.
    postures : ndarray, shape (5, 3)
        Effective DOFs of every digit (rad).
    points : ndarray, shape (5, 4, 3)
        Joint points of every digit (m), last one the fingertip.
    cost : float
        The minimised G (cost per second).
    terms : ndarray
        Raw values of the pose terms, the first N_POSE_TERMS of COST_TERMS.
    residual : float
        Largest IK error of a fingertip that must be on its key (m).
    residuals : ndarray, shape (5,)
        IK error of every non-idle fingertip (m).
    converged : bool
        Whether Powell met its tolerance.
    evaluations : int
        Cost evaluations used.
    variables : ndarray, shape (12,)
        All unknowns at the optimum (to warm-start the next instant).
    runs : dict
        The end state of every Powell run the solve made, by its start (the bytes of
        the free unknowns there): what a solve of the same shape to a tighter
        tolerance continues (:meth:`PoseSolver.solve`).  Empty unless asked for.
    """

    wrist: np.ndarray
    postures: np.ndarray
    points: np.ndarray
    cost: float
    terms: np.ndarray
    residual: float
    residuals: np.ndarray
    converged: bool
    evaluations: int
    variables: np.ndarray
    runs: dict = field(default_factory=dict)


#: Shares of the fitted azimuth (:meth:`PoseSolver.fitted_azimuth`) by which the hand is turned
#: for the extra starts when a flying fingertip stays off its path.
FITTED_TURNS = (1.0, 0.5)
#: Azimuths (rad) of the extra starts tried when a relaxed level hand cannot reach the targets.
RESTART_AZIMUTHS = (-0.35, 0.35, -0.6, 0.6)
#: A fingertip that must be on its key and stays farther off it than this (m) has the extra
#: starts tried, even within ``reach_tolerance``: 0.1 mm costs 100 a second in the reach term
#: and 0.4 mm 1,600 (where Powell stops against the limits of a stretched hand).  Closer
#: misses are common in wide chords and the other starts seldom do better there.
RETRY_RESIDUAL = 1e-4
#: Fastest the wrist moves between animation frames: m/s for x, y, z and rad/s for the
#: angles (0.6 m/s and 6 rad/s: 10 mm and 5.7 deg a frame at 60 fps; a pianist's hand
#: jumps an octave, 16 cm, in about 0.25 s).
WRIST_TOP_SPEED = np.array([0.6, 0.6, 0.6, 6.0, 6.0, 6.0])
#: Longest first step (m or rad) Powell tries along each unknown.
_SCALES = np.array([0.03, 0.03, 0.03, 0.3, 0.3, 0.3, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5])
#: Index of the weak-finger term in the weight vectors.
WEAK_FINGER = COST_TERMS["weak_finger"].index


def _weights(weight_of) -> np.ndarray:
    """Weights in kernel order from a function of the term name."""
    weights = default_weights()
    for name, term in COST_TERMS.items():
        weights[term.index] = weight_of(name)
    return weights


class PoseSolver:
    """Solves poses for one hand model and parameter set; reuses the arrays they share."""

    def __init__(self, model: HandModel, params: ModelParams):
        self.model = model
        self.params = params
        self.weights = _weights(params.weight)
        self.cost_weights = _weights(params.cost_weight)
        # the weak-finger term does not depend on the pose (only on which digits touch), so
        # Powell is not given it: its relative stopping test would make poses depend on it
        self._minimised = self.weights.copy()
        self._minimised[WEAK_FINGER] = 0.0
        self._orient = np.asarray(params.orientation_weights, dtype=float)
        self._weak = np.asarray(params.weak_finger_penalty, dtype=float)
        # reach of a relaxed hand, wrist to each fingertip, for the start guess
        self._relaxed_tips = np.array(
            [digit_pose(np.zeros(6), np.eye(3), model.bases[d], model.base_rotations[d], model.segments[d],
                        model.couplings, d == 0, model.neutral[d])[0][3] for d in range(5)]
        )

    def touch_rate(self, touching: np.ndarray) -> float:
        """The weighted weak-finger term (per second) while the ``touching`` digits (5,) touch:
        the part of the cost rate no pose changes."""
        return float(self.cost_weights[WEAK_FINGER] * self._weak[touching].sum())

    def cost_rate(self, solution: PoseSolution) -> float:
        """The integrand of a fingering's cost at a solved pose: the pose terms with their
        cost weights (per second)."""
        return float(weighted_sum(self.cost_weights, solution.terms))

    def hand_points(self, wrist, postures) -> np.ndarray:
        """Joint points of every digit (5, 4, 3) for a wrist pose and postures (5, 3)."""
        m = self.model
        return hand_points(np.asarray(wrist, dtype=float), m.bases, m.base_rotations, m.segments, m.couplings,
                           np.asarray(postures, dtype=float))

    def start_guess(self, targets: np.ndarray, nonidle: np.ndarray, azimuth: float = 0.0) -> np.ndarray:
        """Full variables of a relaxed, level hand, turned by ``azimuth`` (rad), over the targets
        of the ``nonidle`` digits."""
        z = np.zeros(N_VARIABLES)
        z[3] = azimuth
        c, s = math.cos(azimuth), math.sin(azimuth)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        if nonidle.any():
            offset = (targets[nonidle] - matrix_product(self._relaxed_tips[nonidle], turn.T)).mean(axis=0)
        else:
            offset = np.array([0.0, -0.1, 0.1])
        z[0:3] = offset
        z[6:9] = self.model.neutral[2]
        z[9:12] = self.model.neutral[0]
        return z

    def fitted_azimuth(self, targets: np.ndarray, nonidle: np.ndarray) -> float:
        """Azimuth (rad) that best turns the relaxed hand's fingertips onto the targets of the
        ``nonidle`` digits: the least-squares rotation about the vertical of the tips'
        horizontal positions about their mean onto the targets' (0 for fewer than two digits),
        kept inside the wrist's azimuth range.

        Where the thumb passes under a finger (or a finger over another) the targets are
        turned against the relaxed hand, and from a level hand Powell tends to stop in a
        local minimum with the flying finger far off its path; the hand turned this way
        starts on the far side of that (``bench/pose_starts.py`` measures both starts).
        """
        if np.count_nonzero(nonidle) < 2:
            return 0.0
        relaxed = self._relaxed_tips[nonidle, :2]
        wanted = targets[nonidle, :2]
        a = relaxed - relaxed.mean(axis=0)
        b = wanted - wanted.mean(axis=0)
        angle = np.arctan2((a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum(), (a * b).sum())
        low, high = self.params.wrist_azimuth
        return float(min(max(angle, low), high))

    def bounds(self, targets: np.ndarray, nonidle: np.ndarray, guess: np.ndarray):
        """Box bounds of the full variables around the targets of the ``nonidle`` digits."""
        p = self.params
        lower = np.empty(N_VARIABLES)
        upper = np.empty(N_VARIABLES)
        centre_x = targets[nonidle, 0].mean() if nonidle.any() else guess[0]
        lower[0], upper[0] = centre_x - 0.2, centre_x + 0.2
        lower[1], upper[1] = p.wrist_y
        lower[2], upper[2] = p.wrist_height
        lower[3], upper[3] = p.wrist_azimuth
        lower[4], upper[4] = p.wrist_pitch
        lower[5], upper[5] = p.wrist_roll
        # shared idle joints must suit every finger 2-5: the intersection of their limits
        lower[6:9] = self.model.limits[1:, :, 0].max(axis=0)
        upper[6:9] = self.model.limits[1:, :, 1].min(axis=0)
        lower[9:12], upper[9:12] = self.model.limits[0, :, 0], self.model.limits[0, :, 1]
        return lower, upper

    def _args(self, full, free, nonidle, touching, hard, targets, q_start, anchor=None, anchor_rate=0.0):
        m, p = self.model, self.params
        return (
            full, free, m.bases, m.base_rotations, m.segments, m.couplings, m.limits,
            nonidle, touching, hard, targets, q_start, m.neutral, self._minimised, self._orient, self._weak,
            float(p.tip_clearance), float(p.key_clearance),
            np.zeros(6) if anchor is None else np.asarray(anchor, dtype=float), float(anchor_rate),
            np.zeros(MEMO_SIZE),
        )

    def solve(self, targets, nonidle, touching, hard, start=None, start_postures=None, anchor_rate=0.0,
              resume: dict | None = None, keep_runs: bool = False) -> PoseSolution:
        """Minimise G for fingertip ``targets`` (5, 3) of the ``nonidle`` digits.

        ``touching`` marks digits in a touch state (push, sound-generate, pull),
        ``hard`` those that must be on target (push, sound-generate).

        ``start`` (12,) and ``start_postures`` (5, 3) warm-start the wrist, the
        idle joints and the inverse kinematics; with ``anchor_rate`` (1/s, the
        frame rate) moving the wrist away from ``start`` costs the hand-motion
        term, as between animation frames.  By default the start is a
        relaxed, level hand over the targets (deterministic, so equal
        configurations give equal poses).  If the keys are reached but a
        flying fingertip stays off its path, the solve is repeated from the
        hand turned to fit the targets (:meth:`fitted_azimuth`) and from the
        hand turned half as far (:data:`FITTED_TURNS`), and the cheapest pose
        kept (where the thumb passes under a finger, the full turn often ends
        in a local minimum turned too far).  If the keys are not all reached,
        the solve is repeated from the hand placed by the fingers on them,
        level and turned by each of :data:`RESTART_AZIMUTHS`, and the best
        result kept (the cheapest of those that reach the keys; if none does, the nearest);
        so also when a key is reached only just, off by more than :data:`RETRY_RESIDUAL`.

        ``resume`` is the :attr:`PoseSolution.runs` of a solve of the same targets and
        masks with the same model and parameters but a looser ``pose_ftol``: each of
        its runs that this solve makes again is continued from where it stopped, which
        gives exactly the pose a solve from scratch gives, for fewer evaluations.  The
        solution carries its own runs only with ``keep_runs`` (1-3 kB).
        """
        targets = np.ascontiguousarray(targets, dtype=float)
        nonidle = np.asarray(nonidle, dtype=np.bool_)
        touching = np.asarray(touching, dtype=np.bool_)
        hard = np.asarray(hard, dtype=np.bool_)
        runs = {}
        if start is not None:
            start = np.array(start, dtype=float)
            best = self._solve_from(start, targets, nonidle, touching, hard, start_postures, start[:6],
                                    anchor_rate, resume, runs)
            return replace(best, runs=runs) if keep_runs else best
        tolerance = self.params.reach_tolerance
        guess = self.start_guess(targets, nonidle)
        best = self._solve_from(guess, targets, nonidle, touching, hard, None, resume=resume, runs=runs)
        if best.residual <= tolerance < best.residuals[nonidle].max(initial=0.0):  # a flying tip off its path
            fitted = self.fitted_azimuth(targets, nonidle)
            for share in FITTED_TURNS if fitted != 0.0 else ():  # unturned, they would be the level start
                candidate = self._solve_from(self.start_guess(targets, nonidle, share * fitted), targets, nonidle,
                                             touching, hard, None, resume=resume, runs=runs)
                if candidate.residual <= tolerance and candidate.cost < best.cost:
                    best = candidate
        # if the keys are not reached (or only just), place the hand by the fingers that must be on
        # them (flying fingers may be far away), level and then turned
        anchored = hard if hard.any() else nonidle
        for azimuth in (0.0,) + RESTART_AZIMUTHS:
            if best.residual <= RETRY_RESIDUAL:
                break
            turned = self.start_guess(targets, anchored, azimuth)
            candidate = self._solve_from(turned, targets, nonidle, touching, hard, None, resume=resume, runs=runs)
            if _better(candidate, best, tolerance):
                best = candidate
        return replace(best, runs=runs) if keep_runs else best

    def reduced_problem(self, full, targets, nonidle, touching, hard, start_postures=None, anchor=None,
                        anchor_rate=0.0):
        """What Powell is given: ``(args, x0, lower, upper, scales)`` over the free unknowns
        (an idle thumb's and idle fingers' joints are free only when some are idle)."""
        lower, upper = self.bounds(targets, hard if hard.any() else nonidle, full)  # the keys must be inside
        if anchor is not None and anchor_rate > 0.0:
            # between frames the wrist moves at most its top speed times the frame time
            step = WRIST_TOP_SPEED / anchor_rate
            near_low = np.maximum(lower[:6], np.asarray(anchor) - step)
            near_high = np.minimum(upper[:6], np.asarray(anchor) + step)
            if np.all(near_low <= near_high):
                lower[:6], upper[:6] = near_low, near_high
        full = np.clip(full, lower, upper)
        free_mask = np.ones(N_VARIABLES, dtype=bool)
        if nonidle[0]:
            free_mask[9:12] = False
        if nonidle[1:].all():
            free_mask[6:9] = False
        free = np.flatnonzero(free_mask)
        q_start = np.array(self.model.neutral if start_postures is None else start_postures, dtype=float)
        args = self._args(full, free, nonidle, touching, hard, targets, q_start, anchor, anchor_rate)
        return args, full[free], lower[free], upper[free], _SCALES[free]

    def _solve_from(self, full, targets, nonidle, touching, hard, start_postures, anchor=None, anchor_rate=0.0,
                    resume=None, runs=None):
        """One Powell run from the full unknowns ``full``, continued from its state in ``resume``
        if that holds one; its end state is stored in ``runs``."""
        args, x0, lower, upper, scales = self.reduced_problem(
            full, targets, nonidle, touching, hard, start_postures, anchor, anchor_rate
        )
        key = x0.tobytes()
        state = resume.get(key) if resume else None
        if state is None:
            state = powell_start(args, x0, lower, upper, scales)
        state = powell_continue(args, state, lower, upper, self.params.pose_ftol, self.params.pose_max_iterations)
        if runs is not None:
            runs[key] = state
        x, converged, nfev = state[0], state[2], state[3]
        full, free = args[0], args[1]
        z = expand(x, full, free)
        terms, postures, residuals, points = pose_terms(z, args)
        return PoseSolution(
            wrist=z[:6].copy(),
            postures=postures,
            points=points,
            cost=float(weighted_sum(self.weights, terms)),
            terms=terms,
            residual=float(residuals[hard].max()) if hard.any() else 0.0,
            residuals=residuals,
            converged=bool(converged),
            evaluations=int(nfev),
            variables=z,
        )


def _better(candidate: PoseSolution, best: PoseSolution, tolerance: float) -> bool:
    """Whether ``candidate`` beats ``best``: reaching the keys (within ``tolerance``, m) beats
    missing them; of two that reach them the cheaper wins, of two that miss the nearer."""
    def rank(solution):
        return (0, solution.cost) if solution.residual <= tolerance else (1, solution.residual)
    return rank(candidate) < rank(best)
