"""The shear-model rate problem as a spring network, with an updated sparse Cholesky factorisation.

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

The border columns form the small dense Schur complement S = D − Eᵀ K0⁻¹ E (one sparse solve per
new column); the force rates of all active rows follow from nodal equilibrium by peeling the
forest of active rows (a crossing's rows form a path to a platen). Verified against the
contact-space solver and against OSQP (tests).
"""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse.csgraph import connected_components

from smcflow.compaction._border import grow_border, move_slot
from smcflow.compaction.mesh import CONTACT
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
def _add_deviations(bundles, bundle_start, node_s, in_set, dval, node_map, out):
    """Add the interpolated deviations of the chains of ``bundles`` to ``out`` (over node_map)."""
    for t in range(bundles.size):
        b = bundles[t]
        lo, hi = bundle_start[b], bundle_start[b + 1]
        prev = -1
        for n in range(lo, hi):
            if in_set[n]:
                # nodes between prev and n (or before the first set node)
                for m in range(prev + 1 if prev >= 0 else lo, n):
                    k = node_map[m]
                    if k < 0:
                        continue
                    if prev >= 0:
                        w = (node_s[m] - node_s[prev]) / (node_s[n] - node_s[prev])
                        out[k] += (1.0 - w) * dval[prev] + w * dval[n]
                    else:
                        out[k] += dval[n]
                k = node_map[n]
                if k >= 0:
                    out[k] += dval[n]
                prev = n
        if prev >= 0:
            for m in range(prev + 1, hi):
                k = node_map[m]
                if k >= 0:
                    out[k] += dval[prev]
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


# ---------------------------------------------------------------------------------- network
class ShearNetwork:
    """Active set and the updated factorisation of the shear-model rate problem."""

    def __init__(self, mesh, gs):
        self.mesh = mesh
        self.gs = np.asarray(gs, float)
        nc, nn, nb = mesh.n_constraints, mesh.n_nodes, mesh.n_bundles
        self.nc, self.nn, self.nb = nc, nn, nb
        self.blen = np.array([mesh.node_s[mesh.bundle_start[b + 1] - 1] for b in range(nb)])
        self.blen[self.blen <= 0] = 1.0
        self.sigma = self.blen / self.gs
        self.kappa = float(np.median(self.gs / self.blen))   # scale of the constraint rows
        self.is_active = np.zeros(nc, np.bool_)
        self.node_rows = np.zeros(nn, np.int64)               # active rows per node
        self.bundle_rows = np.zeros(nb, np.int64)             # active rows per bundle
        self.refactor_count = 0
        self.factor_seconds = 0.0
        self._pos = -np.ones(nn, np.int64)
        self._act = np.zeros(nc, np.int64)
        self._act_pos = np.zeros(nc, np.int64)
        self._nact = 0
        self._sub_cache = (None, None, None)
        self._sub_s = (None, None)
        self.row_bundles = np.stack([mesh.node_bundle[mesh.con_node[:, 0]],
                                     np.where(mesh.con_node[:, 1] >= 0,
                                              mesh.node_bundle[np.maximum(mesh.con_node[:, 1], 0)], -1)], 1)
        # static incidence node -> rows
        cn = mesh.con_node
        rr = np.repeat(np.arange(nc), 2)
        nodes = cn.ravel()
        ok = nodes >= 0
        order = np.argsort(nodes[ok], kind="stable")
        self.inc_row = rr[ok][order]
        self.inc_coef = mesh.con_coef.ravel()[ok][order]
        self.inc_start = np.searchsorted(nodes[ok][order], np.arange(nn + 1))
        self.refactor()

    # ------------------------------------------------------------------ base
    def refactor(self):
        """Rebuild the base network from the current active set and factorise it (QDLDL)."""
        import qdldl
        t0 = time.perf_counter()
        m = self.mesh
        nn, nc = self.nn, self.nc
        act = np.flatnonzero(self.is_active)
        is_base = self.node_rows > 0
        base = np.flatnonzero(is_base)
        # groups: nodes tied by active contacts
        kind = m.con_kind[act]
        ca = act[kind == CONTACT]
        pos = -np.ones(nn, np.int64)
        pos[base] = np.arange(base.size)
        g = sp.coo_matrix((np.ones(ca.size), (pos[m.con_node[ca, 0]], pos[m.con_node[ca, 1]])),
                          shape=(base.size, base.size))
        ng, lab = connected_components(g, directed=False) if base.size else (0, np.zeros(0, np.int64))
        node_group = -np.ones(nn, np.int64)
        node_group[base] = lab
        # prescribed groups (active platen rows): value 0 (bottom) or −1 (top, rate of the travel)
        pl = act[kind != CONTACT]
        gpl = node_group[m.con_node[pl, 0]]
        val = np.where(m.con_coef[pl, 0] > 0, 0.0, -1.0)  # bottom: V̇ = 0; top: V̇ = −1 (dg/dτ = 0)
        presc = np.zeros(ng, np.bool_)
        gval = np.zeros(ng)
        if pl.size:
            presc[gpl] = True
            gval[gpl] = val
            if np.any(gval[gpl] != val):
                raise ConvergenceError("a crossing is crushed between the platens (a group of tied nodes "
                                       "touches both); the target is beyond the reachable compaction")
        # chain springs between consecutive base nodes of a bundle
        bb = m.node_bundle[base]
        same = np.flatnonzero(bb[1:] == bb[:-1])
        u, w = base[same], base[same + 1]
        k = self.gs[m.node_bundle[u]] / (m.node_s[w] - m.node_s[u])
        gu, gw = node_group[u], node_group[w]
        keep = gu != gw
        u, w, k, gu, gw = u[keep], w[keep], k[keep], gu[keep], gw[keep]
        # floating components (no prescribed group): held in place (rate 0)
        if ng:
            cg = sp.coo_matrix((np.ones(gu.size), (gu, gw)), shape=(ng, ng))
            ncomp, comp = connected_components(cg, directed=False)
            anchored = np.zeros(ncomp, np.bool_)
            anchored[comp[presc]] = True
            first = np.full(ncomp, -1, np.int64)
            order = np.arange(ng)[::-1]
            first[comp[order]] = order
            for cc in np.flatnonzero(~anchored):
                presc[first[cc]] = True
                gval[first[cc]] = 0.0
        gx = -np.ones(ng, np.int64)
        free = np.flatnonzero(~presc)
        gx[free] = np.arange(free.size)
        n0 = free.size
        xu, xw = gx[gu], gx[gw]
        rows, cols, vals = [], [], []
        rhs = np.zeros(n0)
        for xa, xb, ga in ((xu, xw, gw), (xw, xu, gu)):
            fa = xa >= 0
            rows.append(xa[fa]); cols.append(xa[fa]); vals.append(k[fa])
            fb = fa & (xb >= 0)
            rows.append(xa[fb]); cols.append(xb[fb]); vals.append(-k[fb])
            fp = fa & (xb < 0)
            np.add.at(rhs, xa[fp], k[fp] * gval[ga[fp]])
        self.n0 = n0
        self.lu = None
        if n0:
            K0 = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                               shape=(n0, n0))
            self.lu = qdldl.Solver(K0)
            self.z0 = self.lu.solve(rhs)
        else:
            self.z0 = np.zeros(0)
        node_xi = -np.ones(nn, np.int64)
        node_v = np.zeros(nn)
        node_xi[base] = gx[lab] if base.size else node_xi[base]
        node_v[base] = gval[lab] if base.size else node_v[base]
        self.node_xi, self.node_v = node_xi, node_v
        (self.i0, self.w0, self.i1, self.w1, self.c, self.left_base,
         self.right_base) = _base_values(m.bundle_start, m.node_s, is_base, node_xi, node_v)
        self.is_base = is_base
        # groups: their nodes and base rows (for breaking a group when one of its rows is released)
        self.node_group = node_group
        o = np.argsort(lab, kind="stable")
        self._gn, self._gn_start = base[o], np.searchsorted(lab[o], np.arange(ng + 1))
        self.row_group = -np.ones(nc, np.int64)
        ag = node_group[m.con_node[act, 0]]
        self.row_group[act] = ag
        o = np.argsort(ag, kind="stable")
        self._gr, self._gr_start = act[o], np.searchsorted(ag[o], np.arange(ng + 1))
        # empty border
        self.in_set = is_base.copy()
        self.dslot = -np.ones(nn, np.int64)       # slot of the deviation of a node
        self.dval = np.zeros(nn)
        self.delta_bundles = {}                   # bundle -> number of deviation nodes
        self.dnodes = []
        self.keys = []                            # ("d", node) | ("r", row) | ("p", bundle)
        self.slot = {}
        cap = 32
        self.S = np.zeros((cap, cap))
        self.Z = np.zeros((n0, cap))
        self.Ez0 = np.zeros(cap)
        self.bb = np.zeros(cap)
        self.E = []                               # (X indices, values) per slot
        self._cat = None
        self.refactor_count += 1
        self.factor_seconds += time.perf_counter() - t0

    # ------------------------------------------------------------------ border slots
    @property
    def border(self) -> int:
        return len(self.keys)

    def _grow(self):
        self.S, self.Z, (self.Ez0, self.bb) = grow_border(self.S, self.Z, (self.Ez0, self.bb), len(self.keys))

    def _append(self, key, e_idx, e_val, d_col, rhs):
        """New slot with base column E (X indices/values), D entries over existing slots (dict)."""
        self._grow()
        k = len(self.keys)
        e_idx = np.asarray(e_idx, np.int64)
        e_val = np.asarray(e_val, float)
        self._concat()
        self.keys.append(key)
        self.slot[key] = k
        self.E.append((e_idx, e_val))
        if self.n0 and e_idx.size:
            e = np.zeros(self.n0)
            np.add.at(e, e_idx, e_val)
            z = self.lu.solve(e)
        else:
            z = np.zeros(self.n0)
        self.Z[:, k] = z
        col = np.zeros(k + 1)
        for j, v in d_col.items():
            col[j] += v
        ci, cv, cs_ = self._concat()
        self._cat = (np.concatenate([ci, e_idx]), np.concatenate([cv, e_val]),
                     np.concatenate([cs_, np.full(e_idx.size, k, np.int64)]))
        if self.n0:
            ci, cv, cs_ = self._cat
            if ci.size:
                col -= np.bincount(cs_, weights=cv * z[ci], minlength=k + 1)[:k + 1]
        self.S[:k + 1, k] = col
        self.S[k, :k + 1] = col
        self.Ez0[k] = (e_val @ self.z0[e_idx]) if (self.n0 and e_idx.size) else 0.0
        self.bb[k] = rhs
        return k

    def _concat(self):
        if self._cat is None:
            if self.E:
                self._cat = (np.concatenate([e[0] for e in self.E]), np.concatenate([e[1] for e in self.E]),
                             np.concatenate([np.full(e[0].size, i, np.int64) for i, e in enumerate(self.E)]))
            else:
                self._cat = (np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64))
        return self._cat

    def _delete(self, key):
        self._cat = None
        k = self.slot.pop(key)
        last = len(self.keys) - 1
        if k != last:
            move_slot(self.S, self.Z, (self.Ez0, self.bb), last, k)
            self.E[k] = self.E[last]
            moved = self.keys[last]
            self.keys[k] = moved
            self.slot[moved] = k
            if moved[0] == "d":
                self.dslot[moved[1]] = k
        self.keys.pop()
        self.E.pop()

    # ------------------------------------------------------------------ unknowns of the border
    def _set_neighbours(self, n):
        """Nearest nodes of the current chain left and right of node n (−1: none)."""
        m = self.mesh
        b = m.node_bundle[n]
        lo, hi = m.bundle_start[b], m.bundle_start[b + 1]
        out = []
        for step in (-1, 1):
            j = n + step
            while lo <= j < hi and not self.in_set[j]:
                j += step
            out.append(j if lo <= j < hi else -1)
        return out

    def _rows_at(self, n):
        lo, hi = self.inc_start[n], self.inc_start[n + 1]
        return zip(self.inc_row[lo:hi].tolist(), self.inc_coef[lo:hi].tolist())

    def _base_entries(self, n, coef):
        """Base value b(n) × coef as (X indices, values, constant)."""
        idx, vals = [], []
        if self.i0[n] >= 0:
            idx.append(self.i0[n]); vals.append(coef * self.w0[n])
        if self.i1[n] >= 0:
            idx.append(self.i1[n]); vals.append(coef * self.w1[n])
        return idx, vals, coef * self.c[n]

    def _add_deviation(self, n):
        """Give node n a deviation unknown δ_n (V̇_n = b(n) + δ_n)."""
        m = self.mesh
        b = int(m.node_bundle[n])
        s = m.node_s
        gsb = self.gs[b]
        left, right = self._set_neighbours(n)
        d = {}
        diag = 0.0
        if not self.in_set[n] and left >= 0 and right >= 0:
            # n splits the chain element left–right: that spring leaves the deviation energy
            k_lr = gsb / (s[right] - s[left])
            dl, dr = self.dslot[left], self.dslot[right]
            if dl >= 0:
                self.S[dl, dl] -= k_lr
            if dr >= 0:
                self.S[dr, dr] -= k_lr
            if dl >= 0 and dr >= 0:
                self.S[dl, dr] += k_lr
                self.S[dr, dl] += k_lr
        for nb_ in (left, right):
            if nb_ < 0:
                continue
            k_ = gsb / abs(s[n] - s[nb_])
            diag += k_
            j = self.dslot[nb_]
            if j >= 0:
                if not self.in_set[n]:
                    self.S[j, j] += k_     # new spring n–neighbour (a node of the chain already had it)
                d[j] = d.get(j, 0.0) - k_
        if self.in_set[n]:
            # multipliers of border rows at n were written with V̇_n = b(n): add their δ_n term
            for r, cf in self._rows_at(n):
                j = self.slot.get(("r", r), -1)
                if j >= 0:
                    d[j] = d.get(j, 0.0) + self.kappa * cf
        # cross term of a base node: its row of the base Laplacian (over X; prescribed → rhs)
        e_idx, e_val, rhs = [], [], 0.0
        if self.is_base[n]:
            for nb_ in (self.left_base[n], self.right_base[n]):
                if nb_ < 0:
                    continue
                if self.node_group[nb_] == self.node_group[n]:
                    continue
                k_ = gsb / abs(s[n] - s[nb_])
                for node, cf in ((n, k_), (nb_, -k_)):
                    if self.node_xi[node] >= 0:
                        e_idx.append(self.node_xi[node]); e_val.append(cf)
                    else:
                        rhs -= cf * self.node_v[node]
        d_full = dict(d)
        k = len(self.keys)
        d_full[k] = diag
        slot = self._append(("d", int(n)), e_idx, e_val, d_full, rhs)
        self.dslot[n] = slot
        self.dnodes.append(int(n))
        self.in_set[n] = True
        self.delta_bundles[b] = self.delta_bundles.get(b, 0) + 1

    def _constraint(self, key, nodes_coefs, rate):
        """Multiplier of the constraint Σ coef V̇_n + rate = 0 (scaled by κ)."""
        e_idx, e_val, d = [], [], {}
        rhs = -rate
        for n, cf in nodes_coefs:
            i, v, cst = self._base_entries(n, cf)
            e_idx += i; e_val += v
            rhs -= cst
            j = self.dslot[n]
            if j >= 0:
                d[j] = d.get(j, 0.0) + cf
        kap = self.kappa
        self._append(key, e_idx, [kap * v for v in e_val], {j: kap * v for j, v in d.items()}, kap * rhs)

    def _row_constraint(self, c):
        m = self.mesh
        nc_ = [(int(m.con_node[c, t]), float(m.con_coef[c, t])) for t in range(2) if m.con_node[c, t] >= 0]
        for n, _ in nc_:
            if not self.in_set[n]:
                self._add_deviation(n)
        self._constraint(("r", int(c)), nc_, float(m.con_rate[c]))

    def _pin_check(self, b):
        """A bundle with no active row but with nodes in the network is held in place (rate 0)."""
        b = int(b)
        m = self.mesh
        lo, hi = m.bundle_start[b], m.bundle_start[b + 1]
        key = ("p", b)
        need = self.bundle_rows[b] == 0 and (self.delta_bundles.get(b, 0) > 0 or self.is_base[lo:hi].any())
        if need and key not in self.slot:
            n0 = lo + int(np.flatnonzero(self.in_set[lo:hi])[0])
            self._constraint(key, [(n0, 1.0)], 0.0)
        elif not need and key in self.slot:
            self._delete(key)

    def _break_group(self, g, released):
        """A row of group g is released: its nodes get deviations and its other rows multipliers.

        A free group keeps one node on its unknown X_g (else X_g would be redundant); a prescribed
        group has no unknown, so all its nodes deviate.
        """
        nodes = self._gn[self._gn_start[g]:self._gn_start[g + 1]].tolist()
        keep = nodes[0] if self.node_xi[nodes[0]] >= 0 else -1
        for n in nodes:
            if n != keep and self.dslot[n] < 0:
                self._add_deviation(n)
        for r in self._gr[self._gr_start[g]:self._gr_start[g + 1]].tolist():
            self.row_group[r] = -1
            if r != released and self.is_active[r]:
                self._row_constraint(r)

    # ------------------------------------------------------------------ active set
    def _count(self, c, sign):
        m = self.mesh
        for t in range(2):
            n = m.con_node[c, t]
            if n >= 0:
                self.node_rows[n] += sign
        b0, b1 = self.row_bundles[c]
        self.bundle_rows[b0] += sign
        if b1 >= 0 and b1 != b0:
            self.bundle_rows[b1] += sign
        return [b for b in (b0, b1) if b >= 0]

    def active_rows(self):
        """The active rows (unsorted), O(active)."""
        return self._act[:self._nact].copy()

    def activate(self, c):
        self._act_pos[c] = self._nact
        self._act[self._nact] = c
        self._nact += 1
        self.is_active[c] = True
        bundles = self._count(c, +1)
        self._row_constraint(c)
        for b in bundles:
            self._pin_check(b)

    def deactivate(self, c):
        i, last = self._act_pos[c], self._nact - 1
        moved = self._act[last]
        self._act[i] = moved
        self._act_pos[moved] = i
        self._nact = last
        self.is_active[c] = False
        bundles = self._count(c, -1)
        g = self.row_group[c]
        if g >= 0:
            self._break_group(g, c)
            self.row_group[c] = -1
        else:
            self._delete(("r", int(c)))
        for b in bundles:
            self._pin_check(b)

    # ------------------------------------------------------------------ solve
    def solve(self, retry=True):
        """Solve the current rate problem (base unknowns X and border values)."""
        k = len(self.keys)
        if k:
            try:
                yb = np.linalg.solve(self.S[:k, :k], self.bb[:k] - self.Ez0[:k])
            except np.linalg.LinAlgError:
                # a border row on a cluster the base holds in place: rebuild the base from the
                # current active set (it anchors or holds every cluster) and solve that
                if retry:
                    self.refactor()
                    return self.solve(retry=False)
                raise ConvergenceError("shear network: singular system (a cluster of bundles held by no "
                                       "platen)") from None
            X = self.z0 - self.Z[:, :k] @ yb if self.n0 else self.z0
        else:
            yb = np.zeros(0)
            X = self.z0
        self.X = X
        self.yb = yb
        # deviation slots are only added between refactorisations: the others stay 0
        if self.dnodes:
            ds = np.array(self.dnodes, np.int64)
            self.dval[ds] = yb[self.dslot[ds]]
        return X, yb

    def node_rates(self, nodes, node_map):
        """V̇ at ``nodes`` (sorted node ids; ``node_map`` maps node ids to their position)."""
        tag = (self.refactor_count, id(nodes))
        if self._sub_cache[0] != tag:
            self._sub_cache = (tag, nodes, tuple(a[nodes] for a in (self.i0, self.w0, self.i1, self.w1, self.c)))
        i0, w0, i1, w1, c = self._sub_cache[2]
        out = _node_rates_sub(i0, w0, i1, w1, c, self.X, np.empty(nodes.size))
        if self.delta_bundles:
            bund = np.array(sorted(self.delta_bundles), np.int64)
            _add_deviations(bund, self.mesh.bundle_start, self.mesh.node_s, self.in_set, self.dval, node_map, out)
        return out

    def force_rates(self, act, du, nodes, node_map):
        """λ̇ of the active rows ``act`` (nodal equilibrium), from the node rates ``du`` over the
        subset ``nodes`` (sorted; it must hold every node of the active rows and the base nodes)."""
        m = self.mesh
        if self._sub_s[0] is not nodes:
            self._sub_s = (nodes, m.node_s[nodes], m.node_bundle[nodes], np.empty(nodes.size))
        _, sub_s, sub_b, res = self._sub_s
        _chain_residual(sub_b, sub_s, self.in_set[nodes], self.gs, du, res)
        lam = np.zeros(act.size)
        ok = _force_rates(act, m.con_node, m.con_coef, node_map, res, lam, self._pos)
        if not ok:
            raise ConvergenceError("shear network: the active rows do not form a forest (redundant rows)")
        return lam
