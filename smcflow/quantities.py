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

__all__ = ["Kind", "KINDS", "SI_FACTORS", "QuantityError", "check", "parse_quantity", "describe", "looks_like", "positive", "positive_number",
           "unit_interval", "within", "integer", "choice", "finite"]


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


#: The one table of unit names and their factors to SI, for every unit smcflow reads: the
#: suffixes of flags, cards, scenes and sheets (:data:`KINDS` below) and the units in the
#: headers of testing-machine exports (:mod:`smcflow.calibration.units`, which adds the
#: spellings machines write for these names and its case rules). Names are case-sensitive
#: (``mN`` is not ``MN``).
SI_FACTORS: dict[str, float] = {
    # length
    "m": 1.0, "mm": 1e-3, "cm": 1e-2, "µm": 1e-6, "nm": 1e-9, "in": 0.0254,
    # time
    "s": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0,
    # force
    "N": 1.0, "mN": 1e-3, "kN": 1e3, "MN": 1e6, "daN": 10.0, "kgf": 9.80665, "gf": 9.80665e-3,
    "lbf": 4.4482216152605, "klbf": 4448.2216152605,
    # mass
    "kg": 1.0, "g": 1e-3, "mg": 1e-6, "t": 1e3,
    # density
    "kg/m3": 1.0, "g/cm3": 1e3,
    # speed
    "m/s": 1.0, "mm/s": 1e-3, "cm/s": 1e-2, "µm/s": 1e-6, "mm/min": 1e-3 / 60, "m/min": 1 / 60,
    # stress, viscosity
    "Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9, "TPa": 1e12, "bar": 1e5,
    "Pa.s": 1.0, "mPa.s": 1e-3, "kPa.s": 1e3, "MPa.s": 1e6, "GPa.s": 1e9, "P": 0.1, "cP": 1e-3,
    # angle, fraction
    "rad": 1.0, "deg": math.pi / 180, "%": 1e-2,
}


def _units(*names: str) -> dict:
    """``{name: SI factor}`` of some names of :data:`SI_FACTORS`."""
    return {n: SI_FACTORS[n] for n in names}


def _with(units: dict, aliases: dict) -> dict:
    """``units`` plus other spellings of its names (``{"um": "µm"}``), with the same factors."""
    return {**units, **{a: SI_FACTORS[n] for a, n in aliases.items()}}


_LENGTH_UNITS = _with(_units("m", "mm", "cm", "in"), {"um": "µm", "µm": "µm", "μm": "µm"})
_LENGTH_HABITS = (("millimetres", "mm"), ("micrometres", "um"))
_PA = _units("Pa", "kPa", "MPa", "GPa", "bar")

#: The kinds of quantity and their plausible ranges (SI). Ranges are wide: they catch a unit
#: mistake (a factor 10³ or more), not an unusual but real value.
KINDS: dict[str, Kind] = {
    "length": Kind("m", 1e-6, 10.0, _LENGTH_UNITS, _LENGTH_HABITS, "a length (mould, charge, platen, cell)"),
    "gap": Kind("m", 1e-5, 0.2, _LENGTH_UNITS, _LENGTH_HABITS, "a gap or thickness"),
    "fibre": Kind("m", 1e-7, 0.5, _LENGTH_UNITS, _LENGTH_HABITS, "a fibre or bundle dimension"),
    "position": Kind("m", 0.0, 10.0, _LENGTH_UNITS, _LENGTH_HABITS, "a position or offset"),
    "speed": Kind("m/s", 1e-7, 1.0,
                  _with(_units("m/s", "mm/s", "cm/s", "mm/min", "m/min"), {"um/s": "µm/s"}),
                  (("millimetres per second", "mm/s"), ("millimetres per minute", "mm/min")), "a press speed"),
    "mass": Kind("kg", 1e-6, 1e3, _units("kg", "g", "mg", "t"),
                 (("grams", "g"),), "a charge mass"),
    "sample_mass": Kind("kg", 1e-4, 10.0, _units("kg", "g", "mg"),
                        (("grams", "g"), ("milligrams", "mg")), "the mass of a test sample"),
    "density": Kind("kg/m3", 50.0, 3e4,
                    _with(_units("kg/m3", "g/cm3"), {"kg/m^3": "kg/m3", "kg/m³": "kg/m3", "g/cm^3": "g/cm3",
                                                   "g/cm³": "g/cm3", "g/cc": "g/cm3", "g/ml": "g/cm3"}),
                    (("g/cm³", "g/cm3"),), "a density"),
    "viscosity": Kind("Pa.s", 1e-6, 1e10,
                      _units("Pa.s", "mPa.s", "kPa.s", "MPa.s", "P", "cP"),
                      (("MPa·s", "MPa.s"), ("kPa·s", "kPa.s")), "a viscosity"),
    "friction_viscosity": Kind("Pa.s", 0.0, 1e12,
                               _units("Pa.s", "kPa.s", "MPa.s", "GPa.s"),
                               (("MPa·s", "MPa.s"),), "a friction viscosity"),
    "stress": Kind("Pa", 0.0, 1e10, dict(_PA), (("MPa", "MPa"), ("kPa", "kPa")), "a stress or pressure"),
    "modulus": Kind("Pa", 1e3, 1e13, dict(_PA, TPa=1e12), (("GPa", "GPa"), ("MPa", "MPa")), "an elastic modulus"),
    "force": Kind("N", 0.0, 1e9, _units("N", "kN", "MN"), (("kN", "kN"),), "a force"),
    "time": Kind("s", 0.0, 1e7, _units("s", "ms", "min", "h"),
                 (("milliseconds", "ms"),), "a time"),
    "fraction": Kind("", 0.0, 1.0, _units("%"), (("a percentage", "%"),), "a fraction (0–1)"),
    "angle": Kind("rad", 0.0, 2 * math.pi, _with(_units("rad", "deg"), {"°": "deg"}),
                  (("degrees", "deg"),), "an angle"),
    "number": Kind("", -math.inf, math.inf, {}, (), "a number"),
}

_NUMBER = re.compile(r"^\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


class QuantityError(InputError):
    """A quantity that is not a number, has a wrong unit or lies outside its plausible range.

    ``reason`` is the message without the name and place, for callers that add their own
    (the scene reader adds the file, line and key); ``key`` is the parameter's name when the check
    knows it (a caller that reports it under its own name, a flag or a scene key, needs no parsing)."""

    def __init__(self, message: str, reason: str, key: str | None = None):
        super().__init__(message)
        self.reason = reason
        self.key = key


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


def looks_like(v: float, kind: str, low: float | None = None, high: float | None = None):
    """The habitual unit a mistaken bare number ``v`` of ``kind`` is in: ``(name, suffix, SI
    value)`` of the first habit that puts it in the plausible range, or None."""
    k = _kind(kind)
    lo = k.low if low is None else low
    hi = k.high if high is None else high
    for name, suffix in k.habits:
        si = v * k.units[suffix]
        if lo <= si <= hi and si != v:
            return name, suffix, si
    return None


def _hint(v: float, kind: str, lo: float, hi: float, fix: str | None = None) -> str:
    """The "looks like millimetres" advice: a habitual unit that puts ``v`` in range."""
    habit = looks_like(v, kind, lo, hi)
    if habit is None:
        return ""
    name, suffix, si = habit
    advice = (fix or "write {si:g} or {v:g}{suffix}").format(si=si, v=v, suffix=suffix)
    return f"; {v:g} looks like {name}: {advice}"


def check(name: str, value, kind: str, where: str | None = None, *, low: float | None = None,
          high: float | None = None, allow_zero: bool = False, fix: str | None = None) -> float:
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
    fix : str, optional
        The advice for a value that fits a habitual unit, when the value is not a number the
        user wrote (a column of a file): a format string of ``suffix``, ``si`` and ``v``, e.g.
        ``"give the column's unit as {suffix}"``. Default: "write {si} or {v}{suffix}".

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
        raise QuantityError(prefix + e.reason, e.reason, name or None) from None
    lo = k.low if low is None else low
    hi = k.high if high is None else high
    unit = f" {k.unit}" if k.unit else ""
    if not math.isfinite(v):
        why = f"expected a finite number ({k.what}{',' + unit if unit else ''}), got {value!r}"
        raise QuantityError(prefix + why, why, name or None)
    if allow_zero and v == 0:
        return v
    if not lo <= v <= hi:
        if v <= 0 < lo:
            why = f"expected a positive value ({k.what}{',' + unit if unit else ''}), got {v:g}"
        else:
            bare = "" if fix else f"; a bare number is in SI units{' (' + k.unit + ')' if k.unit else ''}"
            why = (f"{v:g}{unit} is outside the plausible range [{lo:g}, {hi:g}]{unit} of {k.what}"
                   f"{bare}{_hint(v, kind, lo, hi, fix)}")
        raise QuantityError(prefix + why, why, name or None)
    return v


def positive(name: str, value, *, allow_zero: bool = False, array: bool = False, scalar: bool = False):
    """``value`` as float (or float array with ``array=True``), every element finite and > 0
    (≥ 0 with ``allow_zero``), else :class:`~smcflow.errors.InputError`: the unit-free check of a
    function's own arguments (SI inside), with the message style of :func:`check`.
    ``scalar=True`` refuses an array (and a bool): the argument is one number."""
    import numpy as np

    if scalar and (isinstance(value, bool) or np.ndim(value) != 0):
        raise InputError(f"{name}: expected a number (SI units), got {value!r}")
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


def positive_number(name: str, value, *, allow_zero: bool = False) -> float:
    """:func:`positive` of one number (``scalar=True``: an array or a bool is refused)."""
    return positive(name, value, allow_zero=allow_zero, scalar=True)


def finite(name: str, value, *, where: str | None = None) -> float:
    """``value`` as float, a finite number of any sign, else :class:`QuantityError` in the style
    of :func:`check` ("NAME: expected a finite number (SI units), got nan")."""
    try:
        v = None if isinstance(value, bool) else float(value)
    except (TypeError, ValueError):
        v = None
    if v is None or not math.isfinite(v):
        why = f"expected a finite number (SI units), got {value!r}"
        raise QuantityError(_prefix(name, where) + why, why, name or None)
    return v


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


def _prefix(name: str, where: str | None) -> str:
    return (f"{where}: " if where else "") + (f"{name}: " if name else "")


def within(name: str, value, low: float, high: float, *, open_low: bool = False, open_high: bool = False,
           where: str | None = None, unit: str = "", why: str = "") -> float:
    """``value`` as float, finite and in the interval from ``low`` to ``high``, else
    :class:`QuantityError`: the check of a number whose range is set by the model, not by a unit
    (``fiber_fraction`` in (0, 2/π), ``alpha`` in (0, 1], a time-step scale in (0, 16]).

    The message has the style of :func:`check`: "WHERE: NAME: expected a value in (0, 1] (WHY),
    got 1.5".

    Parameters
    ----------
    name : str
        The parameter, as the user wrote it.
    value : float, int or numpy scalar
    low, high : float
        The ends of the interval (SI).
    open_low, open_high : bool
        Whether the interval excludes its low or high end.
    where : str, optional
        Where the value was read, put before the name.
    unit : str
        The SI unit, shown after the interval.
    why : str
        Why the interval is what it is, shown after it.

    Returns
    -------
    float
    """
    rng = f"{'(' if open_low else '['}{low:g}, {high:g}{')' if open_high else ']'}{' ' + unit if unit else ''}"
    reason = f"expected a value in {rng}" + (f" ({why})" if why else "")
    if isinstance(value, bool) or not (isinstance(value, (int, float)) or
                                       (hasattr(value, "dtype") and getattr(value, "ndim", 1) == 0)):
        why_ = f"{reason}, got {value!r}"
        raise QuantityError(_prefix(name, where) + why_, why_, name or None)
    v = float(value)
    ok = (math.isfinite(v) and (v > low if open_low else v >= low) and (v < high if open_high else v <= high))
    if not ok:
        why_ = f"{reason}, got {v:g}"
        raise QuantityError(_prefix(name, where) + why_, why_, name or None)
    return v


def integer(name: str, value, minimum: int = 1, *, where: str | None = None, maximum: int | None = None) -> int:
    """``value`` as int, a whole number ≥ ``minimum`` (and ≤ ``maximum``), else :class:`QuantityError`
    in the style of :func:`check` ("NAME: expected an integer ≥ 1, got 0")."""
    bound = f"≥ {minimum}" + (f" and ≤ {maximum}" if maximum is not None else "")
    ok = not isinstance(value, bool)
    try:
        v = int(value) if ok and float(value) == int(value) else None
    except (TypeError, ValueError, OverflowError):
        v = None
    if v is None or v < minimum or (maximum is not None and v > maximum):
        why = f"expected an integer {bound}, got {value!r}"
        raise QuantityError(_prefix(name, where) + why, why, name or None)
    return v


def choice(name: str, value, options, *, where: str | None = None) -> str:
    """``value`` if it is one of ``options``, else :class:`QuantityError` in the style of
    :func:`check` ("NAME: expected one of a, b, got 'c'")."""
    if value not in tuple(options):
        why = f"expected one of {', '.join(map(str, options))}, got {value!r}"
        raise QuantityError(_prefix(name, where) + why, why, name or None)
    return value
