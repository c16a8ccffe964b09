"""Wall time of the thesis's plate mould (§2.2.3) with the gap-averaged solver, against issue 7's budget.

Issue 7: "the plate-mould scene at 5 mm cells runs in under 2 minutes on this machine". No other
solver of the project (nor a peer package) runs this scene, so the reference is that budget and,
side by side in the same run, the same scene on a coarser and a finer mesh (cost scaling).
Each configuration runs ``--repeat`` times (median and spread reported); the whole pipeline is
timed (mesh + case writing + solver + post-processing + VTK), the solver alone too.

Run: ``.venv/bin/python benchmarks/hele_shaw_plate.py [--repeat 3] [--gaps 5e-3 4e-3 3e-3]``
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from smcflow.foam.hele_shaw import plate_mould_scene, run

BUDGET_S = 120.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--gaps", type=float, nargs="+", default=[5e-3, 4e-3, 3e-3])
    ap.add_argument("--cells", type=float, nargs="+", default=[10e-3, 5e-3, 2.5e-3])
    ap.add_argument("--no-vtk", action="store_true")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="hs_plate_"))
    print(f"{'cell mm':>7s} {'gap mm':>6s} {'cells':>7s} {'steps':>6s} {'total s (median)':>17s} {'min':>6s} "
          f"{'max':>6s} {'solver s':>9s} {'budget ratio':>13s} {'dL/L':>8s} {'dV/V':>9s}")
    for dx in args.cells:
        for gap in args.gaps:
            tot, sol = [], []
            for k in range(args.repeat):
                sc = plate_mould_scene(final_gap=gap, cell_size=dx)
                t0 = time.perf_counter()
                res = run(sc, work / f"dx{dx}_g{gap}_{k}", progress=False, vtk=not args.no_vtk)
                tot.append(time.perf_counter() - t0)
                sol.append(res.summary["solver_seconds"])
            s = res.summary
            med = statistics.median(tot)
            dl = s["flow_length_m"] / s["flow_length_mass_conservation_m"] - 1
            print(f"{dx * 1e3:7.1f} {gap * 1e3:6.1f} {s['n_cells']:7d} {s['steps']:6d} {med:17.2f} {min(tot):6.2f} "
                  f"{max(tot):6.2f} {statistics.median(sol):9.2f} {med / BUDGET_S:13.3f} {dl:8.4f} "
                  f"{s['charge_volume_error']:9.1e}")
    print(f"\nbudget ratio = median total wall time / {BUDGET_S:.0f} s (issue 7, 5 mm cells); work folder {work}")


if __name__ == "__main__":
    main()
