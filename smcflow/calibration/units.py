"""Units found in testing-machine exports, and their factors to SI (the I/O boundary, docs/design.md §5.5).

Accepted spellings are those Instron Bluehill, Shimadzu Trapezium X and Zwick/testXpert-style
localized exports write: ``(sec)``, ``s``, ``[s]``, ``mm``, ``(kN)``, ``kgf``, ``lbf``, ``µm`` ...
"""
from __future__ import annotations

import re

from smcflow.errors import InputError

__all__ = ["QUANTITIES", "to_si_factor", "split_name_unit", "normalize_unit"]

_FACTORS = {
    "time": {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0, "sek": 1.0,
             "ms": 1e-3, "msec": 1e-3, "min": 60.0, "h": 3600.0, "hr": 3600.0},
    "displacement": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "µm": 1e-6, "μm": 1e-6,
                     "micron": 1e-6, "in": 0.0254, "inch": 0.0254},
    "force": {"n": 1.0, "kn": 1e3, "mn": 1e6, "dan": 10.0, "kgf": 9.80665, "kp": 9.80665,
              "lbf": 4.4482216152605, "klbf": 4448.2216152605},
    "mass": {"kg": 1.0, "g": 1e-3, "mg": 1e-6},
    "density": {"kg/m3": 1.0, "kg/m^3": 1.0, "kg/m³": 1.0, "g/cm3": 1e3, "g/cm^3": 1e3,
                "g/cm³": 1e3, "g/cc": 1e3, "g/ml": 1e3},
}
QUANTITIES = tuple(_FACTORS)


def normalize_unit(unit: str) -> str:
    """Strip brackets, quotes and blanks from a unit cell: ``"(sec)"`` → ``"sec"``."""
    u = unit.strip().strip("\"'").strip()
    while len(u) >= 2 and u[0] in "([{" and u[-1] in ")]}":
        u = u[1:-1].strip()
    return u


def to_si_factor(quantity: str, unit: str, where: str = "") -> float:
    """Factor turning a value in ``unit`` into SI for ``quantity``.

    Parameters
    ----------
    quantity : str
        One of ``time``, ``displacement``, ``force``, ``mass``, ``density``.
    unit : str
        The unit as written in the file (brackets allowed).
    where : str
        File/line/column description for the error message.

    Raises
    ------
    InputError
        The unit is not known for that quantity.
    """
    u = normalize_unit(unit)
    table = _FACTORS[quantity]
    key = u if quantity in ("density",) else u.lower()
    if quantity == "density":
        key = u.lower().replace(" ", "")
    if quantity == "displacement" and u in ("µm", "μm"):
        key = u
    if key in table:
        return table[key]
    raise InputError(f"{where}: unknown {quantity} unit {unit!r}; expected one of "
                     + ", ".join(sorted(table)))


_INLINE = re.compile(r"^(?P<name>.*?)\s*[\(\[](?P<unit>[^\(\)\[\]]*)[\)\]]\s*$")


def split_name_unit(cell: str) -> tuple[str, str | None]:
    """Split ``"Time (s)"`` / ``"Force [kN]"`` into ``("Time", "s")``; ``("Load", None)`` if no unit."""
    c = cell.strip().strip("\"'").strip()
    m = _INLINE.match(c)
    if m and m.group("name"):
        return m.group("name").strip(), m.group("unit").strip()
    return c, None
