"""Descriptors measured on a generated stack: φ* from the stack height and from the core layers,
α over all pairs, contacts per crossing pair c, and the through-thickness profile N(z).

Volume fractions use the volume ``v = s e`` of each object, with ``s`` its projected area
(``l w`` for a fibre bundle or tape, ``π D²/4`` for a disk): the area of the Lagrangian,
Eq. (2.9), so that identical random fibres compare with φ* = 1/r = w/l, Eq. (2.10). For the
fibre volume of bundles of elliptical section multiply by π/4 (Eq. (2.36)).
"""
from __future__ import annotations

import numpy as np

from smcflow.errors import InputError
from smcflow.geometry.angular_factor import angular_factor, angular_factor_cos
from smcflow.geometry.shape_parameter import shape_parameter_from_crossings
from smcflow.mesostructure.stack import Stack

__all__ = ["measure_descriptors", "layer_profile", "core_layers", "projected_area"]

#: Layers skipped at the bottom and at the top when measuring the core density: the thesis
#: finds ~10 layers to reach the average density at the bottom (§2.4.5); the top layers are
#: incomplete over ~15–20 layers (measured profiles of N = 4000…8000 bundles).
CORE_SKIP_BOTTOM = 10
CORE_SKIP_TOP = 20


def projected_area(stack: Stack) -> np.ndarray:
    """Projected area s of each object, m²: l·w for bundles and tapes, π D²/4 for disks."""
    if stack.shape == "disk":
        return np.pi * stack.length ** 2 / 4
    return stack.length * stack.width


def layer_profile(stack: Stack) -> np.ndarray:
    """Number of objects in each layer, N(z) at z = k e (k = 0 … layers − 1).

    Compare with the bulky-stack value N e_b / h*, :func:`smcflow.geometry.bundles_per_layer`.
    """
    return np.bincount(stack.layer, minlength=int(stack.layer.max()) + 1 if stack.n else 0)


def core_layers(n_layers: int, skip_bottom: int = CORE_SKIP_BOTTOM, skip_top: int = CORE_SKIP_TOP) -> slice:
    """Slice of the core layers, away from the bottom and top boundary layers.

    Raises
    ------
    InputError
        If the stack has fewer than ``skip_bottom + skip_top + 10`` layers (no core to measure).
    """
    if n_layers < skip_bottom + skip_top + 10:
        raise InputError(f"stack: {n_layers} layers are too few to measure a core density "
                         f"(need at least {skip_bottom + skip_top + 10}); deposit more objects")
    return slice(skip_bottom, n_layers - skip_top)


def measure_descriptors(stack: Stack) -> dict:
    """Measured descriptors of a stack.

    Returns
    -------
    dict
        ``n``; ``crossings`` (rows of ``pairs``); ``layers``; ``height`` (m);
        ``phi_bulky`` = Σ v / (L² h) from the stack height h, Eq. (2.34) inverted;
        ``phi_bulky_core`` = mean projected area per core layer / L² (None when the stack is
        too thin, see :func:`core_layers`); ``alpha`` and ``beta`` over all pairs of
        orientations, Eqs. (2.16), (2.21); ``contacts_per_pair`` (measured c);
        ``aspect_ratio`` (mean l/w).
    """
    n = stack.n
    layers = int(stack.layer.max()) + 1
    e = float(stack.thickness.max())
    s = projected_area(stack)
    v = s * stack.thickness
    h = layers * e
    desc = dict(n=n, crossings=int(stack.pairs.shape[0]), layers=layers, height=h,
                phi_bulky=float(v.sum() / (stack.size ** 2 * h)))
    try:
        sl = core_layers(layers)
        area_per_layer = np.bincount(stack.layer, weights=s * stack.thickness / e, minlength=layers)[sl]
        desc["phi_bulky_core"] = float(area_per_layer.mean() / stack.size ** 2)
    except InputError:
        desc["phi_bulky_core"] = None
    # curved bundles: the local orientations of their (equal-length) pieces, §2.3.3.3
    theta = stack.extra.get("local_theta", stack.theta)
    if n > 1 and stack.shape != "disk":
        desc["alpha"] = angular_factor(theta)
        desc["beta"] = angular_factor_cos(theta)
    else:  # a disk's perimeter elements are isotropic
        desc["alpha"] = 1.0
        desc["beta"] = 1.0
    desc["contacts_per_pair"] = shape_parameter_from_crossings(stack.pairs)
    desc["aspect_ratio"] = float(np.mean(stack.length / stack.width))
    return desc
