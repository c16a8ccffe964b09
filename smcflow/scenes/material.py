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


_CALIB_KEYS = ("samples", "mass", "density", "films", "compliance", "open_position")


def _calibrate(source: MaterialSource, log):
    """Calibrate the records (:func:`smcflow.calibration.batch.calibrate_files`) and build the
    card from the batch means (:func:`card_from_batch`); the scatter of μ, H·K and C between the
    specimens (their sample standard deviations) is what ensembles draw from."""
    from smcflow.calibration.batch import BundleGeometry, batch_to_json, calibrate_files, card_from_batch

    o = source.options
    geo = BundleGeometry(o["fiber_length"], o["bundle_width"], o["bundle_thickness"], o["fiber_fraction"],
                         float(o.get("alpha", 1.0)))
    kw = {k: o[k] for k in _CALIB_KEYS if k in o}
    log(f"calibration: {len(source.records)} record file(s): " + ", ".join(p.name for p in source.records))
    batch = calibrate_files(source.records, progress=False, **kw)
    for f, n, why in batch.failed:
        log(f"calibration: skipped {n} ({f}): {why}")
    if not batch.tests:
        raise InputError("[material] records: no record could be calibrated: "
                         + "; ".join(f"{n}: {why}" for _, n, why in batch.failed[:3]))
    doc = batch_to_json(batch, geo)
    card = card_from_batch(batch, geo, density=o.get("density"), name=str(o.get("name", "calibrated")),
                           description=f"calibrated by smcflow run from {len(batch.tests)} squeeze tests")
    se = {}
    per = [d.get("derived", {}) for d in doc["samples"]]
    if len(doc["samples"]) >= 2:
        se["mu"] = float(np.std([d["mu"] for d in doc["samples"]], ddof=1))
        hk = [d["HK"] for d in per if d.get("HK") is not None]
        cc = [d["C0"] for d in per if d.get("C0") is not None]
        if len(hk) >= 2:
            se["HK"] = float(np.std(hk, ddof=1))
        if len(cc) >= 2:
            se["C"] = float(np.std(cc, ddof=1))
    else:
        se["mu"] = float(doc["samples"][0]["mu_se"])
    log(f"calibration: {len(batch.tests)} test(s), {len(batch.failed)} failed: mu = {card.mu:.4g} Pa s, "
        f"HK = {card.HK:.4g} Pa s, C = {card.C:.4g}; scatter " + ", ".join(f"{k} ± {v:.3g}" for k, v in se.items()))
    return card, se, doc


def perturbed_card(card: MaterialCard, standard_errors: dict, rng: np.random.Generator) -> MaterialCard:
    """A card drawn from the calibration's scatter: each parameter with a standard error gets a
    normal deviate of that size, clipped to its valid range (μ > 0, H·K ≥ 0; C of either sign is valid under the evolution
    law, docs/model.md §8).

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
        changes[k] = v
    return card.replace(**changes) if changes else card
