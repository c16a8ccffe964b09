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

import numpy as np
from numba import njit

from smcflow.compaction import _kernels as kr
from smcflow.compaction import _network as nw

#: return codes of :func:`run`
RECORD, PASS, REFACTOR, SINGULAR, NOEVENT, MAXEV, EVFULL, CYCLE, FOREST, PROGRESS = range(10)


@njit(cache=True)
def run(MT, BT, DT, kappa, cand, cal, cpos, sub, lam, modes, mode_rate, frozen, toggle_cnt, toggled, st, fs, ev,
        ev_kind, tau_stop, refactor_every, tol_rate, tol_lam, release, bond_touching, tiny, max_events,
        progress_every, scratch):
    """Run events until the platen reaches ``tau_stop`` or the driver is needed; returns a code.

    ``cal``: arrays aligned with the candidate rows ``cand`` (sorted; :func:`candidates`): node
    positions in the subset, ∂g/∂V, ∂g/∂τ, top-platen flag, gap, flag (0 open, 1 active, 2 open but
    frozen); ``cpos``: row → position in ``cand``. ``sub``: the node subset (nodes, node_map, base
    arrays gathered on it, abscissae, bundles, positions of the bundle starts, range of each
    bundle); it holds every node of the network's chains. ``lam``: force of
    every row (read on entry, written back on return). ``st`` (int): toggled rows, zero steps,
    events, contacts, active rows, refactorisation forced, border stale. ``fs`` (float): τ,
    budget, bound. ``ev`` (float, (cap, 4)): τ, platen force, active rows, contacts per event.
    All the per-row work of an event runs over arrays aligned with ``cand``.
    """
    flag = cal[7]
    nsub = sub[0].size
    lam_c = np.zeros(cand.size)
    for t in range(cand.size):
        if flag[t] == 1:
            lam_c[t] = lam[cand[t]]
    # active rows and active contact per subset node, chain nodes on the subset
    na = np.zeros(nsub, np.int64)
    ca = -np.ones(nsub, np.int64)
    cn0, cn1 = cal[0], cal[1]
    for t in range(cand.size):
        if flag[t] == 1:
            _count_at(na, ca, cn0[t], cn1[t], cand[t], 1)
    in_set = DT[13]
    in_sub = np.empty(nsub, np.bool_)
    for k in range(nsub):
        in_sub[k] = in_set[sub[0][k]]
    code = _loop(MT, BT, DT, kappa, cand, cal, cpos, sub, lam_c, na, ca, in_sub, modes, mode_rate, frozen,
                 toggle_cnt, toggled, st, fs, ev, ev_kind, tau_stop, refactor_every, tol_rate, tol_lam, release,
                 bond_touching, tiny, max_events, progress_every, scratch)
    for t in range(cand.size):
        lam[cand[t]] = lam_c[t]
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
def _loop(MT, BT, DT, kappa, cand, cal, cpos, sub, lam_c, na, ca, in_sub, modes, mode_rate, frozen, toggle_cnt,
          toggled, st, fs, ev, ev_kind, tau_stop, refactor_every, tol_rate, tol_lam, release, bond_touching, tiny,
          max_events, progress_every, scratch):
    cn0, cn1, cc0, cc1, crate, ctop, gc, flag = cal
    sub_nodes, node_map, sub_base, sub_s, sub_b, start_pos, sub_start = sub
    du, res, lam_act, pos = scratch
    con_node, con_coef, con_rate, gs = MT[3], MT[4], MT[5], MT[9]
    cnt, act = DT[0], DT[21]
    nc = cpos.size
    ncand = cand.size
    grc = np.zeros(ncand)
    lr_c = np.zeros(ncand)
    bundle_start, row_bundles, bundle_rows = MT[0], MT[10], DT[19]
    hang = -1                  # a bundle that has just been hung on its first row (see below)
    hang_rate = 0.0
    hang_row = -1
    ftop = 0.0                 # platen force and its rate
    for t in range(ncand):
        if flag[t] == 1 and ctop[t]:
            ftop += lam_c[t]
    ftop_rate = 0.0
    while True:
        if cnt[0] >= refactor_every or (st[5] != 0 and cnt[0] > 0):
            st[5] = 0
            return REFACTOR
        st[5] = 0
        if hang_row >= 0:
            # the last event hung a bundle with no other active row on one row: it carries no
            # load (its only force is zero by equilibrium) and translates with its support, and
            # nothing else changes, so only its node rates are updated (the border already holds
            # the new row for the next solve)
            if hang >= 0:
                for n in range(bundle_start[hang], bundle_start[hang + 1]):
                    k = node_map[n]
                    if k >= 0:
                        du[k] = hang_rate
                mode_rate[hang] = hang_rate
            lr_c[cpos[hang_row]] = 0.0
            hang_row = -1
        else:
            if not nw.solve_border(BT, DT):
                return SINGULAR
            nw.node_rates_subset(DT, sub_base, sub_nodes, sub_start, sub_s, in_sub, du)
            nw._chain_residual(sub_b, sub_s, in_sub, gs, du, res)
            if not _force_rates_aligned(flag, cn0, cn1, cc0, cc1, na, ca, cpos, res, lr_c):
                a = act[:cnt[3]]
                if not nw._force_rates(a, con_node, con_coef, node_map, res, lam_act, pos):
                    return FOREST
                for t in range(a.size):
                    lr_c[cpos[a[t]]] = lam_act[t]
            ftop_rate = 0.0
            for t in range(ncand):
                if flag[t] == 1 and ctop[t]:
                    ftop_rate += lr_c[t]
            for b in range(start_pos.size):
                mode_rate[b] = du[start_pos[b]]
        # by the maximum principle of the network −1 ≤ V̇ ≤ 0: no row closes faster than the platen
        bound = max(kr.closing_rate_bound(du), 1.0)
        fs[2] = bound
        # next event, one pass in row order: an open row closes or an active row's force
        # vanishes (kr.earlier: ties at zero steps go to the least row index, Murty's rule)
        step = np.inf
        best_rate = 0.0
        row = -1
        kind = 0
        for t in range(ncand):
            f = flag[t]
            if f == 1:
                if release:
                    lr = lr_c[t]
                    if lr < -tol_lam:
                        s_ = max(lam_c[t], 0.0) / (-lr)
                        if kr.earlier(s_, -lr, step, best_rate):
                            step = s_
                            best_rate = -lr
                            row = cand[t]
                            kind = 2
                continue
            r = crate[t] + cc0[t] * du[cn0[t]]
            if cn1[t] >= 0:
                r += cc1[t] * du[cn1[t]]
            grc[t] = r
            if f == 0 and r < -tol_rate:
                s_ = max(gc[t], 0.0) / (-r)
                if kr.earlier(s_, -r, step, best_rate):
                    step = s_
                    best_rate = -r
                    row = cand[t]
                    kind = 1
        tau = fs[0]
        reach = min(step, tau_stop - tau)
        if reach * bound > fs[1]:
            return PASS
        tau_event = tau + step
        stop = tau_stop <= tau_event
        d = (tau_stop if stop else tau_event) - tau
        if d > 0:
            for t in range(ncand):
                if flag[t] == 1:
                    lam_c[t] += lr_c[t] * d
                else:
                    gc[t] += grc[t] * d
            for b in range(modes.shape[0]):
                modes[b, 0] += mode_rate[b] * d
            ftop += ftop_rate * d
            fs[0] = tau + d
            fs[1] -= d * bound
        if stop:
            return RECORD
        if row < 0:
            return NOEVENT
        # Murty's rule at degenerate points (zero steps) and the anti-cycling guard
        if step > tiny:
            st[1] = 0
            for i in range(st[0]):
                r_ = toggled[i]
                frozen[r_] = False
                toggle_cnt[r_] = 0
                if cpos[r_] >= 0 and flag[cpos[r_]] == 2:
                    flag[cpos[r_]] = 0
            st[0] = 0
        else:
            st[1] += 1
            if toggle_cnt[row] == 0:
                toggled[st[0]] = row
                st[0] += 1
            toggle_cnt[row] += 1
            if toggle_cnt[row] == 3:
                st[5] = 1          # round-off of the updated factorisation: refactorise first
            if toggle_cnt[row] >= 6 and kind == 2:
                frozen[row] = True
            if st[1] > 20 * nc:
                return CYCLE
        t_row = cpos[row]
        if kind == 1:
            if not bond_touching:
                # does the row hang a bundle that has no active row (a fresh or pinned one)?
                b0, b1 = row_bundles[row, 0], row_bundles[row, 1]
                if b1 < 0:
                    if bundle_rows[b0] == 0:
                        hang, hang_row = b0, row
                        hang_rate = -con_rate[row] / con_coef[row, 0]
                elif bundle_rows[b0] == 0 and bundle_rows[b1] == 0:
                    hang, hang_row = -1, row        # two free bundles tied together: both stay
                elif bundle_rows[b1] == 0:
                    hang, hang_row = b1, row
                    hang_rate = -(con_rate[row] + con_coef[row, 0] * du[cn0[t_row]]) / con_coef[row, 1]
                elif bundle_rows[b0] == 0:
                    hang, hang_row = b0, row
                    hang_rate = -(con_rate[row] + con_coef[row, 1] * du[cn1[t_row]]) / con_coef[row, 0]
            _activate_at(MT, BT, DT, kappa, t_row, cand, cal, na, ca, in_sub, lam_c, lr_c, st)
            if bond_touching:      # the listing's rule: every touching row is active
                for t in range(ncand):
                    if gc[t] <= 1e-15 and flag[t] != 1:
                        _activate_at(MT, BT, DT, kappa, t, cand, cal, na, ca, in_sub, lam_c, lr_c, st)
        else:
            if ctop[t_row]:
                ftop -= lam_c[t_row]
            lam_c[t_row] = 0.0
            lr_c[t_row] = 0.0
            gc[t_row] = 0.0
            flag[t_row] = 2 if frozen[row] else 0
            _count_at(na, ca, cn0[t_row], cn1[t_row], row, -1)
            nw.release_row(MT, BT, DT, kappa, row, _room(BT, DT, row, False, st))
            st[3] -= 1 if cn1[t_row] >= 0 else 0
            st[4] -= 1
        # record the event
        n = st[2]
        ev[n, 0] = fs[0]
        ev[n, 1] = ftop
        ev[n, 2] = st[4]
        ev[n, 3] = st[3]
        ev_kind[n] = kind
        st[2] = n + 1
        if st[2] > max_events:
            return MAXEV
        if st[6] != 0:
            return REFACTOR
        if st[2] == ev.shape[0]:
            return EVFULL
        if progress_every > 0 and st[2] % progress_every == 0:
            return PROGRESS


@njit(cache=True)
def _room(BT, DT, c, activating, st):
    """Whether the border has room for the activation/release of row c; if not (or if it is
    already stale), only the active set is updated and the border is stale until refactorised."""
    if st[6] == 0 and DT[0][0] + nw.slots_needed(BT, DT, c, activating) > DT[1].size:
        st[6] = 1
    return st[6] == 0


@njit(cache=True)
def _activate_at(MT, BT, DT, kappa, t, cand, cal, na, ca, in_sub, lam_c, lr_c, st):
    """Activate the candidate row at position t (its nodes join the network)."""
    cn0, cn1, gc, flag = cal[0], cal[1], cal[6], cal[7]
    c = cand[t]
    gc[t] = 0.0
    flag[t] = 1
    lam_c[t] = 0.0
    lr_c[t] = 0.0
    _count_at(na, ca, cn0[t], cn1[t], c, 1)
    in_sub[cn0[t]] = True
    if cn1[t] >= 0:
        in_sub[cn1[t]] = True
    nw.activate_row(MT, BT, DT, kappa, c, _room(BT, DT, c, True, st))
    st[3] += 1 if cn1[t] >= 0 else 0
    st[4] += 1


@njit(cache=True)
def candidates(con_g0, con_node, con_coef, con_rate, is_top, v, tau, is_active, frozen, band, starts, in_set):
    """Gaps of every row from the deflections ``v``; the candidate rows (gap ≤ band, and the
    active ones), the arrays of :func:`run` aligned with them, their nodes (with the bundle
    starts and the nodes of the network's chains, ``in_set``) and the map node → position."""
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
