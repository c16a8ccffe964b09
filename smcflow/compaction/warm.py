"""Compile the compaction kernels once, ahead of the first ``compact`` (numba's on-disk cache).

numba compiles a kernel on its first call and, with ``cache=True``, stores the machine code in
``__pycache__`` next to the source, keyed by the source file's path and modification time. A
fresh clone therefore compiles once; ``smcflow bootstrap`` calls :func:`warm_up` so that this
happens at set-up, with a progress line, instead of during a user's first ``smcflow compact``.
"""
from __future__ import annotations

import time

__all__ = ["warm_up"]


def warm_up() -> float:
    """Compile (or load from numba's cache) every kernel that :func:`compact` uses.

    Runs each path of :func:`smcflow.compaction.compact` on a tiny stack (40 bundles): the shear
    spring network and the shear contact space, each with refactorisations and a record point,
    the listing's rule (bonded start, no release), and the bending and Timoshenko beams. numba
    compiles a kernel for its argument types, which do not depend on the size of the stack, so
    these runs compile every kernel the full-size runs call.

    Returns
    -------
    float
        Wall time in seconds (a few seconds on a warm cache, the compile on a cold one).
    """
    from smcflow.compaction.beam import BeamModel
    from smcflow.compaction.mesh import build_mesh
    from smcflow.compaction.solver import compact
    from smcflow.mesostructure import generate_stack

    t0 = time.perf_counter()
    stack = generate_stack(40, 10e-3, 1e-3, 0.1e-3, 15e-3, seed=0)
    shear = BeamModel("shear", 1e9)
    # refactor_every=2: the refactorisation branches run too (their kernels are called from Python)
    compact(stack, shear, 0.2, record_phi=(0.12,), refactor_every=2)
    compact(stack, shear, 0.2, record_phi=(0.12,), refactor_every=2, network=False)
    compact(stack, shear, 0.2, mesh=build_mesh(stack, 2e-4), rule="listing")
    for kind in ("timoshenko", "bending"):
        compact(stack, BeamModel(kind, 1e9, 5.625e12), 0.2, refactor_every=2)
    return time.perf_counter() - t0
