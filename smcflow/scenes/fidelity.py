"""Which model answers a scene: the fidelity choice rules.

Three levels share one material model (thesis §4.3.5.2, §5.2) and all reduce to Eq. (4.12) /
(4.13) in the homogeneous radial squeeze (docs/design.md §4):

``analytic``
    The closed form of the homogeneous radial squeeze, Eq. (4.12) with ε# evolving by
    (5.3)–(5.4) (first order (4.13)), R = R0 √(h0/h) (4.7). Valid when the scene *is* that
    squeeze: one disc charge centred between disc platens, a constant closing speed, no fibre
    segregation transport (the fibre fraction stays uniform), a charge that never reaches the
    platen rim, and a thin charge (lubrication: R/h ≥ :data:`THIN_RATIO`).
``hele-shaw``
    The gap-averaged solver: any planar mould and charges, walls, weld lines, speed profiles;
    valid while the charge is thin, ℓ/h ≥ :data:`THIN_RATIO` with the in-plane length ℓ = 2A/P
    (= R for a disc, the half-side for a square). Its p_seg is a diagnostic field: φ moves with
    the mean flow (docs/model_hele_shaw.md §7), so a radial squeeze with segregation transport
    goes to the resolved solver.
``resolved``
    The gap-resolved solver (an axisymmetric wedge: one disc charge centred between larger disc
    platens, constant speed): when the through-thickness flow matters, ℓ/h < :data:`THIN_RATIO`.
    A thick scene that is not axisymmetric is refused in ``auto`` (no 3D resolved case yet)
    unless ``hele-shaw`` is asked for explicitly.

In ``auto`` the cheapest valid level is used, and :func:`choose_fidelity` says why.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smcflow.errors import InputError
from smcflow.scenes.scene import FIDELITIES, Scene

__all__ = ["FidelityChoice", "choose_fidelity", "in_plane_length", "THIN_RATIO"]

#: Smallest in-plane length / thickness for which the lubrication (gap-averaged) reduction holds;
#: its relative error is O((h/ℓ)²), about 4 % at 5.
THIN_RATIO = 5.0


@dataclass(frozen=True)
class FidelityChoice:
    """The level that runs, the reason in one sentence, and each rule with its verdict."""

    level: str
    reason: str
    rules: tuple[tuple[str, bool, str], ...] = ()

    def as_dict(self) -> dict:
        """JSON-ready form."""
        return {"level": self.level, "reason": self.reason,
                "rules": [{"rule": r, "holds": ok, "detail": d} for r, ok, d in self.rules]}


def in_plane_length(scene: Scene) -> float:
    """Smallest charge in-plane length ℓ = 2A/P over the charges (R for a disc), m."""
    out = math.inf
    for c in scene.charges:
        if c.shape.kind == "disc":
            ell = c.shape.radius
        else:
            v = c.outline.vertices
            perim = float(np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1).sum())
            ell = 2 * c.outline.area / perim
        out = min(out, ell)
    return out


def _rules(scene: Scene) -> dict[str, tuple[bool, str]]:
    h0, h_end = scene.h0, scene.press.final_gap
    ell = in_plane_length(scene)
    rules: dict[str, tuple[bool, str]] = {}
    rules["radial"] = (scene.is_radial_squeeze,
                       "one disc charge centred between disc platens" if scene.is_radial_squeeze
                       else "not a single disc charge centred in a disc mould")
    const = not scene.press.speed_profile
    rules["constant speed"] = (const, "constant closing speed" if const else "the press follows a speed profile")
    homog = not scene.material.segregation
    rules["homogeneous"] = (homog, "segregation transport off: the fibre fraction stays uniform" if homog
                            else "segregation transport on: the fibre fraction becomes non-uniform")
    if scene.is_radial_squeeze:
        R_end = scene.charges[0].shape.radius * math.sqrt(h0 / h_end)  # Eq. (4.7)
        Rm = scene.mould.shape.radius
        free = R_end <= Rm * (1 + 1e-12)
        rules["free front"] = (free, f"front radius at the final gap {R_end:.4g} m "
                               f"{'≤' if free else '>'} platen radius {Rm:.4g} m")
    else:
        rules["free front"] = (False, "not a radial squeeze")
    thin = ell / h0 >= THIN_RATIO
    rules["thin"] = (thin, f"in-plane length / thickness ℓ/h0 = {ell / h0:.3g} "
                     f"{'≥' if thin else '<'} {THIN_RATIO:g}")
    return rules


def choose_fidelity(scene: Scene, level: str | None = None) -> FidelityChoice:
    """Pick the model for a scene.

    Parameters
    ----------
    scene : Scene
        The validated scene.
    level : str, optional
        Overrides ``scene.fidelity``: one of ``auto``, ``analytic``, ``hele-shaw``, ``resolved``.

    Returns
    -------
    FidelityChoice
        The level, why, and every rule with its verdict.

    Raises
    ------
    InputError
        An explicit level the scene does not fit (``analytic`` for a non-radial scene, ...).
    """
    level = level or scene.fidelity
    if level not in FIDELITIES:
        raise InputError(f"fidelity: expected one of {', '.join(FIDELITIES)}, got {level!r}")
    rules = _rules(scene)
    table = tuple((name, ok, detail) for name, (ok, detail) in rules.items())
    analytic_ok = all(rules[k][0] for k in ("radial", "constant speed", "homogeneous", "free front", "thin"))
    failed = [f"{k}: {rules[k][1]}" for k in ("radial", "constant speed", "homogeneous", "free front", "thin")
              if not rules[k][0]]
    where = f"{scene.source}: " if scene.source else ""
    resolved_ok = all(rules[k][0] for k in ("radial", "constant speed", "free front"))
    resolved_why = [f"{k}: {rules[k][1]}" for k in ("radial", "constant speed", "free front") if not rules[k][0]]
    if level == "analytic":
        if not analytic_ok:
            raise InputError(f"{where}[fidelity] level = 'analytic' needs the homogeneous radial squeeze; "
                             "this scene fails " + "; ".join(failed) + ". Use 'auto', 'hele-shaw' or 'resolved'.")
        return FidelityChoice("analytic", "requested; the scene is a homogeneous radial squeeze", table)
    if level == "hele-shaw":
        reason = "requested"
        if not rules["thin"][0]:
            reason += f" (warning: {rules['thin'][1]}: the gap-averaged model is approximate here)"
        if scene.material.segregation:
            reason += " (note: at this level p_seg is diagnostic; φ moves with the mean flow)"
        return FidelityChoice("hele-shaw", reason, table)
    if level == "resolved":
        if not resolved_ok:
            raise InputError(f"{where}[fidelity] level = 'resolved': the gap-resolved solver runs the axisymmetric "
                             "squeeze (a wedge: one disc charge centred between larger disc platens, constant speed); "
                             "this scene fails " + "; ".join(resolved_why) + ". Use 'hele-shaw'.")
        return FidelityChoice("resolved", "requested", table)
    if analytic_ok:
        return FidelityChoice("analytic", "homogeneous radial squeeze at constant speed with a free front "
                              f"and {rules['thin'][1]}: the closed form Eq. (4.12)/(4.13) is exact", table)
    if scene.material.segregation and resolved_ok:
        return FidelityChoice("resolved", "segregation transport on (the fibre fraction moves with the flowing "
                              "fraction 1 - p_seg, Eq. (5.2)): only the gap-resolved solver transports it "
                              "(the gap-averaged one carries φ with the mean flow)", table)
    if rules["thin"][0]:
        reason = ("thin in-plane scene (" + rules["thin"][1] + ") that is not the homogeneous radial squeeze ("
                  + failed[0].split(": ", 1)[1] + "): gap-averaged solver")
        if scene.material.segregation:
            reason += "; note: at this level p_seg is a diagnostic field and φ moves with the mean flow"
        return FidelityChoice("hele-shaw", reason, table)
    if not resolved_ok:
        raise InputError(f"{where}the through-thickness flow matters ({rules['thin'][1]}) but the gap-resolved "
                         "solver runs only the axisymmetric squeeze (" + "; ".join(resolved_why) + "); set "
                         "[fidelity] level = 'hele-shaw' to accept the gap-averaged approximation")
    return FidelityChoice("resolved", "the through-thickness flow matters (" + rules["thin"][1]
                          + "): gap-resolved solver", table)
