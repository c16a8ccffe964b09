"""Sampled-φ compaction of the shear model: the equilibrium at each platen position by a
primal–dual active-set method (semismooth Newton on the contact QP).

Without friction the state at platen travel τ does not depend on the path: it is the minimiser of
the convex QP (thesis Eqs. (3.20)–(3.22) integrated, Eq. (3.15)–(3.17) for the rows)

    min ½ VᵀKV   s.t.   g(V, τ) = g0 + C V + τ ∂g/∂τ ≥ 0,

whose KKT conditions K V = Cᵀλ, λ ≥ 0, g ≥ 0, λᵀg = 0 are exactly what the event path
(:func:`smcflow.compaction.compact` with ``rule="exact"``) satisfies at every τ.
This module solves them directly at the sampled platen positions only:

* **Equality problem of an active set A.** Active rows hold with equality: an active contact ties
  its two nodes with the offset of its initial gap (V_q − V_p = −g0), an active platen row
  prescribes its node (bottom V = −g0, top V = g0 − τ). As in the rate problem
  (:mod:`smcflow.compaction._network`), the nodes carrying an active row form *groups* of tied
  nodes, V_n = X_g + o_n, with offsets o_n along the tree of ties; the shear chains between
  consecutive such nodes are springs GS/l, and the energy over the free groups is a graph
  Laplacian (same assembly, ``_network._laplacian``) with a right-hand side from the prescribed
  values and the offsets. It is factorised by QDLDL (AMD ordering), or from
  ``_ldl.NESTED_MIN_UNKNOWNS`` unknowns on under nested dissection (:func:`._ldl.solve`). Nodes
  between loaded nodes are interpolated linearly (exact for the shear chain), nodes beyond the
  last one are constant.
* **Non-unique parts.** A component of the network held by no platen row carries no load
  (every force zero, zero energy): it is lowered rigidly until a node reaches its deflection of
  the previous sample (it moves only when pushed, downwards, as on the event path); a bundle with
  no active row keeps its previous deflection. These parts are
  not determined by the QP (any feasible position is a minimiser); what is unique is every row's
  force λ, the platen force and the deflections of the loaded bundles (those carrying a row with
  λ > 0): :func:`unique_part` says which.
* **Active-set update** (primal–dual, Hintermüller–Ito–Kunisch): from the solution of A, release
  the rows whose force is tensile (λ < −tol) and activate the open rows that are violated
  (g < −tol); stop when nothing changes. Forces follow from nodal equilibrium by peeling the
  forest of active rows (``_network._force_rates``). Each sample starts from the previous
  sample's active set (warm start), so an iteration changes only the rows whose status changed
  between the two platen positions; the rows that a linear extrapolation of the last two
  samples' forces and gaps opens or closes are changed before the first iteration (at 5000
  bundles, 300 samples: 2374 iterations instead of 2877, 0.83×).
* **Safeguards.** A platen step pushes chains of bundles that nothing holds (touching in the
  bulky state) one layer per iteration; a *rigid-push predictor* sweeps the layers from the top
  and also activates the rows that would close if those bundles were shifted down rigidly
  (:func:`_rigid_push`). The primal–dual iteration is only locally convergent: a repeated active
  set restricts the rows that have toggled twice to one change per iteration, a second one
  switches to Murty's least-index rule; an attempt that does not settle within ``max_iterations``
  is abandoned and the platen step halved (the midpoint solved first).

The release rule is the event path's ``rule="exact"`` (a contact opens when its force would turn
tensile); the listing's rule (contacts never open) is path dependent and refused, and so is any
model other than shear.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from smcflow.compaction import _ldl
from smcflow.compaction import _network as nw
from smcflow.compaction._jit import kernel
from smcflow.compaction.mesh import CONTACT, TOP
from smcflow.errors import ConvergenceError
from smcflow.quantities import integer

__all__ = ["SampledEquilibrium", "compact_sampled", "state_difference", "unique_part"]

#: active-set iterations at one platen position before its step from the last one is halved
BUDGET = 25
#: zero test of a force, relative to the median bundle stiffness × the platen gap
TOL_FORCE = 1e-9


@kernel
def _tie_offsets(base, act, con_node, con_g0, is_contact, node_group, nn):
    """Offsets o_n of the base nodes within their group (V_n = X_g + o_n; an active contact
    q–p gives V_q − V_p = −g0), by a breadth-first walk of the tie forest; ok is False if a
    cycle of ties is inconsistent (redundant rows)."""
    # incidence node -> tie rows
    deg = np.zeros(nn + 1, np.int64)
    for t in range(act.size):
        r = act[t]
        if is_contact[r]:
            deg[con_node[r, 0] + 1] += 1
            deg[con_node[r, 1] + 1] += 1
    for i in range(nn):
        deg[i + 1] += deg[i]
    inc = np.empty(deg[nn], np.int64)
    fill = deg[:nn].copy()
    for t in range(act.size):
        r = act[t]
        if is_contact[r]:
            for j in range(2):
                n = con_node[r, j]
                inc[fill[n]] = r
                fill[n] += 1
    off = np.zeros(nn)
    seen = np.zeros(nn, np.bool_)
    queue = np.empty(base.size, np.int64)
    ok = True
    for s in range(base.size):
        root = base[s]
        if seen[root]:
            continue
        seen[root] = True
        head, tail = 0, 1
        queue[0] = root
        while head < tail:
            n = queue[head]
            head += 1
            for q in range(deg[n], deg[n + 1]):
                r = inc[q]
                a, b = con_node[r, 0], con_node[r, 1]       # V_a − V_b = −g0 (coefs +1, −1)
                m = b if n == a else a
                om = off[n] + con_g0[r] if n == a else off[n] - con_g0[r]
                if seen[m]:
                    if abs(off[m] - om) > 1e-12 * (1.0 + abs(om)):
                        ok = False
                    continue
                seen[m] = True
                off[m] = om
                queue[tail] = m
                tail += 1
    return ok, off


@kernel
def _prescribed_values(act, con_node, con_coef, con_g0, con_rate, is_contact, node_group, off, tau, ng):
    """Groups under an active platen row and their values X_g = −(g0 + τ ∂g/∂τ)/c − o_n; ok is
    False if a group is prescribed twice to different values (a crushed crossing)."""
    presc = np.zeros(ng, np.bool_)
    gval = np.zeros(ng)
    ok = True
    for t in range(act.size):
        r = act[t]
        if not is_contact[r]:
            n = con_node[r, 0]
            g = node_group[n]
            v = -(con_g0[r] + tau * con_rate[r]) / con_coef[r, 0] - off[n]
            if presc[g] and abs(gval[g] - v) > 1e-12 * (1.0 + abs(v)):
                ok = False
            presc[g] = True
            gval[g] = v
    return ok, presc, gval


@kernel
def _offset_rhs(base, node_bundle, node_group, node_s, gs, off, gx, rhs):
    """The springs' offset terms of the right-hand side: ½k(X_w + o_w − X_u − o_u)² over
    consecutive base nodes u, w of a bundle in different groups."""
    for i in range(base.size - 1):
        u, w = base[i], base[i + 1]
        if node_bundle[u] == node_bundle[w] and node_group[u] != node_group[w]:
            k = gs[node_bundle[u]] / (node_s[w] - node_s[u])
            d = off[w] - off[u]
            xu, xw = gx[node_group[u]], gx[node_group[w]]
            if xu >= 0:
                rhs[xu] += k * d
            if xw >= 0:
                rhs[xw] -= k * d


@kernel
def _interpolate(bundle_start, node_s, is_base, v_base, v_prev, out):
    """Deflections of all nodes: base nodes given, others linear between the base nodes that
    bracket them, constant beyond the last; a bundle with no base node keeps ``v_prev``."""
    nb = bundle_start.size - 1
    for b in range(nb):
        lo, hi = bundle_start[b], bundle_start[b + 1]
        last = -1
        for n in range(lo, hi):
            if is_base[n]:
                out[n] = v_base[n]
                if last < 0:
                    for m in range(lo, n):
                        out[m] = v_base[n]
                else:
                    sa, sb = node_s[last], node_s[n]
                    for m in range(last + 1, n):
                        w = (node_s[m] - sa) / (sb - sa)
                        out[m] = (1.0 - w) * v_base[last] + w * v_base[n]
                last = n
        if last < 0:
            for n in range(lo, hi):
                out[n] = v_prev[n]
        else:
            for m in range(last + 1, hi):
                out[m] = v_base[last]
    return out


@kernel
def _chain_forces(bundle_start, node_s, gs, v, res):
    """(K V) of every node: springs GS/l between consecutive nodes of each bundle."""
    res[:] = 0.0
    for b in range(bundle_start.size - 1):
        for n in range(bundle_start[b], bundle_start[b + 1] - 1):
            f = gs[b] / (node_s[n + 1] - node_s[n]) * (v[n + 1] - v[n])
            res[n + 1] += f
            res[n] -= f
    return res


@kernel
def _rigid_push(order, low_start, low_row, con_node, con_g0, bundle_start, free, v, tol, binding):
    """The predictor of the rows a platen step closes through bundles that carry no load: sweeping
    the bundles from the top layer down, a free bundle (``free``) is shifted down rigidly until no
    bundle above it penetrates it; the row that set its shift is marked ``binding``. Returns the
    shifted deflections (penetrations left are into loaded bundles or the platens)."""
    out = v.copy()
    for t in range(order.size):
        b = order[t]
        if not free[b]:
            continue
        shift = 0.0
        arg = -1
        for q in range(low_start[b], low_start[b + 1]):
            r = low_row[q]
            g = con_g0[r] + out[con_node[r, 0]] - out[con_node[r, 1]]
            if -g > shift:
                shift = -g
                arg = r
        if arg >= 0 and shift > tol:
            for n in range(bundle_start[b], bundle_start[b + 1]):
                out[n] -= shift
            binding[arg] = True
    return out


def _lower_floating(base, base_group, springs, presc, v_base, v_prev):
    """Place each component held by no platen row (no load: it moves rigidly, the QP leaves it
    free): shifted rigidly as high as it can go with no node above its previous deflection, so
    that it moves only when pushed, downwards, like the event path's. ``v_base`` is changed."""
    from scipy.sparse.csgraph import connected_components
    gu, gw = springs
    ng = presc.size
    graph = sp.coo_matrix((np.ones(gu.size), (gu, gw)), shape=(ng, ng))
    nc, comp = connected_components(graph, directed=False)
    held = np.zeros(nc, np.bool_)
    held[comp[presc]] = True
    c = comp[base_group]
    on = ~held[c]
    shift = np.full(nc, np.inf)
    np.minimum.at(shift, c[on], v_prev[base[on]] - v_base[base[on]])
    v_base[base[on]] += shift[c[on]]


@dataclass
class _Solution:
    """The equality problem's solution for one active set."""
    v: np.ndarray       # deflections of all nodes
    lam: np.ndarray     # forces of all rows (0 off the active set)
    gap: np.ndarray     # gaps of all rows


class SampledEquilibrium:
    """The equilibria of the shear spring network at given platen positions (warm-started
    primal–dual active set).

    Parameters
    ----------
    mesh : ContactMesh
    gs : ndarray (nb,)
        Shear stiffness GS of each bundle, N.
    layer : ndarray (nb,) of int
        Layer of each bundle in the bulky stack (the order of the rigid-push sweep).
    max_iterations : int
        Active-set iterations of one attempt at a platen position before its step is halved.
    """

    def __init__(self, mesh, gs, layer, max_iterations=BUDGET):
        self.mesh = mesh
        # the contact rows of each bundle as the lower one (CSR), the bundles from the top layer down
        rows = np.flatnonzero(mesh.con_kind == CONTACT)
        lower = mesh.node_bundle[mesh.con_node[rows, 1]]
        o = np.argsort(lower, kind="stable")
        self.low_row = rows[o].astype(np.int64)
        self.low_start = np.searchsorted(lower[o], np.arange(mesh.n_bundles + 1)).astype(np.int64)
        self.order = np.argsort(-np.asarray(layer), kind="stable").astype(np.int64)
        self.gs = np.asarray(gs, float)
        self.max_iterations = int(max_iterations)
        self.is_contact = mesh.con_kind == CONTACT
        self.active = np.zeros(mesh.n_constraints, np.bool_)
        self.v = np.zeros(mesh.n_nodes)
        self.v_prev = self.v
        self.lam = np.zeros(mesh.n_constraints)
        self.pos = -np.ones(mesh.n_nodes, np.int64)
        self.node_map = np.arange(mesh.n_nodes, dtype=np.int64)
        self.iterations = 0
        self.halvings = 0
        self.tau = 0.0
        self.cycles = 0
        self.factorizations = 0
        self.factor_seconds = 0.0
        self.history = []          # (τ, gaps, forces) of the last two positions solved
        self.tol_gap = 1e-13 * mesh.height
        self.kappa = float(np.median(self.gs / np.maximum(self._lengths(), 1e-300)))
        # zero test of the forces: round-off of the nodal balance of a hanging bundle
        self.tol_lam = TOL_FORCE * self.kappa * mesh.height

    def _lengths(self):
        m = self.mesh
        return m.node_s[m.bundle_start[1:] - 1] - m.node_s[m.bundle_start[:-1]]

    def solve_at(self, tau) -> _Solution:
        """The equilibrium at platen travel ``tau`` (m), warm-started from the last one solved.

        If the active set does not settle within :data:`BUDGET` iterations (far from the last
        solution the primal–dual iteration need not converge), the platen step is halved: the
        midpoint is solved first, from the same start, then ``tau`` from the midpoint (local
        convergence: near the last solution few rows change)."""
        targets = [float(tau)]
        while targets:
            t = targets[-1]
            start = (self.active.copy(), self.v)
            self.v_prev = self.v
            self._predict(t)
            sol = self._settle(t)
            if sol is not None:
                self.v, self.lam, self.tau = sol.v, sol.lam, t
                self.history = [*self.history[-1:], (t, sol.gap, sol.lam)]
                targets.pop()
                continue
            self.active, self.v = start
            self.halvings += 1
            if t - self.tau <= 1e-9 * self.mesh.height:
                raise ConvergenceError(f"sampled compaction: the active set does not settle at tau = {t:.6g} m "
                                       f"even from a platen step of {t - self.tau:.3g} m")
            targets.append(0.5 * (self.tau + t))
        return sol

    def _predict(self, tau):
        """The start of the iterations at ``tau``: the last active set, changed by the rows that
        open (a force turning tensile) or close (a gap turning negative; of a bundle's platen rows
        only the most violated, as in the iterations) when the last two positions' forces and gaps
        are extrapolated linearly to ``tau``. A guess only: the iterations reach the same solution
        from it (the QP's, unique) in fewer steps where the states change smoothly with τ."""
        if len(self.history) < 2:
            return
        (ta, gap_a, lam_a), (tb, gap_b, lam_b) = self.history
        s = (tau - tb) / (tb - ta)
        release = self.active & (lam_b + s * (lam_b - lam_a) < -self.tol_lam)
        self.active ^= release | self._closing(gap_b + s * (gap_b - gap_a))

    def _settle(self, tau) -> _Solution | None:
        """Primal–dual active-set iterations at ``tau``, from :meth:`_predict`'s start. A repeated
        active set (a cycle) restricts the rows that have toggled twice to one change per
        iteration (the least index); a second cycle switches to Murty's least-index rule for every
        row (one change per iteration), which is finite. None if the budget ``max_iterations`` is
        spent."""
        seen = set()
        stage = 0
        flips = np.zeros(self.mesh.n_constraints, np.int64)
        for it in range(self.max_iterations):
            sol = self._solve_active(tau)
            self.iterations += 1
            release = self.active & (sol.lam < -self.tol_lam)
            close = self._closing(sol.gap)
            change = release | close
            if not change.any():
                return sol
            key = hash(np.flatnonzero(self.active).tobytes())
            if key in seen:
                stage = min(stage + 1, 2)
                self.cycles += 1
                seen.clear()
            seen.add(key)
            if stage == 2:
                change[:] = False
                change[np.flatnonzero(release | close)[0]] = True
            else:
                if close.any():
                    change |= ~self.active & self._pushed(sol, tau)
                if stage == 1:
                    osc = change & (flips >= 2)
                    if osc.any():
                        change &= ~osc
                        change[np.flatnonzero(osc)[0]] = True
            flips[change] += 1
            self.active ^= change
        return None

    def _closing(self, gap):
        """The open rows to activate: the violated ones, but of the platen rows of a bundle only the
        most violated (a bundle pinned at all its nodes would peel off one node per iteration)."""
        m = self.mesh
        close = ~self.active & (gap < -self.tol_gap)
        platen = np.flatnonzero(close & ~self.is_contact)
        if platen.size:
            key = m.node_bundle[m.con_node[platen, 0]] * 3 + m.con_kind[platen]
            o = np.lexsort((gap[platen], key))
            first = np.ones(o.size, np.bool_)
            first[1:] = key[o][1:] != key[o][:-1]
            close[platen[o[~first]]] = False
        return close

    def _pushed(self, sol, tau):
        """Rows that close when the bundles that no active row holds are pushed rigidly
        (:func:`_rigid_push`)."""
        m = self.mesh
        n = m.con_node[self.active]
        free = np.ones(m.n_bundles, np.bool_)        # a bundle with no active row: nothing holds it
        free[m.node_bundle[n[n >= 0]]] = False
        binding = np.zeros(m.n_constraints, np.bool_)
        v2 = _rigid_push(self.order, self.low_start, self.low_row, m.con_node, m.con_g0, m.bundle_start, free,
                         sol.v, self.tol_gap, binding)
        return binding | (m.gaps(v2, float(tau)) < -self.tol_gap)

    def _solve_active(self, tau) -> _Solution:
        """Deflections and forces of the equality problem of the current active set."""
        m = self.mesh
        nn = m.n_nodes
        act = np.flatnonzero(self.active).astype(np.int64)
        two = m.con_node[act, 1]
        node_rows = np.bincount(m.con_node[act, 0], minlength=nn) + np.bincount(two[two >= 0], minlength=nn)
        is_base = node_rows > 0
        base = np.flatnonzero(is_base).astype(np.int64)
        _, ng, node_group = nw._groups(base, act, m.con_node, self.is_contact, nn)
        ok, off = _tie_offsets(base, act, m.con_node, m.con_g0, self.is_contact, node_group, nn)
        ok2, presc, gval = _prescribed_values(act, m.con_node, m.con_coef, m.con_g0, m.con_rate, self.is_contact,
                                              node_group, off, float(tau), ng)
        if not (ok and ok2):
            raise ConvergenceError("sampled compaction: inconsistent active rows (a crushed crossing or a cycle "
                                   "of ties)")
        gu, gw, k = nw._chain_springs(base, m.node_bundle, node_group, m.node_s, self.gs)
        held = presc.copy()
        nw._anchor_floating(gu, gw, held, gval)      # floating components: placed below
        gx = -np.ones(ng, np.int64)
        free = ~held
        n0 = int(free.sum())
        gx[free] = np.arange(n0)
        rhs, Kp, Ki, Kx = nw._laplacian(gu, gw, k, gx, gval, n0)
        _offset_rhs(base, m.node_bundle, node_group, m.node_s, self.gs, off, gx, rhs)
        X = self._factor_solve(Kp, Ki, Kx, rhs, n0)
        xg = gval.copy()
        xg[free] = X
        v_base = np.zeros(nn)
        v_base[base] = xg[node_group[base]] + off[base]
        if np.any(held & ~presc):
            _lower_floating(base, node_group[base], (gu, gw), presc, v_base, self.v_prev)
        v = _interpolate(m.bundle_start, m.node_s, is_base, v_base, self.v, np.empty(nn))
        res = _chain_forces(m.bundle_start, m.node_s, self.gs, v, np.empty(nn))
        lam_act = np.zeros(act.size)
        if not nw._force_rates(act, m.con_node, m.con_coef, self.node_map, res, lam_act, self.pos):
            raise ConvergenceError("sampled compaction: the active rows do not form a forest (redundant rows)")
        lam = np.zeros(m.n_constraints)
        lam[act] = lam_act
        return _Solution(v=v, lam=lam, gap=m.gaps(v, float(tau)))

    def _factor_solve(self, Kp, Ki, Kx, rhs, n0):
        if n0 == 0:
            return np.zeros(0)
        t0 = time.perf_counter()
        K0 = sp.csc_matrix((Kx, Ki, Kp), shape=(n0, n0))
        x = _ldl.solve(K0, rhs)
        self.factorizations += 1
        self.factor_seconds += time.perf_counter() - t0
        return x


def unique_part(mesh, force, deflection, tol=1e-9):
    """What the QP determines at one platen position: the forces of every row, and the
    deflections of the nodes of loaded bundles (a row with λ > ``tol`` × max λ on it).

    Returns
    -------
    (force, deflection of the loaded nodes, mask of the loaded nodes)
    """
    lam = np.asarray(force, float)
    loaded = lam > tol * max(float(lam.max(initial=0.0)), 1e-300)
    nodes = mesh.con_node[loaded].ravel()
    bundles = np.unique(mesh.node_bundle[nodes[nodes >= 0]])
    mask = np.isin(mesh.node_bundle, bundles)
    return lam, np.asarray(deflection)[mask], mask


# ---------------------------------------------------------------------------------- the mode
#: platen positions solved by default, equally spaced in τ from the start to the target
SAMPLES = 300


def compact_sampled(stack, model, phi_target, *, record_phi=(), mesh=None, samples=SAMPLES, rule="exact",
                    max_iterations=BUDGET):
    """Compact a shear-model stack to ``phi_target`` by solving the equilibrium at sampled platen
    positions directly (no event path): the same states as :func:`~smcflow.compaction.compact`
    (``rule="exact"``) at those positions, found by a warm-started primal–dual active set.

    Parameters
    ----------
    stack, model, phi_target, record_phi, mesh
        As for :func:`~smcflow.compaction.compact`; ``model`` must be the shear model.
    samples : int
        Platen positions solved, equally spaced in τ up to the target (the record points are added).
        More samples: fewer active-set changes per position (each iteration is a factorisation).
    rule : {"exact"}
        Only the exact rule: the listing's (contacts never open) depends on the path.
    max_iterations : int
        Active-set iterations allowed per position (:class:`ConvergenceError` beyond).

    Returns
    -------
    CompactionResult
        ``tau``, ``phi``, ``platen_force``, ``active``, ``contacts`` per sampled position (``kind``
        0), ``states`` at the record points and the target, ``refactorizations`` = factorisations
        (one per active-set iteration).
    """
    from smcflow.compaction import solver as sv
    from smcflow.compaction.beam import BeamModel
    from smcflow.errors import InputError

    if not isinstance(model, BeamModel) or model.kind != "shear":
        raise InputError(f"model: the sampled mode solves the shear model's spring network, got "
                         f"{getattr(model, 'kind', type(model).__name__)!r}; use compact() (the event path)")
    if rule != "exact":
        raise InputError(f"rule: the sampled mode has only the exact rule (contacts open when their force would "
                         f"turn tensile); the listing's rule {rule!r} depends on the path: use compact()")
    samples = integer("samples", samples, 1)
    max_iterations = integer("max_iterations", max_iterations, 1)
    t0 = time.perf_counter()
    run = sv._prepare(stack, model, phi_target, record_phi, mesh, rule, True, None, None)
    eq = SampledEquilibrium(run.mesh, run.gs, np.asarray(stack.layer), max_iterations)
    taus = np.union1d(np.linspace(0.0, run.rec_tau[-1], samples + 1)[1:], run.rec_tau)
    rec = set(run.rec_tau)
    table = {key: [] for key in ("tau", "platen_force", "active", "contacts")}
    states = []
    for tau in taus:
        sol = eq.solve_at(float(tau))
        for key, value in _sample_row(run.mesh, float(tau), eq.active, sol.lam).items():
            table[key].append(value)
        if float(tau) in rec:
            states.append(sv.CompactionState(phi=float(run.mesh.phi(tau)), tau=float(tau), deflection=sol.v,
                                             rotation=None, force=sol.lam, gap=sol.gap, mesh=run.mesh))
    tau_ = np.array(table["tau"])
    return sv.CompactionResult(tau=tau_, phi=run.mesh.phi(tau_), platen_force=np.array(table["platen_force"]),
                               active=np.array(table["active"], np.int64),
                               contacts=np.array(table["contacts"], np.int64), kind=np.zeros(tau_.size, np.int8),
                               states=states, mesh=run.mesh, model=model, seconds=time.perf_counter() - t0,
                               refactorizations=eq.factorizations, factor_seconds=eq.factor_seconds)


def _sample_row(mesh, tau, active, lam):
    """τ, platen force, active rows and active contacts of one sampled position."""
    return dict(tau=tau, platen_force=float(lam[mesh.con_kind == TOP].sum()), active=int(active.sum()),
                contacts=int(np.sum(active & (mesh.con_kind == CONTACT))))


def state_difference(a, b) -> dict:
    """How far apart two states of the same mesh are in what the QP determines (:func:`unique_part`).

    Returns
    -------
    dict
        ``force_l2``: ‖Δλ‖₂ / ‖λ‖₂ over every row; ``force_max``: max |Δλ| / the platen force (the
        load the stack carries); ``force_max_of_max``: max |Δλ| / max λ (the strictest, at the
        round-off of the forces of very short elements, ~1e-10); ``deflection``: max |ΔV| over the
        nodes of the loaded bundles / the platen gap; ``platen_force``: relative difference;
        ``same_loaded``: both states load the same bundles.
    """
    lam_a, _, loaded_a = unique_part(a.mesh, a.force, a.deflection)
    lam_b, _, loaded_b = unique_part(b.mesh, b.force, b.deflection)
    d = np.abs(lam_a - lam_b)
    return dict(force_l2=float(np.linalg.norm(d) / np.linalg.norm(lam_a)),
                force_max=float(d.max() / a.platen_force), force_max_of_max=float(d.max() / lam_a.max()),
                deflection=float(np.abs(a.deflection - b.deflection)[loaded_a].max() / a.mesh.height),
                platen_force=float(abs(a.platen_force - b.platen_force) / a.platen_force),
                same_loaded=bool(np.array_equal(loaded_a, loaded_b)))
