"""Input checks shared by the rheology functions (internal)."""
from __future__ import annotations

import math

import numpy as np

from smcflow.errors import InputError


def positive(name: str, value, allow_zero: bool = False) -> float:
    """Return ``value`` as float, or raise ``InputError`` if it is not a finite positive number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        what = "non-negative" if allow_zero else "positive"
        raise InputError(f"{name} must be a finite {what} number (SI units), got {value!r}")
    return v


def finite(name: str, value) -> float:
    """Return ``value`` as float, or raise ``InputError`` if it is not finite."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {value!r}")
    return v


def array(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array, or raise ``InputError`` if it holds non-finite values."""
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must hold finite numbers only")
    return a
