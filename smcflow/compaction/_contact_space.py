"""The contact-space operator of the compaction problem and its updated factorisation.

Unknowns are the force rates of the active rows and the rates of the *controlled* rigid modes
of the bundles; the matrix is the symmetric saddle-point system

    [ C_A G C_Aᵀ   C_A N σ ] [ dλ ]   [ −∂g_A/∂τ ]
    [ σ Nᵀ C_Aᵀ       0    ] [ da ] = [     0     ]

with G the block-diagonal clamped flexibility of the bundles (closed form, never factorised), N
their rigid modes and σ a per-bundle scale (a typical flexibility) that balances the blocks.

An event adds or removes one unknown (and sometimes a rigid mode). Rather than refactorising, the
current matrix is written as a bordered extension of the last factorised one, M0:

    [ M0   E ] [ y0 ]   [ b0 ]
    [ Eᵀ   D ] [ yb ] = [ bb ]

an added unknown contributes its column to E (and its couplings to D); a removed base unknown r
contributes the unit column e_r with D = 0 (its multiplier absorbs row r and forces y_r = 0).
With Z = M0⁻¹ E kept (one sparse solve per new border column) and the small Schur complement
Σ = D − Eᵀ Z, a solve costs one dense k × k solve and one n0 × k product. M0 is refactorised
(SuperLU) when the border has grown so that its running cost matches a refactorisation.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from smcflow.compaction import _kernels as kr
from smcflow.compaction._border import grow_border, move_slot
from smcflow.errors import ConvergenceError

#: Rigid modes enter the operator only when controlled: translation from the bundle's first active
#: node on, rotation (bending, Timoshenko) from its second distinct active node on; before, their
#: rates are zero (a bundle held at one node translates with its support). A bundle whose two
#: nodes rest on bundles that are themselves held only by it forms a zero-energy chain (a
#: mechanism); a vanishing regularisation of the rotation rates, relative to the bundle's
#: flexibility scale, makes such a chain translate with its support instead of pivoting, and
#: changes determined states by ~1e-10 relative.
ETA_ROTATION = 1e-10


class ContactSpace:
    """Active set, controlled modes and the updated factorisation of the contact-space matrix."""

    def __init__(self, mesh, gs, ei, n_modes, max_border=None):
        self.mesh = mesh
        self.gs, self.ei = gs, ei
        self.n_modes = n_modes
        nc, nb = mesh.n_constraints, mesh.n_bundles
        self.nc, self.nb = nc, nb
        self.blen = np.array([mesh.node_s[mesh.bundle_start[b + 1] - 1] for b in range(nb)])
        self.blen[self.blen <= 0] = 1.0
        # per-bundle scale: flexibility of the whole bundle clamped at one end
        with np.errstate(divide="ignore"):
            self.sigma = self.blen / gs + self.blen ** 3 / (3.0 * ei)
        self.nkeys = nc + 2 * nb
        self.is_active = np.zeros(nc, np.bool_)
        self.node_count = np.zeros(mesh.n_nodes, np.int64)
        self.bundle_nodes = np.zeros(nb, np.int64)
        self.mode_on = np.zeros((nb, 2), np.bool_)
        # static incidence: bundle -> (row, node, coef) entries
        cn, cc = mesh.con_node, mesh.con_coef
        rows = np.repeat(np.arange(nc), 2)
        nodes = cn.ravel()
        coefs = cc.ravel()
        ok = nodes >= 0
        rows, nodes, coefs = rows[ok], nodes[ok], coefs[ok]
        bnd = mesh.node_bundle[nodes]
        order = np.argsort(bnd, kind="stable")
        self.inc_row = rows[order]
        self.inc_node = nodes[order]
        self.inc_coef = coefs[order]
        self.inc_start = np.searchsorted(bnd[order], np.arange(nb + 1))
        self.max_border = max_border
        self.refactor_count = 0
        self.factor_seconds = 0.0
        self.eta = np.array([0.0, ETA_ROTATION])
        self._reset_empty()


    # ------------------------------------------------------------------ bookkeeping
    def _reset_empty(self):
        self.base_keys = np.zeros(0, np.int64)
        self.base_pos = -np.ones(self.nkeys, np.int64)
        self.lu = None
        self.z0 = np.zeros(0)
        self.b0 = np.zeros(0)
        self._clear_border()

    def _clear_border(self):
        self.bkeys = []          # key of an added unknown, or -1 - base index for a removal
        self.bpos = {}           # key -> border slot (added keys only)
        self.brem = {}           # base index -> border slot (removed base unknowns)
        cap = 16
        self.Z = np.zeros((self.base_keys.size, cap))
        self.S = np.zeros((cap, cap))
        self.Ez0 = np.zeros(cap)
        self.bb = np.zeros(cap)
        self.Ecols = []          # (base idx array, values) per slot
        self._cat_idx, self._cat_val, self._cat_slot = [], [], []  # all E columns, concatenated
        self.added = np.zeros(self.nkeys, np.bool_)
        self.removed = np.zeros(self.base_keys.size, np.bool_)

    def current_keys(self):
        """Keys of the current unknowns."""
        base = self.base_keys[~self.removed] if self.base_keys.size else self.base_keys
        extra = np.array([k for k in self.bkeys if k >= 0], np.int64)
        return np.concatenate([base, extra])

    def in_current(self, keys):
        keys = np.asarray(keys, np.int64)
        pos = self.base_pos[keys]
        inbase = pos >= 0
        cur = self.added[keys].copy()
        if inbase.any():
            cur[inbase] |= ~self.removed[pos[inbase]]
        return cur

    # ------------------------------------------------------------------ matrix entries
    def _rhs(self, key):
        return -self.mesh.con_rate[key] if key < self.nc else 0.0

    def _entries_of(self, key):
        """(bundle, abscissa, coef, mode) entries of an unknown."""
        m = self.mesh
        if key < self.nc:
            out = []
            for t in range(2):
                n = m.con_node[key, t]
                if n >= 0:
                    out.append((m.node_bundle[n], m.node_s[n], m.con_coef[key, t], -1))
            return out
        b, k = divmod(key - self.nc, 2)
        return [(b, 0.0, 1.0, k)]

    def column(self, key):
        """Non-zero entries M[key', key] over keys that are in the base (even if removed) or added."""
        out_k, out_v = [], []
        for (b, s, coef, mode) in self._entries_of(key):
            lo, hi = self.inc_start[b], self.inc_start[b + 1]
            rws = self.inc_row[lo:hi]
            # base keys count even when removed: their rows are absorbed, and re-adding them
            # must find these couplings in place
            sel = (self.base_pos[rws] >= 0) | self.added[rws] | (rws == key)
            rws = rws[sel]
            if rws.size:
                nodes = self.inc_node[lo:hi][sel]
                cf = self.inc_coef[lo:hi][sel]
                sn = self.mesh.node_s[nodes]
                if mode < 0:
                    a = np.minimum(s, sn)
                    bb = np.maximum(s, sn)
                    v = coef * cf * (a / self.gs[b] + a * a * (3 * bb - a) / (6 * self.ei[b]))
                else:
                    v = cf * self.sigma[b] * (1.0 if mode == 0 else sn / self.blen[b])
                out_k.append(rws)
                out_v.append(v)
            if mode < 0:
                for k in range(self.n_modes):
                    mk = self.nc + 2 * b + k
                    if self.base_pos[mk] >= 0 or self.added[mk]:
                        out_k.append(np.array([mk]))
                        out_v.append(np.array([coef * self.sigma[b] * (1.0 if k == 0 else s / self.blen[b])]))
        if key >= self.nc:
            b, k = divmod(key - self.nc, 2)
            out_k.append(np.array([key]))
            out_v.append(np.array([-self.eta[k] * self.sigma[b]]))
        if not out_k:
            return np.zeros(0, np.int64), np.zeros(0)
        keys = np.concatenate(out_k)
        vals = np.concatenate(out_v)
        # sum duplicates (two entries of one row on the same bundle)
        u, inv = np.unique(keys, return_inverse=True)
        return u, np.bincount(inv, weights=vals, minlength=u.size)

    # ------------------------------------------------------------------ factorisation
    def refactor(self):
        """Factorise the current matrix from scratch (SuperLU) and empty the border."""
        import time
        t0 = time.perf_counter()
        keys = np.sort(self.current_keys())
        self.base_keys = keys
        self.base_pos = -np.ones(self.nkeys, np.int64)
        self.base_pos[keys] = np.arange(keys.size)
        self._clear_border()
        n0 = keys.size
        if n0 == 0:
            self.lu = None
            self.z0 = np.zeros(0)
            return
        m = self.mesh
        # entries grouped by bundle
        ek, eb, es, ec, em = [], [], [], [], []
        ckeys = keys[keys < self.nc]
        for t in range(2):
            n = m.con_node[ckeys, t]
            ok = n >= 0
            ek.append(self.base_pos[ckeys[ok]]); eb.append(m.node_bundle[n[ok]]); es.append(m.node_s[n[ok]])
            ec.append(m.con_coef[ckeys[ok], t]); em.append(-np.ones(ok.sum(), np.int64))
        mkeys = keys[keys >= self.nc]
        mb, mk = np.divmod(mkeys - self.nc, 2)
        ek.append(self.base_pos[mkeys]); eb.append(mb); es.append(np.zeros(mkeys.size)); ec.append(np.ones(mkeys.size))
        em.append(mk)
        ek, eb, es, ec, em = (np.concatenate(a) for a in (ek, eb, es, ec, em))
        order = np.argsort(eb, kind="stable")
        ek, eb, es, ec, em = ek[order], eb[order], es[order], ec[order], em[order].astype(np.int64)
        gstart = np.flatnonzero(np.r_[True, eb[1:] != eb[:-1], True]).astype(np.int64)
        r, c, v = kr.assemble_entries(ek.astype(np.int64), eb.astype(np.int64), es, ec, em, gstart,
                                      (self.gs, self.ei, self.sigma, self.blen, self.eta))
        M = sp.csc_matrix((v, (r, c)), shape=(n0, n0))
        try:
            self.lu = splu(M, permc_spec="COLAMD", diag_pivot_thresh=0.1,
                           options=dict(SymmetricMode=False))
        except RuntimeError as err:
            raise ConvergenceError(f"contact-space matrix is singular ({err}); the active set "
                                   "is degenerate (redundant contacts)") from None
        self.b0 = np.where(keys < self.nc, -self.mesh.con_rate[np.minimum(keys, self.nc - 1)], 0.0)
        self.z0 = self.lu.solve(self.b0)
        self.Z = np.zeros((n0, 16))
        self.refactor_count += 1
        self.factor_seconds += time.perf_counter() - t0

    def _grow(self):
        self.S, self.Z, (self.Ez0, self.bb) = grow_border(self.S, self.Z, (self.Ez0, self.bb), len(self.bkeys))

    def _append_slot(self, key, e_idx, e_val, d_col, rhs):
        """New border slot: E column (base indices/values), D column over existing slots, D_kk."""
        self._grow()
        k = len(self.bkeys)
        self.bkeys.append(key)
        self.Ecols.append((e_idx, e_val))
        if self.lu is not None and e_idx.size:
            e = np.zeros(self.base_keys.size)
            e[e_idx] = e_val
            z = self.lu.solve(e)
        else:
            z = np.zeros(self.base_keys.size)
        self.Z[:, k] = z
        # Σ[:, k] = D[:, k] − Eᵀ z ; E_l ᵀ z for each slot l (one vectorised pass over all slots)
        self._cat_idx.append(e_idx)
        self._cat_val.append(e_val)
        self._cat_slot.append(np.full(e_idx.size, k, np.int64))
        idx = np.concatenate(self._cat_idx)
        val = np.concatenate(self._cat_val)
        slot = np.concatenate(self._cat_slot)
        self._cat_idx, self._cat_val, self._cat_slot = [idx], [val], [slot]
        col = d_col - np.bincount(slot, weights=val * z[idx], minlength=k + 1)[:k + 1]
        self.S[:k + 1, k] = col
        self.S[k, :k + 1] = col
        self.Ez0[k] = (e_val @ self.z0[e_idx]) if e_idx.size else 0.0
        self.bb[k] = rhs
        return k

    def _delete_slot(self, k):
        last = len(self.bkeys) - 1
        if k != last:
            move_slot(self.S, self.Z, (self.Ez0, self.bb), last, k)
            self.Ecols[k] = self.Ecols[last]
            self.bkeys[k] = self.bkeys[last]
            key = self.bkeys[k]
            if key >= 0:
                self.bpos[key] = k
            else:
                self.brem[-1 - key] = k
        self.bkeys.pop()
        self.Ecols.pop()
        if self.Ecols:
            self._cat_idx = [np.concatenate([e[0] for e in self.Ecols])]
            self._cat_val = [np.concatenate([e[1] for e in self.Ecols])]
            self._cat_slot = [np.concatenate([np.full(e[0].size, i, np.int64) for i, e in enumerate(self.Ecols)])]
        else:
            self._cat_idx, self._cat_val, self._cat_slot = [], [], []

    def add(self, key):
        """Make ``key`` a current unknown."""
        pos = self.base_pos[key]
        if pos >= 0:
            if not self.removed[pos]:
                return
            k = self.brem.pop(pos)
            self.removed[pos] = False
            self._delete_slot(k)
            return
        if self.added[key]:
            return
        keys, vals = self.column(key)
        bpos = self.base_pos[keys]
        inb = bpos >= 0
        e_idx, e_val = bpos[inb], vals[inb]
        kb = len(self.bkeys)
        d_col = np.zeros(kb + 1)
        for kk, vv in zip(keys[~inb], vals[~inb]):
            if kk == key:
                d_col[kb] = vv
            elif self.added[kk]:
                d_col[self.bpos[kk]] = vv
        self.added[key] = True
        k = self._append_slot(key, e_idx, e_val, d_col, self._rhs(key))
        self.bpos[key] = k

    def remove(self, key):
        """Drop ``key`` from the current unknowns."""
        if self.added[key]:
            k = self.bpos.pop(key)
            self.added[key] = False
            self._delete_slot(k)
            return
        pos = self.base_pos[key]
        if pos < 0 or self.removed[pos]:
            return
        self.removed[pos] = True
        kb = len(self.bkeys)
        k = self._append_slot(-1 - pos, np.array([pos]), np.array([1.0]), np.zeros(kb + 1), 0.0)
        self.brem[pos] = k

    @property
    def border(self) -> int:
        return len(self.bkeys)

    def solve(self, rhs_base=None, rhs_border=None):
        """Solve the current system; default right-hand side: the rate problem.

        Returns (keys, values) of all current unknowns. ``rhs_base`` (over the base unknowns, the
        rows of removed ones are ignored) and ``rhs_border`` (over the added keys, in border order)
        give another right-hand side (used for iterative refinement).
        """
        k = len(self.bkeys)
        if rhs_base is None:
            z = self.z0
            bb = self.bb[:k]
            ez = self.Ez0[:k]
        else:
            z = self.lu.solve(rhs_base) if self.lu is not None else np.zeros(0)
            bb = rhs_border
            if self._cat_idx:
                idx, val, slot = self._cat_idx[0], self._cat_val[0], self._cat_slot[0]
                ez = np.bincount(slot, weights=val * z[idx], minlength=k)[:k]
            else:
                ez = np.zeros(k)
        if k:
            try:
                yb = np.linalg.solve(self.S[:k, :k], bb - ez)
            except np.linalg.LinAlgError:
                raise ConvergenceError("contact-space Schur complement is singular: the active set is "
                                       "degenerate (redundant contacts)") from None
            y0 = z - self.Z[:, :k] @ yb if self.base_keys.size else z
        else:
            yb = np.zeros(0)
            y0 = z
        keep = ~self.removed
        ak = np.array(self.bkeys, np.int64)
        sel = ak >= 0
        return np.concatenate([self.base_keys[keep], ak[sel]]), np.concatenate([y0[keep], yb[sel]])

    def refine(self, keys, y, residual):
        """One step of iterative refinement: ``residual(keys, y)`` gives b − M y per key."""
        r = residual(keys, y)
        pos = self.base_pos[keys]
        rb0 = np.zeros(self.base_keys.size)
        inb = pos >= 0
        rb0[pos[inb]] = r[inb]
        ak = np.array(self.bkeys, np.int64)
        rbb = np.zeros(ak.size)
        added = ak >= 0
        if added.any():
            # the residual of each added key, by the key's position in ``keys`` (keys are distinct)
            where = np.empty(self.nkeys, np.int64)
            where[keys] = np.arange(keys.size)
            rbb[added] = r[where[ak[added]]]
        k2, dy = self.solve(rb0, rbb)
        return keys, y + dy

    # ------------------------------------------------------------------ active set + modes
    def activate(self, c):
        """Row c becomes active (and the rigid modes it controls)."""
        self.is_active[c] = True
        self.add(c)
        for t in range(2):
            n = self.mesh.con_node[c, t]
            if n < 0:
                continue
            self.node_count[n] += 1
            if self.node_count[n] == 1:
                b = self.mesh.node_bundle[n]
                self.bundle_nodes[b] += 1
                self._update_modes(b)

    def deactivate(self, c):
        self.is_active[c] = False
        self.remove(c)
        for t in range(2):
            n = self.mesh.con_node[c, t]
            if n < 0:
                continue
            self.node_count[n] -= 1
            if self.node_count[n] == 0:
                b = self.mesh.node_bundle[n]
                self.bundle_nodes[b] -= 1
                self._update_modes(b)

    def _update_modes(self, b):
        """Translation is controlled from one active node on, rotation from two distinct ones."""
        want = min(int(self.bundle_nodes[b]), self.n_modes)
        for k in range(self.n_modes):
            on = k < want
            if on and not self.mode_on[b, k]:
                self.mode_on[b, k] = True
                self.add(self.nc + 2 * b + k)
            elif not on and self.mode_on[b, k]:
                self.mode_on[b, k] = False
                self.remove(self.nc + 2 * b + k)
