"""Argument checks shared by the descriptor functions (internal)."""
from __future__ import annotations

import numpy as np

from smcflow.errors import InputError


def positive(name: str, value) -> np.ndarray | float:
    """``value`` as float or float array, all finite and > 0, else :class:`InputError`."""
    arr = np.asarray(value, dtype=float)
    if arr.size == 0:
        raise InputError(f"{name}: expected at least one value, got an empty array")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise InputError(f"{name}: expected strictly positive finite values, got {value!r}")
    return float(arr) if arr.ndim == 0 else arr


def unit_interval(name: str, value, *, open_low: bool = True) -> np.ndarray | float:
    """``value`` in (0, 1] (or [0, 1]), else :class:`InputError`."""
    arr = np.asarray(value, dtype=float)
    low_bad = (arr <= 0) if open_low else (arr < 0)
    if not np.all(np.isfinite(arr)) or np.any(low_bad) or np.any(arr > 1 + 1e-12):
        rng = "(0, 1]" if open_low else "[0, 1]"
        raise InputError(f"{name}: expected a value in {rng}, got {value!r}")
    return float(arr) if arr.ndim == 0 else arr
