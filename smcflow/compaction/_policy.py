"""The event policy of the exact path, written once for both event loops.

The contact-space loop (:func:`smcflow.compaction.solver._compact_contact`, Python driving numba
kernels) and the spring-network loop (:func:`smcflow.compaction._network_path.run`, compiled)
differ in how they solve the rate problem, not in how they walk the path. Both call the compiled
functions defined here (numba functions are callable from Python too: one definition, one set of
constants), over the same arrays aligned with the candidate rows (:class:`Candidates`,
:class:`RowState`):

* the candidate rows (:func:`candidates`): only rows whose gap is below a band are scanned; a row
  outside cannot close before the platen has travelled band / (largest closing rate,
  :func:`closing_bound`), which is tracked as a budget (:func:`needs_refresh`); the band adapts
  to how often the budget runs out (:func:`next_band`);
* the ratio test (:func:`ratio_test`): the smaller platen step, at a tie the faster row, at zero
  steps the least row index (Murty's rule, :func:`earlier`); the platen then moves to the event
  or to the next record point (:func:`advance_to`, :func:`advance_rows`);
* the anti-cycling guard at degenerate points (:func:`degenerate_step`): a row toggled by zero
  steps ``TOGGLES_REFACTOR`` times forces a refactorisation (round-off of the updated factor), a
  row released ``TOGGLES_FREEZE`` times by zero steps is a touching, unloaded contact and may not
  close again before the platen moves; more than ``CYCLE_FACTOR`` × rows zero steps is a cycle;
* activation and release of a candidate row (:func:`mark_active`, :func:`mark_released`) and the
  rows the listing's rule bonds (:func:`touching_rows`, gap ≤ ``TOUCH_GAP``).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from smcflow.compaction import _kernels as kr
from smcflow.compaction._jit import inner, kernel

#: the counters ``st`` of an event loop (int64 array): toggled rows, consecutive zero steps,
#: events, active contacts, active rows, refactorisation forced, border stale
N_TOGGLED, ZERO_STEPS, EVENTS, CONTACTS, ACTIVE_ROWS, FORCE_REFACTOR, STALE = range(7)
N_COUNTERS = 7
#: the floats ``fs`` of an event loop: platen travel τ, travel budget before a candidate refresh,
#: closing-rate bound
TAU, BUDGET, BOUND = range(3)
N_FLOATS = 3
#: the flag of a candidate row
OPEN, ACTIVE, FROZEN = 0, 1, 2
#: the kind of an event
CLOSES, RELEASES = 1, 2

TOGGLES_REFACTOR = 3
TOGGLES_FREEZE = 6
CYCLE_FACTOR = 20
TOUCH_GAP = 1e-15
#: initial candidate band, as a fraction of the stack height
BAND_FRACTION = 1.0 / 16.0
#: the band doubles when its budget runs out within this many events, halves when it lasts longer
#: than BAND_SHRINK_EVENTS events over more than BAND_SHRINK_ROWS candidate rows
BAND_GROW_EVENTS, BAND_SHRINK_EVENTS, BAND_SHRINK_ROWS = 16, 64, 512
#: progress bar update, in events
PROGRESS_EVERY = 200


class Candidates(NamedTuple):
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
    flag: np.ndarray    # OPEN, ACTIVE or FROZEN (open, may not close before the platen moves)


class RowState(NamedTuple):
    """Force, force rate and gap rate of the candidate rows (aligned with :class:`Candidates`)."""
    lam: np.ndarray
    lam_rate: np.ndarray
    gap_rate: np.ndarray


class Guard(NamedTuple):
    """The anti-cycling state over all rows (:func:`degenerate_step`)."""
    frozen: np.ndarray      # rows that may not close before the platen moves
    toggle_cnt: np.ndarray  # zero-step toggles per row
    toggled: np.ndarray     # the rows toggled since the last positive step (st[N_TOGGLED] of them)


class Rules(NamedTuple):
    """The constants of the walk (zero tests: solver._tolerances)."""
    tol_rate: float         # gap rates (~1)
    tol_lam: float          # force rates
    tiny: float             # platen steps
    release: bool           # the exact path (False: the listing's rule, contacts never open)
    bond_touching: bool     # the listing's rule: every touching row active
    unit_bound: bool        # maximum principle (shear): no row closes faster than the platen


@kernel
def row_state(n):
    """Zero :class:`RowState` for ``n`` candidate rows."""
    return RowState(np.zeros(n), np.zeros(n), np.zeros(n))


def next_band(band: float, events_since_pass: int, n_candidates: int) -> float:
    """The candidate band after its budget ran out ``events_since_pass`` events after the last time."""
    if events_since_pass < BAND_GROW_EVENTS:
        return 2.0 * band
    if events_since_pass > BAND_SHRINK_EVENTS and n_candidates > BAND_SHRINK_ROWS:
        return 0.5 * band
    return band


@inner
def earlier(step, rate, best_step, best_rate):
    """The ratio test's order of events: the smaller platen step first; at equal positive steps
    the faster row (at zero steps the first row scanned, i.e. the least index: Murty's rule)."""
    return step < best_step or (step == best_step and step > 0 and rate > best_rate)


@kernel
def closing_bound(du, rules):
    """Largest closing rate of any row for node rates ``du`` (:func:`kr.closing_rate_bound`); by
    the maximum principle of the shear network −1 ≤ V̇ ≤ 0, so then at least the platen's, 1."""
    bound = kr.closing_rate_bound(du)
    return max(bound, 1.0) if rules.unit_bound else bound


@kernel
def ratio_test(cr, rs, du, rules):
    """Next event, one pass in row order: an open row closes (CLOSES) or an active row's force
    vanishes (RELEASES); (step, row, kind), row −1 and step inf if none. Writes the gap rates of
    the open rows (ties at zero steps go to the least row index, Murty's rule, which cannot cycle
    for the positive-definite rate problem)."""
    flag, cn0, cn1 = cr.flag, cr.cn0, cr.cn1
    step = np.inf
    best_rate = 0.0
    row = -1
    kind = 0
    for t in range(cr.row.size):
        f = flag[t]
        if f == ACTIVE:
            lr = rs.lam_rate[t]
            if rules.release and lr < -rules.tol_lam:
                s_ = max(rs.lam[t], 0.0) / (-lr)
                if earlier(s_, -lr, step, best_rate):
                    step, best_rate, row, kind = s_, -lr, cr.row[t], RELEASES
            continue
        r = cr.crate[t] + cr.cc0[t] * du[cn0[t]]
        if cn1[t] >= 0:
            r += cr.cc1[t] * du[cn1[t]]
        rs.gap_rate[t] = r
        if f == OPEN and r < -rules.tol_rate:
            s_ = max(cr.gc[t], 0.0) / (-r)
            if earlier(s_, -r, step, best_rate):
                step, best_rate, row, kind = s_, -r, cr.row[t], CLOSES
    return step, row, kind


@kernel
def needs_refresh(step, tau_stop, fs):
    """Whether the platen step (to the event or to ``tau_stop``) may pass a row outside the band."""
    return min(step, tau_stop - fs[TAU]) * fs[BOUND] > fs[BUDGET]


@inner
def advance_rows(cr, rs, d):
    """Move the forces of the active rows and the gaps of the others along their rates by d."""
    for t in range(cr.row.size):
        if cr.flag[t] == ACTIVE:
            rs.lam[t] += rs.lam_rate[t] * d
        else:
            cr.gc[t] += rs.gap_rate[t] * d


@kernel
def advance_to(cr, rs, fs, step, tau_stop):
    """Move the platen to the event (``step`` further) or to ``tau_stop`` if that comes first;
    returns (d, stop): the platen step taken and whether ``tau_stop`` was reached."""
    tau = fs[TAU]
    stop = tau_stop <= tau + step
    d = (tau_stop if stop else tau + step) - tau
    if d > 0:
        advance_rows(cr, rs, d)
        fs[TAU] = tau + d
        fs[BUDGET] -= d * fs[BOUND]
    return max(d, 0.0), stop


@kernel
def degenerate_step(step, row, kind, st, guard, cr, tiny):
    """Murty's rule at degenerate points and the anti-cycling guard, after the ratio test chose
    ``row`` at platen step ``step``. Returns False on a cycle.

    A positive step ends the degenerate point: the frozen rows may close again (their candidate
    flag goes back from FROZEN to OPEN). A zero step counts the toggles of ``row``; sets
    ``st[FORCE_REFACTOR]``.
    """
    frozen, toggle_cnt, toggled = guard.frozen, guard.toggle_cnt, guard.toggled
    if step > tiny:
        st[ZERO_STEPS] = 0
        for i in range(st[N_TOGGLED]):
            r = toggled[i]
            frozen[r] = False
            toggle_cnt[r] = 0
            if cr.pos[r] >= 0 and cr.flag[cr.pos[r]] == FROZEN:
                cr.flag[cr.pos[r]] = OPEN
        st[N_TOGGLED] = 0
        return True
    st[ZERO_STEPS] += 1
    if toggle_cnt[row] == 0:
        toggled[st[N_TOGGLED]] = row
        st[N_TOGGLED] += 1
    toggle_cnt[row] += 1
    if toggle_cnt[row] == TOGGLES_REFACTOR:
        st[FORCE_REFACTOR] = 1          # round-off of the updated factorisation: refactorise first
    if toggle_cnt[row] >= TOGGLES_FREEZE and kind == RELEASES:
        frozen[row] = True
    return st[ZERO_STEPS] <= CYCLE_FACTOR * toggle_cnt.size


@kernel
def mark_active(cr, rs, t, st):
    """The candidate row at position t becomes active (its gap closed: 0, its force starts at 0)."""
    cr.gc[t] = 0.0
    cr.flag[t] = ACTIVE
    rs.lam[t] = 0.0
    rs.lam_rate[t] = 0.0
    st[CONTACTS] += 1 if cr.cn1[t] >= 0 else 0
    st[ACTIVE_ROWS] += 1


@kernel
def mark_released(cr, rs, t, st, guard):
    """The active candidate row at position t is released (its force vanished, its gap is 0)."""
    rs.lam[t] = 0.0
    rs.lam_rate[t] = 0.0
    cr.gc[t] = 0.0
    cr.flag[t] = FROZEN if guard.frozen[cr.row[t]] else OPEN
    st[CONTACTS] -= 1 if cr.cn1[t] >= 0 else 0
    st[ACTIVE_ROWS] -= 1


@kernel
def touching_rows(cr):
    """The candidate positions the listing's rule bonds: touching (gap ≤ TOUCH_GAP), not active."""
    out = np.empty(cr.row.size, np.int64)
    m = 0
    for t in range(cr.row.size):
        if cr.gc[t] <= TOUCH_GAP and cr.flag[t] != ACTIVE:
            out[m] = t
            m += 1
    return out[:m]


@kernel
def top_sum(cr, x):
    """Sum of ``x`` (aligned with the candidate rows) over the active top-platen rows."""
    f = 0.0
    for t in range(cr.row.size):
        if cr.flag[t] == ACTIVE and cr.ctop[t]:
            f += x[t]
    return f


@inner
def _row_gaps(MT, con_g0, v, tau, is_active):
    """Gap of every row from the deflections ``v`` at platen travel τ (an active row's is ≥ 0)."""
    con_node, con_coef, con_rate = MT.con_node, MT.con_coef, MT.con_rate
    nc = con_g0.size
    gap = np.empty(nc)
    for c in range(nc):
        n1 = con_node[c, 1]
        g = con_g0[c] + con_coef[c, 0] * v[con_node[c, 0]] + con_rate[c] * tau
        if n1 >= 0:
            g += con_coef[c, 1] * v[n1]
        if is_active[c] and g < 0.0:
            g = 0.0
        gap[c] = g
    return gap


@inner
def _subset_nodes(MT, cand, in_set):
    """The nodes of the candidate rows, the bundle starts and the nodes ``in_set`` (sorted), and
    the map node → position (−1: not in the subset)."""
    con_node = MT.con_node
    nn = in_set.size
    node_map = -np.ones(nn, np.int64)
    for t in range(cand.size):
        c = cand[t]
        node_map[con_node[c, 0]] = 0
        if con_node[c, 1] >= 0:
            node_map[con_node[c, 1]] = 0
    for b in range(MT.bundle_start.size - 1):
        node_map[MT.bundle_start[b]] = 0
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
    return nodes, node_map


@kernel
def candidates(MT, con_g0, v, tau, is_active, frozen, band, in_set):
    """Gaps of every row from the deflections ``v``; the candidate rows (gap ≤ band, and the
    active ones) as :class:`Candidates`, their nodes (with the bundle starts and the nodes
    ``in_set``: the network's chains, or every node for the beams) and the map node → position."""
    con_node = MT.con_node
    gap = _row_gaps(MT, con_g0, v, tau, is_active)
    nc = con_g0.size
    ncand = 0
    for c in range(nc):
        if gap[c] <= band or is_active[c]:
            ncand += 1
    cand = np.empty(ncand, np.int64)
    cpos = -np.ones(nc, np.int64)
    t = 0
    for c in range(nc):
        if gap[c] <= band or is_active[c]:
            cand[t] = c
            cpos[c] = t
            t += 1
    nodes, node_map = _subset_nodes(MT, cand, in_set)
    cr = Candidates(cand, cpos, np.empty(ncand, np.int64), np.empty(ncand, np.int64), np.empty(ncand),
                    np.empty(ncand), np.empty(ncand), np.empty(ncand, np.bool_), np.empty(ncand),
                    np.zeros(ncand, np.int64))
    for t in range(ncand):
        c = cand[t]
        cr.cn0[t] = node_map[con_node[c, 0]]
        cr.cn1[t] = node_map[con_node[c, 1]] if con_node[c, 1] >= 0 else -1
        cr.cc0[t] = MT.con_coef[c, 0]
        cr.cc1[t] = MT.con_coef[c, 1]
        cr.crate[t] = MT.con_rate[c]
        cr.ctop[t] = MT.is_top[c]
        cr.gc[t] = gap[c]
        cr.flag[t] = ACTIVE if is_active[c] else (FROZEN if frozen[c] else OPEN)
    return cr, nodes, node_map
