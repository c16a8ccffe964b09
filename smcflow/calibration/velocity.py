"""Closing velocity recomputed from the displacement (thesis §4.3.4, Fig. 4.11).

The platen does not move at the commanded speed: the velocity is the time derivative of the
measured gap, taken by a local quadratic least-squares fit (Savitzky–Golay) over a short window so
that encoder noise is not amplified. Over the flow phase, where the friction stress of the evolution
law is proportional to the strain rate itself, the velocity is the derivative of one smooth
polynomial fit of the whole phase (:func:`flow_velocity`): a local window's edge noise (a few % of
the speed at 50 Hz and 1 µm) would otherwise reach the friction term directly.
"""
from __future__ import annotations

import numpy as np
from smcflow.calibration._signal import savgol_filter
from smcflow.errors import InputError

__all__ = ["closing_velocity", "initial_velocity", "smoothed", "flow_velocity"]


def _window(t: np.ndarray, window: float) -> int:
    dt = float(np.median(np.diff(t)))
    n = int(round(window / dt)) | 1
    return max(5, min(n, (len(t) - 1) | 1 if len(t) % 2 == 0 else len(t)))


def smoothed(t: np.ndarray, x: np.ndarray, window: float = 0.2) -> np.ndarray:
    """``x`` smoothed by a local quadratic fit over ``window`` seconds."""
    n = _window(t, window)
    if n > len(x):
        return np.asarray(x, float).copy()
    return savgol_filter(np.asarray(x, float), n, 2)


def closing_velocity(t: np.ndarray, gap: np.ndarray, window: float = 0.2) -> np.ndarray:
    """Closing velocity v = −dh/dt, m/s (positive while the platens close).

    Parameters
    ----------
    t : ndarray
        Time, s, increasing (uneven steps allowed: the derivative is taken per sample and divided
        by the smoothed dt/di).
    gap : ndarray (n,) or (n, k)
        Platen gap h, m (columns: several gaps on the same time base).
    window : float, default 0.2
        Length of the local quadratic fit, s.

    Returns
    -------
    ndarray
        −ḣ, m/s.
    """
    t = np.asarray(t, float)
    h = np.asarray(gap, float)
    n = _window(t, window)
    if n > len(h) or len(h) < 5:
        return -np.gradient(h, t, axis=0)
    dh = savgol_filter(h, n, 2, deriv=1, axis=0)
    dt = savgol_filter(t, n, 2, deriv=1)
    return -dh / (dt if h.ndim == 1 else dt[:, None])


def initial_velocity(t: np.ndarray, gap: np.ndarray, span: float = 1.0) -> tuple[float, float]:
    """Closing velocity −ḣ at ``t[0]`` from a cubic fit of the gap over the first ``span`` s.

    A longer, one-sided fit than :func:`closing_velocity`: the start of the flow sits at the edge
    of the flow phase, where a short window would pass the encoder noise into ε̇0.

    Returns
    -------
    v0 : float (or ndarray for a 2-D ``gap``)
        −ḣ(t[0]), m/s.
    se : float (None for a 2-D ``gap``)
        Its standard error from the fit residuals, m/s.
    """
    t = np.asarray(t, float)
    h = np.asarray(gap, float)
    n = int(np.searchsorted(t, t[0] + span))
    n = max(min(n, len(t)), min(len(t), 5))
    tau = t[:n] - t[0]
    deg = 3 if n >= 12 else 1
    A = np.vander(tau / tau[-1], deg + 1)            # scaled abscissa: a well-conditioned fit
    c, res, *_ = np.linalg.lstsq(A, h[:n], rcond=None)
    if h.ndim > 1:
        return -c[-2] / tau[-1], None
    dof = max(n - deg - 1, 1)
    s2 = float(res[0]) / dof if res.size else 0.0
    cov = s2 * np.linalg.inv(A.T @ A)
    return float(-c[-2] / tau[-1]), float(np.sqrt(max(cov[-2, -2], 0.0)) / tau[-1])


def chebyshev_degree(x: np.ndarray, y: np.ndarray, lowest: int, highest: int) -> int:
    """The degree, ``lowest`` … ``highest``, of the Chebyshev least-squares fit of ``y`` on ``x``
    (in [−1, 1]) that minimises the Bayesian information criterion n ln(RSS/n) + (d + 1) ln n."""
    from numpy.polynomial import chebyshev as C

    n, best = y.size, None
    for d in range(lowest, highest + 1):
        rss = float(np.sum((C.chebval(x, C.chebfit(x, y, d)) - y) ** 2))
        bic = n * np.log(max(rss / n, 1e-300)) + (d + 1) * np.log(n)
        if best is None or bic < best[0]:
            best = (bic, d)
    return best[1]


def flow_velocity(t: np.ndarray, gap: np.ndarray, degree: int | None = None,
                  max_degree: int = 8, at: int = 0) -> tuple[np.ndarray, float, float, int]:
    """Closing velocity over a flow phase from one Chebyshev least-squares fit of the gap h(t).

    The press's speed varies slowly over a flow phase (a sag of a few % towards its end), so one
    polynomial in t over the whole phase follows it while averaging the encoder noise over every
    sample. The degree (2 … ``max_degree``) is chosen by the Bayesian information criterion
    unless given. ``v0`` and its standard error are taken at the sample ``at``: where the fitted
    range starts before the phase (the lead from P1 of
    :func:`smcflow.calibration.squeeze_test.fit_flow`), the phase's first sample is not ``t[0]``,
    and a polynomial's derivative is least certain at the ends of its range (its standard error at
    ``t[0]`` is several times that at an interior sample).

    Parameters
    ----------
    t : ndarray (n,)
        Time, s, increasing.
    gap : ndarray (n,) or (n, k)
        Gap h, m (columns: replicates on the same time base, fitted with the same degree).
    degree : int, optional
        Polynomial degree (default: BIC on the first column).
    max_degree : int, default 8
        Largest degree tried.
    at : int, default 0
        Index (0 … n − 1) of the sample where ``v0`` and ``v0_se`` are evaluated.

    Returns
    -------
    v : ndarray
        −ḣ, m/s, same shape as ``gap``.
    v0 : float or ndarray
        −ḣ(t[at]) (``v[at]``).
    v0_se : float
        Standard error of v0 at ``t[at]`` from the fit residuals (first column), m/s.
    degree : int
        Degree used.

    Raises
    ------
    InputError
        If ``at`` is not an integer index of ``t``.
    """
    from numpy.polynomial import chebyshev as C

    t = np.asarray(t, float)
    h = np.asarray(gap, float)
    n = t.size
    if isinstance(at, bool) or not isinstance(at, (int, np.integer)) or not 0 <= at < n:
        raise InputError(f"flow_velocity: at = {at!r}: expected the integer index of a sample, "
                         f"0 … {n - 1} (the fit has {n} samples)")
    at = int(at)
    span = float(t[-1] - t[0])
    x = 2.0 * (t - t[0]) / span - 1.0
    h1 = h if h.ndim == 1 else h[:, 0]
    top = int(max(1, min(max_degree, n - 3)))
    if degree is None:
        degree = chebyshev_degree(x, h1, min(2, top), top)
    degree = int(min(degree, top))
    coef = C.chebfit(x, h, degree)
    dcoef = C.chebder(coef) * (2.0 / span)
    v = -C.chebval(x, dcoef)
    v = v.T if h.ndim > 1 else v
    # standard error of v(t[at]) from the residual variance and the design matrix (x[0] = −1 exactly)
    A = C.chebvander(x, degree)
    c1 = coef if h.ndim == 1 else coef[:, 0]
    res = h1 - A @ c1
    s2 = float(res @ res) / max(n - degree - 1, 1)
    gd = np.array([C.chebval(x[at], C.chebder(np.eye(degree + 1)[k]))
                   for k in range(degree + 1)]) * (2.0 / span)
    cov = s2 * np.linalg.pinv(A.T @ A)
    v0_se = float(np.sqrt(max(gd @ cov @ gd, 0.0)))
    v0 = v[at] if h.ndim == 1 else v[at, :]
    return v, (float(v0) if h.ndim == 1 else v0), v0_se, degree
