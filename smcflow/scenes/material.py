"""The material a scene uses: a material card, or one calibrated from press records.

A scene's ``[material]`` names a card (``card = "smcflow:LF-SMC-30"`` or a file) or raw
squeeze-flow ``records`` with the bundle geometry and fibre fraction; in the second case the
records are calibrated (thesis §4.3.5.1: μ, μ0#, k0 by least squares, H·K = μ0#/ε0# (4.11),
C = C0 (4.16)) by :mod:`smcflow.calibration`. Values the scene sets itself (``mu``, ``HK``,
``C``, ``alpha``, ...) replace the card's. The mechanism switches act here too: friction off
sets H·K = 0 (the Newtonian matrix alone), evolution off sets C = 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from smcflow.errors import InputError
from smcflow.rheology import MaterialCard
from smcflow.scenes.scene import MaterialSource

__all__ = ["ResolvedMaterial", "resolve_material", "perturbed_card"]


@dataclass(frozen=True)
class ResolvedMaterial:
    """The card the solvers use, where it came from, and the standard errors of its
    calibrated parameters (``{"mu": Pa·s, "HK": Pa·s, "C": -}``; empty for a given card)."""

    card: MaterialCard
    origin: str
    standard_errors: dict = field(default_factory=dict)
    calibration: dict | None = None


def resolve_material(source: MaterialSource, *, speed: float | None = None, log=print) -> ResolvedMaterial:
    """The material card of a scene.

    Parameters
    ----------
    source : MaterialSource
        The scene's ``[material]`` table.
    speed : float, optional
        Press speed of the scene, m/s (only logged; the calibration uses the records' own speed).
    log : callable
        Where progress messages go.

    Returns
    -------
    ResolvedMaterial

    Raises
    ------
    InputError
        A card that does not validate, or records that cannot be calibrated.
    """
    if source.card is not None:
        card = MaterialCard.read(source.card)
        origin = f"card {source.card}"
        se: dict = {}
        calib = None
    else:
        card, se, calib = _calibrate(source, log)
        origin = f"calibrated from {len(source.records)} record(s)"
    over = dict(source.overrides)
    if over:
        card = card.replace(**over)
        origin += " with scene values " + ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                                                 for k, v in over.items())
        for k in over:
            se.pop(k, None)
    if not source.friction:
        card = card.replace(HK=0.0)
        se.pop("HK", None)
    if not source.evolution:
        card = card.replace(C=0.0)
        se.pop("C", None)
    log(f"material: {card.name} ({origin}): mu = {card.mu:g} Pa s, HK = {card.HK:g} Pa s, C = {card.C:g}, "
        f"phi = {card.phi:.4g}, r = {card.r:.4g}, eps# = {card.eps_hash:.4g}")
    return ResolvedMaterial(card, origin, se, calib)


def _calibrate(source: MaterialSource, log):
    try:
        from smcflow.calibration import calibrate_records
    except ImportError:  # pragma: no cover - depends on the calibration package being present
        raise InputError("[material] records: this smcflow has no calibration (smcflow.calibration."
                         "calibrate_records is missing); give a material card instead") from None
    opts = dict(source.options)
    log(f"calibration: {len(source.records)} record(s): " + ", ".join(p.name for p in source.records))
    return calibrate_records(source.records, **opts)


def perturbed_card(card: MaterialCard, standard_errors: dict, rng: np.random.Generator) -> MaterialCard:
    """A card drawn from the calibration's scatter: each parameter with a standard error gets a
    normal deviate of that size, clipped to its valid range (μ > 0, H·K ≥ 0, 0 ≤ C ≤ 1).

    Parameters
    ----------
    card : MaterialCard
        The mean card.
    standard_errors : dict
        ``{"mu": ..., "HK": ..., "C": ...}`` standard errors, SI units; missing keys stay fixed.
    rng : numpy.random.Generator
        Source of randomness.

    Returns
    -------
    MaterialCard
    """
    changes = {}
    for k, se in sorted(standard_errors.items()):
        if not se or not math.isfinite(se):
            continue
        v = getattr(card, k) + float(se) * rng.standard_normal()
        if k == "mu":
            v = max(v, 1e-3 * getattr(card, k))
        elif k == "HK":
            v = max(v, 0.0)
        elif k == "C":
            v = min(max(v, 0.0), 1.0)
        changes[k] = v
    return card.replace(**changes) if changes else card
