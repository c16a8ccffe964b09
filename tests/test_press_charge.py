"""One Charge and one Press (issue 16): the scene model, the gap-averaged case writer and the
gap-resolved squeeze take the same classes, defined once (smcflow/plane/charge.py, smcflow/press.py)."""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from smcflow.errors import InputError
from smcflow.plane import Charge, rectangle
from smcflow.press import Press

ROOT = Path(__file__).resolve().parents[1]


def test_one_definition_of_each_in_the_package():
    defined = {"Charge": [], "Press": []}
    for path in sorted((ROOT / "smcflow").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef) and node.name in defined:
                defined[node.name].append(path.relative_to(ROOT).as_posix())
    assert defined == {"Charge": ["smcflow/plane/charge.py"], "Press": ["smcflow/press.py"]}


def test_scene_and_foam_names_are_the_same_classes():
    from smcflow.foam import hele_shaw
    from smcflow import scenes
    assert scenes.Charge is hele_shaw.Charge is Charge
    assert scenes.Press is hele_shaw.Press is Press


def test_scene_press_becomes_the_mould_scene_press_unchanged(tmp_path):
    from conftest import disc_scene
    from smcflow.scenes import load_scene
    from smcflow.scenes._hele_shaw import mould_scene
    from smcflow.rheology import default_card

    p = tmp_path / "s.toml"
    p.write_text(disc_scene())
    s = load_scene(p)
    ms = mould_scene(s, default_card())
    assert ms.charges == s.charges                      # the scene's charges, not copies of another class
    assert ms.press.speed == s.press.speed and ms.press.final_gap == s.press.final_gap
    assert ms.press.start_gap == pytest.approx(s.h0)
    assert ms.press.end_time == pytest.approx((s.h0 - 2e-3) / 1e-3)


def test_three_ways_of_closing_give_one_gap_table():
    const = Press.constant_speed(6e-3, 2e-3, 1e-3)
    prof = Press(2e-3, speed_profile=((6e-3, 1e-3), (2e-3, 1e-3))).starting_at(6e-3)
    table = Press.from_table([0.0, 2.0, 4.0], [6e-3, 4e-3, 2e-3])
    timed = Press.time_profile(6e-3, 2e-3, [0.0], [1e-3])
    for p in (prof, table, timed):
        assert p.end_time == pytest.approx(const.end_time, rel=1e-9)
        assert p.gap(1.5) == pytest.approx(const.gap(1.5), rel=1e-9)
        assert p.speed_at(3e-3) == pytest.approx(1e-3, rel=1e-9)


def test_press_refusals_name_the_parameter():
    with pytest.raises(InputError, match=r"press: final_gap: expected a gap smaller than start_gap"):
        Press.constant_speed(3e-3, 4e-3, 1e-3)
    with pytest.raises(InputError, match=r"press: speed: 500 m/s is outside .* 500 looks like millimetres per second: write 0\.5 or 500mm/s"):
        Press(2e-3, speed=0.5 * 1e3)
    with pytest.raises(InputError, match=r"press: speed: expected one of speed, speed_profile"):
        Press(2e-3)
    with pytest.raises(InputError, match=r"press: gaps: expected positive gaps .* decrease"):
        Press.from_table(np.array([0.0, 1.0]), np.array([3e-3, 4e-3]))
    with pytest.raises(InputError, match=r"press: start_gap: the gap table h\(t\) needs the gap at t = 0"):
        Press(2e-3, speed=1e-3).times



@pytest.mark.parametrize("profile, why", [
    (((2e-3, 1e-3), (6e-3, 0.5e-3)), r"expected gaps that decrease strictly .* got 0\.002, 0\.006 m"),
    (((3e-3, 1e-3), (3e-3, 0.5e-3)), r"expected gaps that decrease strictly .* got 0\.003, 0\.003 m"),
    (((6e-3, 1e-3), (2e-3, 0.5e-3), (4e-3, 2e-3)), r"expected gaps that decrease strictly"),
    (5, r"expected a list of \(gap m, speed m/s\) pairs"),
    (((1.5e-3, 1e-3), (1e-3, 0.5e-3)), r"expected gaps above final_gap \(0\.002 m\), where the press closes, "
                                       r"got 0\.0015 m and below"),
])
def test_a_speed_profile_is_in_the_order_of_the_closing(profile, why):
    """Rising, repeated or shuffled gaps are a mistake (two speeds at one gap, a time series):
    refused, not sorted silently; a number is not a profile (it raised TypeError)."""
    with pytest.raises(InputError, match=r"press: speed_profile: " + why):
        Press(2e-3, speed_profile=profile)


def test_a_schedule_and_its_given_gaps_agree():
    sched = ((0.0, 6e-3), (2.0, 2e-3))
    assert Press(2e-3, schedule=sched, start_gap="6mm").start_gap == pytest.approx(6e-3)   # was a TypeError
    with pytest.raises(InputError, match=r"press: final_gap: expected the schedule's last gap 0\.002 m, got 0\.001"):
        Press(1e-3, schedule=sched)                     # was silently replaced by 2 mm
    with pytest.raises(InputError, match=r"press: start_gap: expected the schedule's first gap 0\.006 m"):
        Press(2e-3, schedule=sched, start_gap=5e-3)
    with pytest.raises(InputError, match=r"press: schedule: expected at least two"):
        Press.from_table([], [])


def test_the_gap_table_of_a_frozen_press_is_read_only():
    p = Press.constant_speed(6e-3, 2e-3, 1e-3)
    with pytest.raises(ValueError):
        p.times[-1] = 1.0
    assert p.end_time == pytest.approx(4.0)


@pytest.mark.parametrize("press,message", [
    # the press's own refusal, reported at the scene's file and line
    ("speed_profile = [[2e-3, 1e-3], [4e-3, 0.5e-3]]",
     r"s\.toml, line \d+: \[press\] speed_profile: expected gaps that decrease strictly"),
    # neither way of closing: both are named
    ("", r"s\.toml, line \d+: \[press\]: missing key 'speed' \(m/s\), or 'speed_profile'"),
])
def test_a_scene_reports_the_press_refusal_at_its_line(tmp_path, press, message):
    from conftest import disc_scene
    from smcflow.scenes import load_scene

    p = tmp_path / "s.toml"
    p.write_text(disc_scene(press=press))
    with pytest.raises(InputError, match=message):
        load_scene(p)


def test_charge_checks_and_derived_values():
    c = Charge(rectangle(0, 0, 0.1, 0.2, "strip"), plies=3, ply_thickness="2mm", mass="95g")
    assert c.thickness == pytest.approx(6e-3) and c.mass == pytest.approx(0.095)
    assert c.volume == pytest.approx(0.02 * 6e-3)
    with pytest.raises(InputError, match=r"charge strip: plies: expected an integer ≥ 1, got 0"):
        Charge(rectangle(0, 0, 0.1, 0.2, "strip"), plies=0)
    with pytest.raises(InputError, match=r"charge strip: ply_thickness: .*2 looks like millimetres"):
        Charge(rectangle(0, 0, 0.1, 0.2, "strip"), ply_thickness=2)


def test_a_mould_scene_closes_its_press_from_the_thickest_charge():
    from smcflow.foam.hele_shaw import MouldScene
    charges = (Charge(rectangle(0, 0, 0.05, 0.05, "a"), plies=2), Charge(rectangle(0.1, 0, 0.05, 0.05, "b"), plies=3))
    ms = MouldScene(rectangle(0, 0, 0.2, 0.1, "box"), charges, Press(3e-3, speed=1e-3))
    assert ms.press.start_gap == pytest.approx(6e-3) and ms.end_time == pytest.approx(3.0)
    with pytest.raises(InputError, match=r"scene: time_step_scale: expected a value in \(0, 16\], got 20"):
        MouldScene(rectangle(0, 0, 0.2, 0.1, "box"), charges, Press(3e-3, speed=1e-3), time_step_scale=20)


def test_a_charge_needs_an_outline():
    with pytest.raises(InputError, match=r"charge: outline: expected an Outline .*, got 'rect'"):
        Charge("rect")                                  # was AttributeError: 'str' object has no attribute 'name'


def test_a_mould_scene_names_a_wrong_charge_press_or_cell_size():
    from smcflow.foam.hele_shaw import MouldScene
    box, strip = rectangle(0, 0, 0.2, 0.1, "box"), Charge(rectangle(0, 0, 0.05, 0.1, "strip"), plies=2)
    assert MouldScene(box, strip, Press(3e-3, speed=1e-3)).charges == (strip,)   # was TypeError: not iterable
    with pytest.raises(InputError, match=r"scene: charges\[0\]: expected a Charge"):
        MouldScene(box, (rectangle(0, 0, 0.05, 0.1),), Press(3e-3, speed=1e-3))
    with pytest.raises(InputError, match=r"scene: press: expected a Press .*, got 0\.001"):
        MouldScene(box, (strip,), 1e-3)                # was AttributeError: 'float' object has no attribute
    with pytest.raises(InputError, match=r"scene: cell_size: 50 m is outside .* 50 looks like millimetres"):
        MouldScene(box, (strip,), Press(3e-3, speed=1e-3), cell_size=50)


def test_press_from_a_measured_gap_history_keeps_its_sag_and_refuses_what_is_not_a_closing():
    """Press.from_gap_history: the means over gap bins of a noisy record (0.5 mm/s sagging by 5 %
    towards the end, 5 µm/s of noise) follow the noise-free speed to 1 %, end at its last gap."""
    rng = np.random.default_rng(3)
    g = np.linspace(6e-3, 1.8e-3, 3000)
    true = 0.5e-3 * (1 - 0.05 * ((6e-3 - g) / 4.2e-3) ** 3)
    p = Press.from_gap_history(g, true + rng.normal(0, 5e-6, g.size), pairs=40)
    gaps, speeds = np.array(p.speed_profile).T
    assert p.final_gap == pytest.approx(1.8e-3) and p.start_gap == pytest.approx(6e-3)
    assert 30 <= len(gaps) <= 42 and np.all(np.diff(gaps) < 0)
    assert np.max(np.abs(speeds / np.interp(gaps, g[::-1], true[::-1]) - 1)) < 1e-2
    with pytest.raises(InputError, match="gap history: expected a closing"):
        Press.from_gap_history(g[::-1], true)
    with pytest.raises(InputError, match="gap history: expected as many speeds as gaps"):
        Press.from_gap_history(g, true[:-1])


def test_a_charge_knows_the_shape_its_outline_was_given_as():
    """A Charge built in Python from disc(...) is a disc (its exact radius and centre), as in a
    scene; from rectangle(...) a rectangle; from a plain polygon a polygon; moved with the outline."""
    from smcflow.plane import Shape, disc, polygon

    d = Charge(disc(0.01, 0.0, 0.05))
    assert d.shape == Shape("disc", 0.05, (0.01, 0.0))
    assert Charge(rectangle(0, 0, 0.2, 0.1)).shape == Shape("rectangle", None, (0.1, 0.05))
    assert Charge(polygon([(0, 0), (0.1, 0), (0, 0.1)])).shape.kind == "polygon"
    assert Charge(disc(0, 0, 0.05).translated(0.02, 0.03)).shape.center == (0.02, 0.03)
    assert Charge(disc(0, 0, 0.05), shape=Shape("polygon")).shape.kind == "polygon"   # an explicit shape wins
