"""Segregation on vs off, field by field: the force difference is the fibres' accumulation under one law.

Issue 13 asks that, for the shipped card, the platen-force difference between a resolved squeeze
with segregation on and one with it off be explained field by field by the fibre accumulation
(φ, ε#) under the same friction law. This script runs the shipped LF-SMC-30 card
(``smcflow/data/materials/LF-SMC-30.toml``, Table 4.2 means) through smcSqueezeFoam at the defaults
of ``smcflow squeeze --fidelity resolved`` (spreading mesh, 20 cells across the gap, 40 steps)
from 6.4 to 4.0 mm at 0.5 mm/s, R0 = 51.3 mm, with ``--segregation`` and ``--no-segregation``,
and at every written time:

1. **recomputes each run's platen force from its own written fields** with the one law of
   :mod:`smcflow.rheology.evolution` (docs/model.md §8): in every cell touching the moving platen
   ε0# = (φ α r/α_c − 1)⁺ (4.1) from the written bundle fraction φ, κ = α r C − ε0#,
   ε# = (ε0# − κ ε)⁺ e^(−ε), τ# = α_c H K ε# ε̇ (4.10) with ε = ln(h0/h), ε̇ = v/h; then
   F = Σ_platen faces (p + τ#) A / (wedge fraction) (docs/model.md §2: the platen carries the
   matrix pressure p_m = p + τ#; p and τ# are zero-gradient on the platen). It is compared with
   the solver's written ε#, τ# and with its ``forces`` function object;
2. **decomposes ΔF = F_on − F_off** by putting one field of the on run at a time into the off
   run: ΔF_φ = F(φ_on, p_off) − F(φ_off, p_off) (fibre accumulation through the law: it changes
   ε0#, hence ε# and τ#), split into the platen cells where φ rose (accumulation) and fell
   (depletion at the spread front, where the network lets go); ΔF_p = F(φ_on, p_on) − F(φ_on, p_off)
   (viscous pressure); ΔF_visc, the difference of the solver's viscous parts; and the remainder
   ΔF − ΔF_φ − ΔF_p − ΔF_visc against the solver's own forces (zero if 1. closes). ε# is linear in
   φ wherever the network holds, so the first-order term H K ε̇ α r (1 + ε) e^(−ε) Σ Δφ A / w is
   printed too: it differs from ΔF_φ by the clipping (·)⁺ where φ fell;
3. plots force (kN) vs gap (mm) for both runs with the recomputed points, and φ and ε# vs
   radius (mm) in the platen layer and the mid-plane at the end of the stroke.

Writes ``benchmarks/results/segregation_fields.{md,json,png}``.

Run: ``PYTHONPATH=. .venv/bin/python benchmarks/segregation_fields.py [--cells-gap 20] [--steps 40]
[--h-end 4.0e-3]`` (about 1 min on 2 cores).

Field names are in :data:`FIELDS` (one place: the solver may rename them).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import re
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from smcflow.foam.squeeze import (FrictionSetup, SqueezeSetup, read_internal_field, run_squeeze,  # noqa: E402
                                  write_times)
from smcflow.rheology import MaterialCard  # noqa: E402
from smcflow.rheology.descriptors import eps_hash as eps_hash_4_1  # noqa: E402
from smcflow.rheology.evolution import kappa_from_C, network_strain  # noqa: E402

#: Written fields of smcSqueezeFoam read here (one place, so a renaming is one edit).
FIELDS = {"phi": "phiFibre",          # bundle volume fraction per cell volume
          "alpha": "alpha.charge",    # charge fraction of the cell (1 in the spreading mesh)
          "eps": "eps",               # logarithmic strain since contact
          "eps_hash": "epsHash",      # network strain
          "tau": "tauHash",           # friction stress of the mixture, α_c τ#
          "p": "p"}                   # viscous pressure p = p_m − τ#
PLATEN = "top"                        # the moving platen (the forces function object's patch)
CARD = ROOT / "smcflow" / "data" / "materials" / "LF-SMC-30.toml"
RESULTS = ROOT / "benchmarks" / "results"


# --------------------------------------------------------------------------- OpenFOAM ascii lists

def _foam_list(path: Path) -> list[str]:
    """Entries of an ascii OpenFOAM list file (points, faces, owner): one string per entry."""
    text = path.read_text()
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    body = text[text.index("}", text.index("FoamFile")) + 1:]
    m = re.search(r"(\d+)\s*\(", body)
    n = int(m.group(1))
    inner = body[m.end():body.rindex(")")]
    if path.name == "faces":
        items = re.findall(r"\d+\s*\(([^)]*)\)", inner)
    elif path.name == "points":
        items = re.findall(r"\(([^)]*)\)", inner)
    else:
        items = inner.split()
    if len(items) != n:
        raise ValueError(f"{path}: expected {n} entries, read {len(items)}")
    return items


def _patch_range(case: Path, patch: str) -> tuple[int, int]:
    text = (case / "constant" / "polyMesh" / "boundary").read_text()
    m = re.search(rf"\b{patch}\s*\{{([^}}]*)\}}", text)
    start = int(re.search(r"startFace\s+(\d+)", m.group(1)).group(1))
    n = int(re.search(r"nFaces\s+(\d+)", m.group(1)).group(1))
    return start, n


@dataclasses.dataclass(frozen=True)
class Mesh:
    """What the decomposition needs of the wedge at one time: platen faces and cell positions."""

    platen_cells: np.ndarray      # owner cell of each platen face
    platen_area: np.ndarray       # z component of each platen face's area vector, m²
    platen_radius: np.ndarray     # radius of each platen face centre, m
    cell_centres: np.ndarray      # (n_cells, 3), mean of the cell's face centres, m


def read_mesh(case: Path, t: float) -> Mesh:
    """The mesh at write time ``t`` (the spreading mesh writes its points at every time)."""
    case = Path(case)
    tdir = next(d for d in case.iterdir() if d.is_dir() and _is_time(d.name, t))
    pfile = tdir / "polyMesh" / "points"
    if not pfile.is_file():
        pfile = case / "constant" / "polyMesh" / "points"
    pts = np.array([[float(v) for v in s.split()] for s in _foam_list(pfile)])
    faces = [np.array(s.split(), int) for s in _foam_list(case / "constant" / "polyMesh" / "faces")]
    owner = np.array(_foam_list(case / "constant" / "polyMesh" / "owner"), int)
    neigh = np.array(_foam_list(case / "constant" / "polyMesh" / "neighbour"), int)
    # face centres and area vectors (triangle fan about the vertex mean: exact for planar faces)
    fc = np.array([pts[f].mean(axis=0) for f in faces])
    sf = np.array([0.5 * sum(np.cross(pts[f[k]] - c, pts[f[(k + 1) % len(f)]] - c) for k in range(len(f)))
                   for f, c in zip(faces, fc)])
    n_cells = owner.max() + 1
    acc = np.zeros((n_cells, 3))
    cnt = np.zeros(n_cells)
    np.add.at(acc, owner, fc)
    np.add.at(cnt, owner, 1)
    np.add.at(acc, neigh, fc[:len(neigh)])
    np.add.at(cnt, neigh, 1)
    start, n = _patch_range(case, PLATEN)
    sel = slice(start, start + n)
    return Mesh(platen_cells=owner[sel], platen_area=np.abs(sf[sel, 2]),
                platen_radius=np.hypot(fc[sel, 0], fc[sel, 1]), cell_centres=acc / cnt[:, None])


def _is_time(name: str, t: float) -> bool:
    try:
        return abs(float(name) - t) <= 1e-9 * max(1.0, abs(t))
    except ValueError:
        return False


# --------------------------------------------------------------------------- the law on the fields

def read_state(case: Path, t: float) -> dict[str, np.ndarray]:
    """The written fields of :data:`FIELDS` at ``t`` (full precision), uniform ones broadcast."""
    raw = {k: read_internal_field(case, t, name) for k, name in FIELDS.items()}
    n = max(len(v) for v in raw.values())
    return {k: (np.full(n, v[0]) if len(v) == 1 else v) for k, v in raw.items()}


def law(card: MaterialCard, phi: np.ndarray, alpha_c: np.ndarray, eps: np.ndarray,
        eps_dot: float) -> tuple[np.ndarray, np.ndarray]:
    """ε# and the mixture's τ# = α_c H K ε# ε̇ of a cell from its bundle fraction φ (docs/model.md §8).

    The charge's own bundle fraction is φ/α_c; ε0# = (φ α r/α_c − 1)⁺ (4.1), κ = α r C − ε0#,
    ε# = (ε0# − κ ε)⁺ e^(−ε) (:func:`smcflow.rheology.evolution.network_strain`).
    """
    contact = alpha_c > 1e-3
    phi_c = np.where(contact, phi / np.maximum(alpha_c, 1e-3), 0.0)
    e0 = eps_hash_4_1(phi_c, card.r, card.alpha)
    kappa = kappa_from_C(card.C, card.alpha * card.r, e0)
    eh = np.where(contact, network_strain(eps, e0, kappa), 0.0)
    return eh, alpha_c * card.HK * eh * eps_dot


def platen_force(mesh: Mesh, p: np.ndarray, tau: np.ndarray, wedge_fraction: float) -> float:
    """F = Σ_platen (p + τ#) A_z / w: the matrix pressure p_m = p + τ# of the platen cells (N)."""
    c = mesh.platen_cells
    return float(np.sum((p[c] + tau[c]) * mesh.platen_area) / wedge_fraction)


def solver_forces_at(case: Path, t: float, wedge_fraction: float) -> tuple[float, float]:
    """The solver's own platen force at ``t`` (``forces`` function object on the platen), full disc:
    (pressure part ∫ pPlaten dA, viscous part), N. The viscous z part is the discrete normal viscous
    stress μ ∂w/∂z of the affine platen motion (≈ μ ε̇ A, 1e-4 of F here), the same in both runs."""
    from smcflow.foam.results import read_forces

    hist = read_forces(case, "forces")
    i = int(np.argmin(np.abs(hist.time - t)))
    if abs(hist.time[i] - t) > 1e-9 * max(1.0, t):
        raise ValueError(f"no force sample at t = {t} in {case}")
    return float(hist.pressure[i, 2] / wedge_fraction), float(hist.viscous[i, 2] / wedge_fraction)


def analyse(card: MaterialCard, setup: SqueezeSetup, case_off: Path, case_on: Path) -> list[dict]:
    """Recomputation and decomposition at every write time (see the module docstring)."""
    case_off, case_on = Path(case_off), Path(case_on)
    w = setup.wedge_fraction
    v, h0 = setup.speed, setup.h0
    ar = card.alpha * card.r
    rows = []
    for t in write_times(case_on):
        h = h0 - v * t
        eps_dot = v / h
        mesh = read_mesh(case_on, t)
        c, A = mesh.platen_cells, mesh.platen_area
        row = {"t_s": t, "gap_m": h}
        st, tau = {}, {}
        for tag, case in (("off", case_off), ("on", case_on)):
            s = st[tag] = read_state(case, t)
            eh, tau[tag] = law(card, s["phi"], s["alpha"], s["eps"], eps_dot)
            row[f"eps_hash_law_err_{tag}"] = float(np.max(np.abs(eh[c] - s["eps_hash"][c])) / np.max(s["eps_hash"][c]))
            row[f"tau_law_err_{tag}"] = float(np.max(np.abs(tau[tag][c] - s["tau"][c])) / np.max(s["tau"][c]))
            row[f"F_fields_{tag}_N"] = platen_force(mesh, s["p"], tau[tag], w)
            fp, fv = solver_forces_at(case, t, w)
            row[f"F_solver_pressure_{tag}_N"], row[f"F_solver_viscous_{tag}_N"] = fp, fv
            row[f"F_solver_{tag}_N"] = fp + fv
        F_00 = platen_force(mesh, st["off"]["p"], tau["off"], w)      # the off run
        F_10 = platen_force(mesh, st["off"]["p"], tau["on"], w)       # φ of the on run, p of the off run
        F_11 = platen_force(mesh, st["on"]["p"], tau["on"], w)        # the on run
        dtau = (tau["on"] - tau["off"])[c]
        dphi = (st["on"]["phi"] - st["off"]["phi"])[c]
        eps = float(st["on"]["eps"][c][0])
        # ε# = ((1 + ε)(φ α r − 1) − α r C ε)⁺ e^(−ε) is linear in φ where the network holds:
        # the first-order term is exact there; the clipping (·)⁺ where φ fell is the rest
        first = card.HK * eps_dot * ar * (1 + eps) * np.exp(-eps) * float(np.sum(dphi * A)) / w
        dF = row["F_solver_on_N"] - row["F_solver_off_N"]
        row.update({
            "eps": eps,
            "dF_N": dF,
            "dF_phi_N": F_10 - F_00,
            "dF_phi_accumulation_N": float(np.sum(np.where(dphi > 0, dtau, 0.0) * A) / w),
            "dF_phi_depletion_N": float(np.sum(np.where(dphi < 0, dtau, 0.0) * A) / w),
            "dF_phi_first_order_N": first,
            "dF_p_N": F_11 - F_10,
            "dF_viscous_N": row["F_solver_viscous_on_N"] - row["F_solver_viscous_off_N"],
            "platen_mean_dphi": float(np.sum(dphi * A) / np.sum(A)),
            "released_platen_area_on": float(np.sum(A[st["on"]["eps_hash"][c] <= 0]) / np.sum(A)),
        })
        row["dF_remainder_N"] = dF - row["dF_phi_N"] - row["dF_p_N"] - row["dF_viscous_N"]
        rows.append(row)
    return rows


def profiles(setup: SqueezeSetup, case_off: Path, case_on: Path, t: float) -> dict:
    """φ and ε# vs radius at time ``t``: platen layer and the cell layer at (or just below) mid-gap."""
    mesh = read_mesh(Path(case_on), t)
    h = setup.h0 - setup.speed * t
    out = {"r_platen_m": mesh.platen_radius}
    cc = mesh.cell_centres
    below = np.where(cc[:, 2] <= 0.5 * h * (1 + 1e-9), cc[:, 2], -np.inf)   # the layer at or just below h/2
    mid_cells = np.where(np.abs(below - below.max()) <= 1e-9 * h)[0]
    mid_cells = mid_cells[np.argsort(np.hypot(cc[mid_cells, 0], cc[mid_cells, 1]))]
    out["r_mid_m"] = np.hypot(cc[mid_cells, 0], cc[mid_cells, 1])
    for tag, case in (("off", case_off), ("on", case_on)):
        s = read_state(Path(case), t)
        out[f"phi_platen_{tag}"] = s["phi"][mesh.platen_cells]
        out[f"eps_hash_platen_{tag}"] = s["eps_hash"][mesh.platen_cells]
        out[f"phi_mid_{tag}"] = s["phi"][mid_cells]
        out[f"eps_hash_mid_{tag}"] = s["eps_hash"][mid_cells]
    return out


def run_pair(card: MaterialCard, out: Path, *, h0: float, h_end: float, R0: float, speed: float,
             cells_gap: int, steps: int, writes: int = 8):
    """The two resolved squeezes (segregation off, on) of ``smcflow squeeze --fidelity resolved``."""
    runs = {}
    for seg in (False, True):
        setup = SqueezeSetup(mu=card.mu, h0=h0, h_end=h_end, R0=R0, speed=speed, density=card.density,
                             spread=True, friction=FrictionSetup.from_card(card, segregation=seg),
                             cells_gap=cells_gap, steps=steps, writes=writes)
        t0 = time.perf_counter()
        res = run_squeeze(setup, out / ("seg_on" if seg else "seg_off"), progress=False)
        runs[seg] = (setup, res, time.perf_counter() - t0)
    return runs


def _plot(path: Path, res_off, res_on, rows, prof, h_end):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    a = ax[0]
    a.plot(res_off.gap * 1e3, res_off.force / 1e3, "-", color="C0", label="segregation off (solver)")
    a.plot(res_on.gap * 1e3, res_on.force / 1e3, "-", color="C3", label="segregation on (solver)")
    g = np.array([r["gap_m"] for r in rows]) * 1e3
    a.plot(g, [r["F_fields_off_N"] / 1e3 for r in rows], "o", mfc="none", color="C0",
           label="off: from its fields, one law")
    a.plot(g, [r["F_fields_on_N"] / 1e3 for r in rows], "s", mfc="none", color="C3",
           label="on: from its fields, one law")
    a.plot(g, [(r["F_fields_off_N"] + r["dF_phi_N"]) / 1e3 for r in rows], "x", color="k",
           label="off + ΔF_φ (φ of the on run)")
    a.invert_xaxis()
    a.set_xlabel("gap h [mm]")
    a.set_ylabel("platen force F [kN]")
    a.set_title("LF-SMC-30, 0.5 mm/s, R0 = 51.3 mm")
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    for a, key, lab in ((ax[1], "phi", "bundle fraction φ [-]"), (ax[2], "eps_hash", "network strain ε# [-]")):
        o = np.argsort(prof["r_platen_m"])
        r = prof["r_platen_m"][o] * 1e3
        a.plot(r, prof[f"{key}_platen_off"][o], "-", color="C0", label="off, platen layer")
        a.plot(r, prof[f"{key}_platen_on"][o], "-", color="C3", label="on, platen layer")
        a.plot(prof["r_mid_m"] * 1e3, prof[f"{key}_mid_on"], "--", color="C3", label="on, mid-plane")
        a.set_xlabel("radius r [mm]")
        a.set_ylabel(lab)
        a.set_title(f"{lab.split(' [')[0]} at h = {h_end * 1e3:.2f} mm")
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def report(doc: dict) -> str:
    """The Markdown table of :func:`main`'s document."""
    rows = doc["rows"]
    lines = ["# Segregation on vs off, field by field (benchmarks/segregation_fields.py)", "",
             f"Shipped card `{doc['card']}`, resolved spreading squeeze {doc['h0_m'] * 1e3:g} → "
             f"{doc['h_end_m'] * 1e3:g} mm at {doc['speed_m_s'] * 1e3:g} mm/s, R0 = {doc['R0_m'] * 1e3:g} mm, "
             f"{doc['cells_gap']} cells across the gap, {doc['steps']} steps (`smcflow squeeze --fidelity resolved` "
             f"defaults: 20, 40), segregation on and off. Wall time {doc['wall_s']['off']:.0f} s (off), "
             f"{doc['wall_s']['on']:.0f} s (on).", "",
             "**Each run's force from its own fields.** On the platen cells, ε# = law(φ, ε) and "
             "τ# = α_c H K ε# ε̇ of `smcflow.rheology.evolution` from the written φ: max relative difference to the "
             f"written ε#, τ#: {max(doc['max_law_err'].values()):.1e}. F = Σ_platen (p + τ#) A / w against the "
             f"solver's `forces` (pressure part): max |F_fields/F_solver,p − 1| = {doc['max_rel_F_fields']['off']:.1e} "
             f"(off), {doc['max_rel_F_fields']['on']:.1e} (on); the solver's viscous z part (discrete μ ∂w/∂z "
             f"≈ μ ε̇ A) is ≤ {doc['max_rel_viscous']:.1e} of F and equal in both runs.", "",
             "**ΔF = F_on − F_off (solver), field by field** [kN]: ΔF_φ = F(φ_on, p_off) − F(φ_off, p_off), the "
             "fibre accumulation through ε0#(φ) → ε# → τ# of the one law, split into the platen cells where φ rose "
             "(accumulation) and fell (depletion at the front, where ε# is clipped at 0); ΔF_p = F(φ_on, p_on) − "
             "F(φ_on, p_off), the viscous pressure; ΔF_visc the solver's viscous part; remainder = ΔF − ΔF_φ − ΔF_p "
             "− ΔF_visc [N]. First order: H K ε̇ α r (1 + ε) e^(−ε) Σ Δφ A / w (exact where the network holds).", "",
             "| h [mm] | ε | F_off | F_on | ΔF | ΔF_φ | of which φ↑ | of which φ↓ | ΔF_p | ΔF_visc | remainder [N] | "
             "first order | platen ⟨Δφ⟩ | released platen area (on) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['gap_m'] * 1e3:.3f} | {r['eps']:.3f} | {r['F_solver_off_N'] / 1e3:.3f} | "
                     f"{r['F_solver_on_N'] / 1e3:.3f} | {r['dF_N'] / 1e3:+.3f} | {r['dF_phi_N'] / 1e3:+.3f} | "
                     f"{r['dF_phi_accumulation_N'] / 1e3:+.3f} | {r['dF_phi_depletion_N'] / 1e3:+.3f} | "
                     f"{r['dF_p_N'] / 1e3:+.1e} | {r['dF_viscous_N'] / 1e3:+.1e} | {r['dF_remainder_N']:+.1e} | "
                     f"{r['dF_phi_first_order_N'] / 1e3:+.3f} | {r['platen_mean_dphi']:+.4f} | "
                     f"{100 * r['released_platen_area_on']:.0f} % |")
    lines += ["", "Plot: `segregation_fields.png` (force vs gap; φ and ε# vs radius at the end of the stroke)."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells-gap", type=int, default=20)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--h0", type=float, default=6.4e-3)
    ap.add_argument("--h-end", type=float, default=4.0e-3)
    ap.add_argument("--R0", type=float, default=51.3e-3)
    ap.add_argument("--speed", type=float, default=0.5e-3)
    ap.add_argument("--work", type=Path, default=Path("/tmp/smcflow_segregation_fields"))
    ap.add_argument("--results", type=Path, default=RESULTS)
    a = ap.parse_args(argv)
    card = MaterialCard.read(CARD)
    runs = run_pair(card, a.work, h0=a.h0, h_end=a.h_end, R0=a.R0, speed=a.speed,
                    cells_gap=a.cells_gap, steps=a.steps)
    (setup, r_off, t_off), (_, r_on, t_on) = runs[False], runs[True]
    rows = analyse(card, setup, r_off.case_dir, r_on.case_dir)
    prof = profiles(setup, r_off.case_dir, r_on.case_dir, rows[-1]["t_s"])
    a.results.mkdir(parents=True, exist_ok=True)
    _plot(a.results / "segregation_fields.png", r_off, r_on, rows, prof, rows[-1]["gap_m"])
    doc = {"card": str(CARD.relative_to(ROOT)), "h0_m": a.h0, "h_end_m": a.h_end, "R0_m": a.R0,
           "speed_m_s": a.speed, "cells_gap": a.cells_gap, "steps": a.steps, "fields": FIELDS,
           "wall_s": {"off": t_off, "on": t_on},
           "max_rel_F_fields": {k: max(abs(r[f"F_fields_{k}_N"] / r[f"F_solver_pressure_{k}_N"] - 1) for r in rows)
                                for k in ("off", "on")},
           "max_rel_viscous": max(abs(r[f"F_solver_viscous_{k}_N"] / r[f"F_solver_{k}_N"])
                                  for r in rows for k in ("off", "on")),
           "max_law_err": {k: max(r[k] for r in rows) for k in
                           ("eps_hash_law_err_off", "eps_hash_law_err_on", "tau_law_err_off", "tau_law_err_on")},
           "rows": rows,
           "profiles_end": {k: np.asarray(v).tolist() for k, v in prof.items()}}
    (a.results / "segregation_fields.json").write_text(json.dumps(doc, indent=1))
    text = report(doc)
    (a.results / "segregation_fields.md").write_text(text)
    print(text)
    return doc


if __name__ == "__main__":
    main()
