"""Text-level detection for instrument exports: encoding, delimiter, decimal mark (internal)."""
from __future__ import annotations

import csv
import io
import re

from smcflow.errors import InputError

# words whose presence in a header tells cp1250 (central Europe) from cp1252 (western Europe)
_VOCAB = ("zeit", "traversenweg", "standardweg", "kraft", "last", "prüf", "weg", "čas", "síla", "siła",
          "dráha", "zatížení", "przemieszczenie", "czas", "posun", "posuv", "déplacement", "temps",
          "charge", "fuerza", "vzorek", "próbka", "materiál", "poznámka", "zkušební", "lisování",
          "obciążenie", "werkstoff", "prüfer", "probe")

_NUM = re.compile(r"^[+-]?(\d+([.,]\d*)?|[.,]\d+)([eE][+-]?\d+)?$")
_NUM_THOUSANDS = re.compile(r"^[+-]?\d{1,3}([,.' ]\d{3})+([.,]\d*)?([eE][+-]?\d+)?$")


def decode(raw: bytes, where: str) -> tuple[str, str]:
    """Decode an export: UTF-8 (with or without BOM), else cp1250/cp1252 chosen by vocabulary."""
    if raw.startswith(b"\xff\xfe") or raw.startswith(b"\xfe\xff"):
        try:
            return raw.decode("utf-16"), "utf-16"
        except UnicodeDecodeError:
            pass
    try:
        return raw.decode("utf-8-sig"), "utf-8"
    except UnicodeDecodeError:
        pass
    best = None
    for enc in ("cp1252", "cp1250"):
        try:
            text = raw.decode(enc)
        except UnicodeDecodeError:
            continue
        low = text[:20000].lower()
        score = sum(low.count(w) for w in _VOCAB)
        if best is None or score > best[0]:
            best = (score, text, enc)
    if best is None:
        try:
            return raw.decode("latin-1"), "latin-1"
        except UnicodeDecodeError:  # pragma: no cover - latin-1 decodes every byte
            raise InputError(f"{where}: cannot decode the file as text") from None
    return best[1], best[2]


def read_rows(path, what: str = "file", one_line_delimiter: str | None = None
              ) -> tuple[str, str, str, list[list[str]]]:
    """Read a delimited text file: ``(where, encoding, delimiter, rows)``.

    Decodes with :func:`decode`, detects the delimiter on the data block (or takes
    ``one_line_delimiter`` for a file of a single line, when given) and splits the rows.
    ``what`` names the file in the errors ("sample sheet").

    Raises
    ------
    InputError
        Missing or empty file, or an undecodable one.
    """
    from pathlib import Path

    p = Path(path)
    where = str(p)
    if not p.is_file():
        raise InputError(f"{where}: {what} not found")
    raw = p.read_bytes()
    if not raw.strip():
        raise InputError(f"{where}: the {what} is empty")
    text, encoding = decode(raw, where)
    lines = text.splitlines()
    if one_line_delimiter is not None and len(lines) <= 1:
        delimiter = one_line_delimiter
    else:
        delimiter = detect_delimiter(lines)
    return where, encoding, delimiter, split_rows("\n".join(lines), delimiter)


def is_number(cell: str) -> bool:
    """Does a cell look like a number (either decimal mark, optional thousands grouping)?"""
    c = cell.strip()
    return bool(_NUM.match(c) or _NUM_THOUSANDS.match(c))


def split_rows(text: str, delimiter: str) -> list[list[str]]:
    """Split text into rows of cells (csv quoting rules), one list per physical line."""
    return [row for row in csv.reader(io.StringIO(text), delimiter=delimiter, quotechar='"')]


def detect_delimiter(lines: list[str]) -> str:
    """Delimiter maximising the number of numeric cells per line in the data block."""
    tail = [ln for ln in lines if ln.strip()][-60:]
    best, best_score = ",", -1.0
    for d in (";", "\t", ","):
        rows = list(csv.reader(tail, delimiter=d, quotechar='"'))
        cells = [c for r in rows for c in r if c.strip()]
        if not cells:
            continue
        widths = [len(r) for r in rows]
        if max(widths) < 2:
            continue
        numeric = sum(1 for c in cells if is_number(c))
        # numeric cells per line, favouring splits where (nearly) every cell is a number
        score = numeric / len(rows) * (numeric / len(cells)) ** 2
        if score > best_score + 1e-12:
            best, best_score = d, score
    return best


def detect_decimal(cells: list[str], delimiter: str) -> tuple[str, str | None]:
    """Return (decimal mark, thousands separator or None) from a sample of numeric cells."""
    comma_only = dot_only = both_comma_last = both_dot_last = 0
    for c in cells:
        c = c.strip()
        hc, hd = "," in c, "." in c
        if hc and hd:
            if c.rfind(",") > c.rfind("."):
                both_comma_last += 1
            else:
                both_dot_last += 1
        elif hc:
            comma_only += 1
        elif hd:
            dot_only += 1
    if both_comma_last > both_dot_last:
        return ",", "."
    if both_dot_last > 0:
        return ".", ","
    if comma_only and not dot_only:
        # a comma inside a comma-separated file can only be a quoted thousands separator
        return (",", None) if delimiter != "," else (".", ",")
    return ".", None
