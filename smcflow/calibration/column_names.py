"""The column-name table of record exports (``smcflow/data/record_columns.toml``) and its matching.

The table is data, not code: every name a reader recognises for time, displacement and force,
with a priority deciding between two candidates of one quantity in a header (ZwickRoell's
``Zeit`` and ``Prüfzeit``), the kind of displacement a name announces, and the metadata keys
holding a specimen label.
"""
from __future__ import annotations

import re
import tomllib
import unicodedata
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

from smcflow.calibration._sniff import text_rows
from smcflow.calibration.units import split_name_unit
from smcflow.errors import InputError

__all__ = ["QUANTITY_NAMES", "NameEntry", "Column", "HeaderMatch", "name_table", "normalize_name",
           "entry_of", "match_header", "header_candidates", "specimen_keys", "parse_table", "TABLE_PATH"]

QUANTITY_NAMES = ("time", "displacement", "force")
TABLE_PATH = "data/record_columns.toml"


@dataclass(frozen=True)
class NameEntry:
    """One recognised name: quantity, normalized name, priority, displacement kind, family."""

    quantity: str
    name: str
    priority: int
    kind: str | None = None
    family: str | None = None


@dataclass(frozen=True)
class Column:
    """A header cell recognised as a quantity: column index, cell text, inline unit, table entry."""

    index: int
    cell: str
    unit: str | None
    entry: NameEntry


@dataclass(frozen=True)
class HeaderMatch:
    """Chosen columns of one specimen (time, displacement, force) and the alternatives not chosen."""

    time: Column
    displacement: Column
    force: Column
    alternatives: tuple = ()

    @property
    def columns(self) -> tuple:
        return (self.time, self.displacement, self.force)


def normalize_name(cell: str) -> str:
    """The comparison key of a header cell: NFKC, case-folded, unit removed, blanks collapsed."""
    name, _ = split_name_unit(cell)
    name = unicodedata.normalize("NFKC", name).strip().casefold()
    name = re.sub(r"[\s_.]+", " ", name).strip(" :")
    return name


def parse_table(text: str, where: str = TABLE_PATH) -> dict:
    """Parse a name table (the TOML text of ``record_columns.toml``).

    Raises
    ------
    InputError
        A name listed twice, or a ``[[default_units]]`` entry without ``names``, the three units
        or the ``source`` citing the machine's documentation.
    """
    raw = tomllib.loads(text)
    out = {}
    for q in QUANTITY_NAMES:
        for e in raw[q]:
            key = normalize_name(e["name"])
            if key in out:
                raise InputError(f"{where}: name {e['name']!r} is listed twice")
            out[key] = NameEntry(q, key, int(e["priority"]), e.get("kind"), e.get("family"))
    defaults = tuple(raw.get("default_units", ()))
    for k, d in enumerate(defaults, start=1):
        if not (d.get("names") and set(d.get("units", {})) >= set(QUANTITY_NAMES) and str(d.get("source", "")).strip()):
            raise InputError(f"{where}: [[default_units]] entry {k} needs names, units for time, displacement "
                             "and force, and a source citing the machine's documentation of those units")
    return {"names": out, "specimen": tuple(raw["specimen"]["keys"]), "default_units": defaults}


@lru_cache(maxsize=None)
def name_table() -> dict:
    """``{normalized name: NameEntry}``, specimen keys and default units, loaded once from the data file."""
    return parse_table((resources.files("smcflow") / TABLE_PATH).read_text(encoding="utf-8"))


def entry_of(cell: str) -> NameEntry | None:
    """The table entry of a header cell, or None."""
    return name_table()["names"].get(normalize_name(cell))


def specimen_keys() -> tuple:
    """Metadata keys naming the specimen label, highest first."""
    return name_table()["specimen"]


def _best(cols: list) -> tuple:
    ranked = sorted(cols, key=lambda c: (-c.entry.priority, c.index))
    return ranked[0], ranked[1:]


#: what :func:`normalize_name` makes of a number cell (digits, signs, marks, an exponent)
_NUMBER_KEY = re.compile(r"[\d+\-,e ]*")
#: what a number cell is once stripped and case-folded (a column mapping compares that too)
_NUMBER_TEXT = re.compile(r"[\d+\-.,e\s]*")


@lru_cache(maxsize=None)
def _names_look_numeric() -> bool:
    """Could a number cell be a name of the table? (Then no row is passed over.)"""
    return any(_NUMBER_KEY.fullmatch(k) for k in name_table()["names"])


def header_candidates(rows: list[list[str]], names: tuple = ()) -> list[int]:
    """Indices of the rows that can hold a header: all but the rows of blanks and numbers.

    A row of numbers cannot hold a name, unless a name of the table (or one of ``names``, a
    column mapping's) is made of digits, signs and marks itself: then every row is a candidate.
    """
    if _names_look_numeric() or any(_NUMBER_TEXT.fullmatch(n.casefold())
                                    or _NUMBER_KEY.fullmatch(normalize_name(n)) for n in names):
        return list(range(len(rows)))
    return text_rows(rows)


def match_header(row: list[str]) -> list[HeaderMatch] | None:
    """Recognise a header row: one :class:`HeaderMatch` per specimen, or None.

    A row whose names repeat with a period (``Time,Force,Stroke,Time,Force,Stroke``) is a
    side-by-side batch, one specimen per period; otherwise the row is one specimen whose columns
    are found by name in any order, the highest priority chosen where a quantity has two names.
    """
    cols = []
    for j, c in enumerate(row):
        e = entry_of(c)
        if e is not None:
            cols.append(Column(j, c.strip(), split_name_unit(c)[1], e))
    if not {c.entry.quantity for c in cols} >= set(QUANTITY_NAMES):
        return None
    keys = [normalize_name(c) for c in row]
    while keys and not keys[-1]:
        keys.pop()
    times = [c.index for c in cols if c.entry.quantity == "time"]
    groups = [(0, len(keys))]
    if len(times) > 1:
        p = times[1] - times[0]
        starts = list(range(times[0], len(keys), p))
        if (p > 0 and len(keys) - times[0] == p * len(starts) and starts == times
                and all(keys[s:s + p] == keys[times[0]:times[0] + p] for s in starts)):
            groups = [(s, s + p) for s in starts]
    out = []
    for a, b in groups:
        mine = [c for c in cols if a <= c.index < b]
        chosen, alts = {}, []
        for q in QUANTITY_NAMES:
            qc = [c for c in mine if c.entry.quantity == q]
            if not qc:
                return None
            chosen[q], rest = _best(qc)
            alts += rest
        out.append(HeaderMatch(chosen["time"], chosen["displacement"], chosen["force"], tuple(alts)))
    return out
