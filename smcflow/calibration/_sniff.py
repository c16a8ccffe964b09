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
from collections import Counter
from dataclasses import dataclass, field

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


# Whole columns at once. Every rule of this module looks at a cell's marks, signs, blanks, the
# letters e/E and which characters are digits, and tells a leading 1-9 from a leading 0, never
# at which digit 1-9 it is. So a cell's *shape* -- the cell with the digits 1-9 written 9 -- gets
# the verdict of the cell itself, and a column of thousands of cells has a few dozen shapes:
# each distinct shape is judged once (in order of first appearance, so "the first cell that..."
# is kept), with one str.translate over the joined column instead of a loop over its cells.
_SHAPE_BYTES = bytes.maketrans(b"123456789", b"999999999")


def joined(cells: list[str]) -> str | None:
    """The cells joined by newlines, or None when a cell holds a newline itself (a quoted cell)."""
    text = "\n".join(cells)
    return text if text.count("\n") == len(cells) - 1 else None


def shapes(cells: list[str]) -> list[str] | None:
    """The shape of each cell (digits 1-9 written 9), or None if a cell holds a newline."""
    text = joined(cells)
    if text is None:
        return None
    # bytes.translate is a table lookup, many times faster than str.translate; in UTF-8 the
    # bytes of the digits 1-9 never occur inside another character's encoding
    return (text.encode("utf-8", "surrogatepass").translate(_SHAPE_BYTES)
            .decode("utf-8", "surrogatepass").split("\n"))


def leading_numbers(cells: list[str]) -> int:
    """How many cells from the first on are numbers (:func:`is_number`)."""
    sh = shapes(cells)
    if sh is None:
        n = 0
        for c in cells:
            if not is_number(c):
                break
            n += 1
        return n
    for u in dict.fromkeys(sh):
        if not is_number(u):
            return sh.index(u)
    return len(cells)


def count_numbers(cells: list[str]) -> int:
    """How many cells are numbers (:func:`is_number`)."""
    sh = shapes(cells)
    if sh is None:
        return sum(1 for c in cells if is_number(c))
    return sum(n for u, n in Counter(sh).items() if is_number(u))


def text_rows(rows: list[list[str]]) -> list[int]:
    """Indices of the rows holding a cell that is neither blank nor a number (a header, a
    label); the rows of numbers, most of a file, are passed over without a look at each cell."""
    flat = [c for r in rows for c in r]
    sh = shapes(flat)
    if sh is None:
        return [i for i, r in enumerate(rows) if not all(not c.strip() or is_number(c) for c in r)]
    plain = {u: not u.strip() or is_number(u) for u in dict.fromkeys(sh)}
    text = np.fromiter(map(plain.__getitem__, sh), bool, len(sh)) == 0
    ends = np.cumsum(np.fromiter(map(len, rows), int, len(rows)))
    seen = np.concatenate(([0], np.cumsum(text)))          # text cells before each cell
    in_row = np.diff(seen[np.concatenate(([0], ends))])     # text cells of each row
    return np.nonzero(in_row)[0].tolist()


def first_blank(cells: list[str]) -> int | None:
    """Index of the first blank cell, or None."""
    sh = shapes(cells)
    if sh is None:
        return next((k for k, c in enumerate(cells) if not c.strip()), None)
    return next((sh.index(u) for u in dict.fromkeys(sh) if not u.strip()), None)


def split_rows(text: str, delimiter: str) -> list[list[str]]:
    """Split text into rows of cells (csv quoting rules), one list per physical line."""
    return list(csv.reader(io.StringIO(text), delimiter=delimiter, quotechar='"'))


def detect_delimiter(lines: list[str], where: str = "") -> str:
    """Delimiter maximising the numeric cells per line of the data block (the last lines).

    A comma-delimited file with unquoted decimal commas splits into more cells than its header
    has names; the table reader refuses it (:func:`smcflow.calibration.records.read_records`).
    """
    tail = []                   # the last 60 non-blank lines, read from the end
    for ln in reversed(lines):
        if ln.strip():
            tail.append(ln)
            if len(tail) == 60:
                break
    tail.reverse()
    best, best_score = ",", -1.0
    for d in DELIMITERS:
        rows = list(csv.reader(tail, delimiter=d, quotechar='"'))
        cells = [c for r in rows for c in r if c.strip()]
        if not cells:
            continue
        widths = [len([c for c in r if c.strip()]) for r in rows]
        if max(widths) < 2:
            continue
        numeric = count_numbers(cells)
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


@dataclass
class _Evidence:
    """What a run of cells says about the decimal mark (merged in the order of the cells)."""

    decisive: dict = field(default_factory=lambda: {".": None, ",": None})   # first deciding cell
    grouping: dict = field(default_factory=lambda: {".": False, ",": False})  # a cell groups digits
    undecided: tuple | None = None                                           # first ``1,234`` cell
    any_comma: bool = False

    def merge(self, other: "_Evidence") -> None:
        for mark in ".,":
            self.decisive[mark] = self.decisive[mark] or other.decisive[mark]
            self.grouping[mark] = self.grouping[mark] or other.grouping[mark]
        self.undecided = self.undecided or other.undecided
        self.any_comma = self.any_comma or other.any_comma


def _evidence_of_cells(cells) -> _Evidence:
    """Evidence of ``(cell, line, column)`` items, one cell at a time (every form of cell)."""
    ev = _Evidence()
    decisive, grouping = ev.decisive, ev.grouping
    for cell, line, col in cells:
        m, expo = _mantissa(cell)
        ev.any_comma = ev.any_comma or "," in m
        nd, nc = m.count("."), m.count(",")
        if nd and nc:
            dec = "." if m.rfind(".") > m.rfind(",") else ","
            decisive[dec] = decisive[dec] or (cell, line, col)
            grouping[dec == "." and "," or "."] = True
        elif nd > 1 or nc > 1:
            g = "." if nd else ","
            other = "," if g == "." else "."
            decisive[other] = decisive[other] or (cell, line, col)
            grouping[g] = True
        elif nd or nc:
            mark = "." if nd else ","
            if not expo and _GROUPED_INT[mark].match(m):
                ev.undecided = ev.undecided or (cell, line, col, mark)
            else:
                decisive[mark] = decisive[mark] or (cell, line, col)
    return ev


def _evidence_of_column(cells: list[str], first_line: int, column: str) -> _Evidence:
    """Evidence of one column's consecutive cells (lines ``first_line``, ``first_line + 1``, ...),
    judged shape by shape (see :func:`shapes`)."""
    sh = shapes(cells)
    if sh is None:
        return _evidence_of_cells((c, first_line + k, column) for k, c in enumerate(cells))
    ev = _Evidence()

    def item(shape):
        k = sh.index(shape)
        return cells[k], first_line + k, column

    for u in dict.fromkeys(sh):
        one = _evidence_of_cells([(u, 0, column)])
        for mark in ".,":
            if one.decisive[mark] and not ev.decisive[mark]:
                ev.decisive[mark] = item(u)
            ev.grouping[mark] = ev.grouping[mark] or one.grouping[mark]
        if one.undecided and not ev.undecided:
            ev.undecided = (*item(u), one.undecided[3])
        ev.any_comma = ev.any_comma or one.any_comma
    return ev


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
    return _decide(_evidence_of_cells(cells), where, declared, delimiter)


def decide_decimal_columns(columns, where: str = "", declared: str | None = None,
                           delimiter: str | None = None) -> tuple[str, str | None]:
    """:func:`decide_decimal` of whole columns: ``(cells, first line, column name)`` each, the
    cells of one column on consecutive lines, the columns in the order they are read.

    The same evidence, the same marks and the same refusals (naming the same cells) as
    :func:`decide_decimal` of every cell in that order; a column of plain numbers is decided by
    whole-column regular expressions rather than cell by cell.
    """
    ev = _Evidence()
    for cells, first_line, column in columns:
        ev.merge(_evidence_of_column(cells, first_line, column))
    return _decide(ev, where, declared, delimiter)


def _decide(ev: _Evidence, where, declared, delimiter) -> tuple[str, str | None]:
    decisive, grouping, undecided = ev.decisive, dict(ev.grouping), ev.undecided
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
                grouping[other] = True
            return dec, (other if grouping[other] else None)
    if undecided and delimiter == "," and not ev.any_comma:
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
    sh = shapes(cells)
    if sh is not None and all(_convertible(u, decimal, thousands)[0] for u in dict.fromkeys(sh)):
        # every cell is valid: each is float() of it without its grouping marks and with its
        # comma made a point, which is what the cell-by-cell loop below does to it
        text = "\n".join(cells)
        if thousands:
            text = text.replace(thousands, "")
        if decimal == ",":
            text = text.replace(",", ".")
        try:
            return np.fromiter(map(float, text.split("\n")), float, len(cells))
        except ValueError:
            pass
    out = np.empty(len(cells))
    for k, c in enumerate(cells):
        ok, s = _convertible(c, decimal, thousands)
        try:
            if not ok:
                raise ValueError
            out[k] = float(s)
        except ValueError:
            raise InputError(f"{where}: line {first_line + k}, column {column!r}: {c!r} is not a number "
                             f"(decimal mark {decimal!r}"
                             + (f", digit grouping {thousands!r})" if thousands else ")")) from None
    return out


def _convertible(cell: str, decimal: str, thousands: str | None) -> tuple[bool, str]:
    """Is ``cell`` a number under the marks, and its text for ``float``."""
    s = cell.strip()
    ok = bool(_NUM.match(s)) or (thousands is not None and bool(_NUM_GROUPED.match(s)))
    if ok and thousands and thousands in s:
        m, _ = _mantissa(s)
        ip = m.split(decimal)[0]
        ok = bool(_GROUPED_INT[thousands].match(ip.lstrip("+-")))
        s = s.replace(thousands, "")
    if ok and decimal == ",":
        ok = "." not in s
        s = s.replace(",", ".")
    elif ok and decimal == "." and "," in s:
        ok = False
    return ok, s
