"""The benchmarks' shear series, run with every base Laplacian the spring network factorises
recorded: bundles 25 × 1 × 0.1 mm, G = 1 GPa, L = 50 mm √(N/600), seed 0, from the bulky state
to φ = 30 %.

The network factorises a base with QDLDL or, from ``_network.NESTED_MIN_UNKNOWNS`` unknowns on,
with :func:`smcflow.compaction._ldl.factor_nested`; both calls are wrapped (the solver's own
calls, unchanged), so that a recorder sees every base whichever factorisation it gets.
"""
from __future__ import annotations

import contextlib
import time
import types

import numpy as np
import qdldl

from smcflow.compaction import BeamModel, compact
from smcflow.compaction import _network as nw
from smcflow.mesostructure import generate_stack


@contextlib.contextmanager
def recording_bases(on_matrix):
    """Within the block, ``on_matrix(K0)`` is called with the upper triangle of every base
    Laplacian the shear network factorises, before it is factorised."""
    real_nested = nw.factor_nested

    class Solver:
        def __init__(self, K, upper=True):
            on_matrix(K)
            self._solver = qdldl.Solver(K, upper=upper)

        def factors(self):
            return self._solver.factors()

    def nested(K):
        on_matrix(K)
        return real_nested(K)

    nw.qdldl, nw.factor_nested = types.SimpleNamespace(Solver=Solver), nested
    try:
        yield
    finally:
        nw.qdldl, nw.factor_nested = qdldl, real_nested


def shear_run(n: int):
    """The series' shear run on n bundles: (result, wall seconds)."""
    stack = generate_stack(n, 25e-3, 1e-3, 1e-4, 50e-3 * np.sqrt(n / 600), seed=0)
    t = time.perf_counter()
    res = compact(stack, BeamModel("shear", 1e9), 0.30)
    return res, time.perf_counter() - t
