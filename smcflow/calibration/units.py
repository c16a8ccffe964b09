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
from smcflow.quantities import SI_FACTORS

__all__ = ["QUANTITIES", "UNITS", "to_si_factor", "split_name_unit", "normalize_unit", "lookup_unit"]

#: quantity -> canonical unit -> (factor to SI or None for a refused unit, spellings); the
#: factors are those of the one unit table, :data:`smcflow.quantities.SI_FACTORS` (this module
#: owns only the spellings and the case rules); a refused unit's ``factor`` is None
UNITS: dict[str, dict[str, tuple[float | None, tuple[str, ...]]]] = {
    "time": {
        "s": (SI_FACTORS["s"], ("s", "sec", "secs", "second", "seconds", "sek", "sekunde", "sekunden", "秒")),
        "ms": (SI_FACTORS["ms"], ("ms", "msec")),
        "min": (SI_FACTORS["min"], ("min", "mins", "minute", "minutes", "分")),
        "h": (SI_FACTORS["h"], ("h", "hr", "hour", "hours", "std")),
        "Ms": (None, ("Ms", "Msec")),                       # megasecond: refused (see rule 3)
    },
    "displacement": {
        "m": (SI_FACTORS["m"], ("m", "metre", "meter")),
        "mm": (SI_FACTORS["mm"], ("mm", "millimetre", "millimeter")),
        "cm": (SI_FACTORS["cm"], ("cm",)),
        "µm": (SI_FACTORS["µm"], ("µm", "μm", "um", "micron", "microns")),
        "nm": (SI_FACTORS["nm"], ("nm",)),
        "in": (SI_FACTORS["in"], ("in", "inch", "inches")),
        "Mm": (None, ("Mm",)),                              # megametre: refused
    },
    "force": {
        "N": (SI_FACTORS["N"], ("N", "newton", "newtons")),
        "mN": (SI_FACTORS["mN"], ("mN",)),
        "kN": (SI_FACTORS["kN"], ("kN",)),
        "MN": (SI_FACTORS["MN"], ("MN",)),
        "daN": (SI_FACTORS["daN"], ("daN",)),
        "kgf": (SI_FACTORS["kgf"], ("kgf", "kp")),
        "gf": (SI_FACTORS["gf"], ("gf",)),
        "lbf": (SI_FACTORS["lbf"], ("lbf",)),
        "klbf": (SI_FACTORS["klbf"], ("klbf", "kip")),
        "lb": (None, ("lb", "lbs")),                        # pound-mass or pound-force: refused
    },
    "mass": {
        "kg": (SI_FACTORS["kg"], ("kg",)),
        "g": (SI_FACTORS["g"], ("g", "gram", "grams")),
        "mg": (SI_FACTORS["mg"], ("mg",)),
        "Mg": (None, ("Mg",)),                              # megagram: refused
    },
    "density": {
        "kg/m3": (SI_FACTORS["kg/m3"], ("kg/m3", "kg/m^3", "kg/m³", "kg m-3")),
        "g/cm3": (SI_FACTORS["g/cm3"], ("g/cm3", "g/cm^3", "g/cm³", "g/cc", "g/ml", "g cm-3")),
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
