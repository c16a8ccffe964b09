"""Input checks shared by the rheology functions (internal).

They are those of :mod:`smcflow.quantities`, the one place where smcflow checks what comes in,
so that every message has the same form ("NAME: expected ..., got ...").
"""
from __future__ import annotations

import math

import numpy as np

from smcflow.errors import InputError
from smcflow.quantities import positive as _positive

__all__ = ["positive", "finite", "array"]


def positive(name: str, value, allow_zero: bool = False) -> float:
    """Return ``value`` as float, or raise ``InputError`` if it is not a finite positive number."""
    if isinstance(value, bool) or np.ndim(value) != 0:
        raise InputError(f"{name}: expected a number (SI units), got {value!r}")
    return _positive(name, value, allow_zero=allow_zero)


def finite(name: str, value) -> float:
    """Return ``value`` as float, or raise ``InputError`` if it is not finite."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number (SI units), got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name}: expected a finite number, got {value!r}")
    return v


def array(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array, or raise ``InputError`` if it holds non-finite values."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected numbers (SI units), got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name}: expected finite numbers only")
    return a
