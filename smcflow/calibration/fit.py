"""Least-squares identification of μ, μ0#, k0 on the flow phase (thesis §4.3.5, Eq. (4.13)).

Σ = (3/2)(R/h)² μ ε̇ + μ0# ε̇0 − k0 ε is linear in (μ, μ0#, k0): the non-linear least-squares
problem of the thesis converges in one Gauss–Newton step, which is solved here directly (QR of
the column-scaled Jacobian). Standard errors and correlations come from the Jacobian:
cov = (JᵀJ)⁻¹ M (JᵀJ)⁻¹ with M = Σ_ij w_|i−j| r_i r_j J_i J_jᵀ (White's heteroscedasticity-robust
form for lag 0, Newey–West with Bartlett weights otherwise), times n/(n − 3): the force noise
grows with the force, so residuals do not share one variance. The uncertainty of ε̇0 (measured,
not fitted) is added to that of μ0#, which enters only as μ0# ε̇0; the effect of the gap noise
on the recomputed strain rate is added by :func:`smcflow.calibration.process_record`
(:meth:`FlowFit.with_covariance`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smcflow.errors import InputError
from smcflow.rheology.squeeze import squeeze_stress_first_order

__all__ = ["FlowFit", "fit_flow_phase", "solve_flow_phase", "model_stress", "jacobian", "PARAMETERS"]

PARAMETERS = ("mu", "mu0", "k0")


@dataclass(frozen=True)
class FlowFit:
    """Fitted parameters of Eq. (4.13) with their uncertainties, SI units.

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

    def with_covariance(self, extra: np.ndarray) -> "FlowFit":
        """A copy whose covariance has ``extra`` (3×3) added; standard errors and correlations follow."""
        cov = (self.cov if self.cov is not None else np.diag(self.se ** 2)) + np.asarray(extra, float)
        se = np.sqrt(np.diag(cov))
        corr = _corr(cov, se)
        return FlowFit(mu=self.mu, mu0=self.mu0, k0=self.k0, se=se, corr=corr, rms=self.rms, r2=self.r2,
                       n=self.n, cov=cov)

    @property
    def values(self) -> np.ndarray:
        """(μ, μ0#, k0)."""
        return np.array([self.mu, self.mu0, self.k0])


def jacobian(h: np.ndarray, eps_dot: np.ndarray, h0: float, R0: float, eps_dot0: float) -> np.ndarray:
    """∂Σ/∂(μ, μ0#, k0) of Eq. (4.13), shape (n, 3)."""
    R = R0 * np.sqrt(h0 / h)
    return np.column_stack([1.5 * (R / h) ** 2 * eps_dot, np.full_like(h, eps_dot0), -np.log(h0 / h)])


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


def solve_flow_phase(h: np.ndarray, eps_dot: np.ndarray, stress: np.ndarray, h0: float, R0: float,
                     eps_dot0: float) -> np.ndarray:
    """(μ, μ0#, k0) of Eq. (4.13) by least squares, without uncertainties (for resampling)."""
    J = jacobian(h, eps_dot, h0, R0, eps_dot0)
    scale = np.linalg.norm(J, axis=0)
    p, *_ = np.linalg.lstsq(J / scale, stress, rcond=None)
    return p / scale


def fit_flow_phase(h: np.ndarray, eps_dot: np.ndarray, stress: np.ndarray, h0: float, R0: float,
                   eps_dot0: float, eps_dot0_se: float = 0.0, lag: int | None = None) -> FlowFit:
    """Fit Eq. (4.13) to the measured compression stress of the flow phase.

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
    J = jacobian(h, e, h0, R0, eps_dot0)
    scale = np.linalg.norm(J, axis=0)
    if np.any(scale == 0):
        raise InputError("flow phase is degenerate (no strain or no strain rate)")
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
    return FlowFit(mu=float(p[0]), mu0=float(p[1]), k0=float(p[2]), se=se, corr=corr,
                   rms=float(np.sqrt(rss / n)), r2=r2, n=n, cov=cov)


def model_stress(fit: FlowFit, h: np.ndarray, eps_dot: np.ndarray, h0: float, R0: float,
                 eps_dot0: float) -> np.ndarray:
    """Σ of Eq. (4.13) with the fitted parameters, Pa."""
    h = np.asarray(h, float)
    R = R0 * np.sqrt(h0 / h)
    return squeeze_stress_first_order(fit.mu, fit.mu0, fit.k0, R, h, eps_dot, np.log(h0 / h), eps_dot0)
