"""The set-up's kernel warm-up (``smcflow bootstrap`` calls it): after it, ``compact`` compiles
nothing on any of its paths (nor does ``compact_sampled``), it only loads numba's cache."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import child_processes, process_alive

ROOT = Path(__file__).resolve().parents[1]

# in a fresh process (kernels already in memory would hide a missing one): warm up, then run every
# path of compact on another stack; a kernel that gains a compiled signature (compiled, or loaded
# from numba's cache) was left out of warm_up
_SCRIPT = """
import json, sys
import numba
from smcflow.compaction import BeamModel, build_mesh, compact, compact_sampled, warm_up
from smcflow.mesostructure import generate_stack

def overloads():
    return {f"{m}.{k}": len(f.overloads) for m, mod in list(sys.modules.items()) if m.startswith("smcflow")
            for k, f in vars(mod).items() if isinstance(f, numba.core.registry.CPUDispatcher)}

warm_up(int(sys.argv[1]))
before = overloads()
s = generate_stack(60, 25e-3, 1e-3, 0.1e-3, 30e-3, seed=3)
shear = BeamModel("shear", 1e9)
compact(s, shear, 0.25, record_phi=(0.15,), refactor_every=3)
from smcflow.compaction import _ldl
_ldl.NESTED_MIN_UNKNOWNS = 0       # a larger stack's bases: the nested-dissection LDLᵀ
compact(s, shear, 0.25, record_phi=(0.15,), refactor_every=3)
compact(s, shear, 0.25, record_phi=(0.15,), network=False)
compact(s, shear, 0.2, mesh=build_mesh(s, 2e-4), rule="listing")
compact(s, BeamModel("timoshenko", 1e9, 5.625e12), 0.15)
compact(s, BeamModel("bending", 1e9, 5.625e12), 0.15)
compact_sampled(s, shear, 0.25, record_phi=(0.15,), samples=12)
_ldl.NESTED_MIN_UNKNOWNS = 10 ** 9     # and its equality problems by QDLDL
compact_sampled(s, shear, 0.25, samples=12)
print(json.dumps(sorted(k for k, v in overloads().items() if v > before.get(k, 0))))
"""


@pytest.mark.parametrize("processes", [1, 2])
def test_after_warm_up_compact_compiles_nothing(processes, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    if processes == 2:      # on an empty cache: the event loop compiled aside, loaded here
        env["NUMBA_CACHE_DIR"] = str(tmp_path / "cold")
    p = subprocess.run([sys.executable, "-c", _SCRIPT, str(processes)], capture_output=True, text=True, env=env,
                       cwd=ROOT)
    assert p.returncode == 0, p.stderr[-3000:]
    compiled = json.loads(p.stdout.strip().splitlines()[-1])
    assert compiled == [], f"kernels that warm_up() leaves to the first compact (add their path to it): {compiled}"


def test_every_cached_kernel_is_stamped_with_all_the_package_sources(tmp_path):
    """A kernel's cached machine code holds the inner functions it calls from other files, so its
    cache entry must go stale when any of the package's sources changes, not only its own file."""
    import shutil

    import numba

    import smcflow.compaction as pkg
    from smcflow.compaction import _jit, _network_path, _policy, sampled, solver  # noqa: F401

    folder = Path(pkg.__file__).parent
    assert _jit.SOURCES_STAMP[1] == _jit.sources_stamp(folder)
    cached = [f for mod in (_network_path, _policy, sampled, solver, _jit)
              for f in vars(mod).values()
              if isinstance(f, numba.core.registry.CPUDispatcher) and f._cache.__class__.__name__ != "NullCache"]
    assert len(cached) >= 3
    assert all(f._cache._cache_file._source_stamp == _jit.SOURCES_STAMP for f in cached)
    # an edit of one file (not the kernel's own) changes the stamp
    copy = tmp_path / "compaction"
    shutil.copytree(folder, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert _jit.sources_stamp(copy) == _jit.SOURCES_STAMP[1]
    policy = copy / "_policy.py"
    policy.write_text(policy.read_text() + "\n# an edit\n")
    assert _jit.sources_stamp(copy) != _jit.SOURCES_STAMP[1]


# an older smcflow's cache: the index of a kernel names a type that these sources no longer define
_STALE = """
import pickle, sys, types
import numpy as np
from smcflow.compaction import _jit, _network
gone = types.ModuleType("smcflow_gone")
class Removed:
    pass
Removed.__module__ = "smcflow_gone"
gone.Removed = Removed
sys.modules["smcflow_gone"] = gone
index = _network._etree._cache._cache_file
with open(index._index_path, "wb") as f:
    pickle.dump(index._version, f, protocol=-1)
    f.write(pickle.dumps((("an older", "stamp"), {(Removed(),): "x.nbc"})))
del sys.modules["smcflow_gone"]
print(index._load_index())
Lp, Li = np.array([0, 1, 1]), np.array([1], np.int32)
print(_network._etree(Lp, Li).tolist(), len(index._load_index()))
"""


def test_an_index_from_an_older_smcflow_is_a_stale_cache_not_an_error(tmp_path):
    """numba unpickles a cache index before it compares its stamp: an index that names a class since
    removed (an upgrade of smcflow over its numba cache) is read as empty, then rewritten."""
    p = _fresh(_STALE, tmp_path)
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    assert out.split("\n")[:2] == ["{}", "[1, -1] 1"]


# a shear `smcflow compact` (the command's own function) on an empty cache, in a fresh process:
# the event loop must come from the process started aside (a cache hit here, no compile)
_ASIDE = """
import json
from smcflow.cli.compact import run
from smcflow.compaction import _network_path
out = run(80, 25e-3, 1e-3, 0.1e-3, 30e-3, "shear", 1e9, None, 0.25, 3)
stats = _network_path.run.stats
print(json.dumps(dict(hits=sum(stats.cache_hits.values()), misses=sum(stats.cache_misses.values()),
                      events=out["events"], force=out["platen_force_N"])))
"""


def _fresh(script, cache, *args):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache),
               PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.Popen([sys.executable, "-c", script, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, cwd=ROOT)


def test_on_an_empty_cache_the_event_loop_compiles_aside_and_gives_the_same_path(tmp_path):
    p = _fresh(_ASIDE, tmp_path / "cold")
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err[-3000:]
    cold = json.loads(out.strip().splitlines()[-1])
    assert (cold["hits"], cold["misses"]) == (1, 0), cold       # loaded what the second process compiled
    p = _fresh(_ASIDE, tmp_path / "cold")                          # the same cache, now full: nothing aside
    warm = json.loads(p.communicate(timeout=600)[0].strip().splitlines()[-1])
    assert (warm["events"], warm["force"]) == (cold["events"], cold["force"])


# enters the block on an empty cache, prints its pid, then raises (argv "raise") or waits to be killed
_BLOCK = """
import os, sys, time
from smcflow.compaction import compiled_aside
try:
    with compiled_aside() as started:
        print(os.getpid(), started, flush=True)
        time.sleep(1.0)
        if sys.argv[1] == "raise":
            raise KeyboardInterrupt
        time.sleep(600)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    time.sleep(600)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("how", ["raise", "kill"])
def test_the_process_compiling_aside_does_not_outlive_the_block_or_its_parent(tmp_path, how):
    import signal
    import time
    p = _fresh(_BLOCK, tmp_path / "cold", how)
    try:
        pid, started = p.stdout.readline().split()
        assert started == "True" and int(pid) == p.pid
        kids = child_processes(p.pid)
        assert kids, "no process was started aside"
        if how == "raise":
            assert p.stdout.readline().strip() == "interrupted"
        else:
            os.kill(p.pid, signal.SIGKILL)
        deadline = time.monotonic() + 20
        while any(map(process_alive, kids)) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(map(process_alive, kids)), f"still running after the block ended ({how}): {kids}"
    finally:
        p.kill()
        p.communicate()


def test_warm_up_takes_one_or_two_processes():
    from smcflow.compaction import warm_up
    from smcflow.errors import InputError
    for bad in (0, 3, 1.5, "two"):
        with pytest.raises(InputError, match=r"processes: expected an integer ≥ 1 and ≤ 2"):
            warm_up(bad)


# a fresh process builds the shear network of a stack (its first base is empty) and lists the base's
# solve kernels that have machine code by then (compiled, or loaded from numba's cache)
_FIRST_BASE = """
import json
from smcflow.compaction import BeamModel, build_mesh
from smcflow.compaction import _network
from smcflow.mesostructure import generate_stack
s = generate_stack(40, 10e-3, 1e-3, 0.1e-3, 15e-3, seed=0)
gs, _ = BeamModel("shear", 1e9).rigidities(s.width, s.thickness)
net = _network.ShearNetwork(build_mesh(s), gs)
ready = [k for k in ("_forward_sparse", "_back_solve", "_clear_columns") if getattr(_network, k).overloads]
print(json.dumps(dict(n0=net.n0, ready=ready)))
"""


def test_the_base_solves_compile_with_the_network_not_at_the_first_refactorisation():
    """On an empty cache the event loop compiles in a second process while this one builds the
    network (``warm.compiled_aside``). The kernels that each refactorisation calls from Python
    compile here meanwhile, on the first (empty) base, instead of after the loop's first call, when
    they would add to the cold compile (~1 s)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    p = subprocess.run([sys.executable, "-c", _FIRST_BASE], capture_output=True, text=True, env=env, cwd=ROOT)
    assert p.returncode == 0, p.stderr[-3000:]
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out == dict(n0=0, ready=["_forward_sparse", "_back_solve", "_clear_columns"]), out
