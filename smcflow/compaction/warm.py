"""Compile the compaction kernels once, ahead of the first ``compact`` (numba's on-disk cache).

numba compiles a kernel on its first call and, with ``cache=True``, stores the machine code in
``__pycache__`` next to the source, keyed by the source file's path and modification time. A
fresh clone therefore compiles once; ``smcflow bootstrap`` calls :func:`warm_up` so that this
happens at set-up, with a progress line, instead of during a user's first ``smcflow compact``.
Without the set-up, ``smcflow compact`` on the shear model compiles its event loop, half of
its compile, in a second process meanwhile (:func:`compiled_aside`).
"""
from __future__ import annotations

import contextlib
import os
import pickle
import subprocess
import sys
import time
from pathlib import Path

from smcflow.children import start_child
from smcflow.quantities import integer

__all__ = ["warm_up", "compiled_aside"]

#: the paths of :func:`compact` (and the sampled mode, :func:`compact_sampled`) that warm_up runs;
#: the shear network's last, so that its event loop, compiled aside (:func:`compiled_aside`), is
#: ready when this process reaches it
PATHS = ("contact_space", "listing", "beams", "sampled", "network")


def _run_paths(names) -> None:
    """Run the named paths of :func:`compact` on a tiny stack (40 bundles)."""
    import numpy as np
    import scipy.sparse as sp

    from smcflow.compaction import _ldl
    from smcflow.compaction.beam import BeamModel
    from smcflow.compaction.mesh import build_mesh
    from smcflow.compaction.sampled import compact_sampled
    from smcflow.compaction.solver import compact
    from smcflow.mesostructure import generate_stack

    stack = generate_stack(40, 10e-3, 1e-3, 0.1e-3, 15e-3, seed=0)
    shear = BeamModel("shear", 1e9)
    for name in names:
        # refactor_every=2: the refactorisation branches run too (their kernels are called from Python)
        if name == "network":
            compact(stack, shear, 0.2, record_phi=(0.15,), refactor_every=2)
            # the LDLᵀ of the larger bases (nested dissection), which this stack's bases are too small
            # for, and its solve (the sampled mode's)
            _ldl.solve(sp.triu(sp.diags([-1.0, 2.5, -1.0], [-1, 0, 1], shape=(8, 8)), format="csc"), np.ones(8),
                       nested=True)
        elif name == "contact_space":
            compact(stack, shear, 0.2, record_phi=(0.15,), refactor_every=2, network=False)
        elif name == "sampled":
            compact_sampled(stack, shear, 0.2, record_phi=(0.15,), samples=4)
        elif name == "listing":
            compact(stack, shear, 0.2, mesh=build_mesh(stack, 2e-4), rule="listing")
        else:
            for kind in ("timoshenko", "bending"):
                compact(stack, BeamModel(kind, 1e9, 5.625e12), 0.2, refactor_every=2)


def _child(args, **popen):
    """A child Python process running ``args`` with this very package first on its path, which
    dies with this process (:func:`smcflow.children.start_child`); :func:`_reaped` kills it when
    its block ends."""
    root = str(Path(__file__).resolve().parents[2])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    env.update(popen.pop("env", {}))
    return start_child([sys.executable, *args], env=env, **popen)


@contextlib.contextmanager
def _reaped(procs):
    """Kill the processes still running when the block ends (an error, an interrupt)."""
    try:
        yield procs
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
            p.wait()


def _event_loop_types() -> None:
    """(A process with ``NUMBA_DISABLE_JIT=1``.) The numba types of the arguments of the shear
    network's event loop (:func:`._network_path.run`), pickled to standard output: the network
    path runs in plain Python on a tiny stack up to the loop's first call (under a second)."""
    import numba

    from smcflow.compaction import _network_path

    class Reached(Exception):
        pass

    def first_call(*args):
        sys.stdout.buffer.write(pickle.dumps(tuple(numba.typeof(a) for a in args)))
        raise Reached
    _network_path.run = first_call
    with contextlib.suppress(Reached):
        _run_paths(("network",))


def _compile_event_loop() -> None:
    """(The second process of :func:`compiled_aside`.) Compile the shear network's event loop for
    the argument types of :func:`_event_loop_types` (a third process, in plain Python) and save
    it to numba's cache."""
    code = "from smcflow.compaction.warm import _event_loop_types; _event_loop_types()"
    with _reaped([_child(["-c", code], env=dict(NUMBA_DISABLE_JIT="1"), stdout=subprocess.PIPE)]) as (types,):
        from smcflow.compaction import _network_path     # numba's import, meanwhile
        signature = pickle.loads(types.communicate()[0])
    _network_path.run.compile(signature)


def _event_loop_cached() -> bool:
    """Whether numba's cache holds the event loop's machine code for these sources."""
    from smcflow.compaction import _network_path
    try:
        return bool(_network_path.run._cache._cache_file._load_index())
    except AttributeError:          # another numba's cache layout, or NUMBA_DISABLE_JIT: nothing to compile
        return True


@contextlib.contextmanager
def compiled_aside():
    """On an empty cache, compile the shear network's event loop in a second process meanwhile.

    The event loop (:func:`._network_path.run`) is about half of the compile of a shear
    ``compact`` on an empty numba cache, and it is compiled last, at the path's first event; the
    kernels that generate the stack, build the network and find the candidate rows come first.
    Inside this block, when the cache lacks the loop, a second process compiles it into the cache
    while this one compiles the others (two cores: the two halves side by side); the loop's first
    call here waits for that process and loads its machine code (if the process failed, the call
    compiles it here, as without the block). The second process dies with this one; it is killed
    when the block ends.

    Yields
    ------
    bool
        Whether a compile was started aside (the cache lacked the event loop).
    """
    from smcflow.compaction import _network_path
    if _event_loop_cached():
        yield False
        return
    code = "from smcflow.compaction.warm import _compile_event_loop; _compile_event_loop()"
    with _reaped([_child(["-c", code], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]) as (proc,):
        _network_path.run.aside = proc.wait
        try:
            yield True
        finally:
            _network_path.run.aside = None


def warm_up(processes: int = 1) -> float:
    """Compile (or load from numba's cache) every kernel that :func:`compact` uses.

    Runs each path of :func:`smcflow.compaction.compact` on a tiny stack (40 bundles): the shear
    spring network and the shear contact space, each with refactorisations and a record point,
    the listing's rule (bonded start, no release), the bending and Timoshenko beams, and the
    sampled mode (:func:`smcflow.compaction.compact_sampled`, ``smcflow compact --mode sampled``). numba
    compiles a kernel for its argument types, which do not depend on the size of the stack, so
    these runs compile every kernel the full-size runs call.

    Parameters
    ----------
    processes : int
        1 (the default): everything compiles in this process. 2, on an empty cache: the shear
        network's event loop compiles in a second process (:func:`compiled_aside`) while this one
        compiles the other paths' kernels, then the network's: benchmarks/results/compaction_compile.md.

    Returns
    -------
    float
        Wall time in seconds (a few seconds on a warm cache, the compile on a cold one).
    """
    processes = integer("processes", processes, 1, maximum=2)
    t0 = time.perf_counter()
    with compiled_aside() if processes > 1 else contextlib.nullcontext():
        _run_paths(PATHS)
    return time.perf_counter() - t0
