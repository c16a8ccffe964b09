"""Round trip of a calibration: record → fit → material card → closed-form simulation → record.

Each calibrated test is re-simulated with a material card built from its own fit
(:func:`smcflow.rheology.card_from_fit`: H·K = μ0#/ε0#, C = C0 of Eq. (4.16)) at the closed-form
level, along the record's own measured gap history h(t) (with the strain rate recomputed from it):
F = π R² [(3/2)(R/h)² μ ε̇ + H K ε# ε̇], ε# = (ε0# − κ ε)⁺ e^(−ε), κ = α r C − ε0#
(:func:`smcflow.rheology.squeeze_force_history`). The force error is reported over the flow phase
P2–P3 against the record smoothed over ``smooth`` seconds (the white force noise is not a model
error) and against the fitted model (the card must carry the fit exactly). SI units.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from smcflow.calibration.fit import model_stress
from smcflow.calibration.velocity import smoothed
from smcflow.ownership import refuse_foreign, save_figure
from smcflow.rheology.material_card import MaterialCard, card_from_fit
from smcflow.rheology.squeeze import squeeze_force_history

__all__ = ["RoundTrip", "round_trip", "plot_round_trip", "write_round_trip_csv", "check_files",
           "refuse_foreign_check_files", "record_file_stem", "CHECK_COLUMNS"]

#: The columns of ``<name>_check.csv`` (SI); its header line is also the mark that smcflow wrote it.
CHECK_COLUMNS = ("time_s", "gap_m", "closing_speed_m_s", "force_record_N", "force_record_smooth_N",
                 "force_model_N", "force_simulation_N")
_CHECK_HEADER = ",".join(CHECK_COLUMNS)


@dataclass(frozen=True)
class RoundTrip:
    """Record vs model vs simulation over one test's flow phase (SI).

    Attributes
    ----------
    name : str
    card : MaterialCard
        Card from the test's own fit.
    time, gap : ndarray
        Flow phase P2–P3: time (s) and measured thickness (m).
    closing_speed : ndarray
        −ḣ of the record along it, m/s (the calibrator's smoothed strain rate × h).
    record, record_smooth, model, simulation : ndarray
        Force, N: measured, measured smoothed, fitted model, closed-form simulation with the card.
    max_error : float
        max |F_sim / F_record,smooth − 1| over the flow phase.
    rms_error : float
        RMS of F_sim / F_record − 1 (raw record: includes the noise).
    model_error : float
        max |F_sim / F_model − 1| (the card reproduces the fit; ~1e-12).
    h0, R0 : float
        Thickness and radius of the charge at the start of the flow (the fit's), m.
    source : str
        The record's file.
    """

    name: str
    card: MaterialCard
    time: np.ndarray
    gap: np.ndarray
    closing_speed: np.ndarray
    record: np.ndarray
    record_smooth: np.ndarray
    model: np.ndarray
    simulation: np.ndarray
    max_error: float
    rms_error: float
    model_error: float
    h0: float = float("nan")
    R0: float = float("nan")
    source: str = ""

    def to_dict(self) -> dict:
        """Summary for the JSON report."""
        return {"name": self.name, "max_error": self.max_error, "rms_error": self.rms_error,
                "model_error": self.model_error, "n_points": int(self.time.size),
                "card": self.card.to_dict()}


def round_trip(test, geometry, density: float | None = None, smooth: float = 0.5) -> RoundTrip:
    """Re-simulate a processed test with the card from its own fit, along its measured h(t).

    Parameters
    ----------
    test : SqueezeTest
    geometry : BundleGeometry
        Bundle geometry of the compound (the card needs ε0# = (φαr − 1)⁺ > 0).
    density : float, optional
        Card density, kg/m³ (default: the test's).
    smooth : float, default 0.5
        Smoothing of the record for the error, s.

    Returns
    -------
    RoundTrip
    """
    f = test.fit
    card = card_from_fit(str(test.name) or "record", f.mu, f.mu0, f.k0, test.h0, test.speed0,
                         geometry.fiber_length, geometry.bundle_width, geometry.bundle_thickness,
                         geometry.fiber_fraction, density if density is not None else test.density,
                         geometry.alpha, description=f"round trip of {test.source}")
    s = test.segments
    fl = slice(s.i2, s.i2 + test.h.size)          # the fitted flow phase (it ends just before P3)
    t = test.time[fl]
    F = test.force[fl]
    sim = squeeze_force_history(card, test.h, test.eps_dot, test.h0, test.R0)
    model = model_stress(f, test.h, test.eps_dot, test.h0, test.R0, test.eps_dot0) * np.pi * test.R ** 2
    Fs = smoothed(t, F, smooth) if t.size > 5 else F
    with np.errstate(divide="ignore", invalid="ignore"):
        max_err = float(np.max(np.abs(sim / Fs - 1.0)))
        rms = float(np.sqrt(np.mean((sim / F - 1.0) ** 2)))
        merr = float(np.max(np.abs(sim / model - 1.0)))
    return RoundTrip(name=str(test.name), card=card, time=t, gap=test.h,
                     closing_speed=test.eps_dot * test.h, record=F, record_smooth=Fs,
                     model=model, simulation=sim, max_error=max_err, rms_error=rms, model_error=merr,
                     h0=float(test.h0), R0=float(test.R0), source=str(test.source))


def record_file_stem(name: str) -> str:
    """The file-name stem of record ``name``'s files (``STEM.png``, ``STEM_check.csv``, ...)."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


def check_files(name: str, outdir: str | Path) -> dict[str, Path]:
    """The files ``--check`` writes for record ``name`` into ``outdir``: ``data`` (NAME_check.csv),
    ``plot`` (NAME_check.png), ``card`` (NAME_card.toml, the record's own fit) and ``scene``
    (NAME_scene.toml, its re-simulation with OpenFOAM)."""
    stem, out = record_file_stem(str(name)), Path(outdir)
    return {"data": out / f"{stem}_check.csv", "plot": out / f"{stem}_check.png",
            "card": out / f"{stem}_card.toml", "scene": out / f"{stem}_scene.toml"}


def refuse_foreign_check_files(name: str, outdir: str | Path) -> None:
    """Refuse, before anything is written, when a file :func:`check_files` names exists and smcflow
    did not write it (:func:`smcflow.ownership.refuse_foreign`; the data file's mark is its header)."""
    for kind, path in check_files(name, outdir).items():
        refuse_foreign(path, "calibrate --check", header=_CHECK_HEADER if kind == "data" else None)


def write_round_trip_csv(rt: RoundTrip, outdir: str | Path) -> Path:
    """The round trip's series as ``<name>_check.csv`` (SI, columns :data:`CHECK_COLUMNS`): the data
    behind the plot, and the record's own gap history for a field-level simulation (a scene's
    ``speed_profile``). An existing file is replaced only if smcflow wrote it (its header line)."""
    path = check_files(rt.name, outdir)["data"]
    refuse_foreign(path, "calibrate --check", header=_CHECK_HEADER)
    path.parent.mkdir(parents=True, exist_ok=True)
    cols = (rt.time, rt.gap, rt.closing_speed, rt.record, rt.record_smooth, rt.model, rt.simulation)
    np.savetxt(path, np.column_stack(cols), delimiter=",", header=_CHECK_HEADER, comments="",
               fmt="%.10g")
    return path


def plot_round_trip(rt: RoundTrip, outdir: str | Path) -> Path:
    """Force vs gap of record, fitted model and closed-form simulation, and the deviation (PNG)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1]})
    g = rt.gap * 1e3
    ax.plot(g, rt.record * 1e-3, color="0.65", lw=1, label="record (P2–P3)")
    ax.plot(g, rt.model * 1e-3, "k--", lw=1.2, label="fitted model")
    ax.plot(g, rt.simulation * 1e-3, "C3-", lw=1.2, label="simulation: card, closed form, measured h(t)")
    ax.set_ylabel("platen force F [kN]")
    ax.set_title(f"{rt.name}: round trip, max |F_sim/F_rec − 1| = {100 * rt.max_error:.2f} %")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    with np.errstate(divide="ignore", invalid="ignore"):
        ax2.plot(g, 100 * (rt.simulation / rt.record_smooth - 1.0), "C3-", lw=1)
    ax2.axhline(0, color="k", lw=0.8)
    ax2.set_xlabel("sample thickness h [mm]")
    ax2.set_ylabel("sim / record − 1 [%]")
    ax2.grid(True, alpha=0.3)
    ax2.invert_xaxis()
    fig.tight_layout()
    path = save_figure(fig, check_files(rt.name, out)["plot"], dpi=110)
    plt.close(fig)
    return path
