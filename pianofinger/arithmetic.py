"""Small sums and products whose rounding does not depend on the CPU.

The pose optimisation is sensitive to the last bit of its inputs: two starts
that differ by one rounding can end in different local minima, with costs that
differ by a factor of several.  numpy and numba hand ``dot`` and ``@`` to
BLAS, whose kernels (chosen per CPU by OpenBLAS) add the products in different
orders, so the same fingering priced on an AMD and on an Intel machine could
cost differently.  The few products the model needs are written out here,
each entry summed in index order; distances use :func:`math.dist` and angles
:mod:`math`'s functions, not numpy's, whose vector kernels also differ by CPU.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def weighted_sum(weights, values):
    """Sum of ``weights[i] * values[i]`` over the indices of ``values``, in index order."""
    total = 0.0
    for i in range(values.size):
        total += weights[i] * values[i]
    return total


def matrix_product(a, b) -> np.ndarray:
    """``a @ b`` for a matrix ``a`` (m, k) and ``b`` (k, n), each entry summed in index order."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    out = a[:, 0:1] * b[0]
    for k in range(1, a.shape[1]):
        out = out + a[:, k:k + 1] * b[k]
    return out
