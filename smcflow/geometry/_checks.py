"""Argument checks shared by the descriptor functions (internal).

They are those of :mod:`smcflow.quantities`, the one place where smcflow checks what comes in,
so that every message has the same form ("NAME: expected ..., got ...").
"""
from __future__ import annotations

from smcflow.quantities import positive as _positive
from smcflow.quantities import unit_interval

__all__ = ["positive", "unit_interval"]


def positive(name: str, value):
    """``value`` as float or float array, all finite and > 0, else :class:`InputError`."""
    return _positive(name, value)
