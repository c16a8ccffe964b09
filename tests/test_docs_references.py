"""Every file of the repository that the documentation names exists.

README.md and docs/*.md point the reader at modules, tests, benchmarks and their results
(`benchmarks/results/compaction_beams.md`, `tests/test_compaction_solver.py::test_kkt_at_every_stored_state`).
A page that names a file since renamed or removed sends the reader nowhere. Each name in backquotes
that starts with one of the repository's folders must be a file or folder of this tree; ``{a,b}``
stands for both alternatives, and ``file.py::name`` must define ``name`` in that file.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: `folder/…` (optionally `{a,b}` alternatives and `::name`) inside backquotes
NAME = re.compile(r"`((?:smcflow|benchmarks|tests|docs|\.ci)/[A-Za-z0-9_./{},-]+?)(?:::([A-Za-z0-9_]+))?[`\s:(]")


def _names(page: Path):
    for line_no, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
        for m in NAME.finditer(line):
            path, attr = m.group(1).rstrip("."), m.group(2)
            braces = re.search(r"\{([^}]*)\}", path)
            variants = ([path[:braces.start()] + alt + path[braces.end():] for alt in braces.group(1).split(",")]
                        if braces else [path])
            for v in variants:
                yield line_no, v, attr


def test_the_pages_name_some_files():
    """The pattern finds the names (a pattern that matched nothing would make the test below vacuous)."""
    found = {v for page in PAGES for _, v, _ in _names(page)}
    assert "benchmarks/results/compaction_beams.md" in found and "docs/cli.md" in found
    assert len(found) > 50


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_named_file_exists(page):
    missing = []
    for line_no, path, attr in _names(page):
        target = ROOT / path
        if not target.exists():
            missing.append(f"{page.name}:{line_no}: {path}")
        elif attr and not re.search(rf"^\s*(?:def|class)\s+{attr}\b", target.read_text(encoding="utf-8"), re.M):
            missing.append(f"{page.name}:{line_no}: {path} defines no {attr}")
    assert not missing, "the documentation names files or names that do not exist:\n" + "\n".join(missing)
