"""Can an LDLᵀ of the beams' contact-space matrix, or a symmetric LU, replace its LU (SuperLU)?

The contact-space matrix of the beam models (``smcflow.compaction._contact_space``)

    M0 = [[C G Cᵀ, C N σ], [σ Nᵀ Cᵀ, −η σ]]

is symmetric; the solver factorises it by SuperLU (COLAMD, partial pivoting), whose factors reach
2.7 M non-zeros on the 600-bundle Timoshenko case at φ = 30 %. Its solves and factorisations are
most of that case's time (``benchmarks/results/compaction_beams.md``). A symmetric LDLᵀ with static
pivots (QDLDL's) cannot factorise M0 as it is: the translation rows have a zero diagonal (η = 0),
and so do the rows of contacts at a bundle's first node (zero clamped flexibility). This script
hooks the refactorisations of a run, keeps every ``--every``-th matrix M0 and its right-hand side,
and measures three ways to an LDLᵀ beside SuperLU, on the same matrices in one process:

* ``qd``: M0 made quasi-definite, −δσ added on every mode row and +δ·max diag on the zero-diagonal
  contact rows, QDLDL (AMD), then steps of iterative refinement against M0, and GMRES(20)
  preconditioned by that factor (at most 100 iterations, to a residual of 1e-15);
* ``zero``: only the exactly zero diagonals regularised (the rotation rows keep their −ησ), the
  same refinement and GMRES;
* ``block``: M0 exactly, under a block ordering that makes every pivot definite: the contact rows
  with a flexibility first (their AMD order), then the modes, then the zero-flexibility contacts;
  factorised by ``smcflow.compaction._ldl``'s compiled up-looking LDLᵀ;
* ``symmetric``: SuperLU itself in its symmetric mode, M0 permuted by AMD's symmetric order (natural
  column order, diagonal pivots preferred above a threshold of 0.1, 0.01 or 0.001 of the column).

The error is max |x − x_LU| / max |x_LU|, x_LU SuperLU's solution (residual ~1e-15).
Writes benchmarks/results/compaction_beam_ldl.json.

Usage: python benchmarks/compaction_beam_ldl.py [--n 600] [--every 20] [--deltas 1e-12 1e-10 1e-8]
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
from scipy.sparse.linalg import LinearOperator, gmres, splu

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _contact_bases import beam_run, recording_bases  # noqa: E402
from smcflow.compaction import _ldl, warm_up  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"


def captured_matrices(n: int, every: int):
    """Run Timoshenko to φ = 30 % on n bundles (L = 50 mm √(n/600)) and keep every ``every``-th
    factorised M0, with its base keys and right-hand side."""
    kept, calls = [], [0]

    def on_base(cs, M, _):
        calls[0] += 1
        if calls[0] % every == 0:
            kept.append(dict(M=M, keys=cs.base_keys.copy(), nc=cs.nc, b=cs.b0.copy(),
                             sigma=cs.sigma[(cs.base_keys[cs.base_keys >= cs.nc] - cs.nc) // 2]))

    with recording_bases(on_base):
        r, _ = beam_run(n)
    return kept, r.events, calls[0]


def timed(f, repeat=1):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return out, best


def err(x, ref):
    return float(np.abs(x - ref).max() / np.abs(ref).max())


def refined(solve, M, b, steps):
    """Errors after 0 … steps refinement steps against M (returned with the last iterate)."""
    x = solve(b)
    out = [x]
    for _ in range(steps):
        x = x + solve(b - M @ x)
        out.append(x)
    return out


def amd_order(A):
    """AMD's order of A's pattern (QDLDL's, on an SPD matrix with that pattern)."""
    import qdldl
    n = A.shape[0]
    B = sp.triu(abs(A) + sp.diags(np.full(n, abs(A).max() + 1.0)), format="csc")
    return np.asarray(qdldl.Solver(B, upper=True).factors()[2], np.int64)


def measure(c, deltas):
    import qdldl
    M, keys, nc, b = c["M"].tocsc(), c["keys"], c["nc"], c["b"]
    n = M.shape[0]
    lu, t_lu = timed(lambda: splu(M, permc_spec="COLAMD", diag_pivot_thresh=0.1, options=dict(SymmetricMode=False)))
    x, t_lus = timed(lambda: lu.solve(b), 5)
    d = M.diagonal()
    mode = keys >= nc
    zero_flex = ~mode & (d == 0)
    scale = np.abs(d[~mode]).max()
    row = dict(n=n, modes=int(mode.sum()), zero_flex=int(zero_flex.sum()), lu_nnz=int(lu.L.nnz + lu.U.nnz),
               lu_factor_ms=1e3 * t_lu, lu_solve_ms=1e3 * t_lus, qd=[], zero=[])
    for delta in deltas:
        for kind in ("qd", "zero"):
            reg = np.zeros(n)
            where = mode if kind == "qd" else mode & (d == 0)
            reg[where] = -delta * (c["sigma"] if kind == "qd" else c["sigma"][(d == 0)[mode]])
            reg[zero_flex] = delta * scale
            try:
                f, t_f = timed(lambda: qdldl.Solver(sp.triu(M + sp.diags(reg), format="csc"), upper=True))
            except Exception as e:                 # a zero pivot left
                row[kind].append(dict(delta=delta, failed=str(e)))
                continue
            _, t_s = timed(lambda: f.solve(b), 5)
            entry = dict(delta=delta, nnz=int(f.factors()[0].nnz), factor_ms=1e3 * t_f, solve_ms=1e3 * t_s,
                         refinement_errors=[err(v, x) for v in refined(f.solve, M, b, 3)])
            its = [0]
            xg, _ = gmres(M, b, M=LinearOperator((n, n), matvec=f.solve), x0=f.solve(b), rtol=1e-15, atol=0.0,
                          restart=20, maxiter=5, callback=lambda _: its.__setitem__(0, its[0] + 1),
                          callback_type="pr_norm")
            entry.update(gmres_iterations=its[0], gmres_error=err(xg, x))
            row[kind].append(entry)
    # block order: contacts with a flexibility (AMD), modes, zero-flexibility contacts
    amd = amd_order(M)
    flex = np.flatnonzero(~mode & ~zero_flex)
    rank = np.empty(n, np.int64)
    rank[amd] = np.arange(n)
    rest = [i[np.argsort(rank[i])] for i in (np.flatnonzero(mode), np.flatnonzero(zero_flex))]
    perm = np.concatenate([flex[amd_order(M[flex][:, flex])], *rest])

    (Lp, Li, Lx, D, ok), t_b = timed(lambda: _ldl._numeric(*_ldl._symbolic(sp.triu(M, format="csc"), perm)))
    if ok:
        solve = lambda rhs: _ldl._solve_factored(Lp, Li, Lx, D, perm, np.asarray(rhs, float))  # noqa: E731
        _, t_bs = timed(lambda: solve(b), 5)
        row["block"] = dict(nnz=int(Lx.size), factor_ms=1e3 * t_b, solve_ms=1e3 * t_bs,
                            refinement_errors=[err(v, x) for v in refined(solve, M, b, 1)],
                            residual=float(np.abs(b - M @ solve(b)).max() / (abs(M).max() * np.abs(x).max())))
    else:
        row["block"] = dict(failed="zero pivot")
    p = amd                     # symmetric mode: SuperLU on M0 in AMD's order
    Mp = M[p][:, p].tocsc()
    row["symmetric"] = []
    for threshold in (0.1, 0.01, 0.001):
        f, t_f = timed(lambda: splu(Mp, permc_spec="NATURAL", diag_pivot_thresh=threshold,
                                    options=dict(SymmetricMode=True)))
        y, t_s = timed(lambda: f.solve(b[p]), 5)
        xs = np.empty(n)
        xs[p] = y
        row["symmetric"].append(dict(threshold=threshold, nnz=int(f.L.nnz + f.U.nnz), factor_ms=1e3 * t_f,
                                     solve_ms=1e3 * t_s, error=err(xs, x)))
    row["lu_residual"] = float(np.abs(b - M @ x).max() / (abs(M).max() * np.abs(x).max()))
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=600)
    ap.add_argument("--every", type=int, default=20)
    ap.add_argument("--deltas", type=float, nargs="*", default=[1e-12, 1e-10, 1e-8])
    a = ap.parse_args()
    warm_up()
    kept, events, refactors = captured_matrices(a.n, a.every)
    _ldl._numeric(np.zeros(2, np.int64), np.zeros(0, np.int64), np.zeros(0), -np.ones(1, np.int64),
                  np.zeros(1, np.int64))                              # compiled (or loaded) before timing
    rows = []
    for c in kept:
        rows.append(measure(c, a.deltas))
        r = rows[-1]
        qd = " ".join(f"{e['delta']:.0e}: " + ("failed" if "failed" in e else
                      f"{e['nnz']} nnz {e['factor_ms']:.1f}/{e['solve_ms']:.2f} ms errors "
                      + ",".join(f"{v:.1e}" for v in e["refinement_errors"])) for e in r["qd"])
        print(f"n {r['n']}: LU {r['lu_nnz']} nnz {r['lu_factor_ms']:.1f}/{r['lu_solve_ms']:.2f} ms | qd {qd} | "
              f"block {r['block']}", flush=True)
    out = dict(n_bundles=a.n, events=events, refactorisations=refactors, every=a.every, load=os.getloadavg(),
               matrices=rows)
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "compaction_beam_ldl.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
