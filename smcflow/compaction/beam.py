"""Beam models of a fibre bundle in through-thickness compaction (thesis §3.2, §3.4.2.2).

Three swappable kinematics share one signature, ``element_stiffness(model, le)``:

* ``"shear"``: one DoF per node (vertical deflection V), Eq. (3.43),
  ``K_e = GS/l_e [[1, -1], [-1, 1]]``;
* ``"bending"``: Euler–Bernoulli, DoFs (V, θ) per node, Eq. (3.42);
* ``"timoshenko"``: DoFs (V, θ), Eq. (3.41), parameterised by Ψ(l_e)² = 12EI/(GS l_e²), Eq. (3.29).

θ is the rotation of the cross-section (for Euler–Bernoulli it equals dV/ds). The rigid modes
are V = a + b s, θ = b (bending, Timoshenko) and V = a (shear).

Besides the element matrices, :func:`cantilever_flexibility` gives the exact flexibility of a
bundle clamped at its start ``s = 0`` (V = θ = 0 there; V = 0 only for the shear model): the
deflection at ``s_i`` under a unit point load at ``s_j``. The finite elements above are exact for
nodal loads, so this closed form equals the inverse of the assembled, clamped stiffness (tested),
and is what the compaction solver uses instead of factorising each bundle.
SI units: moduli in Pa, lengths in m, forces in N.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smcflow.errors import InputError
# the section's area and second moment are geometry (one definition, used by statmech too)
from smcflow.geometry.section import section_properties

__all__ = ["BeamModel", "MODELS", "section_properties", "psi", "element_stiffness",
           "bundle_stiffness", "cantilever_flexibility", "cantilever_rotation"]

MODELS = ("shear", "bending", "timoshenko")


@dataclass(frozen=True)
class BeamModel:
    """Mechanical model of the bundles.

    Attributes
    ----------
    kind : {"shear", "bending", "timoshenko"}
        Beam kinematics, Eqs. (3.43), (3.42), (3.41).
    shear_modulus : float
        G, Pa (used by "shear" and "timoshenko").
    young_modulus : float or None
        E, Pa (used by "bending" and "timoshenko").
    section : {"rectangle", "ellipse"}
    """

    kind: str = "shear"
    shear_modulus: float = 1e9
    young_modulus: float | None = None
    section: str = "rectangle"

    def __post_init__(self):
        if self.kind not in MODELS:
            raise InputError(f"model: expected one of {', '.join(MODELS)}, got {self.kind!r}")
        if self.section not in ("rectangle", "ellipse"):
            raise InputError(f"section: expected 'rectangle' or 'ellipse', got {self.section!r}")
        for name in ("shear_modulus", "young_modulus"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, (int, float, np.integer, np.floating)):
                raise InputError(f"{name}: expected a number in Pa (SI: 1 GPa is 1e9), got {value!r}")
        if self.kind in ("shear", "timoshenko"):
            g = self.shear_modulus
            if g is None or not np.isfinite(g) or g <= 0:
                raise InputError(f"shear_modulus: expected a strictly positive G in Pa for the {self.kind} "
                                 f"model, got {g!r}")
        if self.kind == "shear" and self.young_modulus is not None:
            raise InputError(f"young_modulus: the shear model has no Young's modulus (its bundles deform in "
                             f"shear only, Eq. (3.43)), got {self.young_modulus!r}; leave it out, or use the "
                             f"bending or timoshenko model")
        if self.kind in ("bending", "timoshenko"):
            e = self.young_modulus
            if e is None or not np.isfinite(e) or e <= 0:
                raise InputError(f"young_modulus: expected a strictly positive E in Pa for the {self.kind} "
                                 f"model, got {e!r}")

    @property
    def dofs_per_node(self) -> int:
        """1 for the shear model, 2 (V, θ) otherwise."""
        return 1 if self.kind == "shear" else 2

    @property
    def rigid_modes(self) -> int:
        """Number of rigid modes of a free bundle: 1 (translation) or 2 (+ rotation)."""
        return 1 if self.kind == "shear" else 2

    def rigidities(self, width, thickness) -> tuple[np.ndarray, np.ndarray]:
        """Shear and bending rigidities (GS, EI) per bundle, N and N·m².

        A model without one of the mechanisms gets ``inf`` for it (no compliance).
        """
        w = np.atleast_1d(np.asarray(width, float))
        e = np.atleast_1d(np.asarray(thickness, float)) * np.ones_like(w)
        s_i = np.array([section_properties(a, b, self.section) for a, b in zip(w, e)]).reshape(-1, 2)
        gs = s_i[:, 0] * self.shear_modulus if self.kind != "bending" else np.full(w.shape, np.inf)
        ei = s_i[:, 1] * self.young_modulus if self.kind != "shear" else np.full(w.shape, np.inf)
        return gs, ei


def psi(length, thickness, young_modulus, shear_modulus):
    """Dimensionless Timoshenko number Ψ(l) = (e/l) √(E/G), Eq. (3.29).

    For a rectangular section Ψ(l)² = 12 EI/(GS l²).
    """
    return np.asarray(thickness, float) / np.asarray(length, float) * np.sqrt(young_modulus / shear_modulus)


def element_stiffness(model: BeamModel, le: np.ndarray, gs=None, ei=None) -> np.ndarray:
    """Element stiffness matrices for elements of lengths ``le``, Eqs. (3.41)–(3.43).

    Parameters
    ----------
    model : BeamModel
    le : array_like (ne,)
        Element lengths, m (> 0).
    gs, ei : array_like (ne,), optional
        Rigidities GS (N) and EI (N·m²) per element; default: unit rectangle section of the model
        is not assumed, so they must be given unless the model does not use them.

    Returns
    -------
    ndarray (ne, 2d, 2d)
        d = 1 (shear) or 2 (V, θ per node, ordered V_i, θ_i, V_j, θ_j).
    """
    le = np.atleast_1d(np.asarray(le, float))
    if np.any(~np.isfinite(le)) or np.any(le <= 0):
        raise InputError("le: expected strictly positive element lengths in m")
    if model.kind == "shear":
        k = np.asarray(gs, float) * np.ones_like(le) / le
        return k[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]])
    ei = np.asarray(ei, float) * np.ones_like(le)
    if model.kind == "bending":
        p2 = np.zeros_like(le)
    else:
        p2 = 12.0 * ei / (np.asarray(gs, float) * le ** 2)  # Ψ(l_e)², Eq. (3.29)
    c = ei / ((1.0 + p2) * le ** 3)
    l, l2 = le, le ** 2
    m = np.empty((le.size, 4, 4))
    m[:, 0] = np.stack([12 + 0 * l, 6 * l, -12 + 0 * l, 6 * l], axis=1)
    m[:, 1] = np.stack([6 * l, (4 + p2) * l2, -6 * l, (2 - p2) * l2], axis=1)
    m[:, 2] = np.stack([-12 + 0 * l, -6 * l, 12 + 0 * l, -6 * l], axis=1)
    m[:, 3] = np.stack([6 * l, (2 - p2) * l2, -6 * l, (4 + p2) * l2], axis=1)
    return c[:, None, None] * m


def bundle_stiffness(model: BeamModel, s: np.ndarray, gs: float, ei: float) -> np.ndarray:
    """Assembled (dense) stiffness of one bundle meshed at increasing abscissae ``s``.

    Elements join consecutive nodes. DoF order: V_0[, θ_0], V_1[, θ_1], ...
    """
    s = np.asarray(s, float)
    d = model.dofs_per_node
    ke = element_stiffness(model, np.diff(s), gs, ei)
    n = s.size * d
    k = np.zeros((n, n))
    for e in range(s.size - 1):
        sl = slice(e * d, e * d + 2 * d)
        k[sl, sl] += ke[e]
    return k


def cantilever_flexibility(s_i, s_j, gs, ei):
    """Deflection at ``s_i`` of a beam clamped at s = 0 under a unit load at ``s_j``, m/N.

    With a = min(s_i, s_j), b = max(s_i, s_j): a/(GS) + a²(3b − a)/(6 EI) (shear part of the
    Timoshenko beam plus the Euler–Bernoulli part; the shear model keeps the first term, the bending
    model the second — pass ``inf`` for the missing rigidity). Exact for the elements (3.41)–(3.43).
    """
    a = np.minimum(s_i, s_j)
    b = np.maximum(s_i, s_j)
    return a / gs + a * a * (3.0 * b - a) / (6.0 * ei)


def cantilever_rotation(s_i, s_j, ei):
    """Section rotation θ at ``s_i`` of a beam clamped at s = 0 under a unit load at ``s_j``, rad/N.

    s(2 s_j − s)/(2EI) for s ≤ s_j, s_j²/(2EI) beyond (the shear deflection does not rotate the
    section, consistent with Eq. (3.41)).
    """
    a = np.minimum(s_i, s_j)
    return a * (2.0 * s_j - a) / (2.0 * ei)
