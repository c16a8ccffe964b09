"""How much of a beam run would remain if the contact-space LU cost nothing?

The beam models' event path (``smcflow.compaction._contact_space``) factorises its operator M0
with SuperLU and solves with that factor twice per event (the new border slot's column and the
iterative refinement). This script runs the Timoshenko case of ``compaction_benchmark.py``
(Ψ = 0.3, 600 bundles, L = 50 mm, seed 0, → 30 %) in fresh processes, alternating:

* ``plain``: the solver as it is (wall time only);
* ``timed``: the same run with SuperLU's factorisations and the factor's solves timed by wrappers
  (the solver's own calls, unchanged), after ``warm_up()``;

and reports the wall time outside SuperLU: the floor of any change that only makes the LU cheaper.

Usage: python benchmarks/compaction_beam_lu_share.py [--n 600] [--repeat 2]
Writes benchmarks/results/compaction_beam_lu_share.json.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
sys.path.insert(0, str(ROOT))

from _contact_bases import beam_run, timing_lu  # noqa: E402
from smcflow.compaction import warm_up  # noqa: E402


def one_run(n: int, timed: bool) -> dict:
    """The Timoshenko run in this process (kernels from the cache)."""
    warm_up()
    with timing_lu() if timed else contextlib.nullcontext() as acc:
        r, wall = beam_run(n)
    out = dict(mode="timed" if timed else "plain", wall_s=wall, events=int(r.events),
               refactorizations=int(r.refactorizations), platen_force_N=float(r.platen_force[-1]))
    if timed:
        out.update(acc, outside_lu_s=wall - acc["factor_s"] - acc["solve_s"])
    return out


def _loop_seconds() -> float:
    """A Python loop of 1e7 additions: the machine's speed at the time."""
    t = time.perf_counter()
    s = 0
    for i in range(10 ** 7):
        s += i
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=600)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--child", choices=["plain", "timed"], help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(one_run(args.n, args.child == "timed")))
        return
    runs = []
    for _ in range(args.repeat):
        for mode in ("plain", "timed"):
            loop = _loop_seconds()
            p = subprocess.run([sys.executable, __file__, "--n", str(args.n), "--child", mode],
                               capture_output=True, text=True, check=True)
            run = dict(json.loads(p.stdout.strip().splitlines()[-1]), loop_1e7_s=loop,
                       at=time.strftime("%H:%M:%S", time.gmtime()))
            print(json.dumps(run), flush=True)
            runs.append(run)
    timed = [r for r in runs if r["mode"] == "timed"]
    share = [(r["factor_s"] + r["solve_s"]) / r["wall_s"] for r in timed]
    summary = dict(n=args.n, load=os.getloadavg(), lu_share_median=float(np.median(share)),
                   lu_share_range=[min(share), max(share)],
                   outside_lu_fraction_median=float(1 - np.median(share)))
    print(json.dumps(summary, indent=1))
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "compaction_beam_lu_share.json").write_text(json.dumps(dict(summary=summary, runs=runs), indent=1))


if __name__ == "__main__":
    main()
