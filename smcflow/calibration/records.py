"""Squeeze-test records as testing machines export them, read into SI arrays.

One reader per family of layouts, all ending in the same table reader (:func:`_read_table`):

- **delimited text** (:func:`_read_text`): Instron Bluehill 2/3 (``Name : value`` lines, a names
  row and a units row ``(sec),(mm),(kN)``; Bluehill 2's duplicated first time ``0.00``), Bluehill
  Universal (units inline, ``Results Table`` blocks above the curve, an empty leading column),
  Instron long names, localized exports (``;``, decimal comma, cp1250/cp1252: Polish, German,
  Czech, Italian), ZwickRoell testXpert III (``key value unit`` preamble, ``$`` lines, no units
  row), MTS TestSuite (UTF-8 BOM, all quoted, time last), Shimadzu Trapezium (side-by-side
  batches of uneven lengths, Japanese Shift-JIS, lines ending in a comma), Chinese GBK, plain
  CSV with a column mapping;
- **MTS 793** ``.dat`` (:func:`_read_mts793`): declared decimal mark, tab, operator block, the
  first acquisition block read, further blocks reported;
- **Excel workbooks** ``.xls``/``.xlsx`` (:func:`_read_workbook`, xlrd/openpyxl); a workbook with
  only a results table is refused;
- **binary Instron** ``.is_tens``/``.id_tens`` files are refused with the export to ask for.

The encoding (:mod:`~smcflow.calibration.text_encoding`), delimiter and decimal mark
(:mod:`~smcflow.calibration._sniff`), column names (:mod:`~smcflow.calibration.column_names`,
the data file ``record_columns.toml``) and units (:mod:`~smcflow.calibration.units`) are each
decided in one place. Values are converted to SI (s, m, N) with the signs of the file kept;
:mod:`~smcflow.calibration.displacement_kinds` says what the displacement channel is.
"""
from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from smcflow.calibration import _sniff
from smcflow.calibration.column_names import (QUANTITY_NAMES, Column, HeaderMatch, NameEntry, entry_of,
                                              header_candidates, match_header, name_table, normalize_name,
                                              specimen_keys)
from smcflow.calibration.displacement_kinds import compressive, decide_kind
from smcflow.calibration.text_encoding import decode, is_binary
from smcflow.calibration.units import lookup_unit, normalize_unit, split_name_unit, to_si_factor
from smcflow.errors import InputError

__all__ = ["Record", "read_records", "parse_column_mapping", "COLUMN_NAMES", "SPECIMEN_KEYS",
           "BINARY_INSTRON"]

#: metadata keys that name the specimen (from the name table)
SPECIMEN_KEYS = specimen_keys()

#: names recognised for each quantity (normalized; from the name table)
COLUMN_NAMES = {q: tuple(k for k, e in name_table()["names"].items() if e.quantity == q)
                for q in QUANTITY_NAMES}

#: binary Instron Bluehill sample and method files
BINARY_INSTRON = (".is_tens", ".id_tens", ".is_comp", ".id_comp", ".is_flex", ".id_flex", ".is_cyc",
                  ".id_cyc", ".im_tens", ".im_comp")

_HEADER_SEARCH = 1000      # rows searched for a header


@dataclass(frozen=True)
class Record:
    """One specimen's time, displacement and force channels, SI units, signs as in the file.

    Attributes
    ----------
    name : str
        Specimen name: the specimen label of the file, the specimen name of a batch file, or
        the file stem.
    source : str
        Path of the file it was read from.
    time : ndarray
        Time, s (strictly increasing).
    displacement : ndarray
        Displacement channel, m (a gap, a position, a stroke or an extension; see ``kind``).
    force : ndarray
        Force channel, N (compression may be negative).
    columns : tuple of str
        Column names used for time, displacement, force.
    units : tuple of str
        Units found in the file (or given) for those columns.
    layout : str
        Detected layout (``bluehill-2/3``, ``bluehill-universal``, ``localized``,
        ``shimadzu-trapezium``, ``zwick-testxpert``, ``mts-testsuite``, ``mts-793``,
        ``excel-xls``, ``excel-xlsx``, ``plain``).
    encoding, delimiter, decimal : str
        Detected text properties.
    first_line : int
        1-based line number of the first data row.
    metadata : dict
        ``key : value`` lines found above the data.
    label : str or None
        The specimen label written in the file, if any.
    name_kind : str or None
        Kind of displacement the column's name announces (name table).
    kind : str
        Kind of the displacement channel decided from the data
        (:func:`smcflow.calibration.displacement_kinds.decide_kind`).
    alternatives : tuple of (str, str)
        ``(quantity, column)`` candidates of the header that were not chosen.
    notes : tuple of str
        What the reader did beyond reading (rows dropped, blocks ignored).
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
    label: str | None = None
    name_kind: str | None = None
    kind: str = "gap"
    alternatives: tuple = ()
    notes: tuple = ()

    def line_of(self, index: int) -> int:
        """File line number (1-based) of sample ``index`` (data rows are consecutive lines)."""
        return self.first_line + int(index)


def parse_column_mapping(spec: str | dict | None) -> dict | None:
    """Parse ``"time=t:s,displacement=gap:mm,force=F:kN"`` into ``{"time": ("t", "s"), ...}``.

    Units are optional when the file gives them; a column may be left empty (``time=:s``) to
    keep the column found by name and give only its unit. Keys may be abbreviated ``t``,
    ``d``/``disp``/``gap``, ``f``.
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


# ----------------------------------------------------------------------------------- header

def _mapped_header(row, mapping):
    """The mapping's named columns in ``row`` as a HeaderMatch, or None."""
    idx = {}
    keys = [c.strip().strip('"').casefold() for c in row]
    names = [normalize_name(c) for c in row]
    for q in QUANTITY_NAMES:
        col = mapping[q][0]
        hit = [j for j in range(len(row)) if keys[j] == col.casefold() or names[j] == normalize_name(col)]
        if not hit:
            return None
        e = entry_of(row[hit[0]])
        idx[q] = Column(hit[0], row[hit[0]].strip(), split_name_unit(row[hit[0]])[1],
                        e if e is not None and e.quantity == q else NameEntry(q, names[hit[0]], 0))
    return [HeaderMatch(idx["time"], idx["displacement"], idx["force"])]


def _find_header(rows, mapping):
    """``(row index, [HeaderMatch], mapped)`` of the header, or ``(None, None, False)``."""
    named = mapping and all(mapping[q][0] for q in QUANTITY_NAMES)
    head = rows[:_HEADER_SEARCH]
    if named:
        for i in header_candidates(head, tuple(mapping[q][0] for q in QUANTITY_NAMES)):
            m = _mapped_header(head[i], mapping)
            if m:
                return i, m, True
    for i in header_candidates(head):
        m = match_header(head[i])
        if m:
            return i, m, False
    return None, None, False


def _no_header(where, rows, mapping, tried=()):
    if mapping and all(mapping[q][0] for q in QUANTITY_NAMES):
        want = ", ".join(f"{q}={c}" for q, (c, _) in mapping.items())
        return InputError(f"{where}: no header row holds the mapped columns ({want}) nor the names of "
                          "the name table; check the column names in --columns")
    best = None
    for i, row in enumerate(rows[:_HEADER_SEARCH]):
        found = {}
        for c in row:
            e = entry_of(c)
            if e is not None:
                found.setdefault(e.quantity, c.strip())
        if found and (best is None or len(found) > len(best[1])):
            best = (i, found)
    enc = (f" (encodings tried: {', '.join(tried)})" if len(tried) > 1 else "")
    hint = ("give a column mapping (--columns time=NAME:UNIT,displacement=NAME:UNIT,force=NAME:UNIT) "
            "or add the names to smcflow/data/record_columns.toml")
    if best is not None:
        i, found = best
        have = ", ".join(f"{q} {c!r}" for q, c in found.items())
        miss = ", ".join(q for q in QUANTITY_NAMES if q not in found)
        return InputError(f"{where}: no header row with time, displacement and force columns was found"
                          f"{enc}; line {i + 1} has {have} but no {miss} column; {hint}")
    return InputError(f"{where}: no header row with time, displacement and force columns was found{enc}; "
                      "expected names like Time/Extension/Load, Zeit/Traversenweg/Standardkraft, "
                      f"時間/試験力/ストローク; {hint}")


# --------------------------------------------------------------------------------- metadata

def _metadata(rows):
    meta = {}
    for r in rows:
        cells = [c.strip() for c in r if c.strip()]
        if not cells:
            continue
        if len(cells) == 1:
            c = cells[0]
            parts = None
            if " : " in c:
                parts = c.split(" : ", 1)
            elif ": " in c:
                parts = c.split(": ", 1)
            elif re.search(r"\S\s{2,}\S", c):
                parts = re.split(r"\s{2,}", c, maxsplit=1)
            if parts:
                k, v = parts[0], parts[1]
                k = k.split(" : ")[-1]
                meta.setdefault(k.rstrip(":").strip(), re.split(r"\s{2,}", v.strip())[0])
            continue
        k = cells[0].split(" : ")[-1].rstrip(":").strip()
        meta.setdefault(k, cells[1])
    return meta


def _label(meta):
    low = {k.casefold(): v for k, v in meta.items()}
    for k in SPECIMEN_KEYS:
        v = low.get(k.casefold(), "")
        if v and v.strip():
            return v.strip().strip('"')
    return None


# ---------------------------------------------------------------------------- table reader

@dataclass(frozen=True)
class _Text:
    """Rows of one file with how they were read."""

    where: str
    rows: list
    encoding: str
    delimiter: str
    layout: str | None = None        # fixed by the reader family (mts-793, excel-...)
    declared_decimal: str | None = None
    line_word: str = "line"


def _units(where, rows, hi, match, mapping):
    """Units (as written) of the chosen columns, the units row index or None."""
    units_row = None
    if hi + 1 < len(rows):
        nxt = rows[hi + 1]
        cells = [c for c in nxt if c.strip()]
        if cells and not any(_sniff.is_number(c) for c in cells):
            units_row = hi + 1
    out = []
    for q, col in zip(QUANTITY_NAMES, match.columns):
        u = col.unit
        if mapping and mapping[q][1]:
            u = mapping[q][1]
        if u is None and units_row is not None:
            r = rows[units_row]
            if col.index < len(r) and r[col.index].strip():
                u = normalize_unit(r[col.index])
        if u is None:
            for d in name_table()["default_units"]:
                if normalize_name(col.cell) in [normalize_name(n) for n in d.get("names", ())]:
                    u = d["units"][q]
        if u is None:
            chosen = ",".join(f"{qq}={c.cell}:UNIT" for qq, c in zip(QUANTITY_NAMES, match.columns))
            alts = "".join(f"; not chosen: {a.entry.quantity} {a.cell!r}" for a in match.alternatives)
            raise InputError(f"{where}: line {hi + 1}, column {col.cell!r}: no unit found for the {q} "
                             "(no units row below the names, no inline unit like 'Time (s)', and the "
                             "name table cites no documented default units for this export); give the "
                             f"units: --columns {chosen} (columns chosen by the name table{alts})")
        out.append(normalize_unit(u))
    return out, units_row


def _group_rows(txt, body_start, match, others, n_rows):
    """Number of data rows of one specimen from ``body_start`` and a note on what ends them."""
    rows, where = txt.rows, txt.where
    tj = match.time.index
    own = [c.index for c in match.columns]
    n = _sniff.leading_numbers([r[tj] if tj < len(r) else "" for r in rows[body_start:n_rows]])
    stop = body_start + n
    note = None
    if stop < n_rows:
        r = rows[stop]
        cells = [r[j] for j in own if j < len(r)]
        if any(c.strip() for c in cells):
            if tj < len(r) and r[tj].strip() == "" and any(_sniff.is_number(c) for c in cells):
                raise InputError(f"{where}: {txt.line_word} {stop + 1}, column {match.time.cell!r}: empty "
                                 "time cell inside the data block; remove the row or fill the time")
        if not others:
            # a single specimen: what follows must be a new block (a text row), not more data
            k = stop
            while k < n_rows and not any(c.strip() for c in rows[k]):
                k += 1
            if k < n_rows:
                nxt = rows[k]
                if all(j < len(nxt) and _sniff.is_number(nxt[j]) for j in own) and k != stop:
                    raise InputError(f"{where}: {txt.line_word} {k + 1}: data rows continue after the empty "
                                     f"{txt.line_word} {stop + 1}; remove the empty line (one block of "
                                     "data per specimen)")
                note = (f"{txt.line_word} {k + 1}: the rows from here on ({' '.join(c.strip() for c in nxt if c.strip())[:60]!r}"
                        " ...) are not part of the curve and were not read")
        else:
            for k in range(stop, n_rows):
                rk = rows[k]
                if any(j < len(rk) and rk[j].strip() for j in own):
                    raise InputError(f"{where}: {txt.line_word} {k + 1}, column {match.time.cell!r}: this "
                                     "specimen's data continue after an empty time cell "
                                     f"({txt.line_word} {stop + 1}); fill or remove the gap")
    return n, note


def _layout(txt, hi, matches, mapped, decimal):
    if txt.layout:
        return txt.layout
    if mapped and not any(c.entry.priority for c in matches[0].columns):
        return "plain"
    if len(matches) > 1:
        return "shimadzu-trapezium"
    fam = Counter(c.entry.family for c in matches[0].columns if c.entry.family)
    if fam:
        return fam.most_common(1)[0][0]
    if decimal == ",":
        return "localized"
    universal = matches[0].time.unit or any(r and r[0].strip().startswith("Results Table")
                                            for r in txt.rows[:hi])
    return "bluehill-universal" if universal else "bluehill-2/3"


def _column_cells(block, j):
    """The cells of column ``j`` of every row of ``block``, or None if a row is shorter."""
    try:
        return [r[j] for r in block]
    except IndexError:
        return None


def _read_table(txt: _Text, p: Path, mapping, found=None) -> list[Record]:
    where, rows = txt.where, txt.rows
    hi, matches, mapped = found if found else _find_header(rows, mapping)
    if hi is None:
        raise _no_header(where, rows, mapping)
    header = rows[hi]
    # the mapping's units apply where its names were found, or where it gives units only
    units_only = bool(mapping) and not all(mapping[q][0] for q in QUANTITY_NAMES)
    per_group_units = [_units(where, rows, hi, m, mapping if mapped or units_only else None) for m in matches]
    units_row = per_group_units[0][1]
    data_start = hi + (2 if units_row is not None else 1)
    while data_start < len(rows) and not any(c.strip() for c in rows[data_start]):
        data_start += 1
    # the data block ends at the next header-like row or the end
    n_rows = len(rows)
    counts = []
    for g, m in enumerate(matches):
        counts.append(_group_rows(txt, data_start, m, len(matches) > 1, n_rows))
    if all(n == 0 for n, _ in counts):
        raise InputError(f"{where}: {txt.line_word} {hi + 1}: no data rows below the header; export the "
                         "curve (raw data) of the test")
    # a data row wider than the header: unquoted decimal commas in a comma-delimited file
    # ("0,5,1,2,3,4" under Time,Gap,Force) or a misplaced header; never read by position
    width = max(j for j, c in enumerate(header) if c.strip()) + 1
    block = rows[data_start:data_start + max(n for n, _ in counts)]
    wide = range(data_start, data_start + len(block)) if max(map(len, block)) > width else ()
    for k in wide:
        extra = [c for c in rows[k][width:] if c.strip()]
        if extra:
            raise InputError(f"{where}: {txt.line_word} {k + 1}: {len(rows[k])} cells under a header of "
                             f"{width} columns ({txt.line_word} {hi + 1}), e.g. {rows[k][width]!r} beyond the "
                             "last name: unquoted decimal commas in a comma-delimited file? Re-export with "
                             "quoted cells, another delimiter or a decimal point")
    # decimal mark from every data cell of the chosen columns, read column by column
    cells_of = {}
    for g, (m, (n, _)) in enumerate(zip(matches, counts)):
        for col in m.columns:
            cells_of[g, col.index] = _column_cells(block[:n], col.index)
    evidence = []
    for g, (m, (n, _)) in enumerate(zip(matches, counts)):
        for col in m.columns:
            cells = cells_of[g, col.index]
            if cells is None:      # a row shorter than the header: the cells it has
                cells = [(r[col.index], data_start + 1 + k) for k, r in enumerate(block[:n]) if col.index < len(r)]
                evidence += [([c], line, col.cell) for c, line in cells]
            else:
                evidence.append((cells, data_start + 1, col.cell))
    decimal, thousands = _sniff.decide_decimal_columns(evidence, where, txt.declared_decimal, txt.delimiter)
    meta = _metadata(rows[:hi])
    label = _label(meta) if len(matches) == 1 else None      # a batch's specimens are named above the header
    layout = _layout(txt, hi, matches, mapped, decimal)
    # specimen names: a row directly above the header naming each specimen of a batch (or the
    # one specimen of a Shimadzu file)
    above = rows[hi - 1] if hi > 0 else []
    names = []
    for g, m in enumerate(matches):
        tj = m.time.index
        if len(matches) > 1:
            span = range(tj, max(c.index for c in m.columns) + 1)
            lab = next((above[j].strip() for j in span if j < len(above) and above[j].strip()), "")
            names.append(lab or f"{p.stem}#{g + 1}")
        else:
            filled = [j for j, c in enumerate(above) if c.strip()]
            lone = above[tj].strip() if filled == [tj] else ""
            names.append(label or lone or p.stem)
    records = []
    for g, (m, (units, _), (n, note)) in enumerate(zip(matches, per_group_units, counts)):
        spec = f" (specimen {names[g]!r})" if len(matches) > 1 else ""
        if n == 0:
            raise InputError(f"{where}: {txt.line_word} {hi + 1}: no data rows below the header{spec}")
        factors = [to_si_factor(q, u, f"{where}: {txt.line_word} {units_row + 1 if units_row is not None else hi + 1}, "
                                      f"column {c.cell!r}")
                   for q, u, c in zip(QUANTITY_NAMES, units, m.columns)]
        arrays = []
        for col, fac in zip(m.columns, factors):
            cells = cells_of[g, col.index]
            if cells is None or _sniff.first_blank(cells) is not None:
                cells = []
                for k in range(data_start, data_start + n):
                    r = rows[k]
                    if col.index >= len(r) or not r[col.index].strip():
                        raise InputError(f"{where}: {txt.line_word} {k + 1}, column {col.cell!r}: empty cell, "
                                         "expected a number; fill or remove the row")
                    cells.append(r[col.index])
            arrays.append(_sniff.to_floats(cells, decimal, thousands, where, data_start + 1, col.cell) * fac)
        t, d, f = arrays
        notes = [note] if note else []
        first = data_start + 1
        if n >= 2 and t[0] == t[1] == 0.0:
            # Bluehill 2 writes the reading taken before the test started with the first time
            t, d, f = t[1:], d[1:], f[1:]
            notes.append(f"{txt.line_word}s {first} and {first + 1} share the time {t[0]:g} s (Bluehill 2's "
                         f"reading before the start); {txt.line_word} {first} was dropped")
            first += 1
        if len(t) < 10:
            raise InputError(f"{where}: {txt.line_word} {hi + 1}: only {len(t)} data rows below the header"
                             f"{spec}; a squeeze test needs many more: export the whole curve")
        bad = np.nonzero(np.diff(t) <= 0)[0]
        if bad.size:
            k = int(bad[0]) + 1
            raise InputError(f"{where}: {txt.line_word} {first + k}, column {m.time.cell!r}: time {t[k]:g} s is "
                             f"not after the previous {t[k - 1]:g} s (expected increasing times); check that "
                             f"{m.time.cell!r} is the time column (--columns time=NAME:UNIT)")
        for col, a in zip(m.columns, (t, d, f)):
            bad = np.nonzero(~np.isfinite(a))[0]
            if bad.size:
                raise InputError(f"{where}: {txt.line_word} {first + int(bad[0])}, column {col.cell!r}: "
                                 f"{a[bad[0]]} is not a finite number{spec}; fill or remove the row")
        alts = tuple((c.entry.quantity, c.cell) for c in m.alternatives)
        records.append(Record(name=names[g], source=where, time=t, displacement=d, force=f,
                              columns=tuple(c.cell for c in m.columns), units=tuple(units), layout=layout,
                              encoding=txt.encoding, delimiter=txt.delimiter, decimal=decimal,
                              first_line=first, metadata=dict(meta), label=label,
                              name_kind=m.displacement.entry.kind,
                              kind=decide_kind(d, compressive(f), m.displacement.entry.kind),
                              alternatives=alts, notes=tuple(notes)))
    return records


# --------------------------------------------------------------------------- reader families

def _split(text, where):
    lines = text.splitlines()
    delimiter = _sniff.detect_delimiter(lines, where)
    return delimiter, _sniff.split_rows("\n".join(lines), delimiter)


class _Found(tuple):
    """Header names found under one decoding (compared between encodings), with the rows."""

    payload: tuple = ()
    line: int = 0


def _header_finder(where, mapping, delimiter=None, strict=True):
    """``text -> _Found or None``: the header names (and, when ``strict``, its units, which must
    be known units) found in a decoding of the file; only the head of the file is split."""
    def header_of(text):
        lines = text.splitlines()
        try:
            delim = delimiter or _sniff.detect_delimiter(lines, where)
        except InputError:
            return None
        rows = _sniff.split_rows("\n".join(lines[:_HEADER_SEARCH + 2]), delim)
        hi, matches, mapped = _find_header(rows, mapping)
        if hi is None:
            return None
        names = tuple(c.cell for m in matches for c in m.columns)
        if strict:
            nxt = rows[hi + 1] if hi + 1 < len(rows) else []
            units = []
            for q, c in zip(QUANTITY_NAMES * len(matches), (c for m in matches for c in m.columns)):
                u = c.unit or (nxt[c.index] if c.index < len(nxt) and not _sniff.is_number(nxt[c.index]) else "")
                if u.strip():
                    try:
                        lookup_unit(q, u)
                    except InputError:
                        return None
                units.append(u.strip())
            names += tuple(units)
        f = _Found(names)
        f.payload, f.line = (delim, (hi, matches, mapped)), hi + 1
        return f
    return header_of


def _decoded_rows(p: Path, raw: bytes, mapping, delimiter=None):
    """Decode (names and units found; else names only) and split the rows of a text export."""
    where = str(p)
    dec = decode(raw, where, _header_finder(where, mapping, delimiter))
    if dec.header is None:
        dec = decode(raw, where, _header_finder(where, mapping, delimiter, strict=False))
    if dec.header is None:
        delim, rows = (_split(dec.text, where) if delimiter is None
                       else (delimiter, _sniff.split_rows("\n".join(dec.text.splitlines()), delimiter)))
        raise _no_header(where, rows, mapping, dec.tried if not raw.isascii() else ())
    delim, found = dec.header.payload
    return dec, (delim, _sniff.split_rows("\n".join(dec.text.splitlines()), delim), found)


def _read_text(p: Path, raw: bytes, mapping) -> list[Record]:
    dec, (delimiter, rows, found) = _decoded_rows(p, raw, mapping)
    return _read_table(_Text(str(p), rows, dec.encoding, delimiter), p, mapping, found)


_MTS793 = re.compile(r"^MTS793\|")


def _read_mts793(p: Path, raw: bytes, mapping) -> list[Record]:
    """MTS 793 ``.dat``: ``MTS793|MPT|lang|..|<decimal>|<grouping>|<time sep>|...`` then blocks."""
    where = str(p)
    first = raw.split(b"\n", 1)[0].decode("latin-1").strip()
    fields = first.split("|")
    declared = fields[5] if len(fields) > 6 and fields[5] in ".," else None
    if declared is None:
        raise InputError(f"{where}: line 1: {first[:60]!r} does not declare the decimal mark in its "
                         "sixth field; export the file again from MTS 793")
    dec, (delimiter, rows, found) = _decoded_rows(p, raw, mapping, "\t")
    txt = _Text(where, rows, dec.encoding, "\t", layout="mts-793", declared_decimal=declared)
    return _read_table(txt, p, mapping, found)


def _cell_text(v) -> str:
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, (int, float)):
        return repr(float(v))
    return "" if v is None else str(v)


def _read_workbook(p: Path, raw: bytes, mapping) -> list[Record]:
    """``.xls`` (xlrd) or ``.xlsx`` (openpyxl): each sheet read as a table of cells."""
    where = str(p)
    sheets = []
    if raw.startswith(b"PK"):
        import openpyxl

        try:
            wb = openpyxl.load_workbook(p, read_only=True, data_only=True)
        except Exception as e:  # noqa: BLE001 - the library's own reason is the message
            raise InputError(f"{where}: not a readable .xlsx workbook ({e}); save it again from Excel") from None
        for ws in wb.worksheets:
            sheets.append((ws.title, [[_cell_text(v) for v in row] for row in ws.iter_rows(values_only=True)]))
        wb.close()
        layout, encoding = "excel-xlsx", "xlsx"
    else:
        import xlrd

        try:
            wb = xlrd.open_workbook(file_contents=raw)
        except Exception as e:  # noqa: BLE001
            raise InputError(f"{where}: not a readable .xls workbook ({e}); save it again from Excel") from None
        for sh in wb.sheets():
            sheets.append((sh.name, [[_cell_text(v) for v in sh.row_values(r)] for r in range(sh.nrows)]))
        layout, encoding = "excel-xls", f"xls ({wb.encoding})"
    for name, rows in sheets:
        hi, matches, mapped = _find_header(rows, mapping)
        if hi is not None:
            txt = _Text(f"{where} [sheet {name!r}]", rows, encoding, "cells", layout=layout,
                        declared_decimal=".", line_word="row")
            return _read_table(txt, p, mapping, (hi, matches, mapped))
    first = next(((n, r) for n, rows in sheets for r in rows if any(c.strip() for c in r)), None)
    what = (f"sheet {first[0]!r} starts with " + ", ".join(repr(c) for c in first[1] if c.strip())[:160]
            if first else "the workbook is empty")
    raise InputError(f"{where}: results table only, no curve: no sheet has time, displacement and force "
                     f"columns ({what}); export the raw data (the curve) of each specimen")


def read_records(path: str | Path, columns: str | dict | None = None) -> list[Record]:
    """Read every specimen of an export file.

    Parameters
    ----------
    path : str or Path
        The exported file.
    columns : str or dict, optional
        Column mapping (see :func:`parse_column_mapping`): names and units for files whose names
        are not in the name table, or only units (``time=:s``) for a file without a units row.
        When the mapped names are not in the file, the header is recognised from the name table.

    Returns
    -------
    list of Record
        One record per specimen (several for a side-by-side batch file).

    Raises
    ------
    InputError
        Missing, empty or binary file; no time/displacement/force columns; unknown, ambiguous or
        missing units; an ambiguous encoding, delimiter or decimal mark; non-numeric cells (with
        line and column); time not increasing (with line). Every message names the file, the
        line or column, what was found and what to do.
    """
    p = Path(path)
    where = str(p)
    if not p.is_file():
        raise InputError(f"{where}: file not found")
    raw = p.read_bytes()
    if not raw.strip():
        raise InputError(f"{where}: the file is empty")
    mapping = parse_column_mapping(columns)
    ext = p.suffix.lower()
    if ext in BINARY_INSTRON:
        raise InputError(f"{where}: a binary Instron Bluehill file ({ext}), not an export; export the "
                         "sample as CSV from Bluehill (Export > Raw data) and read that file")
    if ext in (".xls", ".xlsx") or raw.startswith(b"\xd0\xcf\x11\xe0") or raw.startswith(b"PK\x03\x04"):
        return _read_workbook(p, raw, mapping)
    if is_binary(raw):
        raise InputError(f"{where}: a binary file (NUL bytes in its first 8 kB), not a text export; "
                         "export the test as CSV or text from the machine's software")
    if _MTS793.match(raw[:8].decode("ascii", "replace")):
        return _read_mts793(p, raw, mapping)
    return _read_text(p, raw, mapping)
