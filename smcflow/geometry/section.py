"""Cross-section of a fibre bundle: its area S and second moment of area I (thesis §3.4.2.1).

Both the closed-form mean contact force and packing stress (``smcflow.statmech``) and the beam
elements of the compaction solver (``smcflow.compaction.beam``) need them, so they sit in the
geometry layer. SI units: m², m⁴.
"""
from __future__ import annotations

import numpy as np

from smcflow.errors import InputError

__all__ = ["section_properties"]


def section_properties(width: float, thickness: float, shape: str = "rectangle") -> tuple[float, float]:
    """Area S and second moment I (bending about the in-plane axis) of a bundle section.

    Rectangle w × e: S = w e, I = w e³/12 (thesis §3.4.2.1). Ellipse of axes w, e:
    S = π w e/4, I = π w e³/64.

    Parameters
    ----------
    width, thickness : float
        Section width w and thickness e, m.
    shape : {"rectangle", "ellipse"}

    Returns
    -------
    (S, I) : tuple of float
        m² and m⁴.
    """
    if not (np.isfinite(width) and width > 0):
        raise InputError(f"width: expected a strictly positive section width in m, got {width!r}")
    if not (np.isfinite(thickness) and thickness > 0):
        raise InputError(f"thickness: expected a strictly positive section thickness in m, got {thickness!r}")
    if shape == "rectangle":
        return width * thickness, width * thickness ** 3 / 12.0
    if shape == "ellipse":
        return np.pi * width * thickness / 4.0, np.pi * width * thickness ** 3 / 64.0
    raise InputError(f"section: expected 'rectangle' or 'ellipse', got {shape!r}")
