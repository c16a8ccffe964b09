"""Tutorial 02 — mesoscale compaction and the statistical contact-force law (thesis §3.4).

Reproduces, with smcflow's exact event-driven solver:

* Figs 3.16–3.19: force histograms at φ = 30 % against the exponential law (3.27) and the mean
  force vs compaction against (3.31), over 20 realizations, for the shear model, Timoshenko
  Ψ = 0.3 and Timoshenko Ψ ≪ 1 (bending, E = 1000 GPa);
* Fig 3.20: mean force at 30 % vs the domain size L/l; Fig 3.21: vs the number of bundles N;
* Fig 3.22: vs the angular factor α (shear); Fig 3.24: vs Ψ;
* Fig 3.25: f#/f∞ at 30 % vs the aspect ratio r for several rΨ (analytic, Eq. (3.31)).

Run:  python tutorials/02_compaction.py [--quick] [--out results/tutorial02]
``--quick`` uses fewer/smaller realizations (minutes instead of hours on 2 cores).
Figures are written as PNG, the numbers as JSON, in ``--out``.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from tqdm import tqdm  # noqa: E402

from smcflow.compaction import BeamModel, compact  # noqa: E402
from smcflow.mesostructure import generate_stack  # noqa: E402
from smcflow.statmech import exponential_pdf, fit_forces, mean_contact_force, normalized_mean_force  # noqa: E402

L_B, W_B, E_B, G = 25e-3, 1e-3, 0.1e-3, 1e9
PHI = 0.30


def realization(n, size, model, seed, gamma=None, record=()):
    s = generate_stack(n, L_B, W_B, E_B, size, seed=seed, gamma=gamma)
    r = compact(s, model, PHI, record_phi=record)
    phi0 = float(r.mesh.phi(0.0))
    g = model.shear_modulus if model.kind != "bending" else np.inf
    e = model.young_modulus if model.kind != "shear" else np.inf
    theory = float(mean_contact_force(PHI, phi0, L_B, W_B, E_B, g, e))
    path = [(st.phi, float(st.contact_forces.mean()) if st.contact_forces.size else 0.0,
             float(mean_contact_force(st.phi, phi0, L_B, W_B, E_B, g, e))) for st in r.states]
    return dict(phi0=phi0, alpha=s.descriptors["alpha"], forces=r.final.contact_forces, mean=float(r.final.contact_forces.mean()),
                theory=theory, path=path)


def series(name, model, n, size, nreal, out, ax_hist, ax_path):
    rec = list(np.linspace(0.06, 0.28, 12))
    res = [realization(n, size, model, seed, record=rec) for seed in tqdm(range(nreal), desc=name)]
    pooled = np.concatenate([r["forces"] / r["mean"] for r in res])
    fit = fit_forces(pooled)
    ratio = np.array([r["mean"] / r["theory"] for r in res])
    ax_hist.hist(np.concatenate([r["forces"] for r in res]), bins=60, density=True, color="0.7")
    f = np.linspace(0, np.max([r["forces"].max() for r in res]), 200)
    m = np.mean([r["mean"] for r in res])
    ax_hist.plot(f, exponential_pdf(f, m), "r", label="exponential (3.27)")
    ax_hist.axvline(np.mean([r["theory"] for r in res]), ls=":", color="k", label="f# (3.31)")
    ax_hist.set(title=name, xlabel="contact force (N)", ylabel="density")
    ax_hist.legend()
    for r in res:
        p = np.array(r["path"])
        ax_path.plot(p[:, 0] / r["phi0"], p[:, 1], color="0.6", lw=0.8)
    p = np.array(res[0]["path"])
    ax_path.plot(p[:, 0] / res[0]["phi0"], p[:, 2], "k", label="(3.31)")
    ax_path.set(xlabel="λ⁻¹ = φ/φ*", ylabel="mean contact force (N)")
    ax_path.legend()
    out[name] = dict(n=n, size=size, realizations=nreal, mean_over_theory=float(ratio.mean()),
                     mean_over_theory_std=float(ratio.std()), ks_pooled=fit.ks, cv_pooled=fit.cv,
                     tail_fraction_pooled=fit.tail_fraction)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--smoke", action="store_true", help="tiny sizes, only to check the script runs")
    ap.add_argument("--out", default="results/tutorial02")
    a = ap.parse_args()
    outdir = Path(a.out)
    outdir.mkdir(parents=True, exist_ok=True)
    n, size, nreal = (300, 35.36e-3, 5) if a.quick else (600, 50e-3, 20)
    if a.smoke:
        a.quick = True
        n, size, nreal = 60, 30e-3, 2
    out: dict = {}
    models = {"shear (Fig 3.16)": BeamModel("shear", G),
              "Timoshenko Ψ=0.3 (Fig 3.18)": BeamModel("timoshenko", G, 5.625e12),
              "Timoshenko Ψ≪1, E=1000 GPa (Fig 3.19)": BeamModel("timoshenko", G, 1e12)}
    fig, axs = plt.subplots(len(models), 2, figsize=(11, 4 * len(models)))
    for k, (name, model) in enumerate(models.items()):
        series(name, model, n, size, nreal, out, axs[k, 0], axs[k, 1])
    fig.tight_layout()
    fig.savefig(outdir / "fig3_16_to_3_19.png", dpi=120)

    shear = BeamModel("shear", G)
    # Fig 3.20: domain size, same areal density as 600 bundles on 50 mm
    rows = []
    for ratio in ([1.2] if a.smoke else [1.0, 1.5, 2.0] if a.quick else [1.0, 1.5, 2.0, 3.0, 4.0]):
        size_ = ratio * L_B
        n_ = int(round(600 * (size_ / 50e-3) ** 2))
        for seed in range(2 if a.quick else 5):
            r = realization(n_, size_, shear, 100 + seed)
            rows.append((ratio, r["mean"], r["theory"], r["phi0"]))
    out["fig3_20_domain"] = rows
    # Fig 3.21: number of bundles on 50 mm
    rows = []
    for n_ in ([60] if a.smoke else [100, 300, 600] if a.quick else list(range(50, 801, 50))):
        for seed in range(2 if a.quick else 10):
            r = realization(n_, size if a.smoke else 50e-3, shear, 200 + seed)
            rows.append((n_, r["mean"], r["theory"], r["phi0"]))
    out["fig3_21_number"] = rows
    # Fig 3.22: angular factor, the thesis's α = sin γ (2.35) for the uniform law on [−γ, γ]
    rows = []
    for gamma in np.arcsin(np.linspace(0.3, 1.0, 2 if a.smoke else 4 if a.quick else 8)):
        r = realization(n if a.quick else 600, size, shear, 300, gamma=float(gamma))
        rows.append((r["alpha"], r["mean"], r["theory"]))
    out["fig3_22_alpha"] = rows
    # Fig 3.24: Ψ
    rows = []
    for psi_ in ([0.3, 3.0] if a.smoke else [0.1, 0.3, 1.0, 3.0] if a.quick else [0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 4.0]):
        e_ = G * (psi_ * L_B / E_B) ** 2
        r = realization(n, size, BeamModel("timoshenko", G, e_), 400)
        rows.append((psi_, r["mean"], r["theory"]))
    out["fig3_24_psi"] = rows
    fig, axs = plt.subplots(1, 5, figsize=(22, 4))
    for ax, key, xl in zip(axs[:4], ["fig3_20_domain", "fig3_21_number", "fig3_22_alpha", "fig3_24_psi"],
                           ["L / l", "N", "α", "Ψ"]):
        d = np.array(out[key], float)
        ax.plot(d[:, 0], d[:, 1], "o", color="0.5", label="simulation")
        ax.plot(d[:, 0], d[:, 2], "k.", label="(3.31) with the numerical φ*")
        ax.set(xlabel=xl, ylabel="mean contact force at 30 % (N)")
        ax.legend()
    # Fig 3.25: f#/f∞ vs aspect ratio r for several rΨ (α = 1, φ* = 1/r)
    r_ = np.logspace(0.5, 3, 200)
    for rpsi in (0.1, 1.0, 3.0, 10.0):
        psi_ = rpsi / r_
        lam = np.minimum(1.0 / (r_ * PHI), 1.0)
        f = normalized_mean_force(lam, psi_) / r_  # f# = (GSe/l)(...) with l = r w
        # f∞: the limit r → ∞ at fixed rΨ, where λ⁻¹ − 1 → φ r and the bending term → φ r/(1 + (rΨ)²)·...;
        # approximated by the value at the largest r computed (r = 1000)
        axs[4].semilogx(r_, f / f[-1], label=f"rΨ = {rpsi}")
        out.setdefault("fig3_25", {})[str(rpsi)] = {"r": [1.0 * x for x in r_[::20]], "f_over_finf": list(f[::20] / f[-1])}
    axs[4].set(xlabel="aspect ratio r", ylabel="f# / f∞ at φ = 30 %")
    axs[4].legend()
    fig.tight_layout()
    fig.savefig(outdir / "fig3_20_to_3_25.png", dpi=120)
    (outdir / "tutorial02.json").write_text(json.dumps(out, indent=1, default=float))
    print(json.dumps({k: v for k, v in out.items() if not k.startswith("fig3_2")}, indent=1, default=float))


if __name__ == "__main__":
    main()
