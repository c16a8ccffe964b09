"""Kinds of displacement channel in a squeeze-test record, and how each becomes a platen gap h.

=============  ===========================================================  =====================
kind           what the channel is                                          platen gap h
=============  ===========================================================  =====================
``gap``        distance between the platens (the thesis protocol)            h = d
``position``   crosshead position with its zero at platen contact, falling   h = d
               while the platens close (Bluehill ``Position``)
``stroke``     travel from the open position, growing while closing          h = h_open − d
               (Shimadzu ``Stroke``, Zwick ``Traversenweg``)
``extension``  Instron ``Extension``: negative travel from the open           h = h_open + d
               position while compressing
=============  ===========================================================  =====================

:func:`decide_kind` is the one place the kind is decided (``smcflow records`` reports it,
``calibrate`` converts with it): a channel that grows while the compressive force builds is a
stroke, one below zero at the force peak an extension, otherwise a gap — called ``position``
when the column's name says so.
"""
from __future__ import annotations

import numpy as np

from smcflow.errors import InputError
from smcflow.quantities import choice

__all__ = ["KINDS", "decide_kind", "to_platen_gap", "compressive"]

KINDS = ("gap", "position", "stroke", "extension")


def compressive(force) -> np.ndarray:
    """The force channel with compression positive (a record's largest |F| is compressive)."""
    F = np.asarray(force, float)
    return -F if F.size and F[np.argmax(np.abs(F))] < 0 else F


def decide_kind(displacement, force, name_kind: str | None = None, declared: str = "auto") -> str:
    """Kind of a displacement channel (table of the module docstring).

    Parameters
    ----------
    displacement : array_like
        The channel, m.
    force : array_like
        Compressive force, N (positive while loading; see :func:`compressive`).
    name_kind : str, optional
        Kind the column's name announces (the name table); it only tells ``position`` from
        ``gap``, the data decide the rest.
    declared : str, default "auto"
        A kind given by the user (``--displacement``); anything but ``auto`` is returned as is.

    Raises
    ------
    InputError
        ``declared`` is not ``auto`` or one of :data:`KINDS`.
    """
    if declared != "auto":       # the one check: returns ``declared`` if it is one of KINDS
        return choice("displacement kind", declared, ("auto", *KINDS))
    d = np.asarray(displacement, float)
    i3 = int(np.argmax(np.asarray(force, float)))
    if d[i3] > d[0]:
        return "stroke"
    if d[i3] < 0:
        return "extension"
    return "position" if name_kind == "position" else "gap"


def to_platen_gap(displacement, kind: str, open_position: float | None = None, where: str = "",
                  column: str = "") -> np.ndarray:
    """Platen gap h (m) from a displacement channel of a given kind (module docstring).

    Raises
    ------
    InputError
        Unknown kind, or a stroke/extension without the open position.
    """
    d = np.asarray(displacement, float)
    if kind in ("gap", "position"):
        return d.copy()
    if kind not in KINDS:
        choice("displacement kind", kind, KINDS)
    if open_position is None:
        article = "an" if kind == "extension" else "a"
        raise InputError(f"{where}: the displacement column {column!r} is {article} {kind} from the open "
                         "position, not a platen gap: give the open position (--open-position MM, the "
                         "gap when the record starts)")
    return open_position - d if kind == "stroke" else open_position + d
