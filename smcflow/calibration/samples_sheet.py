"""The sample sheet: which record weighs what (thesis §4.3.5.1: R0 from mass and density).

A CSV (any delimiter, either decimal mark) with a name column (``name``, ``file``,
``specimen`` or ``label``), a mass column (``mass (g)``, ``mass [kg]``, ``mass_g``) and optionally
a density column (``density (kg/m3)``, ``density [g/cm3]``). The unit rule of
:mod:`smcflow.quantities` holds here too: a bare header (``mass``, ``density``) means SI (kg,
kg/m³), a cell may carry its own unit suffix (``95.6g``, ``1.86g/cm3``), and every value is
range-checked ("95.6 looks like grams: write 0.0956 or 95.6g"). A record is matched by its specimen label where the file has one (Bluehill names
every export ``Specimen_RawData_<n>.csv``, so file names collide), else by its name, file name or
file stem; a record whose keys hit two different rows is refused with both named
(:func:`match_sample`).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from smcflow.calibration import _sniff
from smcflow.calibration.text_encoding import decode
from smcflow.calibration.units import split_name_unit, to_si_factor
from smcflow.errors import InputError
from smcflow.quantities import QuantityError, check, parse_quantity

__all__ = ["SampleInfo", "read_samples_sheet", "match_sample"]

_NAME_KEYS = ("name", "file", "specimen", "label", "sample")


@dataclass(frozen=True)
class SampleInfo:
    """Mass (kg) and density (kg/m³, or None) of a named sample, and where it was read."""

    name: str
    mass: float
    density: float | None
    line: int


def _header_unit(cell: str, base: str, default: str):
    name, unit = split_name_unit(cell)
    k = name.strip().lower().replace(" ", "_")
    if k == base:
        return unit or default
    m = re.match(rf"^{base}_(\w+)$", k)
    if m:
        return m.group(1).replace("kg_m3", "kg/m3").replace("g_cm3", "g/cm3")
    return None


def _rows(path):
    p = Path(path)
    where = str(p)
    if not p.is_file():
        raise InputError(f"{where}: sample sheet not found")
    raw = p.read_bytes()
    if not raw.strip():
        raise InputError(f"{where}: the sample sheet is empty")

    def split(text):
        lines = text.splitlines()
        delim = "," if len([ln for ln in lines if ln.strip()]) <= 1 else _sniff.detect_delimiter(lines, where)
        return delim, _sniff.split_rows("\n".join(lines), delim)

    def header_of(text):
        _, rows = split(text)
        first = next((r for r in rows if any(c.strip() for c in r)), None)
        names = [split_name_unit(c)[0].strip().lower() for c in first or ()]
        return tuple(names) if any(n in _NAME_KEYS for n in names) else None

    dec = decode(raw, where, header_of)
    delim, rows = split(dec.text)
    return where, delim, rows


def read_samples_sheet(path: str | Path) -> dict[str, SampleInfo]:
    """Read a sample sheet into ``{name: SampleInfo}`` (SI units).

    Raises
    ------
    InputError
        Missing/empty file, no name or mass column, non-numeric or non-positive mass or
        density (with the line), an ambiguous decimal mark, duplicate names.
    """
    where, delim, rows = _rows(path)
    hi = next((i for i, r in enumerate(rows) if any(c.strip() for c in r)), None)
    header = rows[hi]
    name_col = mass_col = dens_col = None
    mass_unit = dens_unit = None
    for j, c in enumerate(header):
        key = split_name_unit(c)[0].strip().lower()
        if key in _NAME_KEYS and name_col is None:
            name_col = j
        u = _header_unit(c, "mass", "kg")
        if u and mass_col is None:
            mass_col, mass_unit = j, u
        u = _header_unit(c, "density", "kg/m3")
        if u and dens_col is None:
            dens_col, dens_unit = j, u
    if name_col is None or mass_col is None:
        raise InputError(f"{where}: line {hi + 1}: expected a header with a name column (name/file/"
                         "specimen/label) and a mass column (e.g. 'mass (g)'), got "
                         + ", ".join(repr(c) for c in header))
    fm = to_si_factor("mass", mass_unit, f"{where}: line {hi + 1}, column {header[mass_col]!r}")
    fd = (to_si_factor("density", dens_unit, f"{where}: line {hi + 1}, column {header[dens_col]!r}")
          if dens_col is not None else None)
    evidence = [(r[j], i, header[j]) for i, r in enumerate(rows[hi + 1:], start=hi + 2)
                for j in (mass_col, dens_col) if j is not None and j < len(r) and _sniff.is_number(r[j])]
    decimal, thousands = _sniff.decide_decimal(evidence, where, delimiter=delim)

    kinds = {"mass": "sample_mass", "density": "density"}

    def num(cell, line, col, what, factor):
        """A cell in SI: a number in the column's unit, or a number with its own unit suffix."""
        try:
            v = float(_sniff.to_floats([cell], decimal, thousands, where, line, col)[0]) * factor
        except InputError:
            try:                       # a cell with its own unit ("95.6g", "1.86 g/cm3")
                v = parse_quantity(cell.strip(), kinds[what])
            except QuantityError:
                raise InputError(f"{where}: line {line}, column {col!r}: {cell!r} is not a number ({what}; "
                                 f"a unit suffix such as {'95.6g' if what == 'mass' else '1.86g/cm3'} is "
                                 "accepted)") from None
        if not v > 0:
            raise InputError(f"{where}: line {line}, column {col!r}: the {what}: expected a positive value, got {cell!r}")
        return v

    out: dict[str, SampleInfo] = {}
    for i, r in enumerate(rows[hi + 1:], start=hi + 2):
        if not any(c.strip() for c in r):
            continue
        if name_col >= len(r) or not r[name_col].strip():
            raise InputError(f"{where}: line {i}: empty name")
        name = r[name_col].strip()
        if mass_col >= len(r) or not r[mass_col].strip():
            raise InputError(f"{where}: line {i}, column {header[mass_col]!r}: missing mass")
        mass = num(r[mass_col], i, header[mass_col], "mass", fm)
        # the one plausibility check of smcflow.quantities ("95 looks like grams")
        check("", mass, "sample_mass", where=f"{where}: line {i}, column {header[mass_col]!r}")
        dens = None
        if dens_col is not None and dens_col < len(r) and r[dens_col].strip():
            dens = num(r[dens_col], i, header[dens_col], "density", fd)
            check("", dens, "density", where=f"{where}: line {i}, column {header[dens_col]!r}")
        if name in out:
            raise InputError(f"{where}: line {i}: sample {name!r} is listed twice (first on line {out[name].line})")
        out[name] = SampleInfo(name=name, mass=mass, density=dens, line=i)
    if not out:
        raise InputError(f"{where}: no sample rows below the header")
    return out


def match_sample(sheet: dict[str, SampleInfo], record) -> SampleInfo | None:
    """The sheet row of a record: by its specimen label where the file has one, else by its
    name, file name or file stem.

    A label decides alone: Bluehill names every export ``Specimen_RawData_<n>.csv``, so a file
    name matching a row says nothing about the specimen when the file carries its own label.

    Raises
    ------
    InputError
        The record's keys hit two different rows (e.g. a batch specimen's name ``S1`` one row and
        its file stem another): both are named.
    """
    p = Path(record.source.split(" [sheet ")[0])
    label = getattr(record, "label", None)
    if label:
        keys = [("specimen label", label)]
    else:
        keys = [("name", record.name), ("file name", p.name), ("file stem", p.stem)]
    hits = [(what, k) for what, k in keys if k and k in sheet]
    if not hits:
        return None
    lines = {sheet[k].line for _, k in hits}
    if len(lines) > 1:
        (w1, k1) = hits[0]
        (w2, k2) = next(h for h in hits if sheet[h[1]].line != sheet[k1].line)
        raise InputError(f"{record.source}: specimen {record.name!r} matches two rows of the sample sheet: "
                         f"{k1!r} (its {w1}, line {sheet[k1].line}) and {k2!r} (its {w2}, line "
                         f"{sheet[k2].line}); keep one of them (name the row by the specimen label)")
    return sheet[hits[0][1]]
