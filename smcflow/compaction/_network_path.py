"""The event loop of the shear-model path, compiled (numba), on the spring network.

The same walk as the contact-space loop of :mod:`smcflow.compaction.solver`, with the same event
policy (:mod:`smcflow.compaction._policy`: candidate rows, ratio test, advance, Murty's rule and
the anti-cycling guard at degenerate points, activation and release), run without leaving
compiled code from one event to the next: it returns to
the Python driver only to refresh the candidate rows, to refactorise, at a record point or every
``progress_every`` events. Each event costs one border solve (an updated LDLᵀ factor,
:mod:`smcflow.compaction._schur_factor`) and one back solve with the base factor, a sparse forward
solve per new border slot (:mod:`smcflow.compaction._network`) and
one pass over arrays aligned with the candidate rows; an event that hangs a bundle with no other
active row on one row skips the solve (that bundle carries no load, nothing else changes).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from smcflow.compaction import _kernels as kr
from smcflow.compaction import _network as nw
from smcflow.compaction import _policy as pol
from smcflow.compaction._jit import inner, kernel
from smcflow.compaction._network import BORDER, N_ACTIVE
from smcflow.compaction._policy import (ACTIVE, ACTIVE_ROWS, BOUND, CONTACTS, EVENTS, FORCE_REFACTOR, RELEASES,
                                        STALE, TAU)

#: return codes of :func:`run`
RECORD, PASS, REFACTOR, SINGULAR, NOEVENT, MAXEV, EVFULL, CYCLE, FOREST, PROGRESS = range(10)
OK = -1   # (internal: no return needed)
#: the columns of the event table ``PathState.ev``: platen travel, platen force, active rows, contacts
EV_TAU, EV_FORCE, EV_ROWS, EV_CONTACTS = range(4)
N_EV_COLUMNS = 4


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
    modes: np.ndarray       # rigid modes of every bundle (nb × 2: kr.TRANSLATION, kr.ROTATION)
    mode_rate: np.ndarray   # translation rate of every bundle
    guard: pol.Guard        # anti-cycling state over the rows (_policy.degenerate_step)
    st: np.ndarray          # counters (int64, _policy: N_TOGGLED … STALE)
    fs: np.ndarray          # floats (_policy: TAU, BUDGET, BOUND)
    ev: np.ndarray          # per event (capacity × N_EV_COLUMNS): EV_TAU, EV_FORCE, EV_ROWS, EV_CONTACTS
    ev_kind: np.ndarray     # per event: _policy.CLOSES or RELEASES


class LoopOptions(NamedTuple):
    """Constants of a compaction run."""
    kappa: float            # scale of the constraint rows (ShearNetwork.kappa)
    refactor_every: int     # largest border before refactorising
    rules: pol.Rules        # the walk's zero tests and rule (_policy.Rules)
    max_events: int
    progress_every: int     # return PROGRESS every this many events (0: never)


class Scratch(NamedTuple):
    """Work arrays on the node subset: node rates and nodal residuals, forest peeling, and the
    per-node counts of the active rows (filled by :func:`run`)."""
    du: np.ndarray
    res: np.ndarray
    lam_act: np.ndarray
    pos: np.ndarray
    na: np.ndarray          # active rows at each subset node
    ca: np.ndarray          # the active contact at each subset node (−1 none, −2 several)
    in_sub: np.ndarray      # subset node in the network's chains


def scratch(n_nodes, n_rows, pos):
    """:class:`Scratch` for a node subset of ``n_nodes`` (``pos``: the network's scratch over all nodes)."""
    return Scratch(np.empty(n_nodes), np.empty(n_nodes), np.empty(n_rows), pos, np.zeros(n_nodes, np.int64),
                   -np.ones(n_nodes, np.int64), np.empty(n_nodes, np.bool_))


@kernel
def run(MT, BT, DT, cr, sub, scr, path, o, tau_stop):
    """Run events until the platen reaches ``tau_stop`` or the driver is needed; returns a code.

    ``cr``: the candidate rows and the arrays aligned with them (:class:`_policy.Candidates`);
    ``sub``: the node subset (:class:`NodeSubset`), which holds every node of the network's chains;
    ``path``: the state carried between calls (:class:`PathState`; ``lam`` is read on entry and
    written back on return); ``o``: the run's constants (:class:`LoopOptions`). All the per-row
    work of an event runs over arrays aligned with the candidate rows.
    """
    flag, lam = cr.flag, path.lam
    ncand, nsub = cr.row.size, sub.nodes.size
    rs = pol.row_state(ncand)
    scr.na[:] = 0
    scr.ca[:] = -1
    for t in range(ncand):
        if flag[t] == ACTIVE:
            rs.lam[t] = lam[cr.row[t]]
            _count_at(scr.na, scr.ca, cr.cn0[t], cr.cn1[t], cr.row[t], 1)
    for k in range(nsub):
        scr.in_sub[k] = DT.in_set[sub.nodes[k]]
    code = _loop(MT, BT, DT, cr, rs, sub, scr, path, o, tau_stop)
    for t in range(ncand):
        lam[cr.row[t]] = rs.lam[t]
    return code


@inner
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


@inner
def _force_rates_aligned(cr, scr, lam_rate):
    """Force rates of the active candidate rows from the nodal residuals ``scr.res`` when each
    crossing's rows form a path platen–node–contact–node–platen: a contact is resolved at its end
    that carries no other active row, then a platen row at its node (minus the contact there).
    False if a node does not fit (the general forest peeling then applies)."""
    flag, cn0, cn1, cc0, cc1 = cr.flag, cr.cn0, cr.cn1, cr.cc0, cr.cc1
    na, ca, res = scr.na, scr.ca, scr.res
    for t in range(flag.size):
        if flag[t] != ACTIVE or cn1[t] < 0:
            continue
        k0, k1 = cn0[t], cn1[t]
        if na[k0] == 1:
            lam_rate[t] = res[k0] / cc0[t]
        elif na[k1] == 1:
            lam_rate[t] = res[k1] / cc1[t]
        else:
            return False
    for t in range(flag.size):
        if flag[t] != ACTIVE or cn1[t] >= 0:
            continue
        k = cn0[t]
        if na[k] == 1:
            lam_rate[t] = res[k] / cc0[t]
        elif na[k] == 2 and ca[k] >= 0:
            tc = cr.pos[ca[k]]
            coef = cc0[tc] if cn0[tc] == k else cc1[tc]
            lam_rate[t] = (res[k] - coef * lam_rate[tc]) / cc0[t]
        else:
            return False
    return True


@inner(inline=True)
def _loop(MT, BT, DT, cr, rs, sub, scr, path, o, tau_stop):
    st, fs, cnt = path.st, path.fs, DT.cnt
    hang = (-1, 0.0, -1)       # a bundle just hung on its first row, its rate, the row (_hanging)
    ftop = pol.top_sum(cr, rs.lam)    # platen force and its rate
    ftop_rate = 0.0
    while True:
        if cnt[BORDER] >= o.refactor_every or (st[FORCE_REFACTOR] != 0 and cnt[BORDER] > 0):
            st[FORCE_REFACTOR] = 0
            return REFACTOR
        st[FORCE_REFACTOR] = 0
        if hang[2] >= 0:
            _hang_rates(MT, cr, rs, sub, scr, path, hang)
            hang = (-1, 0.0, -1)
        else:
            code = _solve_rates(MT, BT, DT, cr, rs, sub, scr, path)
            if code != OK:
                return code
            ftop_rate = pol.top_sum(cr, rs.lam_rate)
        fs[BOUND] = pol.closing_bound(scr.du, o.rules)
        step, row, kind = pol.ratio_test(cr, rs, scr.du, o.rules)
        if pol.needs_refresh(step, tau_stop, fs):
            return PASS
        d, stop = pol.advance_to(cr, rs, fs, step, tau_stop)
        if d > 0:
            for b in range(path.modes.shape[0]):
                path.modes[b, kr.TRANSLATION] += path.mode_rate[b] * d
            ftop += ftop_rate * d
        if stop:
            return RECORD
        if row < 0:
            return NOEVENT
        if not pol.degenerate_step(step, row, kind, st, path.guard, cr, o.rules.tiny):
            return CYCLE
        ftop, hang = _event(MT, BT, DT, cr, rs, scr, path, o, (row, kind, ftop))
        code = _record(path, ftop, kind, o)
        if code != OK:
            return code


@inner(inline=True)
def _event(MT, BT, DT, cr, rs, scr, path, o, event):
    """Activate or release the event's row (``event``: row, kind, platen force); returns the platen
    force after it and the bundle it hangs (:func:`_hanging`)."""
    row, kind, ftop = event
    hang = (-1, 0.0, -1)
    t_row = cr.pos[row]
    if kind == RELEASES:
        if cr.ctop[t_row]:
            ftop -= rs.lam[t_row]
        _release_at(MT, BT, DT, o, t_row, cr, rs, scr, path)
        return ftop, hang
    if not o.rules.bond_touching:
        hang = _hanging(MT, DT, cr, scr.du, row, t_row)
    _activate_at(MT, BT, DT, o, t_row, cr, rs, scr, path.st)
    if o.rules.bond_touching:      # the listing's rule: every touching row is active
        for t in pol.touching_rows(cr):
            _activate_at(MT, BT, DT, o, t, cr, rs, scr, path.st)
    return ftop, hang


@inner(inline=True)
def _solve_rates(MT, BT, DT, cr, rs, sub, scr, path):
    """Node rates on the subset, force rates of the active rows and bundle translation rates."""
    if not nw.solve_border(BT, DT):
        return SINGULAR
    du = scr.du
    nw.node_rates_subset(DT, sub.base, sub.nodes, sub.start, sub.s, scr.in_sub, du)
    nw._chain_residual(sub.bundle, sub.s, scr.in_sub, MT.gs, du, scr.res)
    if not _force_rates_aligned(cr, scr, rs.lam_rate):
        a = DT.act[:DT.cnt[N_ACTIVE]]
        if not nw._force_rates(a, MT.con_node, MT.con_coef, sub.node_map, scr.res, scr.lam_act, scr.pos):
            return FOREST
        for t in range(a.size):
            rs.lam_rate[cr.pos[a[t]]] = scr.lam_act[t]
    for b in range(sub.start_pos.size):
        path.mode_rate[b] = du[sub.start_pos[b]]
    return OK


@inner
def _hanging(MT, DT, cr, du, row, t_row):
    """Does closing ``row`` hang a bundle that has no active row (a fresh or pinned one)? Then
    (bundle, its translation rate, row); (−1, 0, row) for two free bundles tied together (both
    stay); (−1, 0, −1) if not."""
    con_coef, con_rate, bundle_rows = MT.con_coef, MT.con_rate, DT.bundle_rows
    b0, b1 = MT.row_bundles[row, 0], MT.row_bundles[row, 1]
    if b1 < 0:
        if bundle_rows[b0] == 0:
            return b0, -con_rate[row] / con_coef[row, 0], row
    elif bundle_rows[b0] == 0 and bundle_rows[b1] == 0:
        return -1, 0.0, row
    elif bundle_rows[b1] == 0:
        return b1, -(con_rate[row] + con_coef[row, 0] * du[cr.cn0[t_row]]) / con_coef[row, 1], row
    elif bundle_rows[b0] == 0:
        return b0, -(con_rate[row] + con_coef[row, 1] * du[cr.cn1[t_row]]) / con_coef[row, 0], row
    return -1, 0.0, -1


@inner
def _hang_rates(MT, cr, rs, sub, scr, path, hang):
    """The last event hung a bundle with no other active row on one row (``hang``: bundle, rate,
    row): it carries no load (its only force is zero by equilibrium) and translates with its
    support, and nothing else changes, so only its node rates are updated (the border already
    holds the new row for the next solve)."""
    b, rate, row = hang
    if b >= 0:
        for n in range(MT.bundle_start[b], MT.bundle_start[b + 1]):
            k = sub.node_map[n]
            if k >= 0:
                scr.du[k] = rate
        path.mode_rate[b] = rate
    rs.lam_rate[cr.pos[row]] = 0.0


@inner
def _record(path, ftop, kind, o):
    """Record the event; the code the driver is needed for (OK: none)."""
    st, ev = path.st, path.ev
    n = st[EVENTS]
    ev[n, EV_TAU] = path.fs[TAU]
    ev[n, EV_FORCE] = ftop
    ev[n, EV_ROWS] = st[ACTIVE_ROWS]
    ev[n, EV_CONTACTS] = st[CONTACTS]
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


@inner
def _room(BT, DT, c, activating, st):
    """Whether the border has room for the activation/release of row c; if not (or if it is
    already stale), only the active set is updated and the border is stale until refactorised."""
    if st[STALE] == 0 and DT.cnt[BORDER] + nw.slots_needed(BT, DT, c, activating) > DT.key_type.size:
        st[STALE] = 1
    return st[STALE] == 0


@inner
def _activate_at(MT, BT, DT, o, t, cr, rs, scr, st):
    """Activate the candidate row at position t (its nodes join the network)."""
    c = cr.row[t]
    pol.mark_active(cr, rs, t, st)
    _count_at(scr.na, scr.ca, cr.cn0[t], cr.cn1[t], c, 1)
    scr.in_sub[cr.cn0[t]] = True
    if cr.cn1[t] >= 0:
        scr.in_sub[cr.cn1[t]] = True
    nw.activate_row(MT, BT, DT, o.kappa, c, _room(BT, DT, c, True, st))


@inner(inline=True)
def _release_at(MT, BT, DT, o, t, cr, rs, scr, path):
    """Release the active candidate row at position t (its force vanished)."""
    c, st = cr.row[t], path.st
    pol.mark_released(cr, rs, t, st, path.guard)
    _count_at(scr.na, scr.ca, cr.cn0[t], cr.cn1[t], c, -1)
    nw.release_row(MT, BT, DT, o.kappa, c, _room(BT, DT, c, False, st))
