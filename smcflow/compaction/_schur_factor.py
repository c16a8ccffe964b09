"""The border's Schur complement S of the spring network, solved through an updated LDLᵀ factor.

Every event of the shear path (:mod:`smcflow.compaction._network`) solves S y = b for the border
values, with S the k × k Schur complement of the slots added since the last base (k up to
``refactor_every``). S grows by a row and a column per new slot; an old slot's diagonal changes
when a deviation splits its chain element; a released slot leaves, the last one moving into it. An
LU of S at every solve costs O(k³) (LAPACK's dgesv: 10 % of a 5000-bundle run). Here the factor
S = P L D Lᵀ Pᵀ (L unit lower, D diagonal, P the order in which the slots entered it) is kept from
one solve to the next: a new slot appends its row of L, one forward solve with the rows before it,
O(k²); a changed or moved slot drops the factor from its position on, and those slots enter again.

S is symmetric and indefinite (positive on the deviations, negative on the multipliers), so a
pivot can vanish in the order the slots came: a node's deviation with no spring yet (the first of
its bundle in the network), tied only by a multiplier that comes after it. Such a slot is delayed
(its pivot below :data:`PIVOT_TOL` of the magnitudes that cancelled into it): it enters after the
slots after it, and its pivot then holds their coupling. A solution is accepted only if its
residual is at round-off (:data:`RESIDUAL_TOL`). Otherwise the solve is LAPACK's LU with partial
pivoting (:func:`~smcflow.compaction._lapack.dense_solve`), the same as before this factor: for
one solve while a slot has no pivot yet, and for every solve until the next base after a residual
above round-off (growth through a small pivot).
"""
from __future__ import annotations

import numpy as np

from smcflow.compaction._jit import inner
from smcflow.compaction._lapack import dense_solve

__all__ = ["N_COUNTERS", "FACTORED", "LU_ONLY", "arrays", "add_slot", "changed", "solve"]

#: a pivot below this fraction of the magnitudes that cancelled into it (|S_jj| + Σ w_i² / |d_i|)
#: is delayed (:func:`_pivot_row`)
PIVOT_TOL = 1e-10
#: passes over the slots not yet in the factor at a solve (a delayed slot waits for one pass)
MAX_SWEEPS = 3
#: the largest residual of a solve by the factor, relative to ‖S‖∞ ‖y‖∞ + ‖b‖∞ (a backward-stable
#: solve leaves ~1e-16)
RESIDUAL_TOL = 1e-14
#: the factor's counters (``c``, a slice of the caller's counters): positions in the factor, and 1
#: once LU solves every system
FACTORED, LU_ONLY = range(2)
N_COUNTERS = 2
#: the rows of the float arrays ``V``: the diagonal D; scratch: the right-hand side in the factor's
#: order, and a copy of it in the slots' order
D, WORK, RHS = range(3)
#: the rows of the integer arrays ``I``: the slot at each position, the position of each slot (−1:
#: not in the factor)
ORDER, POS = range(2)

# The factor of a border of capacity slots is three arrays: L (capacity², row q holds L[q, :q] of
# the unit lower factor), V (3 × capacity: D, WORK, RHS), I (2 × capacity: ORDER, POS); they are
# fields of the network's border (``_network.NetBorder``: SL, SV, SI) rather than a tuple of their
# own, which would widen every compiled function that passes the border on.


def arrays(capacity: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(L, V, I) of an empty factor for a border of ``capacity`` slots."""
    I = np.zeros((2, capacity), np.int64)
    I[POS] = -1
    return np.zeros((capacity, capacity)), np.zeros((3, capacity)), I


@inner
def add_slot(I, k):
    """Slot k is new (not in the factor yet)."""
    I[POS, k] = -1


@inner
def changed(I, c, j):
    """Slot j of S changed, or left: the factor holds for the positions before j's only."""
    q = I[POS, j]
    if 0 <= q < c[FACTORED]:
        for t in range(q, c[FACTORED]):
            I[POS, I[ORDER, t]] = -1
        c[FACTORED] = q


@inner
def solve(S, L, V, I, c, k, y):
    """y ← S⁻¹ y over the first k slots (S: the border's, capacity²); False when S is singular
    or y or S not finite, as :func:`~smcflow.compaction._lapack.dense_solve`."""
    b = V[RHS]
    finite = True
    for j in range(k):
        finite &= np.isfinite(y[j])
        b[j] = y[j]
    if not finite:
        return False
    if c[LU_ONLY] == 0 and _extend(S, L, V, I, c, k):
        order, yf = I[ORDER], V[WORK]
        for q in range(k):
            yf[q] = y[order[q]]
        _solve_ldl(L, V[D], k, yf)
        for q in range(k):
            y[order[q]] = yf[q]
        if _residual_small(S, k, b, y):
            return True
        c[LU_ONLY] = 1
        for j in range(k):
            y[j] = b[j]
    return dense_solve(S, k, y)


@inner
def _extend(S, L, V, I, c, k):
    """Bring every slot below k into the factor: each slot not in it is tried in turn
    (:func:`_pivot_row`), a delayed one again after the others (at most :data:`MAX_SWEEPS`
    passes); True if all are in."""
    pos = I[POS]
    for _ in range(MAX_SWEEPS):
        added = False
        for j in range(k):
            if pos[j] < 0 and _pivot_row(S, L, V[D], I, c, j):
                added = True
        if c[FACTORED] == k or not added:
            break
    return c[FACTORED] == k


@inner
def _pivot_row(S, L, d, I, c, j):
    """Append slot j to the factor: its row of L (L[:f, :f] D l = S[order, j]) and its pivot.
    False, the factor unchanged, if the pivot is not finite or below :data:`PIVOT_TOL` of what
    cancelled into it."""
    order = I[ORDER]
    f = c[FACTORED]
    Lj = L[f]
    for i in range(f):                  # w_i = S[order_i, j] − Σ_{p<i} L_ip w_p
        Li = L[i]
        acc = S[order[i], j]
        for p in range(i):
            acc -= Li[p] * Lj[p]
        Lj[i] = acc
    dj = S[j, j]
    size = abs(dj)
    for i in range(f):                  # d_j = S_jj − Σ w_i² / d_i
        t = Lj[i] * (Lj[i] / d[i])
        dj -= t
        size += abs(t)
    if not (np.isfinite(dj) and abs(dj) > PIVOT_TOL * size):
        return False
    for i in range(f):                  # l_i = w_i / d_i
        Lj[i] /= d[i]
    d[f] = dj
    order[f] = j
    I[POS, j] = f
    c[FACTORED] = f + 1
    return True


@inner
def _solve_ldl(L, d, k, y):
    """y ← (L D Lᵀ)⁻¹ y over the first k positions (the rows of the unit lower L)."""
    for i in range(k):
        Li = L[i]
        acc = y[i]
        for p in range(i):
            acc -= Li[p] * y[p]
        y[i] = acc
    for i in range(k):
        y[i] /= d[i]
    for i in range(k - 1, -1, -1):
        Li = L[i]
        yi = y[i]
        for p in range(i):
            y[p] -= Li[p] * yi


@inner
def _residual_small(S, k, b, y):
    """Whether ‖S y − b‖∞ ≤ :data:`RESIDUAL_TOL` (‖S‖∞ ‖y‖∞ + ‖b‖∞) over the first k slots."""
    r = 0.0
    s = 0.0
    yn = 0.0
    bn = 0.0
    for i in range(k):
        Si = S[i]
        acc = -b[i]
        row = 0.0
        for j in range(k):
            acc += Si[j] * y[j]
            row += abs(Si[j])
        r = max(r, abs(acc))
        s = max(s, row)
        yn = max(yn, abs(y[i]))
        bn = max(bn, abs(b[i]))
    return r <= RESIDUAL_TOL * (s * yn + bn)
