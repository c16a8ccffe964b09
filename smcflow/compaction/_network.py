"""The shear-model rate problem as a spring network, with an updated sparse LDLᵀ factorisation.

In the shear model (Eq. (3.43)) a bundle is a chain of springs k = GS/l_e between consecutive
nodes, and the rate problem of the event-driven path is a *resistor network*: the node rates
dV/dτ are the potentials, an active bottom-platen row prescribes 0, an active top-platen row −1
(the platen travel rate), an active bundle-on-bundle row ties its two nodes together, and the
force rates are the currents (nodal equilibrium K dV = Cᵀ dλ). Posed that way the system is a
symmetric positive-definite graph Laplacian over the *groups* of tied active nodes, far sparser
than the contact-space operator C G Cᵀ (whose per-bundle blocks are dense): on the thesis' 600
bundles its Cholesky factor has ~15× fewer non-zeros than the LU factor of the contact-space
matrix, and it keeps its sparsity on larger stacks.

Base and border. At a refactorisation the current active set defines the base: groups (union of
active contacts), prescribed groups (active platen rows), the chain of *base nodes* (the active
ones) of each bundle, and the Laplacian K0 over the free groups, factorised by QDLDL (AMD
ordering) or, from ``_ldl.NESTED_MIN_UNKNOWNS`` groups on, under METIS's nested-dissection ordering
(:mod:`smcflow.compaction._ldl`: less fill there). Between refactorisations an event is a
bordered update, exactly:

* every node n has the base value b(n), linear in the base unknowns X (interpolated between the
  base nodes that bracket it, constant beyond the last one, 0 on a bundle without base node);
  a node that enters the network (a new active row) or leaves its group (a released row) gets a
  deviation unknown δ_n, so V̇_n = b(n) + δ_n, the deviations being interpolated in the same way
  between the nodes of the current chain;
* the chain energy splits exactly into the base energy, a cross term that involves only the
  deviations of base nodes (k_ab (X_b − X_a)(δ_b − δ_a) per base element, because b(n) is linear
  on a base element) and the chain energy of the deviations alone;
* a constraint row that is not built into the base (a new one, or one whose group broke) is a
  Lagrange multiplier; a bundle left with no active row is held in place by a pin row.

The border columns form the small dense Schur complement S = D − Eᵀ K0⁻¹ E. With the factors
K0 = P (I + L) D0 (I + L)ᵀ Pᵀ, a new column needs only W = (I + L)⁻¹ Pᵀ E, a forward solve that
visits the reach of E's few entries in the elimination tree (sparse), and S's new column is
D − W_jᵀ D0⁻¹ W_k; a solve is one k × k solve for the border values y (through an LDLᵀ factor of
S updated slot by slot, :mod:`smcflow.compaction._schur_factor`) and one back solve,
X = z0 − P (I + L)⁻ᵀ D0⁻¹ Σ y_j W_j. The force rates of all active rows follow from nodal
equilibrium by peeling the forest of active rows (a crossing's rows form a path to a platen).

The base is built in Python (:class:`ShearNetwork`, at each refactorisation); the border
operations and the solve are compiled, and run by the event loop of
:mod:`smcflow.compaction._network_path`. Verified against the contact-space solver and against
OSQP (tests).
"""
from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from smcflow.compaction import _ldl
from smcflow.compaction import _schur_factor as sf
from smcflow.compaction._jit import inner, kernel
from smcflow.compaction.mesh import CONTACT, TOP
from smcflow.errors import ConvergenceError


# ---------------------------------------------------------------------------------- state
# numba compiles these as tuples with attribute access (arrays written in place); the field
# docs say what each array holds. Slot keys: type 0 = deviation of node id, 1 = multiplier of row
# id, 2 = pin of bundle id.

class NetMesh(NamedTuple):
    """Static arrays of the contact mesh (:class:`~smcflow.compaction.mesh.ContactMesh`)."""
    bundle_start: np.ndarray   # first node of each bundle (nb + 1)
    node_s: np.ndarray         # abscissa of each node along its bundle
    node_bundle: np.ndarray    # bundle of each node
    con_node: np.ndarray       # the (≤ 2) nodes of each row, −1 none
    con_coef: np.ndarray       # ∂g/∂V of each row at its nodes
    con_rate: np.ndarray       # ∂g/∂τ of each row
    inc_start: np.ndarray      # node → rows incidence (CSR): start per node
    inc_row: np.ndarray        # ... row
    inc_coef: np.ndarray       # ... coefficient of the node in the row
    gs: np.ndarray             # shear stiffness GS of each bundle
    row_bundles: np.ndarray    # the (≤ 2) bundles of each row, −1 none
    is_top: np.ndarray         # top-platen row


class NetBase(NamedTuple):
    """The base network of the last refactorisation and its LDLᵀ factor (QDLDL):
    A0 = P (I + L) D0 (I + L)ᵀ Pᵀ, P[perm[i], i] = 1."""
    node_xi: np.ndarray        # unknown index of a base node's group (−1: prescribed)
    node_v: np.ndarray         # prescribed value of a base node
    i0: np.ndarray             # base value b(n) = w0 X[i0] + w1 X[i1] + c (i = −1: no term)
    w0: np.ndarray
    i1: np.ndarray
    w1: np.ndarray
    c: np.ndarray
    left_base: np.ndarray      # neighbouring base nodes of each node (−1: none)
    right_base: np.ndarray
    is_base: np.ndarray        # node of the base (it carries an active row)
    node_group: np.ndarray     # group of tied active nodes of each base node
    gn: np.ndarray             # nodes of each group (CSR)
    gn_start: np.ndarray
    gr: np.ndarray             # base rows of each group (CSR)
    gr_start: np.ndarray
    has_base: np.ndarray       # bundle with a base node
    z0: np.ndarray             # base solution without border
    Lp: np.ndarray             # L (CSC, int32 row indices), for the sparse forward solves
    Li: np.ndarray
    Lx: np.ndarray
    Rp: np.ndarray             # the same columns stored last first (column j at position n0 − 1 − j): the
    Ri: np.ndarray             #   back solve of every event streams them forwards through memory (the
    Rx: np.ndarray             #   forward solves visit the reach ascending, faster in L's own order)
    D0: np.ndarray             # the diagonal D0
    perm: np.ndarray
    pinv: np.ndarray
    parent: np.ndarray         # elimination tree
    work: np.ndarray           # scratch (n0) of the solve
    mark: np.ndarray           # scratch (n0) of the sparse forward solve, with its stamp
    stamp: np.ndarray
    w: np.ndarray              # scratch (n0), zero outside calls


#: the counters ``NetBorder.cnt``: border slots, nodes with a deviation, bundles with deviations,
#: active rows, and from SCHUR on those of the Schur complement's factor (compaction._schur_factor)
BORDER, DEV_NODES, DEV_BUNDLES, N_ACTIVE, SCHUR = range(5)
N_BORDER_COUNTERS = SCHUR + sf.N_COUNTERS


class NetBorder(NamedTuple):
    """The border of the updated factorisation and the active set."""
    cnt: np.ndarray            # counters: BORDER, DEV_NODES, DEV_BUNDLES, N_ACTIVE
    key_type: np.ndarray       # key of each slot: type and id
    key_id: np.ndarray
    dslot: np.ndarray          # slot of a node's deviation (−1: none)
    rslot: np.ndarray          # slot of a row's multiplier
    pslot: np.ndarray          # slot of a bundle's pin
    S: np.ndarray              # Schur complement (capacity²)
    SL: np.ndarray             # its updated LDLᵀ factor (compaction._schur_factor: L, V, I)
    SV: np.ndarray
    SI: np.ndarray
    W: np.ndarray              # W = (I + L)⁻¹ Pᵀ E, transposed (n0 × capacity)
    Ez0: np.ndarray            # E_kᵀ z0 per slot
    bb: np.ndarray             # border right-hand side
    E_idx: np.ndarray          # E per slot: ≤ 4 indices, values, count
    E_val: np.ndarray
    E_n: np.ndarray
    in_set: np.ndarray         # nodes of the network's chains (base nodes and deviations)
    dval: np.ndarray           # deviation rate of each node
    delta_count: np.ndarray    # deviations per bundle
    dnodes: np.ndarray         # nodes with a deviation
    dbund: np.ndarray          # bundles with deviations
    node_rows: np.ndarray      # active rows per node
    bundle_rows: np.ndarray    # active rows per bundle
    is_active: np.ndarray
    act: np.ndarray            # active rows (list) and their positions in it
    act_pos: np.ndarray
    row_group: np.ndarray      # base group of an active row (−1: a multiplier row)
    X: np.ndarray              # base unknowns of the last solve
    W_nz: np.ndarray           # W's entries per slot: indices (int32), count, and their values in the same order
    W_cnt: np.ndarray          #   (slots × n0: the solve reads each slot's entries contiguously)
    W_val: np.ndarray


# ---------------------------------------------------------------------------------- kernels
@kernel
def _base_values(bundle_start, node_s, is_base, node_xi, node_v):
    """Base value of every node: b(n) = w0 X[i0] + w1 X[i1] + c (i = −1: no term).

    ``node_xi``/``node_v``: for base nodes, the unknown index of their group (−1 if prescribed)
    and the prescribed value. Also the neighbouring base nodes of each node (−1: none).
    """
    nn = node_s.size
    i0 = -np.ones(nn, np.int64)
    i1 = -np.ones(nn, np.int64)
    w0 = np.zeros(nn)
    w1 = np.zeros(nn)
    c = np.zeros(nn)
    left = -np.ones(nn, np.int64)
    right = -np.ones(nn, np.int64)
    nb = bundle_start.size - 1
    for b in range(nb):
        lo, hi = bundle_start[b], bundle_start[b + 1]
        last = -1
        for n in range(lo, hi):
            left[n] = last
            if is_base[n]:
                last = n
        nxt = -1
        for n in range(hi - 1, lo - 1, -1):
            right[n] = nxt
            if is_base[n]:
                nxt = n
        for n in range(lo, hi):
            if is_base[n]:
                if node_xi[n] >= 0:
                    i0[n] = node_xi[n]
                    w0[n] = 1.0
                else:
                    c[n] = node_v[n]
                continue
            a, r = left[n], right[n]
            if a >= 0 and r >= 0:
                wa = (node_s[r] - node_s[n]) / (node_s[r] - node_s[a])
                wr = 1.0 - wa
            elif a >= 0:
                wa, wr = 1.0, 0.0
            elif r >= 0:
                wa, wr = 0.0, 1.0
            else:
                continue
            if a >= 0 and wa != 0.0:
                if node_xi[a] >= 0:
                    i0[n] = node_xi[a]
                    w0[n] = wa
                else:
                    c[n] += wa * node_v[a]
            if r >= 0 and wr != 0.0:
                if node_xi[r] >= 0:
                    i1[n] = node_xi[r]
                    w1[n] = wr
                else:
                    c[n] += wr * node_v[r]
    return i0, w0, i1, w1, c, left, right


@inner
def _node_rates_sub(i0, w0, i1, w1, c, X, out):
    """Base part of the node rates, from arrays already restricted to the nodes wanted."""
    for t in range(out.size):
        v = c[t]
        if i0[t] >= 0:
            v += w0[t] * X[i0[t]]
        if i1[t] >= 0:
            v += w1[t] * X[i1[t]]
        out[t] = v
    return out


@inner
def _chain_residual(sub_bundle, sub_s, in_set_sub, gs, du, res):
    """(K V̇) over the node subset: springs between consecutive chain nodes, one sequential sweep."""
    prev = -1
    for k in range(du.size):
        res[k] = 0.0
        if not in_set_sub[k]:
            continue
        if prev >= 0 and sub_bundle[prev] == sub_bundle[k]:
            f = gs[sub_bundle[k]] / (sub_s[k] - sub_s[prev]) * (du[k] - du[prev])
            res[k] += f
            res[prev] -= f
        prev = k
    return res


@kernel          # also called from Python (compaction.sampled)
def _force_rates(act, con_node, con_coef, node_map, res_sub, lam_out, pos):
    """Force rates of the active rows from nodal equilibrium K V̇ = Cᵀ λ̇ (peeling the forest).

    ``res_sub``: (K V̇) over the node subset (``node_map``: node → position). ``pos``: scratch over
    the nodes, −1 on entry and on exit. Returns False if the rows of a node do not form a forest
    (redundant rows).
    """
    nodes, res, ptr, inc = _local_incidence(act, con_node, node_map, res_sub, pos)
    nloc = nodes.size
    unres = np.empty(nloc, np.int64)
    for i in range(nloc):
        unres[i] = ptr[i + 1] - ptr[i]
    done = np.zeros(act.size, np.bool_)
    nres = _peel(act, con_node, con_coef, nodes, res, (ptr, inc), unres, done, lam_out, pos)
    ok = True
    if nres < act.size:
        ok, nres = _duplicate_platen_rows(act, con_node, con_coef, res, ptr, inc, unres, done, lam_out, nres)
    for i in range(nloc):
        pos[nodes[i]] = -1
    return ok and nres == act.size


@inner
def _local_incidence(act, con_node, node_map, res_sub, pos):
    """The nodes of the active rows (``pos``: node → local index), their residuals and the
    incidence local node → active rows (CSR: ``ptr``, ``inc``)."""
    nodes = np.empty(2 * act.size, np.int64)
    nloc = 0
    for t in range(act.size):
        r = act[t]
        for j in range(2):
            n = con_node[r, j]
            if n >= 0 and pos[n] < 0:
                pos[n] = nloc
                nodes[nloc] = n
                nloc += 1
    res = np.empty(nloc)
    for i in range(nloc):
        res[i] = res_sub[node_map[nodes[i]]]
    ptr = np.zeros(nloc + 1, np.int64)
    for t in range(act.size):
        r = act[t]
        ptr[pos[con_node[r, 0]] + 1] += 1
        if con_node[r, 1] >= 0:
            ptr[pos[con_node[r, 1]] + 1] += 1
    for i in range(nloc):
        ptr[i + 1] += ptr[i]
    inc = np.empty(ptr[nloc], np.int64)
    fill = ptr[:nloc].copy()
    for t in range(act.size):
        r = act[t]
        for j in range(2):
            n = con_node[r, j]
            if n >= 0:
                i = pos[n]
                inc[fill[i]] = t
                fill[i] += 1
    return nodes[:nloc], res, ptr, inc


@inner
def _peel(act, con_node, con_coef, nodes, res, incidence, unres, done, lam_out, pos):
    """Resolve the rows of the forest from its leaves (a node with one unresolved row: that row's
    force balances the node); returns the number of rows resolved. ``incidence``: (ptr, inc)."""
    ptr, inc = incidence
    nloc = nodes.size
    stack = np.empty(nloc + 1, np.int64)
    top = 0
    for i in range(nloc):
        if unres[i] == 1:
            stack[top] = i
            top += 1
    nres = 0
    while top > 0:
        top -= 1
        i = stack[top]
        if unres[i] != 1:
            continue
        t = -1
        for q in range(ptr[i], ptr[i + 1]):
            if not done[inc[q]]:
                t = inc[q]
                break
        r = act[t]
        j = 0 if con_node[r, 0] == nodes[i] else 1
        lam = res[i] / con_coef[r, j]
        lam_out[t] = lam
        done[t] = True
        nres += 1
        unres[i] -= 1
        m = con_node[r, 1 - j]
        if m >= 0 and m != nodes[i]:
            k = pos[m]
            res[k] -= con_coef[r, 1 - j] * lam
            unres[k] -= 1
            if unres[k] == 1:
                stack[top] = k
                top += 1
    return nres


@inner
def _duplicate_platen_rows(act, con_node, con_coef, res, ptr, inc, unres, done, lam_out, nres):
    """Duplicate platen rows on one node (coincident crossings): the first carries the force.
    Returns (ok, rows resolved); ok is False if a contact row is left (redundant rows)."""
    for i in range(res.size):
        if unres[i] <= 1:
            continue
        for q in range(ptr[i], ptr[i + 1]):
            t = inc[q]
            if not done[t] and con_node[act[t], 1] >= 0:
                return False, nres
        first = True
        for q in range(ptr[i], ptr[i + 1]):
            t = inc[q]
            if not done[t]:
                lam_out[t] = res[i] / con_coef[act[t], 0] if first else 0.0
                first = False
                done[t] = True
                nres += 1
    return True, nres


# ------------------------------------------------------------------- LDLᵀ solves (QDLDL factors, NetBase)

@kernel
def _forward_sparse(BT, e_idx, e_val, ne, w, nz):
    """w = (I + L)⁻¹ Pᵀ e for a sparse e (``w`` zero on entry): only the columns of the reach of
    e in the elimination tree are visited. Writes their indices (sorted) to ``nz``, returns their count."""
    Lp, Li, Lx, pinv, parent, mark, stamp = BT.Lp, BT.Li, BT.Lx, BT.pinv, BT.parent, BT.mark, BT.stamp
    stamp[0] += 1
    tag = stamp[0]
    m = 0
    for t in range(ne):
        i = pinv[e_idx[t]]
        w[i] += e_val[t]
        while i != -1 and mark[i] != tag:
            mark[i] = tag
            nz[m] = i
            m += 1
            i = parent[i]
    _heap_sort(nz, m)
    for q in range(m):
        j = nz[q]
        x = w[j]
        if x != 0.0:
            for p in range(Lp[j], Lp[j + 1]):
                w[Li[p]] -= Lx[p] * x
    return m


@inner
def _heap_sort(a, m):
    """Sort a[:m] in place, ascending (heapsort). For distinct values any sort gives the same
    order; numba's np.sort/argsort compile its quicksort, ~1.8 s of the event loop's compile."""
    for start in range(m // 2 - 1, -1, -1):
        _sift_down(a, start, m)
    for end in range(m - 1, 0, -1):
        a[0], a[end] = a[end], a[0]
        _sift_down(a, 0, end)


@inner(inline=True)
def _sift_down(a, i, m):
    """Restore the max-heap a[:m] below node i."""
    x = a[i]
    while True:
        c = 2 * i + 1
        if c >= m:
            break
        if c + 1 < m and a[c + 1] > a[c]:
            c += 1
        if a[c] <= x:
            break
        a[i] = a[c]
        i = c
    a[i] = x


@kernel
def _back_solve(BT, w, z0, out):
    """out = z0 − P (I + L)⁻ᵀ D⁻¹ w (``w`` is overwritten)."""
    Rp, Ri, Rx, D, perm = BT.Rp, BT.Ri, BT.Rx, BT.D0, BT.perm
    n = D.size
    for q in range(n):          # columns last first, as stored
        j = n - 1 - q
        acc = w[j] / D[j]
        for p in range(Rp[q], Rp[q + 1]):
            acc -= Rx[p] * w[Ri[p]]
        w[j] = acc
    for i in range(n):
        out[perm[i]] = z0[perm[i]] - w[i]
    return out


# ------------------------------------------------------------------- border operations (compiled)
# MT: static mesh arrays (NetMesh); BT: the base (NetBase); DT: the border and the active set (NetBorder).


@inner
def _set_slot(DT, ktype, kid, k):
    """Record k (−1: none) as the slot of key (ktype, kid)."""
    if ktype == 0:
        DT.dslot[kid] = k
    elif ktype == 1:
        DT.rslot[kid] = k
    else:
        DT.pslot[kid] = k

@inner
def _append(BT, DT, ktype, kid, e_col, d_col, rhs):
    """New border slot: base column E (``e_col`` = indices, values, count: ne entries over X), D
    entries (``d_col`` = slots, values, count) over slots ≤ it.

    Its Schur column is D − Eᵀ A0⁻¹ E_k = D − W_jᵀ D0⁻¹ W_k with W = (I + L)⁻¹ Pᵀ E (sparse;
    stored transposed, n0 × slots, so that the entries of all slots at one index are contiguous)."""
    cnt, key_type, key_id = DT.cnt, DT.key_type, DT.key_id
    S, W, Ez0, bb, E_idx, E_val, E_n = DT.S, DT.W, DT.Ez0, DT.bb, DT.E_idx, DT.E_val, DT.E_n
    W_nz, W_cnt, W_val = DT.W_nz, DT.W_cnt, DT.W_val
    z0, D0 = BT.z0, BT.D0
    e_idx, e_val, ne = e_col
    dj, dv, nd = d_col
    k = cnt[BORDER]
    key_type[k] = ktype
    key_id[k] = kid
    sf.add_slot(DT.SI, k)
    _set_slot(DT, ktype, kid, k)
    E_n[k] = ne
    for t in range(ne):
        E_idx[k, t] = e_idx[t]
        E_val[k, t] = e_val[t]
    n0 = z0.size
    m = 0
    nzk = W_nz[k]
    if n0 > 0 and ne > 0:
        w = BT.w                              # zero outside calls
        m = _forward_sparse(BT, e_idx, e_val, ne, w, nzk)
        for q in range(m):
            i = nzk[q]
            W[i, k] = w[i]
            W_val[k, q] = w[i]
            w[i] = 0.0
    W_cnt[k] = m
    col = np.zeros(k + 1)
    for t in range(nd):
        col[dj[t]] += dv[t]
    for q in range(m):
        i = nzk[q]
        wi = W[i]
        f = wi[k] / D0[i]
        for j in range(k + 1):
            col[j] -= wi[j] * f
    ez = 0.0
    for t in range(ne):
        ez += e_val[t] * z0[e_idx[t]]
    for j in range(k + 1):
        S[j, k] = col[j]
        S[k, j] = col[j]
    Ez0[k] = ez
    bb[k] = rhs
    cnt[BORDER] = k + 1


@inner
def _delete(DT, k):
    """Remove border slot k (the last slot moves into it)."""
    cnt, key_type, key_id = DT.cnt, DT.key_type, DT.key_id
    S, W, Ez0, bb, E_idx, E_val, E_n = DT.S, DT.W, DT.Ez0, DT.bb, DT.E_idx, DT.E_val, DT.E_n
    W_nz, W_cnt, W_val = DT.W_nz, DT.W_cnt, DT.W_val
    last = cnt[BORDER] - 1
    _set_slot(DT, key_type[k], key_id[k], -1)
    sf.changed(DT.SI, cnt[SCHUR:], k)       # slot k leaves, the last slot moves into it
    sf.changed(DT.SI, cnt[SCHUR:], last)
    if k != last:
        for j in range(last + 1):
            S[k, j] = S[last, j]
        for j in range(last + 1):
            S[j, k] = S[j, last]
        S[k, k] = S[last, last]
        for q in range(W_cnt[k]):
            W[W_nz[k, q], k] = 0.0
        for q in range(W_cnt[last]):
            i = W_nz[last, q]
            W[i, k] = W[i, last]
            W_nz[k, q] = i
            W_val[k, q] = W_val[last, q]
        W_cnt[k] = W_cnt[last]
        Ez0[k] = Ez0[last]
        bb[k] = bb[last]
        E_n[k] = E_n[last]
        for q in range(E_idx.shape[1]):     # loops, not slices: see _last_first
            E_idx[k, q] = E_idx[last, q]
            E_val[k, q] = E_val[last, q]
        key_type[k] = key_type[last]
        key_id[k] = key_id[last]
        _set_slot(DT, key_type[k], key_id[k], k)
    for q in range(W_cnt[last]):
        W[W_nz[last, q], last] = 0.0
    W_cnt[last] = 0
    cnt[BORDER] = last


@inner
def _chain_neighbours(in_set, n, lo, hi):
    """The nodes of the network's chain next to node n on its bundle (nodes lo..hi−1), −1: none."""
    left = n - 1
    while left >= lo and not in_set[left]:
        left -= 1
    if left < lo:
        left = -1
    right = n + 1
    while right < hi and not in_set[right]:
        right += 1
    if right >= hi:
        right = -1
    return left, right


@inner
def _base_cross_term(MT, BT, n, gsb):
    """Cross term of a deviation at node n: its row of the base Laplacian (over X; prescribed
    groups go to the right-hand side), empty if n is not a base node. (e_idx, e_val, ne, rhs)."""
    node_s = MT.node_s
    node_xi, node_v, node_group = BT.node_xi, BT.node_v, BT.node_group
    e_idx = np.empty(4, np.int64)
    e_val = np.empty(4)
    ne = 0
    rhs = 0.0
    if not BT.is_base[n]:
        return e_idx, e_val, ne, rhs
    for side in range(2):
        nb_ = BT.left_base[n] if side == 0 else BT.right_base[n]
        if nb_ < 0 or node_group[nb_] == node_group[n]:
            continue
        k_ = gsb / abs(node_s[n] - node_s[nb_])
        for t in range(2):
            node = n if t == 0 else nb_
            cf = k_ if t == 0 else -k_
            if node_xi[node] >= 0:
                e_idx[ne] = node_xi[node]
                e_val[ne] = cf
                ne += 1
            else:
                rhs -= cf * node_v[node]
    return e_idx, e_val, ne, rhs


@inner
def _add_deviation(MT, BT, DT, kappa, n):
    """Give node n a deviation unknown δ_n (V̇_n = b(n) + δ_n)."""
    bundle_start, node_s, node_bundle = MT.bundle_start, MT.node_s, MT.node_bundle
    inc_start, inc_row, inc_coef, gs = MT.inc_start, MT.inc_row, MT.inc_coef, MT.gs
    cnt, dslot, rslot, S = DT.cnt, DT.dslot, DT.rslot, DT.S
    in_set, delta_count, dnodes, dbund = DT.in_set, DT.delta_count, DT.dnodes, DT.dbund
    b = node_bundle[n]
    lo, hi = bundle_start[b], bundle_start[b + 1]
    gsb = gs[b]
    left, right = _chain_neighbours(in_set, n, lo, hi)
    m = 3 + inc_start[n + 1] - inc_start[n]
    dj = np.empty(m, np.int64)
    dv = np.empty(m)
    nd = 0
    diag = 0.0
    new = not in_set[n]
    if new and left >= 0 and right >= 0:
        # n splits the chain element left–right: that spring leaves the deviation energy
        k_lr = gsb / (node_s[right] - node_s[left])
        dl, dr = dslot[left], dslot[right]
        if dl >= 0:
            S[dl, dl] -= k_lr
            sf.changed(DT.SI, cnt[SCHUR:], dl)
        if dr >= 0:
            S[dr, dr] -= k_lr
            sf.changed(DT.SI, cnt[SCHUR:], dr)
        if dl >= 0 and dr >= 0:
            S[dl, dr] += k_lr
            S[dr, dl] += k_lr
    for side in range(2):
        nb_ = left if side == 0 else right
        if nb_ < 0:
            continue
        k_ = gsb / abs(node_s[n] - node_s[nb_])
        diag += k_
        j = dslot[nb_]
        if j >= 0:
            if new:
                S[j, j] += k_      # new spring n–neighbour (a node of the chain already had it)
                sf.changed(DT.SI, cnt[SCHUR:], j)
            dj[nd] = j
            dv[nd] = -k_
            nd += 1
    if not new:
        # multipliers of border rows at n were written with V̇_n = b(n): add their δ_n term
        for q in range(inc_start[n], inc_start[n + 1]):
            j = rslot[inc_row[q]]
            if j >= 0:
                dj[nd] = j
                dv[nd] = kappa * inc_coef[q]
                nd += 1
    e_idx, e_val, ne, rhs = _base_cross_term(MT, BT, n, gsb)
    dj[nd] = cnt[BORDER]
    dv[nd] = diag
    nd += 1
    _append(BT, DT, 0, n, (e_idx, e_val, ne), (dj, dv, nd), rhs)
    dnodes[cnt[DEV_NODES]] = n
    cnt[DEV_NODES] += 1
    in_set[n] = True
    if delta_count[b] == 0:
        dbund[cnt[DEV_BUNDLES]] = b
        cnt[DEV_BUNDLES] += 1
    delta_count[b] += 1


@inner
def _constraint(BT, DT, kappa, ktype, kid, n_a, c_a, n_b, c_b, rate):
    """Multiplier of the constraint c_a V̇_a (+ c_b V̇_b) + rate = 0 (n_b < 0: one node), scaled by κ."""
    i0, w0, i1, w1, c = BT.i0, BT.w0, BT.i1, BT.w1, BT.c
    dslot = DT.dslot
    e_idx = np.empty(4, np.int64)
    e_val = np.empty(4)
    dj = np.empty(2, np.int64)
    dv = np.empty(2)
    ne = 0
    nd = 0
    rhs = -rate
    for t in range(2):
        n = n_a if t == 0 else n_b
        cf = c_a if t == 0 else c_b
        if n < 0:
            continue
        if i0[n] >= 0:
            e_idx[ne] = i0[n]
            e_val[ne] = kappa * cf * w0[n]
            ne += 1
        if i1[n] >= 0:
            e_idx[ne] = i1[n]
            e_val[ne] = kappa * cf * w1[n]
            ne += 1
        rhs -= cf * c[n]
        if dslot[n] >= 0:
            dj[nd] = dslot[n]
            dv[nd] = kappa * cf
            nd += 1
    _append(BT, DT, ktype, kid, (e_idx, e_val, ne), (dj, dv, nd), kappa * rhs)


@inner
def _row_constraint(MT, BT, DT, kappa, r):
    con_node, con_coef, con_rate = MT.con_node, MT.con_coef, MT.con_rate
    in_set = DT.in_set
    for t in range(2):
        n = con_node[r, t]
        if n >= 0 and not in_set[n]:
            _add_deviation(MT, BT, DT, kappa, n)
    _constraint(BT, DT, kappa, 1, r, con_node[r, 0], con_coef[r, 0], con_node[r, 1], con_coef[r, 1],
                con_rate[r])


@inner
def _pin_check(MT, BT, DT, kappa, b):
    """A bundle with no active row but with nodes in the network is held in place (rate 0)."""
    bundle_start = MT.bundle_start
    has_base = BT.has_base
    pslot, in_set, delta_count, bundle_rows = DT.pslot, DT.in_set, DT.delta_count, DT.bundle_rows
    need = bundle_rows[b] == 0 and (delta_count[b] > 0 or has_base[b])
    if need and pslot[b] < 0:
        n0 = bundle_start[b]
        while not in_set[n0]:
            n0 += 1
        _constraint(BT, DT, kappa, 2, b, n0, 1.0, -1, 0.0, 0.0)
    elif not need and pslot[b] >= 0:
        _delete(DT, pslot[b])


@inner(inline=True)
def _break_group(MT, BT, DT, kappa, g, released):
    """A row of group g is released: its nodes get deviations and its other rows multipliers.

    A free group keeps one node on its unknown X_g (else X_g would be redundant); a prescribed
    group has no unknown, so all its nodes deviate.
    """
    node_xi, gn, gn_start, gr, gr_start = BT.node_xi, BT.gn, BT.gn_start, BT.gr, BT.gr_start
    dslot, is_active, row_group = DT.dslot, DT.is_active, DT.row_group
    lo, hi = gn_start[g], gn_start[g + 1]
    keep = gn[lo] if node_xi[gn[lo]] >= 0 else -1
    for q in range(lo, hi):
        n = gn[q]
        if n != keep and dslot[n] < 0:
            _add_deviation(MT, BT, DT, kappa, n)
    for q in range(gr_start[g], gr_start[g + 1]):
        r = gr[q]
        row_group[r] = -1
        if r != released and is_active[r]:
            _row_constraint(MT, BT, DT, kappa, r)


@inner
def _count(MT, DT, c, sign):
    con_node, row_bundles = MT.con_node, MT.row_bundles
    node_rows, bundle_rows = DT.node_rows, DT.bundle_rows
    for t in range(2):
        n = con_node[c, t]
        if n >= 0:
            node_rows[n] += sign
    b0, b1 = row_bundles[c, 0], row_bundles[c, 1]
    bundle_rows[b0] += sign
    if b1 >= 0 and b1 != b0:
        bundle_rows[b1] += sign
    else:
        b1 = -1
    return b0, b1


@kernel
def slots_needed(BT, DT, c, activate):
    """Upper bound of the border slots an activation/release of row c adds."""
    if activate:
        return 5
    g = DT.row_group[c]
    if g < 0:
        return 2
    gn_start, gr_start = BT.gn_start, BT.gr_start
    return 2 + gn_start[g + 1] - gn_start[g] + gr_start[g + 1] - gr_start[g]


@kernel
def activate_row(MT, BT, DT, kappa, c, border):
    """Make row c active; ``border`` False: update the active set only (a refactorisation follows)."""
    cnt, is_active, act, act_pos = DT.cnt, DT.is_active, DT.act, DT.act_pos
    act_pos[c] = cnt[N_ACTIVE]
    act[cnt[N_ACTIVE]] = c
    cnt[N_ACTIVE] += 1
    is_active[c] = True
    b0, b1 = _count(MT, DT, c, 1)
    if border:
        _row_constraint(MT, BT, DT, kappa, c)
        _pin_check(MT, BT, DT, kappa, b0)
        if b1 >= 0:
            _pin_check(MT, BT, DT, kappa, b1)


@inner(inline=True)
def release_row(MT, BT, DT, kappa, c, border):
    """Make row c inactive; ``border`` False: update the active set only (a refactorisation follows)."""
    cnt, rslot, is_active, act, act_pos, row_group = DT.cnt, DT.rslot, DT.is_active, DT.act, DT.act_pos, DT.row_group
    i, last = act_pos[c], cnt[N_ACTIVE] - 1
    moved = act[last]
    act[i] = moved
    act_pos[moved] = i
    cnt[N_ACTIVE] = last
    is_active[c] = False
    b0, b1 = _count(MT, DT, c, -1)
    if not border:
        return
    g = row_group[c]
    if g >= 0:
        _break_group(MT, BT, DT, kappa, g, c)
        row_group[c] = -1
    else:
        _delete(DT, rslot[c])
    _pin_check(MT, BT, DT, kappa, b0)
    if b1 >= 0:
        _pin_check(MT, BT, DT, kappa, b1)


@inner
def solve_border(BT, DT):
    """Rates of the current problem: border values y (the Schur solve, :func:`._schur_factor.solve`; the
    deviations go to dval) and the base unknowns X = z0 − A0⁻¹ E y (one back solve:
    (I + L)⁻¹ Pᵀ E y = Σ y_j W_j). False: singular Schur complement."""
    z0, work = BT.z0, BT.work
    cnt, dslot, Ez0, bb = DT.cnt, DT.dslot, DT.Ez0, DT.bb
    dval, dnodes, X, W_nz, W_cnt, W_val = DT.dval, DT.dnodes, DT.X, DT.W_nz, DT.W_cnt, DT.W_val
    k = cnt[BORDER]
    if k == 0:
        for i in range(z0.size):
            X[i] = z0[i]
        return True
    y = bb[:k] - Ez0[:k]
    if not sf.solve(DT.S, DT.SL, DT.SV, DT.SI, cnt[SCHUR:], k, y):
        return False
    work[:] = 0.0
    for j in range(k):
        yj = y[j]
        nzj, vj = W_nz[j], W_val[j]
        for q in range(W_cnt[j]):
            work[nzj[q]] += yj * vj[q]
    if z0.size:
        _back_solve(BT, work, z0, X)
    for t in range(cnt[DEV_NODES]):
        n = dnodes[t]
        dval[n] = y[dslot[n]]
    return True


@inner
def node_rates_subset(DT, sub_base, sub_nodes, sub_start, sub_s, in_sub, out):
    """V̇ over a node subset that holds every node of the chains (``in_sub``): base values
    (``sub_base``: i0, w0, i1, w1, c gathered on the subset) plus the deviations of the bundles
    that have some, interpolated between their chain nodes (constant beyond the end ones);
    ``sub_start``: the subset's range of each bundle."""
    i0, w0, i1, w1, c = sub_base
    _node_rates_sub(i0, w0, i1, w1, c, DT.X, out)
    cnt, dval, dbund = DT.cnt, DT.dval, DT.dbund
    for t in range(cnt[DEV_BUNDLES]):
        b = dbund[t]
        lo, hi = sub_start[b], sub_start[b + 1]
        prev = -1
        dprev = 0.0
        for k in range(lo, hi):
            if not in_sub[k]:
                continue
            dk = dval[sub_nodes[k]]
            for m in range(prev + 1 if prev >= 0 else lo, k):
                if prev >= 0:
                    w = (sub_s[m] - sub_s[prev]) / (sub_s[k] - sub_s[prev])
                    out[m] += (1.0 - w) * dprev + w * dk
                else:
                    out[m] += dk
            out[k] += dk
            prev = k
            dprev = dk
        if prev >= 0:
            for m in range(prev + 1, hi):
                out[m] += dprev
    return out


def net_mesh(mesh, gs) -> NetMesh:
    """The static arrays of a contact mesh as :class:`NetMesh` (with the node → rows incidence)."""
    nc, nn = mesh.n_constraints, mesh.n_nodes
    cn = mesh.con_node
    row_bundles = np.stack([mesh.node_bundle[cn[:, 0]],
                            np.where(cn[:, 1] >= 0, mesh.node_bundle[np.maximum(cn[:, 1], 0)], -1)], 1)
    rr = np.repeat(np.arange(nc), 2)
    nodes = cn.ravel()
    ok = nodes >= 0
    order = np.argsort(nodes[ok], kind="stable")
    inc_row = rr[ok][order]
    inc_coef = mesh.con_coef.ravel()[ok][order]
    inc_start = np.searchsorted(nodes[ok][order], np.arange(nn + 1))
    return NetMesh(mesh.bundle_start, mesh.node_s, mesh.node_bundle, cn, mesh.con_coef, mesh.con_rate, inc_start,
                   inc_row, inc_coef, np.asarray(gs, float), row_bundles, mesh.con_kind == TOP)


# ---------------------------------------------------------------------------------- network
class ShearNetwork:
    """Active set and the updated factorisation of the shear-model rate problem.

    The base is built here (Python, at each refactorisation); the border operations, the solve
    and the rates are compiled (above) and driven by :func:`smcflow.compaction._network_path.run`.
    """

    def __init__(self, mesh, gs, capacity=128):
        self.mesh = mesh
        self.gs = np.asarray(gs, float)
        nc, nn, nb = mesh.n_constraints, mesh.n_nodes, mesh.n_bundles
        self.nc, self.nn, self.nb = nc, nn, nb
        self.blen = np.array([mesh.node_s[mesh.bundle_start[b + 1] - 1] for b in range(nb)])
        self.blen[self.blen <= 0] = 1.0
        self.sigma = self.blen / self.gs
        self.kappa = float(np.median(self.gs / self.blen))   # scale of the constraint rows
        self.refactor_count = 0
        self.factor_seconds = 0.0
        self.MT = net_mesh(mesh, self.gs)
        self.cnt = np.zeros(N_BORDER_COUNTERS, np.int64)
        self.is_active = np.zeros(nc, np.bool_)
        self.node_rows = np.zeros(nn, np.int64)
        self.bundle_rows = np.zeros(nb, np.int64)
        self.act = np.zeros(nc, np.int64)
        self.act_pos = np.zeros(nc, np.int64)
        self.row_group = -np.ones(nc, np.int64)
        self.capacity = int(capacity)
        self.pos = -np.ones(nn, np.int64)                      # scratch of the force-rate kernel
        self.refactor()

    # ------------------------------------------------------------------ base
    def refactor(self):
        """Rebuild the base network from the current active set and factorise it (QDLDL with AMD,
        or nested dissection from _ldl.NESTED_MIN_UNKNOWNS unknowns on: :func:`._ldl.factor`)."""
        t0 = time.perf_counter()
        m = self.mesh
        nn, nc, nb = self.nn, self.nc, self.nb
        act = np.flatnonzero(self.is_active)
        is_base = self.node_rows > 0
        base = np.flatnonzero(is_base)
        (ok, node_group, lab, ng, gx, gval, n0, rhs, Kp, Ki, Kx) = _base_network(
            base, act, m.con_node, m.con_coef, m.con_kind == CONTACT, m.node_bundle, m.node_s, self.gs)
        if not ok:
            raise ConvergenceError("a crossing is crushed between the platens (a group of tied nodes "
                                   "touches both); the target is beyond the reachable compaction")
        self.n0 = n0
        if n0:
            K0 = sp.csc_matrix((Kx, Ki, Kp), shape=(n0, n0))
            L, D, perm = _ldl.factor(K0)
            Lp, Li, Lx = L.indptr.astype(np.int64), L.indices.astype(np.int32), L.data.astype(float)
            perm = np.asarray(perm, np.int64)
            self.nnz_factor = int(Lx.size)
        else:
            Lp, Li, Lx, D, perm = (np.zeros(1, np.int64), np.zeros(0, np.int32), np.zeros(0), np.zeros(0),
                                   np.zeros(0, np.int64))
            self.nnz_factor = 0
        pinv = np.empty(n0, np.int64)
        pinv[perm] = np.arange(n0)
        parent = _etree(Lp, Li)
        factors = (Lp, Li, Lx, *_last_first(Lp, Li, Lx), np.asarray(D, float), perm, pinv, parent, np.zeros(n0),
                   np.zeros(n0, np.int64), np.zeros(1, np.int64), np.zeros(n0))
        node_xi = -np.ones(nn, np.int64)
        node_v = np.zeros(nn)
        node_xi[base] = gx[lab]
        node_v[base] = gval[lab]
        (i0, w0, i1, w1, c, left_base, right_base) = _base_values(m.bundle_start, m.node_s, is_base, node_xi,
                                                                  node_v)
        # groups: their nodes and base rows (for breaking a group when one of its rows is released)
        o = np.argsort(lab, kind="stable")
        gn, gn_start = base[o], np.searchsorted(lab[o], np.arange(ng + 1))
        self.row_group[:] = -1
        ag = node_group[m.con_node[act, 0]]
        self.row_group[act] = ag
        o = np.argsort(ag, kind="stable")
        gr, gr_start = act[o], np.searchsorted(ag[o], np.arange(ng + 1))
        has_base = np.zeros(nb, np.bool_)
        has_base[m.node_bundle[base]] = True
        BT = NetBase(node_xi, node_v, i0, w0, i1, w1, c, left_base, right_base, is_base, node_group, gn,
                     gn_start, gr, gr_start, has_base, np.zeros(n0), *factors)
        # also on an empty base (the first one): the solves' kernels then compile with the network,
        # while the event loop compiles aside (warm.compiled_aside), not at the first refactorisation
        w = np.zeros(n0)
        _forward_sparse(BT, np.arange(n0, dtype=np.int64), rhs, n0, w, np.empty(n0, np.int32))
        _back_solve(BT, w, np.zeros(n0), BT.z0)
        BT.z0[:] *= -1.0
        self.BT = BT
        # empty border
        cap = self.capacity
        W, W_nz, W_val = self._solved_columns(n0)
        self.cnt[BORDER] = self.cnt[DEV_NODES] = self.cnt[DEV_BUNDLES] = 0
        self.cnt[SCHUR:] = 0
        SL, SV, SI = sf.arrays(cap)
        self.DT = NetBorder(
            cnt=self.cnt, key_type=np.zeros(cap, np.int64), key_id=np.zeros(cap, np.int64),
            dslot=-np.ones(nn, np.int64), rslot=-np.ones(nc, np.int64), pslot=-np.ones(nb, np.int64),
            S=np.zeros((cap, cap)), SL=SL, SV=SV, SI=SI, W=W, Ez0=np.zeros(cap), bb=np.zeros(cap),
            E_idx=np.zeros((cap, 4), np.int64), E_val=np.zeros((cap, 4)), E_n=np.zeros(cap, np.int64),
            in_set=is_base.copy(), dval=np.zeros(nn),
            delta_count=np.zeros(nb, np.int64), dnodes=np.zeros(nn, np.int64), dbund=np.zeros(nb, np.int64),
            node_rows=self.node_rows, bundle_rows=self.bundle_rows, is_active=self.is_active, act=self.act,
            act_pos=self.act_pos, row_group=self.row_group, X=np.zeros(n0), W_nz=W_nz,
            W_cnt=np.zeros(cap, np.int64), W_val=W_val)
        self.refactor_count += 1
        self.factor_seconds += time.perf_counter() - t0

    def _solved_columns(self, n0):
        """The arrays of the border's solved columns W for a base of n0 unknowns (capacity × n0, dense
        rows holding sparse entries): the last base's, their used entries cleared, if they fit."""
        cap, old = self.capacity, getattr(self, "DT", None)
        if old is not None and old.W.shape[1] == cap and old.W.shape[0] >= n0:
            _clear_columns(old.W, old.W_nz, old.W_cnt, int(self.cnt[BORDER]))
            return old.W, old.W_nz, old.W_val
        width = max(n0, int(1.25 * n0) + 16)
        W, W_nz = np.zeros((width, cap)), np.zeros((cap, width), np.int32)
        # nothing to clear: called so that the kernel compiles with the first base (as the solves above)
        _clear_columns(W, W_nz, np.zeros(cap, np.int64), 0)
        return W, W_nz, np.zeros((cap, width))

    def ensure_capacity(self, need):
        """Grow the border arrays so that ``need`` more slots fit."""
        k = int(self.cnt[BORDER])
        if k + need <= self.capacity:
            return
        cap = max(2 * self.capacity, k + need)
        # the arrays indexed by slot, and their slot axes; the first k slots are kept
        grown = {name: _grow(getattr(self.DT, name), k, cap, axes) for name, axes in _SLOT_AXES.items()}
        self.DT = self.DT._replace(**grown)
        self.capacity = cap

    # ------------------------------------------------------------------ active set (Python entry points)
    @property
    def in_set(self):
        """Nodes of the network's chains (base nodes and nodes with a deviation)."""
        return self.DT.in_set

    def active_rows(self):
        """The active rows (unsorted), O(active)."""
        return self.act[:self.cnt[N_ACTIVE]].copy()

    def activate(self, c):
        """Make row c active (the event loop does this in compiled code; used for a bonded start)."""
        self.ensure_capacity(int(slots_needed(self.BT, self.DT, c, True)))
        activate_row(self.MT, self.BT, self.DT, self.kappa, int(c), True)

    def sub_base(self, nodes):
        """Base interpolation arrays (i0, w0, i1, w1, c) gathered on a node subset."""
        B = self.BT
        return tuple(np.ascontiguousarray(a[nodes]) for a in (B.i0, B.w0, B.i1, B.w1, B.c))


#: the border arrays indexed by slot (NetBorder fields) and their slot axes
_SLOT_AXES = dict(key_type=(0,), key_id=(0,), S=(0, 1), SL=(0, 1), SV=(1,), SI=(1,), W=(1,), Ez0=(0,), bb=(0,),
                  E_idx=(0,), E_val=(0,), E_n=(0,), W_nz=(0,), W_cnt=(0,), W_val=(0,))


def _grow(a, k, cap, axes):
    """``a`` with its slot axes grown to ``cap``, its first k slots kept (the rest zero)."""
    shape = tuple(cap if ax in axes else n for ax, n in enumerate(a.shape))
    out = np.zeros(shape, a.dtype)
    keep = tuple(slice(0, k) if ax in axes else slice(None) for ax in range(a.ndim))
    out[keep] = a[keep]
    return out


@inner
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@kernel
def _base_network(base, act, con_node, con_coef, is_contact, node_bundle, node_s, gs):
    """The base network of an active set: groups of base nodes tied by active contacts (union–find),
    prescribed groups (0 under a bottom row, −1 under a top row; a floating component is held at its
    first group), the chain springs between consecutive base nodes of each bundle and the Laplacian
    K0 over the free groups (upper triangle, CSC, duplicates summed) with its right-hand side.

    Returns (ok, node_group, lab, ng, gx, gval, n0, rhs, Kp, Ki, Kx); ok is False if a group is
    prescribed to both platens (a crushed crossing)."""
    lab, ng, node_group = _groups(base, act, con_node, is_contact, node_bundle.size)
    ok, presc, gval = _prescribed(act, con_node, con_coef, is_contact, node_group, ng)
    gu, gw, k = _chain_springs(base, node_bundle, node_group, node_s, gs)
    _anchor_floating(gu, gw, presc, gval)
    gx = -np.ones(ng, np.int64)
    n0 = 0
    for g in range(ng):
        if not presc[g]:
            gx[g] = n0
            n0 += 1
    rhs, Kp, Ki, Kx = _laplacian(gu, gw, k, gx, gval, n0)
    return ok, node_group, lab, ng, gx, gval, n0, rhs, Kp, Ki, Kx


@kernel          # also called from Python (compaction.sampled)
def _groups(base, act, con_node, is_contact, nn):
    """Groups of base nodes tied by the active contacts (union–find): the label of each base node,
    the number of groups and the group of every node (−1 off the base)."""
    nbase = base.size
    pos = -np.ones(nn, np.int64)
    for i in range(nbase):
        pos[base[i]] = i
    uf = np.arange(nbase)
    for t in range(act.size):
        r = act[t]
        if is_contact[r]:
            a, b = _find(uf, pos[con_node[r, 0]]), _find(uf, pos[con_node[r, 1]])
            if a != b:
                uf[max(a, b)] = min(a, b)
    lab = -np.ones(nbase, np.int64)
    root_lab = -np.ones(nbase, np.int64)
    ng = 0
    for i in range(nbase):
        rt = _find(uf, i)
        if root_lab[rt] < 0:
            root_lab[rt] = ng
            ng += 1
        lab[i] = root_lab[rt]
    node_group = -np.ones(nn, np.int64)
    for i in range(nbase):
        node_group[base[i]] = lab[i]
    return lab, ng, node_group


@inner
def _prescribed(act, con_node, con_coef, is_contact, node_group, ng):
    """The groups under an active platen row and their rates (bottom: V̇ = 0; top: V̇ = −1, the
    platen's, dg/dτ = 0); ok is False if a group is under both platens."""
    presc = np.zeros(ng, np.bool_)
    gval = np.zeros(ng)
    ok = True
    for t in range(act.size):
        r = act[t]
        if not is_contact[r]:
            g = node_group[con_node[r, 0]]
            v = 0.0 if con_coef[r, 0] > 0 else -1.0
            if presc[g] and gval[g] != v:
                ok = False
            presc[g] = True
            gval[g] = v
    return ok, presc, gval


@kernel          # also called from Python (compaction.sampled)
def _chain_springs(base, node_bundle, node_group, node_s, gs):
    """The springs GS/l between consecutive base nodes of a bundle in different groups: their two
    groups and stiffness."""
    nbase = base.size
    ns = 0
    for i in range(nbase - 1):
        u, w = base[i], base[i + 1]
        if node_bundle[u] == node_bundle[w] and node_group[u] != node_group[w]:
            ns += 1
    gu = np.empty(ns, np.int64)
    gw = np.empty(ns, np.int64)
    k = np.empty(ns)
    t = 0
    for i in range(nbase - 1):
        u, w = base[i], base[i + 1]
        if node_bundle[u] == node_bundle[w] and node_group[u] != node_group[w]:
            gu[t] = node_group[u]
            gw[t] = node_group[w]
            k[t] = gs[node_bundle[u]] / (node_s[w] - node_s[u])
            t += 1
    return gu, gw, k


@kernel          # also called from Python (compaction.sampled)
def _anchor_floating(gu, gw, presc, gval):
    """A floating component (no prescribed group) is held in place at its first group (rate 0)."""
    ng = presc.size
    cf = np.arange(ng)
    for t in range(gu.size):
        a, b = _find(cf, gu[t]), _find(cf, gw[t])
        if a != b:
            cf[max(a, b)] = min(a, b)
    anchored = np.zeros(ng, np.bool_)
    for g in range(ng):
        if presc[g]:
            anchored[_find(cf, g)] = True
    for g in range(ng):
        rt = _find(cf, g)
        if not anchored[rt]:
            anchored[rt] = True
            presc[g] = True          # g is the component's first group
            gval[g] = 0.0


@kernel          # also called from Python (compaction.sampled)
def _laplacian(gu, gw, k, gx, gval, n0):
    """K0 over the free groups (``gx``: unknown index, −1 prescribed at ``gval``), upper triangle,
    CSC, per column j the rows i < j of the springs (duplicates summed) then the diagonal; and
    its right-hand side. (rhs, Kp, Ki, Kx)."""
    rhs = np.zeros(n0)
    diag = np.zeros(n0)
    ptr = np.zeros(n0 + 1, np.int64)
    for t in range(gu.size):
        xa, xb = gx[gu[t]], gx[gw[t]]
        if xa >= 0:
            diag[xa] += k[t]
            if xb < 0:
                rhs[xa] += k[t] * gval[gw[t]]
        if xb >= 0:
            diag[xb] += k[t]
            if xa < 0:
                rhs[xb] += k[t] * gval[gu[t]]
        if xa >= 0 and xb >= 0:
            ptr[max(xa, xb) + 1] += 1
    for j in range(n0):
        ptr[j + 1] += ptr[j]
    ri = np.empty(ptr[n0], np.int64)
    rv = np.empty(ptr[n0])
    fill = ptr[:n0].copy()
    for t in range(gu.size):
        xa, xb = gx[gu[t]], gx[gw[t]]
        if xa >= 0 and xb >= 0:
            j = max(xa, xb)
            ri[fill[j]] = min(xa, xb)
            rv[fill[j]] = -k[t]
            fill[j] += 1
    Kp = np.zeros(n0 + 1, np.int64)
    Ki = np.empty(ptr[n0] + n0, np.int64)
    Kx = np.empty(ptr[n0] + n0)
    q = 0
    for j in range(n0):
        lo, hi = ptr[j], ptr[j + 1]
        o = np.argsort(ri[lo:hi])
        last = -1
        for e in range(hi - lo):
            i = ri[lo + o[e]]
            if i == last:
                Kx[q - 1] += rv[lo + o[e]]
            else:
                Ki[q] = i
                Kx[q] = rv[lo + o[e]]
                q += 1
                last = i
        Ki[q] = j
        Kx[q] = diag[j]
        q += 1
        Kp[j + 1] = q
    return rhs, Kp, Ki[:q].copy(), Kx[:q].copy()


@kernel
def _clear_columns(W, W_nz, W_cnt, k):
    """Zero the entries of the first k slots (columns) of W listed in W_nz."""
    for j in range(k):
        for q in range(W_cnt[j]):
            W[W_nz[j, q], j] = 0.0


@kernel
def _last_first(Lp, Li, Lx):
    """The columns of a CSC matrix stored in reverse order (column j at position n − 1 − j)."""
    n = Lp.size - 1
    Rp = np.zeros(n + 1, np.int64)
    Ri = np.empty_like(Li)
    Rx = np.empty_like(Lx)
    for q in range(n):
        j = n - 1 - q
        lo, m = Lp[j], Lp[j + 1] - Lp[j]
        Rp[q + 1] = Rp[q] + m
        # element by element: an array assigned to a slice makes numba compile its shape check and
        # the check's formatted message (~2 s of the compile on an empty cache, once per process)
        for p in range(m):
            Ri[Rp[q] + p] = Li[lo + p]
            Rx[Rp[q] + p] = Lx[lo + p]
    return Rp, Ri, Rx


@kernel
def _etree(Lp, Li):
    """Elimination tree of a factor L (CSC, strictly lower): parent[j] = min{i : L[i, j] ≠ 0}, −1 at roots."""
    n = Lp.size - 1
    parent = -np.ones(n, np.int64)
    for j in range(n):
        for p in range(Lp[j], Lp[j + 1]):
            i = Li[p]
            if parent[j] < 0 or i < parent[j]:
                parent[j] = i
    return parent
