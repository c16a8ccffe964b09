"""Compile the compaction kernels once, ahead of the first ``compact`` (numba's on-disk cache).

numba compiles a kernel on its first call and, with ``cache=True``, stores the machine code in
``__pycache__`` next to the source, keyed by the source file's path and modification time. A
fresh clone therefore compiles once; ``smcflow bootstrap`` calls :func:`warm_up` so that this
happens at set-up, with a progress line, instead of during a user's first ``smcflow compact``.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

__all__ = ["warm_up"]

#: the paths of :func:`compact` that warm_up runs, in two groups of about equal compile time: the
#: shear spring network (its compiled event loop), and the contact space, the listing's rule and
#: the beams
GROUPS = (("network",), ("contact_space", "listing", "beams"))


def _run_paths(names) -> None:
    """Run the named paths of :func:`compact` on a tiny stack (40 bundles)."""
    from smcflow.compaction.beam import BeamModel
    from smcflow.compaction.mesh import build_mesh
    from smcflow.compaction.solver import compact
    from smcflow.mesostructure import generate_stack

    stack = generate_stack(40, 10e-3, 1e-3, 0.1e-3, 15e-3, seed=0)
    shear = BeamModel("shear", 1e9)
    for name in names:
        # refactor_every=2: the refactorisation branches run too (their kernels are called from Python)
        if name == "network":
            compact(stack, shear, 0.2, record_phi=(0.12,), refactor_every=2)
        elif name == "contact_space":
            compact(stack, shear, 0.2, record_phi=(0.12,), refactor_every=2, network=False)
        elif name == "listing":
            compact(stack, shear, 0.2, mesh=build_mesh(stack, 2e-4), rule="listing")
        else:
            for kind in ("timoshenko", "bending"):
                compact(stack, BeamModel(kind, 1e9, 5.625e12), 0.2, refactor_every=2)


def _compiled_on_disk() -> bool:
    """Whether the event loop's kernel has a cache index already (then the paths only load the cache)."""
    from smcflow.compaction import _network_path
    try:
        return os.path.exists(_network_path.run._cache._cache_file._index_path)
    except AttributeError:          # another numba's cache layout, or NUMBA_DISABLE_JIT: compile anyway
        return False


def warm_up(processes: int = 1) -> float:
    """Compile (or load from numba's cache) every kernel that :func:`compact` uses.

    Runs each path of :func:`smcflow.compaction.compact` on a tiny stack (40 bundles): the shear
    spring network and the shear contact space, each with refactorisations and a record point,
    the listing's rule (bonded start, no release), and the bending and Timoshenko beams. numba
    compiles a kernel for its argument types, which do not depend on the size of the stack, so
    these runs compile every kernel the full-size runs call.

    Parameters
    ----------
    processes : int
        1 (the default): everything compiles in this process. 2, on an empty cache: the two groups
        of paths (:data:`GROUPS`) first compile side by side in two fresh processes, which fill the
        cache (numba writes each file atomically), and the paths then run here, loading it. On this
        2-core machine, idle, two processes took 35.6 s wall (68.4 s CPU: the kernels both groups
        call compile twice) against 46.8 s for one; loaded by other work, two can be slower than
        one: benchmarks/results/compaction_compile.md.

    Returns
    -------
    float
        Wall time in seconds (a few seconds on a warm cache, the compile on a cold one).
    """
    t0 = time.perf_counter()
    if processes > 1 and not _compiled_on_disk():
        code = "import sys; from smcflow.compaction.warm import _run_paths; _run_paths(sys.argv[1:])"
        # the children import this very package (a benchmark or a test may have put it first on sys.path)
        root = str(Path(__file__).resolve().parents[2])
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
        procs = [subprocess.Popen([sys.executable, "-c", code, *g], env=env, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.PIPE) for g in GROUPS]
        for p in procs:
            p.communicate()      # a child that failed leaves its kernels to the runs below
    _run_paths(sum(GROUPS, ()))
    return time.perf_counter() - t0
