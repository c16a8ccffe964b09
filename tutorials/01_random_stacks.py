"""Tutorial 01 — random planar stacks of fibre bundles and their descriptors (thesis §2.4).

Reproduces, with smcflow's generator, the validation studies of thesis §2.4.4:

- Figs 2.21–2.24: through-thickness number of bundles N(z) for N = 250, 1000, 4000, 8000
  bundles 25 × 1 × 0.1 mm on L = 125 mm, 20 realizations each, against the bulky-stack
  rectangle N(z) = N e_b / h*, h* = N v / (L² φ*) (Eq. (2.34)), φ* = 1/(α r) (Eq. (2.18));
- Fig. 2.25: angular factor α against γ for orientations uniform on [−γ, γ]: measured α, the
  thesis's sin γ (Eq. (2.35)), the exact π(2γ − sin 2γ)/(4γ²), and φ*(π/2)/φ*(γ);
- Fig. 2.26: shape parameter c (mean contacts per crossing pair) of curved (arc) and folded
  bundles against the curvature angle, with φ*(angle)/φ*(straight);
- Fig. 2.27: bulky fraction of tapes against l/w, with Eq. (2.23) and the fibre value 1/r;
- Figs 2.28–2.30: convergence of φ* (from the stack height, as the thesis plots it) with the
  number of fibres (25 × 1 mm, L = 60 mm), tapes (25 × 6 mm, L = 100 mm), disks (D = 10 mm,
  L = 100 mm); Fig. 2.31: convergence with the domain size for 100 fibres.

What it shows (numbers in ``summary.json``): the descriptors' *trends* follow Eq. (2.18)
(φ* ∝ c/α), disks converge to 1/(2π) to better than 1 %, and in the core of fibre stacks
φ* α r ≈ 0.93 (0.933 ± 0.007 over 30 stacks, docs/mesostructure.md) rather than 1 — the same with the thesis's own Appendix I generator — so the
mean-field Eq. (2.18) is ~7 % high for slender objects; tapes go from ≈ 1.00 of Eq. (2.23)
at l/w = 2 to ≈ 0.90 at l/w = 50 (on a domain of 10 tape lengths; smaller periodic domains
pack tapes denser).

Writes under ``results/tutorial_01/``: ``fig2_21-24_profiles.png``, ``fig2_25_alpha.png``,
``fig2_26_shape.png``, ``fig2_27_tapes.png``, ``fig2_28-31_convergence.png``, one VTK file of
a 600-bundle stack (Fig. 2.17, open in ParaView, colour by ``layer``) and ``summary.json``.

Run: ``.venv/bin/python tutorials/01_random_stacks.py [--out results/tutorial_01] [--quick]``
(~10 min on 2 cores; ``--quick`` ~2 min with fewer realizations).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib
import numpy as np
from tqdm import tqdm

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from smcflow.geometry import angular_factor_uniform, bulky_fraction_disks, bulky_fraction_tapes  # noqa: E402
from smcflow.mesostructure import (generate_disk_stack, generate_polyline_stack, generate_stack,  # noqa: E402
                                   generate_tape_stack, plot_layer_profile, write_vtk)

L_F, W_B, E_B = 25e-3, 1e-3, 0.1e-3


def profiles(out, reps, summary):
    """Figs 2.21–2.24."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5))
    summary["profiles"] = {}
    for ax, n in zip(axes.ravel(), tqdm([250, 1000, 4000, 8000], desc="Figs 2.21-2.24")):
        stacks = [generate_stack(n, L_F, W_B, E_B, 125e-3, seed=k) for k in range(reps)]
        plot_layer_profile(stacks, ax=ax, title=f"N = {n} (Fig. 2.{21 + [250, 1000, 4000, 8000].index(n)})")
        core = [s.descriptors["phi_bulky_core"] for s in stacks if s.descriptors["phi_bulky_core"]]
        summary["profiles"][n] = dict(layers=float(np.mean([s.descriptors["layers"] for s in stacks])),
                                      phi_height=float(np.mean([s.descriptors["phi_bulky"] for s in stacks])),
                                      phi_core=float(np.mean(core)) if core else None,
                                      phi_theory=1 / 25)
    fig.tight_layout()
    fig.savefig(out / "fig2_21-24_profiles.png", dpi=120)
    plt.close(fig)


def alpha_vs_gamma(out, reps, summary):
    """Fig. 2.25: `reps` realizations at gammas spread over (0, π/2]."""
    gammas = np.linspace(np.pi / 2 / reps, np.pi / 2, reps)
    rows = []
    for g in tqdm(gammas, desc="Fig. 2.25"):
        d = generate_stack(2000, L_F, W_B, E_B, 125e-3, seed=int(g * 1e6), gamma=g).descriptors
        rows.append((g, d["alpha"], d["phi_bulky"], d["phi_bulky_core"]))
    rows = np.array(rows, dtype=float)
    phi_random = np.mean([generate_stack(2000, L_F, W_B, E_B, 125e-3, seed=k).descriptors["phi_bulky"]
                          for k in range(5)])
    gg = np.linspace(0, np.pi / 2, 200)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(gg, np.sin(gg), "k-", label="sin γ, Eq. (2.35)")
    ax.plot(gg, [angular_factor_uniform(g) for g in gg], "k--", label="exact α of the law, Eq. (2.16)")
    ax.plot(rows[:, 0], rows[:, 1], "o", color="C0", label="measured α")
    ax.plot(rows[:, 0], phi_random / rows[:, 2], "o", color="C1", label="φ*(random) / φ*(γ)")
    ax.set_xlabel("γ (rad)")
    ax.set_ylabel("angular factor")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig2_25_alpha.png", dpi=120)
    plt.close(fig)
    exact = np.array([angular_factor_uniform(g) for g in rows[:, 0]])
    summary["alpha"] = dict(max_rel_dev_from_exact=float(np.max(np.abs(rows[:, 1] / exact - 1))),
                            max_rel_dev_from_sin=float(np.max(np.abs(rows[:, 1] / np.sin(rows[:, 0]) - 1))),
                            phi_ratio_over_alpha=(phi_random / rows[:, 2] / rows[:, 1]).tolist())


def shape_vs_curvature(out, reps, summary):
    """Fig. 2.26."""
    angles = np.linspace(0, np.pi, reps)
    fig, ax = plt.subplots(figsize=(6, 4))
    summary["shape"] = {}
    for kind, col in (("arc", "C0"), ("folded", "C2")):
        rows = []
        for a in tqdm(angles, desc=f"Fig. 2.26 ({kind})"):
            d = generate_polyline_stack(2000, L_F, W_B, E_B, 100e-3, angle=a, kind=kind, pieces=8,
                                        seed=int(a * 1e6)).descriptors
            rows.append((a, d["contacts_per_pair"], d["phi_bulky"]))
        rows = np.array(rows)
        phi0 = rows[0, 2]
        ax.plot(rows[:, 0], rows[:, 1], "o", color=col, label=f"c measured ({kind})")
        ax.plot(rows[:, 0], rows[:, 2] / phi0, "x", color=col, label=f"φ*/φ*(straight) ({kind})")
        summary["shape"][kind] = rows.tolist()
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("curvature angle (rad)")
    ax.set_ylabel("shape parameter c")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig2_26_shape.png", dpi=120)
    plt.close(fig)


def tapes_vs_aspect(out, reps, summary):
    """Fig. 2.27: tapes l = 25 mm on L = 250 mm, ~60 layers."""
    rbs = np.geomspace(1, 100, reps)
    rows = []
    for rb in tqdm(rbs, desc="Fig. 2.27"):
        w = L_F / rb
        phi_th = bulky_fraction_tapes(L_F, w)
        n = int(60 * 0.25 ** 2 * phi_th / (L_F * w))
        d = generate_tape_stack(n, L_F, w, E_B, 250e-3, seed=int(rb * 1e3)).descriptors
        rows.append((rb, d["phi_bulky"], d["phi_bulky_core"] or np.nan, d["phi_bulky_theory"]))
    rows = np.array(rows, dtype=float)
    rr = np.geomspace(1, 100, 200)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(rr, [bulky_fraction_tapes(1.0, 1 / r) for r in rr], "-", color="C1", label="tapes, Eq. (2.23)")
    ax.loglog(rr, 1 / rr, "k-", label="slender fibres 1/r")
    ax.loglog(rows[:, 0], rows[:, 2], "o", color="C0", label="measured (core layers)")
    ax.set_xlabel("aspect ratio l/w")
    ax.set_ylabel("bulky volume fraction φ*")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig2_27_tapes.png", dpi=120)
    plt.close(fig)
    summary["tapes"] = dict(aspect=rows[:, 0].tolist(), ratio_core_to_eq_2_23=(rows[:, 2] / rows[:, 3]).tolist())


def convergence(out, reps, summary):
    """Figs 2.28–2.31: φ* from the stack height, mean ± std over realizations."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5))
    cases = [
        ("Fig. 2.28: fibres 25 x 1 mm, L = 60 mm", [50, 100, 200, 400, 800, 1600],
         lambda n, k: generate_stack(n, L_F, W_B, E_B, 60e-3, seed=k), 1 / 25),
        ("Fig. 2.29: tapes 25 x 6 mm, L = 100 mm", [50, 100, 200, 400, 800, 1600],
         lambda n, k: generate_tape_stack(n, L_F, 6e-3, E_B, 100e-3, seed=k), bulky_fraction_tapes(L_F, 6e-3)),
        ("Fig. 2.30: disks D = 10 mm, L = 100 mm", [50, 100, 200, 400, 800, 1600, 3200],
         lambda n, k: generate_disk_stack(n, 10e-3, E_B, 100e-3, seed=k), bulky_fraction_disks()),
    ]
    summary["convergence"] = {}
    for ax, (title, ns, make, theory) in zip(axes.ravel(), cases):
        m, sd = [], []
        for n in tqdm(ns, desc=title[:9]):
            phis = [make(n, k).descriptors["phi_bulky"] for k in range(reps)]
            m.append(np.mean(phis))
            sd.append(np.std(phis))
        m, sd = np.array(m), np.array(sd)
        ax.semilogx(ns, m, "-", color="C0", label="mean")
        ax.fill_between(ns, m - sd, m + sd, color="C0", alpha=0.25, lw=0)
        ax.axhline(theory, color="k", label="theory")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("number of objects N")
        ax.set_ylabel("φ*")
        ax.legend(fontsize=8)
        summary["convergence"][title] = dict(n=ns, mean=m.tolist(), std=sd.tolist(), theory=theory)
    ax = axes[1, 1]
    sizes = np.array([30, 40, 60, 80, 120, 160]) * 1e-3
    m, sd = [], []
    for L in tqdm(sizes, desc="Fig. 2.31"):
        phis = [generate_stack(100, L_F, W_B, E_B, L, seed=k).descriptors["phi_bulky"] for k in range(reps)]
        m.append(np.mean(phis))
        sd.append(np.std(phis))
    m, sd = np.array(m), np.array(sd)
    ax.plot(sizes * 1e3, m, "-", color="C0", label="mean")
    ax.fill_between(sizes * 1e3, m - sd, m + sd, color="C0", alpha=0.25, lw=0)
    ax.axhline(1 / 25, color="k", label="theory 1/r")
    ax.set_title("Fig. 2.31: 100 fibres, growing domain", fontsize=9)
    ax.set_xlabel("domain size L (mm)")
    ax.set_ylabel("φ*")
    ax.legend(fontsize=8)
    summary["convergence"]["Fig. 2.31"] = dict(size_mm=(sizes * 1e3).tolist(), mean=m.tolist(), std=sd.tolist())
    fig.tight_layout()
    fig.savefig(out / "fig2_28-31_convergence.png", dpi=120)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/tutorial_01")
    ap.add_argument("--quick", action="store_true", help="fewer realizations (about 2 min)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    reps = 5 if args.quick else 20
    summary: dict = {"realizations": reps}
    write_vtk(generate_stack(600, L_F, W_B, E_B, 50e-3, seed=0), out / "stack_600.vtu")  # Fig. 2.17
    profiles(out, reps, summary)
    alpha_vs_gamma(out, 12 if args.quick else 50, summary)
    shape_vs_curvature(out, 6 if args.quick else 13, summary)
    tapes_vs_aspect(out, 8 if args.quick else 20, summary)
    convergence(out, reps, summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    p = summary["profiles"]
    print(f"N(z): core phi* alpha r at N = 4000: {p[4000]['phi_core'] * 25:.3f} (Eq. (2.18) gives 1)")
    print(f"alpha: max deviation from the exact alpha {summary['alpha']['max_rel_dev_from_exact']:.3%}, "
          f"from sin(gamma) {summary['alpha']['max_rel_dev_from_sin']:.3%}")
    print(f"disks: phi* at N = 3200: {summary['convergence']['Fig. 2.30: disks D = 10 mm, L = 100 mm']['mean'][-1]:.4f} "
          f"vs 1/(2 pi) = {bulky_fraction_disks():.4f}")
    print(f"figures and summary.json in {out}/")


if __name__ == "__main__":
    main()
