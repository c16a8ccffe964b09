"""Speed/accuracy trade of the fidelity levels, the compaction models and the mesostructure size.

One run measures, side by side on this machine:

1. **Reference squeeze** (LF-SMC-30 card, disc R0 = 50 mm, h0 = 6.4 mm → ``--h-end``, 0.5 mm/s,
   platens 110 mm, segregation off, mesostructure frozen (C = 0) unless ``--evolution``): the closed form, the gap-averaged solver on 3 meshes and
   the resolved solver (spreading wedge mesh) on 3 meshes; wall time, force error and front-position error against the
   finest resolved run (the baseline of this benchmark).
2. **Plate mould** (thesis §2.2.3: 800 × 600 mm, 600 × 200 mm three-ply charge, → 3 mm): the
   gap-averaged solver on 3 meshes against its finest mesh (there is no closed form, and the
   resolved solver is axisymmetric only: both are reported as not applicable).
3. **Compaction models**: ``smcflow compact`` with the shear and Timoshenko (Ψ ≈ 0.3) models on
   the same stack; wall time and the error of the mean contact force against Eq. (3.31).
4. **Mesostructure size (N, L)** for φ*: random stacks at constant areal density; wall time and
   the error of the measured φ* against 1/(α r) (2.18) (rectangular-section bundles).

Errors: force ``max |F − F_ref| / max F_ref`` over the common gap range; front
``max |x − x_ref| / x_ref`` (the front of :func:`smcflow.scenes.front.front_position`).
Writes ``benchmarks/results/fidelity_table.md``, ``fidelity_results.json`` and
``fidelity_pareto.png``; prints the command that reproduces them.

    .venv/bin/python benchmarks/fidelity.py            # full run (resolved meshes: minutes each)
    .venv/bin/python benchmarks/fidelity.py --quick    # 2 meshes per level, shorter stroke
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def _scene(text: str, tmp: Path, name: str):
    from smcflow.scenes import load_scene

    p = tmp / f"{name}.toml"
    p.write_text(text)
    return load_scene(p)


SQUEEZE = """
[scene]
name = "reference-squeeze"
[mould]
shape = "disc"
radius = 0.11
[[charge]]
shape = "disc"
radius = 0.05
plies = 3
ply_thickness = 2.1333333e-3
[press]
speed = 0.5e-3
final_gap = {h_end!r}
[material]
card = "smcflow:LF-SMC-30"
segregation = false
evolution = {evolution}
[outputs]
plots = false
vtk = true
"""

PLATE = """
[scene]
name = "plate"
[mould]
shape = "rectangle"
width = 0.8
height = 0.6
notches = [{center = [0.8, 0.3], radius = 0.075, outward = true}]
[[charge]]
shape = "rectangle"
width = 0.2
height = 0.6
plies = 3
ply_thickness = 2.0e-3
[press]
speed = 1.0e-3
final_gap = 3.0e-3
[material]
card = "smcflow:LF-SMC-30"
[outputs]
plots = false
vtk = true
"""


def _curve(out: Path):
    from smcflow.scenes._level import read_level

    r = read_level(out)
    return r.gap, r.force, r.front


def _errors(run, ref) -> tuple[float, float | None]:
    g, f, x = run
    gr, fr, xr = ref
    lo, hi = max(g.min(), gr.min()), min(g.max(), gr.max())
    grid = np.linspace(hi, lo, 300)
    F = np.interp(grid[::-1], g[::-1], f[::-1])
    Fr = np.interp(grid[::-1], gr[::-1], fr[::-1])
    ef = float(np.max(np.abs(F - Fr)) / np.max(Fr))
    ex = None
    if x is not None and xr is not None:
        X = np.interp(grid[::-1], g[::-1], x[::-1])
        Xr = np.interp(grid[::-1], gr[::-1], xr[::-1])
        ex = float(np.max(np.abs(X - Xr) / Xr))
    return ef, ex


def _run(scene, out: Path, level: str, numerics: dict) -> dict:
    from smcflow.scenes import run_scene

    s = dataclasses.replace(scene, numerics=dataclasses.replace(scene.numerics, **numerics))
    t0 = time.perf_counter()
    try:
        summ = run_scene(s, out, progress=False, level=level)
    except Exception as e:  # a level that fails is a result too (reported, not hidden)
        return {"level": level, "mesh": numerics, "error": f"{type(e).__name__}: {str(e).splitlines()[0]}",
                "wall_s": time.perf_counter() - t0}
    return {"level": level, "mesh": numerics, "wall_s": time.perf_counter() - t0, "solve_s": summ["seconds"],
            "max_force_N": summ["max_force_N"], "out": str(out)}


def squeeze_study(tmp: Path, quick: bool, h_end: float, resolved_meshes, evolution: bool) -> list[dict]:
    scene = _scene(SQUEEZE.format(h_end=h_end, evolution=str(evolution).lower()), tmp, "squeeze")
    runs = [_run(scene, tmp / "sq_analytic", "analytic", {})]
    hs = [10e-3, 5e-3, 2.5e-3] if not quick else [10e-3, 5e-3]
    for dx in hs:
        runs.append(_run(scene, tmp / f"sq_hs_{dx * 1e3:g}mm", "hele-shaw", {"cell_size": dx}))
    for cg, dr in resolved_meshes:
        runs.append(_run(scene, tmp / f"sq_res_{cg}", "resolved", {"cells_gap": cg, "cell_size": dr}))
    ok_res = [r for r in runs if r["level"] == "resolved" and "error" not in r]
    ref = ok_res[-1] if ok_res else next(r for r in runs if r["level"] == "analytic")
    ref_curve = _curve(Path(ref["out"]))
    ref["is_reference"] = True
    for r in runs:
        r["reference"] = f"{ref['level']} {ref['mesh']}"
        if "error" not in r:
            r["force_error"], r["front_error"] = _errors(_curve(Path(r["out"])), ref_curve)
    return runs


def plate_study(tmp: Path, quick: bool) -> list[dict]:
    scene = _scene(PLATE, tmp, "plate")
    runs = []
    for dx in ([20e-3, 10e-3, 5e-3] if not quick else [20e-3, 10e-3]):
        runs.append(_run(scene, tmp / f"pl_hs_{dx * 1e3:g}mm", "hele-shaw", {"cell_size": dx}))
    for lvl in ("analytic", "resolved"):
        runs.append({"level": lvl, "mesh": {}, "error": "not applicable: " + (
            "no closed form for a plate mould" if lvl == "analytic" else "the resolved solver is axisymmetric only")})
    ok = [r for r in runs if "out" in r]
    if ok:
        ref_curve = _curve(Path(ok[-1]["out"]))
        ok[-1]["is_reference"] = True
        for r in runs:
            r["reference"] = f"hele-shaw {ok[-1]['mesh']}"
            if "out" in r:
                r["force_error"], r["front_error"] = _errors(_curve(Path(r["out"])), ref_curve)
    return runs


def compaction_study(n: int, phi: float) -> list[dict]:
    exe = Path(sys.executable).with_name("smcflow")
    out = []
    for model, extra in (("shear", []), ("timoshenko", ["--young", "6e12"])):
        cmd = [str(exe), "compact", "--model", model, "--n", str(n), "--length", "25e-3", "--width", "1e-3",
               "--thickness", "0.1e-3", "--size", f"{50e-3 * math.sqrt(n / 600):.6g}", "--shear-modulus", "1e9",
               "--phi-target", str(phi), "--seed", "0", "--json", "-", *extra]
        t0 = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            out.append({"model": model, "error": (p.stderr.strip().splitlines() or ["failed"])[-1], "wall_s": wall})
            continue
        d = json.loads(p.stdout)
        err = abs(d["mean_contact_force_N"] / d["mean_contact_force_theory_N"] - 1)
        out.append({"model": model, "wall_s": wall, "seconds": d["seconds"], "events": d["events"],
                    "phi_final": d["phi_final"], "mean_force_N": d["mean_contact_force_N"],
                    "theory_N": d["mean_contact_force_theory_N"], "force_error": err,
                    "psi": d.get("psi"), "command": " ".join(cmd)})
    return out


def stack_study(sizes) -> list[dict]:
    from smcflow.mesostructure import generate_stack

    out = []
    length, width, thick = 25e-3, 1e-3, 0.1e-3
    theory = 1.0 / (length / width)          # (2.18) with α = 1, rectangular sections
    generate_stack(50, length, width, thick, 50e-3, seed=0)   # JIT compile outside the timings
    for n, L in sizes:
        ts, ph, pc = [], [], []
        for seed in range(3):
            t0 = time.perf_counter()
            s = generate_stack(n, length, width, thick, L, seed=seed)
            ts.append(time.perf_counter() - t0)
            ph.append(float(s.descriptors["phi_bulky"]))
            core = s.descriptors.get("phi_bulky_core")
            pc.append(float(core) if core is not None else np.nan)
        pcm = float(np.mean(pc))
        out.append({"n": n, "size_m": L, "median_s": float(np.median(ts)), "phi_star": float(np.mean(ph)),
                    "phi_star_core": None if np.isnan(pcm) else pcm,
                    "phi_star_theory": theory, "error": float(abs(np.mean(ph) / theory - 1)),
                    "error_core": None if np.isnan(pcm) else float(abs(pcm / theory - 1))})
    return out


def _fmt(v, f="{:.3g}"):
    return "—" if v is None else f.format(v)


def report(res: dict, cmd: str) -> str:
    lines = ["# Fidelity benchmark: speed vs accuracy", "",
             f"Reproduce: `{cmd}` (machine: {res['machine']}, {res['date']}).", ""]
    evo = "evolving mesostructure (5.3)-(5.4)" if res.get("squeeze_evolution") else "frozen mesostructure, C = 0"
    for key, title in (("squeeze", "Reference radial squeeze (LF-SMC-30, R0 = 50 mm, h0 = 6.4 mm, 0.5 mm/s, "
                        + evo + ")"),
                       ("plate", "Plate mould (800 × 600 mm, 600 × 200 mm charge, → 3 mm)")):
        runs = res[key]
        lines += [f"## {title}", "", f"Reference: {runs[0].get('reference', '—')}.", "",
                  "| level | mesh | wall time (s) | solve (s) | max force (kN) | force error | front error |",
                  "|---|---|---:|---:|---:|---:|---:|"]
        for r in runs:
            mesh = ", ".join(f"{k} = {v:g}" for k, v in r["mesh"].items()) or "—"
            if "error" in r:
                lines.append(f"| {r['level']} | {mesh} | {_fmt(r.get('wall_s'))} | | | {r['error']} | |")
            else:
                lines.append(f"| {r['level']} | {mesh} | {r['wall_s']:.2f} | {r['solve_s']:.2f} | "
                             f"{r['max_force_N'] / 1e3:.4g} | {_fmt(r.get('force_error'), '{:.2%}')} | "
                             f"{_fmt(r.get('front_error'), '{:.2%}')} |")
        lines.append("")
    lines += ["## Compaction models (same stack, `smcflow compact`)", "",
              "| model | Ψ | wall (s) | solver (s) | events | φ final | mean force (N) | Eq. (3.31) (N) | error |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in res["compaction"]:
        if "error" in r:
            lines.append(f"| {r['model']} | | {r['wall_s']:.1f} | | | | | | {r['error']} |")
        else:
            lines.append(f"| {r['model']} | {_fmt(r['psi'])} | {r['wall_s']:.1f} | {r['seconds']:.2f} | {r['events']} | "
                         f"{r['phi_final']:.3f} | {r['mean_force_N']:.4g} | {r['theory_N']:.4g} | {r['force_error']:.1%} |")
    lines += ["", "## Mesostructure size for φ* (25 × 1 × 0.1 mm bundles, constant areal density, 3 seeds)", "",
              "| N | L (mm) | median time (s) | φ* (stack height) | error | φ* (core layers) | error | 1/(αr) |",
              "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in res["stacks"]:
        lines.append(f"| {r['n']} | {r['size_m'] * 1e3:.0f} | {r['median_s']:.3f} | {r['phi_star']:.4f} | "
                     f"{r['error']:.1%} | {_fmt(r['phi_star_core'], '{:.4f}')} | {_fmt(r['error_core'], '{:.1%}')} | "
                     f"{r['phi_star_theory']:.4f} |")
    return "\n".join(lines) + "\n"


def pareto(res: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key in zip(axs, ("squeeze", "plate")):
        for lvl, mk in (("analytic", "*"), ("hele-shaw", "o"), ("resolved", "s")):
            pts = [(r["wall_s"], r["force_error"]) for r in res[key]
                   if r["level"] == lvl and "force_error" in r and not r.get("is_reference")
                   and r["force_error"] > 0]
            if pts:
                x, y = zip(*pts)
                ax.loglog(x, y, mk + "-", label=lvl, ms=8)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("force error vs reference")
        ref = next((r for r in res[key] if "reference" in r), {}).get("reference", "")
        ax.set_title(f"{key} (reference: {ref})", fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer meshes, shorter stroke")
    ap.add_argument("--h-end", type=float, default=None, help="final gap of the reference squeeze, m")
    ap.add_argument("--evolution", action="store_true",
                    help="evolve the mesostructure in the reference squeeze (default: frozen, C = 0)")
    ap.add_argument("--work", type=Path, default=Path("/tmp/smcflow-fidelity"), help="scratch folder")
    ap.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    ap.add_argument("--replot", type=Path, default=None, help="only redraw table and plot from a results JSON")
    a = ap.parse_args(argv)
    if a.replot:
        res = json.loads(a.replot.read_text())
        for key in ("squeeze", "plate"):       # mark the references of a JSON written before they were
            ok = [r for r in res[key] if "force_error" in r]
            for r in ok:
                r["is_reference"] = r["force_error"] == 0.0 and r is ok[-1] or r.get("is_reference", False)
        stem = a.replot.name.replace("fidelity_results", "").replace(".json", "")
        (a.replot.parent / f"fidelity_table{stem}.md").write_text(report(res, res["command"]))
        pareto(res, a.replot.parent / f"fidelity_pareto{stem}.png")
        return
    cmd = "python benchmarks/fidelity.py" + (" --quick" if a.quick else "") + \
        (f" --h-end {a.h_end}" if a.h_end else "") + (" --evolution" if a.evolution else "")
    a.work.mkdir(parents=True, exist_ok=True)
    a.out.mkdir(parents=True, exist_ok=True)
    h_end = a.h_end or (3.2e-3 if a.quick else 2.4e-3)
    resolved = [(6, 3e-3), (10, 2e-3)] if a.quick else [(6, 3e-3), (10, 2e-3), (20, 1e-3)]
    import os
    import platform

    res = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
           "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "command": cmd}
    print("squeeze study ...", flush=True)
    res["squeeze"] = squeeze_study(a.work, a.quick, h_end, resolved, a.evolution)
    res["squeeze_evolution"] = a.evolution
    print("plate study ...", flush=True)
    res["plate"] = plate_study(a.work, a.quick)
    print("compaction study ...", flush=True)
    res["compaction"] = compaction_study(150 if a.quick else 300, 0.2 if a.quick else 0.3)
    print("stack study ...", flush=True)
    res["stacks"] = stack_study([(250, 50e-3), (1000, 100e-3)] if a.quick
                                else [(250, 50e-3), (1000, 100e-3), (4000, 200e-3), (4000, 125e-3), (8000, 125e-3)])
    suffix = ("_quick" if a.quick else "") + ("_evolution" if a.evolution else "")
    (a.out / f"fidelity_results{suffix}.json").write_text(json.dumps(res, indent=2, default=str))
    (a.out / f"fidelity_table{suffix}.md").write_text(report(res, cmd))
    pareto(res, a.out / f"fidelity_pareto{suffix}.png")
    print(report(res, cmd))
    print(f"reproduce: {cmd}")


if __name__ == "__main__":
    main()
