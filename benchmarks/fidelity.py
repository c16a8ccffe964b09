"""Speed/accuracy trade of the fidelity levels, the compaction models and the mesostructure size.

One run measures, side by side on this machine:

1. **Reference squeeze** (LF-SMC-30 card, disc R0 = 50 mm, h0 = 6.4 mm → ``--h-end``, 0.5 mm/s,
   platens 110 mm, segregation off, friction with evolution unless ``--frozen``): the closed form,
   and each solver at refinements −1, 0, +1 of its default mesh (every cell and time step halved
   from one to the next); wall time, the true force and front errors (the gap-averaged solver
   against the closed form (4.13), its exact answer; the resolved solver against its finest run),
   and beside them the a-posteriori estimates that ``smcflow run --tolerance`` makes
   (:mod:`smcflow.scenes.accuracy`).
2. **Plate mould** (thesis §2.2.3: 800 × 600 mm, 600 × 200 mm three-ply charge, → 3 mm): the
   gap-averaged solver at refinements of 10 mm cells against its finest run, with the estimates
   (there is no closed form, and the resolved solver is axisymmetric only: both are reported as
   not applicable).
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
    .venv/bin/python benchmarks/fidelity.py --studies squeeze,plate   # the fidelity studies only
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


def _estimates(runs: list[dict]) -> None:
    """The a-posteriori estimate of each run of one level's refinement sequence (coarsest first,
    each twice finer), made by :func:`smcflow.scenes.accuracy.estimate_errors` as
    ``smcflow run --tolerance`` makes it."""
    from smcflow.scenes._level import read_level
    from smcflow.scenes.accuracy import NOMINAL_ORDER, estimate_errors

    ok = [r for r in runs if "out" in r]
    if len(ok) < 2:
        return
    est = estimate_errors({i: read_level(Path(r["out"])) for i, r in enumerate(ok)}, NOMINAL_ORDER[ok[0]["level"]])
    for i, r in enumerate(ok):
        r["force_estimate"], r["front_estimate"], r["order_force"] = est[i].force, est[i].front, est[i].order


def _mark_errors(runs: list[dict], ref: dict, label: str) -> None:
    ref_curve = _curve(Path(ref["out"]))
    for r in runs:
        r["reference"] = label
        if "out" in r:
            r["force_error"], r["front_error"] = _errors(_curve(Path(r["out"])), ref_curve)
    if ref in runs:
        ref["is_reference"] = True


def squeeze_study(tmp: Path, quick: bool, h_end: float, refinements, evolution: bool) -> list[dict]:
    """The radial squeeze: the closed form, then each solver at refinements of its default mesh
    (hele-shaw 5 mm cells; resolved 10 cells across the gap, 2 mm radial cells). True error: the
    gap-averaged solver against the closed form (4.13), its exact answer; the resolved solver
    against its finest run (it differs from the lubrication closed form by O((h/R)²))."""
    scene = _scene(SQUEEZE.format(h_end=h_end, evolution=str(evolution).lower()), tmp, "squeeze")
    analytic = _run(scene, tmp / "sq_analytic", "analytic", {})
    hs = [_run(scene, tmp / f"sq_hs_r{r:+d}", "hele-shaw", {"cell_size": 5e-3, "refine": r}) for r in refinements]
    res = [_run(scene, tmp / f"sq_res_r{r:+d}", "resolved", {"cells_gap": 10, "cell_size": 2e-3, "refine": r})
           for r in refinements]
    _estimates(hs)
    _estimates(res)
    _mark_errors([analytic] + hs, analytic, "closed form (4.13)")
    analytic.pop("is_reference", None)
    ok_res = [r for r in res if "out" in r]
    if ok_res:
        _mark_errors(res, ok_res[-1], f"finest resolved run (refine {ok_res[-1]['mesh']['refine']:+d})")
    return [analytic] + hs + res


def plate_study(tmp: Path, quick: bool, refinements) -> list[dict]:
    """The plate mould at refinements of 10 mm cells; true error against its finest run."""
    scene = _scene(PLATE, tmp, "plate")
    runs = [_run(scene, tmp / f"pl_hs_r{r:+d}", "hele-shaw", {"cell_size": 10e-3, "refine": r}) for r in refinements]
    _estimates(runs)
    ok = [r for r in runs if "out" in r]
    if ok:
        _mark_errors(runs, ok[-1], f"finest hele-shaw run (refine {ok[-1]['mesh']['refine']:+d})")
    for lvl in ("analytic", "resolved"):
        runs.append({"level": lvl, "mesh": {}, "error": "not applicable: " + (
            "no closed form for a plate mould" if lvl == "analytic" else "the resolved solver is axisymmetric only")})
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
        runs = res.get(key)
        if runs is None:
            continue
        refs = sorted({r["reference"] for r in runs if "reference" in r})
        lines += [f"## {title}", "", "True error against: " + "; ".join(refs) + ". Estimate: Richardson from "
                  "the next refinement (docs/accuracy.md), as `smcflow run --tolerance` makes it.", "",
                  "| level | mesh | wall time (s) | solve (s) | max force (kN) | force error | force estimate "
                  "| front error | front estimate |",
                  "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
        for r in runs:
            mesh = ", ".join(f"{k} = {v:g}" for k, v in r["mesh"].items()) or "—"
            if "error" in r:
                lines.append(f"| {r['level']} | {mesh} | {_fmt(r.get('wall_s'))} | | | {r['error']} | | | |")
            else:
                ref = " (reference)" if r.get("is_reference") else ""
                lines.append(f"| {r['level']} | {mesh} | {r['wall_s']:.2f} | {r['solve_s']:.2f} | "
                             f"{r['max_force_N'] / 1e3:.4g} | {_fmt(r.get('force_error'), '{:.2%}')}{ref} | "
                             f"{_fmt(r.get('force_estimate'), '{:.2%}')} | {_fmt(r.get('front_error'), '{:.2%}')} | "
                             f"{_fmt(r.get('front_estimate'), '{:.2%}')} |")
        lines.append("")
    if "compaction" in res:
        lines += ["## Compaction models (same stack, `smcflow compact`)", "",
                  "| model | Ψ | wall (s) | solver (s) | events | φ final | mean force (N) | Eq. (3.31) (N) | error |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in res["compaction"]:
            if "error" in r:
                lines.append(f"| {r['model']} | | {r['wall_s']:.1f} | | | | | | {r['error']} |")
            else:
                lines.append(f"| {r['model']} | {_fmt(r['psi'])} | {r['wall_s']:.1f} | {r['seconds']:.2f} | "
                             f"{r['events']} | {r['phi_final']:.3f} | {r['mean_force_N']:.4g} | {r['theory_N']:.4g} | "
                             f"{r['force_error']:.1%} |")
        lines.append("")
    if "stacks" in res:
        lines += ["## Mesostructure size for φ* (25 × 1 × 0.1 mm bundles, constant areal density, 3 seeds)", "",
                  "| N | L (mm) | median time (s) | φ* (stack height) | error | φ* (core layers) | error | 1/(αr) |",
                  "|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in res["stacks"]:
            lines.append(f"| {r['n']} | {r['size_m'] * 1e3:.0f} | {r['median_s']:.3f} | {r['phi_star']:.4f} | "
                         f"{r['error']:.1%} | {_fmt(r['phi_star_core'], '{:.4f}')} | "
                         f"{_fmt(r['error_core'], '{:.1%}')} | {r['phi_star_theory']:.4f} |")
    return "\n".join(lines) + "\n"


def pareto(res: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key in zip(axs, ("squeeze", "plate")):
        if key not in res:
            ax.set_visible(False)
            continue
        for lvl, mk in (("analytic", "*"), ("hele-shaw", "o"), ("resolved", "s")):
            pts = [(r["wall_s"], r["force_error"]) for r in res[key]
                   if r["level"] == lvl and "force_error" in r and not r.get("is_reference")
                   and r["force_error"] > 0]
            if pts:
                x, y = zip(*pts)
                line, = ax.loglog(x, y, mk + "-", label=f"{lvl}: true", ms=8)
                est = [(r["wall_s"], r["force_estimate"]) for r in res[key] if r["level"] == lvl
                       and r.get("force_estimate") and not r.get("is_reference")]
                if est:
                    xe, ye = zip(*est)
                    ax.loglog(xe, ye, mk + "--", mfc="none", color=line.get_color(), label=f"{lvl}: estimated", ms=8)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("force error, max |ΔF| / max F")
        ax.set_title({"squeeze": "radial squeeze, LF-SMC-30, evolving", "plate": "plate mould, 800 × 600 mm"}[key],
                     fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer meshes, shorter stroke")
    ap.add_argument("--h-end", type=float, default=None, help="final gap of the reference squeeze, m")
    ap.add_argument("--frozen", action="store_true",
                    help="freeze the mesostructure in the reference squeeze (default: friction with evolution)")
    ap.add_argument("--studies", default="squeeze,plate,compaction,stacks",
                    help="comma-separated studies to run (squeeze, plate, compaction, stacks)")
    ap.add_argument("--work", type=Path, default=Path("/tmp/smcflow-fidelity"), help="scratch folder")
    ap.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    ap.add_argument("--replot", type=Path, default=None, help="only redraw table and plot from a results JSON")
    a = ap.parse_args(argv)
    if a.replot:
        res = json.loads(a.replot.read_text())
        for key in ("squeeze", "plate"):       # mark the references of a JSON written before they were
            ok = [r for r in res.get(key, []) if "force_error" in r]
            for r in ok:
                r["is_reference"] = r["force_error"] == 0.0 and r is ok[-1] or r.get("is_reference", False)
        stem = a.replot.name.replace("fidelity_results", "").replace(".json", "")
        (a.replot.parent / f"fidelity_table{stem}.md").write_text(report(res, res["command"]))
        pareto(res, a.replot.parent / f"fidelity_pareto{stem}.png")
        return
    cmd = "python benchmarks/fidelity.py" + (" --quick" if a.quick else "") + \
        (f" --h-end {a.h_end}" if a.h_end else "") + (" --frozen" if a.frozen else "")
    a.work.mkdir(parents=True, exist_ok=True)
    a.out.mkdir(parents=True, exist_ok=True)
    h_end = a.h_end or (3.2e-3 if a.quick else 2.4e-3)
    refinements = (-1, 0) if a.quick else (-1, 0, 1)
    import os
    import platform

    res = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
           "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "command": cmd}
    studies = set(a.studies.split(","))
    res["squeeze_evolution"] = not a.frozen
    if "squeeze" in studies:
        print("squeeze study ...", flush=True)
        res["squeeze"] = squeeze_study(a.work, a.quick, h_end, refinements, not a.frozen)
    if "plate" in studies:
        print("plate study ...", flush=True)
        res["plate"] = plate_study(a.work, a.quick, refinements)
    if "compaction" in studies:
        print("compaction study ...", flush=True)
        res["compaction"] = compaction_study(150 if a.quick else 300, 0.2 if a.quick else 0.3)
    if "stacks" in studies:
        print("stack study ...", flush=True)
        res["stacks"] = stack_study([(250, 50e-3), (1000, 100e-3)] if a.quick
                                    else [(250, 50e-3), (1000, 100e-3), (4000, 200e-3), (4000, 125e-3),
                                          (8000, 125e-3)])
    suffix = ("_quick" if a.quick else "") + ("_frozen" if a.frozen else "")
    (a.out / f"fidelity_results{suffix}.json").write_text(json.dumps(res, indent=2, default=str))
    (a.out / f"fidelity_table{suffix}.md").write_text(report(res, cmd))
    pareto(res, a.out / f"fidelity_pareto{suffix}.png")
    print(report(res, cmd))
    print(f"reproduce: {cmd}")


if __name__ == "__main__":
    main()
