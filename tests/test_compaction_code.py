"""The code floor of smcflow/compaction/ (issue: a compaction code a newcomer can change), checked on
the source with ``ast``: no function longer than ~80 lines or with more than 10 parameters, no
integer index into a state tuple or a counter array (their fields and counters have names), and one
definition of the event policy shared by the contact-space loop and the compiled network loop."""
import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "smcflow" / "compaction"
MAX_LINES = 80
MAX_ARGS = 10

#: the names under which the event loops hold their state: the NamedTuples of the spring network
#: (MT, BT, DT and their short forms), the counters and floats of a loop, the event table, the
#: candidate rows and node subset, the rigid modes (columns: translation, rotation)
STATE_NAMES = {"MT", "BT", "DT", "cr", "sub", "scr", "A", "path", "o", "cal", "factors",
               "st", "fs", "cnt", "ev", "modes", "mode_rate"}


def _modules():
    files = sorted(PKG.glob("*.py"))
    assert files, f"no sources under {PKG}"
    return [(p.name, ast.parse(p.read_text(), filename=str(p))) for p in files]


def _functions():
    for name, tree in _modules():
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield name, node


def _n_args(fn):
    a = fn.args
    return (len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None)
            + (a.kwarg is not None))


def test_no_function_over_80_lines():
    long = [f"{m}::{f.name} ({f.end_lineno - f.lineno + 1} lines)" for m, f in _functions()
            if f.end_lineno - f.lineno + 1 > MAX_LINES]
    assert not long, f"split these functions (limit {MAX_LINES} lines): {long}"


def test_no_function_over_10_arguments():
    wide = [f"{m}::{f.name} ({_n_args(f)} arguments)" for m, f in _functions() if _n_args(f) > MAX_ARGS]
    assert not wide, f"group the arguments of these functions (limit {MAX_ARGS}): {wide}"


def _base_name(node):
    """``DT`` for ``DT``, ``cnt`` for ``DT.cnt`` or ``self.cnt``."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return node.attr
    return None


def _int_constants(sl):
    """Integer constants used as an index (also inside a tuple index or as slice bounds)."""
    parts = sl.elts if isinstance(sl, ast.Tuple) else [sl]
    out = []
    for p in parts:
        if isinstance(p, ast.Slice):
            out += [b for b in (p.lower, p.upper, p.step) if b is not None]
        else:
            out.append(p)
    return [p for p in out if isinstance(p, ast.Constant) and isinstance(p.value, int)
            or isinstance(p, ast.UnaryOp) and isinstance(p.operand, ast.Constant)]


def test_no_numeric_index_into_state():
    sites = []
    for m, tree in _modules():
        for node in ast.walk(tree):
            if isinstance(node, ast.Subscript) and _base_name(node.value) in STATE_NAMES:
                if _int_constants(node.slice):
                    sites.append(f"{m}:{node.lineno} {ast.unparse(node)}")
    assert not sites, f"{len(sites)} numeric indices into state tuples/counters (name them): {sites[:20]}"


def _called(tree):
    """Names of the functions called in a module (``f`` for ``f(...)`` and ``mod.f(...)``)."""
    return {_base_name(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}


#: the event policy: candidate rows → ratio test → (refresh the candidates | advance | record) → Murty's
#: rule and the anti-cycling guard → activation, release and the listing's bonding, each defined once
#: in _policy.py
POLICY = ("candidates", "closing_bound", "ratio_test", "needs_refresh", "advance_to", "advance_rows", "earlier",
          "degenerate_step", "next_band", "mark_active", "mark_released", "touching_rows", "top_sum")
#: what each loop calls: the contact-space loop (solver.py, which also drives the network loop's
#: candidate refresh) and the compiled network loop (_network_path.py)
CALLED = {"solver.py": {"candidates", "next_band", "closing_bound", "ratio_test", "needs_refresh", "advance_to",
                        "degenerate_step", "mark_active", "mark_released", "touching_rows", "top_sum"},
          "_network_path.py": {"closing_bound", "ratio_test", "needs_refresh", "advance_to", "degenerate_step",
                               "mark_active", "mark_released", "touching_rows", "top_sum"}}


def test_one_event_policy_for_both_loops():
    mods = dict(_modules())
    defined = {}
    for m, f in _functions():
        defined.setdefault(f.name, []).append(m)
    for name in POLICY:
        assert defined.get(name) == ["_policy.py"], f"{name}: defined in {defined.get(name)}, expected once in _policy.py"
    for loop, names in CALLED.items():
        missing = names - _called(mods[loop])
        assert not missing, f"{loop} does not call the policy's {sorted(missing)}"
    # and no second ratio test or advance of its own
    for stale in ("scan_rows", "_ratio_test", "_advance", "advance", "_top_sum"):
        assert stale not in defined, f"{stale} (a second copy of the policy) is defined in {defined[stale]}"


if __name__ == "__main__":
    pytest.main([__file__, "-q"])
