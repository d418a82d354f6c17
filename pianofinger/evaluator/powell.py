"""Powell's direction-set minimisation within box bounds, compiled with numba.

The method of Numerical Recipes (Press et al. 1988, Sec. 10.5), which Kim uses
for the pose: successive line minimisations along a set of directions, the
set updated with the overall displacement of each sweep.  Line minimisation is
Brent's bounded method on the part of the line inside the box.  It minimises
:func:`~pianofinger.evaluator.objective.pose_objective` directly (numba caches
no function that takes another as an argument, and this one is called
thousands of times per solve); scipy's ``minimize(method="Powell")`` on the
same objective is the reference the tests compare it with.
"""

from __future__ import annotations

import numba
import numpy as np

from pianofinger.evaluator.objective import pose_objective

_GOLDEN = 0.3819660112501051
#: Relative tolerance of each line minimisation (of the step along the direction).
LINE_XTOL = 1e-2
#: Absolute tolerance of the step, in units of the direction (whose length is the largest step).
LINE_ATOL = 2e-3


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
def _line_minimum(args, x, fx, d, lower, upper, xtol):
    """Minimise the objective at x + t d for t in the box part of [-1, 1]; returns (t, f(t), evaluations)."""
    a, b = _feasible_interval(x, d, lower, upper)
    if b - a < 1e-12:
        return 0.0, fx, 0
    w = v = u = t = a + _GOLDEN * (b - a)
    ft = fw = fv = pose_objective(_along(x, d, t, lower, upper), args)
    nfev = 1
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
    n = x0.size
    x = np.minimum(np.maximum(x0.copy(), lower), upper)
    fx = pose_objective(x, args)
    nfev = 1
    directions = np.zeros((n, n))
    for i in range(n):
        directions[i, i] = scales[i]
    converged = False
    for _ in range(max_iterations):
        f_start = fx
        x_start = x.copy()
        biggest_drop = 0.0
        biggest = 0
        for i in range(n):
            t, f_new, k = _line_minimum(args, x, fx, directions[i], lower, upper, LINE_XTOL)
            nfev += k
            x = _along(x, directions[i], t, lower, upper)
            if fx - f_new > biggest_drop:
                biggest_drop = fx - f_new
                biggest = i
            fx = f_new
        if 2.0 * (f_start - fx) <= ftol * (abs(f_start) + abs(fx)) + 1e-12:
            converged = True
            break
        moved = x - x_start
        extrapolated = np.minimum(np.maximum(x + moved, lower), upper)
        f_extra = pose_objective(extrapolated, args)
        nfev += 1
        if f_extra < f_start:
            test = 2.0 * (f_start - 2.0 * fx + f_extra) * (f_start - fx - biggest_drop) ** 2
            test -= biggest_drop * (f_start - f_extra) ** 2
            if test < 0.0:
                t, f_new, k = _line_minimum(args, x, fx, moved, lower, upper, LINE_XTOL)
                nfev += k
                x = _along(x, moved, t, lower, upper)
                fx = f_new
                directions[biggest] = directions[n - 1]
                directions[n - 1] = moved
    return x, fx, converged, nfev
