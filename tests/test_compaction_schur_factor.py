"""The border's Schur complement solved through its updated LDLᵀ factor (compaction._schur_factor):
the same solutions as LAPACK's LU while the border grows, after a slot changes or leaves, with a
zero pivot in the slots' own order (delayed), and LU itself where the factor's pivots grow."""
import numba
import numpy as np
import pytest

from smcflow.compaction import _schur_factor as sf


class _Factor:
    """The factor's arrays and counters, as the network's border holds them."""

    def __init__(self, capacity):
        self.L, self.V, self.I = sf.arrays(capacity)
        self.cnt = np.zeros(sf.N_COUNTERS, np.int64)

    @property
    def pos(self):
        return self.I[sf.POS]

    @property
    def order(self):
        return self.I[sf.ORDER]


@numba.njit
def _solve_k(S, L, V, I, c, k, b):
    y = b[:k].copy()
    ok = sf.solve(S, L, V, I, c, k, y)
    return ok, y


def _solve(F, S, k, b):
    return _solve_k(S, F.L, F.V, F.I, F.cnt, k, b)


@numba.njit
def _add_k(I, k):
    sf.add_slot(I, k)


def _add(F, k):
    _add_k(F.I, k)


@numba.njit
def _changed_k(I, c, j):
    sf.changed(I, c, j)


def _changed(F, j):
    _changed_k(F.I, F.cnt, j)


def _border(rng, k, cap):
    """A symmetric indefinite S like the network's (capacity cap, k slots in a random order): springs
    on the deviations (some without any: a zero diagonal), multipliers with a zero diagonal on
    deviations only, tied to them."""
    dev = rng.permutation(k) < (k + 1) // 2
    H = rng.standard_normal((k, k)) * 1e3
    H = H @ H.T / k + np.diag(rng.uniform(1e2, 1e5, k))
    S = np.zeros((cap, cap))
    A = np.where(np.outer(dev, dev), H, 0.0)
    B = np.where(np.outer(dev, ~dev), rng.standard_normal((k, k)) * 5e3 * (rng.random((k, k)) < 0.4), 0.0)
    free = ~dev & (rng.random(k) < 0.5)
    C = np.where(np.outer(~dev & ~free, ~dev & ~free), -np.abs(H), 0.0)
    S[:k, :k] = A + B + B.T + C
    lone = np.flatnonzero(dev)[0]                  # a deviation with no spring: zero diagonal, one tie
    S[lone, :k] = S[:k, lone] = 0.0
    m = np.flatnonzero(~dev)[-1]
    S[lone, m] = S[m, lone] = 4e3
    return S


def _check(S, k, y, b):
    A = S[:k, :k]
    assert np.abs(A @ y - b[:k]).max() <= 1e-12 * (np.abs(A).sum(1).max() * np.abs(y).max() + np.abs(b[:k]).max())
    assert np.allclose(y, np.linalg.solve(A, b[:k]), rtol=1e-9, atol=1e-12 * np.abs(y).max())


@pytest.mark.parametrize("seed", range(6))
def test_the_updated_factor_solves_as_lu_while_the_border_grows_changes_and_shrinks(seed):
    rng = np.random.default_rng(seed)
    cap = 40
    S = _border(rng, cap, cap)
    F = _Factor(cap)
    b = rng.standard_normal(cap)
    prev = 0
    for k in (1, 3, 8, 9, 20, 33, cap):            # slots appended between solves
        for j in range(prev, k):
            _add(F, j)
        prev = k
        if np.linalg.matrix_rank(S[:k, :k]) < k:
            continue
        ok, y = _solve(F, S, k, b)
        assert ok
        _check(S, k, y, b)
    assert F.cnt[sf.FACTORED] == cap and F.cnt[sf.LU_ONLY] == 0     # every slot in the factor, no LU
    # an old slot's diagonal changes (a deviation splits its chain element): the factor from it on
    S[5, 5] += 3e4
    at = F.pos[5]
    _changed(F, 5)
    assert F.cnt[sf.FACTORED] == at and np.all(F.pos[F.order[at:cap]] == -1)
    ok, y = _solve(F, S, cap, b)
    assert ok
    _check(S, cap, y, b)
    # slot 7 leaves, the last one moves into it
    last = cap - 1
    _changed(F, 7)
    _changed(F, last)
    S[7, :last] = S[last, :last]
    S[:last, 7] = S[:last, last]
    S[7, 7] = S[last, last]
    _add(F, 7)
    ok, y = _solve(F, S, last, b)
    assert ok
    _check(S, last, y, b)
    assert F.cnt[sf.LU_ONLY] == 0


def test_a_zero_pivot_in_the_slots_order_is_delayed():
    S = np.zeros((3, 3))
    S[:2, :2] = [[0.0, 2.0], [2.0, 5.0]]      # a deviation with no spring, then the multiplier that ties it
    S[2, 2] = 7.0
    F = _Factor(3)
    b = np.array([1.0, 2.0, 3.0])
    ok, y = _solve(F, S, 1, b)                # alone, the first slot has no pivot: LU says singular
    assert not ok
    ok, y = _solve(F, S, 3, b)
    assert ok and F.cnt[sf.FACTORED] == 3 and F.cnt[sf.LU_ONLY] == 0
    assert list(F.order) == [1, 2, 0]         # the first slot entered after the others
    _check(S, 3, y, b)


def test_a_factor_whose_pivots_grow_hands_the_solve_to_lu():
    delta = 1e-9                              # the pivots are δ, −1/δ, and −2 + δ cancelled from 1/δ
    S = np.array([[delta, 1.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 0.0]])
    F = _Factor(3)
    b = np.array([1.0, -2.0, 0.5])
    ok, y = _solve(F, S, 3, b)
    assert ok and F.cnt[sf.LU_ONLY] == 1     # the residual of the factor's solution was above round-off
    _check(S, 3, y, b)


def test_a_singular_or_non_finite_border_is_refused():
    rng = np.random.default_rng(3)
    S = _border(rng, 6, 6)
    S[2, :] = S[:, 2] = 0.0
    F = _Factor(6)
    assert not _solve(F, S, 6, rng.standard_normal(6))[0]
    S = _border(rng, 6, 6)
    b = rng.standard_normal(6)
    b[4] = np.nan
    assert not _solve(_Factor(6), S, 6, b)[0]
    S[1, 3] = S[3, 1] = np.inf
    assert not _solve(_Factor(6), S, 6, rng.standard_normal(6))[0]


def test_the_factor_grows_with_the_border(tmp_path):
    """The network's border grows its slot arrays (ShearNetwork.ensure_capacity): the factor's
    slots and positions are kept, so the next solve extends it instead of starting again."""
    from smcflow.compaction._network import _SLOT_AXES, _grow
    rng = np.random.default_rng(5)
    A = rng.standard_normal((24, 24))
    S = A + A.T + np.diag(np.where(np.arange(24) % 3 == 2, -50.0, 50.0))     # symmetric, indefinite
    F = _Factor(12)
    b = rng.standard_normal(24)
    ok, y = _solve(F, S, 12, b)
    assert ok and F.cnt[sf.FACTORED] == 12
    G = _Factor(24)
    G.L, G.V, G.I = (_grow(a, 12, 24, _SLOT_AXES[name]) for a, name in ((F.L, "SL"), (F.V, "SV"), (F.I, "SI")))
    G.cnt[:] = F.cnt
    ok, y2 = _solve(G, S, 12, b)
    assert ok and np.array_equal(y, y2) and G.cnt[sf.FACTORED] == 12     # kept, not rebuilt
    for j in range(12, 24):
        _add(G, j)
    ok, y3 = _solve(G, S, 24, b)
    assert ok and G.cnt[sf.FACTORED] == 24
    _check(S, 24, y3, b)
