"""The sampled-φ mode (:func:`smcflow.compaction.compact_sampled`): at the sampled platen positions
its states equal the exact event path's in what the QP determines (every row's force, the
deflections of the loaded bundles, the platen force) to 1e-10; it is a KKT point of the QP; it
refuses what it cannot do (other models, the listing's path-dependent rule)."""
import numpy as np
import pytest

from smcflow.compaction import BeamModel, build_mesh, compact, compact_sampled
from smcflow.compaction.sampled import state_difference, unique_part
from smcflow.errors import InputError
from smcflow.mesostructure import generate_stack

SHEAR = BeamModel("shear", 1e9)
RECORD = (0.1, 0.18, 0.25)
#: (bundles, length, domain, seed): several sizes and seeds, densities near the thesis' 600 on 50 mm
CASES = [(60, 25e-3, 30e-3, 3), (120, 25e-3, 40e-3, 0), (200, 25e-3, 50e-3, 1), (150, 15e-3, 30e-3, 7)]
TOL = 1e-10


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"n{c[0]}-seed{c[3]}")
def both(request):
    n, length, size, seed = request.param
    stack = generate_stack(n, length, 1e-3, 0.1e-3, size, seed=seed)
    events = compact(stack, SHEAR, 0.3, record_phi=RECORD)
    sampled = compact_sampled(stack, SHEAR, 0.3, record_phi=RECORD, samples=40)
    return stack, events, sampled


def test_states_equal_the_event_path(both):
    _, events, sampled = both
    assert len(events.states) == len(sampled.states) == len(RECORD) + 1
    for a, b in zip(events.states, sampled.states):
        assert a.phi == pytest.approx(b.phi, rel=1e-14)
        d = state_difference(a, b)
        assert d["same_loaded"] and unique_part(a.mesh, a.force, a.deflection)[2].any()
        for key in ("force_l2", "force_max", "deflection", "platen_force"):
            assert d[key] <= TOL, (key, d)
        # per row against the largest force: at the round-off of the forces of very short elements
        assert d["force_max_of_max"] <= 10 * TOL, d


def test_sampled_state_is_a_kkt_point(both):
    stack, _, sampled = both
    gs, _ = SHEAR.rigidities(stack.width, stack.thickness)
    for st in sampled.states:
        m = st.mesh
        scale = st.force.max()
        assert st.gap.min() >= -1e-12 * m.height                        # feasible
        assert st.force.min() >= -1e-9 * scale                          # compressive
        assert np.abs(st.force * st.gap).max() <= 1e-12 * scale * m.height   # complementary
        # nodal equilibrium K V = Cᵀ λ (shear chains)
        kv = np.zeros(m.n_nodes)
        for b in range(m.n_bundles):
            lo, hi = m.bundle_start[b], m.bundle_start[b + 1]
            f = gs[b] / np.diff(m.node_s[lo:hi]) * np.diff(st.deflection[lo:hi])
            kv[lo + 1:hi] += f
            kv[lo:hi - 1] -= f
        assert np.abs(kv - m.constraint_matrix().T @ st.force).max() <= 1e-9 * scale


def test_path_table_is_per_sample(both):
    _, events, sampled = both
    assert sampled.events >= 40 and np.all(np.diff(sampled.tau) > 0)
    assert np.all(sampled.kind == 0) and sampled.releases == 0
    assert sampled.refactorizations >= sampled.events     # one factorisation per active-set iteration
    assert sampled.phi[-1] == pytest.approx(0.3, rel=1e-14)
    assert sampled.platen_force[-1] == pytest.approx(events.final.platen_force, rel=TOL)


def test_the_number_of_samples_does_not_change_the_states():
    stack = generate_stack(60, 25e-3, 1e-3, 0.1e-3, 30e-3, seed=3)
    few = compact_sampled(stack, SHEAR, 0.3, samples=5).final
    many = compact_sampled(stack, SHEAR, 0.3, samples=80).final
    d = state_difference(few, many)
    assert d["same_loaded"] and max(d[k] for k in ("force_l2", "force_max", "deflection")) <= TOL, d


def test_refuses_what_it_cannot_do():
    stack = generate_stack(40, 10e-3, 1e-3, 0.1e-3, 15e-3, seed=0)
    with pytest.raises(InputError, match="rule"):
        compact_sampled(stack, SHEAR, 0.2, mesh=build_mesh(stack, 2e-4), rule="listing")
    for model in (BeamModel("timoshenko", 1e9, 5.625e12), BeamModel("bending", 1e9, 5.625e12)):
        with pytest.raises(InputError, match="model"):
            compact_sampled(stack, model, 0.2)
    for samples in (0, 2.7, "a"):        # a whole number of positions, not truncated
        with pytest.raises(InputError, match="samples: expected an integer"):
            compact_sampled(stack, SHEAR, 0.2, samples=samples)
    with pytest.raises(InputError, match="mesh: built from another stack"):
        compact_sampled(stack, SHEAR, 0.2, mesh=build_mesh(generate_stack(30, 10e-3, 1e-3, 0.1e-3, 15e-3, seed=5)))
    with pytest.raises(InputError, match="phi_target"):
        compact_sampled(stack, SHEAR, 0.01)


def test_cli_mode_sampled(tmp_path):
    import json

    from click.testing import CliRunner

    from smcflow.cli.compact import command
    args = ["--n", "60", "--size", "30e-3", "--phi-target", "0.25", "--seed", "3", "--quiet"]
    out = {}
    for mode in ("events", "sampled"):
        f = tmp_path / f"{mode}.json"
        r = CliRunner().invoke(command, args + ["--mode", mode, "--json", str(f)]
                               + (["--samples", "20"] if mode == "sampled" else []))
        assert r.exit_code == 0, r.output
        out[mode] = json.loads(f.read_text())
    assert out["sampled"]["mode"] == "sampled" and out["sampled"]["events"] is None
    assert out["sampled"]["inputs"]["samples"] == out["sampled"]["positions_solved"] == 20
    assert "samples" not in out["sampled"] and "positions_solved" not in out["events"]
    assert out["sampled"]["platen_force_N"] == pytest.approx(out["events"]["platen_force_N"], rel=TOL)
    r = CliRunner().invoke(command, ["--model", "timoshenko", "--young", "5e12", "--mode", "sampled", "--quiet"])
    assert isinstance(r.exception, InputError) and "--mode" in str(r.exception)
