"""Delimiter and decimal mark of a delimited export, decided per file from evidence (internal).

Decimal mark (:func:`decide_decimal`): every numeric cell of the data columns is evidence.

- a cell holding both marks (``1,234.5``, ``1.234,5``): the last is the decimal mark, the other
  groups digits;
- a mark occurring twice in a cell (``1.234.567``) groups digits, so the other is the decimal;
- a single mark that cannot group digits (a group of other than three digits, a leading ``0``,
  an exponent: ``0,5``, ``44,7``, ``2,05e-02``) is the decimal mark;
- a single mark followed by exactly three digits (``1,234``) could be either: alone it decides
  nothing, except that a comma-delimited file with no comma in any cell cannot use a decimal
  comma (it would have to quote every number), so there ``1.234`` is 1.234.

Decisive cells for both marks, or no decisive cell but undecided ones, refuse the file, naming a
cell of each reading. A comma inside a quoted cell of a comma-delimited file is treated like any
other comma: ``"44,7"`` is 44.7, never 447.
"""
from __future__ import annotations

import csv
import io
import re

import numpy as np

from smcflow.errors import InputError

DELIMITERS = (";", "\t", ",")

_NUM = re.compile(r"^[+-]?(\d+([.,]\d*)?|[.,]\d+)([eE][+-]?\d+)?$")
_NUM_GROUPED = re.compile(r"^[+-]?\d{1,3}([,.]\d{3})+([.,]\d*)?([eE][+-]?\d+)?$")
_GROUPED_INT = {m: re.compile(rf"^[1-9]\d{{0,2}}(\{m}\d{{3}})+$") for m in ".,"}


def is_number(cell: str) -> bool:
    """Does a cell look like a number (either decimal mark, optional digit grouping)?"""
    c = cell.strip()
    return bool(_NUM.match(c) or _NUM_GROUPED.match(c))


def split_rows(text: str, delimiter: str) -> list[list[str]]:
    """Split text into rows of cells (csv quoting rules), one list per physical line."""
    return [row for row in csv.reader(io.StringIO(text), delimiter=delimiter, quotechar='"')]


def detect_delimiter(lines: list[str], where: str = "") -> str:
    """Delimiter maximising the numeric cells per line of the data block (the last lines).

    A comma-delimited file with unquoted decimal commas splits into more cells than its header
    has names; the table reader refuses it (:func:`smcflow.calibration.records.read_records`).
    """
    tail = [ln for ln in lines if ln.strip()][-60:]
    best, best_score = ",", -1.0
    for d in DELIMITERS:
        rows = list(csv.reader(tail, delimiter=d, quotechar='"'))
        cells = [c for r in rows for c in r if c.strip()]
        if not cells:
            continue
        widths = [len([c for c in r if c.strip()]) for r in rows]
        if max(widths) < 2:
            continue
        numeric = sum(1 for c in cells if is_number(c))
        # numeric cells per line, favouring splits where (nearly) every cell is a number
        score = numeric / len(rows) * (numeric / len(cells)) ** 2
        if score > best_score + 1e-12:
            best, best_score = d, score
    return best


_EXPONENT = re.compile(r"^(.*?)([eE][+-]?\d+)$")


def _mantissa(c: str) -> tuple[str, bool]:
    c = c.strip().lstrip("+-")
    if "e" not in c and "E" not in c:
        return c, False
    m = _EXPONENT.match(c)
    return (m.group(1), True) if m else (c, False)


def decide_decimal(cells, where: str = "", declared: str | None = None,
                   delimiter: str | None = None) -> tuple[str, str | None]:
    """Decimal mark and digit-grouping mark (or None) from the evidence of the module docstring.

    Parameters
    ----------
    cells : iterable of (str, int, str)
        Cell text, 1-based line and column name of each data cell.
    where : str
        The file, for messages.
    declared : str, optional
        A decimal mark the file declares (MTS 793's first line); the cells must agree with it.
    delimiter : str, optional
        The file's delimiter: a comma-delimited file none of whose cells holds a comma cannot
        use a decimal comma (it would have to quote every number), so its point is decimal.

    Raises
    ------
    InputError
        Cells deciding for both marks, or only undecided cells (``1,234``).
    """
    decisive = {".": None, ",": None}
    grouping = {".": None, ",": None}
    undecided = None
    any_comma = False
    for cell, line, col in cells:
        m, expo = _mantissa(cell)
        any_comma = any_comma or "," in m
        nd, nc = m.count("."), m.count(",")
        if nd and nc:
            dec = "." if m.rfind(".") > m.rfind(",") else ","
            decisive[dec] = decisive[dec] or (cell, line, col)
            grouping[dec == "." and "," or "."] = (cell, line, col)
        elif nd > 1 or nc > 1:
            g = "." if nd else ","
            other = "," if g == "." else "."
            decisive[other] = decisive[other] or (cell, line, col)
            grouping[g] = (cell, line, col)
        elif nd or nc:
            mark = "." if nd else ","
            if not expo and _GROUPED_INT[mark].match(m):
                undecided = undecided or (cell, line, col, mark)
            else:
                decisive[mark] = decisive[mark] or (cell, line, col)
    if declared is not None:
        other = "," if declared == "." else "."
        if decisive[other]:
            c, ln, col = decisive[other]
            raise InputError(f"{where}: line {ln}, column {col!r}: {c!r} has the decimal mark {other!r} "
                             f"but the file declares {declared!r}; check the export settings")
        return declared, (other if grouping[other] else None)
    if decisive["."] and decisive[","]:
        (c1, l1, k1), (c2, l2, k2) = decisive["."], decisive[","]
        raise InputError(f"{where}: the decimal mark is ambiguous: line {l1}, column {k1!r} reads "
                         f"{c1!r} with a decimal point and line {l2}, column {k2!r} reads {c2!r} with a "
                         "decimal comma; re-export the file with one decimal mark")
    for dec in (".", ","):
        if decisive[dec]:
            other = "," if dec == "." else "."
            if undecided and undecided[3] == other:
                grouping[other] = grouping[other] or undecided[:3]
            return dec, (other if grouping[other] else None)
    if undecided and delimiter == "," and not any_comma:
        return ".", None
    if undecided:
        c, ln, col, mark = undecided
        value_dec = c.replace(mark, ".")
        value_grp = c.replace(mark, "")
        raise InputError(f"{where}: line {ln}, column {col!r}: {c!r} could be {value_dec} (decimal "
                         f"{'comma' if mark == ',' else 'point'}) or {value_grp} (digit grouping) and no "
                         "cell of the file decides; re-export with more decimals or without digit "
                         "grouping")
    return ".", None


def to_floats(cells: list[str], decimal: str, thousands: str | None, where: str, first_line: int,
              column: str) -> np.ndarray:
    """Numbers of one column with the file's decimal and grouping marks.

    Raises
    ------
    InputError
        A cell that is not a number under those marks (with its line and column), including a
        badly grouped one (``12.34,5``).
    """
    if decimal == "." and thousands is None:
        try:
            return np.array(cells, dtype=float)
        except ValueError:
            pass
    out = np.empty(len(cells))
    grouped = _GROUPED_INT[thousands] if thousands else None
    for k, c in enumerate(cells):
        s = c.strip()
        ok = bool(_NUM.match(s)) or (thousands is not None and bool(_NUM_GROUPED.match(s)))
        if ok and thousands and thousands in s:
            m, _ = _mantissa(s)
            ip = m.split(decimal)[0]
            ok = bool(grouped.match(ip.lstrip("+-")))
            s = s.replace(thousands, "")
        if ok and decimal == ",":
            ok = "." not in s
            s = s.replace(",", ".")
        elif ok and decimal == "." and "," in s:
            ok = False
        try:
            if not ok:
                raise ValueError
            out[k] = float(s)
        except ValueError:
            raise InputError(f"{where}: line {first_line + k}, column {column!r}: {c!r} is not a number "
                             f"(decimal mark {decimal!r}"
                             + (f", digit grouping {thousands!r})" if thousands else ")")) from None
    return out
