"""Scene files: validation before anything runs (issue 8: typo, unit mistake, charge outside, missing CSV)."""
from __future__ import annotations

import math
import textwrap
from pathlib import Path

import pytest

from smcflow.errors import InputError
from smcflow.scenes.scene import load_scene

from conftest import disc_scene

BASE = disc_scene(ply_thickness="2.0e-3", card="card.toml", material="")


def write(tmp_path: Path, text: str) -> Path:
    (tmp_path / "card.toml").write_text("name = 'x'\n")
    (tmp_path / "a.csv").write_text("t,x,f\n")
    p = tmp_path / "scene.toml"
    p.write_text(textwrap.dedent(text))
    return p


def test_valid_squeeze_scene(tmp_path):
    s = load_scene(write(tmp_path, BASE))
    assert s.is_radial_squeeze
    assert s.h0 == pytest.approx(6e-3)
    assert s.charge_volume == pytest.approx(math.pi * 0.05 ** 2 * 6e-3)
    assert s.fidelity == "auto"


def test_typo_in_key_names_file_line_and_suggestion(tmp_path):
    p = write(tmp_path, BASE.replace("final_gap", "final_gpa"))
    with pytest.raises(InputError) as e:
        load_scene(p)
    msg = str(e.value)
    assert str(p) in msg and "final_gpa" in msg and "final_gap" in msg
    assert "line 14" in msg


def test_unit_mistake_millimetres(tmp_path):
    p = write(tmp_path, BASE.replace("ply_thickness = 2.0e-3", "ply_thickness = 2.1"))
    with pytest.raises(InputError, match=r"ply_thickness.*millimetres.*0\.0021"):
        load_scene(p)


def test_charge_larger_than_mould(tmp_path):
    p = write(tmp_path, BASE.replace("radius = 0.05", "radius = 0.2"))
    with pytest.raises(InputError, match=r"\[charge\]\[0\].*outside the mould"):
        load_scene(p)


def test_charge_touching_the_wall_is_accepted(tmp_path):
    text = BASE.replace('shape = "disc"\nradius = 0.15', 'shape = "rectangle"\nwidth = 0.8\nheight = 0.6')
    text = text.replace('shape = "disc"\nradius = 0.05', 'shape = "rectangle"\nwidth = 0.2\nheight = 0.6')
    s = load_scene(write(tmp_path, text))
    assert not s.is_radial_squeeze
    assert s.charges[0].outline.area == pytest.approx(0.12)


def test_missing_csv(tmp_path):
    text = BASE.replace('card = "card.toml"', 'records = ["missing.csv"]\nfiber_length = 0.05\n'
                        'bundle_width = 1e-3\nbundle_thickness = 0.1e-3\nfiber_fraction = 0.3')
    with pytest.raises(InputError, match="record file not found.*missing.csv"):
        load_scene(write(tmp_path, text))


def test_records_need_bundle_geometry(tmp_path):
    text = BASE.replace('card = "card.toml"', 'records = ["a.csv"]')
    with pytest.raises(InputError, match="fiber_length"):
        load_scene(write(tmp_path, text))


def test_final_gap_larger_than_charge(tmp_path):
    with pytest.raises(InputError, match="final gap"):
        load_scene(write(tmp_path, BASE.replace("final_gap = 2e-3", "final_gap = 7e-3")))


def test_unknown_fidelity(tmp_path):
    with pytest.raises(InputError, match="resolved"):
        load_scene(write(tmp_path, BASE + '\n[fidelity]\nlevel = "resolvd"\n'))


def test_unknown_table(tmp_path):
    with pytest.raises(InputError, match="did you mean '\\[?press"):
        load_scene(write(tmp_path, BASE + '\n[pres]\nspeed = 1\n'))


def test_notch_excludes_points(tmp_path):
    text = BASE.replace('shape = "disc"\nradius = 0.15',
                        'shape = "rectangle"\nwidth = 0.8\nheight = 0.6\nnotches = [{center = [0.8, 0.3], radius = 0.1}]')
    s = load_scene(write(tmp_path, text.replace('radius = 0.05', 'radius = 0.05\ncenter = [0.1, 0.1]')))
    assert not s.mould.contains(0.75, 0.3)
    assert s.mould.contains(0.6, 0.3)


def test_shipped_templates_are_valid():
    root = Path(__file__).resolve().parents[1] / "smcflow" / "data" / "scenes"
    for p in sorted(root.glob("*.toml")):
        s = load_scene(p)
        assert s.charge_volume > 0


def test_scene_reference_is_generated_from_the_format():
    """docs/scenes.md is the rendering of smcflow.scenes.scene_format, which the loader accepts."""
    from smcflow.scenes._reference import scene_reference

    doc = Path(__file__).resolve().parents[1] / "docs" / "scenes.md"
    assert doc.read_text(encoding="utf-8") == scene_reference(), \
        "docs/scenes.md is stale: python -m smcflow.scenes._reference > docs/scenes.md"


def test_every_documented_key_is_read_and_ranged(tmp_path):
    """Each documented quantity key of [material] is range-checked by the loader with the documented
    kind: 1000× its plausible upper bound is refused, naming the key."""
    from smcflow.quantities import KINDS
    from smcflow.scenes.scene_format import TABLES, VALUE_TYPES

    for table, keys in TABLES.items():
        for name, key in keys.items():
            assert key.kind in KINDS or key.kind in VALUE_TYPES, (table, name, key.kind)
    for name in ("mu", "density", "alpha", "fiber_fraction"):
        key = TABLES["material"][name]
        high = key.high if key.high is not None else KINDS[key.kind].high
        (tmp_path / "card.toml").write_text("")
        f = tmp_path / f"{name}.toml"
        f.write_text(textwrap.dedent(BASE) + f"{name} = {high * 1000:g}\n")
        with pytest.raises(InputError, match=rf"\[material\] {name}"):
            load_scene(f)
