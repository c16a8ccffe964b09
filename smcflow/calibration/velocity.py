"""Closing velocity recomputed from the displacement (thesis §4.3.4, Fig. 4.11).

The platen does not move at the commanded speed: the velocity is the time derivative of the
measured gap, taken by a local quadratic least-squares fit (Savitzky–Golay) over a short window so
that encoder noise is not amplified.
"""
from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter

__all__ = ["closing_velocity", "initial_velocity", "smoothed"]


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
