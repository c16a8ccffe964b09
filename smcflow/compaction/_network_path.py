"""The event loop of the shear-model path, compiled (numba), on the spring network.

Same algorithm as the generic loop of :mod:`smcflow.compaction.solver` (rates, next event by the
candidate scan, advance, activation or release, Murty's rule and the anti-cycling guard at
degenerate points), run without leaving compiled code from one event to the next: it returns to
the Python driver only to refresh the candidate rows, to refactorise, at a record point or every
``progress_every`` events. Each event costs one dense border solve and one back solve with the
base factor, a sparse forward solve per new border slot (:mod:`smcflow.compaction._network`) and
one pass over arrays aligned with the candidate rows; an event that hangs a bundle with no other
active row on one row skips the solve (that bundle carries no load, nothing else changes).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from smcflow.compaction import _kernels as kr
from smcflow.compaction import _network as nw
from smcflow.compaction import _policy as pol
from smcflow.compaction._policy import ACTIVE_ROWS, CONTACTS, EVENTS, FORCE_REFACTOR, STALE

#: return codes of :func:`run`
RECORD, PASS, REFACTOR, SINGULAR, NOEVENT, MAXEV, EVFULL, CYCLE, FOREST, PROGRESS = range(10)
OK = -1   # (internal: no return needed)
#: the loop's floats ``fs`` (its counters ``st``: :mod:`smcflow.compaction._policy`): platen travel τ, travel budget before a candidate refresh, closing-rate bound
TAU, BUDGET, BOUND = range(3)


class CandRows(NamedTuple):
    """The candidate rows (sorted) and arrays aligned with them (:func:`candidates`)."""
    row: np.ndarray     # row ids
    pos: np.ndarray     # row id → position (−1: not a candidate)
    cn0: np.ndarray     # the row's (≤ 2) nodes, as positions in the node subset (−1 none)
    cn1: np.ndarray
    cc0: np.ndarray     # ∂g/∂V at them
    cc1: np.ndarray
    crate: np.ndarray   # ∂g/∂τ
    ctop: np.ndarray    # top-platen row
    gc: np.ndarray      # gap
    flag: np.ndarray    # 0 open, 1 active, 2 open but frozen


class NodeSubset(NamedTuple):
    """The nodes of the candidate rows, the bundle starts and the network's chains."""
    nodes: np.ndarray      # node ids (sorted)
    node_map: np.ndarray   # node id → position (−1: not in the subset)
    base: tuple            # base interpolation (i0, w0, i1, w1, c) gathered on the subset
    s: np.ndarray          # abscissae
    bundle: np.ndarray     # bundles
    start_pos: np.ndarray  # positions of the bundle starts
    start: np.ndarray      # range of each bundle in the subset (nb + 1)


class PathState(NamedTuple):
    """What the path carries from one call of :func:`run` to the next (the driver reads it)."""
    lam: np.ndarray         # force of every row
    modes: np.ndarray       # rigid modes of every bundle (nb × 2)
    mode_rate: np.ndarray   # translation rate of every bundle
    frozen: np.ndarray      # rows that may not close before the platen moves (_policy)
    toggle_cnt: np.ndarray  # zero-step toggles per row, and the toggled rows (_policy)
    toggled: np.ndarray
    st: np.ndarray          # counters (int64, _policy: N_TOGGLED … STALE)
    fs: np.ndarray          # floats: TAU, BUDGET, BOUND
    ev: np.ndarray          # per event: τ, platen force, active rows, contacts (capacity × 4)
    ev_kind: np.ndarray     # per event: 1 closes, 2 releases


class LoopOptions(NamedTuple):
    """Constants of a compaction run."""
    kappa: float            # scale of the constraint rows (ShearNetwork.kappa)
    refactor_every: int     # largest border before refactorising
    tol_rate: float         # zero tests of gap and force rates, and of platen steps (solver._tolerances)
    tol_lam: float
    tiny: float
    release: bool           # the exact path (False: the listing's rule, contacts never open)
    bond_touching: bool     # the listing's rule: every touching row active
    max_events: int
    progress_every: int     # return PROGRESS every this many events (0: never)


class Scratch(NamedTuple):
    """Work arrays of the solve: node rates and nodal residuals on the subset, forest peeling."""
    du: np.ndarray
    res: np.ndarray
    lam_act: np.ndarray
    pos: np.ndarray


class Aligned(NamedTuple):
    """Per-row state aligned with the candidate rows, and per-node counts on the subset."""
    lam_c: np.ndarray       # force
    lr_c: np.ndarray        # force rate
    grc: np.ndarray         # gap rate
    na: np.ndarray          # active rows at each subset node
    ca: np.ndarray          # the active contact at each subset node (−1 none, −2 several)
    in_sub: np.ndarray      # subset node in the network's chains


@njit(cache=True)
def run(MT, BT, DT, cr, sub, scr, path, o, tau_stop):
    """Run events until the platen reaches ``tau_stop`` or the driver is needed; returns a code.

    ``cr``: the candidate rows and the arrays aligned with them (:class:`CandRows`); ``sub``: the
    node subset (:class:`NodeSubset`), which holds every node of the network's chains; ``path``:
    the state carried between calls (:class:`PathState`; ``lam`` is read on entry and written
    back on return); ``o``: the run's constants (:class:`LoopOptions`). All the per-row work of an
    event runs over arrays aligned with the candidate rows.
    """
    flag, lam = cr.flag, path.lam
    ncand, nsub = cr.row.size, sub.nodes.size
    A = Aligned(np.zeros(ncand), np.zeros(ncand), np.zeros(ncand), np.zeros(nsub, np.int64),
                -np.ones(nsub, np.int64), np.empty(nsub, np.bool_))
    for t in range(ncand):
        if flag[t] == 1:
            A.lam_c[t] = lam[cr.row[t]]
            _count_at(A.na, A.ca, cr.cn0[t], cr.cn1[t], cr.row[t], 1)
    for k in range(nsub):
        A.in_sub[k] = DT.in_set[sub.nodes[k]]
    code = _loop(MT, BT, DT, cr, sub, scr, A, path, o, tau_stop)
    for t in range(ncand):
        lam[cr.row[t]] = A.lam_c[t]
    return code


@njit(cache=True)
def _count_at(na, ca, k0, k1, c, sign):
    """Active rows (na) and the active contact (ca: row, −1 none, −2 several) at subset nodes."""
    na[k0] += sign
    if k1 >= 0:
        na[k1] += sign
        for k in (k0, k1):
            if sign > 0:
                ca[k] = c if ca[k] == -1 else -2
            elif ca[k] == c:
                ca[k] = -1


@njit(cache=True)
def _force_rates_aligned(flag, cn0, cn1, cc0, cc1, na, ca, cpos, res, lr_c):
    """Force rates of the active candidate rows from the nodal residuals ``res`` when each
    crossing's rows form a path platen–node–contact–node–platen: a contact is resolved at its end
    that carries no other active row, then a platen row at its node (minus the contact there).
    False if a node does not fit (the general forest peeling then applies)."""
    for t in range(flag.size):
        if flag[t] != 1 or cn1[t] < 0:
            continue
        k0, k1 = cn0[t], cn1[t]
        if na[k0] == 1:
            lr_c[t] = res[k0] / cc0[t]
        elif na[k1] == 1:
            lr_c[t] = res[k1] / cc1[t]
        else:
            return False
    for t in range(flag.size):
        if flag[t] != 1 or cn1[t] >= 0:
            continue
        k = cn0[t]
        if na[k] == 1:
            lr_c[t] = res[k] / cc0[t]
        elif na[k] == 2 and ca[k] >= 0:
            tc = cpos[ca[k]]
            coef = cc0[tc] if cn0[tc] == k else cc1[tc]
            lr_c[t] = (res[k] - coef * lr_c[tc]) / cc0[t]
        else:
            return False
    return True


@njit(cache=True)
def _loop(MT, BT, DT, cr, sub, scr, A, path, o, tau_stop):
    st, fs, cnt = path.st, path.fs, DT.cnt
    hang = -1                  # a bundle that has just been hung on its first row (_hanging)
    hang_rate = 0.0
    hang_row = -1
    ftop = _top_sum(cr, A.lam_c)    # platen force and its rate
    ftop_rate = 0.0
    while True:
        if cnt[0] >= o.refactor_every or (st[FORCE_REFACTOR] != 0 and cnt[0] > 0):
            st[FORCE_REFACTOR] = 0
            return REFACTOR
        st[FORCE_REFACTOR] = 0
        if hang_row >= 0:
            _hang_rates(MT, cr, sub, scr, A, path, hang, hang_rate, hang_row)
            hang_row = -1
        else:
            code = _solve_rates(MT, BT, DT, cr, sub, scr, A, path)
            if code != OK:
                return code
            ftop_rate = _top_sum(cr, A.lr_c)
        # by the maximum principle of the network −1 ≤ V̇ ≤ 0: no row closes faster than the platen
        bound = max(kr.closing_rate_bound(scr.du), 1.0)
        fs[BOUND] = bound
        step, row, kind = _ratio_test(cr, scr.du, A, o)
        tau = fs[TAU]
        if min(step, tau_stop - tau) * bound > fs[BUDGET]:
            return PASS
        stop = tau_stop <= tau + step
        d = (tau_stop if stop else tau + step) - tau
        if d > 0:
            _advance(cr, A, path, d)
            ftop += ftop_rate * d
            fs[TAU] = tau + d
            fs[BUDGET] -= d * bound
        if stop:
            return RECORD
        if row < 0:
            return NOEVENT
        # Murty's rule at degenerate points (zero steps) and the anti-cycling guard
        if not pol.degenerate_step(step, o.tiny, row, kind, st, path.toggled, path.toggle_cnt, path.frozen,
                                   cr.pos, cr.flag):
            return CYCLE
        t_row = cr.pos[row]
        if kind == 1:
            if not o.bond_touching:
                hang, hang_row, hang_rate = _hanging(MT, DT, cr, scr.du, row, t_row)
            _activate_at(MT, BT, DT, o.kappa, t_row, cr, A, st)
            if o.bond_touching:      # the listing's rule: every touching row is active
                for t in range(cr.row.size):
                    if cr.gc[t] <= pol.TOUCH_GAP and cr.flag[t] != 1:
                        _activate_at(MT, BT, DT, o.kappa, t, cr, A, st)
        else:
            if cr.ctop[t_row]:
                ftop -= A.lam_c[t_row]
            _release_at(MT, BT, DT, o.kappa, t_row, cr, A, path)
        code = _record(path, ftop, kind, o)
        if code != OK:
            return code


@njit(cache=True)
def _top_sum(cr, x):
    """Sum of ``x`` (aligned with the candidate rows) over the active top-platen rows."""
    f = 0.0
    for t in range(cr.row.size):
        if cr.flag[t] == 1 and cr.ctop[t]:
            f += x[t]
    return f


@njit(cache=True)
def _solve_rates(MT, BT, DT, cr, sub, scr, A, path):
    """Node rates on the subset, force rates of the active rows and bundle translation rates."""
    if not nw.solve_border(BT, DT):
        return SINGULAR
    du = scr.du
    nw.node_rates_subset(DT, sub.base, sub.nodes, sub.start, sub.s, A.in_sub, du)
    nw._chain_residual(sub.bundle, sub.s, A.in_sub, MT.gs, du, scr.res)
    if not _force_rates_aligned(cr.flag, cr.cn0, cr.cn1, cr.cc0, cr.cc1, A.na, A.ca, cr.pos, scr.res, A.lr_c):
        a = DT.act[:DT.cnt[3]]
        if not nw._force_rates(a, MT.con_node, MT.con_coef, sub.node_map, scr.res, scr.lam_act, scr.pos):
            return FOREST
        for t in range(a.size):
            A.lr_c[cr.pos[a[t]]] = scr.lam_act[t]
    for b in range(sub.start_pos.size):
        path.mode_rate[b] = du[sub.start_pos[b]]
    return OK


@njit(cache=True)
def _hanging(MT, DT, cr, du, row, t_row):
    """Does closing ``row`` hang a bundle that has no active row (a fresh or pinned one)? Then
    (bundle, row, its translation rate); (−1, row, 0) for two free bundles tied together (both
    stay); (−1, −1, 0) if not."""
    con_coef, con_rate, bundle_rows = MT.con_coef, MT.con_rate, DT.bundle_rows
    b0, b1 = MT.row_bundles[row, 0], MT.row_bundles[row, 1]
    if b1 < 0:
        if bundle_rows[b0] == 0:
            return b0, row, -con_rate[row] / con_coef[row, 0]
    elif bundle_rows[b0] == 0 and bundle_rows[b1] == 0:
        return -1, row, 0.0
    elif bundle_rows[b1] == 0:
        return b1, row, -(con_rate[row] + con_coef[row, 0] * du[cr.cn0[t_row]]) / con_coef[row, 1]
    elif bundle_rows[b0] == 0:
        return b0, row, -(con_rate[row] + con_coef[row, 1] * du[cr.cn1[t_row]]) / con_coef[row, 0]
    return -1, -1, 0.0


@njit(cache=True)
def _hang_rates(MT, cr, sub, scr, A, path, hang, hang_rate, hang_row):
    """The last event hung a bundle with no other active row on one row: it carries no load (its
    only force is zero by equilibrium) and translates with its support, and nothing else changes,
    so only its node rates are updated (the border already holds the new row for the next solve)."""
    if hang >= 0:
        for n in range(MT.bundle_start[hang], MT.bundle_start[hang + 1]):
            k = sub.node_map[n]
            if k >= 0:
                scr.du[k] = hang_rate
        path.mode_rate[hang] = hang_rate
    A.lr_c[cr.pos[hang_row]] = 0.0


@njit(cache=True)
def _ratio_test(cr, du, A, o):
    """Next event, one pass in row order: an open row closes (kind 1) or an active row's force
    vanishes (kind 2); (step, row, kind), row −1 if none. Writes the gap rates of the open rows
    (kr.earlier: ties at zero steps go to the least row index, Murty's rule)."""
    flag, cn0, cn1, lr_c, grc = cr.flag, cr.cn0, cr.cn1, A.lr_c, A.grc
    step = np.inf
    best_rate = 0.0
    row = -1
    kind = 0
    for t in range(cr.row.size):
        f = flag[t]
        if f == 1:
            lr = lr_c[t]
            if o.release and lr < -o.tol_lam:
                s_ = max(A.lam_c[t], 0.0) / (-lr)
                if kr.earlier(s_, -lr, step, best_rate):
                    step, best_rate, row, kind = s_, -lr, cr.row[t], 2
            continue
        r = cr.crate[t] + cr.cc0[t] * du[cn0[t]]
        if cn1[t] >= 0:
            r += cr.cc1[t] * du[cn1[t]]
        grc[t] = r
        if f == 0 and r < -o.tol_rate:
            s_ = max(cr.gc[t], 0.0) / (-r)
            if kr.earlier(s_, -r, step, best_rate):
                step, best_rate, row, kind = s_, -r, cr.row[t], 1
    return step, row, kind


@njit(cache=True)
def _advance(cr, A, path, d):
    """Move the forces, the gaps and the bundle modes along their rates by a platen step d."""
    for t in range(cr.row.size):
        if cr.flag[t] == 1:
            A.lam_c[t] += A.lr_c[t] * d
        else:
            cr.gc[t] += A.grc[t] * d
    for b in range(path.modes.shape[0]):
        path.modes[b, 0] += path.mode_rate[b] * d


@njit(cache=True)
def _record(path, ftop, kind, o):
    """Record the event; the code the driver is needed for (OK: none)."""
    st, ev = path.st, path.ev
    n = st[EVENTS]
    ev[n, 0] = path.fs[TAU]
    ev[n, 1] = ftop
    ev[n, 2] = st[ACTIVE_ROWS]
    ev[n, 3] = st[CONTACTS]
    path.ev_kind[n] = kind
    st[EVENTS] = n + 1
    if st[EVENTS] > o.max_events:
        return MAXEV
    if st[STALE] != 0:
        return REFACTOR
    if st[EVENTS] == ev.shape[0]:
        return EVFULL
    if o.progress_every > 0 and st[EVENTS] % o.progress_every == 0:
        return PROGRESS
    return OK


@njit(cache=True)
def _room(BT, DT, c, activating, st):
    """Whether the border has room for the activation/release of row c; if not (or if it is
    already stale), only the active set is updated and the border is stale until refactorised."""
    if st[STALE] == 0 and DT.cnt[0] + nw.slots_needed(BT, DT, c, activating) > DT.key_type.size:
        st[STALE] = 1
    return st[STALE] == 0


@njit(cache=True)
def _activate_at(MT, BT, DT, kappa, t, cr, A, st):
    """Activate the candidate row at position t (its nodes join the network)."""
    c = cr.row[t]
    cr.gc[t] = 0.0
    cr.flag[t] = 1
    A.lam_c[t] = 0.0
    A.lr_c[t] = 0.0
    _count_at(A.na, A.ca, cr.cn0[t], cr.cn1[t], c, 1)
    A.in_sub[cr.cn0[t]] = True
    if cr.cn1[t] >= 0:
        A.in_sub[cr.cn1[t]] = True
    nw.activate_row(MT, BT, DT, kappa, c, _room(BT, DT, c, True, st))
    st[CONTACTS] += 1 if cr.cn1[t] >= 0 else 0
    st[ACTIVE_ROWS] += 1


@njit(cache=True)
def _release_at(MT, BT, DT, kappa, t, cr, A, path):
    """Release the active candidate row at position t (its force vanished)."""
    c, st = cr.row[t], path.st
    A.lam_c[t] = 0.0
    A.lr_c[t] = 0.0
    cr.gc[t] = 0.0
    cr.flag[t] = 2 if path.frozen[c] else 0
    _count_at(A.na, A.ca, cr.cn0[t], cr.cn1[t], c, -1)
    nw.release_row(MT, BT, DT, kappa, c, _room(BT, DT, c, False, st))
    st[CONTACTS] -= 1 if cr.cn1[t] >= 0 else 0
    st[ACTIVE_ROWS] -= 1


@njit(cache=True)
def candidates(MT, con_g0, v, tau, is_active, frozen, band, in_set):
    """Gaps of every row from the deflections ``v``; the candidate rows (gap ≤ band, and the
    active ones), the arrays of :func:`run` aligned with them, their nodes (with the bundle
    starts and the nodes of the network's chains, ``in_set``) and the map node → position."""
    con_node, con_coef, con_rate, is_top = MT.con_node, MT.con_coef, MT.con_rate, MT.is_top
    starts = MT.bundle_start[:-1]
    nn = in_set.size
    nc = con_g0.size
    gap = np.empty(nc)
    ncand = 0
    for c in range(nc):
        n1 = con_node[c, 1]
        g = con_g0[c] + con_coef[c, 0] * v[con_node[c, 0]] + con_rate[c] * tau
        if n1 >= 0:
            g += con_coef[c, 1] * v[n1]
        if is_active[c] and g < 0.0:
            g = 0.0
        gap[c] = g
        if g <= band or is_active[c]:
            ncand += 1
    cand = np.empty(ncand, np.int64)
    cpos = -np.ones(nc, np.int64)
    node_map = -np.ones(nn, np.int64)
    t = 0
    for c in range(nc):
        if gap[c] <= band or is_active[c]:
            cand[t] = c
            cpos[c] = t
            t += 1
            node_map[con_node[c, 0]] = 0
            if con_node[c, 1] >= 0:
                node_map[con_node[c, 1]] = 0
    for b in range(starts.size):
        node_map[starts[b]] = 0
    for n in range(nn):
        if in_set[n]:
            node_map[n] = 0
    m = 0
    for n in range(nn):
        if node_map[n] == 0:
            m += 1
    nodes = np.empty(m, np.int64)
    m = 0
    for n in range(nn):
        if node_map[n] == 0:
            nodes[m] = n
            node_map[n] = m
            m += 1
    cn0 = np.empty(ncand, np.int64)
    cn1 = np.empty(ncand, np.int64)
    cc0 = np.empty(ncand)
    cc1 = np.empty(ncand)
    crate = np.empty(ncand)
    ctop = np.empty(ncand, np.bool_)
    gc = np.empty(ncand)
    flag = np.zeros(ncand, np.int64)
    for t in range(ncand):
        c = cand[t]
        cn0[t] = node_map[con_node[c, 0]]
        cn1[t] = node_map[con_node[c, 1]] if con_node[c, 1] >= 0 else -1
        cc0[t] = con_coef[c, 0]
        cc1[t] = con_coef[c, 1]
        crate[t] = con_rate[c]
        ctop[t] = is_top[c]
        gc[t] = gap[c]
        flag[t] = 1 if is_active[c] else (2 if frozen[c] else 0)
    return cand, (cn0, cn1, cc0, cc1, crate, ctop, gc, flag), cpos, nodes, node_map
