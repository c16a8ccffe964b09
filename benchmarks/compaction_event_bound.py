"""What one sweep of the base factor per event costs the exact event path, against this
machine's memory bandwidth: the floor of the path's present algorithm, measured.

The shear path (:mod:`smcflow.compaction._network_path`) solves, at every event, the rate problem
over the whole connected network: the rates of every loaded node change at an event (the network's
Green's function is non-zero over its connected part), and it obtains them with one back solve
(I + L)⁻ᵀ D⁻¹ w with the base factor L (QDLDL's, or the nested-dissection one of the larger
bases: ``_ldl.NESTED_MIN_UNKNOWNS``), whose right-hand side is dense.
That solve reads every non-zero of L once: 8 bytes of value and 4 of row index. An updated
factor (updates/downdates instead of a refactorisation) has at least as many non-zeros, and its
solves read them the same way. So the path costs at least

    Σ over events of nnz(L at that event) × 12 bytes / (the bandwidth one core reads memory at)

whatever else it does. This script measures each term on the benchmark's series (shear,
25 × 1 × 0.1 mm, G = 1 GPa, L = 50 mm √(N/600), seed 0, → φ = 30 %):

* **the path**: one run per N, recording nnz(L), the base's size n0 and the event count at every
  refactorisation (the solver's own calls, wrapped, unchanged), so Σ_events nnz(L) is exact;
* **the ordering**: the fill of METIS's nested-dissection ordering on the last base Laplacian
  against AMD's (QDLDL's), and the solver's own factor's (``_ldl.NESTED_MIN_UNKNOWNS``:
  nested dissection on the larger bases), so that the bound does not rest on one ordering's fill;
* **the sweep**: the solver's back solve (``_network._back_solve``) timed on the last factor, and
  numpy's sum over a 1 GiB array (a read stream from memory, one core), in GB/s;
* **the bound vs N**: Σ_events nnz × 12 B / bandwidth against the measured wall time, fitted as a
  power of N and evaluated at N = 20 000 (L ≈ 288.7 mm), the issue's 10-minute floor.

Writes benchmarks/results/compaction_event_bound.json and .md. A measurement, not a unit test.

Usage: python benchmarks/compaction_event_bound.py [--n 600 1200 2400 5000] [--extrapolate 20000]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import qdldl
import scipy.sparse as sp

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
sys.path.insert(0, str(ROOT))

from _power_law import power_law  # noqa: E402
from _shear_bases import recording_bases, shear_run  # noqa: E402

from smcflow.compaction import BeamModel, compact  # noqa: E402
from smcflow.compaction import _network as nw  # noqa: E402
from smcflow.compaction import _network_path as npath  # noqa: E402
from smcflow.compaction import _policy as pol  # noqa: E402
from smcflow.compaction import solver as sv  # noqa: E402
from smcflow.compaction._ldl import _symbolic, nested_dissection  # noqa: E402
from smcflow.mesostructure import generate_stack  # noqa: E402

BYTES_PER_NONZERO = 12          # float64 value + int32 row index


def record(n: int) -> tuple[dict, object, sp.csc_matrix]:
    """One shear run on n bundles to φ = 30 %, with nnz(L), n0 and the event count at each
    refactorisation: (figures, the network at its last base, that base's Laplacian)."""
    rows: list[dict] = []
    pending = {"events": 0}
    last = {}
    real_refactor, real_handle = nw.ShearNetwork.refactor, sv._NetworkPath.handle

    def refactor(self):
        t = time.perf_counter()
        real_refactor(self)
        rows.append({"events": pending["events"], "n0": int(self.n0), "nnz": int(self.nnz_factor),
                     "seconds": time.perf_counter() - t})
        last["net"] = self

    def handle(self, code):
        if code == npath.REFACTOR:
            pending["events"] = int(self.path.st[pol.EVENTS])
        return real_handle(self, code)

    nw.ShearNetwork.refactor, sv._NetworkPath.handle = refactor, handle
    try:
        with recording_bases(lambda K: last.update(matrix=K)):
            res, wall = shear_run(n)
    finally:
        nw.ShearNetwork.refactor, sv._NetworkPath.handle = real_refactor, real_handle
    events = res.events
    bounds = [r["events"] for r in rows[1:]] + [events]
    swept = sum(r["nnz"] * (b - r["events"]) for r, b in zip(rows, bounds))
    return {"n": n, "events": int(events), "wall_s": wall, "refactorisations": len(rows),
            "refactor_s": sum(r["seconds"] for r in rows), "nnz_events": int(swept),
            "nnz_last": rows[-1]["nnz"], "n0_last": rows[-1]["n0"]}, last["net"], last["matrix"]


def fill(K: sp.csc_matrix, perm: np.ndarray) -> int:
    """nnz of the strictly lower LDLᵀ factor of the symmetric matrix whose upper triangle is K,
    under the ordering ``perm`` (new → old): the column counts of the solver's own factorisation."""
    return int(_symbolic(K, perm)[4].sum())


def orderings(K: sp.csc_matrix, net) -> dict:
    """AMD's fill (QDLDL's ordering), METIS's and the solver's factor's on the last base
    Laplacian ``K`` (its upper triangle, as the solver passes it to the factorisation)."""
    _, _, perm_amd = qdldl.Solver(K, upper=True).factors()
    out = {"amd_fill": fill(K, np.asarray(perm_amd, np.int64)), "factor_nnz": int(net.BT.Lx.size)}
    out["metis_fill"] = fill(K, nested_dissection(K))
    return out


def sweep_rate(net, repeat: int = 30) -> dict:
    """The solver's back solve on the last factor: seconds per call (median) and GB/s of the
    factor it reads."""
    BT = net.BT
    n0 = int(net.n0)
    rng = np.random.default_rng(0)
    w0 = rng.standard_normal(n0)
    z0, out = np.zeros(n0), np.empty(n0)
    times = []
    for _ in range(repeat + 1):
        w = w0.copy()
        t = time.perf_counter()
        nw._back_solve(BT, w, z0, out)
        times.append(time.perf_counter() - t)
    s = float(np.median(times[1:]))
    return {"seconds": s, "gb_per_s": BT.Rx.size * BYTES_PER_NONZERO / s / 1e9}


def stream_rate(gib: float = 1.0, repeat: int = 7) -> float:
    """GB/s at which one core reads a large array (numpy sum, vectorised): memory, not cache."""
    a = np.ones(int(gib * 2 ** 30 / 8))
    a.sum()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        a.sum()
        times.append(time.perf_counter() - t)
    return a.nbytes / float(np.median(times)) / 1e9


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="*", default=[600, 1200, 2400, 5000])
    ap.add_argument("--extrapolate", type=int, default=20000)
    args = ap.parse_args()
    compact(generate_stack(100, 25e-3, 1e-3, 1e-4, 30e-3, seed=1), BeamModel("shear", 1e9), 0.2)  # kernels
    bandwidth = stream_rate()
    runs = []
    for n in args.n:
        load0 = os.getloadavg()[0]
        r, net, K = record(n)
        r.update(orderings(K, net), sweep=sweep_rate(net), load=[load0, os.getloadavg()[0]])
        r["best_fill_ratio"] = min(r["amd_fill"], r["metis_fill"], r["factor_nnz"]) / r["factor_nnz"]
        r["bound_s"] = r["nnz_events"] * r["best_fill_ratio"] * BYTES_PER_NONZERO / (bandwidth * 1e9)
        r["sweeps_s"] = r["nnz_events"] * BYTES_PER_NONZERO / (r["sweep"]["gb_per_s"] * 1e9)
        runs.append(r)
        print(json.dumps(r), flush=True)
    big = [r for r in runs if r["n"] >= 1200] or runs
    ns = [r["n"] for r in big]
    a_e, k_e = power_law(ns, [r["events"] for r in big])
    a_s, k_s = power_law(ns, [r["nnz_events"] for r in big])
    a_w, k_w = power_law(ns, [r["wall_s"] for r in big])
    ratio = min(r["best_fill_ratio"] for r in big)
    N = args.extrapolate
    extra = {"n": N, "events": a_e * N ** k_e, "nnz_events": a_s * N ** k_s, "wall_s_fit": a_w * N ** k_w,
             "exponents": {"events": k_e, "nnz_events": k_s, "wall": k_w}, "best_fill_ratio": ratio}
    extra["bound_s"] = extra["nnz_events"] * ratio * BYTES_PER_NONZERO / (bandwidth * 1e9)
    out = {"bandwidth_gb_per_s": bandwidth, "runs": runs, "extrapolated": extra,
           "cpu": _cpu(), "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "compaction_event_bound.json").write_text(json.dumps(out, indent=1) + "\n")
    (RESULTS / "compaction_event_bound.md").write_text(_table(out))
    print(_table(out))


def _cpu() -> str:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def _table(out: dict) -> str:
    bw = out["bandwidth_gb_per_s"]
    lines = [
        "# The exact event path's floor: one sweep of the base factor per event (shear, → φ = 30 %)",
        "",
        f"`python benchmarks/compaction_event_bound.py` ({out['date']}, {out['cpu']}, 2 cores). One core "
        f"reads memory at **{bw:.1f} GB/s** (numpy sum over 1 GiB, median of 7). Σ nnz(L) over events: "
        "the factor's non-zeros summed over every event of the run (nnz at each refactorisation × the "
        "events until the next one); bound = that × 12 bytes / the bandwidth, times the ratio of the best "
        "ordering's fill (AMD, METIS) to the solver's factor's, on the last base; "
        "sweeps = the same bytes at the rate the solver's back solve reached on the last factor.",
        "",
        "| N | events | wall s | refactorisations (s) | last base n0 | nnz(L) AMD | nnz(L) METIS | the solver's | "
        "Σ nnz(L) over events | back solve on the last factor | sweeps s | bound s | load |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in out["runs"]:
        metis = f"{r['metis_fill']:,}"
        lines.append(f"| {r['n']} | {r['events']:,} | {r['wall_s']:.1f} | {r['refactorisations']} "
                     f"({r['refactor_s']:.1f}) | {r['n0_last']:,} | {r['amd_fill']:,} | {metis} | {r['factor_nnz']:,} | "
                     f"{r['nnz_events']:.3g} | {1e3 * r['sweep']['seconds']:.2f} ms, {r['sweep']['gb_per_s']:.1f} GB/s "
                     f"| {r['sweeps_s']:.1f} | {r['bound_s']:.1f} | {r['load'][0]:.1f}/{r['load'][1]:.1f} |")
    e = out["extrapolated"]
    k = e["exponents"]
    lines += [
        "",
        f"Fitted over N ≥ 1200: events ∝ N^{k['events']:.2f}, Σ nnz(L) over events ∝ N^{k['nnz_events']:.2f}, "
        f"wall ∝ N^{k['wall']:.2f}. At N = {e['n']:,}: {e['events']:,.0f} events, Σ nnz(L) = "
        f"{e['nnz_events']:.3g}, so the sweeps alone read {e['nnz_events'] * BYTES_PER_NONZERO / 1e12:.1f} TB "
        f"(× {e['best_fill_ratio']:.2f} with the best ordering measured) and take at least "
        f"**{e['bound_s'] / 60:.1f} min** at {bw:.1f} GB/s; the wall-time fit gives {e['wall_s_fit'] / 60:.0f} min.",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
