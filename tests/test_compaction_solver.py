"""Event-driven compaction: KKT invariants at stored states, agreement with a general QP solver
(OSQP) at 5 platen positions, the listing's path as a special case, bad input, VTK and CLI."""
import json

import numpy as np
import pytest
import scipy.sparse as sp

from smcflow.compaction import BeamModel, build_mesh, bundle_stiffness, compact
from smcflow.errors import InputError
from smcflow.mesostructure import generate_stack
from smcflow.mesostructure.stack import Stack

RATIOS = (2.2, 2.8, 3.4, 4.0, 4.3)  # φ/φ* of the 5 sampled states
MODELS = {"shear": BeamModel("shear", 1e9), "timoshenko": BeamModel("timoshenko", 1e9, 5.625e12)}


@pytest.fixture(scope="module")
def small_stack():
    # 60 bundles of 25 mm on a 30 mm torus (~the density of the thesis' 600 bundles on 50 mm × 0.6)
    return generate_stack(60, 25e-3, 1e-3, 0.1e-3, 30e-3, seed=3)


@pytest.fixture(scope="module")
def tiny_stack():
    # small enough for OSQP at 1e-13 tolerances in a few seconds
    return generate_stack(30, 20e-3, 1e-3, 0.1e-3, 24e-3, seed=5)


def phis(stack):
    phi0 = build_mesh(stack).phi(0.0)
    return [r * phi0 for r in RATIOS]


@pytest.fixture(scope="module", params=list(MODELS))
def run(request, small_stack):
    model = MODELS[request.param]
    return small_stack, model, compact(small_stack, model, 0.25, record_phi=phis(small_stack))


@pytest.fixture(scope="module", params=list(MODELS))
def tiny_run(request, tiny_stack):
    model = MODELS[request.param]
    return tiny_stack, model, compact(tiny_stack, model, 4.4 * build_mesh(tiny_stack).phi(0.0),
                                      record_phi=phis(tiny_stack))


def assembled(mesh, model, stack):
    gs, ei = model.rigidities(stack.width, stack.thickness)
    blocks = [sp.csr_matrix(bundle_stiffness(model, mesh.node_s[mesh.bundle_start[b]:mesh.bundle_start[b + 1]],
                                             gs[b], ei[b])) for b in range(mesh.n_bundles)]
    return sp.block_diag(blocks, format="csc"), mesh.constraint_matrix(model.dofs_per_node)


def full_u(state, model):
    d = model.dofs_per_node
    u = np.zeros(d * state.deflection.size)
    u[::d] = state.deflection
    if d == 2:
        u[1::2] = state.rotation
    return u


def test_kkt_at_every_stored_state(run):
    """K u = Cᵀ f, g ≥ 0, f ≥ 0, g·f = 0, each to 1e-9 relative (K assembled from the elements)."""
    stack, model, res = run
    K, C = assembled(res.mesh, model, stack)
    e = float(stack.thickness.max())
    assert np.allclose([s.phi for s in res.states], phis(stack) + [0.25], rtol=1e-12)
    for st in res.states:
        f = st.force
        fmax = f.max()
        assert fmax > 0
        ctf = C.T @ f
        u = full_u(st, model)
        # backward error of the equilibrium: relative to |K||u| (short elements make K stiff)
        scale = np.abs(K) @ np.abs(u) + np.abs(ctf)
        assert np.abs(K @ u - ctf).max() <= 1e-9 * scale.max()
        assert st.gap.min() >= -1e-9 * e
        assert f.min() >= -1e-9 * fmax
        assert np.abs(st.gap * f).max() <= 1e-9 * e * fmax
        # the resultant on the top platen equals the one on the bottom platen
        kinds = res.mesh.con_kind
        assert f[kinds == 2].sum() == pytest.approx(f[kinds == 0].sum(), rel=1e-9)


def test_path_agrees_with_osqp(tiny_run):
    """At the 5 sampled platen positions, OSQP on min ½uᵀKu s.t. g(u, τ) ≥ 0 gives the same energy
    (1e-7 relative) and forces (1e-5 of the largest)."""
    osqp = pytest.importorskip("osqp")
    stack, model, res = tiny_run
    K, C = assembled(res.mesh, model, stack)
    mesh = res.mesh
    for st in res.states[:5]:
        lb = -(mesh.con_g0 + mesh.con_rate * st.tau)
        prob = osqp.OSQP()
        prob.setup(P=sp.triu(K, format="csc"), q=np.zeros(K.shape[0]), A=C.tocsc(), l=lb, u=np.full(lb.size, np.inf),
                   eps_abs=1e-13, eps_rel=1e-13, max_iter=100000, polishing=True, verbose=False)
        sol = prob.solve()
        e_qp = 0.5 * sol.x @ (K @ sol.x)
        u = full_u(st, model)
        e_ev = 0.5 * u @ (K @ u)
        assert e_ev == pytest.approx(e_qp, rel=1e-7)
        assert np.abs(-sol.y - st.force).max() <= 1e-5 * st.force.max()


def test_release_matters_and_listing_path_costs_energy(small_stack):
    """The listing's rule (touching rows bonded, never released) is a special case of the solver:
    no release, tensile forces appear, and its state stores more energy than the exact minimiser."""
    model = MODELS["shear"]
    exact = compact(small_stack, model, 0.15)
    listing = compact(small_stack, model, 0.15, rule="listing")
    assert exact.releases > 0 and listing.releases == 0
    assert listing.final.force.min() < 0 <= exact.final.force.min() + 1e-9 * exact.final.force.max()
    K, _ = assembled(exact.mesh, model, small_stack)
    e_exact = 0.5 * exact.final.deflection @ (K @ exact.final.deflection)
    e_list = 0.5 * listing.final.deflection @ (K @ listing.final.deflection)
    assert e_exact < e_list
    # force balance of the platens holds on both paths
    assert exact.final.platen_force > 0 and listing.final.platen_force > 0


def test_event_records(run):
    stack, model, res = run
    assert res.events == res.tau.size == res.phi.size == res.platen_force.size == res.active.size
    assert np.all(np.diff(res.tau) >= 0)
    assert np.allclose(res.phi, res.mesh.phi(res.tau))
    assert res.final.phi == pytest.approx(0.25, rel=1e-12)
    assert res.contacts.min() >= 0 and res.active[-1] > 0


def test_bad_input(small_stack):
    model = MODELS["shear"]
    phi0 = build_mesh(small_stack).phi(0.0)
    with pytest.raises(InputError, match="phi_target.*bulky"):
        compact(small_stack, model, 0.5 * phi0)
    with pytest.raises(InputError, match="phi_target"):
        compact(small_stack, model, 1.2)
    lonely = Stack(x=np.array([0.01, 0.02]), y=np.array([0.01, 0.03]), theta=np.zeros(2), length=np.full(2, 5e-3),
                   width=np.full(2, 1e-3), thickness=np.full(2, 1e-4), size=0.05, pairs=np.zeros((0, 2), int),
                   points=np.zeros((0, 2)), abscissae=np.zeros((0, 2)), layer=np.zeros(2, int))
    with pytest.raises(InputError, match="no crossings"):
        compact(lonely, model, 0.3)
    with pytest.raises(InputError, match="model"):
        compact(small_stack, "shear", 0.3)


def test_bad_options_and_arguments_are_refused_by_name(small_stack):
    # each was a hang (refactor_every 0), a silent drop (record points outside the path) or a raw
    # Python error (a stack or mesh of another type) before
    from smcflow.mesostructure import generate_disk_stack
    model = MODELS["shear"]
    phi0 = build_mesh(small_stack).phi(0.0)
    bad = [(dict(refactor_every=0), "refactor_every: expected an integer ≥ 1"),
           (dict(refactor_every=-5), "refactor_every"), (dict(max_events=0), "max_events: expected an integer ≥ 1"),
           (dict(record_phi=[0.5 * phi0, 0.2]), r"record_phi: expected volume fractions from the bulky one"),
           (dict(record_phi=[0.2, 0.4]), "record_phi.*got 0.4"), (dict(record_phi=[float("nan")]), "record_phi.*nan"),
           (dict(record_phi=[None]), "record_phi: expected a sequence of volume fractions"),
           (dict(mesh="x"), "mesh: expected a ContactMesh")]
    for kw, message in bad:
        with pytest.raises(InputError, match=message):
            compact(small_stack, model, 0.3, **kw)
    for stack, message in ((None, "stack: expected a smcflow.mesostructure.Stack"),
                           ([1, 2], "got list"), (generate_disk_stack(100, seed=0), "stack of disks")):
        with pytest.raises(InputError, match=message):
            compact(stack, model, 0.3)
    with pytest.raises(InputError, match="top_clearance"):
        build_mesh(small_stack, top_clearance="1mm")
    with pytest.raises(InputError, match="max_layer_gap: expected an integer"):
        build_mesh(small_stack, max_layer_gap=2.5)
    # record points in any order, repeated or at the target: one state each, in increasing φ, then the final one
    phis_ = [s.phi for s in compact(small_stack, model, 0.25, record_phi=(0.2, 0.15, 0.15, 0.25)).states]
    assert phis_ == pytest.approx([0.15, 0.2, 0.25], rel=1e-12)


def test_a_stack_no_higher_than_a_crossing_has_no_reachable_target():
    # 40 bundles on a 2 m domain: few crossings, the bulky stack is two bundles high, so no target
    # can be reached; one message says so whatever the target (not "above phi_initial" for one
    # target and "below" the same number for the next)
    s = generate_stack(40, 25e-3, 1e-3, 1e-4, 0.5, seed=3)
    mesh = build_mesh(s)
    assert mesh.phi_solid <= mesh.phi(0.0)
    for target in (0.5 * mesh.phi(0.0), 2 * mesh.phi(0.0), 0.3):
        with pytest.raises(InputError, match="phi_target: no volume fraction can be reached with this stack"):
            compact(s, MODELS["shear"], target, mesh=mesh)


def test_target_beyond_crushed_crossings_is_refused():
    # 50 bundles 25 x 1 x 0.1 mm on 50 mm: phi = 0.30 would put the platens 0.167 mm apart, closer
    # than two crossing bundles are thick (0.2 mm); the rows of a crossing then sum to a negative
    # gap whatever the deflections (the active set would become singular)
    s = generate_stack(50, 25e-3, 1e-3, 1e-4, 50e-3, seed=1)
    mesh = build_mesh(s)
    assert mesh.height_solid == pytest.approx(2e-4) and mesh.phi_solid == pytest.approx(0.25)
    with pytest.raises(InputError, match=r"phi_target.*cannot be reached.*below 0.25"):
        compact(s, MODELS["shear"], 0.30)
    for other in (generate_stack(51, 25e-3, 1e-3, 1e-4, 50e-3, seed=1), generate_stack(50, 25e-3, 1e-3, 1e-4, 50e-3,
                                                                                     seed=2)):
        with pytest.raises(InputError, match="mesh: built from another stack"):     # another count, another seed
            compact(s, MODELS["shear"], 0.2, mesh=build_mesh(other))
    res = compact(s, MODELS["shear"], 0.24)   # just below the limit: the forces grow, no failure
    f = res.final.force
    assert f.min() >= -1e-9 * f.max() and res.final.gap.min() >= -1e-9 * 1e-4


def test_vtk_export(tmp_path, small_stack):
    meshio = pytest.importorskip("meshio")
    from smcflow.compaction.vtk import write_vtk
    res = compact(small_stack, MODELS["shear"], 0.12)
    path = write_vtk(tmp_path / "stack.vtu", small_stack, res.final)
    m = meshio.read(path)
    forces = np.concatenate([np.asarray(b) for b in m.cell_data["contact_force"]])
    assert forces.max() == pytest.approx(res.final.contact_forces.max(), rel=1e-12)
    assert np.sum(forces > 0) == res.final.contact_forces.size
    with pytest.raises(InputError, match="vtu"):
        write_vtk(tmp_path / "stack.txt", small_stack, res.final)


def test_cli_json(tmp_path):
    from click.testing import CliRunner
    from smcflow.cli.compact import command
    out = CliRunner().invoke(command, ["--n", "60", "--size", "0.03", "--phi-target", "0.15", "--seed", "3", "--json", "-",
                                       "--vtk", str(tmp_path / "c.vtu")])
    assert out.exit_code == 0, out.output
    d = json.loads(out.output)
    for key in ("events", "phi_initial", "phi_final", "active_contacts", "mean_contact_force_N",
                "mean_contact_force_theory_N", "ks_exponential", "dofs", "seconds"):
        assert key in d
    assert d["phi_final"] == pytest.approx(0.15)
    assert (tmp_path / "c.vtu").exists()
    bad = CliRunner().invoke(command, ["--model", "timoshenko", "--n", "60", "--size", "0.03", "--json", "-"])
    assert bad.exit_code != 0 and "young" in str(bad.exception)


def test_shear_network_and_contact_space_give_the_same_path(small_stack):
    # two formulations of the same rate problem (smcflow/compaction/_network.py: spring network with
    # an updated sparse Cholesky factorisation; _contact_space.py: C G Cᵀ with an updated LU)
    model = MODELS["shear"]
    a = compact(small_stack, model, 0.25, record_phi=phis(small_stack), network=False)
    b = compact(small_stack, model, 0.25, record_phi=phis(small_stack), network=True)
    h = a.mesh.height
    # the same breakpoints of the piecewise-linear path (zero steps at degenerate points may be
    # taken in another order, and a contact with a vanishing force rate, within the tolerance,
    # may open and close again in one formulation only: measured 2 of 193 breakpoints)
    ta, tb = (np.unique(np.round(r.tau / h, 10)) for r in (a, b))
    assert np.intersect1d(ta, tb).size >= 0.97 * max(ta.size, tb.size)
    for sa, sb in zip(a.states, b.states):
        assert np.abs(sa.force - sb.force).max() <= 1e-9 * sa.force.max()
        assert np.abs(sa.deflection - sb.deflection).max() <= 1e-9 * 1e-4
        assert sb.platen_force == pytest.approx(sa.platen_force, rel=1e-10)
    with pytest.raises(InputError, match="network"):
        compact(small_stack, MODELS["timoshenko"], 0.25, network=True)


def test_max_layer_gap_reduction_and_its_check(small_stack):
    from smcflow.compaction import dropped_gaps
    full = build_mesh(small_stack)
    nl = int(small_stack.layer.max() + 1)
    assert build_mesh(small_stack, max_layer_gap=nl).n_constraints == full.n_constraints
    red = build_mesh(small_stack, max_layer_gap=3)
    d = red.dropped.size
    assert d > 0 and red.n_constraints == full.n_constraints - 3 * d
    # bulky state: a dropped crossing is >= 3 layers apart, so its gap is >= 2 thicknesses
    assert dropped_gaps(red, small_stack, np.zeros(red.n_nodes)).min() >= 2e-4 * (1 - 1e-9)
    res = compact(small_stack, MODELS["shear"], 0.25, mesh=red)
    g = dropped_gaps(red, small_stack, res.final.deflection)
    assert g.size == d and np.sum(g < 0) > 0   # too aggressive: bundles left out pass through each other
    with pytest.raises(InputError, match="max_layer_gap"):
        build_mesh(small_stack, max_layer_gap=0)


def test_beams_refactorise_where_the_refinement_finds_the_updated_factor_inaccurate():
    # 150 Timoshenko bundles (seed 3, elliptic sections): with the border of 32 events alone and one
    # step of refinement, loaded contacts had drifted 4.5 nm into each other by phi = 0.15
    s = generate_stack(150, seed=3)
    res = compact(s, BeamModel("timoshenko", 1e9, 1e10, section="ellipse"), 0.3, record_phi=[0.15])
    for state in res.states:
        assert state.gap.min() >= -1e-12, state.phi
        assert state.force.min() >= -1e-12 * state.force.max(), state.phi
