"""Ensembles and sweeps through one executor interface (issue 8 §6): local processes and Dask."""
from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest

from smcflow.errors import InputError
from smcflow.rheology import default_card
from smcflow.scenes import load_scene, perturbed_card
from smcflow.scenes.ensemble import (DaskExecutor, LocalExecutor, ensemble_members, force_bands,
                                     make_executor, run_ensemble)

from conftest import disc_scene

SCENE = disc_scene(press="speed = 0.5e-3", material="segregation = false\nevolution = false",
                   tail="\n[ensemble]\n")


def scene_file(tmp_path, ensemble: str, extra: str = ""):
    p = tmp_path / "ens.toml"
    p.write_text(SCENE + textwrap.dedent(ensemble) + textwrap.dedent(extra))
    return p


def test_force_bands_closed_form():
    """Mean and sample std of F_k(h) = k·h⁻¹ (k = 1, 2, 3) on the common range, exactly."""
    curves = [(np.linspace(6e-3, 2e-3 + 1e-4 * k, 50), None) for k in range(3)]
    curves = [(g, (k + 1) / g) for k, (g, _) in enumerate(curves)]
    b = force_bands(curves, n_grid=30)
    assert b.n == 3 and b.gap[0] == pytest.approx(6e-3) and b.gap[-1] == pytest.approx(2.2e-3)
    # linear interpolation of 1/h between nodes spaced < 0.1 mm: relative error < 1e-3
    np.testing.assert_allclose(b.mean, 2 / b.gap, rtol=1e-3)
    np.testing.assert_allclose(b.std, 1 / b.gap, rtol=1e-3)
    np.testing.assert_allclose(b.lo, 1 / b.gap, rtol=1e-3)
    with pytest.raises(InputError):
        force_bands([(np.array([3.0, 2.0]), np.ones(2)), (np.array([1.5, 1.0]), np.ones(2))])


def test_speed_sweep_on_local_processes_scales_with_speed(tmp_path):
    """Every term of (4.12) is ∝ ε̇ at a given gap: the force at 2v is twice the force at v (1e-9)."""
    p = scene_file(tmp_path, "realizations = 2\nvary = ['speed']\nspeeds = [0.5e-3, 1e-3]\nworkers = 2\n")
    ex = LocalExecutor(2)
    s = run_ensemble(p, tmp_path / "out", executor=ex, progress=False)
    assert s["members"] == 2 and s["executor"] == "local processes (2)"
    f = {r["speed"]: r["max_force_N"] for r in s["runs"]}
    assert f[1e-3] / f[0.5e-3] == pytest.approx(2.0, rel=1e-9)
    assert (tmp_path / "out" / "plots" / "ensemble_force_gap.png").is_file()
    assert (tmp_path / "out" / "ensemble_bands.csv").is_file()
    assert json.loads((tmp_path / "out" / "ensemble.json").read_text())["members"] == 2
    assert all((tmp_path / "out" / f"member_{k:03d}" / "summary.json").is_file() for k in range(2))


def test_material_scatter_from_standard_errors(tmp_path):
    """μ, H·K, C drawn with the calibration's standard errors: the sample std of 400 draws is within
    15 % of the given one; a 6-member ensemble shows a force spread; the same seed repeats it."""
    card = default_card()
    se = {"mu": 0.1 * card.mu, "HK": 0.1 * card.HK}
    rng = np.random.default_rng(0)
    draws = np.array([[c.mu, c.HK] for c in (perturbed_card(card, se, rng) for _ in range(400))])
    np.testing.assert_allclose(draws.std(axis=0), [se["mu"], se["HK"]], rtol=0.15)
    p = scene_file(tmp_path, "realizations = 6\nvary = ['material']\nseed = 7\n")
    s1 = run_ensemble(p, tmp_path / "a", executor=LocalExecutor(1), standard_errors=se, progress=False)
    s2 = run_ensemble(p, tmp_path / "b", executor=LocalExecutor(1), standard_errors=se, progress=False)
    band = s1["bands"]["0.0005"]
    assert band["n"] == 6 and 0.01 < band["force_rel_spread_max"] < 0.5
    assert [r["max_force_N"] for r in s1["runs"]] == [r["max_force_N"] for r in s2["runs"]]


def test_material_variation_without_standard_errors_is_refused(tmp_path):
    p = scene_file(tmp_path, "realizations = 3\nvary = ['material']\n")
    with pytest.raises(InputError, match="standard errors"):
        ensemble_members(load_scene(p), tmp_path / "o")


def test_mesostructure_variation_uses_each_members_stack(tmp_path):
    """Each member measures α on its own stack (seed = ensemble seed + k) and runs with it."""
    p = scene_file(tmp_path, "realizations = 3\nvary = ['mesostructure']\n",
                   "\n[mesostructure]\nbundles = 600\nsize = 0.12\n")
    s = run_ensemble(p, tmp_path / "out", executor=LocalExecutor(1), progress=False)
    alphas = [r["varied"]["alpha"] for r in s["runs"]]
    assert len(set(alphas)) == 3 and all(0.95 < a <= 1.0 for a in alphas)
    assert [r["varied"]["mesostructure_seed"] for r in s["runs"]] == [0, 1, 2]
    assert s["bands"]["0.0005"]["force_rel_spread_max"] > 0


def test_dask_local_cluster_gives_the_local_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    p = scene_file(tmp_path, "realizations = 3\nvary = ['speed']\nspeeds = [0.25e-3, 0.5e-3, 1e-3]\n")
    local = run_ensemble(p, tmp_path / "local", executor=LocalExecutor(1), progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        ex = make_executor(cluster.scheduler_address)
        assert isinstance(ex, DaskExecutor)
        try:
            dask = run_ensemble(p, tmp_path / "dask", executor=ex, progress=False)
        finally:
            ex.close()
    assert dask["executor"].startswith("dask tcp://")
    assert [r["max_force_N"] for r in dask["runs"]] == [r["max_force_N"] for r in local["runs"]]
    assert (tmp_path / "dask" / "member_002" / "force.csv").is_file()


def test_unreachable_scheduler_is_an_input_error():
    pytest.importorskip("distributed")
    with pytest.raises(InputError, match="scheduler"):
        make_executor("tcp://127.0.0.1:9", timeout=1.0)


def test_bad_ensemble_tables(tmp_path):
    with pytest.raises(InputError, match=r"vary.*(did you mean 'speed')"):
        load_scene(scene_file(tmp_path, "vary = ['speeds']\n"))
    with pytest.raises(InputError, match="speeds"):
        load_scene(scene_file(tmp_path, "vary = ['speed']\n"))
    with pytest.raises(InputError, match="millimetres"):
        load_scene(scene_file(tmp_path, "vary = ['speed']\nspeeds = [0.5, 1.0e-3]\n".replace("0.5", "5")))
    with pytest.raises(InputError, match=r"\[mesostructure\]"):
        load_scene(scene_file(tmp_path, "vary = ['mesostructure']\n"))
