"""Tutorial 05 — the thesis's plate mould with the gap-averaged (Hele-Shaw) solver (§2.2.3, Fig. 2.1).

An 800 × 600 mm planar cavity with a semicircular notch of radius 75 mm (here at mid-height of
the far short side), a 600 × 200 mm charge of three 2 mm plies laid at the left border, closed at
a constant 2 mm/s to the final gaps of the thesis's short shots, 5, 4 and 3 mm, plus a short shot
stopped half-way to 3 mm. Material: the shipped LF-SMC-30 card (thesis Table 4.2).

For each run it writes, under ``results/tutorial_05/<name>/``: ``fill_pattern.png`` (the front at
10 times), ``maps.png`` (p_seg, φ and τ# at the end), ``force.png`` / ``force.csv`` (press force),
``summary.json`` and the OpenFOAM case with VTK and ``case.foam``; and it prints the table below.

The thesis reports part lengths of "approximatively 250, 350 and 450 mm depending on the initial
geometry and mass of the charge"; with exactly 3 × 2 mm plies, mass conservation gives
V / (W h) = 240, 300 and 400 mm — the solver must match the latter to 2 % (the thesis's charges were
heavier, ≈ 6.7 mm thick on average). The press force is large because the gap-averaged model
assumes no slip on the platens (as (4.12) does); the thesis's press was not instrumented.

Run: ``.venv/bin/python tutorials/05_plate_mould.py [--cell-size 5e-3] [--out results/tutorial_05]``
(about 20 s a run at 5 mm cells on 2 cores).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from smcflow.foam.hele_shaw import plate_mould_scene, run

THESIS_PART_LENGTH_MM = {5e-3: 250.0, 4e-3: 350.0, 3e-3: 450.0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cell-size", type=float, default=5e-3, help="mesh cell size, m")
    ap.add_argument("--speed", type=float, default=2e-3, help="closing speed, m/s")
    ap.add_argument("--out", default="results/tutorial_05", help="output folder")
    ap.add_argument("--no-vtk", action="store_true", help="skip foamToVTK")
    args = ap.parse_args()

    runs = [(f"gap_{g * 1e3:.0f}mm", g, None) for g in (5e-3, 4e-3, 3e-3)]
    # short shot: stop when the gap is half-way from the charge (6 mm) to 3 mm
    runs.append(("short_shot_4.5mm", 3e-3, (6e-3 - 4.5e-3) / args.speed))
    rows = []
    for name, gap, stop in runs:
        scene = plate_mould_scene(final_gap=gap, speed=args.speed, cell_size=args.cell_size, stop_time=stop)
        t0 = time.perf_counter()
        res = run(scene, Path(args.out) / name, progress=True, vtk=not args.no_vtk)
        s = res.summary
        rows.append((name, s["final_gap_m"] * 1e3, s["flow_length_m"] * 1e3,
                     s["flow_length_mass_conservation_m"] * 1e3,
                     THESIS_PART_LENGTH_MM.get(gap) if stop is None else float("nan"),
                     s["charge_volume_error"], s["max_force_N"] / 1e3, s["p_seg_mean"],
                     time.perf_counter() - t0))
    print()
    print(f"{'run':18s} {'gap':>6s} {'flow L':>8s} {'V/(W h)':>8s} {'thesis':>7s} {'dV/V':>9s} "
          f"{'F max':>9s} {'p_seg':>6s} {'wall':>6s}")
    print(f"{'':18s} {'mm':>6s} {'mm':>8s} {'mm':>8s} {'mm':>7s} {'':>9s} {'kN':>9s} {'':>6s} {'s':>6s}")
    for r in rows:
        print(f"{r[0]:18s} {r[1]:6.2f} {r[2]:8.1f} {r[3]:8.1f} {r[4]:7.0f} {r[5]:9.1e} {r[6]:9.0f} "
              f"{r[7]:6.3f} {r[8]:6.1f}")


if __name__ == "__main__":
    main()
