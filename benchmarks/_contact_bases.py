"""The benchmarks' beam runs and hooks on their contact-space solves (the counterpart of
``_shear_bases.py`` for ``smcflow.compaction._contact_space``): bundles 25 × 1 × 0.1 mm, G = 1 GPa,
E = 5.625e12 Pa (Timoshenko Ψ = 0.3), L = 50 mm √(N/600), seed 0, from the bulky state to φ = 30 %.

The contact-space path refactorises its matrix M0 by ``ContactSpace.refactor`` (SuperLU, ``splu``);
those calls are wrapped (the solver's own calls, unchanged), so that a recorder sees each new base,
or a timer the time spent in SuperLU.
"""
from __future__ import annotations

import contextlib
import time

import numpy as np

from smcflow.compaction import BeamModel, compact
from smcflow.compaction import _contact_space as csm
from smcflow.mesostructure import generate_stack

E_TIMO = 5.625e12  # Ψ = (e/l)√(E/G) = 0.3 for 25 × 1 × 0.1 mm bundles, G = 1 GPa


def beam_run(n: int, kind: str = "timoshenko"):
    """The series' beam run (``kind`` "timoshenko" or "bending") on n bundles: (result, wall seconds)."""
    stack = generate_stack(n, 25e-3, 1e-3, 0.1e-3, 50e-3 * np.sqrt(n / 600), seed=0)
    t = time.perf_counter()
    res = compact(stack, BeamModel(kind, 1e9, E_TIMO), 0.3)
    return res, time.perf_counter() - t


@contextlib.contextmanager
def recording_bases(on_base):
    """Within the block, ``on_base(cs, M0, seconds)`` is called after every refactorisation that
    factorised a matrix: ``cs`` the ``ContactSpace`` on its new base (``base_keys``, ``lu``, ``b0``),
    ``M0`` the matrix SuperLU factorised, ``seconds`` the refactorisation's wall time."""
    real_refactor, real_splu = csm.ContactSpace.refactor, csm.splu
    factorised = []

    def splu(M, **kw):
        factorised.append(M)
        return real_splu(M, **kw)

    def refactor(cs):
        factorised.clear()
        t = time.perf_counter()
        real_refactor(cs)
        seconds = time.perf_counter() - t
        if cs.lu is not None:
            on_base(cs, factorised[-1], seconds)

    csm.ContactSpace.refactor, csm.splu = refactor, splu
    try:
        yield
    finally:
        csm.ContactSpace.refactor, csm.splu = real_refactor, real_splu


class _TimedFactor:
    """A SuperLU factor whose solves are timed into ``acc``."""

    def __init__(self, lu, acc):
        self.lu, self.acc = lu, acc

    def solve(self, b):
        t = time.perf_counter()
        x = self.lu.solve(b)
        self.acc["solve_s"] += time.perf_counter() - t
        self.acc["solves"] += 1
        return x


@contextlib.contextmanager
def timing_lu():
    """Within the block, SuperLU's factorisations and the factors' solves are timed: yields
    ``{"factor_s", "solve_s", "factorizations", "solves"}``, filled as the run goes."""
    real_splu = csm.splu
    acc = dict(factor_s=0.0, solve_s=0.0, factorizations=0, solves=0)

    def splu(M, **kw):
        t = time.perf_counter()
        lu = real_splu(M, **kw)
        acc["factor_s"] += time.perf_counter() - t
        acc["factorizations"] += 1
        return _TimedFactor(lu, acc)

    csm.splu = splu
    try:
        yield acc
    finally:
        csm.splu = real_splu
