"""Stacking speed and memory, side by side with the thesis's generator (Appendix I.4).

Run:  .venv/bin/python benchmarks/stack_benchmark.py [--quick]

For each N, the same bundles (25 x 1 x 0.1 mm, isotropic, density of N = 100 000 on L = 450 mm,
i.e. L = 450 mm * sqrt(N / 100 000)) are stacked by
- smcflow: ``stack_bundles`` (cell list + robust crossings + numba layers + descriptors),
  in-process, JIT warm (the one-off compile/cache load is reported separately);
- the baseline: the thesis's Appendix I listing (``SMCFLOW_THESIS_LISTING``, see
  ``benchmarks/_listing.py``) with ``--input ... --reduction 0``, run up to
  its mesh step in a fresh interpreter; its own ``t_stack - t_start`` is the stacking time
  (periodic copies, all-pairs pdist, tan() crossings, numba layer loop, alpha).
Medians over repeats; speed-up = baseline median / smcflow median. Peak memory of smcflow at
N = 100 000 is measured in a fresh subprocess (ru_maxrss). The baseline is not run above
N = 16 000: its all-pairs table needs ~70 GB at N = 100 000.
Writes benchmarks/results/stack_benchmark.{md,json,png}.
"""
from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _listing import require_listing  # noqa: E402
from _power_law import power_law  # noqa: E402
OUT = ROOT / "benchmarks" / "results"

# the unmodified baseline source, executed up to its mesh step in two pieces (imports and
# arguments, then the timed stacking) so that its CPU time can be read around the second piece
_BASELINE_STACKING = r'''
import sys, json, time as _t, numpy as np
src = open(sys.argv[1]).read()
head = src.split("# ~~~ I.5 Mesh ~~~")[0]
setup, _, timed = head.partition("t_start = time.perf_counter()")
sys.argv = [sys.argv[1]] + sys.argv[2:]
g = {"__name__": "thesis_appendix_I"}
exec(compile(setup, sys.argv[0], "exec"), g)
c0 = _t.process_time()
exec(compile("t_start = time.perf_counter()" + timed, sys.argv[0], "exec"), g)
cpu = _t.process_time() - c0
print(json.dumps(dict(t_stack_s=g["t_stack"] - g["t_start"], cpu_s=cpu, crossings=int(len(g["intersection_ids"])),
                      layers=int(g["layer"].max() + 1))))
'''

_OURS_MEMORY = r'''
import sys, time, json, numpy as np
from smcflow.mesostructure import generate_stack

def status(key):  # kB, from this process's own memory map (ru_maxrss would inherit the parent's)
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1])

n, L = int(sys.argv[1]), float(sys.argv[2])
generate_stack(1000, 25e-3, 1e-3, 0.1e-3, 125e-3, seed=1)  # load the JIT cache first
base = status("VmRSS:")
t = time.perf_counter()
c = time.process_time()
s = generate_stack(n, 25e-3, 1e-3, 0.1e-3, L, seed=0)
dt = time.perf_counter() - t
print(json.dumps(dict(seconds=dt, cpu_s=time.process_time() - c, peak_rss_mb=status("VmHWM:") / 1024,
                      rss_before_mb=base / 1024, crossings=s.descriptors["crossings"], layers=s.descriptors["layers"])))
'''


def size_for(n: int) -> float:
    return 450e-3 * np.sqrt(n / 100_000)


def bundles(n: int, seed: int):
    rng = np.random.default_rng(seed)
    L = size_for(n)
    return rng.random(n) * L, rng.random(n) * L, rng.random(n) * np.pi, np.full(n, 25e-3), L


def run_ours(n, seed):
    from smcflow.mesostructure import stack_bundles
    x, y, th, l, L = bundles(n, seed)
    t, c = time.perf_counter(), time.process_time()
    s = stack_bundles(x, y, th, l, 1e-3, 0.1e-3, L)
    return time.perf_counter() - t, s.descriptors["crossings"], s.descriptors["layers"], time.process_time() - c


def run_baseline(n, seed, tmp):
    x, y, th, l, L = bundles(n, seed)
    f = Path(tmp) / f"b{n}_{seed}.npz"
    np.savez(f, x=x, y=y, theta=th, length=l)
    r = subprocess.run([sys.executable, "-c", _BASELINE_STACKING, str(require_listing()), "--input", str(f), "--size", str(L),
                        "--reduction", "0"], capture_output=True, text=True, timeout=1800)
    if r.returncode:
        raise RuntimeError(r.stderr[-2000:])
    d = json.loads(r.stdout.strip().splitlines()[-1])
    return d["t_stack_s"], d["crossings"], d["layers"], d["cpu_s"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer sizes and repeats")
    args = ap.parse_args()
    ns = [1000, 2000, 4000, 8000, 16000, 32000, 64000, 100000]
    base_ns = [1000, 2000, 4000, 8000] if args.quick else [1000, 2000, 4000, 8000, 16000]
    reps = 3
    OUT.mkdir(parents=True, exist_ok=True)
    load_before = f"{__import__('os').getloadavg()[0]:.1f}"
    t = time.perf_counter()
    from smcflow.mesostructure import generate_stack
    generate_stack(100, seed=0)
    jit_first_call = time.perf_counter() - t
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in tqdm(ns, desc="N"):
            ours = [run_ours(n, k) for k in range(reps)]
            row = dict(n=n, size_mm=size_for(n) * 1e3, ours_s=float(np.median([o[0] for o in ours])),
                       ours_cpu_s=float(np.median([o[3] for o in ours])),
                       ours_all_s=[o[0] for o in ours], crossings=ours[0][1], layers=ours[0][2])
            if n in base_ns:
                b = [run_baseline(n, k, tmp) for k in range(reps if n <= 8000 else 1)]
                row.update(baseline_s=float(np.median([x[0] for x in b])), baseline_all_s=[x[0] for x in b],
                           baseline_cpu_s=float(np.median([x[3] for x in b])),
                           baseline_crossings=b[0][1], baseline_layers=b[0][2])
                row["speedup"] = row["baseline_s"] / row["ours_s"]
                row["speedup_cpu"] = row["baseline_cpu_s"] / row["ours_cpu_s"]
                row["same_layers"] = bool(b[0][2] == ours[0][2])
            rows.append(row)
            tqdm.write(json.dumps({k: (round(v, 4) if isinstance(v, float) else v) for k, v in row.items()
                                   if not k.endswith("all_s")}))
    mem = subprocess.run([sys.executable, "-c", _OURS_MEMORY, "100000", str(450e-3)], capture_output=True, text=True,
                         timeout=600)
    mem = json.loads(mem.stdout.strip().splitlines()[-1])
    nn = np.array([r["n"] for r in rows], float)
    to = np.array([r["ours_s"] for r in rows])
    big = nn >= 4000  # fit where fixed costs (thread start, small arrays) are negligible
    k_ours = power_law(nn[big], to[big])[1]
    bn = np.array([r["n"] for r in rows if "baseline_s" in r], float)
    bt = np.array([r["baseline_s"] for r in rows if "baseline_s" in r])
    k_base = power_law(bn[bn >= 2000], bt[bn >= 2000])[1]
    result = dict(machine=f"{platform.machine()}, {__import__('os').cpu_count()} cores, Python {platform.python_version()}",
                  jit_first_call_s=jit_first_call, rows=rows, memory_100k=mem,
                  exponent_ours=k_ours, exponent_baseline=k_base)
    (OUT / "stack_benchmark.json").write_text(json.dumps(result, indent=1))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(nn, to, "o-", label=f"smcflow (fit N^{k_ours:.2f})")
    ax.loglog(bn, bt, "s-", label=f"thesis Appendix I.4 (fit N^{k_base:.2f})")
    ax.set_xlabel("number of bundles N (L = 450 mm sqrt(N/1e5))")
    ax.set_ylabel("stacking time (s), median of 3")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(OUT / "stack_scaling.png", dpi=120)

    r8 = next(r for r in rows if r["n"] == 8000)
    lines = ["# Stacking benchmark: smcflow vs the thesis's Appendix I.4 generator", "",
             f"Machine: {result['machine']}. Same bundles for both codes (25 x 1 x 0.1 mm, isotropic, "
             "L = 450 mm sqrt(N/100 000)); medians of 3 runs (1 for the baseline at N = 16 000). "
             f"smcflow's first call in a process (JIT cache load/compile): {jit_first_call:.1f} s, not included.", "",
             f"Machine load during the run (other jobs share the 2 cores): load average {load_before} before, "
             f"{__import__('os').getloadavg()[0]:.1f} after; wall and CPU times are both given.", "",
             "| N | L (mm) | crossings | layers | smcflow wall (s) | smcflow CPU (s) | baseline wall (s) | baseline CPU (s) "
             "| speed-up wall | speed-up CPU | same layers |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:--:|"]
    for r in rows:
        lines.append(f"| {r['n']} | {r['size_mm']:.0f} | {r['crossings']} | {r['layers']} | {r['ours_s']:.3f} | "
                     f"{r['ours_cpu_s']:.3f} | "
                     + (f"{r['baseline_s']:.2f} | {r['baseline_cpu_s']:.2f} | {r['speedup']:.0f}x | {r['speedup_cpu']:.0f}x | "
                        f"{'yes' if r['same_layers'] else 'NO'} |"
                        if "baseline_s" in r else "– | – | – | – | – |"))
    lines += ["", f"- N = 8000: speed-up **{r8['speedup']:.0f}x** wall, {r8['speedup_cpu']:.0f}x CPU (target >= 20x).",
              f"- N = 100 000 (L = 450 mm), fresh process: **{mem['seconds']:.2f} s** wall ({mem['cpu_s']:.2f} s CPU on "
              f"2 threads), peak RSS "
              f"**{mem['peak_rss_mb']:.0f} MB** (VmHWM; {mem['rss_before_mb']:.0f} MB resident before stacking: interpreter, "
              f"numba, numpy); {mem['crossings']} crossings, {mem['layers']} layers (targets: < 10 s, < 2 GB).",
              f"- Fitted exponent t ~ N^k (N >= 4000): smcflow k = **{k_ours:.2f}**, baseline k = {k_base:.2f} (N >= 2000).",
              "", "![time vs N](stack_scaling.png)", ""]
    (OUT / "stack_benchmark.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
