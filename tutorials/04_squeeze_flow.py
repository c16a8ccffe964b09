"""Tutorial 04 — resolved visco-friction squeeze flow of three industrial SMCs (thesis Tables 4.2, 4.3, 4.5).

For LF-SMC-30 (Table 4.2), CF-SMC-50 (Table 4.3) and HP-SMC-26 (Table 4.5), at 0.5 mm/s from
the table's mean h0 and R0 down to a 1.8 mm gap, the material card is built from the table's
mean fitted parameters (μ, μ0#, k0 → H·K, C by Eqs. (4.14), (4.16); bundle geometry of §4.3.2 as
in ``smcflow.calibration.synthetic``). Each runs with ``smcSqueezeFoam`` on a spreading
axisymmetric mesh (friction + mesostructure evolution, segregation transport off) and is
compared with
* the closed form of the same model, Eq. (4.12) with ε# evolving by (5.3)–(5.4);
* the calibrated first-order law (4.13) with the table's μ, μ0#, k0 — what the calibration of
  the example records (``smcflow calibrate``) fits.

Then a friction-dominated case (LF-SMC-30, M ≪ 1 over most of the charge) with segregation
transport on: the fibres stay where p_seg is high, accumulate, and the front turns
resin-rich; fibre volume is conserved and φ stays within [0, φmax = 1] (bounded, receiver-
limited transport, docs/model.md §4; measured max φ ≈ 0.77 at 16 cells across the gap). Its fields go to VTK and ``case.foam`` (ParaView), and are
read back with pyvista's ``OpenFOAMReader`` to check that all fields are there.

Outputs under ``results/tutorial_04/``: ``force_<material>.png``, ``segregation_fields.png``,
``segregation_force.png``, ``summary.json`` and the cases.

Run: ``.venv/bin/python tutorials/04_squeeze_flow.py [--cells-gap 16] [--out results/tutorial_04]``
(about 1–2 min on 2 cores).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from smcflow.calibration.synthetic import SERIES
from smcflow.cli.squeeze import plot_fields, plot_force_gap
from smcflow.foam.results import foam_to_vtk, open_foam_reader
from smcflow.foam.squeeze import (FrictionSetup, SqueezeSetup, run_squeeze, squeeze_diagnostics,
                                  write_times)
from smcflow.rheology import card_from_fit, radius, squeeze_force_at_gaps, squeeze_stress_first_order

TABLES = {"LF-SMC-30": ("LF-SMC-30_0.5mm_s", "4.2"), "CF-SMC-50": ("CF-SMC-50_0.5mm_s", "4.3"),
          "HP-SMC-26": ("HP-SMC-26_0.5mm_s", "4.5")}
H_END = 1.8e-3


def material(key):
    s = SERIES[key]
    mu, mu0, k0, h0, R0 = s.means
    card = card_from_fit(s.material, mu, mu0, k0, h0, s.speed, s.fiber_length, s.bundle_width,
                         s.bundle_thickness, s.fiber_fraction, s.density)
    return card, dict(mu=mu, mu0=mu0, k0=k0, h0=h0, R0=R0, speed=s.speed)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/tutorial_04")
    ap.add_argument("--cells-gap", type=int, default=16)
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary: dict = {}

    for name, (key, table) in TABLES.items():
        card, t = material(key)
        fr = FrictionSetup.from_card(card, evolution=True, segregation=False)
        setup = SqueezeSetup(mu=card.mu, h0=t["h0"], h_end=H_END, R0=t["R0"], speed=t["speed"],
                             density=card.density, spread=True, friction=fr,
                             cells_gap=args.cells_gap, steps=30)
        res = run_squeeze(setup, out / f"case_{name}")
        model = squeeze_force_at_gaps(res.gap, mu=card.mu, h0=t["h0"], R0=t["R0"], speed=t["speed"],
                                      fill=False, card=card, evolution=True)
        R = radius(res.gap, t["h0"], t["R0"])
        first = np.pi * R ** 2 * squeeze_stress_first_order(
            t["mu"], t["mu0"], t["k0"], R, res.gap, t["speed"] / res.gap,
            np.log(t["h0"] / res.gap), t["speed"] / t["h0"])
        dev = res.force / model - 1
        g = np.linspace(t["h0"], H_END, 301)
        plot_force_gap(out / f"force_{name}.png", res.gap, res.force, g,
                       squeeze_force_at_gaps(g, mu=card.mu, h0=t["h0"], R0=t["R0"], speed=t["speed"],
                                             fill=False, card=card, evolution=True),
                       ref_label="Eq. (4.12) + evolution (5.4)",
                       title=f"{name} (Table {table}), 0.5 mm/s")
        d = squeeze_diagnostics(setup, res.case_dir)
        summary[name] = {"table": table, "h0_m": t["h0"], "R0_m": t["R0"], "HK_Pa_s": card.HK,
                         "C": card.C, "gap_m": res.gap.tolist(), "force_N": res.force.tolist(),
                         "model_N": model.tolist(), "first_order_4_13_N": first.tolist(),
                         "max_abs_dev_model": float(np.max(np.abs(dev))),
                         "charge_volume_drift": d["charge_volume_drift"]}
        print(f"{name:10s} (Table {table}): max |F/F_model - 1| = {100 * np.max(np.abs(dev)):.2f} %, "
              f"F(h=1.8 mm) = {res.force[-1] / 1e3:.2f} kN (model {model[-1] / 1e3:.2f}, first order "
              f"(4.13) {first[-1] / 1e3:.2f}), charge volume drift {d['charge_volume_drift']:.1e}")

    # friction-dominated squeeze with segregation transport
    card, t = material("LF-SMC-30_0.5mm_s")
    fr = FrictionSetup.from_card(card, evolution=True, segregation=True)
    setup = SqueezeSetup(mu=card.mu, h0=t["h0"], h_end=H_END, R0=t["R0"], speed=t["speed"],
                         density=card.density, spread=True, friction=fr,
                         cells_gap=args.cells_gap, steps=30, writes=6)
    res = run_squeeze(setup, out / "case_segregation")
    d = squeeze_diagnostics(setup, res.case_dir)
    wt = write_times(res.case_dir)
    plot_fields(out / "segregation_fields.png", setup, res.case_dir,
                [wt[0], wt[len(wt) // 2], wt[-1]], ("pSeg", "phiFibre", "tauHash"))
    g = np.linspace(t["h0"], H_END, 301)
    plot_force_gap(out / "segregation_force.png", res.gap, res.force, g,
                   squeeze_force_at_gaps(g, mu=card.mu, h0=t["h0"], R0=t["R0"], speed=t["speed"], fill=False,
                                         card=card, evolution=True),
                   label="with segregation transport", ref_label="homogeneous model (4.12) + (5.4)",
                   title="LF-SMC-30: segregation raises the force")
    foam_to_vtk(res.case_dir)
    reader = open_foam_reader(res.case_dir)
    reader.set_active_time_value(reader.time_values[-1])
    mesh = reader.read()["internalMesh"]
    fields = sorted(mesh.cell_data.keys())
    summary["segregation"] = {"fibre_volume_drift": d["fibre_volume_drift"],
                              "charge_volume_drift": d["charge_volume_drift"],
                              "phi_fibre_range": d["phi_fibre_range"],
                              "mean_p_seg_end": d["mean_p_seg"][-1],
                              "segregated_fraction_end": d["segregated_fraction"][-1],
                              "front_radius_m_end": d["front_radius_m"][-1],
                              "pyvista_fields": fields, "case_foam": str(res.case_dir / "case.foam")}
    print(f"segregation: fibre volume drift {d['fibre_volume_drift']:.1e}, phi in "
          f"[{d['phi_fibre_range'][0]:.3f}, {d['phi_fibre_range'][1]:.3f}] (phi0 = {card.phi:.3f}), "
          f"segregated fraction at the end {d['segregated_fraction'][-1]:.2f}")
    print(f"pyvista OpenFOAMReader fields: {', '.join(fields)}")
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(f"wrote {out}/ (force_*.png, segregation_fields.png, summary.json); ParaView: "
          f"{res.case_dir / 'case.foam'}")


if __name__ == "__main__":
    main()
