"""The one unit rule and plausibility check (smcflow.quantities) and where it is applied."""
from __future__ import annotations

import math
import textwrap

import pytest

from smcflow.errors import InputError
from smcflow.quantities import KINDS, check, parse_quantity
from smcflow.rheology import MaterialCard, default_card


@pytest.mark.parametrize("text, kind, si", [
    ("6.4mm", "gap", 6.4e-3), ("6.4 mm", "gap", 6.4e-3), ("0.0064", "gap", 0.0064),
    ("95g", "sample_mass", 0.095), ("0.5mm/s", "speed", 5e-4), ("30mm/min", "speed", 5e-4),
    ("1000Pa.s", "viscosity", 1000.0), ("1000 Pa·s", "viscosity", 1000.0), ("2kPa.s", "viscosity", 2000.0),
    ("1.86g/cm3", "density", 1860.0), ("30%", "fraction", 0.3), ("1GPa", "modulus", 1e9),
    ("90deg", "angle", math.pi / 2), ("2e-3", "gap", 2e-3), (2e-3, "gap", 2e-3),
])
def test_parse_with_unit_suffix(text, kind, si):
    assert check("x", text, kind) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("name, value, kind, advice", [
    ("--R0", 50, "length", "50 looks like millimetres: write 0.05 or 50mm"),
    ("fiber_length", 50, "fibre", "50 looks like millimetres: write 0.05 or 50mm"),
    ("--mass", 95, "sample_mass", "95 looks like grams: write 0.095 or 95g"),
    ("--density", 1.86, "density", "1.86 looks like g/cm³: write 1860 or 1.86g/cm3"),
    ("--speed", 2, "speed", "2 looks like millimetres per second: write 0.002 or 2mm/s"),
    ("fiber_fraction", 30, "fraction", "30 looks like a percentage: write 0.3 or 30%"),
])
def test_implausible_values_say_which_unit_they_look_like(name, value, kind, advice):
    with pytest.raises(InputError) as e:
        check(name, value, kind)
    msg = str(e.value)
    assert msg.startswith(f"{name}: ") and advice in msg and "SI" in msg


@pytest.mark.parametrize("value, fragment", [
    ("nan", "finite"), (float("inf"), "finite"), ("abc", "expected a number"), (True, "expected a number"),
    ("6.4kg", "unit 'kg' does not fit"), (-1e-3, "positive"), (0, "positive"), ([1, 2], "expected a number"),
])
def test_bad_values_are_named(value, fragment):
    with pytest.raises(InputError, match=fragment):
        check("--h0", value, "gap", where="cli")


def test_zero_allowed_on_request_and_where_prefix():
    assert check("--films", 0, "gap", allow_zero=True) == 0.0
    with pytest.raises(InputError, match=r"^scene.toml, line 3: mu: "):
        check("mu", -1, "viscosity", where="scene.toml, line 3")


def test_every_kind_accepts_its_own_si_unit_and_its_range_ends():
    for name, k in KINDS.items():
        if not math.isfinite(k.high):
            continue
        assert check("x", k.high, name) == k.high
        if k.low > 0:
            assert check("x", k.low, name) == k.low
        if k.unit:
            assert parse_quantity(f"{k.high} {k.unit}", name) == pytest.approx(k.high)


def test_card_with_fibre_length_in_millimetres_is_refused(tmp_path):
    d = default_card().to_dict()
    d["bundles"]["fiber_length"] = 50
    with pytest.raises(InputError, match="fiber_length.*50 looks like millimetres"):
        MaterialCard.from_dict(d, "card.toml")
    d["bundles"]["fiber_length"] = "50mm"                     # a unit suffix in a file is fine
    assert MaterialCard.from_dict(d, "card.toml").fiber_length == pytest.approx(0.05)


SCENE = """
[mould]
shape = "disc"
radius = "150mm"

[[charge]]
shape = "disc"
radius = 0.05
plies = 3
ply_thickness = "2mm"

[press]
speed_profile = [["6mm", "1mm/s"], [2e-3, 0.5e-3]]
final_gap = 2e-3

[material]
card = "smcflow:LF-SMC-30"
"""


def test_scene_accepts_unit_suffixes_and_names_a_bad_string(tmp_path):
    from smcflow.scenes.scene import load_scene

    p = tmp_path / "s.toml"
    p.write_text(textwrap.dedent(SCENE))
    s = load_scene(p)
    assert s.mould.shape.radius == pytest.approx(0.15) and s.h0 == pytest.approx(6e-3)
    assert s.press.speed_profile[0] == pytest.approx((6e-3, 1e-3))
    p.write_text(textwrap.dedent(SCENE).replace('"1mm/s"', '"fast"'))
    with pytest.raises(InputError, match=r"line 13: \[press\] speed_profile: expected a number.*'fast'"):
        load_scene(p)
    p.write_bytes(textwrap.dedent(SCENE).encode() + "# caf\xe9\n".encode("latin-1"))
    with pytest.raises(InputError, match="not a UTF-8 text file"):
        load_scene(p)
