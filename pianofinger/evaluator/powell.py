"""Powell's direction-set minimisation within box bounds, compiled with numba.

The method of Numerical Recipes (Press et al. 1988, Sec. 10.5), which Kim uses
for the pose: successive line minimisations along a set of directions, the
set updated with the overall displacement of each sweep.  Each line
minimisation brackets a minimum by stepping out from the current point (whose
cost is known) with a first step twice the last move along that direction, so
late sweeps, which move little, spend few evaluations; then Brent's method
inside the bracket, on the part of the line inside the box.  It minimises
:func:`~pianofinger.evaluator.objective.pose_objective` directly (numba caches
no function that takes another as an argument, and this one is called
thousands of times per solve); scipy's ``minimize(method="Powell")`` on the
same objective is the reference the tests compare it with.
"""

from __future__ import annotations

import os

import numba
import numpy as np

from pianofinger.evaluator.objective import pose_objective

_GOLDEN = 0.3819660112501051
#: Growth of successive bracketing steps (the golden ratio).
_GROWTH = 1.618033988749895
#: Relative tolerance of each line minimisation (of the step along the direction).
LINE_XTOL = 1e-2
#: Absolute tolerance of the step, in units of the direction (whose length is the largest step).
LINE_ATOL = 2e-3
#: First bracketing step along a new direction (in units of the direction) and the smallest one.
FIRST_STEP = 0.3
MIN_STEP = 0.02


@numba.njit(cache=True)
def _next_step(t):
    """First bracketing step along a direction after a line minimum at ``t``."""
    return min(max(2.0 * abs(t), MIN_STEP), FIRST_STEP)


@numba.njit(cache=True)
def _feasible_interval(x, d, lower, upper):
    lo, hi = -1.0, 1.0
    for i in range(x.size):
        if d[i] > 1e-15:
            lo = max(lo, (lower[i] - x[i]) / d[i])
            hi = min(hi, (upper[i] - x[i]) / d[i])
        elif d[i] < -1e-15:
            lo = max(lo, (upper[i] - x[i]) / d[i])
            hi = min(hi, (lower[i] - x[i]) / d[i])
    return min(lo, 0.0), max(hi, 0.0)


@numba.njit(cache=True)
def _along(x, d, t, lower, upper):
    return np.minimum(np.maximum(x + t * d, lower), upper)


@numba.njit(cache=True)
def _bracket(args, x, fx, d, lower, upper, step):
    """A bracket of a minimum along x + t d, t in the box part of [-1, 1], from t = 0 whose
    cost is ``fx``: a first step of ``step`` one way (or the other, if the cost rises), then
    steps growing by the golden ratio while the cost keeps falling.

    Returns (a, b, t, f(t), w, f(w), evaluations): the bracket, its best point and the
    next best.
    """
    lo, hi = _feasible_interval(x, d, lower, upper)
    h = min(step, hi) if hi > 0.0 else -min(step, -lo)
    if h == 0.0:
        return lo, hi, 0.0, fx, 0.0, fx, 0
    fh = pose_objective(_along(x, d, h, lower, upper), args)
    nfev = 1
    if fh >= fx:
        g = -h
        if not lo <= g <= hi:
            return min(0.0, h), max(0.0, h), 0.0, fx, h, fh, nfev
        fg = pose_objective(_along(x, d, g, lower, upper), args)
        nfev += 1
        if fg >= fx:  # the minimum lies between the two steps
            return min(g, h), max(g, h), 0.0, fx, (h if fh <= fg else g), min(fh, fg), nfev
        h, fh = g, fg
    end = hi if h > 0.0 else lo
    previous, f_previous, t, ft = 0.0, fx, h, fh
    while t != end:
        further = t + _GROWTH * (t - previous)
        further = min(further, hi) if h > 0.0 else max(further, lo)
        f_further = pose_objective(_along(x, d, further, lower, upper), args)
        nfev += 1
        if f_further >= ft:
            return min(previous, further), max(previous, further), t, ft, further, f_further, nfev
        previous, f_previous, t, ft = t, ft, further, f_further
    return min(previous, t), max(previous, t), t, ft, previous, f_previous, nfev


@numba.njit(cache=True)
def _line_minimum(args, x, fx, d, lower, upper, xtol, step):
    """Minimise the objective at x + t d for t in the box part of [-1, 1], bracketing from a
    first step of ``step``; returns (t, f(t), evaluations)."""
    a, b, t, ft, w, fw, nfev = _bracket(args, x, fx, d, lower, upper, step)
    if b - a < 1e-12:
        return 0.0, fx, nfev
    v, fv = w, fw
    u = t
    e = 0.0
    step = 0.0
    for _ in range(60):
        mid = 0.5 * (a + b)
        tol1 = xtol * abs(t) + LINE_ATOL
        tol2 = 2.0 * tol1
        if abs(t - mid) <= tol2 - 0.5 * (b - a):
            break
        golden = True
        if abs(e) > tol1:
            r = (t - w) * (ft - fv)
            q = (t - v) * (ft - fw)
            p = (t - v) * q - (t - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            if abs(p) < abs(0.5 * q * e) and q * (a - t) < p < q * (b - t):
                e = step
                step = p / q
                u = t + step
                if u - a < tol2 or b - u < tol2:
                    step = tol1 if mid >= t else -tol1
                golden = False
        if golden:
            e = (b - t) if t < mid else (a - t)
            step = _GOLDEN * e
        u = t + (step if abs(step) >= tol1 else (tol1 if step > 0 else -tol1))
        fu = pose_objective(_along(x, d, u, lower, upper), args)
        nfev += 1
        if fu <= ft:
            if u < t:
                b = t
            else:
                a = t
            v, fv, w, fw, t, ft = w, fw, t, ft, u, fu
        else:
            if u < t:
                a = u
            else:
                b = u
            if fu <= fw or w == t:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v == t or v == w:
                v, fv = u, fu
    if ft < fx:
        return t, ft, nfev
    return 0.0, fx, nfev


@numba.njit(cache=True)
def minimize_powell(args, x0, lower, upper, scales, ftol, max_iterations):
    """Minimise ``pose_objective(x, args)`` from ``x0`` inside ``[lower, upper]``.

    ``scales`` sets the initial directions (one per coordinate, the longest
    step tried along each).  Stops when a sweep lowers the cost by less than
    ``ftol`` relatively.

    Returns
    -------
    x : ndarray
        The minimiser found.
    fx : float
        Its cost.
    converged : bool
        Whether the tolerance was met within ``max_iterations`` sweeps.
    nfev : int
        Cost evaluations used.
    """
    state = powell_start(args, x0, lower, upper, scales)
    state = powell_continue(args, state, lower, upper, ftol, max_iterations)
    return state[0], state[1], state[2], state[3]


@numba.njit(cache=True)
def powell_start(args, x0, lower, upper, scales):
    """The state of a Powell run from ``x0`` before its first sweep (see :func:`powell_continue`)."""
    n = x0.size
    x = np.minimum(np.maximum(x0.copy(), lower), upper)
    fx = pose_objective(x, args)
    directions = np.zeros((n, n))
    for i in range(n):
        directions[i, i] = scales[i]
    steps = np.full(n + 1, FIRST_STEP)  # first bracketing step along each direction
    return x, fx, False, 1, directions, steps, x.copy(), fx, 0.0, 0, 0, False


@numba.njit(cache=True)
def powell_continue(args, state, lower, upper, ftol, max_iterations):
    """Run Powell's method on from ``state`` until a sweep lowers the cost by less than ``ftol``
    relatively, or ``max_iterations`` sweeps in all.

    A state is ``(x, fx, converged, nfev, directions, steps, x_start, f_start,
    biggest_drop, biggest, sweeps, swept)``: the point and its cost, whether
    the run stopped on the tolerance, the evaluations so far, the direction set
    and each direction's next first bracketing step, the point and cost before
    the last sweep with its largest fall and the direction that gave it, the
    sweeps done, and whether the last sweep still awaits its stop test.  A run
    that stopped on a looser ``ftol`` continued to a tighter one makes exactly
    the moves, and ends with exactly the result, of a run to the tighter one
    from the start: the tolerance only moves the stop test.
    """
    x, fx, _, nfev, directions, steps, x_start, f_start, biggest_drop, biggest, sweeps, swept = state
    directions = directions.copy()
    steps = steps.copy()
    n = x.size
    converged = False
    while True:
        if swept:
            if 2.0 * (f_start - fx) <= ftol * (abs(f_start) + abs(fx)) + 1e-12:
                converged = True
                break
            swept = False
            moved = x - x_start
            extrapolated = np.minimum(np.maximum(x + moved, lower), upper)
            f_extra = pose_objective(extrapolated, args)
            nfev += 1
            if f_extra < f_start:
                test = 2.0 * (f_start - 2.0 * fx + f_extra) * (f_start - fx - biggest_drop) ** 2
                test -= biggest_drop * (f_start - f_extra) ** 2
                if test < 0.0:
                    t, f_new, k = _line_minimum(args, x, fx, moved, lower, upper, LINE_XTOL, FIRST_STEP)
                    nfev += k
                    x = _along(x, moved, t, lower, upper)
                    fx = f_new
                    directions[biggest] = directions[n - 1]
                    steps[biggest] = steps[n - 1]
                    directions[n - 1] = moved
                    steps[n - 1] = _next_step(t)
        if sweeps >= max_iterations:
            break
        f_start = fx
        x_start = x.copy()
        biggest_drop = 0.0
        biggest = 0
        for i in range(n):
            t, f_new, k = _line_minimum(args, x, fx, directions[i], lower, upper, LINE_XTOL, steps[i])
            nfev += k
            steps[i] = _next_step(t)
            x = _along(x, directions[i], t, lower, upper)
            if fx - f_new > biggest_drop:
                biggest_drop = fx - f_new
                biggest = i
            fx = f_new
        sweeps += 1
        swept = True
    return x, fx, converged, nfev, directions, steps, x_start, f_start, biggest_drop, biggest, sweeps, swept


def compiled_on_disk() -> bool:
    """Whether numba's cache on disk already holds the pose optimiser compiled.

    If not, the first pose solve of the process compiles it and every kernel it
    calls, which takes tens of seconds (once after an install).  Reads numba's
    cache index of :func:`powell_continue`, which every solve runs; if numba keeps
    it where this cannot tell, assumes compiled.
    """
    try:
        return os.path.exists(powell_continue._cache._cache_file._index_path)
    except AttributeError:
        return True
