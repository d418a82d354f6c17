"""The same fingering costs the same on every CPU.

OpenBLAS picks its kernels by CPU, and they add products in different orders;
the pose optimisation turns a last-bit difference into a different local
minimum (before the model stopped using BLAS, the hand-set C major played
1234 1234 cost 45.5 with one kernel and 11.7 with another).  Forcing
OpenBLAS's kernel of two x86-64 generations stands in for two machines.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys

import numpy as np
import pytest

from pianofinger.arithmetic import matrix_product, weighted_sum

_PRICE_A_SCALE = """
import hashlib
from pianofinger.evaluator import HAND_SET_PARAMS, evaluate_fingering
from pianofinger.hand import hand_model
from pianofinger.touches import Hand, Touch, check_touches
touches = check_touches([Touch(0, p, i * 0.25, (i + 1) * 0.25, 0.6, 1.0, Hand.RIGHT)
                         for i, p in enumerate([60, 62, 64, 65, 67, 69, 71, 72])])
costs = [evaluate_fingering(touches, [int(c) for c in f], params=HAND_SET_PARAMS).cost
         for f in ("12341234", "12312345")]
print(hashlib.sha256(hand_model("M").neutral.tobytes()).hexdigest(), *(c.hex() for c in costs))
"""


def _uses_openblas() -> bool:
    try:
        config = np.show_config(mode="dicts")
    except TypeError:  # numpy before 1.26
        return False
    return "openblas" in str(config.get("Build Dependencies", {}).get("blas", {}).get("name", "")).lower()


@pytest.mark.skipif(platform.machine().lower() not in ("x86_64", "amd64") or not _uses_openblas(),
                    reason="OpenBLAS's x86-64 kernels stand in for two CPUs")
def test_a_fingering_costs_the_same_with_every_blas_kernel():
    answers = set()
    for core in ("Prescott", "Sandybridge"):
        env = dict(os.environ, OPENBLAS_CORETYPE=core)
        result = subprocess.run([sys.executable, "-c", _PRICE_A_SCALE], env=env, capture_output=True, text=True,
                                check=True)
        answers.add(result.stdout.strip())
    assert len(answers) == 1, answers


def test_weighted_sum_and_matrix_product_agree_with_numpy():
    rng = np.random.default_rng(3)
    w, v = rng.normal(size=12), rng.normal(size=10)
    assert weighted_sum(w, v) == pytest.approx(float(np.dot(w[:10], v)), rel=1e-12)
    a, b = rng.normal(size=(5, 3)), rng.normal(size=(3, 4))
    np.testing.assert_allclose(matrix_product(a, b), a @ b, rtol=1e-12)
