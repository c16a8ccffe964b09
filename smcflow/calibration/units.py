"""Units found in testing-machine exports, and their factors to SI (the I/O boundary, docs/design.md §5.5).

Accepted spellings are those Instron Bluehill, Shimadzu Trapezium X, MTS and ZwickRoell exports
write: ``(sec)``, ``s``, ``[s]``, ``mm``, ``(kN)``, ``kgf``, ``lbf``, ``µm`` ...

Case rules (a wrong reading here is a silent factor of 10⁹):

1. a spelling found exactly in the table is that unit (``mN`` millinewton, ``MN`` meganewton);
2. otherwise the spelling is looked up without case (``KN``, ``SEC``, ``Min``); it is read only
   when every table spelling it matches means one unit — ``mn`` could be mN or MN, ``MS`` ms or
   Ms, ``MM`` mm or Mm, and those are refused;
3. spellings that exist only to make rule 2 refuse (``Mm``, ``Ms``, ``Mg``: megametre, megasecond,
   megagram — never testing-machine units) are refused even when written exactly, as are
   spellings that name two units by themselves (``lb``: pound-mass or pound-force).
"""
from __future__ import annotations

import re
import unicodedata

from smcflow.errors import InputError

__all__ = ["QUANTITIES", "UNITS", "to_si_factor", "split_name_unit", "normalize_unit", "lookup_unit"]

#: quantity -> canonical unit -> (factor to SI or None for a refused unit, spellings);
#: a refused unit's ``factor`` is None and its first spelling list entry explains why
UNITS: dict[str, dict[str, tuple[float | None, tuple[str, ...]]]] = {
    "time": {
        "s": (1.0, ("s", "sec", "secs", "second", "seconds", "sek", "sekunde", "sekunden", "秒")),
        "ms": (1e-3, ("ms", "msec")),
        "min": (60.0, ("min", "mins", "minute", "minutes", "分")),
        "h": (3600.0, ("h", "hr", "hour", "hours", "std")),
        "Ms": (None, ("Ms", "Msec")),                       # megasecond: refused (see rule 3)
    },
    "displacement": {
        "m": (1.0, ("m", "metre", "meter")),
        "mm": (1e-3, ("mm", "millimetre", "millimeter")),
        "cm": (1e-2, ("cm",)),
        "µm": (1e-6, ("µm", "μm", "um", "micron", "microns")),
        "nm": (1e-9, ("nm",)),
        "in": (0.0254, ("in", "inch", "inches")),
        "Mm": (None, ("Mm",)),                              # megametre: refused
    },
    "force": {
        "N": (1.0, ("N", "newton", "newtons")),
        "mN": (1e-3, ("mN",)),
        "kN": (1e3, ("kN",)),
        "MN": (1e6, ("MN",)),
        "daN": (10.0, ("daN",)),
        "kgf": (9.80665, ("kgf", "kp")),
        "gf": (9.80665e-3, ("gf",)),
        "lbf": (4.4482216152605, ("lbf",)),
        "klbf": (4448.2216152605, ("klbf", "kip")),
        "lb": (None, ("lb", "lbs")),                        # pound-mass or pound-force: refused
    },
    "mass": {
        "kg": (1.0, ("kg",)),
        "g": (1e-3, ("g", "gram", "grams")),
        "mg": (1e-6, ("mg",)),
        "Mg": (None, ("Mg",)),                              # megagram: refused
    },
    "density": {
        "kg/m3": (1.0, ("kg/m3", "kg/m^3", "kg/m³", "kg m-3")),
        "g/cm3": (1e3, ("g/cm3", "g/cm^3", "g/cm³", "g/cc", "g/ml", "g cm-3")),
    },
}
QUANTITIES = tuple(UNITS)

_REFUSED = {"Ms": "Ms would be a megasecond (write s, ms or min)",
            "Mm": "Mm would be a megametre (write mm)",
            "Mg": "Mg would be a megagram (write g or kg)",
            "lb": "lb is pound-mass or pound-force (write lbf)"}


def _exact_table(quantity):
    return {sp: unit for unit, (_, sps) in UNITS[quantity].items() for sp in sps}


def normalize_unit(unit: str) -> str:
    """Strip brackets, quotes and blanks from a unit cell: ``"(sec)"`` → ``"sec"``.

    Full-width characters are folded (``（ｍｍ）`` → ``mm``); ``μ`` (Greek mu) and ``µ``
    (micro sign) are the same.
    """
    u = unicodedata.normalize("NFKC", unit).strip().strip("\"'").strip()
    while len(u) >= 2 and u[0] in "([{" and u[-1] in ")]}":
        u = u[1:-1].strip()
    return u.replace("μ", "µ")


def lookup_unit(quantity: str, unit: str) -> tuple[str, float]:
    """Canonical unit and SI factor of ``unit`` for ``quantity`` (rules of the module docstring).

    Raises
    ------
    InputError
        Unknown, refused or ambiguous spelling (message without the location; see
        :func:`to_si_factor`).
    """
    if quantity not in UNITS:
        raise InputError(f"unknown quantity {quantity!r}; expected one of {', '.join(QUANTITIES)}")
    u = normalize_unit(unit)
    exact = _exact_table(quantity)
    key = u if quantity != "density" else u.replace(" ", "") if u.replace(" ", "") in exact else u
    if key in exact:
        canon = exact[key]
    else:
        hits = sorted({c for sp, c in exact.items() if sp.casefold() == key.casefold()})
        if len(hits) > 1:
            raise InputError(f"{quantity} unit {unit!r} could mean {' or '.join(hits)}; "
                             f"write it with its case ({', '.join(hits)})")
        if not hits:
            known = sorted(c for c, (f, _) in UNITS[quantity].items() if f is not None)
            raise InputError(f"unknown {quantity} unit {unit!r}; expected one of {', '.join(known)}")
        canon = hits[0]
    factor = UNITS[quantity][canon][0]
    if factor is None:
        raise InputError(f"{quantity} unit {unit!r} refused: {_REFUSED[canon]}")
    return canon, factor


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
        The unit is unknown, refused or ambiguous for that quantity.
    """
    try:
        return lookup_unit(quantity, unit)[1]
    except InputError as e:
        raise InputError(f"{where}: {e}" if where else str(e)) from None


_INLINE = re.compile(r"^(?P<name>.*?)\s*[\(\[](?P<unit>[^\(\)\[\]]*)[\)\]]\s*$")


def split_name_unit(cell: str) -> tuple[str, str | None]:
    """Split ``"Time (s)"`` / ``"Force [kN]"`` into ``("Time", "s")``; ``("Load", None)`` if no unit.

    Full-width brackets (``時間（s）``) count as brackets.
    """
    c = unicodedata.normalize("NFKC", cell).strip().strip("\"'").strip()
    m = _INLINE.match(c)
    if m and m.group("name"):
        return m.group("name").strip(), m.group("unit").strip()
    return c, None
