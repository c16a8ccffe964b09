"""From a raw squeeze-test record to the flow-phase stress and its fit (thesis §4.3.5).

Steps: compressive sign; displacement channel → platen gap (a gap, a stroke from the open
position, or a negative extension from it); compliance correction h += δ(F); film thickness
subtracted; closing velocity recomputed from the gap; P0–P3; h0 = h(P2), R0 from mass and
density (4.6); R (4.7), Σ = F/(πR²) (4.8), ε = ln(h0/h), ε̇ = −ḣ/h; fit of the evolution-law
model ((4.13) at constant speed); plausibility checks (a fit that is no result is an error).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from smcflow.calibration._signal import savgol_coeffs

from smcflow.calibration.compliance import Compliance
from smcflow.calibration.displacement_kinds import KINDS, decide_kind, to_platen_gap
from smcflow.calibration.fit import FlowFit, fit_flow_phase, solve_flow_phases
from smcflow.calibration.plausibility import DEFAULT_LIMITS, Limits, check_plausible
from smcflow.calibration.records import Record
from smcflow.calibration.segmentation import Segments, segment
from smcflow.calibration.velocity import _window, closing_velocity, flow_velocity, smoothed
from smcflow.errors import InputError
from smcflow.quantities import check, choice
from smcflow.rheology.squeeze import R0 as _R0

__all__ = ["SqueezeTest", "FlowPhase", "process_record", "platen_gap", "fit_flow"]


@dataclass(frozen=True)
class SqueezeTest:
    """A processed squeeze test: corrected channels, P0–P3, flow-phase quantities and the fit (SI).

    Attributes
    ----------
    name, source : str
        Specimen name and file.
    time, gap, force, velocity : ndarray
        Whole record: time (s), corrected sample thickness (m), compressive force (N),
        closing velocity −ḣ (m/s).
    segments : Segments
        P0–P3 indices.
    h0, R0 : float
        Thickness at P2 and initial radius (4.6), m.
    h0_se, R0_se : float
        Their standard uncertainties, m (from the sampling step at P2, the gap noise and,
        for R0, Eq. (4.6)).
    eps_dot0, speed0 : float
        Strain rate (1/s) and closing speed (m/s) at P2.
    mass, density : float
        Sample mass (kg) and density (kg/m³).
    h, eps, eps_dot, R, stress : ndarray
        Flow phase P2–P3: thickness, log strain, strain rate, radius, Σ (Pa).
    fit : FlowFit
        μ, μ0#, k0 with standard errors and correlations.
    """

    name: str
    source: str
    time: np.ndarray
    gap: np.ndarray
    force: np.ndarray
    velocity: np.ndarray
    segments: Segments
    h0: float
    R0: float
    h0_se: float
    R0_se: float
    eps_dot0: float
    speed0: float
    mass: float
    density: float
    h: np.ndarray
    eps: np.ndarray
    eps_dot: np.ndarray
    R: np.ndarray
    stress: np.ndarray
    fit: FlowFit


def platen_gap(record: Record, force: np.ndarray, open_position: float | None = None,
               kind: str = "auto") -> np.ndarray:
    """Platen gap (m) from the record's displacement channel.

    ``kind``: ``"auto"`` or one of :data:`smcflow.calibration.displacement_kinds.KINDS`
    (``gap``, ``position``, ``stroke``, ``extension``); the kind is decided and converted by
    :mod:`smcflow.calibration.displacement_kinds`, the one definition ``smcflow records``
    reports too. ``force`` is the compressive force (N).
    """
    choice("displacement kind", kind, ("auto", *KINDS))
    kind = decide_kind(record.displacement, force, getattr(record, "name_kind", None), kind)
    return to_platen_gap(record.displacement, kind, open_position, record.source, record.columns[1])


@dataclass(frozen=True)
class FlowPhase:
    """Strain-rate quantities of a flow phase and the fit of Eq. (4.13) on it (SI).

    Attributes
    ----------
    velocity : ndarray
        −ḣ recomputed from the gap, m/s.
    eps_dot : ndarray
        ε̇ = −ḣ/h, 1/s.
    v0, eps_dot0 : float
        Velocity (m/s) and strain rate (1/s) at the start of the flow.
    gap_noise : float
        Estimated standard deviation of the gap noise, m.
    fit : FlowFit
        Fitted μ, μ0#, k0; their covariance includes the gap noise propagated through the
        recomputed strain rate.
    """

    velocity: np.ndarray
    eps_dot: np.ndarray
    v0: float
    eps_dot0: float
    gap_noise: float
    fit: FlowFit


def fit_flow(t: np.ndarray, h: np.ndarray, force: np.ndarray, h0: float, R0: float,
             velocity_window: float = 0.5, initial_span: float = 1.0,
             rng: np.random.Generator | None = None, replicates: int = 32,
             lead: tuple[np.ndarray, np.ndarray] | None = None) -> FlowPhase:
    """Recompute the strain rate of a flow phase and fit the evolution-law model with honest uncertainties.

    The stress is Σ = F/(πR²) with R = R0 √(h0/h) (4.7)–(4.8), ε̇ = −ḣ/h and ε̇0 with ḣ from one
    Chebyshev fit of h(t) over the phase (:func:`smcflow.calibration.velocity.flow_velocity`);
    ``velocity_window`` sets the local smoothing that estimates the gap noise, ``initial_span`` is
    kept for compatibility (unused). ``lead`` (time and gap before P2, e.g. from P1: the press
    closes at its command speed through the compaction) extends that polynomial fit backwards,
    so that P2 is not the end of the fitted range, where a polynomial's derivative is least
    certain; ε̇ is still used from P2 on only. The gap noise σ_h perturbs ε̇ in a
    correlated way that the Jacobian covariance cannot see; it is propagated by refitting
    ``replicates`` copies of the gap with N(0, σ_h²) noise added (explicit ``rng``), and the
    sample covariance of those fits is added to the fit's.

    Parameters
    ----------
    t, h, force : ndarray
        Time (s), thickness (m) and compressive force (N) from P2 to P3.
    h0, R0 : float
        Thickness and radius at P2, m.
    velocity_window, initial_span : float
        Smoothing lengths, s.
    rng : numpy.random.Generator, optional
        Source of the propagation noise (default: ``default_rng(0)``, reproducible).
    replicates : int, default 32
        Number of noise replicates (0: no propagation).
    lead : (ndarray, ndarray), optional
        Time (s) and thickness (m) of samples before P2 added to the gap's polynomial fit only.

    Returns
    -------
    FlowPhase
    """
    t = np.asarray(t, float)
    h = np.asarray(h, float)
    F = np.asarray(force, float)
    rng = np.random.default_rng(0) if rng is None else rng

    # the friction term of the law carries ε̇ itself: one smooth fit of h(t) over the phase
    nl = 0 if lead is None else len(lead[0])
    te = np.concatenate([np.asarray(lead[0], float), t]) if nl else t
    he = np.concatenate([np.asarray(lead[1], float), h]) if nl else h
    # v0 and its standard error at P2 (sample nl of the extended range), not at its start P1
    ve, v0, v0_se, degree = flow_velocity(te, he, at=nl)
    v = ve[nl:nl + h.size]
    R = R0 * np.sqrt(h0 / h)
    fit = fit_flow_phase(h, v / h, F / (np.pi * R ** 2), h0, R0, v0 / h0)
    w = _window(t, velocity_window)
    centre = float(savgol_coeffs(w, 2)[w // 2]) if w <= len(h) else 0.0
    sigma = float(np.std(h - smoothed(t, h, velocity_window))) / np.sqrt(max(1.0 - centre, 1e-6))
    if replicates and sigma > 0:
        # the polynomial fit is linear in the gap: all replicates at once, same degree
        HE = he[:, None] + sigma * rng.standard_normal((he.size, int(replicates)))
        VE, _, _, _ = flow_velocity(te, HE, degree=degree)
        H, V = HE[nl:nl + h.size], VE[nl:nl + h.size]
        V0 = V[0]
        active = fit.mu0 * (v0 / h0) - fit.k0 * np.log(h0 / h) > 0
        est = solve_flow_phases(H, V / H, F[:, None] / (np.pi * R0 ** 2 * h0 / H), h0, R0, V0 / h0,
                                active=None if active.all() else active)
        fit = fit.with_covariance(np.cov(est.T))
    else:
        fit = fit.with_covariance(np.diag([0.0, (fit.mu0 * v0_se / v0) ** 2, 0.0]))
    return FlowPhase(velocity=v, eps_dot=v / h, v0=v0, eps_dot0=v0 / h0, gap_noise=sigma, fit=fit)


def _check_travel(record: Record, where: str) -> None:
    """The displacement channel's travel (largest minus smallest reading) must be a plausible gap
    (the one range check of :mod:`smcflow.quantities`): a column in mm read as m travels metres."""
    d = np.asarray(record.displacement, float)
    col, unit = record.columns[1], record.units[1]
    check(f"the displacement column {col!r}, read in {unit!r}, travels", float(np.ptp(d)) if d.size else 0.0,
          "gap", where, fix=f"give the column's unit as {{suffix}} in the file or with --columns "
                            f"displacement={col}:{{suffix}}")


def process_record(record: Record, mass: float, density: float, films: float = 0.0,
                   compliance: Compliance | None = None, open_position: float | None = None,
                   displacement: str = "auto", velocity_window: float = 0.5,
                   rate_window: float = 0.3, initial_span: float = 1.0,
                   rng: np.random.Generator | None = None, diameter: float | None = None,
                   limits: Limits | None = DEFAULT_LIMITS) -> SqueezeTest:
    """Process one squeeze-test record and fit the evolution-law model ((4.13) at constant speed).

    Parameters
    ----------
    record : Record
        Raw record (:func:`smcflow.calibration.read_records`).
    mass : float
        Sample mass, kg (> 0).
    density : float
        Compound density, kg/m³ (> 0).
    films : float, default 0
        Total thickness of the protective films between sample and platens, m.
    compliance : Compliance, optional
        Machine deflection δ(F) to add to the gap.
    open_position : float, optional
        Gap at the start of the record, m (needed for stroke/extension channels).
    displacement : str, default "auto"
        Kind of displacement channel (see :func:`platen_gap`).
    velocity_window, rate_window : float
        Smoothing lengths (s) of the velocity and of the force rate.
    initial_span : float
        Length (s) of the one-sided fit giving the velocity at P2 (ε̇0).
    rng : numpy.random.Generator, optional
        Noise source of the uncertainty propagation (see :func:`fit_flow`).
    diameter : float, optional
        Charge diameter, m, for the h0 plausibility check.
    limits : Limits or None
        Plausibility limits (:mod:`smcflow.calibration.plausibility`); None skips the checks.

    Returns
    -------
    SqueezeTest

    Raises
    ------
    InputError
        Non-positive mass/density, no flow phase, a non-positive gap, an implausible fit.
    """
    where = f"{record.source}" + (f" [{record.name}]" if record.name not in record.source else "")
    # the one range check of smcflow.quantities: 95 (grams as kg) or 1.86 (g/cm³ as kg/m³) are
    # unit mistakes, refused with what to write, whichever way they came in (flag, sheet, API)
    mass = check("the sample mass", mass, "sample_mass", where)
    density = check("the density", density, "density", where)
    films = check("film thickness", films, "gap", where, low=0.0)
    t = record.time
    F = np.asarray(record.force, float)
    if F[np.argmax(np.abs(F))] < 0:
        F = -F
    _check_travel(record, where)
    reading = platen_gap(record, F, open_position, displacement)

    def corrected(force):
        g = reading + compliance.deflection_at(np.maximum(force, 0.0)) if compliance is not None else reading
        return g - films

    gap = corrected(F)
    seg = segment(t, F, window=rate_window, where=where, gap=gap)
    # the load cell's offset (force before the contact) is no stress: remove it, then correct
    # the gap for the compliance with the offset-free force
    F = F - seg.force_offset
    gap = corrected(F)
    v = closing_velocity(t, gap, velocity_window)
    # the fit ends a little before P3: at P3 the servo is already slowing the platen down, a
    # step in ε̇ that one smooth h(t) cannot follow and that would reach μ through the samples
    # that identify it (the most viscous, at the end)
    dt = float(np.median(np.diff(t)))
    i_end = int(np.searchsorted(t, t[seg.i3] - max(0.1, 1.5 * dt), side="right")) - 1
    i_end = max(i_end, seg.i2 + 8)
    sl = slice(seg.i2, i_end + 1)
    h = gap[sl]
    if np.any(h <= 0):
        raise InputError(f"{where}: the corrected gap is not positive in the flow phase "
                         f"(min {h.min() * 1e3:.3g} mm): check --films, --compliance and --open-position")
    # h0 at P2 itself, between samples
    h0 = float(np.interp(seg.t2, t, gap)) if seg.t2 is not None else float(gap[seg.i2])
    R0 = _R0(mass, density, h0)
    eps = np.log(h0 / h)
    # the flow phase's velocity from the flow phase alone: a window straddling P3, where the
    # platen stops, would drag the fastest-straining (most viscous) end of the curve down
    # ... but from P1 on: the press closes at its command speed through the compaction, so the
    # gap's polynomial need not end at P2, where its derivative (ε̇0, the early ε̇) would be least
    # certain and its low-order shape (the speed's sag, which μ feels) least constrained; not
    # from P0: below half the compaction force the compliance's seating curve is least certain
    lead = (t[seg.i1:seg.i2], gap[seg.i1:seg.i2]) if seg.i1 < seg.i2 else None
    fp = fit_flow(t[sl], h, F[sl], h0, R0, velocity_window, initial_span, rng=rng, lead=lead)
    if fp.eps_dot0 <= 0:
        raise InputError(f"{where}: no flow phase: the platens are not closing at P2")
    v = v.copy()
    v[sl] = fp.velocity
    eps_dot = fp.eps_dot
    R = R0 * np.sqrt(h0 / h)
    stress = F[sl] / (np.pi * R ** 2)
    eps_dot0, v0, fit = fp.eps_dot0, fp.v0, fp.fit
    h0_se = float(np.hypot(v0 * dt / np.sqrt(12.0), fp.gap_noise))
    test = SqueezeTest(name=record.name, source=record.source, time=t, gap=gap, force=F, velocity=v,
                       segments=seg, h0=h0, R0=R0, h0_se=h0_se, R0_se=0.5 * R0 * h0_se / h0,
                       eps_dot0=eps_dot0, speed0=float(v0), mass=mass, density=density,
                       h=h, eps=eps, eps_dot=eps_dot, R=R, stress=stress, fit=fit)
    if limits is not None:
        check_plausible(test, diameter, limits, where)
    return test
