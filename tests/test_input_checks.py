"""Input checks in one place with one message style (issue 16).

Every check of what comes in goes through :mod:`smcflow.quantities` and says, in this order:
where (file, line, object), the parameter, "expected" what, "got" what, and the advice
("looks like millimetres") where a unit mistake fits. The static test reads every message the
package raises as an InputError and fails on the older "X must be Y" wording.
"""
from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import numpy as np
import pytest

from smcflow.errors import InputError
from smcflow.quantities import QuantityError, choice, finite, integer, within

ROOT = Path(__file__).resolve().parents[1]

#: files whose wording is not yet in the one style (none left)
NOT_YET: set[str] = set()


def _raised_messages(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
            name = getattr(node.exc.func, "id", getattr(node.exc.func, "attr", ""))
            if name in ("InputError", "QuantityError", "_fail"):
                text = "".join(c.value for a in node.exc.args for c in ast.walk(a)
                               if isinstance(c, ast.Constant) and isinstance(c.value, str))
                yield node.lineno, text


def test_no_input_error_says_must():
    old = []
    for path in sorted((ROOT / "smcflow").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel in NOT_YET:
            continue
        old += [f"{rel}:{line}: {text!r}" for line, text in _raised_messages(path) if re.search(r"\bmust\b", text)]
    assert not old, "messages in the old style (write 'NAME: expected ..., got ...'):\n" + "\n".join(old)


def test_the_static_scan_sees_an_old_message(tmp_path):
    p = tmp_path / "m.py"
    p.write_text('def f(x):\n    raise InputError(f"x must be positive, got {x}")\n')
    assert [t for _, t in _raised_messages(p) if re.search(r"\bmust\b", t)]


@pytest.mark.parametrize("call,message", [
    (lambda: within("alpha", 1.5, 0, 1, open_low=True), r"^alpha: expected a value in \(0, 1\], got 1\.5$"),
    (lambda: within("phi_f", 0.7, 0, 2 / math.pi, open_low=True, open_high=True, where="card x", why="w"),
     r"^card x: phi_f: expected a value in \(0, 0\.63662\) \(w\), got 0\.7$"),
    (lambda: within("s", float("nan"), 0, 16), r"^s: expected a value in \[0, 16\], got nan$"),
    (lambda: within("s", "3", 0, 16), r"^s: expected a value in \[0, 16\], got '3'$"),
    (lambda: integer("plies", 0, 1, where="charge c"), r"^charge c: plies: expected an integer ≥ 1, got 0$"),
    (lambda: integer("n", 2.5, 2), r"^n: expected an integer ≥ 2, got 2\.5$"),
    (lambda: integer("n", True, 0), r"^n: expected an integer ≥ 0, got True$"),
    (lambda: choice("friction", "bingham", ("evolving", "none"), where="scene"),
     r"^scene: friction: expected one of evolving, none, got 'bingham'$"),
    (lambda: finite("k0", float("inf")), r"^k0: expected a finite number \(SI units\), got inf$"),
])
def test_model_range_checks_speak_like_the_unit_check(call, message):
    with pytest.raises(QuantityError, match=message) as e:
        call()
    assert e.value.reason in str(e.value)      # the scene reader puts its file and line before the reason


def test_accepted_values_come_back_as_numbers():
    assert within("a", np.float64(0.5), 0, 1) == 0.5 and integer("n", 3.0) == 3 and integer("n", np.int64(4)) == 4
    assert choice("k", "x", ("x", "y")) == "x" and finite("c", -2) == -2.0


@pytest.mark.parametrize("build,message", [
    (lambda: __import__("smcflow.plane", fromlist=["x"]).rectangle(0, 0, -1, 1, "box"),
     r"box: width: expected a positive value"),
    (lambda: __import__("smcflow.plane", fromlist=["x"]).disc(0, 0, 50, "disc"),
     r"disc: radius: 50 m is outside .* 50 looks like millimetres: write 0\.05 or 50mm"),
    (lambda: __import__("smcflow.plane", fromlist=["x"]).plane_mesh(
        __import__("smcflow.plane", fromlist=["x"]).rectangle(0, 0, 0.1, 0.1), 0.0), r"mesh: cell_size: expected a positive"),
    (lambda: __import__("smcflow.rheology", fromlist=["x"]).squeeze_force_analytic(
        __import__("smcflow.rheology", fromlist=["x"]).default_card(), 6e-3, 0.05, 7e-3, 1e-3),
     r"h_end: expected a value in \(0, 0\.006\) m \(below h0"),
    (lambda: __import__("smcflow.foam.squeeze", fromlist=["x"]).SqueezeSetup(
        mu=1e3, h0=6e-3, h_end=2e-3, R0=0.05, speed=1e-3, steps=1), r"steps: expected an integer ≥ 2, got 1"),
])
def test_checks_of_every_layer_have_the_one_style(build, message):
    with pytest.raises(InputError, match=message):
        build()


def test_an_unknown_displacement_kind_is_named_not_a_traceback():
    """platen_gap with a kind that is not one of auto, gap, position, stroke, extension: the one
    check's message (it was a NameError: the check was called but never imported)."""
    from smcflow.calibration.squeeze_test import platen_gap

    with pytest.raises(InputError, match=r"displacement kind: expected one of auto, .*, got 'bogus'"):
        platen_gap(None, None, kind="bogus")
