"""Batch calibration: many records → per-sample and series tables like Tables 4.2–4.6.

One bad record does not stop the batch: it is listed with its reason under ``failed`` — so is an
implausible fit (:mod:`smcflow.calibration.plausibility`), which stays out of the means and the card.
Derived parameters (§4.3.7.2): H·K = μ0#/ε0# (4.14), C0 (4.16), k0/(η0K) (Table 4.9),
G_f = H·K/(φ_m η_fm (e_b/w_b)³) (4.14) for a given η_fm, and the initial-stress regression of
§4.2.5. SI units.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from smcflow.calibration.compliance import Compliance, compliance_from_record
from smcflow.calibration.initial_stress import initial_stress_regression
from smcflow.calibration.plausibility import DEFAULT_LIMITS, Limits
from smcflow.calibration.records import read_records
from smcflow.calibration.samples_sheet import SampleInfo, match_sample, read_samples_sheet
from smcflow.calibration.squeeze_test import SqueezeTest, process_record
from smcflow.errors import InputError
from smcflow.quantities import check
from smcflow.rheology.bundle_geometry import BundleGeometry   # the one definition, shared with the card
from smcflow.rheology.descriptors import shear_modulus_from_K
from smcflow.terminal import stderr_is_terminal
from smcflow.rheology.evolution import C0, relaxation_ratio
from smcflow.rheology.material_card import MaterialCard, card_from_fit

__all__ = ["BundleGeometry", "BatchResult", "calibrate_files", "summarize", "derived_parameters",
           "format_table", "batch_to_json", "card_from_batch", "SUMMARY_KEYS"]

SUMMARY_KEYS = ("mu", "mu0", "k0", "h0", "R0")


@dataclass(frozen=True)
class BatchResult:
    """Processed tests and the records that failed (``(file, name, reason)``)."""

    tests: list
    failed: list = field(default_factory=list)



def _lookup(sheet: dict[str, SampleInfo], rec) -> SampleInfo | None:
    # the specimen label alone where the file has one, else name/file/stem; two rows hit ->
    # InputError naming both (samples_sheet.match_sample)
    return match_sample(sheet, rec)


def calibrate_files(paths, samples: str | Path | dict | None = None, mass: float | None = None,
                    density: float | None = None, films: float = 0.0,
                    compliance: str | Path | Compliance | None = None,
                    open_position: float | None = None, columns=None, displacement: str = "auto",
                    progress: bool = False, diameter: float | None = None,
                    limits: Limits | None = DEFAULT_LIMITS) -> BatchResult:
    """Process and fit every record of every file.

    Parameters
    ----------
    paths : iterable of str or Path
        Record files (a batch file may hold several specimens).
    samples : path or dict, optional
        Sample sheet (:func:`read_samples_sheet`) or its parsed dict.
    mass : float, optional
        Mass of every sample, kg (when there is no sheet).
    density : float, optional
        Density, kg/m³ (when the sheet gives none).
    films : float
        Total film thickness, m.
    compliance : path or Compliance, optional
        Compliance record (platens closed on no sample) or a measured :class:`Compliance`.
    open_position : float, optional
        Gap at the start of the records, m (stroke/extension channels).
    columns : str or dict, optional
        Column mapping for plain CSV.
    displacement : str
        ``auto``, ``gap``, ``stroke`` or ``extension``.
    progress : bool
        Show a tqdm progress bar.
    diameter : float, optional
        Charge diameter, m (every sample), for the h0 plausibility check.
    limits : Limits or None
        Plausibility limits: a test that fails them goes under ``failed`` with the reasons, is
        left out of the means and never reaches a card (None: no checks).

    Returns
    -------
    BatchResult

    Raises
    ------
    InputError
        For inputs shared by the whole batch: missing compliance file or sheet, non-positive
        mass or density, neither sheet nor mass.
    """
    if mass is not None:
        mass = check("mass", mass, "sample_mass", where="calibration")
    if density is not None:
        density = check("density", density, "density", where="calibration")
    if samples is None and mass is None:
        raise InputError("give the sample masses: a sample sheet (--samples SHEET.csv) or --mass GRAMS")
    sheet = read_samples_sheet(samples) if isinstance(samples, (str, Path)) else samples
    comp = compliance
    if isinstance(compliance, (str, Path)):
        if not Path(compliance).is_file():
            raise InputError(f"{compliance}: compliance file not found")
        crecs = read_records(compliance, columns=columns)
        comp = compliance_from_record(crecs[0])
    tests, failed = [], []
    paths = [Path(p) for p in paths]
    it = paths
    if progress and stderr_is_terminal():       # off a terminal a bar would fill a log with carriage returns
        from tqdm import tqdm
        it = tqdm(paths, desc="calibrate", unit="file")
    for path in it:
        try:
            recs = read_records(path, columns=columns)
        except InputError as e:
            failed.append((str(path), path.stem, str(e)))
            continue
        for rec in recs:
            try:
                info = _lookup(sheet, rec) if sheet else None
                m = info.mass if info else mass
                if m is None:
                    raise InputError(f"{rec.source}: specimen {rec.name!r} is not in the sample sheet "
                                     "(match by specimen name, file name or file stem)")
                rho = info.density if info and info.density else density
                if rho is None:
                    raise InputError(f"{rec.source}: no density for {rec.name!r} (sheet column "
                                     "'density (kg/m3)' or --density)")
                tests.append(process_record(rec, m, rho, films=films, compliance=comp,
                                            open_position=open_position, displacement=displacement,
                                            diameter=diameter, limits=limits))
            except InputError as e:
                failed.append((rec.source, rec.name, str(e)))
    return BatchResult(tests=tests, failed=failed)


def _values(t: SqueezeTest) -> dict:
    return {"mu": t.fit.mu, "mu0": t.fit.mu0, "k0": t.fit.k0, "h0": t.h0, "R0": t.R0}


def summarize(tests) -> dict:
    """Mean, standard deviation (n − 1) and relative error of μ, μ0#, k0, h0, R0 (Tables 4.2–4.6)."""
    out = {"n": len(tests)}
    for k in SUMMARY_KEYS:
        a = np.array([_values(t)[k] for t in tests], float)
        mean = float(a.mean()) if a.size else float("nan")
        std = float(a.std(ddof=1)) if a.size > 1 else 0.0
        out[k] = {"mean": mean, "std": std, "rel": abs(std / mean) if mean else float("nan")}
    sp = np.array([t.speed0 for t in tests])
    out["speed0"] = {"mean": float(sp.mean()) if sp.size else float("nan"),
                     "std": float(sp.std(ddof=1)) if sp.size > 1 else 0.0}
    return out


def derived_parameters(mu0: float, k0: float, h0: float, speed: float, geometry: BundleGeometry,
                       eta_fm: float | None = None) -> dict:
    """H·K, C0, k0/(η0K), and G_f for a given η_fm, from fitted means (§4.3.7.2).

    Parameters
    ----------
    mu0, k0 : float
        μ0# (Pa·s), k0 (Pa).
    h0 : float
        Thickness at the start of flow, m.
    speed : float
        Closing speed at the start of flow, m/s (ε̇0 = v/h0).
    geometry : BundleGeometry
    eta_fm : float, optional
        Friction material constant η_fm, s (the thesis assumes 0.05 s).

    Returns
    -------
    dict
        ``HK`` (Pa·s), ``C0``, ``k0_over_eta0K``, ``eps_hash0``, ``eps_dot0`` and, with ``eta_fm``,
        ``H`` (s), ``K`` (Pa), ``G_f`` (Pa).
    """
    e0 = geometry.eps_hash
    if e0 <= 0:
        raise InputError("φαr − 1 <= 0: the bundles are not in contact; H·K is undefined")
    ed0 = speed / h0
    out = {"eps_hash0": e0, "eps_dot0": ed0, "HK": mu0 / e0,
           "C0": C0(mu0, k0, ed0, geometry.phi, geometry.r, geometry.alpha),
           "k0_over_eta0K": relaxation_ratio(mu0, k0, ed0, geometry.phi, geometry.r, geometry.alpha)}
    if eta_fm is not None:
        H = (1.0 - geometry.fiber_fraction) * eta_fm
        K = out["HK"] / H
        out.update(H=H, K=K, G_f=shear_modulus_from_K(K, geometry.bundle_thickness, geometry.bundle_width))
    return out


def _pm(mean: float, std: float) -> str:
    """'1305±270' with the mean rounded to the std's second significant digit."""
    if not std or not math.isfinite(std):
        return f"{mean:.4g}"
    d = max(0, 1 - int(math.floor(math.log10(abs(std)))))
    return f"{mean:.{d}f}±{std:.{d}f}"


def format_table(tests, title: str = "") -> str:
    """Text table like Tables 4.2–4.6 (μ Pa·s, μ0# MPa·s, k0 kPa, h0 mm, R0 mm)."""
    scale = {"mu": 1.0, "mu0": 1e-6, "k0": 1e-3, "h0": 1e3, "R0": 1e3}
    head = f"{'Label':<14}{'mu (Pa.s)':>12}{'mu0# (MPa.s)':>14}{'k0 (kPa)':>11}{'h0 (mm)':>10}{'R0 (mm)':>10}"
    lines = ([title] if title else []) + [head]
    for t in tests:
        v = _values(t)
        lines.append(f"{t.name:<14}{v['mu']:>12.1f}{v['mu0'] * 1e-6:>14.3f}{v['k0'] * 1e-3:>11.1f}"
                     f"{v['h0'] * 1e3:>10.3f}{v['R0'] * 1e3:>10.2f}")
    if tests:
        s = summarize(tests)
        cells = "".join(" " + f"{_pm(s[k]['mean'] * scale[k], s[k]['std'] * scale[k]):>{w - 1}}"
                        for k, w in zip(SUMMARY_KEYS, (12, 14, 11, 10, 10)))
        lines.append(f"{'Mean':<14}" + cells)
        lines.append(f"{'Rel. error':<14}" + "".join(f"{s[k]['rel']:>{w}.0%}" for k, w in
                                                     zip(SUMMARY_KEYS, (12, 14, 11, 10, 10))))
    return "\n".join(lines)


def _finite(x):
    x = float(x)
    return x if math.isfinite(x) else None


def batch_to_json(result: BatchResult, geometry: BundleGeometry | None = None,
                  eta_fm: float | None = None) -> dict:
    """The ``OUT.json`` document: ``samples``, ``failed``, ``summary`` (all SI)."""
    samples = []
    for t in result.tests:
        f = t.fit
        d = {"name": t.name, "file": t.source,
             "mu": f.mu, "mu_se": float(f.se[0]), "mu0": f.mu0, "mu0_se": float(f.se[1]),
             "k0": f.k0, "k0_se": float(f.se[2]),
             **({f"{k}_se_sys": float(v) for k, v in zip(("mu", "mu0", "k0"), f.se_systematic)}
                if f.se_systematic is not None else {}),
             "h0": t.h0, "h0_se": t.h0_se, "R0": t.R0, "R0_se": t.R0_se,
             "mass": t.mass, "density": t.density, "eps_dot0": t.eps_dot0, "speed0": t.speed0,
             "n_points": f.n, "r2": f.r2, "rms_stress": f.rms,
             "correlation": {"mu_mu0": float(f.corr[0, 1]), "mu_k0": float(f.corr[0, 2]),
                             "mu0_k0": float(f.corr[1, 2])},
             "points": {f"P{i}": {"index": int(ix), "time": float(t.time[ix]), "gap": float(t.gap[ix]),
                                  "force": float(t.force[ix])}
                        for i, ix in enumerate((t.segments.i0, t.segments.i1, t.segments.i2, t.segments.i3))}}
        if geometry is not None:
            d["derived"] = derived_parameters(f.mu0, f.k0, t.h0, t.speed0, geometry, eta_fm)
        samples.append(d)
    summary = summarize(result.tests) if result.tests else {"n": 0}
    if geometry is not None and result.tests:
        summary["derived"] = derived_parameters(summary["mu0"]["mean"], summary["k0"]["mean"],
                                                summary["h0"]["mean"], summary["speed0"]["mean"],
                                                geometry, eta_fm)
        if len(result.tests) >= 2:
            reg = initial_stress_regression([t.stress[0] for t in result.tests], geometry.eps_hash,
                                            [t.eps_dot0 for t in result.tests], 1.0 - geometry.fiber_fraction)
            summary["initial_stress_regression"] = {"HK": reg.slope, "HK_se": reg.se, "r2": reg.r2}
    doc = {"units": {"mu": "Pa s", "mu0": "Pa s", "k0": "Pa", "h0": "m", "R0": "m", "mass": "kg",
                     "density": "kg/m3", "eps_dot0": "1/s", "speed0": "m/s", "rms_stress": "Pa",
                     "HK": "Pa s", "G_f": "Pa", "K": "Pa", "H": "s"},
           "samples": samples,
           "failed": [{"file": f, "name": n, "reason": r} for f, n, r in result.failed],
           "summary": summary}
    return _clean(doc)


def _clean(o):
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return _finite(o)
    if isinstance(o, np.integer):
        return int(o)
    return o


def card_from_batch(result: BatchResult, geometry: BundleGeometry, density: float | None = None,
                    name: str = "calibrated", description: str = "") -> MaterialCard:
    """Material card from the batch means: μ, H·K = μ0#/ε0#, C = C0 (4.16)."""
    if not result.tests:
        raise InputError("no processed test: cannot build a material card")
    s = summarize(result.tests)
    rho = density if density is not None else float(np.mean([t.density for t in result.tests]))
    return card_from_fit(name, s["mu"]["mean"], s["mu0"]["mean"], s["k0"]["mean"], s["h0"]["mean"],
                         s["speed0"]["mean"], geometry.fiber_length, geometry.bundle_width,
                         geometry.bundle_thickness, geometry.fiber_fraction, rho, geometry.alpha,
                         description=description or f"calibrated from {s['n']} squeeze tests")
