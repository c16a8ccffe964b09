"""Numba kernels of the compaction solver: beam responses in O(n), gap rates, next event."""
from __future__ import annotations

import numpy as np

from smcflow.compaction._jit import inner, kernel

#: the columns of the rigid modes of a bundle (``modes``, ``mode_rate``: nb × 2): translation a0,
#: rotation a1 (the deflection a0 + a1 s/l)
TRANSLATION, ROTATION = 0, 1


@inner
def flex(s1, s2, gs, ei):
    """Clamped-at-start flexibility (see beam.cantilever_flexibility)."""
    a = min(s1, s2)
    b = max(s1, s2)
    return a / gs + a * a * (3.0 * b - a) / (6.0 * ei)


@kernel
def node_rates(node_force, bundle_start, node_s, gs, ei, mode_rate, blen, out):
    """Deflection of every node, w = G F + a0 + a1 s/l per bundle, in O(n) by prefix sums.

    G is the clamped flexibility: a/(GS) + a²(3b − a)/(6EI), a = min(s_i, s_j), b = max.
    Unloaded, unmoved bundles are skipped (zero). Returns ``out``; ``out_max`` via node_rates_max.
    """
    nb = bundle_start.size - 1
    for b in range(nb):
        i0, i1 = bundle_start[b], bundle_start[b + 1]
        a0 = mode_rate[b, TRANSLATION]
        a1 = mode_rate[b, ROTATION] / blen[b]
        q0 = 0.0
        q1 = 0.0
        loaded = False
        for k in range(i0, i1):
            f = node_force[k]
            if f != 0.0:
                loaded = True
            q0 += f
            q1 += f * node_s[k]
        if not loaded:
            for k in range(i0, i1):
                out[k] = a0 + a1 * node_s[k]
            continue
        inv_gs = 1.0 / gs[b]
        inv_ei6 = 1.0 / (6.0 * ei[b])
        p1 = 0.0
        p2 = 0.0
        p3 = 0.0
        for k in range(i0, i1):
            f = node_force[k]
            s = node_s[k]
            p1 += f * s
            p2 += f * s * s
            p3 += f * s * s * s
            q0 -= f
            q1 -= f * s
            w = (p1 + s * q0) * inv_gs
            w += (3.0 * s * p2 - p3 + 3.0 * s * s * q1 - s * s * s * q0) * inv_ei6
            out[k] = w + a0 + a1 * s
    return out


@kernel
def node_rotations(node_force, bundle_start, node_s, ei, mode_rate, blen, out):
    """Section rotation of every node (bending part of the clamped response + rigid rotation)."""
    nb = bundle_start.size - 1
    for b in range(nb):
        i0, i1 = bundle_start[b], bundle_start[b + 1]
        inv = 1.0 / (2.0 * ei[b])
        q0 = 0.0
        q1 = 0.0
        for k in range(i0, i1):
            q0 += node_force[k]
            q1 += node_force[k] * node_s[k]
        p2 = 0.0
        a1 = mode_rate[b, ROTATION] / blen[b]
        for k in range(i0, i1):
            f = node_force[k]
            s = node_s[k]
            p2 += f * s * s
            q0 -= f
            q1 -= f * s
            # Σ_{j<=i} F s_j² + Σ_{j>i} F (2 s_j s - s²)
            out[k] = (p2 + 2.0 * s * q1 - s * s * q0) * inv + a1
    return out


@kernel
def scatter_forces(active, lam, con_node, con_coef, nn):
    """Nodal forces Cᵀ λ over the active rows."""
    f = np.zeros(nn)
    for t in range(active.size):
        c = active[t]
        lc = lam[c]
        f[con_node[c, 0]] += con_coef[c, 0] * lc
        n1 = con_node[c, 1]
        if n1 >= 0:
            f[n1] += con_coef[c, 1] * lc
    return f


@kernel
def scatter_forces_sub(active, lam, con_node, con_coef, node_map, nsub):
    """Nodal forces Cᵀ λ over the active rows, on the node subset ``node_map`` (node → slot)."""
    f = np.zeros(nsub)
    for t in range(active.size):
        c = active[t]
        lc = lam[c]
        f[node_map[con_node[c, 0]]] += con_coef[c, 0] * lc
        n1 = con_node[c, 1]
        if n1 >= 0:
            f[node_map[n1]] += con_coef[c, 1] * lc
    return f


@kernel
def assemble_entries(ent_u, ent_b, ent_s, ent_coef, ent_mode, group_start, bundle_scales):
    """COO triplets of the contact-space matrix from per-bundle groups of entries.

    An entry is (unknown u, bundle b, abscissa s, coefficient, mode k or −1 for a constraint).
    constraint–constraint: c c' G(s, s'); constraint–mode k: c N_k(s) σ_b; mode–mode: −η_k σ_b on the
    diagonal (vanishing regularisation of the rigid modes), 0 otherwise. ``bundle_scales`` =
    (gs, ei, sigma, blen, eta): per-bundle rigidities, flexibility scale and length, and the
    regularisation of each mode.
    """
    gs, ei, sigma, blen, eta = bundle_scales
    total = 0
    ng = group_start.size - 1
    for g in range(ng):
        m = group_start[g + 1] - group_start[g]
        total += m * m
    rows = np.empty(total, np.int64)
    cols = np.empty(total, np.int64)
    vals = np.empty(total)
    t = 0
    for g in range(ng):
        for e1 in range(group_start[g], group_start[g + 1]):
            b = ent_b[e1]
            for e2 in range(group_start[g], group_start[g + 1]):
                k1 = ent_mode[e1]
                k2 = ent_mode[e2]
                if k1 < 0 and k2 < 0:
                    v = ent_coef[e1] * ent_coef[e2] * flex(ent_s[e1], ent_s[e2], gs[b], ei[b])
                elif k1 < 0:
                    v = ent_coef[e1] * sigma[b] * (1.0 if k2 == 0 else ent_s[e1] / blen[b])
                elif k2 < 0:
                    v = ent_coef[e2] * sigma[b] * (1.0 if k1 == 0 else ent_s[e2] / blen[b])
                elif e1 == e2 and eta[k1] > 0:
                    v = -eta[k1] * sigma[b]
                else:
                    continue
                rows[t] = ent_u[e1]
                cols[t] = ent_u[e2]
                vals[t] = v
                t += 1
    return rows[:t], cols[:t], vals[:t]


@inner
def closing_rate_bound(du):
    """Largest closing rate −dg/dτ any row can have for node rates ``du`` (rigorous).

    Bottom rows: dg/dτ = du_p ≥ min du; contacts: du_q − du_p ≥ min du − max du; top rows:
    −1 − du_q ≥ −1 − max du. For the shear model du ∈ [−1, 0] (maximum principle of the spring
    network), so the bound is ≤ 1.
    """
    lo = np.inf
    hi = -np.inf
    for k in range(du.size):
        x = du[k]
        if x < lo:
            lo = x
        if x > hi:
            hi = x
    if du.size == 0:
        return 1.0
    return max(hi - lo, 1.0 + hi, -lo, 1e-300)
