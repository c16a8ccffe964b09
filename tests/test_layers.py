"""The package's import graph follows the layers of docs/design.md §2.

The layers are read from the table of docs/design.md §2 (so the page and the code cannot
disagree), and every ``import`` of every module under ``smcflow/`` is read with :mod:`ast`,
including the imports inside functions, which hide a cycle from the interpreter but not from
the design: a module may import its own layer and the layers below it, never one above.
"""
from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "smcflow"
DESIGN = ROOT / "docs" / "design.md"


def design_layers() -> dict[str, int]:
    """Top-level name under ``smcflow`` (package or module) → layer, from docs/design.md §2."""
    text = DESIGN.read_text(encoding="utf-8")
    section = text[text.index("## 2. Layers"):text.index("## 3.")]
    layers: dict[str, int] = {}
    for row in re.finditer(r"^\|\s*(\d+)\s*\|([^|]*)\|", section, flags=re.M):
        for path in re.findall(r"`smcflow/([A-Za-z_0-9]+)(?:/|\.py)`", row.group(2)):
            layers[path] = int(row.group(1))
    return layers


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in the file, at any depth."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    return imports_of(path.read_text(encoding="utf-8"), package, str(path))


def imports_of(source: str, package: str, filename: str = "<source>") -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in ``source``, a module of ``package``."""
    found = []
    for node in ast.walk(ast.parse(source, filename=filename)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = parts[:len(parts) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            # ``from smcflow import scenes`` imports the sub-package ``smcflow.scenes``
            found += ([(node.lineno, f"{module}.{alias.name}") for alias in node.names] if module == "smcflow"
                      else [(node.lineno, module)])
    return found


def _top(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "smcflow" and len(parts) > 1 else None


def layer_violations(layers: dict[str, int]) -> list[str]:
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        own = _top(_module_name(path))
        if own is None or own not in layers:
            continue
        for line, module in imported_modules(path):
            other = _top(module)
            if other is not None and other != own and other in layers and layers[other] > layers[own]:
                bad.append(f"{path.relative_to(ROOT)}:{line} imports {module} "
                           f"(layer {layers[other]} above {own}'s layer {layers[own]})")
    return bad


def test_design_page_places_every_package():
    layers = design_layers()
    assert layers, "docs/design.md §2 has no layer table"
    tops = {p.name if p.is_dir() else p.stem for p in PACKAGE.iterdir()
            if (p.is_dir() and (p / "__init__.py").exists()) or (p.suffix == ".py" and p.name != "__init__.py")}
    missing = sorted(tops - set(layers))
    assert not missing, f"docs/design.md §2 gives no layer to: {missing}"


def test_lower_layers_never_import_higher_ones():
    violations = layer_violations(design_layers())
    assert not violations, "\n".join(violations)


def test_foam_imports_nothing_from_scenes():
    imports = [(path, line, module) for path in sorted((PACKAGE / "foam").rglob("*.py"))
               for line, module in imported_modules(path) if _top(module) == "scenes"]
    assert not imports, imports


@pytest.mark.parametrize("source, expected", [
    ("def f():\n    from smcflow.scenes.outline import Outline\n", ["smcflow.scenes.outline"]),
    ("from ..scenes import outline\n", ["smcflow.scenes"]),
    ("from . import runner\n", ["smcflow.foam"]),
    ("from smcflow import scenes\n", ["smcflow.scenes"]),
    ("import smcflow.scenes.mesh2d as m\n", ["smcflow.scenes.mesh2d"]),
])
def test_the_reader_sees_lazy_relative_and_package_imports(source, expected):
    assert [m for _, m in imports_of(source, "smcflow.foam")] == expected


def test_a_foam_module_importing_scenes_is_a_violation(tmp_path, monkeypatch):
    # the check itself can fail: the same walk over a copy of the tree with one such import
    copy = tmp_path / "smcflow" / "foam"
    copy.mkdir(parents=True)
    (copy / "__init__.py").write_text("")
    (copy / "probe.py").write_text("def f():\n    from smcflow.scenes import pipeline\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", tmp_path / "smcflow")
    assert layer_violations(design_layers()) == [
        "smcflow/foam/probe.py:2 imports smcflow.scenes (layer 4 above foam's layer 3)"]
