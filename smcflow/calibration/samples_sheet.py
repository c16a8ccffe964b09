"""The sample sheet: which record weighs what (thesis §4.3.5.1: R0 from mass and density).

A CSV (any delimiter, either decimal mark) with a name column (``name``, ``file``,
``specimen`` or ``label``), a mass column (``mass (g)``, ``mass [kg]``, ``mass_g``; a bare
``mass`` is in grams) and optionally a density column (``density (kg/m3)``, ``density [g/cm3]``;
bare: kg/m³). Names are matched to a record's specimen name, file name or file stem.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from smcflow.calibration import _sniff
from smcflow.calibration.units import split_name_unit, to_si_factor
from smcflow.errors import InputError
from smcflow.quantities import check

__all__ = ["SampleInfo", "read_samples_sheet"]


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


def read_samples_sheet(path: str | Path) -> dict[str, SampleInfo]:
    """Read a sample sheet into ``{name: SampleInfo}`` (SI units).

    Raises
    ------
    InputError
        Missing/empty file, no name or mass column, non-numeric or non-positive mass or
        density (with the line), duplicate names.
    """
    where, _, delim, rows = _sniff.read_rows(path, "sample sheet", one_line_delimiter=",")
    hi = next((i for i, r in enumerate(rows) if any(c.strip() for c in r)), None)
    header = rows[hi]
    name_col = mass_col = dens_col = None
    mass_unit = dens_unit = None
    for j, c in enumerate(header):
        key = split_name_unit(c)[0].strip().lower()
        if key in ("name", "file", "specimen", "label", "sample") and name_col is None:
            name_col = j
        u = _header_unit(c, "mass", "g")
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
    body = [c for r in rows[hi + 1:] for c in r]
    decimal, _ = _sniff.detect_decimal([c for c in body if _sniff.is_number(c)], delim)

    def num(cell, line, col, what):
        c = cell.strip()
        if decimal == ",":
            c = c.replace(",", ".")
        try:
            v = float(c)
        except ValueError:
            raise InputError(f"{where}: line {line}, column {col!r}: {cell!r} is not a number ({what})") from None
        if not v > 0:
            raise InputError(f"{where}: line {line}, column {col!r}: the {what} must be positive, got {cell!r}")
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
        mass = num(r[mass_col], i, header[mass_col], "mass") * fm
        # the one plausibility check of smcflow.quantities ("95 looks like grams")
        check("", mass, "sample_mass", where=f"{where}: line {i}, column {header[mass_col]!r}")
        dens = None
        if dens_col is not None and dens_col < len(r) and r[dens_col].strip():
            dens = num(r[dens_col], i, header[dens_col], "density") * fd
            check("", dens, "density", where=f"{where}: line {i}, column {header[dens_col]!r}")
        if name in out:
            raise InputError(f"{where}: line {i}: sample {name!r} is listed twice (first on line {out[name].line})")
        out[name] = SampleInfo(name=name, mass=mass, density=dens, line=i)
    if not out:
        raise InputError(f"{where}: no sample rows below the header")
    return out
