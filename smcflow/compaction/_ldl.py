"""Sparse LDLᵀ of the base Laplacian under a nested-dissection ordering (METIS).

The base Laplacian K0 of the shear network (:mod:`smcflow.compaction._network`) is a graph
Laplacian of degree ≤ 4 over the groups of tied nodes: chains along the bundles, joined where the
bundles touch. On the larger stacks METIS's nested-dissection ordering (``pymetis``) fills far
less than AMD, QDLDL's ordering. On the benchmark's last bases
(``benchmarks/results/compaction_event_bound.md``):

* 2400 bundles (10 371 unknowns): 0.68× AMD's non-zeros (and 0.39× its flops, Σ of the
  squared column counts);
* 5000 bundles (22 035 unknowns): 0.57× the non-zeros.

Every event sweeps the factor once and every refactorisation computes it, so both costs shrink.
METIS's ordering has a cost of its own, though. Ordering and factorisation together took 2.4×
QDLDL's time at 2646 unknowns, 1.07× at 10 371 and 0.35× at 22 108. Hence the threshold
:data:`NESTED_MIN_UNKNOWNS` (12 000): below it, QDLDL. :func:`factor` and :func:`solve` make that
choice for both users, the shear network's base (:mod:`smcflow.compaction._network`) and the
sampled mode's equality problems (:mod:`smcflow.compaction.sampled`), which factorise the same kind
of Laplacian from scratch.

The numeric factorisation is QDLDL's up-looking algorithm (Goulart, Stellato et al., the OSQP
project's QDLDL), compiled here because QDLDL's Python binding applies its own AMD ordering:
the elimination tree and the column counts from the upper triangle, then row k of L by a sparse
triangular solve over the reach of column k in the tree.
"""
from __future__ import annotations

import numpy as np
import qdldl
import scipy.sparse as sp

from smcflow.compaction._jit import kernel
from smcflow.errors import ConvergenceError

__all__ = ["NESTED_MIN_UNKNOWNS", "factor", "factor_nested", "nested_dissection", "solve"]

#: unknowns from which a Laplacian is factorised under nested dissection (below: QDLDL, AMD)
NESTED_MIN_UNKNOWNS = 12000


def factor(K_upper: sp.csc_matrix):
    """K = P (I + L) D (I + L)ᵀ Pᵀ: (L as CSC, D, perm), by QDLDL (AMD ordering) below
    :data:`NESTED_MIN_UNKNOWNS` unknowns and by :func:`factor_nested` from it on."""
    if K_upper.shape[0] >= NESTED_MIN_UNKNOWNS:
        return factor_nested(K_upper)
    L, D, perm = qdldl.Solver(K_upper, upper=True).factors()
    return L.tocsc(), D, perm


def solve(K_upper: sp.csc_matrix, rhs: np.ndarray, nested: bool | None = None) -> np.ndarray:
    """x = K⁻¹ rhs (one right-hand side), by the factorisation :func:`factor` chooses (``nested``
    True or False forces the nested-dissection LDLᵀ or QDLDL)."""
    if nested is None:
        nested = K_upper.shape[0] >= NESTED_MIN_UNKNOWNS
    if not nested:
        return qdldl.Solver(K_upper, upper=True).solve(rhs)
    Lp, Li, Lx, D, perm = _factor_arrays(K_upper)
    return _solve_factored(Lp, Li, Lx, D, perm, np.asarray(rhs, float))


def nested_dissection(K_upper: sp.csc_matrix) -> np.ndarray:
    """METIS's nested-dissection ordering (new → old) of the symmetric matrix whose upper triangle
    is ``K_upper``."""
    import pymetis

    A = (K_upper + K_upper.T).tocsr()
    A.setdiag(0)
    A.eliminate_zeros()
    perm, _ = pymetis.nested_dissection(pymetis.CSRAdjacency(A.indptr, A.indices))
    return np.asarray(perm, np.int64)


def _permuted_upper(K_upper: sp.csc_matrix, perm: np.ndarray) -> sp.csc_matrix:
    """The upper triangle of P K Pᵀ (row i of P K Pᵀ is row perm[i] of K) from K's upper
    triangle: each entry moved once, its value unchanged."""
    n = K_upper.shape[0]
    C = K_upper.tocoo()
    pinv = np.empty(n, np.int64)
    pinv[perm] = np.arange(n)
    r, c = pinv[C.row], pinv[C.col]
    U = sp.csc_matrix((C.data, (np.minimum(r, c), np.maximum(r, c))), shape=(n, n))
    U.sort_indices()
    return U


def factor_nested(K_upper: sp.csc_matrix):
    """K = P (I + L) D (I + L)ᵀ Pᵀ under the nested-dissection ordering: (L as CSC, D, perm),
    the form of QDLDL's ``factors()`` (L strictly lower, its rows increasing in each column)."""
    Lp, Li, Lx, D, perm = _factor_arrays(K_upper)
    n = D.size
    return sp.csc_matrix((Lx, Li, Lp), shape=(n, n)), D, perm


def _factor_arrays(K_upper):
    """The factors of :func:`factor_nested` as arrays: L's (Lp, Li, Lx) (CSC), D, perm."""
    perm = nested_dissection(K_upper)
    Lp, Li, Lx, D, ok = _numeric(*_symbolic(K_upper, perm))
    if not ok:
        raise ConvergenceError("shear network: zero pivot in the LDLᵀ factorisation of the base Laplacian "
                               "(a cluster of bundles held by no platen)")
    return Lp, Li, Lx, D, perm


def _symbolic(K_upper: sp.csc_matrix, perm: np.ndarray):
    """The symbolic LDLᵀ of K under the ordering ``perm`` (new → old): the permuted upper triangle
    (Ap, Ai, Ax), the elimination tree and L's column counts, the arguments of :func:`_numeric`."""
    U = _permuted_upper(K_upper, perm)
    Ap, Ai = U.indptr.astype(np.int64), U.indices.astype(np.int64)
    parent, counts = _etree_counts(Ap, Ai)
    return Ap, Ai, U.data.astype(float), parent, counts


@kernel
def _etree_counts(Ap, Ai):
    """Elimination tree and the column counts of the strictly lower factor, from the upper
    triangle (Ap, Ai) (CSC; QDLDL_etree)."""
    n = Ap.size - 1
    mark = np.empty(n, np.int64)
    counts = np.zeros(n, np.int64)
    parent = -np.ones(n, np.int64)
    for j in range(n):
        mark[j] = j
        for p in range(Ap[j], Ap[j + 1]):
            i = Ai[p]
            while i < j and mark[i] != j:
                if parent[i] == -1:
                    parent[i] = j
                counts[i] += 1
                mark[i] = j
                i = parent[i]
    return parent, counts


@kernel
def _numeric(Ap, Ai, Ax, parent, counts):
    """L (strictly lower, CSC) and D row by row (QDLDL_factor); ok False at a zero pivot."""
    n = Ap.size - 1
    Lp = np.zeros(n + 1, np.int64)
    for i in range(n):
        Lp[i + 1] = Lp[i] + counts[i]
    Li = np.empty(Lp[n], np.int32)
    Lx = np.empty(Lp[n])
    D = np.zeros(n)
    Dinv = np.zeros(n)
    fill = np.empty(n, np.int64)        # next free position of each column
    for i in range(n):
        fill[i] = Lp[i]
    marked = np.zeros(n, np.bool_)
    y = np.zeros(n)
    reach = np.empty(n, np.int64)
    path = np.empty(n, np.int64)
    for k in range(n):
        m = 0                           # the reach of column k (topological order), its values in y
        for p in range(Ap[k], Ap[k + 1]):
            i = Ai[p]
            if i == k:
                D[k] = Ax[p]
                continue
            y[i] = Ax[p]
            if marked[i]:
                continue
            depth = 0
            while i != -1 and i < k and not marked[i]:
                marked[i] = True
                path[depth] = i
                depth += 1
                i = parent[i]
            while depth > 0:
                depth -= 1
                reach[m] = path[depth]
                m += 1
        for q in range(m - 1, -1, -1):
            c = reach[q]
            yc = y[c]
            for p in range(Lp[c], fill[c]):
                y[Li[p]] -= Lx[p] * yc
            lc = yc * Dinv[c]
            Li[fill[c]] = k
            Lx[fill[c]] = lc
            fill[c] += 1
            D[k] -= yc * lc
            y[c] = 0.0
            marked[c] = False
        if D[k] == 0.0:
            return Lp, Li, Lx, D, False
        Dinv[k] = 1.0 / D[k]
    return Lp, Li, Lx, D, True


@kernel
def _solve_factored(Lp, Li, Lx, D, perm, b):
    """x = K⁻¹ b from the factors K = P (I + L) D (I + L)ᵀ Pᵀ of :func:`factor_nested` (b permuted,
    the two triangular sweeps and D, then permuted back, as QDLDL's solve)."""
    n = D.size
    x = np.empty(n)
    for i in range(n):
        x[i] = b[perm[i]]
    for j in range(n):                      # (I + L) y = x, column by column
        xj = x[j]
        for p in range(Lp[j], Lp[j + 1]):
            x[Li[p]] -= Lx[p] * xj
    for j in range(n):
        x[j] /= D[j]
    for j in range(n - 1, -1, -1):          # (I + L)ᵀ x = y
        s = x[j]
        for p in range(Lp[j], Lp[j + 1]):
            s -= Lx[p] * x[Li[p]]
        x[j] = s
    out = np.empty(n)
    for i in range(n):
        out[perm[i]] = x[i]
    return out
