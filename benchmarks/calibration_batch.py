"""Benchmark: calibrate 60 raw squeeze-test records (the issue's target: under 10 s here).

Side by side in one run:

- ``smcflow``: :func:`smcflow.calibration.batch.calibrate_files` (reading every layout, compliance,
  films, P0–P3, strain-rate recomputation, direct solve of (4.12) with the evolution law ((4.13) at
  constant speed), Jacobian + propagated standard errors, plausibility), and the ``smcflow calibrate`` command itself (process start-up included);
- ``baseline``: the same records fitted the way a lab script does it — the same processed flow
  phase handed to ``scipy.optimize.curve_fit`` (Levenberg–Marquardt, finite-difference Jacobian,
  ``pcov`` standard errors).

- ``smcflow read_records``: the strict record reader alone over every file (the largest part of
  the pipeline before its column-wise rewrite).

Prints, per row, the first call after set-up, the warm calls (median of the later ones), the
median of ``--repeat`` runs and the machine's load when each ran (the machine may be shared: a
figure without its load means little); the ratio to the baseline, and the largest parameter
difference between the two fits. Writes the figures to ``benchmarks/results/calibration_batch.json``.
Run: ``python benchmarks/calibration_batch.py [--records 60] [--repeat 3]``.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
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
from smcflow.calibration.records import read_records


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


def _load() -> str:
    """The 1-minute load average and the cores: the machine is shared, every figure carries it."""
    return f"load {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"


def _read_all(files):
    """The strict record reader alone, every file (the part the reader owns)."""
    for f in files:
        read_records(f)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--records", type=int, default=60)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "calibration_batch.json",
                    help="JSON of the figures (with the load of each); '' for none")
    a = ap.parse_args(argv)
    rows = {"reader": [], "calibrate_files": [], "baseline": [], "command": []}
    loads = {k: [] for k in rows}
    cpu = {k: [] for k in rows}          # CPU seconds (user + system): what a shared machine takes least from
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        files, sheet, comp = make_records(tmp, a.records)
        print(f"synthesized {len(files)} records in {time.perf_counter() - t0:.1f} s "
              f"({sum(f.stat().st_size for f in files) / 1e6:.1f} MB); {_load()}")
        kw = dict(samples=sheet, films=1e-4, compliance=comp, open_position=0.150)
        cmd = [sys.executable, "-m", "smcflow.cli.main", "calibrate", *map(str, files),
               "--samples", str(sheet), "--films", "0.1mm", "--compliance", str(comp),
               "--open-position", "150mm", "--json", str(tmp / "out.json"), "--quiet"]
        def children_cpu():
            r = resource.getrusage(resource.RUSAGE_CHILDREN)
            return r.ru_utime + r.ru_stime

        for _ in range(a.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            _read_all(files)
            rows["reader"].append(time.perf_counter() - t0)
            cpu["reader"].append(time.process_time() - c0)
            loads["reader"].append(os.getloadavg()[0])
            t0, c0 = time.perf_counter(), time.process_time()
            res = calibrate_files(files, **kw)
            rows["calibrate_files"].append(time.perf_counter() - t0)
            cpu["calibrate_files"].append(time.process_time() - c0)
            loads["calibrate_files"].append(os.getloadavg()[0])
            t0, c0 = time.perf_counter(), time.process_time()
            fits = baseline_fit(res.tests)
            rows["baseline"].append(rows["calibrate_files"][-1] + time.perf_counter() - t0)
            cpu["baseline"].append(cpu["calibrate_files"][-1] + time.process_time() - c0)
            loads["baseline"].append(os.getloadavg()[0])
            t0, c0 = time.perf_counter(), children_cpu()
            subprocess.run(cmd, check=True, capture_output=True)
            rows["command"].append(time.perf_counter() - t0)
            cpu["command"].append(children_cpu() - c0)
            loads["command"].append(os.getloadavg()[0])
        assert not res.failed and len(res.tests) == a.records, res.failed
        diff = max(float(np.max(np.abs(np.array(f[0]) / t.fit.values - 1))) for f, t in zip(fits, res.tests))
        se_ratio = np.median([np.median(f[1] / t.fit.se) for f, t in zip(fits, res.tests)])
        label = {"reader": "smcflow read_records (every file)",
                 "calibrate_files": "smcflow calibrate_files",
                 "baseline": "baseline (same processing + curve_fit LM)",
                 "command": "smcflow calibrate command (incl. start-up)"}
        med = {k: statistics.median(v) for k, v in rows.items()}
        # the first call after set-up (cold caches, first imports of the process) and the warm
        # ones (median of the later calls); the command is a new process each time
        first = {k: v[0] for k, v in rows.items()}
        warm = {k: statistics.median(v[1:]) if len(v) > 1 else v[0] for k, v in rows.items()}
        mcpu = {k: statistics.median(v) for k, v in cpu.items()}
        print(f"{'run':<46}{'first s':>9}{'warm s':>9}{'median s':>10}{'per record ms':>15}{'CPU s':>8}{'load':>7}")
        for k in rows:
            print(f"{label[k]:<46}{first[k]:>9.2f}{warm[k]:>9.2f}{med[k]:>10.2f}"
                  f"{med[k] / a.records * 1e3:>15.1f}{mcpu[k]:>8.2f}{statistics.median(loads[k]):>7.2f}")
        mo, mb, mc = med["calibrate_files"], med["baseline"], med["command"]
        print(f"ratio baseline / smcflow (calibrate_files): {mb / mo:.2f} (first {first['baseline'] / first['calibrate_files']:.2f}, "
              f"warm {warm['baseline'] / warm['calibrate_files']:.2f}); fit part alone: {(mb - mo) / mo:.2f} of the pipeline")
        print(f"ratio baseline / smcflow command: {mb / mc:.2f}")
        print(f"largest relative parameter difference smcflow vs curve_fit: {diff:.2e}")
        print(f"median curve_fit pcov SE / smcflow SE: {se_ratio:.2f} (smcflow adds the gap-noise propagation)")
        print(f"target: {a.records} records under 10 s -> {'met' if mc < 10 else 'NOT met'} ({mc:.1f} s wall, "
              f"{mcpu['command']:.1f} s CPU, {_load()}; on a loaded machine the wall time is the CPU time "
              "stretched by the load)")
        if str(a.out):
            a.out.parent.mkdir(parents=True, exist_ok=True)
            a.out.write_text(json.dumps({"records": a.records, "repeat": a.repeat, "seconds": rows,
                                         "load_1min": loads, "cpu_seconds": cpu, "median": med, "median_cpu": mcpu, "first": first, "warm": warm,
                                         "cores": os.cpu_count(), "max_param_diff": diff,
                                         "target_met": mc < 10}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
