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
ordering). Between refactorisations an event is a bordered update, exactly:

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
D − W_jᵀ D0⁻¹ W_k; a solve is one dense k × k solve for the border values y and one back solve,
X = z0 − P (I + L)⁻ᵀ D0⁻¹ Σ y_j W_j. The force rates of all active rows follow from nodal
equilibrium by peeling the forest of active rows (a crossing's rows form a path to a platen).

The base is built in Python (:class:`ShearNetwork`, at each refactorisation); the border
operations and the solve are compiled, and run by the event loop of
:mod:`smcflow.compaction._network_path`. Verified against the contact-space solver and against
OSQP (tests).
"""
from __future__ import annotations

import time

import numpy as np
import qdldl
import scipy.sparse as sp
from numba import njit

from smcflow.compaction.mesh import CONTACT, TOP
from smcflow.errors import ConvergenceError


# ---------------------------------------------------------------------------------- kernels
@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
def _force_rates(act, con_node, con_coef, node_map, res_sub, lam_out, pos):
    """Force rates of the active rows from nodal equilibrium K V̇ = Cᵀ λ̇ (peeling the forest).

    ``res_sub``: (K V̇) over the node subset (``node_map``: node → position). ``pos``: scratch over
    the nodes, −1 on entry and on exit. Returns False if the rows of a node do not form a forest
    (redundant rows).
    """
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
    # incidence of the active rows per node
    cnt = np.zeros(nloc + 1, np.int64)
    for t in range(act.size):
        r = act[t]
        cnt[pos[con_node[r, 0]] + 1] += 1
        if con_node[r, 1] >= 0:
            cnt[pos[con_node[r, 1]] + 1] += 1
    for i in range(nloc):
        cnt[i + 1] += cnt[i]
    inc = np.empty(cnt[nloc], np.int64)
    fill = cnt[:-1].copy()
    for t in range(act.size):
        r = act[t]
        for j in range(2):
            n = con_node[r, j]
            if n >= 0:
                i = pos[n]
                inc[fill[i]] = t
                fill[i] += 1
    unres = np.empty(nloc, np.int64)
    for i in range(nloc):
        unres[i] = cnt[i + 1] - cnt[i]
    done = np.zeros(act.size, np.bool_)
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
        for q in range(cnt[i], cnt[i + 1]):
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
    ok = True
    if nres < act.size:
        # duplicate platen rows on one node (coincident crossings): the first carries the force
        for i in range(nloc):
            if unres[i] <= 1:
                continue
            for q in range(cnt[i], cnt[i + 1]):
                t = inc[q]
                if not done[t] and con_node[act[t], 1] >= 0:
                    ok = False
            if not ok:
                break
            first = True
            for q in range(cnt[i], cnt[i + 1]):
                t = inc[q]
                if not done[t]:
                    lam_out[t] = res[i] / con_coef[act[t], 0] if first else 0.0
                    first = False
                    done[t] = True
                    nres += 1
    for i in range(nloc):
        pos[nodes[i]] = -1
    return ok and nres == act.size


# ------------------------------------------------------------------- LDLᵀ solves (QDLDL factors)
# A0 = P (I + L) D (I + L)ᵀ Pᵀ, P[perm[i], i] = 1 (qdldl.Solver.factors); BT[17:28] = Lp, Li, Lx, D,
# perm, pinv, parent (elimination tree), work, mark, stamp, and a second work vector.

@njit(cache=True)
def _forward_sparse(BT, e_idx, e_val, ne, w, nz):
    """w = (I + L)⁻¹ Pᵀ e for a sparse e (``w`` zero on entry): only the columns of the reach of
    e in the elimination tree are visited. Writes their indices (sorted) to ``nz``, returns their count."""
    Lp, Li, Lx, pinv, parent, mark, stamp = BT[17], BT[18], BT[19], BT[22], BT[23], BT[25], BT[26]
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
    nz[:m].sort()
    for q in range(m):
        j = nz[q]
        x = w[j]
        if x != 0.0:
            for p in range(Lp[j], Lp[j + 1]):
                w[Li[p]] -= Lx[p] * x
    return m


@njit(cache=True)
def _back_solve(BT, w, z0, out):
    """out = z0 − P (I + L)⁻ᵀ D⁻¹ w (``w`` is overwritten)."""
    Lp, Li, Lx, D, perm = BT[17], BT[18], BT[19], BT[20], BT[21]
    n = D.size
    for j in range(n):
        w[j] /= D[j]
    for j in range(n - 1, -1, -1):
        acc = w[j]
        for p in range(Lp[j], Lp[j + 1]):
            acc -= Lx[p] * w[Li[p]]
        w[j] = acc
    for i in range(n):
        out[perm[i]] = z0[perm[i]] - w[i]
    return out


# ------------------------------------------------------------------- border operations (compiled)
# MT: static mesh arrays; BT: the base (refactorisation); DT: the border and the active set.
# DT[0] = cnt = [border size, deviation nodes, bundles with deviations, active rows].
# Slot keys: type 0 = deviation of node id, 1 = multiplier of row id, 2 = pin of bundle id.
# DT: 0 cnt, 1–2 key type/id per slot, 3–5 slot of a node's deviation / row's multiplier /
# bundle's pin (−1: none), 6 S, 7 W (n0 × slots), 8 Ez0, 9 bb, 10–12 E per slot (indices, values,
# count), 13 in_set, 14 dval, 15 deviations per bundle, 16 deviation nodes, 17 bundles with
# deviations, 18–19 active rows per node/bundle, 20 is_active, 21–22 active list and positions,
# 23 row_group, 24 X, 25–26 W's entries per slot (indices, count).


@njit(cache=True)
def _set_slot(DT, ktype, kid, k):
    """Record k (−1: none) as the slot of key (ktype, kid)."""
    if ktype == 0:
        DT[3][kid] = k
    elif ktype == 1:
        DT[4][kid] = k
    else:
        DT[5][kid] = k

@njit(cache=True)
def _append(MT, BT, DT, ktype, kid, e_idx, e_val, ne, dj, dv, nd, rhs):
    """New border slot: base column E (ne entries over X), D entries (dj, dv) over slots ≤ it.

    Its Schur column is D − Eᵀ A0⁻¹ E_k = D − W_jᵀ D0⁻¹ W_k with W = (I + L)⁻¹ Pᵀ E (sparse;
    stored transposed, n0 × slots, so that the entries of all slots at one index are contiguous)."""
    cnt, key_type, key_id = DT[:3]
    S, W, Ez0, bb, E_idx, E_val, E_n = DT[6:13]
    W_nz, W_cnt = DT[25], DT[26]
    z0, D0 = BT[16], BT[20]
    k = cnt[0]
    key_type[k] = ktype
    key_id[k] = kid
    _set_slot(DT, ktype, kid, k)
    E_n[k] = ne
    for t in range(ne):
        E_idx[k, t] = e_idx[t]
        E_val[k, t] = e_val[t]
    n0 = z0.size
    m = 0
    nzk = W_nz[k]
    if n0 > 0 and ne > 0:
        w = BT[27]                              # zero outside calls
        m = _forward_sparse(BT, e_idx, e_val, ne, w, nzk)
        for q in range(m):
            i = nzk[q]
            W[i, k] = w[i]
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
    cnt[0] = k + 1


@njit(cache=True)
def _delete(DT, k):
    """Remove border slot k (the last slot moves into it)."""
    cnt, key_type, key_id = DT[:3]
    S, W, Ez0, bb, E_idx, E_val, E_n = DT[6:13]
    W_nz, W_cnt = DT[25], DT[26]
    last = cnt[0] - 1
    _set_slot(DT, key_type[k], key_id[k], -1)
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
        W_cnt[k] = W_cnt[last]
        Ez0[k] = Ez0[last]
        bb[k] = bb[last]
        E_n[k] = E_n[last]
        E_idx[k, :] = E_idx[last, :]
        E_val[k, :] = E_val[last, :]
        key_type[k] = key_type[last]
        key_id[k] = key_id[last]
        _set_slot(DT, key_type[k], key_id[k], k)
    for q in range(W_cnt[last]):
        W[W_nz[last, q], last] = 0.0
    W_cnt[last] = 0
    cnt[0] = last


@njit(cache=True)
def _add_deviation(MT, BT, DT, kappa, n):
    """Give node n a deviation unknown δ_n (V̇_n = b(n) + δ_n)."""
    bundle_start, node_s, node_bundle = MT[0], MT[1], MT[2]
    inc_start, inc_row, inc_coef, gs = MT[6], MT[7], MT[8], MT[9]
    node_xi, node_v, left_base, right_base, is_base, node_group = BT[0], BT[1], BT[7], BT[8], BT[9], BT[10]
    cnt, dslot, rslot, S = DT[0], DT[3], DT[4], DT[6]
    in_set, delta_count, dnodes, dbund = DT[13], DT[15], DT[16], DT[17]
    b = node_bundle[n]
    lo, hi = bundle_start[b], bundle_start[b + 1]
    gsb = gs[b]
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
        if dr >= 0:
            S[dr, dr] -= k_lr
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
    # cross term of a base node: its row of the base Laplacian (over X; prescribed → rhs)
    e_idx = np.empty(4, np.int64)
    e_val = np.empty(4)
    ne = 0
    rhs = 0.0
    if is_base[n]:
        for side in range(2):
            nb_ = left_base[n] if side == 0 else right_base[n]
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
    dj[nd] = cnt[0]
    dv[nd] = diag
    nd += 1
    _append(MT, BT, DT, 0, n, e_idx, e_val, ne, dj, dv, nd, rhs)
    dnodes[cnt[1]] = n
    cnt[1] += 1
    in_set[n] = True
    if delta_count[b] == 0:
        dbund[cnt[2]] = b
        cnt[2] += 1
    delta_count[b] += 1


@njit(cache=True)
def _constraint(MT, BT, DT, kappa, ktype, kid, n_a, c_a, n_b, c_b, rate):
    """Multiplier of the constraint c_a V̇_a (+ c_b V̇_b) + rate = 0 (n_b < 0: one node), scaled by κ."""
    i0, w0, i1, w1, c = BT[2], BT[3], BT[4], BT[5], BT[6]
    dslot = DT[3]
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
    _append(MT, BT, DT, ktype, kid, e_idx, e_val, ne, dj, dv, nd, kappa * rhs)


@njit(cache=True)
def _row_constraint(MT, BT, DT, kappa, r):
    con_node, con_coef, con_rate = MT[3], MT[4], MT[5]
    in_set = DT[13]
    for t in range(2):
        n = con_node[r, t]
        if n >= 0 and not in_set[n]:
            _add_deviation(MT, BT, DT, kappa, n)
    _constraint(MT, BT, DT, kappa, 1, r, con_node[r, 0], con_coef[r, 0], con_node[r, 1], con_coef[r, 1],
                con_rate[r])


@njit(cache=True)
def _pin_check(MT, BT, DT, kappa, b):
    """A bundle with no active row but with nodes in the network is held in place (rate 0)."""
    bundle_start = MT[0]
    has_base = BT[15]
    pslot, in_set, delta_count, bundle_rows = DT[5], DT[13], DT[15], DT[19]
    need = bundle_rows[b] == 0 and (delta_count[b] > 0 or has_base[b])
    if need and pslot[b] < 0:
        n0 = bundle_start[b]
        while not in_set[n0]:
            n0 += 1
        _constraint(MT, BT, DT, kappa, 2, b, n0, 1.0, -1, 0.0, 0.0)
    elif not need and pslot[b] >= 0:
        _delete(DT, pslot[b])


@njit(cache=True)
def _break_group(MT, BT, DT, kappa, g, released):
    """A row of group g is released: its nodes get deviations and its other rows multipliers.

    A free group keeps one node on its unknown X_g (else X_g would be redundant); a prescribed
    group has no unknown, so all its nodes deviate.
    """
    node_xi, gn, gn_start, gr, gr_start = BT[0], BT[11], BT[12], BT[13], BT[14]
    dslot, is_active, row_group = DT[3], DT[20], DT[23]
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


@njit(cache=True)
def _count(MT, DT, c, sign):
    con_node, row_bundles = MT[3], MT[10]
    node_rows, bundle_rows = DT[18], DT[19]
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


@njit(cache=True)
def slots_needed(BT, DT, c, activate):
    """Upper bound of the border slots an activation/release of row c adds."""
    if activate:
        return 5
    g = DT[23][c]
    if g < 0:
        return 2
    gn_start, gr_start = BT[12], BT[14]
    return 2 + gn_start[g + 1] - gn_start[g] + gr_start[g + 1] - gr_start[g]


@njit(cache=True)
def activate_row(MT, BT, DT, kappa, c, border):
    """Make row c active; ``border`` False: update the active set only (a refactorisation follows)."""
    cnt, is_active, act, act_pos = DT[0], DT[20], DT[21], DT[22]
    act_pos[c] = cnt[3]
    act[cnt[3]] = c
    cnt[3] += 1
    is_active[c] = True
    b0, b1 = _count(MT, DT, c, 1)
    if border:
        _row_constraint(MT, BT, DT, kappa, c)
        _pin_check(MT, BT, DT, kappa, b0)
        if b1 >= 0:
            _pin_check(MT, BT, DT, kappa, b1)


@njit(cache=True)
def release_row(MT, BT, DT, kappa, c, border):
    """Make row c inactive; ``border`` False: update the active set only (a refactorisation follows)."""
    cnt, rslot, is_active, act, act_pos, row_group = DT[0], DT[4], DT[20], DT[21], DT[22], DT[23]
    i, last = act_pos[c], cnt[3] - 1
    moved = act[last]
    act[i] = moved
    act_pos[moved] = i
    cnt[3] = last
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


@njit(cache=True)
def solve_border(BT, DT):
    """Rates of the current problem: border values y (dense Schur solve; the deviations go to dval)
    and the base unknowns X = z0 − A0⁻¹ E y (one back solve: (I + L)⁻¹ Pᵀ E y = Σ y_j W_j). False:
    singular Schur complement."""
    z0, work = BT[16], BT[24]
    cnt, dslot, S, W, Ez0, bb = DT[0], DT[3], DT[6], DT[7], DT[8], DT[9]
    dval, dnodes, X, W_nz, W_cnt = DT[14], DT[16], DT[24], DT[25], DT[26]
    k = cnt[0]
    if k == 0:
        X[:] = z0
        return True
    try:
        y = np.linalg.solve(S[:k, :k], bb[:k] - Ez0[:k])
    except Exception:
        return False
    work[:] = 0.0
    for j in range(k):
        yj = y[j]
        for q in range(W_cnt[j]):
            i = W_nz[j, q]
            work[i] += yj * W[i, j]
    if z0.size:
        _back_solve(BT, work, z0, X)
    for t in range(cnt[1]):
        n = dnodes[t]
        dval[n] = y[dslot[n]]
    return True


@njit(cache=True)
def node_rates_subset(DT, sub_base, sub_nodes, sub_start, sub_s, in_sub, out):
    """V̇ over a node subset that holds every node of the chains (``in_sub``): base values
    (``sub_base``: i0, w0, i1, w1, c gathered on the subset) plus the deviations of the bundles
    that have some, interpolated between their chain nodes (constant beyond the end ones);
    ``sub_start``: the subset's range of each bundle."""
    i0, w0, i1, w1, c = sub_base
    _node_rates_sub(i0, w0, i1, w1, c, DT[24], out)
    cnt, dval, dbund = DT[0], DT[14], DT[17]
    for t in range(cnt[2]):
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
        row_bundles = np.stack([mesh.node_bundle[mesh.con_node[:, 0]],
                                np.where(mesh.con_node[:, 1] >= 0,
                                         mesh.node_bundle[np.maximum(mesh.con_node[:, 1], 0)], -1)], 1)
        # static incidence node -> rows
        cn = mesh.con_node
        rr = np.repeat(np.arange(nc), 2)
        nodes = cn.ravel()
        ok = nodes >= 0
        order = np.argsort(nodes[ok], kind="stable")
        inc_row = rr[ok][order]
        inc_coef = mesh.con_coef.ravel()[ok][order]
        inc_start = np.searchsorted(nodes[ok][order], np.arange(nn + 1))
        self.MT = (mesh.bundle_start, mesh.node_s, mesh.node_bundle, mesh.con_node, mesh.con_coef,
                   mesh.con_rate, inc_start, inc_row, inc_coef, self.gs, row_bundles,
                   mesh.con_kind == TOP)
        self.cnt = np.zeros(4, np.int64)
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
        """Rebuild the base network from the current active set and factorise it (QDLDL, AMD)."""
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
            L, D, perm = qdldl.Solver(K0, upper=True).factors()
            L = L.tocsc()
            Lp, Li, Lx = L.indptr.astype(np.int64), L.indices.astype(np.int64), L.data.astype(float)
            perm = np.asarray(perm, np.int64)
            self.nnz_factor = int(Lx.size)
        else:
            Lp, Li, Lx, D, perm = (np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0), np.zeros(0),
                                   np.zeros(0, np.int64))
            self.nnz_factor = 0
        pinv = np.empty(n0, np.int64)
        pinv[perm] = np.arange(n0)
        parent = _etree(Lp, Li)
        factors = (Lp, Li, Lx, np.asarray(D, float), perm, pinv, parent, np.zeros(n0), np.zeros(n0, np.int64),
                   np.zeros(1, np.int64), np.zeros(n0))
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
        BT = (node_xi, node_v, i0, w0, i1, w1, c, left_base, right_base, is_base, node_group, gn, gn_start,
              gr, gr_start, has_base, np.zeros(n0)) + factors
        if n0:
            w = np.zeros(n0)
            _forward_sparse(BT, np.arange(n0, dtype=np.int64), rhs, n0, w, np.empty(n0, np.int64))
            _back_solve(BT, w, np.zeros(n0), BT[16])
            BT[16][:] *= -1.0
        self.BT = BT
        # empty border; the solved columns W (capacity × n0, dense rows holding sparse entries) are
        # reused from one base to the next, their used entries cleared
        cap = self.capacity
        old = getattr(self, "DT", None)
        if old is not None and old[7].shape[1] == cap and old[7].shape[0] >= n0:
            W, W_nz = old[7], old[25]
            _clear_columns(W, W_nz, old[26], int(self.cnt[0]))
        else:
            width = max(n0, int(1.25 * n0) + 16)
            W, W_nz = np.zeros((width, cap)), np.zeros((cap, width), np.int64)
        self.cnt[:3] = 0
        self.DT = (self.cnt, np.zeros(cap, np.int64), np.zeros(cap, np.int64), -np.ones(nn, np.int64),
                   -np.ones(nc, np.int64), -np.ones(nb, np.int64), np.zeros((cap, cap)), W,
                   np.zeros(cap), np.zeros(cap), np.zeros((cap, 4), np.int64), np.zeros((cap, 4)),
                   np.zeros(cap, np.int64), is_base.copy(), np.zeros(nn), np.zeros(nb, np.int64),
                   np.zeros(nn, np.int64), np.zeros(nb, np.int64), self.node_rows, self.bundle_rows,
                   self.is_active, self.act, self.act_pos, self.row_group, np.zeros(n0), W_nz,
                   np.zeros(cap, np.int64))
        self.refactor_count += 1
        self.factor_seconds += time.perf_counter() - t0

    def ensure_capacity(self, need):
        """Grow the border arrays so that ``need`` more slots fit."""
        k = int(self.cnt[0])
        if k + need <= self.capacity:
            return
        cap = max(2 * self.capacity, k + need)
        D = list(self.DT)
        for i in (1, 2, 8, 9, 12):
            a = np.zeros(cap, D[i].dtype)
            a[:k] = D[i][:k]
            D[i] = a
        s = np.zeros((cap, cap))
        s[:k, :k] = D[6][:k, :k]
        D[6] = s
        z = np.zeros((D[7].shape[0], cap))
        z[:, :k] = D[7][:, :k]
        D[7] = z
        z = np.zeros((cap, D[25].shape[1]), np.int64)
        z[:k] = D[25][:k]
        D[25] = z
        a = np.zeros(cap, np.int64)
        a[:k] = D[26][:k]
        D[26] = a
        for i, dt in ((10, np.int64), (11, float)):
            a = np.zeros((cap, 4), dt)
            a[:k] = D[i][:k]
            D[i] = a
        self.DT = tuple(D)
        self.capacity = cap

    # ------------------------------------------------------------------ active set (Python entry points)
    @property
    def in_set(self):
        """Nodes of the network's chains (base nodes and nodes with a deviation)."""
        return self.DT[13]

    def active_rows(self):
        """The active rows (unsorted), O(active)."""
        return self.act[:self.cnt[3]].copy()

    def activate(self, c):
        """Make row c active (the event loop does this in compiled code; used for a bonded start)."""
        self.ensure_capacity(int(slots_needed(self.BT, self.DT, c, True)))
        activate_row(self.MT, self.BT, self.DT, self.kappa, int(c), True)

    def sub_base(self, nodes):
        """Base interpolation arrays (i0, w0, i1, w1, c) gathered on a node subset."""
        B = self.BT
        return tuple(np.ascontiguousarray(a[nodes]) for a in B[2:7])


@njit(cache=True)
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(cache=True)
def _base_network(base, act, con_node, con_coef, is_contact, node_bundle, node_s, gs):
    """The base network of an active set: groups of base nodes tied by active contacts (union–find),
    prescribed groups (0 under a bottom row, −1 under a top row; a floating component is held at its
    first group), the chain springs between consecutive base nodes of each bundle and the Laplacian
    K0 over the free groups (upper triangle, CSC, duplicates summed) with its right-hand side.

    Returns (ok, node_group, lab, ng, gx, gval, n0, rhs, Kp, Ki, Kx); ok is False if a group is
    prescribed to both platens (a crushed crossing)."""
    nn = node_bundle.size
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
    presc = np.zeros(ng, np.bool_)
    gval = np.zeros(ng)
    ok = True
    for t in range(act.size):
        r = act[t]
        if not is_contact[r]:
            g = node_group[con_node[r, 0]]
            v = 0.0 if con_coef[r, 0] > 0 else -1.0      # bottom: V̇ = 0; top: V̇ = −1 (dg/dτ = 0)
            if presc[g] and gval[g] != v:
                ok = False
            presc[g] = True
            gval[g] = v
    # chain springs between consecutive base nodes of a bundle (different groups)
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
    # floating components (no prescribed group): held in place at their first group (rate 0)
    cf = np.arange(ng)
    for t in range(ns):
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
    gx = -np.ones(ng, np.int64)
    n0 = 0
    for g in range(ng):
        if not presc[g]:
            gx[g] = n0
            n0 += 1
    # K0 (upper triangle, CSC): per column j the rows i < j of springs, then the diagonal
    rhs = np.zeros(n0)
    diag = np.zeros(n0)
    cnt = np.zeros(n0 + 1, np.int64)
    for t in range(ns):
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
            cnt[max(xa, xb) + 1] += 1
    for j in range(n0):
        cnt[j + 1] += cnt[j]
    ri = np.empty(cnt[n0], np.int64)
    rv = np.empty(cnt[n0])
    fill = cnt[:-1].copy()
    for t in range(ns):
        xa, xb = gx[gu[t]], gx[gw[t]]
        if xa >= 0 and xb >= 0:
            j = max(xa, xb)
            ri[fill[j]] = min(xa, xb)
            rv[fill[j]] = -k[t]
            fill[j] += 1
    Kp = np.zeros(n0 + 1, np.int64)
    Ki = np.empty(cnt[n0] + n0, np.int64)
    Kx = np.empty(cnt[n0] + n0)
    q = 0
    for j in range(n0):
        lo, hi = cnt[j], cnt[j + 1]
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
    return ok, node_group, lab, ng, gx, gval, n0, rhs, Kp, Ki[:q].copy(), Kx[:q].copy()


@njit(cache=True)
def _clear_columns(W, W_nz, W_cnt, k):
    """Zero the entries of the first k slots (columns) of W listed in W_nz."""
    for j in range(k):
        for q in range(W_cnt[j]):
            W[W_nz[j, q], j] = 0.0


@njit(cache=True)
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
