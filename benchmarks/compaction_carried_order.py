"""Would METIS's ordering, carried from one base of the shear network to the next, save its cost?

From ``_ldl.NESTED_MIN_UNKNOWNS`` unknowns on, the network orders every base Laplacian anew by
METIS (``smcflow.compaction._ldl.nested_dissection``): on the 5000-bundle run, 99 orderings took
10.4–10.8 s of its 93–95 s. Consecutive bases differ by ~1 % of their unknowns, so the last
ordering could be carried to the next base instead:

* an unknown (a group of tied base nodes) takes the earliest place one of its nodes had;
* a new unknown (none of its nodes in the last base) is placed by the last elimination tree:
  just before the lowest common ancestor of its ordered neighbours (the separator above them; the
  place right after a neighbour, or at the very end, fills far more, see the results file).

This script runs the benchmarks' shear case (``_shear_bases.shear_run``) with every base recorded
with its nodes, and on each nested-dissection base (after the first) measures, one after the other
in this process: METIS's ordering and the carried one (wall time), and the numeric LDLᵀ under each
(wall time, non-zeros). The carried ordering is always carried from METIS's ordering of the base
before (one base carried, the best case: carrying over several bases can only add fill).

Usage: python benchmarks/compaction_carried_order.py [--n 5000]
Writes benchmarks/results/compaction_carried_order.json.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _shear_bases import recording_bases, shear_run  # noqa: E402

from smcflow.compaction import _ldl, _network, warm_up  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"


def _common_ancestor(parent, positions):
    """The lowest common ancestor of ``positions`` in the elimination tree ``parent`` (−1: none)."""
    a = int(positions[0])
    for b in positions[1:]:
        b = int(b)
        while a != b and a >= 0 and b >= 0:
            if a < b:
                a = parent[a]
            else:
                b = parent[b]
        if a < 0 or b < 0:
            return -1
    return a


def carried_order(K, items, unknown, rank, parent):
    """The last ordering carried to K (new → old); ``rank``: each node's place in the last ordering
    (inf: none), ``parent``: the last elimination tree (in places)."""
    n = K.shape[0]
    ok = unknown >= 0
    r = np.full(n, np.inf)
    np.minimum.at(r, unknown[ok], rank[items[ok]])
    where = np.where(np.isfinite(r), r, -1).astype(np.int64)   # a place in the last tree (−1: none)
    new = ~np.isfinite(r)
    A = (K + K.T).tocsr()
    step = 0.5
    while new.any():
        placed = False
        for j in np.flatnonzero(new):
            nb = A.indices[A.indptr[j]:A.indptr[j + 1]]
            nb = np.unique(where[nb[(~new[nb]) & (where[nb] >= 0)]])
            if nb.size == 0:
                continue
            top = _common_ancestor(parent, nb)
            placed, new[j] = True, False
            if top < 0:
                r[j], where[j] = np.inf, -1                         # no common ancestor: last
            else:
                r[j] = top + step if top in nb else top - step     # after an ancestor neighbour, else before the separator
                where[j] = top
        step *= 0.5
        if not placed:
            break
    return np.argsort(r, kind="stable").astype(np.int64)


def _numeric_seconds(sym):
    t = time.perf_counter()
    _ldl._numeric(*sym)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=5000)
    args = ap.parse_args()
    warm_up()
    last = {}
    real_base = _network._base_network

    def base_network(base, *a):
        out = real_base(base, *a)
        last["items"], last["unknown"] = base.copy(), out[4][out[2]]      # the nodes, gx[lab]
        last["nodes"] = a[4].size                                            # node_bundle: every node
        return out

    rows, prev = [], {}

    def on_matrix(K):
        n = K.shape[0]
        if n < _ldl.NESTED_MIN_UNKNOWNS:
            prev.clear()
            return
        items, unknown = last["items"], last["unknown"]
        t = time.perf_counter()
        fresh = _ldl.nested_dissection(K)
        t_metis = time.perf_counter() - t
        sym = _ldl._symbolic(K, fresh)
        row = dict(unknowns=n, metis_s=t_metis, metis_nnz=int(sym[4].sum()), metis_numeric_s=_numeric_seconds(sym))
        if prev:
            t = time.perf_counter()
            perm = carried_order(K, items, unknown, prev["rank"], prev["parent"])
            row["carried_s"] = time.perf_counter() - t
            sym_c = _ldl._symbolic(K, perm)
            row["carried_nnz"], row["carried_numeric_s"] = int(sym_c[4].sum()), _numeric_seconds(sym_c)
            row["new_unknowns"] = int(n - np.unique(unknown[(unknown >= 0) & np.isfinite(prev["rank"][items])]).size)
        pinv = np.empty(n, np.int64)
        pinv[fresh] = np.arange(n)
        rank = np.full(last["nodes"], np.inf)
        ok = unknown >= 0
        rank[items[ok]] = pinv[unknown[ok]]
        prev.update(rank=rank, parent=sym[3])
        rows.append(row)
        print(json.dumps(row), flush=True)

    _network._base_network = base_network
    try:
        with recording_bases(on_matrix):
            res, wall = shear_run(args.n)
    finally:
        _network._base_network = real_base
    carried = [r for r in rows if "carried_nnz" in r]
    ratio = np.array([r["carried_nnz"] / r["metis_nnz"] for r in carried])
    summary = dict(
        n=args.n, events=int(res.events), wall_s=wall, nested_bases=len(rows), load=os.getloadavg(),
        metis_s=sum(r["metis_s"] for r in rows), carried_s=sum(r["carried_s"] for r in carried),
        nnz_ratio_median=float(np.median(ratio)), nnz_ratio_range=[float(ratio.min()), float(ratio.max())],
        numeric_ratio_median=float(np.median([r["carried_numeric_s"] / r["metis_numeric_s"] for r in carried])),
        metis_numeric_s=sum(r["metis_numeric_s"] for r in carried),
        carried_numeric_s=sum(r["carried_numeric_s"] for r in carried))
    print(json.dumps(summary, indent=1))
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "compaction_carried_order.json").write_text(json.dumps(dict(summary=summary, bases=rows), indent=1))


if __name__ == "__main__":
    main()
