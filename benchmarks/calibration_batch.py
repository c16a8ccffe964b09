"""Benchmark: calibrate 60 raw squeeze-test records (the issue's target: under 10 s here).

Side by side in one run:

- ``smcflow``: :func:`smcflow.calibration.batch.calibrate_files` (reading every layout, compliance,
  films, P0–P3, strain-rate recomputation, direct solve of (4.12) with the evolution law ((4.13) at
  constant speed), Jacobian + propagated standard errors, plausibility), and the ``smcflow calibrate`` command itself (process start-up included);
- ``baseline``: the same records fitted the way a lab script does it — the same processed flow
  phase handed to ``scipy.optimize.curve_fit`` (Levenberg–Marquardt, finite-difference Jacobian,
  ``pcov`` standard errors).

Prints medians of ``--repeat`` runs, the ratio, and the largest parameter difference between the two
fits. Run: ``python benchmarks/calibration_batch.py [--records 60] [--repeat 3]``.
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.optimize import curve_fit

from smcflow.calibration import _writers
from smcflow.calibration import synthetic as S
from smcflow.calibration.batch import calibrate_files


def make_records(out: Path, n: int, seed: int = 1) -> tuple[list[Path], Path, Path]:
    """n records cycling through the series and the single-specimen layouts, a sheet, a compliance."""
    rng = np.random.default_rng(seed)
    m = S.Machine()
    layouts = [lay for lay in _writers.LAYOUTS if lay not in ("plain", "shimadzu")]
    specs = [(key, p) for key, s in S.SERIES.items() for p in s.samples]
    files, sheet = [], ["name,mass (g),density (kg/m3)"]
    for i in range(n):
        key, p = specs[i % len(specs)]
        s = S.SERIES[key]
        r = S._quantize(S.raw_record(s, p, rng, m))
        name = f"rec{i:03d}"
        info = {"material": s.material, "label": name, "speed": s.speed * 1e3, "table": s.table,
                "note": "SYNTHETIC benchmark record"}
        files.append(_writers.write(layouts[i % len(layouts)], out / f"{name}.csv", [(name, r, info)],
                                    m.open_position))
        sheet.append(f"{name},{S.sample_mass(p, s.density) * 1e3:.3f},{s.density:.0f}")
    (out / "samples.csv").write_text("\n".join(sheet) + "\n")
    comp = S._quantize(S.compliance_record(rng, m))
    cpath = _writers.write("bluehill3", out / "compliance.csv",
                           [("compliance", comp, {"material": "-", "label": "compliance", "speed": 0.5,
                                                  "table": "-", "note": "SYNTHETIC"})], m.open_position)
    return files, out / "samples.csv", cpath


def baseline_fit(tests):
    """curve_fit (LM, numerical Jacobian) of the same model on each processed flow phase."""
    out = []
    for t in tests:
        def model(x, mu, mu0, k0):
            h, e = x
            R = t.R0 * np.sqrt(t.h0 / h)
            eps = np.log(t.h0 / h)          # (4.12) with the evolution law along the record's speed
            return 1.5 * (R / h) ** 2 * mu * e + np.maximum(mu0 - k0 * eps / t.eps_dot0, 0) * np.exp(-eps) * e
        p0 = [1e2, 1e6, 1e5]
        popt, pcov = curve_fit(model, np.vstack([t.h, t.eps_dot]), t.stress, p0=p0, maxfev=20000)
        out.append((popt, np.sqrt(np.diag(pcov))))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--records", type=int, default=60)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        files, sheet, comp = make_records(tmp, a.records)
        print(f"synthesized {len(files)} records in {time.perf_counter() - t0:.1f} s "
              f"({sum(f.stat().st_size for f in files) / 1e6:.1f} MB)")
        kw = dict(samples=sheet, films=1e-4, compliance=comp, open_position=0.150)
        ours, base, cli = [], [], []
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            res = calibrate_files(files, **kw)
            ours.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            fits = baseline_fit(res.tests)
            base.append(ours[-1] + time.perf_counter() - t0)
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "smcflow.cli.main", "calibrate", *map(str, files),
                            "--samples", str(sheet), "--films", "0.1mm", "--compliance", str(comp),
                            "--open-position", "150mm", "--json", str(tmp / "out.json"), "--quiet"],
                           check=True, capture_output=True)
            cli.append(time.perf_counter() - t0)
        assert not res.failed and len(res.tests) == a.records, res.failed
        diff = max(float(np.max(np.abs(np.array(f[0]) / t.fit.values - 1))) for f, t in zip(fits, res.tests))
        se_ratio = np.median([np.median(f[1] / t.fit.se) for f, t in zip(fits, res.tests)])
        mo, mb, mc = statistics.median(ours), statistics.median(base), statistics.median(cli)
        print(f"{'run':<46}{'median s':>10}{'per record ms':>15}")
        print(f"{'smcflow calibrate_files':<46}{mo:>10.2f}{mo / a.records * 1e3:>15.1f}")
        print(f"{'baseline (same processing + curve_fit LM)':<46}{mb:>10.2f}{mb / a.records * 1e3:>15.1f}")
        print(f"{'smcflow calibrate command (incl. start-up)':<46}{mc:>10.2f}{mc / a.records * 1e3:>15.1f}")
        print(f"ratio baseline / smcflow: {mb / mo:.2f}; fit part alone: {(mb - mo) / mo:.2f} of the pipeline")
        print(f"largest relative parameter difference smcflow vs curve_fit: {diff:.2e}")
        print(f"median curve_fit pcov SE / smcflow SE: {se_ratio:.2f} (smcflow adds the gap-noise propagation)")
        print(f"target: {a.records} records under 10 s -> {'met' if mc < 10 else 'NOT met'} ({mc:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
