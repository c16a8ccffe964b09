"""Gap-averaged (smcHeleShawFoam) vs gap-resolved (smcSqueezeFoam) on one radial squeeze, side by side.

The common case: a disc R0 = 50 mm of the shipped LF-SMC-30 card between platens closing at
1 mm/s from h0 = 6 mm, once Newtonian (H K = 0: Stefan's law) and once with the visco-friction
model with a frozen mesostructure (C = 0 in both solvers, so that the comparison does not depend
on how each one evolves ε#). Two modes:

* default, ``--mode filled``: the charge fills the platens (R = R0 for the whole stroke, the
  material leaves at the rim; the resolved solver's fast mode, no free front). The gap-averaged
  model is quasi-static, so its force at a state (R0, h, ḣ) is obtained from a run that starts at
  that state (a disc of radius R0 and thickness h): one short run per compared gap.
* ``--mode spreading``: the charge spreads with a free front in both solvers, R = R0 √(h0/h)
  (Eq. (4.7)); compares force and front radius over the stroke (the resolved VoF run is slow).

The table gives, at a few gaps, the force of the closed form (Eq. (4.12)), of each solver, their
ratio, the front radius, and the platen-averaged p_seg of the gap-averaged run vs its closed form
for a disc: with M(r) = p_v(r)/τ# = M0 (1 − r²/R²) (Eqs. (4.28), (5.1)), the area mean of (5.2) is
⟨p_seg⟩ = [2 − (2 + M0) e^(−M0)] / M0. Then the wall time of each solver, same machine, same
process, one after the other.

Run: ``.venv/bin/python benchmarks/hele_shaw_vs_resolved.py [--mode filled|spreading] [--h-end 3e-3]``
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from smcflow.foam.hele_shaw import Charge, MouldScene, Press, run
from smcflow.rheology import default_card
from smcflow.scenes.outline import rectangle, sector

R0, H0, SPEED = 0.05, 6e-3, 1e-3


def p_seg_disc(M0: float) -> float:
    """Area mean of p_seg = (M+1)e^(−M) (Eq. (5.2)) over a disc with M = M0 (1 − r²/R²)."""
    if M0 <= 0:
        return 1.0
    return (2.0 - (2.0 + M0) * math.exp(-M0)) / M0


def _disc_scene(card, friction, r0, h_start, h_end, dx):
    L = 1.3 * r0 * math.sqrt(h_start / h_end)
    return MouldScene(rectangle(0, 0, L, L, "quarter"),
                      (Charge(sector(0, 0, r0, 0, math.pi / 2, "quarter disc"), plies=1, ply_thickness=h_start),),
                      Press.constant_speed(h_start, h_end, SPEED), card, cell_size=dx, friction=friction, n_writes=1)


def run_hele_shaw(card, friction, h_end, dx, out):
    """Spreading disc over the whole stroke (quarter model, force × 4)."""
    t0 = time.perf_counter()
    res = run(_disc_scene(card, friction, R0, H0, h_end, dx), out, progress=False, vtk=False, plots=False)
    wall = time.perf_counter() - t0
    h = res.history
    return dict(time=h["time"], gap=h["gap"], force=4 * h["force"], radius=np.sqrt(4 * h["contact_area"] / np.pi),
                p_seg=h["p_seg_mean"], wall=wall, cells=res.summary["n_cells"])


def hele_shaw_states(card, friction, gaps, dx, out):
    """Quasi-static force of a disc of radius R0 at each gap (a short run starting there)."""
    F, ps = [], []
    t0 = time.perf_counter()
    cells = 0
    for k, g in enumerate(gaps):
        res = run(_disc_scene(card, friction, R0, g, 0.99 * g, dx), out / f"state{k}", progress=False,
                  vtk=False, plots=False)
        F.append(4 * res.history["force"][0])
        ps.append(res.history["p_seg_mean"][0])
        cells = res.summary["n_cells"]
    return dict(force=np.array(F), p_seg=np.array(ps), wall=time.perf_counter() - t0, cells=cells)


def resolved_front_radius(case: Path) -> float:
    """α = 1/2 crossing of alpha.charge along r on the cells nearest the mid-plane."""
    from smcflow.foam.results import read_fields
    m = read_fields(case, "latest")
    cells = np.concatenate([c.data for c in m.cells])
    centres = m.points[cells].mean(axis=1)
    alpha = np.concatenate(m.cell_data["alpha.charge"])
    r = np.hypot(centres[:, 0], centres[:, 1])
    z = centres[:, 2]
    zl = np.unique(np.round(z, 9))
    zmid = zl[np.argmin(np.abs(zl - 0.5 * (zl.min() + zl.max())))]
    sel = np.abs(np.round(z, 9) - zmid) < 1e-9
    order = np.argsort(r[sel])
    rr, aa = r[sel][order], alpha[sel][order]
    k = np.nonzero(aa >= 0.5)[0]
    if len(k) == 0 or k[-1] + 1 >= len(rr):
        return float("nan")
    k = k[-1]
    return float(rr[k] + (aa[k] - 0.5) / max(aa[k] - aa[k + 1], 1e-12) * (rr[k + 1] - rr[k]))


def run_resolved(card, friction_on, h_end, cells_gap, out, spreading):
    from smcflow.foam.squeeze import FrictionSetup, SqueezeSetup, run_squeeze
    fr = FrictionSetup.from_card(card, evolution=False) if friction_on else None
    R_end = R0 * math.sqrt(H0 / h_end)
    s = SqueezeSetup(mu=card.mu, h0=H0, h_end=h_end, R0=R0, speed=SPEED,
                     platen_radius=1.3 * R_end if spreading else None, friction=fr, cells_gap=cells_gap, writes=1)
    t0 = time.perf_counter()
    r = run_squeeze(s, out, progress=True)
    wall = time.perf_counter() - t0
    radius = float("nan")
    if spreading:
        try:
            radius = resolved_front_radius(Path(r.case_dir))
        except Exception as e:  # the force comparison stays usable without the field reader
            print(f"  (resolved front radius not read: {e})")
    return dict(time=r.time, gap=r.gap, force=r.force, radius_end=radius, wall=wall,
                cells=s.cells_gap * s.n_radial)


def closed_form_force(card, R, g):
    """Eq. (4.12) with μ# = H K ε0# (C = 0): F = π R² [(3/2)(R/h)² μ ε̇ + μ# ε̇], ε̇ = v/h."""
    e = SPEED / g
    return math.pi * R**2 * (1.5 * (R / g) ** 2 * card.mu * e + card.HK * card.eps_hash * e)


def closed_form_p_seg(card, friction, R, g):
    if friction == "none":
        return 0.0
    tau = card.HK * card.eps_hash * SPEED / g
    return p_seg_disc(3 * card.mu * SPEED * R**2 / g**3 / tau)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mode", choices=["filled", "spreading"], default="filled")
    ap.add_argument("--h-end", type=float, default=3e-3, help="final gap, m")
    ap.add_argument("--cells-gap", type=int, default=10, help="resolved solver: cells across the gap")
    ap.add_argument("--dx", type=float, default=2.5e-3, help="gap-averaged solver: cell size, m")
    ap.add_argument("--out", default=None, help="work folder (default: a temporary one)")
    args = ap.parse_args()
    work = Path(args.out or tempfile.mkdtemp(prefix="hs_vs_resolved_"))
    base = default_card()
    cases = [("Newtonian", dataclasses.replace(base, HK=0.0), "none", False),
             ("visco-friction (C = 0)", dataclasses.replace(base, C=0.0), "evolving", True)]
    spreading = args.mode == "spreading"
    gaps = np.linspace(H0 - 0.1 * (H0 - args.h_end), args.h_end + 0.05 * (H0 - args.h_end), 5)
    walls, worst = [], 0.0
    for label, card, friction, fr_on in cases:
        print(f"\n=== {label} ({args.mode}): R0 = {R0 * 1e3:.0f} mm, h {H0 * 1e3:.1f} -> {args.h_end * 1e3:.2f} mm "
              f"at {SPEED * 1e3:.1f} mm/s, mu = {card.mu:.0f} Pa s, HK = {card.HK:.4g} Pa s")
        rs = run_resolved(card, fr_on, args.h_end, args.cells_gap, work / f"resolved_{friction}", spreading)
        if spreading:
            hs = run_hele_shaw(card, friction, args.h_end, args.dx, work / f"hs_{friction}")
            t = (H0 - gaps) / SPEED
            F_h = np.interp(t, hs["time"], hs["force"])
            R_h = np.interp(t, hs["time"], hs["radius"])
            ps_h = np.interp(t, hs["time"], hs["p_seg"])
            R_a = R0 * np.sqrt(H0 / gaps)
        else:
            hs = hele_shaw_states(card, friction, gaps, args.dx, work / f"hs_{friction}")
            F_h, ps_h = hs["force"], hs["p_seg"]
            R_h = np.full_like(gaps, R0)
            R_a = R_h
            t = (H0 - gaps) / SPEED
        F_r = np.interp(t, rs["time"], rs["force"])
        print(f"{'gap mm':>7s} {'F (4.12) N':>11s} {'F gap-avg':>10s} {'F resolved':>11s} {'avg/res':>8s} "
              f"{'R (4.7) mm':>10s} {'R avg mm':>9s} {'<p_seg>':>8s} {'closed':>8s}")
        for k, g in enumerate(gaps):
            F_a = closed_form_force(card, R_a[k], g)
            worst = max(worst, abs(F_h[k] / F_r[k] - 1))
            print(f"{g * 1e3:7.3f} {F_a:11.1f} {F_h[k]:10.1f} {F_r[k]:11.1f} {F_h[k] / F_r[k]:8.4f} "
                  f"{R_a[k] * 1e3:10.2f} {R_h[k] * 1e3:9.2f} {ps_h[k]:8.4f} "
                  f"{closed_form_p_seg(card, friction, R_a[k], g):8.4f}")
        if spreading:
            print(f"resolved front radius at the end (mid-plane α = 1/2): {rs['radius_end'] * 1e3:.2f} mm "
                  f"(Eq. (4.7): {R0 * math.sqrt(H0 / args.h_end) * 1e3:.2f} mm)")
        walls.append((label, hs["wall"], hs["cells"], rs["wall"], rs["cells"]))
    print(f"\nlargest |F gap-averaged / F resolved - 1| = {worst:.4f} (issue 7 asks < 0.05)")
    print("\nWall time (s), same machine, same process, one after the other"
          + (" (gap-averaged: the 5 quasi-static states)" if not spreading else "") + ":")
    print(f"{'case':26s} {'gap-averaged':>13s} {'cells':>6s} {'resolved':>10s} {'cells':>6s} {'ratio':>8s}")
    for label, wh, ch, wr, cr in walls:
        print(f"{label:26s} {wh:13.2f} {ch:6d} {wr:10.2f} {cr:6d} {wr / wh:8.1f}")


if __name__ == "__main__":
    main()
