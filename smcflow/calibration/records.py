"""Squeeze-test records as testing machines export them, read into SI arrays.

Supported layouts (detected, not declared):

- **Instron Bluehill 2/3** raw data: optional ``Name : value`` metadata lines, a names row
  (``"Time","Extension","Load"``) and a separate units row (``"(sec)","(mm)","(kN)"``);
- **Instron Bluehill Universal**: units inline (``"Time (s)","Displacement (mm)","Force (N)"``),
  quoted numbers with thousands separators, parameter and ``Results``/``Raw Data`` blocks;
- **localized exports**: ``;`` delimiter, decimal comma, cp1252/cp1250 text
  (``Zeit;Traversenweg;Last`` + ``s;mm;kN``, ``Čas;Dráha;Síla``);
- **Shimadzu Trapezium X batch** files: several specimens side by side as
  Time/Force/Stroke triplets under a row of specimen names, with a units row;
- **plain CSV** with a column mapping ``{"time": ("t", "s"), "displacement": ("gap", "mm"),
  "force": ("F", "kN")}``.

Encoding, delimiter, decimal mark, header row and units are detected. Values are converted to SI
(s, m, N) with the sign conventions of the file kept; :mod:`smcflow.calibration.squeeze_test`
turns them into a platen gap and a compressive force.
"""
from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from smcflow.calibration import _sniff
from smcflow.calibration.units import normalize_unit, split_name_unit, to_si_factor
from smcflow.errors import InputError

__all__ = ["Record", "read_records", "parse_column_mapping", "COLUMN_NAMES", "SPECIMEN_KEYS"]

#: metadata keys that name the specimen (Bluehill, localized exports)
SPECIMEN_KEYS = ("Specimen label", "Specimen", "Specimen #", "Sample ID", "Probe", "Probennummer",
                 "Vzorek", "Próbka")

#: header words recognised for each quantity (lower case, accents kept)
COLUMN_NAMES = {
    "time": ("time", "zeit", "prüfzeit", "pruefzeit", "testzeit", "temps", "tiempo", "tempo", "čas",
             "czas", "test time", "elapsed time", "running time"),
    "displacement": ("extension", "displacement", "position", "stroke", "gap", "crosshead",
                     "crosshead position", "platen gap", "traversenweg", "standardweg", "weg",
                     "traversenposition", "verschiebung", "déplacement", "deplacement", "desplazamiento",
                     "course", "dráha", "posun", "posuv", "przemieszczenie", "compressive extension",
                     "traverse", "spostamento"),
    "force": ("load", "force", "kraft", "last", "standardkraft", "prüfkraft", "charge", "fuerza",
              "forza", "síla", "siła", "zatížení", "obciążenie", "compressive load"),
}


@dataclass(frozen=True)
class Record:
    """One specimen's time, displacement and force channels, SI units, signs as in the file.

    Attributes
    ----------
    name : str
        Specimen name: the file stem, or the specimen name of a batch file.
    source : str
        Path of the file it was read from.
    time : ndarray
        Time, s (strictly increasing).
    displacement : ndarray
        Displacement channel, m (a gap, a stroke or an extension; see ``squeeze_test``).
    force : ndarray
        Force channel, N (compression may be negative).
    columns : tuple of str
        Column names used for time, displacement, force.
    units : tuple of str
        Units found in the file for those columns.
    layout : str
        Detected layout (``bluehill-2/3``, ``bluehill-universal``, ``localized``,
        ``shimadzu-trapezium``, ``plain``).
    encoding, delimiter, decimal : str
        Detected text properties.
    first_line : int
        1-based line number of the first data row.
    metadata : dict
        ``key : value`` lines found above the data.
    """

    name: str
    source: str
    time: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    columns: tuple
    units: tuple
    layout: str
    encoding: str
    delimiter: str
    decimal: str
    first_line: int
    metadata: dict = field(default_factory=dict)

    def line_of(self, index: int) -> int:
        """File line number (1-based) of sample ``index`` (data rows are consecutive lines)."""
        return self.first_line + int(index)


def _key(cell: str) -> str:
    name, _ = split_name_unit(cell)
    name = unicodedata.normalize("NFC", name).strip().lower()
    return re.sub(r"\s+", " ", name.replace("_", " ").replace(".", " ")).strip()


def _quantity_of(cell: str) -> str | None:
    k = _key(cell)
    for q, words in COLUMN_NAMES.items():
        if k in words:
            return q
    return None


def parse_column_mapping(spec: str | dict | None) -> dict | None:
    """Parse ``"time=t:s,displacement=gap:mm,force=F:kN"`` into ``{"time": ("t", "s"), ...}``.

    Units are optional when the file gives them. Keys may be abbreviated ``t``, ``d``/``disp``/
    ``gap``, ``f``.
    """
    if spec is None or isinstance(spec, dict):
        return spec
    alias = {"t": "time", "time": "time", "d": "displacement", "disp": "displacement",
             "displacement": "displacement", "gap": "displacement", "stroke": "displacement",
             "f": "force", "force": "force", "load": "force"}
    out = {}
    for part in [p for p in spec.split(",") if p.strip()]:
        if "=" not in part:
            raise InputError(f"--columns: expected QUANTITY=COLUMN[:UNIT], got {part!r}")
        k, v = part.split("=", 1)
        q = alias.get(k.strip().lower())
        if q is None:
            raise InputError(f"--columns: unknown quantity {k!r}; expected time, displacement, force")
        col, _, unit = v.partition(":")
        out[q] = (col.strip(), unit.strip() or None)
    missing = [q for q in ("time", "displacement", "force") if q not in out]
    if missing:
        raise InputError(f"--columns: missing {', '.join(missing)} (expected time=..,displacement=..,force=..)")
    return out


def _find_header(rows, mapping):
    """Index of the names row and, per specimen group, column indices (time, disp, force)."""
    for i, row in enumerate(rows[:400]):
        if mapping:
            keys = [c.strip().strip('"').lower() for c in row]
            names = [_key(c) for c in row]
            idx = {}
            for q, (col, _) in mapping.items():
                c = col.lower()
                hit = [j for j in range(len(row)) if keys[j] == c or names[j] == _key(col)]
                if not hit:
                    break
                idx[q] = hit[0]
            else:
                return i, [(idx["time"], idx["displacement"], idx["force"])]
            continue
        qs = [_quantity_of(c) for c in row]
        if "time" in qs and "force" in qs and "displacement" in qs:
            times = [j for j, q in enumerate(qs) if q == "time"]
            groups = []
            for g, tj in enumerate(times):
                end = times[g + 1] if g + 1 < len(times) else len(row)
                span = range(tj + 1, end)
                d = [j for j in span if qs[j] == "displacement"]
                f = [j for j in span if qs[j] == "force"]
                if d and f:
                    groups.append((tj, d[0], f[0]))
            if groups:
                return i, groups
    return None, None


def _to_float(cells, decimal, thousands, where_line0, colname, where):
    vals = cells
    if thousands:
        vals = [c.replace(thousands, "") for c in vals]
    if decimal == ",":
        vals = [c.replace(",", ".") for c in vals]
    try:
        return np.array(vals, dtype=float)
    except ValueError:
        for k, c in enumerate(vals):
            try:
                float(c)
            except ValueError:
                raise InputError(f"{where}: line {where_line0 + k}, column {colname!r}: "
                                 f"{cells[k]!r} is not a number") from None
        raise


def read_records(path: str | Path, columns: str | dict | None = None) -> list[Record]:
    """Read every specimen of an export file.

    Parameters
    ----------
    path : str or Path
        The exported file.
    columns : str or dict, optional
        Column mapping for plain CSV files (see :func:`parse_column_mapping`); without it, or
        when the mapped columns are not in the file, the header is recognised from the names in
        :data:`COLUMN_NAMES`.

    Returns
    -------
    list of Record
        One record per specimen (several for a Shimadzu batch file).

    Raises
    ------
    InputError
        Missing or empty file, no time/displacement/force columns, unknown or missing units,
        non-numeric cells (with line and column), time not increasing (with line).
    """
    p = Path(path)
    where, encoding, delimiter, rows = _sniff.read_rows(p)
    mapping = parse_column_mapping(columns)
    hi, groups = _find_header(rows, mapping)
    if hi is None and mapping:
        # a mapping is for plain files; files whose layout is recognised are read as such, so
        # one command line serves a mixed batch
        hi, groups = _find_header(rows, None)
        if hi is not None:
            mapping = None
        else:
            hi = None
    if hi is None:
        mapping = parse_column_mapping(columns)
        if mapping:
            want = ", ".join(f"{q}={c}" for q, (c, _) in mapping.items())
            raise InputError(f"{where}: no header row holds the mapped columns ({want})")
        raise InputError(f"{where}: no header row with time, displacement and force columns was found; "
                         "expected names like Time/Extension/Load, Zeit/Traversenweg/Last or "
                         "Time/Force/Stroke, or give a column mapping (--columns time=..,displacement=..,force=..)")
    header = rows[hi]
    # units: inline, or a separate row just below the names
    units_row = None
    if hi + 1 < len(rows):
        nxt = rows[hi + 1]
        cells = [c for c in nxt if c.strip()]
        if cells and not any(_sniff.is_number(c) for c in cells):
            units_row = nxt
    data_start = hi + (2 if units_row is not None else 1)
    # skip blank lines between header and data
    while data_start < len(rows) and not any(c.strip() for c in rows[data_start]):
        data_start += 1
    step = max(1, (len(rows) - data_start) // 400)
    sample_cells = [c for r in rows[data_start::step] for c in r if c.strip()]
    decimal, thousands = _sniff.detect_decimal(sample_cells, delimiter)
    if delimiter == "," and decimal == ".":
        thousands = ","      # a comma inside a quoted cell of a comma-separated file groups digits
    # metadata above the header: "key : value" or key<delim>value
    metadata = {}
    for r in rows[:hi]:
        cells = [c.strip() for c in r if c.strip()]
        if not cells:
            continue
        if " : " in cells[0]:
            k, _, v = cells[0].partition(" : ")
            metadata[k.strip()] = v.strip() if v.strip() else (cells[1] if len(cells) > 1 else "")
        elif len(cells) >= 2:
            metadata[cells[0].rstrip(":").strip()] = cells[1]
    layout = "plain" if mapping else ("shimadzu-trapezium" if len(groups) > 1 or
                                      any(_key(header[g[1]]) == "stroke" for g in groups)
                                      else "localized" if decimal == "," else
                                      "bluehill-universal" if split_name_unit(header[groups[0][0]])[1]
                                      else "bluehill-2/3")
    # specimen names of a batch: the row above the header, a name at or after each group start
    names = []
    if (len(groups) > 1 or layout == "shimadzu-trapezium") and hi > 0:
        above = rows[hi - 1]
        for g, (tj, dj, fj) in enumerate(groups):
            span = range(tj, max(tj, dj, fj) + 1)
            label = next((above[j].strip() for j in span if j < len(above) and above[j].strip()), "")
            names.append(label or (f"{p.stem}#{g + 1}" if len(groups) > 1 else p.stem))
    else:
        names = [p.stem]
    body = rows[data_start:]
    records = []
    for g, (tj, dj, fj) in enumerate(groups):
        cols = (tj, dj, fj)
        qnames = ("time", "displacement", "force")
        units, factors = [], []
        for q, j in zip(qnames, cols):
            u = split_name_unit(header[j])[1]
            if mapping and mapping[q][1]:
                u = mapping[q][1]
            if u is None and units_row is not None and j < len(units_row) and units_row[j].strip():
                u = normalize_unit(units_row[j])
            if u is None:
                raise InputError(f"{where}: line {hi + 1}, column {header[j].strip()!r}: no unit found "
                                 f"for the {q} (expected a units row, an inline unit like 'Time (s)', "
                                 "or a unit in the column mapping, e.g. time=t:s)")
            units.append(u)
            factors.append(to_si_factor(q, u, f"{where}: line {hi + (2 if units_row is not None else 1)}, "
                                              f"column {header[j].strip()!r}"))
        # rows of this group: until the first row whose time cell is empty (batch files end unevenly)
        n = 0
        for r in body:
            if tj >= len(r) or not r[tj].strip():
                break
            n += 1
        if n == 0:
            raise InputError(f"{where}: no data rows below the header (line {hi + 1})"
                             + (f" for specimen {names[g]!r}" if len(groups) > 1 else ""))
        trailing = body[n:]
        if len(groups) == 1 and any(any(c.strip() for c in r) for r in trailing):
            k = next(i for i, r in enumerate(trailing) if any(c.strip() for c in r))
            line = data_start + n + k + 1
            raise InputError(f"{where}: line {line}: a row with an empty time cell inside the data block")
        arrays = []
        for q, j, fac in zip(qnames, cols, factors):
            cells = []
            for k, r in enumerate(body[:n]):
                if j >= len(r) or not r[j].strip():
                    raise InputError(f"{where}: line {data_start + k + 1}, column {header[j].strip()!r}: "
                                     "empty cell, expected a number")
                cells.append(r[j].strip())
            arrays.append(_to_float(cells, decimal, thousands, data_start + 1, header[j].strip(), where) * fac)
        t, d, f = arrays
        if n < 10:
            raise InputError(f"{where}: only {n} data rows; a squeeze test needs many more")
        dt = np.diff(t)
        bad = np.nonzero(dt <= 0)[0]
        if bad.size:
            k = int(bad[0]) + 1
            raise InputError(f"{where}: line {data_start + k + 1}, column {header[tj].strip()!r}: time "
                             f"{t[k]:g} s is not after the previous {t[k - 1]:g} s (time must increase)")
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(f))):
            raise InputError(f"{where}: non-finite displacement or force values")
        records.append(Record(name=names[g], source=where, time=t, displacement=d, force=f,
                              columns=tuple(header[j].strip() for j in cols), units=tuple(units),
                              layout=layout, encoding=encoding, delimiter=delimiter, decimal=decimal,
                              first_line=data_start + 1, metadata=dict(metadata)))
    return records
