"""Least-squares identification of μ, μ0#, k0 on the flow phase (thesis §4.3.5, Eqs. (4.12)–(4.13)).

The model is the stress (4.12) along the record's own gap history h(t), with the evolution law
of :mod:`smcflow.rheology.evolution` (docs/model.md, "Evolution law"):

    Σ = (3/2)(R/h)² μ ε̇ + H K ε# ε̇,    H K ε# ε̇ = (μ0# − k0 ε/ε̇0)⁺ e^(−ε) ε̇,

with ε = ln(h0/h), ε̇ = −ḣ/h measured, ε̇0 the strain rate at h0. It is linear in (μ, μ0#, k0)
where the network holds (μ0# ε̇0 > k0 ε) and reduces to (4.13), μ0# ε̇0 − k0 ε, at constant speed;
where the network has let go (κ > 0 and ε > ε0#/κ) the friction columns vanish. The active set is
found by a few refits (it is fixed after one or two). Each linear problem is solved directly
(QR of the column-scaled Jacobian). Standard errors and correlations come from the Jacobian:
cov = (JᵀJ)⁻¹ M (JᵀJ)⁻¹ with M = Σ_ij w_|i−j| r_i r_j J_i J_jᵀ (White's heteroscedasticity-robust
form for lag 0, Newey–West with Bartlett weights otherwise), times n/(n − 3): the force noise
grows with the force, so residuals do not share one variance. The uncertainty of ε̇0 (measured,
not fitted) is added to that of μ0#; the effect of the gap noise on the recomputed strain rate is
added by :func:`smcflow.calibration.process_record` (:meth:`FlowFit.with_covariance`).

Those are the *statistical* errors (force and gap noise). The gap also carries errors that no
residual shows: the film thickness is known to its tolerance only and the compliance correction
δ(F) to a few µm. μ is carried by the curvature of the (R/h)² term over the flow, a small part
of the stress, so a 10 µm film error alone moves μ by ~3 % (docs/model.md §8, "Identifiability").
:func:`fit_flow_phase` refits with the gap shifted by ``gap_offset_se`` (films) and by
``gap_force_se`` × F/F_max (compliance) and reports those shifts as the *systematic* errors
(:attr:`FlowFit.se_systematic`); :attr:`FlowFit.se_total` combines both, and the plausibility
check refuses a record whose μ is not identified by it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smcflow.errors import InputError
from smcflow.rheology.squeeze import squeeze_stress_evolved

__all__ = ["FlowFit", "fit_flow_phase", "solve_flow_phase", "solve_flow_phases", "model_stress", "jacobian",
           "PARAMETERS", "GAP_OFFSET_SE", "GAP_FORCE_SE", "systematic_errors",
           "check_closing", "largest_opening"]

PARAMETERS = ("mu", "mu0", "k0")

#: Standard uncertainty of a constant gap offset, m: the film thickness's tolerance (10 % of the
#: thesis's 0.1 mm of films, §4.3.4) when the caller states none (docs/model.md §8).
GAP_OFFSET_SE = 10e-6
#: Standard uncertainty of the compliance correction at the record's largest force, m (a
#: deflection measured on a compliance record to a few µm; taken ∝ F).
GAP_FORCE_SE = 3e-6


@dataclass(frozen=True)
class FlowFit:
    """Fitted parameters of the evolution-law model (4.12)/(4.13) with their uncertainties, SI units.

    Attributes
    ----------
    mu, mu0, k0 : float
        Viscosity μ (Pa·s), initial friction viscosity μ0# (Pa·s), relaxation stiffness k0 (Pa).
    se : ndarray (3,)
        Standard errors of (μ, μ0#, k0).
    corr : ndarray (3, 3)
        Parameter correlation matrix.
    rms : float
        RMS stress residual, Pa.
    r2 : float
        Coefficient of determination of the stress fit.
    n : int
        Number of samples fitted.
    cov : ndarray (3, 3), optional
        Statistical covariance (``se`` is the root of its diagonal).
    se_systematic : ndarray (3,), optional
        Systematic standard errors of (μ, μ0#, k0) from the gap's film and compliance
        uncertainty (zeros when not assessed).
    """

    mu: float
    mu0: float
    k0: float
    se: np.ndarray
    corr: np.ndarray
    rms: float
    r2: float
    n: int
    cov: np.ndarray | None = None
    se_systematic: np.ndarray | None = None

    def with_covariance(self, extra: np.ndarray) -> "FlowFit":
        """A copy whose covariance has ``extra`` (3×3) added; standard errors and correlations follow."""
        cov = (self.cov if self.cov is not None else np.diag(self.se ** 2)) + np.asarray(extra, float)
        se = np.sqrt(np.diag(cov))
        corr = _corr(cov, se)
        return FlowFit(mu=self.mu, mu0=self.mu0, k0=self.k0, se=se, corr=corr, rms=self.rms, r2=self.r2,
                       n=self.n, cov=cov, se_systematic=self.se_systematic)

    @property
    def se_total(self) -> np.ndarray:
        """Statistical and systematic standard errors combined, √(se² + se_systematic²)."""
        sys = np.zeros(3) if self.se_systematic is None else np.asarray(self.se_systematic, float)
        return np.hypot(np.asarray(self.se, float), sys)

    @property
    def values(self) -> np.ndarray:
        """(μ, μ0#, k0)."""
        return np.array([self.mu, self.mu0, self.k0])


def jacobian(h: np.ndarray, eps_dot: np.ndarray, h0: float, R0: float, eps_dot0: float,
             active: np.ndarray | None = None) -> np.ndarray:
    """∂Σ/∂(μ, μ0#, k0) of the evolution-law model, shape (n, 3).

    Columns (3/2)(R/h)² ε̇, e^(−ε) ε̇ and −ε e^(−ε) ε̇/ε̇0 (docs/model.md, "Evolution law"); at
    constant speed the last two are ε̇0 and −ε, those of Eq. (4.13). ``active`` (bool, n) marks the
    samples where the network holds; elsewhere the friction columns are zero.
    """
    h = np.asarray(h, float)
    e = np.asarray(eps_dot, float)
    R = R0 * np.sqrt(h0 / h)
    eps = np.log(h0 / h)
    w = np.exp(-eps) * e
    if active is not None:
        w = np.where(active, w, 0.0)
    return np.column_stack([1.5 * (R / h) ** 2 * e, w, -eps * w / eps_dot0])


def _holds(p: np.ndarray, h: np.ndarray, h0: float, eps_dot0: float) -> np.ndarray:
    """Where the network still carries friction: μ0# ε̇0 − k0 ε > 0 (ε# > 0)."""
    return p[1] * eps_dot0 - p[2] * np.log(h0 / np.asarray(h, float)) > 0


def _corr(cov: np.ndarray, se: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    corr = np.where(np.isfinite(corr), corr, 0.0)
    np.fill_diagonal(corr, 1.0)
    return corr


def _hac_meat(Js: np.ndarray, res: np.ndarray, lag: int) -> np.ndarray:
    """Newey–West estimate of Σ_ij w_|i−j| r_i r_j J_i J_jᵀ with Bartlett weights (lag L)."""
    g = Js * res[:, None]
    meat = g.T @ g
    for k in range(1, lag + 1):
        c = g[:-k].T @ g[k:]
        meat += (1.0 - k / (lag + 1.0)) * (c + c.T)
    return meat


def _lstsq(h, eps_dot, stress, h0, R0, eps_dot0, iterations: int = 6):
    """Least squares with the active set of the network found by refitting."""
    active = None
    for _ in range(iterations):
        J = jacobian(h, eps_dot, h0, R0, eps_dot0, active)
        scale = np.linalg.norm(J, axis=0)
        scale = np.where(scale > 0, scale, 1.0)
        p, *_ = np.linalg.lstsq(J / scale, stress, rcond=None)
        p = p / scale
        new = _holds(p, h, h0, eps_dot0)
        if active is not None and np.array_equal(new, active) or (active is None and new.all()):
            break
        active = new
    return p, active


def solve_flow_phase(h: np.ndarray, eps_dot: np.ndarray, stress: np.ndarray, h0: float, R0: float,
                     eps_dot0: float) -> np.ndarray:
    """(μ, μ0#, k0) of the evolution-law model by least squares, without uncertainties (for resampling)."""
    return _lstsq(np.asarray(h, float), np.asarray(eps_dot, float), np.asarray(stress, float),
                  h0, R0, eps_dot0)[0]


def solve_flow_phases(h: np.ndarray, eps_dot: np.ndarray, stress: np.ndarray, h0: float, R0: float,
                      eps_dot0: np.ndarray, active: np.ndarray | None = None) -> np.ndarray:
    """(μ, μ0#, k0) for many replicates at once (columns of ``h``, ``eps_dot``, ``stress``), shape (k, 3).

    The network's active set is held fixed (that of the unperturbed fit); each replicate's
    column-scaled normal equations are solved together (3 × 3 each).
    """
    h = np.asarray(h, float)
    e = np.asarray(eps_dot, float)
    S = np.asarray(stress, float)
    ed0 = np.asarray(eps_dot0, float)
    R2 = R0 * R0 * h0 / h
    eps = np.log(h0 / h)
    w = np.exp(-eps) * e
    if active is not None:
        w = np.where(np.asarray(active)[:, None], w, 0.0)
    J = np.stack([1.5 * R2 / h ** 2 * e, w, -eps * w / ed0[None, :]], axis=-1)     # (n, k, 3)
    scale = np.sqrt(np.einsum("nki,nki->ki", J, J))
    scale = np.where(scale > 0, scale, 1.0)
    Js = J / scale[None]
    A = np.einsum("nki,nkj->kij", Js, Js)
    b = np.einsum("nki,nk->ki", Js, S)
    return np.linalg.solve(A, b[..., None])[..., 0] / scale


def largest_opening(h: np.ndarray) -> float:
    """Largest rise of a gap history above its running minimum, m (0 for a gap that only closes)."""
    g = np.asarray(h, float)
    return float(np.max(g - np.minimum.accumulate(g))) if g.size > 1 else 0.0


def check_closing(h: np.ndarray, h0: float, max_opening: float = 0.05, where: str = "flow phase") -> None:
    """Raise :class:`InputError` if the gap opens during the flow phase.

    The flow phase of a squeeze test closes the platens: the gap may rise above its running
    minimum by the encoder noise (µm), not by ``max_opening`` of the flow stroke h0 − min h. A
    displacement column that is not the gap (or junk) does; fitting it gives a number that is
    no viscosity (issue 16).
    """
    h = np.asarray(h, float)
    stroke = float(h0 - np.min(h)) if h.size else 0.0
    up = largest_opening(h)
    if not (stroke > 0 and up <= max_opening * stroke):
        raise InputError(f"{where}: the platens open by {up * 1e3:.3g} mm during the flow phase (flow "
                         f"stroke {stroke * 1e3:.3g} mm; at most {max_opening:.0%} of it expected): the "
                         "displacement column is not a closing gap — check the column mapping "
                         "(--columns) and --displacement")


def _shifted(h, eps_dot, stress, h0, R0, eps_dot0, dh, dh0):
    """The same record with the gap shifted by ``dh`` (h0 by ``dh0``) at the charge's fixed volume.

    V = π R0² h0 is the mass's (Eq. (4.6)); the force F = Σ V/h is measured, so
    Σ' = Σ h'/h, R0' = R0 √(h0/h0'), ε̇' = ε̇ h/h', ε̇0' = ε̇0 h0/h0'.
    """
    h1 = h + dh
    h01 = h0 + dh0
    return (h1, eps_dot * h / h1, stress * h1 / h, h01, R0 * np.sqrt(h0 / h01), eps_dot0 * h0 / h01)


def systematic_errors(h: np.ndarray, eps_dot: np.ndarray, stress: np.ndarray, h0: float, R0: float,
                      eps_dot0: float, gap_offset_se: float = GAP_OFFSET_SE,
                      gap_force_se: float = GAP_FORCE_SE) -> np.ndarray:
    """Systematic standard errors of (μ, μ0#, k0) from the gap's film and compliance uncertainty.

    The fit is repeated with the gap shifted by ``gap_offset_se`` everywhere (a film thickness
    off by its tolerance) and by ``gap_force_se`` F/F_max (a compliance correction off in
    proportion to the force); the two parameter shifts are added in quadrature.
    """
    h = np.asarray(h, float)
    e = np.asarray(eps_dot, float)
    s = np.asarray(stress, float)
    p0 = _lstsq(h, e, s, h0, R0, eps_dot0)[0]
    F = s * h0 / h                         # ∝ force (Σ V/h with V ∝ h0 R0², R0 fixed here)
    g = F / np.max(np.abs(F)) if np.max(np.abs(F)) > 0 else np.zeros_like(F)
    out = np.zeros(3)
    for dh, dh0 in ((gap_offset_se, gap_offset_se), (gap_force_se * g, gap_force_se * g[0])):
        if not np.any(dh):
            continue
        hs, es, ss, h0s, R0s, ed0s = _shifted(h, e, s, h0, R0, eps_dot0, dh, dh0)
        p = _lstsq(hs, es, ss, h0s, R0s, ed0s)[0]
        out += (p - p0) ** 2
    return np.sqrt(out)


def fit_flow_phase(h: np.ndarray, eps_dot: np.ndarray, stress: np.ndarray, h0: float, R0: float,
                   eps_dot0: float, eps_dot0_se: float = 0.0, lag: int | None = None,
                   gap_offset_se: float = GAP_OFFSET_SE, gap_force_se: float = GAP_FORCE_SE) -> FlowFit:
    """Fit the evolution-law model ((4.13) at constant speed) to the flow-phase stress.

    Parameters
    ----------
    h : ndarray
        Sample thickness (corrected gap), m.
    eps_dot : ndarray
        Compression strain rate −ḣ/h, 1/s.
    stress : ndarray
        Σ = F/(πR²) with R from Eq. (4.7), Pa.
    h0, R0 : float
        Thickness and radius at P2, m.
    eps_dot0 : float
        Strain rate at P2, 1/s.
    eps_dot0_se : float, default 0
        Standard error of ε̇0, 1/s (propagated to μ0#).
    lag : int, optional
        Largest residual lag of the Newey–West covariance (default 0: the heteroscedasticity-
        robust covariance of independent residuals; long lags bias it low, because the residuals
        are orthogonal to the slowly varying Jacobian columns).
    gap_offset_se, gap_force_se : float
        Systematic gap uncertainties, m: a constant offset (films) and one ∝ the force
        (compliance) at the largest force (:func:`systematic_errors`; 0 turns them off).

    Returns
    -------
    FlowFit

    Raises
    ------
    InputError
        Fewer than 4 samples, or a degenerate flow phase.
    """
    h = np.asarray(h, float)
    e = np.asarray(eps_dot, float)
    s = np.asarray(stress, float)
    n = h.size
    if n < 4:
        raise InputError(f"flow phase has {n} samples; at least 4 are needed to fit 3 parameters")
    check_closing(h, h0)
    if not (np.isfinite(eps_dot0) and eps_dot0 > 0):
        raise InputError(f"flow phase: eps_dot0: expected the strain rate at its start, a positive number "
                         f"(1/s), got {eps_dot0!r}")
    _, active = _lstsq(h, e, s, h0, R0, eps_dot0)
    J = jacobian(h, e, h0, R0, eps_dot0, active)
    scale = np.linalg.norm(J, axis=0)
    if np.any(scale == 0):
        raise InputError("flow phase is degenerate (no strain, no strain rate, or no friction left)")
    Js = J / scale
    q, r = np.linalg.qr(Js)
    if abs(np.linalg.det(r)) < 1e-12:
        raise InputError("flow phase is degenerate: μ, μ0#, k0 cannot be separated")
    ps = np.linalg.solve(r, q.T @ s)
    p = ps / scale
    res = s - J @ p
    rss = float(res @ res)
    dof = max(n - 3, 1)
    rinv = np.linalg.inv(r)
    L = 0 if lag is None else max(0, min(int(lag), n // 2))
    bread = rinv @ rinv.T
    cov = (n / dof) * (bread @ _hac_meat(Js, res, L) @ bread) / np.outer(scale, scale)
    cov[1, 1] += (p[1] * eps_dot0_se / eps_dot0) ** 2
    se = np.sqrt(np.diag(cov))
    corr = _corr(cov, se)
    sst = float(np.sum((s - s.mean()) ** 2))
    r2 = 1.0 - rss / sst if sst > 0 else 1.0
    sys = systematic_errors(h, e, s, h0, R0, eps_dot0, gap_offset_se, gap_force_se)
    return FlowFit(mu=float(p[0]), mu0=float(p[1]), k0=float(p[2]), se=se, corr=corr,
                   rms=float(np.sqrt(rss / n)), r2=r2, n=n, cov=cov, se_systematic=sys)


def model_stress(fit: FlowFit, h: np.ndarray, eps_dot: np.ndarray, h0: float, R0: float,
                 eps_dot0: float) -> np.ndarray:
    """Σ of the evolution-law model with the fitted parameters, Pa (Eq. (4.13) at constant speed)."""
    h = np.asarray(h, float)
    R = R0 * np.sqrt(h0 / h)
    return squeeze_stress_evolved(fit.mu, fit.mu0, fit.k0, R, h, eps_dot, np.log(h0 / h), eps_dot0)
