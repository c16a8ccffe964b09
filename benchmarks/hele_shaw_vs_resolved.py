"""Gap-averaged (smcHeleShawFoam) vs gap-resolved (smcSqueezeFoam) on one spreading radial squeeze.

The common squeeze (issue 7, item 3): a disc R0 = 50 mm of the shipped LF-SMC-30 card
(smcflow/data/materials/LF-SMC-30.toml, Table 4.2 means) between platens larger than the
charge, closing at 0.5 mm/s from h0 = 6.4 mm to 3.2 mm, so the charge spreads with a free front
to R = R0 √(h0/h) = 70.7 mm (Eq. (4.7)). Friction on, segregation transport off, three materials:

* ``Newtonian``: H K = 0 (Stefan's law);
* ``visco-friction, C = 0``: frozen mesostructure, μ# = H K ε0# (Eq. (4.12) with C = 0);
* ``visco-friction, evolving``: the card's C = 0.788, ε# = (ε0# − α r C ε)⁺ (Eqs. (5.3)–(5.4)),
  which falls to zero at ε ≈ 0.56 (h ≈ 3.6 mm): the friction term vanishes and p_seg drops.

Resolved: ``run_squeeze(spread=True)``, the axisymmetric wedge whose mesh spreads with the mean
flow, its rim being the free front (docs/model.md §1). Gap-averaged: a quarter disc in a square
quarter mould (two symmetry walls), fill fraction with a sharp front (docs/model_hele_shaw.md).

Compared, at a few gaps and over the whole stroke:

* platen force (both vs the closed form Eq. (4.12), :func:`smcflow.rheology.squeeze_force_analytic`);
* front radius: resolved = radius of the wetted moving platen √(A_wet/π) (the mesh rim);
  gap-averaged = √(A_contact/π) from the fill-fraction area (× 4 for the quarter);
* p_seg = (M + 1) e^(−M) (Eq. (5.2)): charge mean (resolved: volume mean; gap-averaged: contact
  area mean — equal for a disc of uniform thickness) and max, vs the closed form of a disc with
  M(r) = M0 (1 − r²/R²), M0 = p_m(0)/τ# (Eqs. (4.28), (5.1)): ⟨p_seg⟩ = [2 − (2 + M0) e^(−M0)]/M0;
* wall time of each solver, same machine, same process, one after the other.

Writes ``benchmarks/results/hele_shaw_vs_resolved.md`` (tables), ``.png`` (curves) and ``.json``.

Run: ``.venv/bin/python benchmarks/hele_shaw_vs_resolved.py [--cells-gap 20] [--steps 300] [--dx 2.5e-3]``
(about 90 s on 2 cores; ``--cells-gap 10 --steps 100``: 16 s; ``--cells-radial 80``: 3.5 min). The defaults are what the
resolved solver needs here: at 10 cells across the gap its force falls 2.4 % below Eq. (4.12) at
R/h = 22 (0.4 % at 20), and with 100 fixed steps the kink where ε# reaches 0 (h ≈ 3.64 mm,
evolving case) falls between its samples (5.1 % apart for one step; 1.9 % at 300 steps).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from smcflow.foam.hele_shaw import Charge, MouldScene, Press, read_field, run, time_names
from smcflow.rheology import default_card, squeeze_force_analytic
from smcflow.plane import rectangle, sector

R0, H0, H_END, SPEED = 0.05, 6.4e-3, 3.2e-3, 0.5e-3
RESULTS = Path(__file__).resolve().parent / "results"


def p_seg_disc(M0: float) -> float:
    """Area mean of p_seg = (M+1)e^(−M) (Eq. (5.2)) over a disc with M = M0 (1 − r²/R²)."""
    if M0 <= 1e-12:
        return 1.0
    return (2.0 - (2.0 + M0) * math.exp(-M0)) / M0


def closed_form_p_seg(card, R: float, h: float, eps_hash: float) -> float:
    """Disc mean of p_seg with M0 = p_m(0)/τ#, p_m(0) = 3 μ v R²/h³ (Eq. (4.28)), τ# = H K ε# v/h (4.11)."""
    tau = card.HK * eps_hash * SPEED / h
    if tau <= 0:
        return 0.0
    return p_seg_disc(3.0 * card.mu * SPEED * R**2 / h**3 / tau)


def eps_hash_at(card, h: float, evolution: bool) -> float:
    """ε# = (ε0# − α r C ε)⁺ with ε = ln(h0/h) (Eqs. (4.1), (5.4)); ε0# when frozen."""
    e0 = card.eps_hash
    if not evolution:
        return e0
    return max(e0 - card.alpha * card.r * card.C * math.log(H0 / h), 0.0)


def hele_shaw_scene(card, friction: str, h0: float, h_end: float, dx: float, n_writes: int = 8) -> MouldScene:
    """Quarter disc R0 in a square quarter mould 1.3 R_end wide (the walls through the centre are
    symmetry planes of the gap-averaged model)."""
    L = 1.3 * R0 * math.sqrt(h0 / h_end)
    return MouldScene(rectangle(0, 0, L, L, "quarter platen"),
                      (Charge(sector(0, 0, R0, 0, math.pi / 2, "quarter disc"), plies=1, ply_thickness=h0),),
                      Press.constant_speed(h0, h_end, SPEED), card, cell_size=dx, friction=friction,
                      n_writes=n_writes)


def run_hele_shaw(card, friction: str, h0: float, h_end: float, dx: float, out: Path) -> dict:
    """Gap-averaged run of the spreading disc; full-disc force, front radius, p_seg mean and max."""
    sc = hele_shaw_scene(card, friction, h0, h_end, dx)
    t0 = time.perf_counter()
    res = run(sc, out, progress=False, vtk=False, plots=False)
    wall = time.perf_counter() - t0
    h = res.history
    n = res.summary["n_cells"]
    gw, pmax = [], []
    for tn in time_names(res.case_dir)[1:]:
        a = read_field(res.case_dir, tn, "alpha.charge", n)
        ps = read_field(res.case_dir, tn, "pSeg", n)
        gw.append(h0 - SPEED * float(tn))
        pmax.append(float(ps[a > 0].max()) if np.any(a > 0) else float("nan"))
    return dict(gap=h["gap"], force=4 * h["force"], radius=np.sqrt(4 * h["contact_area"] / math.pi),
                p_seg_mean=h["p_seg_mean"], p_seg_max_gap=np.array(gw), p_seg_max=np.array(pmax),
                volume_error=float(res.summary["charge_volume_error"]), wall=wall, cells=int(n))


def run_resolved(card, friction_on: bool, evolution: bool, h0: float, h_end: float, cells_gap: int,
                 out: Path, steps: int = 100, cells_radial: int | None = None) -> dict:
    """Resolved run on the spreading mesh (rim = free front); force, front radius, p_seg mean and max."""
    from smcflow.foam.squeeze import FrictionSetup, SqueezeSetup, run_squeeze, squeeze_diagnostics
    fr = FrictionSetup.from_card(card, evolution=evolution, segregation=False) if friction_on else None
    s = SqueezeSetup(mu=card.mu, h0=h0, h_end=h_end, R0=R0, speed=SPEED, density=card.density, spread=True,
                     friction=fr, cells_gap=cells_gap, cells_radial=cells_radial, steps=steps, writes=1)
    t0 = time.perf_counter()
    r = run_squeeze(s, out, progress=False)
    wall = time.perf_counter() - t0
    d = squeeze_diagnostics(s, r.case_dir)
    return dict(gap=r.gap, force=r.force, diag_gap=np.array(d["gap_m"]), radius=np.array(d["front_radius_m"]),
                p_seg_mean=np.array(d["mean_p_seg"]) if fr else np.zeros(len(d["gap_m"])),
                p_seg_max=np.array(d["max_p_seg"]) if fr else np.zeros(len(d["gap_m"])),
                volume_error=float(d["charge_volume_drift"]), wall=wall, cells=int(s.cells_gap * s.n_radial))


def at_gaps(g_src: np.ndarray, y: np.ndarray, gaps: np.ndarray) -> np.ndarray:
    """Interpolate a history given on decreasing gaps at ``gaps``."""
    order = np.argsort(g_src)
    return np.interp(gaps, g_src[order], y[order])


def compare(card, label: str, friction: str, evolution: bool, cells_gap: int, dx: float, work: Path,
            gaps: np.ndarray, steps: int = 300, cells_radial: int | None = None) -> dict:
    """Both solvers on the common squeeze; a table of values at ``gaps`` and the whole curves."""
    friction_on = friction != "none"
    rs = run_resolved(card, friction_on, evolution, H0, H_END, cells_gap, work / f"res_{friction}_{evolution}",
                      steps=steps, cells_radial=cells_radial)
    hs = run_hele_shaw(card, friction, H0, H_END, dx, work / f"hs_{friction}_{evolution}")
    te, ge, Fe = squeeze_force_analytic(card, H0, R0, H_END, SPEED, evolution=evolution)
    rows = []
    for g in gaps:
        R_a = R0 * math.sqrt(H0 / g)
        eh = eps_hash_at(card, g, evolution) if friction_on else 0.0
        rows.append(dict(
            gap=float(g), F_closed=float(at_gaps(ge, Fe, np.array([g]))[0]),
            F_hs=float(at_gaps(hs["gap"], hs["force"], np.array([g]))[0]),
            F_res=float(at_gaps(rs["gap"], rs["force"], np.array([g]))[0]),
            R_closed=R_a, R_hs=float(at_gaps(hs["gap"], hs["radius"], np.array([g]))[0]),
            R_res=float(at_gaps(rs["diag_gap"], rs["radius"], np.array([g]))[0]),
            ps_closed=closed_form_p_seg(card, R_a, g, eh) if friction_on else 0.0,
            ps_hs=float(at_gaps(hs["gap"], hs["p_seg_mean"], np.array([g]))[0]),
            ps_res=float(at_gaps(rs["diag_gap"], rs["p_seg_mean"], np.array([g]))[0]),
            psmax_res=float(at_gaps(rs["diag_gap"], rs["p_seg_max"], np.array([g]))[0]),
        ))
    # whole-stroke agreement, after the first 5 % of the stroke (start-up of the gap-averaged front)
    gg = np.linspace(H0 - 0.05 * (H0 - H_END), H_END + 0.01 * (H0 - H_END), 200)
    F_ratio = at_gaps(hs["gap"], hs["force"], gg) / at_gaps(rs["gap"], rs["force"], gg)
    R_ratio = at_gaps(hs["gap"], hs["radius"], gg) / at_gaps(rs["diag_gap"], rs["radius"], gg)
    ps_diff = at_gaps(hs["gap"], hs["p_seg_mean"], gg) - at_gaps(rs["diag_gap"], rs["p_seg_mean"], gg)
    psmax_res_w = at_gaps(rs["diag_gap"], rs["p_seg_max"], hs["p_seg_max_gap"])
    return dict(label=label, friction=friction, evolution=evolution, rows=rows, hs=hs, rs=rs,
                closed=(ge, Fe), max_force_dev=float(np.abs(F_ratio - 1).max()),
                max_radius_dev=float(np.abs(R_ratio - 1).max()), max_p_seg_mean_diff=float(np.abs(ps_diff).max()),
                max_p_seg_max_diff=float(np.nanmax(np.abs(hs["p_seg_max"] - psmax_res_w))) if friction_on else 0.0)


def markdown(results: list[dict], cells_gap: int, dx: float, steps: int, cells_radial: int | None = None) -> str:
    card = default_card()
    out = ["# Gap-averaged vs resolved solver on a spreading radial squeeze",
           "",
           f"Generated by `benchmarks/hele_shaw_vs_resolved.py --cells-gap {cells_gap} --steps {steps} --dx {dx:g}"
           + (f" --cells-radial {cells_radial}" if cells_radial else "") + "`. "
           f"Disc R0 = {R0 * 1e3:.0f} mm of {card.name} (μ = {card.mu:g} Pa·s, H·K = {card.HK:.4g} Pa·s, "
           f"ε0# = {card.eps_hash:.2f}, α r = {card.alpha * card.r:.2f}, C = {card.C}), "
           f"h {H0 * 1e3:.1f} → {H_END * 1e3:.1f} mm at {SPEED * 1e3:.1f} mm/s, platens larger than the "
           "charge (free front in both solvers), segregation transport off. "
           "Resolved: smcSqueezeFoam, axisymmetric wedge, spreading mesh (rim = front), "
           f"{cells_gap} cells across the gap, {results[0]['rs']['cells'] // cells_gap} along the radius, {steps} fixed steps. Gap-averaged: smcHeleShawFoam, quarter disc, {dx * 1e3:g} mm cells.",
           "",
           "F: platen force (closed form = Eq. (4.12) with R = R0√(h0/h), (4.7)); R: front radius "
           "(resolved: wetted platen √(A/π); gap-averaged: fill-fraction contact area √(4A/π)); "
           "⟨p_seg⟩: charge mean of Eq. (5.2) (closed form: disc with M = M0(1 − r²/R²)); "
           "max p_seg (resolved, per step).", ""]
    for c in results:
        out += [f"## {c['label']}", "",
                "| gap mm | F (4.12) N | F gap-avg N | F resolved N | avg/res | R (4.7) mm | R gap-avg mm "
                "| R resolved mm | ⟨p_seg⟩ closed | ⟨p_seg⟩ gap-avg | ⟨p_seg⟩ resolved | max p_seg resolved |",
                "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in c["rows"]:
            out.append(f"| {r['gap'] * 1e3:.3f} | {r['F_closed']:.1f} | {r['F_hs']:.1f} | {r['F_res']:.1f} | "
                       f"{r['F_hs'] / r['F_res']:.4f} | {r['R_closed'] * 1e3:.2f} | {r['R_hs'] * 1e3:.2f} | "
                       f"{r['R_res'] * 1e3:.2f} | {r['ps_closed']:.4f} | {r['ps_hs']:.4f} | {r['ps_res']:.4f} | "
                       f"{r['psmax_res']:.4f} |")
        out += ["", f"Over the stroke (after its first 5 %): max |F_avg/F_res − 1| = {c['max_force_dev']:.4f}, "
                f"max |R_avg/R_res − 1| = {c['max_radius_dev']:.4f}, max |Δ⟨p_seg⟩| = {c['max_p_seg_mean_diff']:.4f}, "
                f"max |Δ max p_seg| (at the gap-averaged write times) = {c['max_p_seg_max_diff']:.4f}; "
                f"charge volume error: gap-averaged {c['hs']['volume_error']:.1e}, "
                f"resolved {c['rs']['volume_error']:.1e}.", ""]
    out += ["## Wall time", "",
            "Same machine (2 cores), same process, one after the other, serial; includes case writing, "
            "meshing and reading the results.", "",
            "| case | gap-averaged s | cells | resolved s | cells | resolved / gap-averaged |",
            "|---|---:|---:|---:|---:|---:|"]
    for c in results:
        out.append(f"| {c['label']} | {c['hs']['wall']:.2f} | {c['hs']['cells']} | {c['rs']['wall']:.2f} | "
                   f"{c['rs']['cells']} | {c['rs']['wall'] / c['hs']['wall']:.2f} |")
    walls_h = [c["hs"]["wall"] for c in results]
    walls_r = [c["rs"]["wall"] for c in results]
    out += ["", f"Median wall time: gap-averaged {np.median(walls_h):.2f} s, resolved {np.median(walls_r):.2f} s "
            f"(ratio of medians {np.median(walls_r) / np.median(walls_h):.2f}). The resolved case is an "
            "axisymmetric wedge (one cell around): its cost does not grow with the part's planar extent, "
            "the gap-averaged one does — the gap-averaged level is the one that also runs non-axisymmetric "
            "moulds (benchmarks/hele_shaw_plate.py).", ""]
    return "\n".join(out)


def plot(results: list[dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(results), 4, figsize=(18, 3.6 * len(results)), squeeze=False)
    for row, c in zip(axes, results):
        hs, rs = c["hs"], c["rs"]
        ge, Fe = c["closed"]
        ax = row[0]
        ax.plot(ge * 1e3, Fe / 1e3, "k:", label="Eq. (4.12)")
        ax.plot(rs["gap"] * 1e3, rs["force"] / 1e3, "C0-", label="resolved")
        ax.plot(hs["gap"] * 1e3, hs["force"] / 1e3, "C1--", label="gap-averaged")
        ax.set_ylabel("platen force (kN)")
        ax.set_title(c["label"])
        ax = row[1]
        ax.plot(ge * 1e3, R0 * np.sqrt(H0 / ge) * 1e3, "k:", label="Eq. (4.7)")
        ax.plot(rs["diag_gap"] * 1e3, rs["radius"] * 1e3, "C0-", label="resolved (mesh rim)")
        ax.plot(hs["gap"] * 1e3, hs["radius"] * 1e3, "C1--", label="gap-averaged (fill area)")
        ax.set_ylabel("front radius (mm)")
        ax = row[2]
        ax.plot(rs["diag_gap"] * 1e3, rs["p_seg_mean"], "C0-", label="resolved mean")
        ax.plot(hs["gap"] * 1e3, hs["p_seg_mean"], "C1--", label="gap-averaged mean")
        ax.plot(rs["diag_gap"] * 1e3, rs["p_seg_max"], "C0:", label="resolved max")
        ax.plot(hs["p_seg_max_gap"] * 1e3, hs["p_seg_max"], "C1o", ms=4, label="gap-averaged max")
        ax.set_ylabel("p_seg (Eq. 5.2)")
        ax.set_ylim(-0.05, 1.05)
        ax = row[3]
        gg = np.linspace(H0 - 0.05 * (H0 - H_END), H_END + 0.01 * (H0 - H_END), 400)
        F_c = at_gaps(ge, Fe, gg)
        F_r, F_h = at_gaps(rs["gap"], rs["force"], gg), at_gaps(hs["gap"], hs["force"], gg)
        ax.plot(gg * 1e3, 100 * (F_h / F_r - 1), "k-", label="gap-averaged / resolved − 1")
        ax.plot(gg * 1e3, 100 * (F_r / F_c - 1), "C0-", lw=0.8, label="resolved / Eq. (4.12) − 1")
        ax.plot(gg * 1e3, 100 * (F_h / F_c - 1), "C1--", lw=0.8, label="gap-averaged / Eq. (4.12) − 1")
        ax.axhspan(-5, 5, color="0.9", zorder=0)
        ax.set_ylim(-6, 6)
        ax.set_ylabel("force deviation (%)")
        for ax in row:
            ax.set_xlabel("gap (mm)")
            ax.invert_xaxis()
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells-gap", type=int, default=20, help="resolved solver: cells across the gap")
    ap.add_argument("--steps", type=int, default=300, help="resolved solver: fixed time steps of the stroke")
    ap.add_argument("--cells-radial", type=int, default=None,
                    help="resolved solver: cells along the radius (default: cells about 4 gap cells long)")
    ap.add_argument("--dx", type=float, default=2.5e-3, help="gap-averaged solver: cell size, m")
    ap.add_argument("--out", default=None, help="work folder (default: a temporary one)")
    ap.add_argument("--results", default=str(RESULTS), help="folder of the .md/.png/.json results")
    args = ap.parse_args()
    work = Path(args.out or tempfile.mkdtemp(prefix="hs_vs_resolved_"))
    base = default_card()
    cases = [("Newtonian (H K = 0)", dataclasses.replace(base, HK=0.0), "none", False),
             ("visco-friction, frozen mesostructure (C = 0)", dataclasses.replace(base, C=0.0), "evolving", False),
             (f"visco-friction, evolving (C = {base.C})", base, "evolving", True)]
    gaps = np.array([6.0, 5.5, 5.0, 4.5, 4.0, 3.8, 3.6, 3.4, 3.25]) * 1e-3
    results = []
    for label, card, friction, evolution in cases:
        print(f"=== {label}", flush=True)
        c = compare(card, label, friction, evolution, args.cells_gap, args.dx, work, gaps, args.steps,
                    args.cells_radial)
        print(f"  max |F_avg/F_res - 1| = {c['max_force_dev']:.4f}, max |R_avg/R_res - 1| = {c['max_radius_dev']:.4f}, "
              f"max |d<p_seg>| = {c['max_p_seg_mean_diff']:.4f}, max |d max p_seg| = {c['max_p_seg_max_diff']:.4f}; "
              f"wall gap-averaged {c['hs']['wall']:.2f} s, resolved {c['rs']['wall']:.2f} s", flush=True)
        results.append(c)
    res_dir = Path(args.results)
    res_dir.mkdir(parents=True, exist_ok=True)
    md = markdown(results, args.cells_gap, args.dx, args.steps, args.cells_radial)
    (res_dir / "hele_shaw_vs_resolved.md").write_text(md)
    plot(results, res_dir / "hele_shaw_vs_resolved.png")
    (res_dir / "hele_shaw_vs_resolved.json").write_text(json.dumps([
        {k: c[k] for k in ("label", "friction", "evolution", "rows", "max_force_dev", "max_radius_dev",
                           "max_p_seg_mean_diff", "max_p_seg_max_diff")}
        | {"wall_gap_averaged_s": c["hs"]["wall"], "wall_resolved_s": c["rs"]["wall"],
           "cells_gap_averaged": c["hs"]["cells"], "cells_resolved": c["rs"]["cells"]} for c in results], indent=1))
    print(md)
    worst = max(c["max_force_dev"] for c in results)
    print(f"\nlargest |F gap-averaged / F resolved - 1| over the stroke = {worst:.4f} (issue 7 asks < 0.05)")


if __name__ == "__main__":
    main()
