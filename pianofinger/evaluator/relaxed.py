"""The relaxed posture of a hand: every fingertip of a level hand on one plane.

:attr:`pianofinger.hand.HandModel.neutral` asks for it once per hand; the
pose solver reads it for every solve, so it must come out the same, to the
last bit, on every machine (docs/conventions.md).
"""

from __future__ import annotations

import numpy as np

from pianofinger.arithmetic import weighted_sum
from pianofinger.evaluator.ik import IK_TOLERANCE
from pianofinger.evaluator.kinematics import digit_chain
from pianofinger.hand import HandModel


def postures_on_plane(model: HandModel, curl, plane_digit: int) -> np.ndarray:
    """Postures (5, 3) in rad of a level hand with every fingertip at the height of digit
    ``plane_digit``'s tip in the postures ``curl`` (5, 3) rad: each digit's posture is the
    one within its joint limits nearest ``curl`` (least squares in radians) whose tip lies
    at that height (:func:`_nearest_on_plane`).

    Raises
    ------
    ValueError
        If a digit cannot reach the plane within its joint limits.
    """
    curl = np.asarray(curl, dtype=float)
    height = digit_chain(model, plane_digit, curl[plane_digit])[-1, 2]
    postures = curl.copy()
    for digit in range(5):
        q = _nearest_on_plane(model, digit, curl[digit], height)
        if abs(digit_chain(model, digit, q)[-1, 2] - height) > IK_TOLERANCE:
            raise ValueError(f"Digit {digit + 1} cannot reach the plane {height:.4f} m of digit {plane_digit + 1}")
        postures[digit] = q
    return postures


#: Iterations of :func:`_nearest_on_plane` and its finite-difference step (rad).
_PLANE_ITERATIONS = 200
_PLANE_STEP = 1e-7


def _nearest_on_plane(model: HandModel, digit: int, curl: np.ndarray, height: float) -> np.ndarray:
    """The posture (3,) within the joint limits nearest ``curl`` whose tip is at ``height`` (m),
    or the nearest to that height it reaches.

    Each iteration steps onto the plane along the gradient of the tip's height
    (Gauss-Newton), then toward ``curl`` along the plane; joints at a limit that
    a step would cross are held there.  It starts at ``curl`` and does the same
    arithmetic on every machine (no library solver, whose rounding depends on
    the CPU), so every machine gets the same relaxed hand to the last bit.
    """
    low, high = model.limits[digit, :, 0], model.limits[digit, :, 1]

    def tip_height(q):
        return float(digit_chain(model, digit, q)[-1, 2])

    def gradient(q):
        g = np.empty(3)
        for k in range(3):
            e = np.zeros(3)
            e[k] = _PLANE_STEP
            g[k] = (tip_height(q + e) - tip_height(q - e)) / (2.0 * _PLANE_STEP)
        return g

    def held(q, direction):
        return ((q <= low) & (direction < 0.0)) | ((q >= high) & (direction > 0.0))

    q = np.clip(curl, low, high)
    for _ in range(_PLANE_ITERATIONS):
        g = gradient(q)
        above = tip_height(q) - height
        g_free = np.where(held(q, -above * g), 0.0, g)
        if weighted_sum(g_free, g_free) == 0.0:
            break
        q = np.clip(q - above / weighted_sum(g_free, g_free) * g_free, low, high)
        g = gradient(q)
        toward = curl - q
        free = ~held(q, toward)
        g_free = np.where(free, g, 0.0)
        toward = np.where(free, toward, 0.0)
        if weighted_sum(g_free, g_free) > 0.0:
            toward = toward - weighted_sum(toward, g_free) / weighted_sum(g_free, g_free) * g_free
        moved = np.clip(q + toward, low, high)
        if np.array_equal(moved, q):
            break
        q = moved
    return q
