"""The scene-format reference ``docs/scenes.md``, generated from :mod:`smcflow.scenes.scene_format`.

``python -m smcflow.scenes._reference > docs/scenes.md`` rewrites it; a test checks that the file in
the repository is what the code generates.
"""
from __future__ import annotations

import math

from smcflow.quantities import KINDS
from smcflow.scenes.scene_format import ARRAY_TABLES, REQUIRED_TABLES, TABLE_DOCS, TABLES, VALUE_TYPES, Key

__all__ = ["scene_reference"]

_PREAMBLE = """# The scene format

Generated from the code by `python -m smcflow.scenes._reference > docs/scenes.md` (a test checks
that it is up to date). `smcflow run SCENE.toml` and `smcflow mould --scene SCENE.toml` read this one
format; `smcflow scene new squeeze|plate|demo|ensemble` prints commented examples, and
`smcflow scene check SCENE.toml` validates a file without running it.

- A bare number is SI (m, m/s, kg, kg/m³, Pa·s, N, s); a string with a unit suffix is accepted
  (`radius = "150mm"`, `speed = "0.5mm/s"`). Every number is range-checked: a value outside the
  range below is refused with the unit it looks like (`radius = 150` → "150 looks like millimetres").
- An unknown table or key is refused with the closest known one; every error names the file, the line
  and the key.
- `smcflow:NAME` names data shipped with smcflow (`smcflow:LF-SMC-30` is the default material card,
  `smcflow:records/*.csv` the example records); other file names are relative to the scene file.
"""


def _number(x: float) -> str:
    if x in (math.inf, -math.inf):
        return "∞" if x > 0 else "−∞"
    return f"{x:g}"


def _value(key: Key) -> str:
    """The kind of value of a key and, for a quantity, its SI unit and plausible range."""
    if key.kind in VALUE_TYPES:
        return VALUE_TYPES[key.kind]
    k = KINDS[key.kind]
    if k.low == -math.inf and k.high == math.inf and key.low is None and key.high is None:
        return "a number"
    low = key.low if key.low is not None else k.low
    high = key.high if key.high is not None else k.high
    unit = f" {k.unit}" if k.unit else ""
    zero = " (or 0)" if key.allow_zero else ""
    return f"{key.kind}: {_number(low)} … {_number(high)}{unit}{zero}"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _table(name: str) -> str:
    head = f"[[{name}]]" if name in ARRAY_TABLES else f"[{name}]"
    need = " (required)" if name in REQUIRED_TABLES else ""
    rows = ["| key | value | default | meaning |", "|---|---|---|---|"]
    for key, k in TABLES[name].items():
        rows.append("| " + " | ".join(_cell(c) for c in (f"`{key}`", _value(k), k.default or "—", k.meaning)) + " |")
    return f"## `{head}`{need}\n\n{TABLE_DOCS[name]}\n\n" + "\n".join(rows) + "\n"


def _units() -> str:
    """The unit suffixes of each kind of quantity the format uses."""
    used = sorted({k.kind for t in TABLES.values() for k in t.values() if k.kind in KINDS})
    rows = ["| kind | what | SI unit | suffixes accepted |", "|---|---|---|---|"]
    for name in used:
        k = KINDS[name]
        if not k.units:
            continue
        rows.append("| " + " | ".join(_cell(c) for c in (name, k.what, k.unit or "—",
                                                          ", ".join(f"`{u}`" for u in k.units))) + " |")
    return "## Units\n\nA quantity's value is a bare SI number or a string with one of these suffixes.\n\n" \
        + "\n".join(rows) + "\n"


def scene_reference() -> str:
    """The Markdown text of ``docs/scenes.md``."""
    return "\n".join([_PREAMBLE] + [_table(t) for t in TABLES] + [_units()])


if __name__ == "__main__":
    print(scene_reference(), end="")
