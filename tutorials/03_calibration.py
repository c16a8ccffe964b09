"""Tutorial 03 — calibrate the visco-friction model from squeeze-flow records.

Reproduces, on the shipped **synthetic** example records (made by
``python -m smcflow.calibration.synthetic`` from the thesis's fitted values), the workflow of
thesis §4.3: Tables 4.2–4.6 (μ, μ0#, k0, h0, R0 per specimen, mean ± std), Tables 4.8–4.9
(C0 and k0/(η0K)), Figs 4.14–4.15 (force vs gap with the flow phase, stress vs log strain) and
Figs 4.25–4.26 (viscous vs friction contributions), and writes the LF-SMC-30 material card.

Run: ``python tutorials/03_calibration.py [--out results/03_calibration]``.
Pinned numbers (checked at the end): LF-SMC-30 C0 = 0.80 ± 0.04, k0/(η0K) = 0.35 ± 0.04.
"""
from __future__ import annotations

import argparse
import json
from importlib import resources
from pathlib import Path

from smcflow.calibration import synthetic as S
from smcflow.calibration.batch import (BundleGeometry, batch_to_json, calibrate_files, card_from_batch,
                                       format_table)
from smcflow.calibration.plots import plot_batch, plot_test

TABLE_4_8 = {"LF-SMC-30_0.5mm_s": 0.80, "CF-SMC-50_0.5mm_s": 1.0, "CF-SMC-50_1mm_s": 0.4,
             "HP-SMC-26_0.5mm_s": 0.7, "HP-SMC-26_1mm_s": 0.5}
TABLE_4_9 = {"LF-SMC-30_0.5mm_s": 0.35, "CF-SMC-50_0.5mm_s": 0.38, "CF-SMC-50_1mm_s": -0.30,
             "HP-SMC-26_0.5mm_s": 0.32, "HP-SMC-26_1mm_s": 0.14}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Tutorial 03: calibration (thesis Tables 4.2–4.9)")
    ap.add_argument("--out", default="results/03_calibration")
    a = ap.parse_args(argv)
    out = Path(a.out)
    records = Path(str(resources.files("smcflow") / "data" / "records"))
    summary = {}
    for key, s in S.SERIES.items():
        d = records / key
        files = [f for f in sorted(d.glob("*.csv")) if f.name != "compliance.csv"]
        res = calibrate_files(files, samples=records / "samples.csv", films=0.1e-3,
                              compliance=d / "compliance.csv", open_position=0.150)
        geo = BundleGeometry(s.fiber_length, s.bundle_width, s.bundle_thickness, s.fiber_fraction)
        doc = batch_to_json(res, geo, eta_fm=0.05)
        print(format_table(sorted(res.tests, key=lambda t: t.name),
                           f"\n{key}: compare thesis Table {s.table} (synthetic records)"))
        m = s.means
        print(f"{'Table ' + s.table:<14}{m[0]:>12.0f}{m[1] * 1e-6:>14.2f}{m[2] * 1e-3:>11.0f}"
              f"{m[3] * 1e3:>10.2f}{m[4] * 1e3:>10.2f}")
        dv = doc["summary"]["derived"]
        print(f"C0 = {dv['C0']:.2f} (Table 4.8: {TABLE_4_8[key]}), k0/(η0K) = {dv['k0_over_eta0K']:.2f} "
              f"(Table 4.9: {TABLE_4_9[key]}), H·K = {dv['HK'] * 1e-6:.3f} MPa·s, "
              f"G_f = {dv['G_f'] * 1e-9:.1f} GPa for η_fm = 0.05 s")
        summary[key] = doc
        figs = out / key
        for t in res.tests:
            plot_test(t, figs)
        plot_batch(res.tests, figs, title=key)
        if key == "LF-SMC-30_0.5mm_s":
            card = card_from_batch(res, geo, name="LF-SMC-30",
                                   description="calibrated by tutorial 03 from the synthetic LF-SMC-30 records")
            card.write(out / "LF-SMC-30.toml")
            print(f"material card -> {out / 'LF-SMC-30.toml'}: mu = {card.mu:.0f} Pa s, "
                  f"HK = {card.HK:.4g} Pa s, C = {card.C:.3f}")
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    lf = summary["LF-SMC-30_0.5mm_s"]["summary"]["derived"]
    assert abs(lf["C0"] - 0.80) <= 0.04 and abs(lf["k0_over_eta0K"] - 0.35) <= 0.04, lf
    print(f"\nfigures and tables in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
