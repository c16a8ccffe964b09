"""The signal-processing functions calibration uses, in numpy (internal).

``scipy.signal`` costs about 3 s of CPU to import (it imports most of scipy), more than a batch of
records takes to read, and ``scipy.ndimage`` most of another second; the calibration needs only a
Savitzky–Golay filter, a running mean and the peaks of a force rate with their prominences. These
follow scipy's definitions (``savgol_coeffs``/``savgol_filter`` with ``mode="interp"``,
``find_peaks`` with ``height`` and ``prominence``, ``uniform_filter1d`` with ``mode="nearest"``):
the same peaks and prominences exactly (comparisons and one subtraction), the same running mean
bit for bit (the same sequential sum), the same filtered values to rounding (1e-15).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["savgol_coeffs", "savgol_filter", "find_peaks", "uniform_filter1d"]


def savgol_coeffs(window_length: int, polyorder: int, deriv: int = 0, delta: float = 1.0) -> np.ndarray:
    """Convolution coefficients of a Savitzky–Golay filter (odd ``window_length``, centred)."""
    if window_length % 2 == 0 or polyorder >= window_length:
        raise ValueError("window_length must be odd and larger than polyorder")
    half = window_length // 2
    x = np.arange(-half, window_length - half, dtype=float)[::-1]      # reversed: convolution
    A = x ** np.arange(polyorder + 1).reshape(-1, 1)
    y = np.zeros(polyorder + 1)
    y[deriv] = math.factorial(deriv) / delta ** deriv
    return np.linalg.lstsq(A, y, rcond=None)[0]


def savgol_filter(x, window_length: int, polyorder: int, deriv: int = 0, delta: float = 1.0,
                  axis: int = -1) -> np.ndarray:
    """Savitzky–Golay filter along ``axis``; the ``window_length // 2`` samples at each end from
    the polynomial fitted to the first (last) ``window_length`` samples (scipy's ``interp``)."""
    x = np.moveaxis(np.asarray(x, float), axis, 0)
    n = x.shape[0]
    if window_length > n:
        raise ValueError("window_length must not exceed the number of samples")
    c = savgol_coeffs(window_length, polyorder, deriv, delta)
    flat = x.reshape(n, -1)
    y = np.stack([np.convolve(flat[:, k], c, mode="same") for k in range(flat.shape[1])], axis=1)
    half = window_length // 2
    pos = np.arange(window_length, dtype=float)
    for start, lo, hi in ((0, 0, half), (n - window_length, n - half, n)):
        p = np.polyfit(pos, flat[start:start + window_length], polyorder)
        p = _polyder_columns(p, deriv)
        at = np.arange(lo - start, hi - start, dtype=float)
        y[lo:hi] = _polyval_columns(p, at) / delta ** deriv
    return np.moveaxis(y.reshape(x.shape), 0, axis)


def _polyder_columns(p: np.ndarray, m: int) -> np.ndarray:
    """m-th derivative of polynomials stored as columns (highest power first)."""
    p = p.reshape(p.shape[0], -1)
    for _ in range(m):
        deg = p.shape[0] - 1
        p = p[:-1] * np.arange(deg, 0, -1, dtype=float)[:, None] if deg > 0 else np.zeros((1, p.shape[1]))
    return p


def _polyval_columns(p: np.ndarray, at: np.ndarray) -> np.ndarray:
    p = p.reshape(p.shape[0], -1)
    out = np.zeros((at.size, p.shape[1]))
    for row in p:                     # Horner, as numpy.polyval
        out = out * at[:, None] + row
    return out


def _local_maxima(x: np.ndarray) -> np.ndarray:
    """Indices of the local maxima of ``x``; a flat top gives its middle sample (left-rounded)."""
    n = x.size
    if n < 3:
        return np.zeros(0, dtype=np.intp)
    change = np.flatnonzero(x[1:] != x[:-1]) + 1            # x[k] differs from x[k - 1]
    rising = change[(x[change] > x[change - 1]) & (change < n - 1)]
    k = np.searchsorted(change, rising, side="right")        # the next change after each rise
    ahead = np.where(k < change.size, change[np.minimum(k, max(change.size - 1, 0))], n - 1)
    ahead = np.minimum(ahead, n - 1)
    top = x[ahead] < x[rising]
    return (rising[top] + ahead[top] - 1) // 2


def _prominences(x: np.ndarray, peaks: np.ndarray) -> np.ndarray:
    """Height of each peak above the higher of its two bases (the lowest points before a higher
    sample or the end, on each side)."""
    out = np.empty(peaks.size)
    for j, p in enumerate(peaks):
        xp = x[p]
        higher = np.flatnonzero(x[:p] > xp)
        left = x[(higher[-1] + 1 if higher.size else 0):p + 1].min()
        higher = np.flatnonzero(x[p:] > xp)
        right = x[p:(p + higher[0] if higher.size else x.size)].min()
        out[j] = xp - max(left, right)
    return out


def find_peaks(x, height: float, prominence: float) -> tuple[np.ndarray, dict]:
    """Local maxima of ``x`` at least ``height`` high and ``prominence`` prominent, and
    ``{"prominences": ...}`` of those."""
    x = np.asarray(x, float)
    peaks = _local_maxima(x)
    peaks = peaks[x[peaks] >= height]
    prom = _prominences(x, peaks)
    keep = prom >= prominence
    return peaks[keep], {"prominences": prom[keep]}


def uniform_filter1d(x, size: int, mode: str = "nearest") -> np.ndarray:
    """Running mean of ``size`` samples (centred, the left half rounded down), the ends extended
    with their edge values: ``scipy.ndimage.uniform_filter1d(x, size, mode="nearest")``, with its
    running sum (a sequential sum, then divided by ``size``), so bit for bit the same."""
    if mode != "nearest":
        raise ValueError("only mode='nearest' is provided")
    x = np.asarray(x, float)
    if x.ndim != 1 or x.size == 0 or size < 1:
        raise ValueError("x must be a non-empty 1-D array and size >= 1")
    s1 = size // 2
    ext = np.concatenate([np.full(s1, x[0]), x, np.full(size - s1 - 1, x[-1])])
    first = np.cumsum(ext[:size])[-1]
    return np.cumsum(np.concatenate([[first], ext[size:] - ext[:-size]])) / size
