"""Mesostructure descriptors of a scene's compound from its bundle geometry.

From the material card: the bundle fraction φ = (π/2) φ_f (4.32), the aspect ratio
r = (π/4) l_f / w_b (4.33), the angular factor α, the bulky fraction φ* = c/(α r) (2.18) with
c = 1 for straight bundles, and the compaction strain ε# = (φ α r − 1)⁺ (4.1); ε# = 0 when the
compound is at or below its bulky fraction. When the scene has a ``[mesostructure]`` table, random
planar stacks of the scene's bundles (φ* measured in the core layers when the stack is thick
enough, else from the stack height) (:func:`smcflow.mesostructure.generate_stack`, orientations
uniform on [−γ, γ] with α = sin γ (2.35)) are generated with an explicit numpy Generator, and
their measured φ* and α are reported next to the theory, with the ε# they imply.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

from smcflow.geometry import bulky_fraction, bulky_fraction_fibres
from smcflow.rheology import MaterialCard, eps_hash
from smcflow.scenes.scene import Mesostructure

__all__ = ["Descriptors", "scene_descriptors"]


@dataclass(frozen=True)
class Descriptors:
    """φ (4.32), r (4.33), α, φ* theory (2.18), ε# (4.1); measured φ*, α and ε# (None when no
    stack was generated), the stack's size, bundle count, realizations and wall time."""

    phi: float
    r: float
    alpha: float
    phi_star: float
    eps_hash: float
    phi_star_measured: float | None = None
    alpha_measured: float | None = None
    eps_hash_measured: float | None = None
    phi_star_error: float | None = None
    phi_star_method: str | None = None
    stack_bundles: int | None = None
    stack_size_m: float | None = None
    realizations: int | None = None
    seconds: float | None = None

    def as_dict(self) -> dict:
        """JSON-ready form."""
        return asdict(self)


def scene_descriptors(card: MaterialCard, meso: Mesostructure | None = None, *,
                      rng: np.random.Generator | None = None, log=print) -> Descriptors:
    """Descriptors of the compound, from theory and optionally measured on random stacks.

    Parameters
    ----------
    card : MaterialCard
        Bundle geometry, fibre fraction and α.
    meso : Mesostructure, optional
        Stack size and count; None: theory only.
    rng : numpy.random.Generator, optional
        Random source; default ``np.random.default_rng(meso.seed)``.
    log : callable
        Where messages go.

    Returns
    -------
    Descriptors
    """
    phi, r, a = card.phi, card.r, card.alpha
    phi_star = float(bulky_fraction(1.0, a, r))   # Eq. (2.18), c = 1 for straight bundles
    base = dict(phi=phi, r=r, alpha=a, phi_star=phi_star, eps_hash=card.eps_hash)
    if meso is None:
        return Descriptors(**base)
    from smcflow.mesostructure import generate_stack

    rng = rng if rng is not None else np.random.default_rng(meso.seed)
    size = meso.size or 4.0 * card.fiber_length
    gamma = math.asin(min(a, 1.0))   # α = sin γ, Eq. (2.35)
    t0 = time.perf_counter()
    phis, alphas, methods = [], [], set()
    for _ in range(meso.realizations):
        s = generate_stack(meso.bundles, card.fiber_length, card.bundle_width, card.bundle_thickness, size,
                           rng=rng, gamma=None if a >= 1.0 else gamma)
        core = s.descriptors.get("phi_bulky_core")
        # the core layers, away from the bottom and top boundary layers, when the stack has them
        phis.append(float(core if core is not None else s.descriptors["phi_bulky"]))
        methods.add("core layers" if core is not None else "stack height")
        alphas.append(float(s.descriptors["alpha"]))
    dt = time.perf_counter() - t0
    # the stack's bundles are rectangular (l × w × e) where the compound's are elliptical (π/4 l w e):
    # compare the measured φ* with the rectangular-section theory 1/(α l/w) (2.18)
    phi_star_rect = float(bulky_fraction_fibres(card.fiber_length, card.bundle_width, a))
    ps, am = float(np.mean(phis)), float(np.mean(alphas))
    ratio = ps / phi_star_rect
    out = Descriptors(**base, phi_star_measured=ps * (phi_star / phi_star_rect), alpha_measured=am,
                      eps_hash_measured=float(eps_hash(phi, r, am)) if am > 0 else None,
                      phi_star_error=ratio - 1.0, phi_star_method=" + ".join(sorted(methods)),
                      stack_bundles=meso.bundles, stack_size_m=size,
                      realizations=meso.realizations, seconds=dt)
    log(f"mesostructure: {meso.realizations} stack(s) of {meso.bundles} bundles on {size:g} m: "
        f"phi* = {ps:.4g} ({' + '.join(sorted(methods))}; theory {phi_star_rect:.4g}, {100 * (ratio - 1):+.1f} %), "
        f"alpha = {am:.4g} "
        f"(theory {a:.4g}), {dt:.1f} s")
    return out
