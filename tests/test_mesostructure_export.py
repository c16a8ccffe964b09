"""3D reconstruction (VTK through pyvista), the N(z) plot, and the ``smcflow stack`` CLI."""
import json
import subprocess
import sys

import meshio
import numpy as np
import pytest
from click.testing import CliRunner

from smcflow.errors import InputError
from smcflow.mesostructure import (generate_disk_stack, generate_polyline_stack, generate_stack, generate_tape_stack,
                                   plot_layer_profile, reconstruct, stack_bundles, write_vtk)


def test_elliptical_bundle_volume_and_height():
    # one bundle 25 x 1 x 0.5 mm (Fig. 2.16) on layer 3: closed tube of polygonal-ellipse section
    e = 0.5e-3
    s = stack_bundles([20e-3, 20e-3, 20e-3, 20e-3], [20e-3, 20.2e-3, 20.4e-3, 20.6e-3], [0.3, 1.3, 2.3, 0.8],
                      np.full(4, 25e-3), 1e-3, e, 50e-3)
    assert s.layer.tolist() == [0, 1, 2, 3]
    m = reconstruct(s, sides=64)
    poly = 64 / (2 * np.pi) * np.sin(2 * np.pi / 64)  # polygon / ellipse area
    assert m.n_open_edges == 0  # closed, watertight surfaces
    assert m.triangulate().volume == pytest.approx(4 * np.pi / 4 * 25e-3 * 1e-3 * e * poly, rel=1e-9)
    top = m.extract_cells(np.where(m.cell_data["bundle"] == 3)[0])
    assert top.bounds[4] == pytest.approx(3 * e, abs=1e-15) and top.bounds[5] == pytest.approx(4 * e, abs=1e-15)


@pytest.mark.parametrize("make, volume", [
    (lambda: generate_tape_stack(30, 25e-3, 6e-3, 0.1e-3, 100e-3, seed=0), 30 * 25e-3 * 6e-3 * 0.1e-3),
    (lambda: generate_disk_stack(30, 10e-3, 0.1e-3, 100e-3, seed=0), 30 * 3 * (5e-3) ** 2 * 0.1e-3),  # 12-gon: 3 R²
])
def test_tapes_and_disks_reconstruct_to_their_volume(make, volume):
    m = reconstruct(make(), sides=12)
    assert m.n_open_edges == 0
    assert m.triangulate().volume == pytest.approx(volume, rel=1e-9)


def test_write_vtu_and_vtp_with_layer_and_bundle_colours(tmp_path):
    s = generate_stack(200, seed=1)
    import pyvista as pv
    for suffix in (".vtu", ".vtp"):
        p = write_vtk(s, tmp_path / f"stack{suffix}")
        back = pv.read(p)  # what ParaView reads (VTK XML)
        bundle, layer = back.cell_data["bundle"], back.cell_data["layer"]
        assert set(bundle) == set(range(200))
        assert np.array_equal(layer, s.layer[bundle])
        if suffix == ".vtu":  # and an independent reader agrees
            mesh = meshio.read(p)
            assert np.array_equal(np.concatenate(mesh.cell_data["layer"]), layer)
    c = generate_polyline_stack(20, angle=1.0, seed=0)
    assert write_vtk(c, tmp_path / "curved.vtp").exists()
    with pytest.raises(InputError, match="vtp or .vtu"):
        write_vtk(s, tmp_path / "stack.stl")


def test_layer_profile_plot(tmp_path):
    stacks = [generate_stack(500, size=100e-3, seed=k) for k in range(3)]
    ax = plot_layer_profile(stacks, tmp_path / "nz.png")
    assert (tmp_path / "nz.png").stat().st_size > 5000
    # grey lines + mean + prediction rectangle at N(z) = L²/l² = 16 bundles per layer
    ys = [line.get_ydata() for line in ax.get_lines()]
    assert any(np.allclose(y[:2], 16.0) for y in ys)


def test_cli_stack_json_fields():
    from smcflow.cli.stack import command
    r = CliRunner().invoke(command, ["--n", "600", "--length", "25e-3", "--width", "1e-3", "--thickness", "0.1e-3",
                                     "--size", "50e-3", "--seed", "0", "--json", "-"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    for k in ("n", "crossings", "layers", "phi_bulky", "phi_bulky_theory", "alpha", "alpha_theory", "seconds"):
        assert k in d
    s = generate_stack(600, 25e-3, 1e-3, 0.1e-3, 50e-3, seed=0)
    assert d["crossings"] == s.descriptors["crossings"] and d["layers"] == s.descriptors["layers"]
    assert d["phi_bulky_theory"] == pytest.approx(0.04, rel=1e-12)


@pytest.mark.parametrize("shape", ["curved:0.8", "folded:1.5", "tape:6e-3", "disk:10e-3"])
def test_cli_shapes_and_vtk(shape, tmp_path):
    from smcflow.cli.stack import command
    out = tmp_path / "s.vtu"
    r = CliRunner().invoke(command, ["--n", "200", "--size", "100e-3", "--shape", shape, "--vtk", str(out), "--json", "-"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["n"] == 200 and d["shape"] == shape.split(":")[0] and out.exists()


def test_cli_bad_input_is_a_clear_error_exit_2():
    r = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "stack", "--gamma", "3", "--json", "-"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "gamma" in r.stderr and "[0, 1.5708] rad" in r.stderr
    r = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "stack", "--shape", "blob"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "--shape" in r.stderr
