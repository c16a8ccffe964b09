"""CHOLMOD (scikit-sparse on Debian's SuiteSparse) against QDLDL for the spring network's
refactorisations, on the matrices the shear path really factorises.

Runs the shear model to φ = 30 % on N bundles (L = 50 mm √(N/600), the benchmark's scale series)
and records every base Laplacian K0 that :class:`smcflow.compaction._network.ShearNetwork`
factorises. Then, on each recorded matrix and in turn (same load for both):

* ``qdldl``: ``qdldl.Solver(K0, upper=True).factors()`` (AMD ordering, LDLᵀ) and the conversion
  of L to CSC, the solver's call below ``_ldl.NESTED_MIN_UNKNOWNS`` unknowns (above, it
  factorises under a nested-dissection ordering: ``compaction_event_bound.py``);
* ``cholmod``: ``sksparse.cholmod`` simplicial LDLᵀ with AMD, and the extraction of the same
  factors (unit L in CSC, D, the permutation), i.e. what the solver's own sparse solves need;
* ``cholmod_supernodal``: the supernodal factorisation alone (the lower bound of what CHOLMOD
  could save if the solver used its solves), without extracting L.

Writes benchmarks/results/compaction_cholmod.json and .md: per N the number of refactorisations,
the summed seconds of each variant, the ratios, the run's wall time and the load average.
A measurement, not a unit test.

Usage: python benchmarks/compaction_cholmod.py [--n 600 2400 5000] [--repeat 1]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import scipy.sparse as sp

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
sys.path.insert(0, str(ROOT))

import qdldl  # noqa: E402

from _shear_bases import recording_bases, shear_run  # noqa: E402


def record(n: int) -> tuple[list, float, object]:
    """The base Laplacians of a shear run on n bundles to φ = 30 %; (matrices, wall s, result)."""
    captured = []
    with recording_bases(lambda K: captured.append(K.copy())):
        r, wall = shear_run(n)
    return captured, wall, r


def t_qdldl(K):
    t = time.perf_counter()
    L, D, perm = qdldl.Solver(K, upper=True).factors()
    L = L.tocsc()
    return time.perf_counter() - t, L.nnz


def t_cholmod(K, cholmod):
    """Simplicial LDLᵀ (AMD) and the factors the solver needs: unit L (CSC), D, the permutation."""
    full = (K + K.T - sp.diags(K.diagonal())).tocsc()
    t = time.perf_counter()
    f = cholmod.cholesky(full, ordering_method="amd", mode="simplicial")
    L, D = f.L_D()
    L = L.tocsc()
    L.setdiag(0.0)
    L.eliminate_zeros()
    D.diagonal()
    f.P()
    return time.perf_counter() - t, L.nnz


def t_supernodal(K, cholmod):
    full = (K + K.T - sp.diags(K.diagonal())).tocsc()
    t = time.perf_counter()
    cholmod.cholesky(full, ordering_method="amd", mode="supernodal")
    return time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[600, 2400, 5000])
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args(argv)
    from sksparse import cholmod
    rows = []
    for n in a.n:
        load0 = os.getloadavg()[0]
        mats, wall, res = record(n)
        tq = tc = tsn = 0.0
        nnz_q = nnz_c = 0
        for K in mats:
            for _ in range(a.repeat):
                dq, nq = t_qdldl(K)
                dc, ncn = t_cholmod(K, cholmod)
                ds = t_supernodal(K, cholmod)
                tq, tc, tsn = tq + dq / a.repeat, tc + dc / a.repeat, tsn + ds / a.repeat
            nnz_q, nnz_c = max(nnz_q, nq), max(nnz_c, ncn)
        row = dict(n=n, refactorizations=len(mats), largest_n0=max(K.shape[0] for K in mats), events=res.events,
                   run_wall_s=wall, run_refactor_s=res.factor_seconds, qdldl_s=tq, cholmod_s=tc, cholmod_supernodal_s=tsn,
                   ratio_qdldl_over_cholmod=tq / tc, ratio_qdldl_over_supernodal=tq / tsn,
                   nnz_L_qdldl=nnz_q, nnz_L_cholmod=nnz_c, load_before=load0, load_after=os.getloadavg()[0])
        print(json.dumps(row), flush=True)
        rows.append(row)
        write_results(rows)


def conclusion(rows) -> str:
    """The verdict of the measured rows: the usable CHOLMOD path is the simplicial factor with the
    factors extracted for the solver's compiled sparse solves (ratio QDLDL/CHOLMOD > 1: it pays);
    the supernodal factor alone is a bound the solver could only reach with CHOLMOD's own solves."""
    usable = ", ".join(f"{r['ratio_qdldl_over_cholmod']:.2f} at N = {r['n']}" for r in rows)
    bound = ", ".join(f"{r['ratio_qdldl_over_supernodal']:.2f} at N = {r['n']}" for r in rows)
    per_col = ", ".join(f"{r['nnz_L_qdldl'] / r['largest_n0']:.0f} at N = {r['n']}" for r in rows)
    share = ", ".join(f"{r['qdldl_s']:.0f} of {r['run_refactor_s']:.0f} s of refactorisation in a {r['run_wall_s']:.0f} s "
                      f"run at N = {r['n']}" for r in rows)
    gain = max(r["qdldl_s"] - min(r["cholmod_s"], r["cholmod_supernodal_s"]) for r in rows)
    pays = any(r["ratio_qdldl_over_cholmod"] > 1.0 for r in rows)
    verdict = ("**CHOLMOD pays** where the usable ratio exceeds 1." if pays else
               "**CHOLMOD does not pay: QDLDL stays** (no dependency added).")
    return (f"{verdict} Ratio QDLDL/CHOLMOD (> 1: CHOLMOD faster) with the factors the solver needs: {usable}; "
            f"supernodal factor alone (a bound; the solver would then have to give up its compiled, reach-limited "
            f"sparse forward solves for CHOLMOD's solves called from Python): {bound}. The base Laplacians are "
            f"sparse graph Laplacians whose AMD factor has few non-zeros per column ({per_col}; both libraries "
            f"find the same fill), so a supernodal code finds only small dense blocks. The most it would save is "
            f"{gain:.0f} s, against the factorisation's share of the run ({share}; the rest of a refactorisation "
            f"is building the base network), so fewer refactorisations "
            f"(updates/downdates) or fewer events (sampled φ) are what would pay.\n\n"
            "To rerun: `apt-get install libsuitesparse-dev` and `pip install \"scikit-sparse<0.5\"` "
            "(0.5 needs SuiteSparse 7; Debian 12 ships 5.12).\n")


def write_results(rows):
    """benchmarks/results/compaction_cholmod.json and .md from the measured rows."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "compaction_cholmod.json").write_text(json.dumps(rows, indent=1))
    lines = ["# CHOLMOD vs QDLDL on the spring network's refactorisations (shear, φ → 30 %)", "",
             "`python benchmarks/compaction_cholmod.py` — every base Laplacian K0 of the run, factorised in turn by "
             "QDLDL (the solver's call) and by CHOLMOD (scikit-sparse on SuiteSparse, simplicial LDLᵀ + extraction of "
             "the factors the solver's sparse solves use; supernodal factor alone as the lower bound). Seconds summed "
             "over the refactorisations; load = 1-min load average of this 2-core machine before/after.", "",
             "| N | refactorisations | largest K0 | run wall s (of which refactorisations) | QDLDL s | CHOLMOD s | QDLDL/CHOLMOD | CHOLMOD supernodal s "
             "| QDLDL/supernodal | nnz L (QDLDL / CHOLMOD) | load |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['n']} | {r['refactorizations']} | {r['largest_n0']} | {r['run_wall_s']:.1f} ({r['run_refactor_s']:.1f}) | "
                     f"{r['qdldl_s']:.3f} | {r['cholmod_s']:.3f} | {r['ratio_qdldl_over_cholmod']:.2f} | "
                     f"{r['cholmod_supernodal_s']:.3f} | {r['ratio_qdldl_over_supernodal']:.2f} | "
                     f"{r['nnz_L_qdldl']} / {r['nnz_L_cholmod']} | {r['load_before']:.1f}/{r['load_after']:.1f} |")
    (RESULTS / "compaction_cholmod.md").write_text("\n".join(lines) + "\n\n" + conclusion(rows))


if __name__ == "__main__":
    main()
