"""Rigid-motion bound of a stack: how far the platen travels before any bundle must deform.

Per bundle, a rigid motion moves the node at abscissa s by V = a + b s (b = 0 for the shear model,
whose only rigid mode is the translation). The largest platen travel τ_c such that some rigid
motion keeps every row open, g0 + C V + τ ∂g/∂τ ≥ 0 (Eqs. (3.15)–(3.17)), is a linear programme.
The elastic energy ½VᵀKV vanishes exactly on rigid motions (the null space of the bundle stiffness,
Eqs. (3.41)–(3.43)), so the exact minimiser carries no force up to τ_c: for the beam models
this is the load onset, ≈ 2.2 φ* on the thesis' stacks; for the shear model it is the bulky
state itself. An independent check of the compaction solver (tests).
"""
from __future__ import annotations

import numpy as np

from smcflow.compaction.mesh import ContactMesh
from smcflow.errors import ConvergenceError

__all__ = ["rigid_motion_bound"]


def rigid_motion_bound(mesh: ContactMesh, rotation: bool = True) -> float:
    """Largest platen travel τ_c (m) absorbed by rigid bundle motions; φ(τ_c) is ``mesh.phi(τ_c)``.

    Parameters
    ----------
    mesh : ContactMesh
    rotation : bool
        Allow the rigid rotation of the bundles (beam models); ``False``: translations only
        (shear model).
    """
    from scipy.optimize import linprog
    from scipy.sparse import csr_matrix, hstack
    nc, nb = mesh.n_constraints, mesh.n_bundles
    rows, cols, vals = [], [], []
    for k in (0, 1):
        nd = mesh.con_node[:, k]
        m = nd >= 0
        r = np.flatnonzero(m)
        b = mesh.node_bundle[nd[m]]
        c = mesh.con_coef[m, k]
        rows += [r, r]
        cols += [2 * b, 2 * b + 1]
        vals += [c, c * mesh.node_s[nd[m]]]
    a = csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nc, 2 * nb))
    a = hstack([a, csr_matrix(mesh.con_rate.reshape(-1, 1))]).tocsr()
    cost = np.zeros(2 * nb + 1)
    cost[-1] = -1.0
    slope = (None, None) if rotation else (0.0, 0.0)
    bounds = [(None, None), slope] * nb + [(0.0, mesh.height - mesh.height_solid)]
    res = linprog(cost, A_ub=-a, b_ub=mesh.con_g0, bounds=bounds, method="highs")
    if res.status != 0:
        raise ConvergenceError(f"rigid_motion_bound: the linear programme failed ({res.message})")
    return float(res.x[-1])
