"""What every fidelity level hands back to the pipeline (internal contract)."""
from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from smcflow.errors import InputError

FORCE_CSV = "force.csv"
LEVEL_JSON = "level.json"


@dataclass(frozen=True)
class LevelResult:
    """Force history and scalar results of one solved scene, SI units.

    ``t`` (s), ``gap`` (m), ``force`` (N) have one entry per output time; ``front`` is the
    front position (m; the radius of a disc charge, the flow length of a plate) or None;
    ``scalars`` holds level-specific results (mass balance, p_seg statistics, ...);
    ``case_dir`` is the OpenFOAM case (None for the closed form); ``fields`` lists VTK files.
    """

    t: np.ndarray
    gap: np.ndarray
    force: np.ndarray
    front: np.ndarray | None = None
    scalars: dict = field(default_factory=dict)
    case_dir: Path | None = None
    fields: tuple[Path, ...] = ()
    columns: dict = field(default_factory=dict)


def cut_at_force_limit(limit, t, gap, force, front, scalars: dict):
    """Cut a solver's history after the first force above the press's ``limit`` (N).

    The solvers run the whole stroke; the press would have stopped there. Records why in
    ``scalars["stopped"]``. Returns ``(t, gap, force, front)``.
    """
    if limit is None or not np.any(force > limit):
        return t, gap, force, front
    k = max(int(np.argmax(force > limit)), 1)
    t, gap, force = t[:k + 1], gap[:k + 1], force[:k + 1]
    front = front[:k + 1] if front is not None else None
    scalars["stopped"] = (f"force limit {limit:g} N exceeded at gap {gap[-1]:.4g} m "
                          "(the solver ran the full stroke)")
    return t, gap, force, front


def write_level(out: Path, res: LevelResult) -> None:
    """Write the force history CSV and the level's metadata (what post-processing reads back)."""
    cols = {"t_s": res.t, "gap_m": res.gap, "force_N": res.force}
    if res.front is not None:
        cols["front_m"] = res.front
    cols.update(res.columns)
    names = list(cols)
    with open(out / FORCE_CSV, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for row in zip(*(np.asarray(cols[k], float) for k in names)):
            w.writerow([repr(float(v)) for v in row])
    meta = {"scalars": res.scalars, "case_dir": str(res.case_dir) if res.case_dir else None,
            "fields": [str(p) for p in res.fields]}
    (out / LEVEL_JSON).write_text(json.dumps(meta, indent=2, default=float))


def read_level(out: Path) -> LevelResult:
    """Read back what :func:`write_level` wrote (for ``--post-only``)."""
    path = out / FORCE_CSV
    if not path.is_file() or not (out / LEVEL_JSON).is_file():
        raise InputError(f"{out}: no finished run to post-process ({FORCE_CSV} or {LEVEL_JSON} missing); "
                         "run the scene first")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]], float).reshape(-1, len(names))
    cols = {n: data[:, i] for i, n in enumerate(names)}
    meta = json.loads((out / LEVEL_JSON).read_text())
    extra = {k: v for k, v in cols.items() if k not in ("t_s", "gap_m", "force_N", "front_m")}
    return LevelResult(cols["t_s"], cols["gap_m"], cols["force_N"], cols.get("front_m"),
                       meta["scalars"], Path(meta["case_dir"]) if meta["case_dir"] else None,
                       tuple(Path(p) for p in meta["fields"]), extra)
