"""The friction-model dictionary ``constant/frictionProperties`` of both smcflow solvers.

``smcSqueezeFoam`` and ``smcHeleShawFoam`` link one run-time selectable C++ model class,
``Foam::frictionModel`` of ``libsmcFrictionModels`` (``solvers/frictionModels``), and read it
from the same dictionary:

.. code-block:: none

    frictionModel   evolving;   // frictionless | frozen | evolving
    HK              [1 -1 -1 0 0 0 0] 2.6e6;   // H K, Pa s (Eq. (4.11))
    alphaR          31.8;       // α r (Eqs. (2.16), (4.33))
    C               0.8;        // evolving only: Eq. (4.16), any sign

``evolving`` is the law of :mod:`smcflow.rheology.evolution` (``network_strain``):
ε# = (ε0# − κε)⁺ e^(−ε), κ = α r C − ε0#, with ε the material's strain since contact and
ε0# = (φ α r − 1)⁺ (4.1) from the local bundle fraction; τ# = H K ε# ε̇ (4.10)–(4.11).
``frozen`` keeps ε# = ε0#; ``frictionless`` is a Newtonian compound. SI units.
"""
from __future__ import annotations

import math
from pathlib import Path

from smcflow.errors import InputError
from smcflow.foam.dictionary import raw, write_foam_dict

__all__ = ["FRICTION_MODELS", "friction_properties", "write_friction_properties"]

#: The models of ``libsmcFrictionModels``, by their run-time selection names.
FRICTION_MODELS = ("frictionless", "frozen", "evolving")


def friction_properties(model: str, HK: float = 0.0, alpha_r: float = 1.0,
                        C: float = 0.0) -> dict:
    """Entries of ``constant/frictionProperties`` for ``model``.

    Parameters
    ----------
    model : str
        One of :data:`FRICTION_MODELS`.
    HK : float
        H·K, Pa·s (Eq. (4.11)), ≥ 0.
    alpha_r : float
        α r (Eqs. (2.16), (4.33)), > 0.
    C : float
        Evolution coefficient of Eq. (4.16) (card's ``C``); any finite sign (``evolving``).

    Returns
    -------
    dict
        The dictionary entries, dimensions attached so that OpenFOAM checks them.

    Raises
    ------
    InputError
        For an unknown model or an out-of-range parameter.
    """
    if model not in FRICTION_MODELS:
        raise InputError(f"friction model: expected one of {', '.join(FRICTION_MODELS)}, got {model!r}")
    if model == "frictionless":
        return {"frictionModel": model}
    if not (math.isfinite(HK) and HK >= 0):
        raise InputError(f"friction HK: expected H·K >= 0 in Pa·s, got {HK!r}")
    if not (math.isfinite(alpha_r) and alpha_r > 0):
        raise InputError(f"friction alphaR: expected α r > 0, got {alpha_r!r}")
    # H K carries its dimensions (Pa s = kg/(m s)): OpenFOAM checks them on reading
    d: dict = {"frictionModel": model, "HK": raw(f"[1 -1 -1 0 0 0 0] {float(HK)!r}"),
               "alphaR": float(alpha_r)}
    if model == "evolving":
        if not math.isfinite(C):
            raise InputError(f"friction C: expected a finite evolution coefficient (any sign), got {C!r}")
        d["C"] = float(C)
    return d


def write_friction_properties(case: str | Path, model: str, HK: float = 0.0,
                              alpha_r: float = 1.0, C: float = 0.0) -> Path:
    """Write ``<case>/constant/frictionProperties`` (see :func:`friction_properties`).

    Returns
    -------
    Path
        The written file.
    """
    path = Path(case) / "constant" / "frictionProperties"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_foam_dict(path, friction_properties(model, HK, alpha_r, C))
    return path
