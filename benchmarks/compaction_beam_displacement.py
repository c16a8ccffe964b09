"""Does the displacement form of the beams' rate problem factorise faster than the contact space?

The contact-space matrix of the beam models (Timoshenko, bending),

    M0 = [[C G Cᵀ, C N σ], [σ Nᵀ Cᵀ, −η σ]]   (smcflow.compaction._contact_space),

couples every pair of active rows on a bundle through the dense clamped flexibility G. The same
linear system has a sparse *displacement* form: keep, on each bundle with an active node, its start
node and the nodes of its active rows (one element (3.41)/(3.42) per interval is exact for nodal
loads: static condensation); unknowns are (V, θ) of the kept nodes and the forces λ of the rows:

    K̃ u − Cᵀ λ = f,   C u = b_rows,

the rigid-mode unknowns being the start DoFs (a0 = V(0) = σ α0, a1 = l θ(0) = σ α1), the mode
equations applied start forces f_V(0) = −b_0/σ, f_θ(0) = −l b_1/σ, the rotation regularisation a
rotational spring η l²/σ at θ(0) (θ(0) = 0 when the rotation is not controlled).

This script hooks every refactorisation of a contact-space run and factorises the displacement
form beside it (SuperLU with COLAMD on the saddle-point matrix, or QDLDL/AMD on it regularised by
−δ on the multiplier block plus two steps of refinement), recording factor non-zeros, factor and
solve times and the agreement with M0⁻¹ b. Writes benchmarks/results/compaction_beam_displacement.json.

Usage: python benchmarks/compaction_beam_displacement.py [--n 300] [--model timoshenko] [--solver splu|qdldl]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _contact_bases import beam_run, recording_bases  # noqa: E402
from smcflow.compaction import BeamModel  # noqa: E402
from smcflow.compaction.beam import element_stiffness  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"


def _kept_nodes(mesh, rkeys, trans_b):
    """The start node of every bundle with a controlled translation and the nodes of the rows."""
    cn = mesh.con_node[rkeys]
    kept = np.unique(np.concatenate([cn[cn >= 0], mesh.bundle_start[trans_b]]))
    kmap = -np.ones(mesh.n_nodes, np.int64)
    kmap[kept] = np.arange(kept.size)
    return kept, kmap


def _stiffness(mesh, kept, gs, ei):
    """COO triplets of the condensed bundles: one element between consecutive kept nodes."""
    kb, ks = mesh.node_bundle[kept], mesh.node_s[kept]
    j = np.flatnonzero(kb[1:] == kb[:-1])
    b = kb[j]
    ke = element_stiffness(BeamModel("timoshenko", 1.0, 1.0), ks[j + 1] - ks[j], gs[b], ei[b])
    dof = np.stack([2 * j, 2 * j + 1, 2 * j + 2, 2 * j + 3], axis=1)
    return (np.repeat(dof, 4, axis=1).ravel(), np.tile(dof, (1, 4)).ravel(), ke.ravel())


class DisplacementBase:
    """``solve(b)`` = M0⁻¹ b over the contact-space base ``keys`` through the displacement form."""

    def __init__(self, cs, keys, solver):
        mesh, nc = cs.mesh, cs.nc
        rkeys, mkeys = keys[keys < nc], keys[keys >= nc]
        mb, mk = np.divmod(mkeys - nc, 2)
        self.row_pos, self.mode_pos = np.flatnonzero(keys < nc), np.flatnonzero(keys >= nc)
        trans_b, rot_b = mb[mk == 0], mb[mk == 1]
        kept, kmap = _kept_nodes(mesh, rkeys, trans_b)
        self.nk, self.n = kept.size, keys.size
        r, c, v = _stiffness(mesh, kept, cs.gs, cs.ei)
        self.mode_dof = 2 * kmap[mesh.bundle_start[mb]] + mk
        self.mode_scale = np.where(mk == 0, 1.0, 1.0 / cs.blen[mb]) * cs.sigma[mb]   # start DoF = scale · α
        rot_on = np.zeros(mesh.n_bundles, np.bool_)
        rot_on[rot_b] = True
        fixed = np.zeros(2 * self.nk, np.bool_)
        fixed[2 * kmap[mesh.bundle_start[trans_b[~rot_on[trans_b]]]] + 1] = True
        keep = ~(fixed[r] | fixed[c])
        r, c, v = r[keep], c[keep], v[keep]
        self.scale = float(np.median(np.abs(v[r == c])))
        fx = np.flatnonzero(fixed)
        sdof = 2 * kmap[mesh.bundle_start[rot_b]] + 1
        spring = cs.eta[1] * cs.blen[rot_b] ** 2 / cs.sigma[rot_b]
        cn = mesh.con_node[rkeys]
        ok = cn >= 0
        rr = 2 * self.nk + np.nonzero(ok)[0]
        cc = 2 * kmap[cn[ok]]
        vv = mesh.con_coef[rkeys][ok] * self.scale
        self.nt = 2 * self.nk + rkeys.size
        A = sp.csc_matrix((np.concatenate([v, np.full(fx.size, self.scale), spring, vv, vv]),
                           (np.concatenate([r, fx, sdof, rr, cc]), np.concatenate([c, fx, sdof, cc, rr]))),
                          shape=(self.nt, self.nt))
        self._factor(A, rkeys.size, solver)

    def _factor(self, A, nrows, solver):
        self.A = A
        if solver == "splu":
            self.lu = splu(A, permc_spec="COLAMD", diag_pivot_thresh=0.1, options=dict(SymmetricMode=False))
            self.nnz, self._solve = self.lu.L.nnz + self.lu.U.nnz, self.lu.solve
            return
        import qdldl
        delta = 1e-12 * self.scale
        reg = sp.diags(np.r_[np.zeros(A.shape[0] - nrows), np.full(nrows, delta)])
        self.qd = qdldl.Solver(sp.triu(A - reg, format="csc"))
        self.nnz = None

        def refined(rhs):
            x = self.qd.solve(rhs)
            for _ in range(2):
                x = x + self.qd.solve(rhs - self.A @ x)
            return x
        self._solve = refined

    def solve(self, b):
        rhs = np.zeros(self.nt)
        rhs[self.mode_dof] = -b[self.mode_pos] / self.mode_scale
        rhs[2 * self.nk:] = b[self.row_pos] * self.scale
        x = self._solve(rhs)
        out = np.empty(self.n)
        out[self.row_pos] = -x[2 * self.nk:] * self.scale
        out[self.mode_pos] = x[self.mode_dof] / self.mode_scale
        return out


def measure(n, kind, solver):
    """Run the contact-space path and, at each refactorisation, the displacement form beside it."""
    rows = []

    def on_base(cs, _, t_cs):
        t = time.perf_counter()
        d = DisplacementBase(cs, cs.base_keys, solver)
        t_d = time.perf_counter() - t
        b = np.random.default_rng(len(rows)).standard_normal(cs.base_keys.size)
        t = time.perf_counter()
        x_cs = cs.lu.solve(b)
        s_cs = time.perf_counter() - t
        t = time.perf_counter()
        x_d = d.solve(b)
        s_d = time.perf_counter() - t
        rows.append(dict(unknowns=int(cs.base_keys.size), nnz_contact=int(cs.lu.L.nnz + cs.lu.U.nnz),
                         nnz_displacement=d.nnz, factor_contact_ms=1e3 * t_cs, factor_displacement_ms=1e3 * t_d,
                         solve_contact_ms=1e3 * s_cs, solve_displacement_ms=1e3 * s_d,
                         rel_diff=float(np.abs(x_cs - x_d).max() / np.abs(x_cs).max())))
    with recording_bases(on_base):
        beam_run(n, kind)
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--model", default="timoshenko", choices=["timoshenko", "bending"])
    ap.add_argument("--solver", default="splu", choices=["splu", "qdldl"])
    a = ap.parse_args()
    load = os.getloadavg()
    rows = measure(a.n, a.model, a.solver)
    out = dict(n=a.n, model=a.model, solver=a.solver, load_before=load, load_after=os.getloadavg(),
               refactorizations=rows[::max(1, len(rows) // 10)] + rows[-1:])
    path = RESULTS / "compaction_beam_displacement.json"
    old = json.loads(path.read_text()) if path.exists() else []
    path.write_text(json.dumps(old + [out], indent=1))
    for r in out["refactorizations"]:
        print(json.dumps(r))


if __name__ == "__main__":
    main()
