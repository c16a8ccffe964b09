"""The benchmarks' shear series, run with every base Laplacian the spring network factorises
recorded: bundles 25 × 1 × 0.1 mm, G = 1 GPa, L = 50 mm √(N/600), seed 0, from the bulky state
to φ = 30 %.

The network factorises every base by :func:`smcflow.compaction._ldl.factor` (QDLDL or, from
``_ldl.NESTED_MIN_UNKNOWNS`` unknowns on, nested dissection); that call is wrapped (the solver's
own call, unchanged), so that a recorder sees every base whichever factorisation it gets.
"""
from __future__ import annotations

import contextlib
import time

import numpy as np

from smcflow.compaction import BeamModel, _ldl, compact
from smcflow.mesostructure import generate_stack


@contextlib.contextmanager
def recording_bases(on_matrix):
    """Within the block, ``on_matrix(K0)`` is called with the upper triangle of every base
    Laplacian the shear network factorises, before it is factorised."""
    real = _ldl.factor

    def factor(K):
        on_matrix(K)
        return real(K)

    _ldl.factor = factor
    try:
        yield
    finally:
        _ldl.factor = real


def shear_run(n: int):
    """The series' shear run on n bundles: (result, wall seconds)."""
    stack = generate_stack(n, 25e-3, 1e-3, 1e-4, 50e-3 * np.sqrt(n / 600), seed=0)
    t = time.perf_counter()
    res = compact(stack, BeamModel("shear", 1e9), 0.30)
    return res, time.perf_counter() - t
