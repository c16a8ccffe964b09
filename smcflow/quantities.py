"""Physical quantities entering smcflow: one unit rule and one plausibility check.

Every length, speed, mass, density, viscosity, stress, time or fraction that comes in from a
command-line flag, a material card, a scene or a samples sheet passes :func:`check`. The rule
is the same everywhere:

* a bare number is in SI units (m, m/s, kg, kg/m³, Pa·s, Pa, s, N; fractions in 0–1);
* a unit suffix is accepted instead (``6.4mm``, ``95g``, ``0.5mm/s``, ``1000Pa.s``,
  ``1.86g/cm3``, ``30%``), converted to SI here, at the boundary;
* the value must lie in the plausible range of its kind (:data:`KINDS`). A value outside is a
  unit mistake far more often than a real part, so the message says which habitual unit it
  looks like and what to write instead: ``--R0 50`` gives "50 looks like millimetres: write
  0.05 or 50mm".

This module is the bottom layer: it imports nothing from smcflow but :mod:`smcflow.errors`.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from smcflow.errors import InputError

__all__ = ["Kind", "KINDS", "QuantityError", "check", "parse_quantity", "describe", "positive", "unit_interval"]


@dataclass(frozen=True)
class Kind:
    """A kind of quantity: its SI unit, its plausible range [low, high] (SI), the unit suffixes
    accepted for it (suffix → factor to SI) and the habitual non-SI units a mistaken bare
    number is tested against, as (name, suffix) pairs (the factor is that of the suffix)."""

    unit: str
    low: float
    high: float
    units: dict
    habits: tuple = ()
    what: str = ""


_LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "µm": 1e-6, "μm": 1e-6, "in": 0.0254}
_LENGTH_HABITS = (("millimetres", "mm"), ("micrometres", "um"))
_PA = {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9, "bar": 1e5}

#: The kinds of quantity and their plausible ranges (SI). Ranges are wide: they catch a unit
#: mistake (a factor 10³ or more), not an unusual but real value.
KINDS: dict[str, Kind] = {
    "length": Kind("m", 1e-6, 10.0, _LENGTH_UNITS, _LENGTH_HABITS, "a length (mould, charge, platen, cell)"),
    "gap": Kind("m", 1e-5, 0.2, _LENGTH_UNITS, _LENGTH_HABITS, "a gap or thickness"),
    "fibre": Kind("m", 1e-7, 0.5, _LENGTH_UNITS, _LENGTH_HABITS, "a fibre or bundle dimension"),
    "position": Kind("m", 0.0, 10.0, _LENGTH_UNITS, _LENGTH_HABITS, "a position or offset"),
    "speed": Kind("m/s", 1e-7, 1.0,
                  {"m/s": 1.0, "mm/s": 1e-3, "cm/s": 1e-2, "um/s": 1e-6, "mm/min": 1e-3 / 60,
                   "m/min": 1 / 60},
                  (("millimetres per second", "mm/s"), ("millimetres per minute", "mm/min")), "a press speed"),
    "mass": Kind("kg", 1e-6, 1e3, {"kg": 1.0, "g": 1e-3, "mg": 1e-6, "t": 1e3},
                 (("grams", "g"),), "a charge mass"),
    "sample_mass": Kind("kg", 1e-4, 10.0, {"kg": 1.0, "g": 1e-3, "mg": 1e-6},
                        (("grams", "g"), ("milligrams", "mg")), "the mass of a test sample"),
    "density": Kind("kg/m3", 50.0, 3e4,
                    {"kg/m3": 1.0, "kg/m^3": 1.0, "kg/m³": 1.0, "g/cm3": 1e3, "g/cm^3": 1e3,
                     "g/cm³": 1e3, "g/cc": 1e3, "g/ml": 1e3},
                    (("g/cm³", "g/cm3"),), "a density"),
    "viscosity": Kind("Pa.s", 1e-6, 1e10,
                      {"Pa.s": 1.0, "mPa.s": 1e-3, "kPa.s": 1e3, "MPa.s": 1e6, "P": 0.1, "cP": 1e-3},
                      (("MPa·s", "MPa.s"), ("kPa·s", "kPa.s")), "a viscosity"),
    "friction_viscosity": Kind("Pa.s", 0.0, 1e12,
                               {"Pa.s": 1.0, "kPa.s": 1e3, "MPa.s": 1e6, "GPa.s": 1e9},
                               (("MPa·s", "MPa.s"),), "a friction viscosity"),
    "stress": Kind("Pa", 0.0, 1e10, dict(_PA), (("MPa", "MPa"), ("kPa", "kPa")), "a stress or pressure"),
    "modulus": Kind("Pa", 1e3, 1e13, dict(_PA), (("GPa", "GPa"), ("MPa", "MPa")), "an elastic modulus"),
    "force": Kind("N", 0.0, 1e9, {"N": 1.0, "kN": 1e3, "MN": 1e6}, (("kN", "kN"),), "a force"),
    "time": Kind("s", 0.0, 1e7, {"s": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0},
                 (("milliseconds", "ms"),), "a time"),
    "fraction": Kind("", 0.0, 1.0, {"%": 1e-2}, (("a percentage", "%"),), "a fraction (0–1)"),
    "angle": Kind("rad", 0.0, 2 * math.pi, {"rad": 1.0, "deg": math.pi / 180, "°": math.pi / 180},
                  (("degrees", "deg"),), "an angle"),
    "number": Kind("", -math.inf, math.inf, {}, (), "a number"),
}

_NUMBER = re.compile(r"^\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


class QuantityError(InputError):
    """A quantity that is not a number, has a wrong unit or lies outside its plausible range.

    ``reason`` is the message without the name and place, for callers that add their own
    (the scene reader adds the file, line and key)."""

    def __init__(self, message: str, reason: str):
        super().__init__(message)
        self.reason = reason


def _norm_unit(u: str) -> str:
    u = u.strip().replace("·", ".").replace("*", ".").replace(" ", ".")
    u = re.sub(r"\.+", ".", u)
    if u.lower() in ("pas", "pa.s"):
        return "Pa.s"
    for pre in ("m", "k", "M", "G"):
        if u in (f"{pre}Pas",):
            return f"{pre}Pa.s"
    return u


def _fmt_units(kind: Kind) -> str:
    return ", ".join(sorted(kind.units, key=lambda k: kind.units[k]))


def parse_quantity(value, kind: str) -> float:
    """A value as SI float: a number as is, a string with an optional unit suffix converted.

    Parameters
    ----------
    value : float, int or str
        ``0.0064``, ``"6.4mm"``, ``"95 g"``, ``"0.5mm/s"``, ``"1000Pa.s"``, ``"30%"``.
    kind : str
        A key of :data:`KINDS`; its suffixes are the only ones accepted.

    Returns
    -------
    float
        The value in SI units (not yet range-checked: see :func:`check`).

    Raises
    ------
    QuantityError
        Not a number, or a unit that is not one of the kind's.
    """
    k = _kind(kind)
    if isinstance(value, bool):
        raise QuantityError(f"expected a number, got {value!r}", f"expected a number, got {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if hasattr(value, "dtype") and getattr(value, "ndim", 1) == 0:
        return float(value)
    if not isinstance(value, str):
        why = f"expected a number ({k.what}, {k.unit or 'dimensionless'}), got {value!r}"
        raise QuantityError(why, why)
    m = _NUMBER.match(value)
    if not m:
        low = value.strip().lower()
        if low in ("nan", "inf", "+inf", "-inf", "infinity"):
            return float(low)
        eg = "; e.g. 6.4mm or 0.0064" if k.unit == "m" else ""
        why = (f"expected a number{' with an optional unit (' + _fmt_units(k) + ')' if k.units else ''}"
               f", got {value!r}{eg}")
        raise QuantityError(why, why)
    number, unit = float(m.group(1)), m.group(2)
    if not unit:
        return number
    u = _norm_unit(unit)
    if u in k.units:
        return number * k.units[u]
    si = _norm_unit(k.unit)
    if u == si:
        return number
    why = (f"unit {unit!r} does not fit {k.what}: expected {_fmt_units(k) or 'a bare number'}"
           + (f" (or a bare number in {k.unit})" if k.unit else ""))
    raise QuantityError(why, why)


def _kind(kind: str) -> Kind:
    try:
        return KINDS[kind]
    except KeyError:
        raise ValueError(f"unknown quantity kind {kind!r}; expected one of {', '.join(KINDS)}") from None


def describe(kind: str) -> str:
    """One line for a help text: the SI unit and the accepted suffixes of a kind."""
    k = _kind(kind)
    if not k.units:
        return "a number"
    si = _norm_unit(k.unit)
    seen, shown = set(), []
    for u in sorted(k.units, key=lambda u: k.units[u]):
        if not u.isascii() or "^" in u or u == si or k.units[u] in seen and k.units[u] == 1.0:
            continue
        seen.add(k.units[u])
        shown.append(u)
    return f"{k.unit or 'dimensionless'}; or {', '.join(shown[:5])}"


def _hint(v: float, k: Kind) -> str:
    """The "looks like millimetres" advice: a habitual unit that puts ``v`` in range."""
    for name, suffix in k.habits:
        f = k.units[suffix]
        si = v * f
        if k.low <= si <= k.high and si != v:
            return f"; {v:g} looks like {name}: write {si:g} or {v:g}{suffix}"
    return ""


def check(name: str, value, kind: str, where: str | None = None, *, low: float | None = None,
          high: float | None = None, allow_zero: bool = False) -> float:
    """Parse a quantity (see :func:`parse_quantity`) and check it is finite and plausible.

    Parameters
    ----------
    name : str
        What the value is, as the user wrote it: ``"--R0"``, ``"fiber_length"``.
    value : float, int or str
        The value, a bare number in SI units or a string with a unit suffix.
    kind : str
        A key of :data:`KINDS` (``length``, ``gap``, ``fibre``, ``speed``, ``mass``,
        ``sample_mass``, ``density``, ``viscosity``, ``stress``, ``modulus``, ``force``,
        ``time``, ``fraction``, ...).
    where : str, optional
        Where the value was read (file, line), put before the name.
    low, high : float, optional
        A narrower (or wider) range than the kind's, SI.
    allow_zero : bool
        Accept exactly 0 even when the range starts above it (e.g. no films).

    Returns
    -------
    float
        The value in SI units.

    Raises
    ------
    QuantityError
        (an :class:`~smcflow.errors.InputError`) naming the value, what was expected and, for a
        value that fits a habitual unit, what to write instead.
    """
    k = _kind(kind)
    prefix = (f"{where}: " if where else "") + (f"{name}: " if name else "")
    try:
        v = parse_quantity(value, kind)
    except QuantityError as e:
        raise QuantityError(prefix + e.reason, e.reason) from None
    lo = k.low if low is None else low
    hi = k.high if high is None else high
    unit = f" {k.unit}" if k.unit else ""
    if not math.isfinite(v):
        why = f"expected a finite number ({k.what}{',' + unit if unit else ''}), got {value!r}"
        raise QuantityError(prefix + why, why)
    if allow_zero and v == 0:
        return v
    if not lo <= v <= hi:
        if v <= 0 < lo:
            why = f"expected a positive value ({k.what}{',' + unit if unit else ''}), got {v:g}"
        else:
            kk = Kind(k.unit, lo, hi, k.units, k.habits, k.what)
            why = (f"{v:g}{unit} is outside the plausible range [{lo:g}, {hi:g}]{unit} of {k.what}; "
                   f"a bare number is in SI units{' (' + k.unit + ')' if k.unit else ''}{_hint(v, kk)}")
        raise QuantityError(prefix + why, why)
    return v


def positive(name: str, value, *, allow_zero: bool = False, array: bool = False):
    """``value`` as float (or float array with ``array=True``), every element finite and > 0
    (≥ 0 with ``allow_zero``), else :class:`~smcflow.errors.InputError`: the unit-free check of a
    function's own arguments (SI inside), with the message style of :func:`check`."""
    import numpy as np

    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number (SI units), got {value!r}") from None
    if arr.size == 0:
        raise InputError(f"{name}: expected at least one value, got an empty array")
    bad = (arr < 0) if allow_zero else (arr <= 0)
    if not np.all(np.isfinite(arr)) or np.any(bad):
        what = "non-negative" if allow_zero else "positive"
        raise InputError(f"{name}: expected {'' if arr.ndim == 0 else 'only '}finite {what} "
                         f"{'number' if arr.ndim == 0 else 'numbers'} (SI units), got {value!r}")
    if arr.ndim == 0 and not array:
        return float(arr)
    return arr


def unit_interval(name: str, value, *, open_low: bool = True):
    """``value`` (float or array) in (0, 1] (or [0, 1] with ``open_low=False``), else
    :class:`~smcflow.errors.InputError`."""
    import numpy as np

    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number in (0, 1], got {value!r}") from None
    low_bad = (arr <= 0) if open_low else (arr < 0)
    if not np.all(np.isfinite(arr)) or np.any(low_bad) or np.any(arr > 1 + 1e-12):
        rng = "(0, 1]" if open_low else "[0, 1]"
        raise InputError(f"{name}: expected a value in {rng}, got {value!r}")
    return float(arr) if arr.ndim == 0 else arr
