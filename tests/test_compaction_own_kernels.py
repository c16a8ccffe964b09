"""Kernels written here instead of numba's library ones, which cost compile time on an empty cache:
the border's dense solve calls LAPACK's dgesv directly (compaction._lapack), the same routine on
the same column-major copy as numba's np.linalg.solve, so the same bits and the same refusals;
the forward solve sorts its reach with a heapsort (compaction._network._heap_sort)."""
import numba
import numpy as np
import pytest

from smcflow.compaction._lapack import dense_solve
from smcflow.compaction._network import _heap_sort


@numba.njit
def _direct(A, k, b):
    y = b[:k].copy()
    ok = dense_solve(A, k, y)
    return ok, y


@numba.njit
def _numba_solve(A, k, b):
    return np.linalg.solve(A[:k, :k], b[:k])


@pytest.mark.parametrize("seed", range(6))
def test_the_direct_solve_is_numbas_solve_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    cap = int(rng.integers(8, 300))
    A = rng.standard_normal((cap, cap)) * 10.0 ** rng.uniform(-6, 6, (cap, 1))   # badly scaled rows
    b = rng.standard_normal(cap)
    for k in (1, 2, int(rng.integers(3, cap)), cap):
        ok, y = _direct(A, k, b)
        assert ok
        ref = _numba_solve(A, k, b)
        assert np.array_equal(y, ref), f"k={k}: max |Δ| = {np.abs(y - ref).max()}"
        assert np.allclose(A[:k, :k] @ y, b[:k], rtol=0, atol=1e-6 * np.abs(A[:k, :k]).sum(1).max() * np.abs(y).max())


def test_a_singular_or_non_finite_system_is_refused_where_numba_raises():
    rng = np.random.default_rng(1)
    A = rng.standard_normal((6, 6))
    A[3] = 0.0                                   # singular
    b = rng.standard_normal(6)
    assert not _direct(A, 6, b)[0]
    with pytest.raises(np.linalg.LinAlgError):
        _numba_solve(A, 6, b)
    A = rng.standard_normal((6, 6))
    assert _direct(A, 6, b)[0]
    for where in ("matrix", "rhs"):
        A2, b2 = A.copy(), b.copy()
        (A2.__setitem__((2, 4), np.nan) if where == "matrix" else b2.__setitem__(5, np.inf))
        assert not _direct(A2, 6, b2)[0], where
    # an inf outside the leading k × k block is not read
    A2 = A.copy()
    A2[5, 5] = np.inf
    assert _direct(A2, 5, b)[0]


@numba.njit
def _sorted(a, m):
    b = a.copy()
    _heap_sort(b, m)
    return b


@pytest.mark.parametrize("seed", range(4))
def test_the_heap_sort_of_the_forward_solve_sorts(seed):
    rng = np.random.default_rng(seed)
    for m in (0, 1, 2, 3, 17, int(rng.integers(100, 5000))):
        a = rng.permutation(10 * m + 5)[: m + 7].astype(np.int64)     # distinct, with a tail left alone
        b = _sorted(a, m)
        assert np.array_equal(b[:m], np.sort(a[:m])) and np.array_equal(b[m:], a[m:])
