"""Planar outlines, the 2-D mould mesh and the scene checks of the gap-averaged solver (no OpenFOAM).

Closed forms: polygon areas (shoelace vs the exact shapes), cell fractions summing to the
covered area, the polyMesh writer's invariants (every cell closed: its outward face-area vectors
sum to zero; each internal face shared by two cells, owner < neighbour, sorted), the press
profile's stroke; and the refusals with clear messages.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smcflow.errors import InputError
from smcflow.foam.hele_shaw import Charge, MouldScene, Press, plate_mould_scene, write_case
from smcflow.foam.polymesh import _faces, write_polymesh
from smcflow.plane import plane_mesh
from smcflow.plane.outline import (cell_fractions, contains, disc, polygon, rectangle, sector,
                                    with_semicircular_notch)


def test_shape_areas_match_closed_forms():
    assert rectangle(0, 0, 0.8, 0.6).area == pytest.approx(0.48, rel=1e-12)
    assert disc(0.1, 0.2, 0.05).area == pytest.approx(math.pi * 0.05**2, rel=1e-12)
    assert sector(0, 0, 0.05, 0, math.pi / 2).area == pytest.approx(math.pi * 0.05**2 / 4, rel=1e-5)
    # the thesis's plate mould: 800 x 600 mm plus a half disc of radius 75 mm (Fig. 2.1)
    plate = with_semicircular_notch(rectangle(0, 0, 0.8, 0.6), (0.8, 0.3), 0.075)
    assert plate.area == pytest.approx(0.48 + math.pi * 0.075**2 / 2, rel=1e-4)
    cut = with_semicircular_notch(rectangle(0, 0, 0.8, 0.6), (0.4, 0.0), 0.075, outward=False)
    assert cut.area == pytest.approx(0.48 - math.pi * 0.075**2 / 2, rel=1e-4)
    assert contains(plate, 0.85, 0.3) and not contains(plate, 0.85, 0.1)
    assert not contains(cut, 0.4, 0.02) and contains(cut, 0.2, 0.02)


def test_polygon_orientation_and_refusals():
    cw = polygon([(0, 0), (0, 1), (1, 1), (1, 0)])
    assert cw.area == pytest.approx(1.0)  # made counter-clockwise
    with pytest.raises(InputError, match="at least 3"):
        polygon([(0, 0), (1, 1)])
    with pytest.raises(InputError, match="cross"):
        polygon([(0, 0), (1, 1), (1, 0), (0, 1)])  # bow tie
    with pytest.raises(InputError, match="width"):
        rectangle(0, 0, -1, 1)
    with pytest.raises(InputError, match="not on an edge"):
        with_semicircular_notch(rectangle(0, 0, 1, 1), (0.5, 0.5), 0.1)
    with pytest.raises(InputError, match="does not fit"):
        with_semicircular_notch(rectangle(0, 0, 1, 1), (0.05, 0.0), 0.1)


@settings(max_examples=25, deadline=None)
@given(cx=st.floats(0.03, 0.07), cy=st.floats(0.03, 0.07), r=st.floats(0.005, 0.03))
def test_cell_fractions_sum_to_the_covered_area(cx, cy, r):
    """Sub-sampled fractions integrate the disc area to ~perimeter·dx/sub² (here < 1 %)."""
    dx = 2e-3
    f = cell_fractions(disc(cx, cy, r), 0.0, 0.0, dx, 50, 50, sub=8)
    assert f.min() >= 0 and f.max() <= 1
    assert f.sum() * dx**2 == pytest.approx(math.pi * r**2, rel=0.01)


def test_polymesh_cells_are_closed_and_faces_ordered(tmp_path):
    outline = with_semicircular_notch(rectangle(0, 0, 0.08, 0.06), (0.08, 0.03), 0.02)
    mesh = plane_mesh(outline, 5e-3)
    faces, owner, nei, n_int, n_wall, n_fb = _faces(mesh)
    assert n_fb == 2 * mesh.n_cells
    assert np.all(owner[:n_int] < nei)
    order = np.lexsort((nei, owner[:n_int]))
    assert np.array_equal(order, np.arange(n_int))
    # face area vectors from the grid-vertex labels
    npx, npy = mesh.nx + 1, mesh.ny + 1
    k, rem = np.divmod(faces, npx * npy)
    j, i = np.divmod(rem, npx)
    P = np.stack([mesh.x0 + i * mesh.dx, mesh.y0 + j * mesh.dx, k * mesh.depth], axis=-1)
    S = 0.5 * np.cross(P[:, 2] - P[:, 0], P[:, 3] - P[:, 1])
    total = np.zeros((mesh.n_cells, 3))
    np.add.at(total, owner, S)
    np.add.at(total, nei, -S[:n_int])
    assert np.abs(total).max() < 1e-12 * mesh.dx**2
    # the staircase keeps cells whose centre is inside: the area error is below perimeter·dx/2
    assert abs(mesh.area - outline.area) < 0.5 * mesh.dx * 0.4
    d = write_polymesh(mesh, tmp_path)
    text = (d / "boundary").read_text()
    assert "walls" in text and "empty" in text and f"nFaces          {n_wall};" in text


def test_press_profiles():
    p = Press.constant_speed(6e-3, 3e-3, 1e-3)
    assert p.end_time == pytest.approx(3.0) and p.final_gap == 3e-3
    # linear ramp from 0 to 2 mm/s over 1 s, then 2 mm/s: stroke 1 mm + 2 mm/s * (t - 1)
    q = Press.time_profile(6e-3, 3e-3, [0.0, 1.0], [0.0 + 1e-9, 2e-3])
    assert q.gap(1.0) == pytest.approx(6e-3 - 1e-3, rel=1e-6)
    assert q.end_time == pytest.approx(1.0 + 2e-3 / 2e-3, rel=1e-6)
    assert q.final_gap == pytest.approx(3e-3)
    with pytest.raises(InputError, match="decrease"):
        Press.from_table(np.array([0.0, 1.0]), np.array([3e-3, 4e-3]))
    with pytest.raises(InputError, match="smaller than start_gap"):
        Press.constant_speed(3e-3, 4e-3, 1e-3)


def _scene(charges, final_gap=3e-3, start=None, **kw):
    thick = max(c.thickness for c in charges)
    return MouldScene(rectangle(0, 0, 0.2, 0.1, "box"), tuple(charges),
                      Press.constant_speed(start or thick, final_gap, 1e-3), cell_size=5e-3, **kw)


def test_scene_refusals_are_clear(tmp_path):
    inside = Charge(rectangle(0.0, 0.0, 0.05, 0.1, "strip"), plies=3)
    with pytest.raises(InputError, match="outside the mould"):
        write_case(_scene([Charge(rectangle(0.18, 0.0, 0.05, 0.05, "overhang"), plies=3)]), tmp_path / "a")
    with pytest.raises(InputError, match="outside the mould"):
        write_case(_scene([Charge(disc(0.5, 0.5, 0.02, "away"), plies=3)]), tmp_path / "b")
    with pytest.raises(InputError, match="never squeezes"):
        write_case(_scene([inside], final_gap=6e-3, start=8e-3), tmp_path / "c")
    with pytest.raises(InputError, match="overfill"):
        write_case(_scene([Charge(rectangle(0, 0, 0.15, 0.1, "big"), plies=3)], final_gap=3e-3), tmp_path / "d")
    with pytest.raises(InputError, match="start gap"):
        write_case(_scene([inside], start=5e-3), tmp_path / "e")
    with pytest.raises(InputError, match="plies"):
        Charge(rectangle(0, 0, 0.05, 0.1), plies=0)
    with pytest.raises(InputError, match="friction"):
        _scene([inside], friction="bingham")
    import dataclasses
    from smcflow.rheology import default_card
    with pytest.raises(InputError, match="viscosity"):
        write_case(_scene([inside], material=dataclasses.replace(default_card(), mu=0.0)), tmp_path / "f")


def test_written_case_holds_the_charge_volume(tmp_path):
    """A charge touching two walls and a stacked disc: Σ α h A equals the geometric volume."""
    c1 = Charge(rectangle(0.0, 0.0, 0.05, 0.1, "wall strip"), plies=2)
    c2 = Charge(disc(0.03, 0.05, 0.015, "stacked disc"), plies=1)
    sc = _scene([c1, c2], final_gap=2e-3, start=6e-3)
    mesh, v0 = write_case(sc, tmp_path)
    assert v0 == pytest.approx(c1.volume + c2.volume, rel=5e-3)
    alpha = np.array((tmp_path / "0" / "alpha.charge").read_text().split("(")[1].split(")")[0].split(), float)
    # where the disc lies on the strip the stack is 4 + 2 mm: it touches the platen at the start gap
    assert alpha.max() == pytest.approx(1.0, rel=1e-12)
    assert np.sort(alpha)[len(alpha) // 2] == 0.0  # most of the box is empty
    assert len(alpha) == mesh.n_cells


def test_plate_mould_scene_is_the_thesis_geometry():
    sc = plate_mould_scene(final_gap=4e-3)
    assert sc.charges[0].thickness == pytest.approx(6e-3)
    assert sc.charges[0].outline.area == pytest.approx(0.6 * 0.2)
    assert sc.mould.bounds == pytest.approx((0.0, 0.0, 0.875, 0.6))
    assert sc.press.final_gap == 4e-3


def _small_scene(final_gap=2.5e-3):
    return MouldScene(rectangle(0, 0, 0.1, 0.1), (Charge(rectangle(0, 0, 0.05, 0.1), plies=2),),
                      Press(final_gap, speed=1e-3), cell_size=0.01)


def test_write_case_clears_an_earlier_case_and_keeps_the_users_files(tmp_path):
    """A second run into the same folder must not inherit the first run's time folders (the last
    one was read as the final state); a folder holding a user's file is refused, nothing deleted."""
    case = tmp_path / "case"
    write_case(_small_scene(), case)
    for t in ("0.5", "2"):                       # time folders of an earlier, longer run
        (case / t).mkdir()
        (case / t / "alpha.charge").write_text("old")
    (case / "log.smcHeleShawFoam").write_text("old log")
    write_case(_small_scene(3e-3), case)
    assert sorted(p.name for p in case.iterdir()) == [".smcflow-hele-shaw-case", "0", "constant", "system"]
    assert "3 mm" in (case / "constant" / "pressProperties").read_text()

    (case / "2").mkdir()
    (case / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match=r"holds files smcflow did not write \(notes.txt\)"):
        write_case(_small_scene(), case)
    assert (case / "notes.txt").read_text() == "mine" and (case / "2").is_dir()
    assert "3 mm" in (case / "constant" / "pressProperties").read_text()


def test_write_case_never_clears_a_users_own_openfoam_case(tmp_path):
    """A folder holding an OpenFOAM case that smcflow did not write (no mark: system, constant, time
    folders of the user's own) is refused, nothing deleted; a case smcflow wrote carries the mark."""
    case = tmp_path / "mine"
    for sub in ("system", "constant", "0", "0.5"):
        (case / sub).mkdir(parents=True)
        (case / sub / "data").write_text("the user's")
    with pytest.raises(InputError, match=r"holds an OpenFOAM case or files that smcflow did not write \(no "
                                         r"\.smcflow-hele-shaw-case mark\)"):
        write_case(_small_scene(), case)
    assert sorted(p.name for p in case.iterdir()) == ["0", "0.5", "constant", "system"]
    assert all((case / sub / "data").read_text() == "the user's" for sub in ("system", "constant", "0", "0.5"))
