"""Random planar stacks of straight fibre bundles on a periodic square (thesis §2.4.2).

Bundles are dropped in index order on the torus ``[0, size)²``; each one rests one layer above
the highest bundle already deposited that it crosses. Crossings are found with a periodic cell
list and a robust segment–segment test (:mod:`smcflow.mesostructure._crossings`), so the cost
is O(N) at fixed density instead of the O(N²) of the thesis listing.
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from smcflow.errors import InputError
from smcflow.geometry.angular_factor import angular_factor_density, angular_factor_uniform
from smcflow.mesostructure import _crossings
from smcflow.mesostructure.descriptors import measure_descriptors
from smcflow.mesostructure.orientation import sample_density, sample_isotropic, sample_uniform
from smcflow.mesostructure.stack import Stack
from smcflow.quantities import integer

__all__ = ["generate_stack", "stack_bundles"]

Size = float | np.ndarray | Callable[[np.random.Generator, int], np.ndarray]


def random_source(rng, seed) -> np.random.Generator:
    """``rng``, or numpy's generator seeded by ``seed`` (a whole number ≥ 0, or None: fresh entropy)."""
    if rng is not None:
        if not isinstance(rng, np.random.Generator):
            raise InputError(f"rng: expected a numpy.random.Generator (numpy.random.default_rng(...)), got "
                             f"{type(rng).__name__}")
        return rng
    return np.random.default_rng(None if seed is None else integer("seed", seed, 0))


def _positive(name: str, value, n: int, rng: np.random.Generator) -> np.ndarray:
    """A bundle dimension as an array (n,): a number, an array (n,), or a sampler f(rng, n)."""
    if callable(value):
        value = value(rng, n)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a size in m (a number, an array of {n} values or a sampler "
                         f"f(rng, n)), got {value!r}; the API takes SI numbers: 25 mm is 25e-3") from None
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise InputError(f"{name}: expected a number or an array of {n} values (one per bundle), "
                         f"got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        bad = arr[~(np.isfinite(arr) & (arr > 0))][0]
        raise InputError(f"{name}: expected strictly positive finite sizes in m, got {bad!r}")
    return arr


def _check_bundles(x, y, theta, length, size, name="bundles"):
    for nm, a in (("x", x), ("y", y), ("theta", theta), ("length", length)):
        if not np.all(np.isfinite(a)):
            raise InputError(f"{name}.{nm}: expected finite values")
    if np.any(length <= 0):
        raise InputError(f"{name}.length: expected strictly positive lengths in m")
    if length.size and length.max() > size:
        raise InputError(f"length: a bundle of {length.max():.4g} m is longer than the periodic domain "
                         f"(size = {size:.4g} m) and would overlap itself; enlarge size")


def check_flat(width, thickness, wide: str = "width") -> None:
    """Refuse a bundle thicker than it is wide (``wide``: the name of the in-plane size, e.g. a
    disk's diameter): bundles are flat tapes, disks or chips lying in the plane; a thickness in mm
    given as a bare number is the usual cause."""
    width, thickness = np.broadcast_arrays(np.asarray(width, float), np.asarray(thickness, float))
    if np.any(thickness > width):
        k = int(np.argmax(thickness > width))
        which = f" for bundle {k}" if width.ndim else ""
        raise InputError(f"thickness: expected at most the {wide} (a bundle is flat, lying in the plane), got "
                         f"thickness {thickness.flat[k]:.4g} m > {wide} {width.flat[k]:.4g} m{which}; lengths are "
                         f"in m (0.1 mm = 1e-4)")


def stack_bundles(x: np.ndarray, y: np.ndarray, theta: np.ndarray, length: np.ndarray,
                  width: np.ndarray | float, thickness: np.ndarray | float, size: float,
                  *, gamma: float | None = None, alpha_theory: float | None = None) -> Stack:
    """Stack given straight bundles in index (deposition) order on the periodic square.

    Parameters
    ----------
    x, y : array_like (n,)
        Bundle centres, m (wrapped into [0, size)).
    theta : array_like (n,)
        Orientations, rad (folded into [0, π)).
    length, width, thickness : array_like (n,) or float
        Bundle dimensions, m.
    size : float
        Side of the square periodic domain, m.
    gamma : float, optional
        Recorded in the descriptors with sin γ, the thesis's α of Eq. (2.35).
    alpha_theory : float, optional
        Expected angular factor of the orientation law (default: the measured one); gives
        ``phi_bulky_theory`` = 1/(α r), Eq. (2.18) with c = 1.

    Returns
    -------
    Stack
        Bundles, crossings (pairs sorted by lower then upper index), layers and descriptors.
    """
    t0 = time.perf_counter()
    size = float(size)
    if not np.isfinite(size) or size <= 0:
        raise InputError(f"size: expected a strictly positive domain side in m, got {size!r}")
    x = np.mod(np.asarray(x, dtype=float).ravel(), size)
    y = np.mod(np.asarray(y, dtype=float).ravel(), size)
    theta = np.mod(np.asarray(theta, dtype=float).ravel(), np.pi)
    n = x.size
    if n == 0:
        raise InputError("n: expected at least one bundle, got an empty set")
    dims = {}
    for nm, a in (("length", length), ("width", width), ("thickness", thickness)):
        a = np.asarray(a, dtype=float)
        if a.ndim == 0:
            a = np.full(n, float(a))
        if a.shape != (n,):
            raise InputError(f"{nm}: expected a number or {n} values (one per bundle), got shape {a.shape}")
        dims[nm] = a
    length, width, thickness = dims["length"], dims["width"], dims["thickness"]
    if not (y.size == theta.size == n):
        raise InputError(f"bundles: x, y, theta: expected the same number of entries, got "
                         f"{n}, {y.size}, {theta.size}")
    _check_bundles(x, y, theta, length, size)
    for nm, a in (("width", width), ("thickness", thickness)):
        if not np.all(np.isfinite(a)) or np.any(a <= 0):
            raise InputError(f"{nm}: expected strictly positive sizes in m")
    check_flat(width, thickness)
    pairs, points, absc = _crossings.periodic_crossings(x, y, theta, length, size)
    layer = _crossings.stack_layers(n, pairs)
    stack = Stack(x=x, y=y, theta=theta, length=length, width=width, thickness=thickness, size=size,
                  pairs=pairs, points=points, abscissae=absc, layer=layer)
    desc = measure_descriptors(stack)
    if gamma is not None:
        desc["gamma"] = float(gamma)
        desc["alpha_sin_gamma"] = float(np.sin(gamma))  # the thesis's Eq. (2.35)
    a_th = desc["alpha"] if alpha_theory is None else float(alpha_theory)
    desc["alpha_theory"] = a_th
    # c = 1, Eq. (2.18); undefined for perfectly aligned bundles (α = 0)
    desc["phi_bulky_theory"] = float(1.0 / (a_th * desc["aspect_ratio"])) if a_th > 0 else None
    desc["seconds"] = time.perf_counter() - t0
    return Stack(**{**stack.__dict__, "descriptors": desc})


def generate_stack(n: int, length: Size = 25e-3, width: Size = 1e-3, thickness: Size = 0.1e-3,
                   size: float = 50e-3, *, rng: np.random.Generator | None = None, seed: int | None = None,
                   gamma: float | None = None,
                   orientation: Callable[[np.ndarray], np.ndarray] | None = None) -> Stack:
    """Generate a random planar stack of straight bundles on a periodic square (§2.4.2).

    Centres are uniform on ``[0, size)²``, orientations isotropic (default), uniform on
    [−γ, γ] (``gamma``, α = π(2γ − sin 2γ)/(4γ²); Eq. (2.35) approximates it by sin γ) or drawn from a density ψ(θ) (``orientation``).
    Random numbers are drawn in this order: x, y, θ, then any sampled dimension.

    Parameters
    ----------
    n : int
        Number of bundles (> 0).
    length, width, thickness : float, array (n,) or callable ``f(rng, n) -> array``
        Bundle dimensions, m. A 'fibre' must be at least as long as it is wide.
    size : float
        Side of the square periodic domain, m; must be at least the longest bundle.
    rng : numpy.random.Generator, optional
        Source of randomness; otherwise ``numpy.random.default_rng(seed)``.
    seed : int, optional
        Seed used when ``rng`` is not given.
    gamma : float, optional
        Half-width of the uniform orientation law about the x axis, rad, in [0, π/2].
    orientation : callable, optional
        Density ψ(θ) on [0, π) (need not be normalised). Exclusive with ``gamma``.

    Returns
    -------
    Stack
        With ``descriptors`` holding ``n``, ``crossings``, ``layers``, ``phi_bulky``,
        ``phi_bulky_core``, ``phi_bulky_theory``, ``alpha``, ``alpha_theory``,
        ``contacts_per_pair``, ``aspect_ratio`` and ``seconds``. ``alpha_theory`` is the exact
        α of the law (1, :func:`smcflow.geometry.angular_factor_uniform` or the density's
        Eq. (2.16)); with ``gamma`` the thesis's sin γ, Eq. (2.35), is ``alpha_sin_gamma``.

    Raises
    ------
    InputError
        On a non-positive ``n``, size or dimension, a width larger than the length, a thickness
        larger than the width, a bundle longer than the domain, ``gamma`` outside [0, π/2], or
        both ``gamma`` and ``orientation``.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise InputError(f"n: expected a positive integer number of bundles, got {n!r}")
    if n <= 0:
        raise InputError(f"n: expected at least one bundle (an empty domain has no stack), got {n}")
    try:
        size = float(size)
    except (TypeError, ValueError):
        raise InputError(f"size: expected a domain side in m, got {size!r}") from None
    if not np.isfinite(size) or size <= 0:
        raise InputError(f"size: expected a strictly positive domain side in m, got {size!r}")
    if gamma is not None and orientation is not None:
        raise InputError("gamma/orientation: give one orientation law, not both")
    rng = random_source(rng, seed)
    x = rng.random(n) * size
    y = rng.random(n) * size
    if gamma is not None:
        theta = sample_uniform(rng, n, gamma)
        a_th = angular_factor_uniform(gamma)
    elif orientation is not None:
        theta = sample_density(rng, n, orientation)
        a_th = angular_factor_density(orientation)[0]
    else:
        theta = sample_isotropic(rng, n)
        a_th = 1.0
    length = _positive("length", length, n, rng)
    width = _positive("width", width, n, rng)
    thickness = _positive("thickness", thickness, n, rng)
    if np.any(width > length):
        k = int(np.argmax(width > length))
        raise InputError(f"width: expected at most the length (a fibre bundle is at least as long as it is "
                         f"wide), got width {width[k]:.4g} m > length {length[k]:.4g} m for bundle {k}; "
                         "check that both are in m, the length the larger")
    return stack_bundles(x, y, theta, length, width, thickness, size, gamma=gamma, alpha_theory=a_th)
