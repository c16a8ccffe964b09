"""The LDLᵀ factorisation of the shear network's larger bases under METIS's nested-dissection
ordering (compaction._ldl): the factor reproduces the permuted matrix, solves as a direct solver
does, refuses a zero pivot, and the paths it gives (the event path's bases, the sampled mode's
equality problems) are the paths QDLDL's factor gives."""
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from smcflow.compaction import BeamModel, _ldl, compact, compact_sampled
from smcflow.compaction._ldl import factor_nested
from smcflow.compaction.sampled import state_difference
from smcflow.errors import ConvergenceError
from smcflow.mesostructure import generate_stack


def network_laplacian(rng, n_chains, length):
    """A graph Laplacian like the shear network's base: chains of springs (bundles) of random
    stiffness over many decades, random ties between chains, some nodes held (a platen row)."""
    n = n_chains * length
    rows, cols, vals = [], [], []
    for c in range(n_chains):
        for i in range(length - 1):
            rows.append(c * length + i)
            cols.append(c * length + i + 1)
            vals.append(10.0 ** rng.uniform(-2, 8))
    ties = [(rng.integers(c * length, (c + 1) * length), rng.integers((c + 1) * length, (c + 2) * length))
            for c in range(n_chains - 1)]                     # a connected network
    ties += [tuple(rng.choice(n, 2, replace=False)) for _ in range(2 * n_chains)]
    for a, b in ties:
        rows.append(a)
        cols.append(b)
        vals.append(10.0 ** rng.uniform(0, 4))
    W = sp.coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()
    W = W + W.T
    d = np.asarray(W.sum(1)).ravel()
    held = rng.choice(n, max(1, n // 50), replace=False)
    d[held] += 10.0 ** rng.uniform(0, 6, held.size)
    K = sp.diags(d) - W
    return sp.triu(K, format="csc")


@pytest.mark.parametrize("seed", range(4))
def test_the_factor_reproduces_the_permuted_matrix_and_solves(seed):
    rng = np.random.default_rng(seed)
    U = network_laplacian(rng, int(rng.integers(20, 80)), int(rng.integers(5, 40)))
    n = U.shape[0]
    K = (U + sp.triu(U, 1).T).tocsc()
    L, D, perm = factor_nested(U)
    assert sorted(perm) == list(range(n))
    assert np.all(np.diff(L.indptr) >= 0) and np.all(L.indices >= np.repeat(np.arange(n), np.diff(L.indptr)) + 1)
    In = sp.eye(n, format="csc")
    R = ((In + L) @ sp.diags(D) @ (In + L).T - K[perm][:, perm]).tocsc()
    assert abs(R).max() <= 1e-13 * abs(K).max()
    b = rng.standard_normal(n)
    y = spsolve((In + L).tocsc(), b[perm])
    y = spsolve((In + L).T.tocsc(), y / D)
    x = np.empty(n)
    x[perm] = y
    # backward stable, as a direct solver is (the forward error of these ill-conditioned networks,
    # stiffnesses over ten decades, is cond × eps for any solver)
    assert np.abs(K @ x - b).max() <= 1e-12 * abs(K).max() * np.abs(x).max()
    ref = spsolve(K, b)
    assert np.abs(K @ ref - b).max() <= 1e-12 * abs(K).max() * np.abs(ref).max()
    assert np.all(D > 0)                          # the Laplacian of a held network is positive definite
    # the compiled solve with these factors (the sampled mode's, from NESTED_MIN_UNKNOWNS on)
    xs = _ldl.solve(U, b, nested=True)
    assert np.abs(xs - x).max() <= 1e-12 * np.abs(x).max()


def test_a_zero_pivot_is_refused():
    U = sp.triu(sp.csc_matrix(np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 2.0]])), format="csc")
    with pytest.raises(ConvergenceError, match="zero pivot"):
        factor_nested(U)


def nested_from_here(monkeypatch):
    """From here on every factorisation is the nested-dissection LDLᵀ (the threshold lowered to
    0); returns the list of the sizes it factorises, filled as it goes."""
    calls = []
    real = _ldl._factor_arrays
    monkeypatch.setattr(_ldl, "NESTED_MIN_UNKNOWNS", 0)
    monkeypatch.setattr(_ldl, "_factor_arrays", lambda K: calls.append(K.shape[0]) or real(K))
    return calls


def test_the_path_with_nested_dissection_is_the_path_with_qdldl(monkeypatch):
    # every base factorised by the nested-dissection LDLᵀ (the threshold lowered to 0) against the
    # default (QDLDL: this stack's bases are all below the threshold)
    stack = generate_stack(60, 25e-3, 1e-3, 0.1e-3, 30e-3, seed=3)
    model = BeamModel("shear", 1e9)
    record = (0.1, 0.15, 0.2)
    a = compact(stack, model, 0.25, record_phi=record)
    calls = nested_from_here(monkeypatch)
    b = compact(stack, model, 0.25, record_phi=record)
    assert len(calls) >= max(5, b.refactorizations - 1)     # (the first base, before any contact, is empty)
    h = a.mesh.height
    ta, tb = (np.unique(np.round(r.tau / h, 10)) for r in (a, b))
    assert np.intersect1d(ta, tb).size >= 0.97 * max(ta.size, tb.size)
    assert len(a.states) == len(b.states) == 4
    for sa, sb in zip(a.states, b.states):
        assert np.abs(sa.force - sb.force).max() <= 1e-9 * sa.force.max()
        assert np.abs(sa.deflection - sb.deflection).max() <= 1e-9 * 1e-4
        assert sb.platen_force == pytest.approx(sa.platen_force, rel=1e-10)


def test_the_sampled_mode_with_nested_dissection_is_the_sampled_mode_with_qdldl(monkeypatch):
    stack = generate_stack(80, 25e-3, 1e-3, 0.1e-3, 35e-3, seed=5)
    model = BeamModel("shear", 1e9)
    a = compact_sampled(stack, model, 0.28, record_phi=(0.12, 0.2), samples=30)
    calls = nested_from_here(monkeypatch)
    b = compact_sampled(stack, model, 0.28, record_phi=(0.12, 0.2), samples=30)
    assert len(calls) >= b.refactorizations - 1 >= 30
    assert len(a.states) == len(b.states) == 3
    for sa, sb in zip(a.states, b.states):
        d = state_difference(sa, sb)
        assert d["same_loaded"]
        for key in ("force_l2", "force_max", "deflection", "platen_force"):
            assert d[key] <= 1e-10, (key, d)
