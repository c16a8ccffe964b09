"""Tutorial 00 — Newtonian radial squeeze flow against Stefan's law (thesis Eq. (4.30), App. 4.B).

A Newtonian charge (μ = 1000 Pa·s) fills circular platens of radius R = 50 mm; the top platen
closes at 1 mm/s from 6 mm to 2 mm. The gap-resolved axisymmetric case runs with the project's
solver ``smcSqueezeFoam`` (creeping flow, moving-mesh platen, ``forces`` function object), on
three meshes; the platen force is compared with Stefan's law F = 3πμR⁴(−ḣ)/(2h³), the
lubrication limit that the thesis's (4.12) uses for its viscous term. The remaining difference
on the finest mesh (a few 0.1 %) is the O((h/R)²) edge and through-thickness-pressure effect
of the full Stokes problem that lubrication neglects.

It also runs the default mesh on two MPI ranks and writes, under ``results/tutorial_00/``:
``force_vs_gap.png``, ``convergence.png``, ``summary.json`` and the cases with ``case.foam``.

Run: ``.venv/bin/python tutorials/00_stefan_squeeze.py [--out results/tutorial_00]`` (~1 min).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from smcflow.cli.squeeze import plot_force_gap
from smcflow.foam.squeeze import SqueezeSetup, run_squeeze
from smcflow.rheology import squeeze_force_at_gaps

CASE = dict(mu=1000.0, h0=6e-3, h_end=2e-3, R0=0.05, speed=1e-3)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/tutorial_00")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    def stefan(g):
        return squeeze_force_at_gaps(g, mu=CASE["mu"], h0=CASE["h0"], R0=CASE["R0"], speed=CASE["speed"],
                                     fill=True)

    runs = {}
    for n in (10, 20, 40):
        r = run_squeeze(SqueezeSetup(**CASE, cells_gap=n, steps=20), out / f"case_n{n}")
        runs[n] = r
        dev = r.force / stefan(r.gap) - 1
        print(f"{n:3d} cells across the gap ({n * r.setup.n_radial:5d} cells): "
              f"max |F/F_Stefan - 1| = {100 * np.max(np.abs(dev)):.3f} %")
    gap = runs[10].gap
    order = np.log2(np.abs(runs[10].force - runs[20].force) / np.abs(runs[20].force - runs[40].force))
    print(f"observed order of the platen force (10/20/40 cells): {np.median(order):.2f} "
          f"(min {order.min():.2f}, max {order.max():.2f})")

    par = run_squeeze(SqueezeSetup(**CASE, cells_gap=20, steps=20), out / "case_n20_mpi2", parallel=2)
    mpi_dev = float(np.max(np.abs(par.force / runs[20].force - 1)))
    print(f"2 MPI ranks vs serial: max relative difference {mpi_dev:.2e}")

    g = np.linspace(CASE["h0"], CASE["h_end"], 201)
    plot_force_gap(out / "force_vs_gap.png", runs[20].gap, runs[20].force, g, stefan(g),
                   label="smcSqueezeFoam, 20 cells across the gap",
                   title="Newtonian squeeze vs Stefan's law (Eq. 4.30)")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for n, r in runs.items():
        ax.plot(r.gap * 1e3, 100 * (r.force / stefan(r.gap) - 1), "o-", ms=3, label=f"{n} cells across h")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("gap h [mm]")
    ax.set_ylabel("F / F_Stefan - 1 [%]")
    ax.invert_xaxis()
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=120)

    summary = {"case": CASE, "gap_m": gap.tolist(),
               "force_N": {str(n): r.force.tolist() for n, r in runs.items()},
               "stefan_N": stefan(gap).tolist(), "observed_order": order.tolist(),
               "mpi2_max_rel_diff": mpi_dev}
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(f"wrote {out}/force_vs_gap.png, convergence.png, summary.json; ParaView: "
          f"{out}/case_n20/case.foam")


if __name__ == "__main__":
    main()
