"""Figures like Figs 4.14–4.26 of the thesis: force vs gap with the fitted flow phase highlighted,
stress vs log strain with the fit, and the viscous and friction contributions (4.13)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from smcflow.calibration.fit import model_stress
from smcflow.calibration.round_trip import record_file_stem
from smcflow.ownership import save_figure

__all__ = ["plot_test", "plot_batch", "plot_files"]


def plot_files(names, outdir: str | Path) -> list[Path]:
    """The figures :func:`plot_test` writes for the records ``names``, then :func:`plot_batch`'s."""
    out = Path(outdir)
    return [out / f"{record_file_stem(str(n))}.png" for n in names] + [out / "batch.png"]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _contributions(t):
    f = t.fit
    visc = 1.5 * (t.R / t.h) ** 2 * f.mu * t.eps_dot
    fric = model_stress(t.fit, t.h, t.eps_dot, t.h0, t.R0, t.eps_dot0) - visc
    return visc, fric


def plot_test(test, outdir: str | Path) -> Path:
    """Three panels for one test: force–gap (Fig. 4.14), stress–strain (4.15), contributions (4.25/4.26)."""
    plt = _plt()
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    s = test.segments
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    sl = slice(s.i0, s.i3 + 1)
    ax[0].plot(test.gap[sl] * 1e3, test.force[sl] * 1e-3, color="0.6", lw=1, label="record")
    fl = slice(s.i2, s.i2 + test.h.size)
    ax[0].plot(test.gap[fl] * 1e3, test.force[fl] * 1e-3, color="C0", lw=2, label="flow phase P2–P3")
    model = model_stress(test.fit, test.h, test.eps_dot, test.h0, test.R0, test.eps_dot0)
    ax[0].plot(test.h * 1e3, model * np.pi * test.R ** 2 * 1e-3, "k--", lw=1, label="model (4.12) + evolution law")
    for i, lab in zip((s.i0, s.i1, s.i2, s.i3), ("P0", "P1", "P2", "P3")):
        ax[0].plot(test.gap[i] * 1e3, test.force[i] * 1e-3, "o", ms=4)
        ax[0].annotate(lab, (test.gap[i] * 1e3, test.force[i] * 1e-3), textcoords="offset points", xytext=(4, 4))
    ax[0].invert_xaxis()
    ax[0].set(xlabel="gap h (mm)", ylabel="force (kN)", title=f"{test.name}: force vs gap")
    ax[0].legend(fontsize=8)
    ax[1].plot(test.eps, test.stress * 1e-6, color="C0", lw=2, label="measured Σ = F/(πR²)")
    ax[1].plot(test.eps, model * 1e-6, "k--", lw=1, label="fit (evolution law; (4.13) at constant speed)")
    ax[1].set(xlabel="log strain ε = ln(h0/h)", ylabel="stress Σ (MPa)", title="stress vs strain")
    ax[1].legend(fontsize=8)
    visc, fric = _contributions(test)
    ax[2].plot(test.eps, visc * 1e-6, label="viscous (3/2)(R/h)²με̇")
    ax[2].plot(test.eps, fric * 1e-6, label="friction HK ε# ε̇ = (μ0# − k0ε/ε̇0)⁺e^(−ε)ε̇")
    ax[2].plot(test.eps, (visc + fric) * 1e-6, "k--", lw=1, label="sum")
    ax[2].set(xlabel="log strain ε", ylabel="stress (MPa)", title="contributions")
    ax[2].legend(fontsize=8)
    f = test.fit
    fig.suptitle(f"μ = {f.mu:.4g} ± {f.se[0]:.2g} Pa·s, μ0# = {f.mu0 * 1e-6:.4g} ± {f.se[1] * 1e-6:.2g} MPa·s, "
                 f"k0 = {f.k0 * 1e-3:.4g} ± {f.se[2] * 1e-3:.2g} kPa, h0 = {test.h0 * 1e3:.3f} mm, "
                 f"R0 = {test.R0 * 1e3:.2f} mm", fontsize=10)
    fig.tight_layout()
    path = save_figure(fig, plot_files([test.name], out)[0], dpi=110)
    plt.close(fig)
    return path


def plot_batch(tests, outdir: str | Path, title: str = "batch") -> Path:
    """Overlay of all tests: force–gap with flow phases (Figs 4.14/4.16) and stress–strain (4.15/4.17)."""
    plt = _plt()
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, t in enumerate(tests):
        c = f"C{k % 10}"
        s = t.segments
        ax[0].plot(t.gap[s.i0:s.i3 + 1] * 1e3, t.force[s.i0:s.i3 + 1] * 1e-3, color=c, lw=0.8, alpha=0.5)
        ax[0].plot(t.h * 1e3, t.force[s.i2:s.i2 + t.h.size] * 1e-3, color=c, lw=2, label=t.name)
        m = model_stress(t.fit, t.h, t.eps_dot, t.h0, t.R0, t.eps_dot0)
        ax[1].plot(t.eps, t.stress * 1e-6, color=c, lw=2, label=t.name)
        ax[1].plot(t.eps, m * 1e-6, "k--", lw=0.8)
    ax[0].invert_xaxis()
    ax[0].set(xlabel="gap h (mm)", ylabel="force (kN)", title=f"{title}: force vs gap")
    ax[1].set(xlabel="log strain ε", ylabel="stress Σ (MPa)", title="stress vs strain (dashed: fits)")
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    path = save_figure(fig, plot_files([], out)[-1], dpi=110)
    plt.close(fig)
    return path
