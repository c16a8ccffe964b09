"""Compaction benchmark, side by side with the thesis listing (and fibermat when available).

Runs, in one process tree on this machine:
  1. the listing (the thesis's Appendix I, ``SMCFLOW_THESIS_LISTING``, ``benchmarks/_listing.py``) on its own 600 bundles, shear, 4 % -> 30 %;
  2. the listing on OUR 600 (and 100) bundles with --reduction 0 (every crossing, like smcflow);
  3. smcflow on the same bundles: exact path (release) and the listing's rule
     (rule="listing", the listing's 2-thickness top clearance) to compare the
     φ path and the mean force;
  4. Timoshenko Ψ = 0.3: the listing (--young 5.625e12) for --timo-iters events, smcflow to the φ
     it reached and to 30 %;
  5. (fibermat 1.0.12: see benchmarks/compaction_vs_fibermat.py)
  6. scale: shear to 30 % for N in --scale (L = 50 mm √(N/600)), time vs N and fitted exponent.
  7. first call (--only-first-call): the cold compile on an empty numba cache (the set-up's
     warm_up), then the first `smcflow compact` of the 600-bundle case in a fresh process.
  8. beams (--only-beams): Timoshenko Ψ = 0.3 and bending (E = 5.625e12 Pa, G = 1 GPa), 4 % -> 30 %,
     on 600 bundles with a baseline commit's code side by side, and on --beam-scale sizes with a
     time cap; its own files benchmarks/results/compaction_beams.json and .md.
  9. sampled φ (--only-sampled): compact_sampled (the equilibrium at sampled platen positions by a
     warm-started active set) vs N, the event path side by side where it finishes, states compared;
     writes benchmarks/results/compaction_sampled.json and .md.
  10. compile (--only-compile): the cold compile on an empty numba cache (the 600-bundle shear
     `smcflow compact`, and the set-up's full warm_up), the first call after set-up (a fresh
     process, imports included) and the warm call, for this tree and any --compile-tree given
     (side by side, alternating); written to benchmarks/results/compaction_compile.json and .md.
Writes benchmarks/results/compaction_benchmark.json and .md. Ratios and medians, never a unit test.

Usage: python benchmarks/compaction_benchmark.py [--quick] [--skip-listing] [--scale 600 1200 2400 5000]
       [--only-default | --only-reduced | --only-scale | --only-first-call]   (one part, merged into the JSON)
       [--only-beams [--beam-scale 600 5000] [--beam-baseline COMMIT] [--beam-cap SECONDS]]
       [--only-sampled [--sampled-ns 600 ... 20000] [--sampled-events-up-to 5000] [--samples 300]]
       [--only-compile [--compile-tree LABEL=PATH ...] [--compile-repeat K]]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _listing import require_listing  # noqa: E402
from _power_law import power_law  # noqa: E402
RESULTS = ROOT / "benchmarks" / "results"
sys.path.insert(0, str(ROOT))

from smcflow.compaction import BeamModel, build_mesh, compact, dropped_gaps, warm_up  # noqa: E402
from smcflow.mesostructure import generate_stack  # noqa: E402

E_TIMO = 5.625e12  # Ψ = (e/l)√(E/G) = 0.3


def listing(args: list[str], dump: str | None = None) -> dict:
    cmd = [sys.executable, str(require_listing()), "--json", *args] + (["--dump", dump] if dump else [])
    t = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    d = json.loads(out.stdout.strip().splitlines()[-1])
    d["wall_s"] = time.perf_counter() - t
    return d


def ours(stack, model, phi, repeat: int = 1, **kw) -> tuple[dict, object]:
    """smcflow's run: wall time (the median of ``repeat`` runs, all listed) and its figures."""
    walls = []
    for _ in range(repeat):
        t = time.perf_counter()
        r = compact(stack, model, phi, **kw)
        walls.append(time.perf_counter() - t)
    return dict(wall_s=float(np.median(walls)), walls_s=walls, events=r.events, releases=r.releases, active=int(r.active[-1]),
                contacts=int(r.contacts[-1]), mean_contact_force=float(r.final.contact_forces.mean()),
                refactorizations=r.refactorizations, dofs=int(model.dofs_per_node * r.mesh.n_nodes),
                maxrss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024), r


def stack_for_listing(n: int, tmp: Path):
    """Our n bundles (seed 0, 50 mm) and the bundle file the listing reads with --input."""
    s = generate_stack(n, 25e-3, 1e-3, 0.1e-3, 50e-3, seed=0)
    npz = tmp / f"b{n}.npz"
    np.savez(npz, x=s.x, y=s.y, theta=s.theta, length=s.length)
    return s, npz


def compare_with_listing(n: int, tmp: Path) -> dict:
    s, npz = stack_for_listing(n, tmp)
    dump = str(tmp / f"f{n}.npz")
    base = listing(["--input", str(npz), "--reduction", "0", "--phimax", "0.3"], dump)
    d = np.load(dump)
    # the listing's top platen starts 2 thicknesses above the stack and its φ ignores it:
    # compare at the same platen travel τ = H (1 − φ0/φ_final)
    H, e = s.height, 1e-4
    tau = H * (1 - base["phi0"] / base["phi_final"])
    mesh = build_mesh(s, 2 * e)
    phit = float(mesh.phi(tau))
    model = BeamModel("shear", 1e9)
    lst, rl = ours(s, model, phit, mesh=mesh, rule="listing")
    exa, rx = ours(s, model, phit, mesh=mesh)
    fb = d["contact_forces"]
    thr = 1e-9 * fb.max()
    fl = rl.final.force[rl.final.force > thr]
    fx = rx.final.force[rx.final.force > thr]
    pb = np.unique(np.round(d["phi_events"], 9))
    pl = np.unique(np.round(base["phi0"] * H / (H - rl.tau), 9))
    common = np.intersect1d(pb, pl).size
    own, _ = ours(s, model, 0.3, repeat=5)             # default: the spring network (shear)
    own_cs, _ = ours(s, model, 0.3, network=False)     # the contact-space formulation, same path
    return dict(n=n, listing=base, smcflow_listing_rule=lst, smcflow_exact=exa, smcflow_exact_own_phi=own,
                smcflow_exact_own_phi_contact_space=own_cs,
                mean_force_listing=float(fb[fb > thr].mean()), mean_force_smcflow_listing_rule=float(fl.mean()),
                mean_force_smcflow_exact=float(fx.mean()),
                rel_diff_listing_rule=float(fl.mean() / fb[fb > thr].mean() - 1),
                rel_diff_exact=float(fx.mean() / fb[fb > thr].mean() - 1),
                phi_path_distinct_listing=int(pb.size), phi_path_distinct_ours=int(pl.size), phi_path_common=int(common),
                speedup_same_problem=base["wall_s"] / own["wall_s"])


def compare_reduced(n: int, tmp: Path, gap: int = 20) -> dict:
    """The listing's default problem (crossings < 20 layers apart) on our bundles, both solvers."""
    s, npz = stack_for_listing(n, tmp)
    base = listing(["--input", str(npz), "--reduction", str(gap), "--phimax", "0.3"])
    H, e = s.height, 1e-4
    tau = H * (1 - base["phi0"] / base["phi_final"])
    model = BeamModel("shear", 1e9)
    mesh = build_mesh(s, 2 * e, max_layer_gap=gap)
    same, r = ours(s, model, float(mesh.phi(tau)), mesh=mesh)          # the listing's platen travel
    mesh0 = build_mesh(s, max_layer_gap=gap)
    red, r0 = ours(s, model, 0.3, mesh=mesh0)                          # own platen, to 30 %
    g = dropped_gaps(mesh0, s, r0.final.deflection)
    full, _ = ours(s, model, 0.3)
    return dict(n=n, max_layer_gap=gap, listing=base, smcflow_same_travel=same, smcflow_reduced_30=red,
                smcflow_full_30=full, dropped=int(g.size), dropped_interpenetrating=int(np.sum(g < 0)),
                dropped_min_gap_over_e=float(g.min() / e) if g.size else None,
                mean_force_reduced_vs_full=red["mean_contact_force"] / full["mean_contact_force"] - 1,
                speedup_same_problem=base["wall_s"] / same["wall_s"])


def scale_series(ns, kind: str = "shear") -> dict:
    """Shear (or Timoshenko Ψ = 0.3) to 30 % for N bundles on L = 50 mm √(N/600); each N in its
    own process (its own peak RSS, VmHWM: getrusage's maxrss of a child would include the parent's
    peak at the fork)."""
    scale = []
    model = "BeamModel('shear', 1e9)" if kind == "shear" else f"BeamModel('timoshenko', 1e9, {E_TIMO!r})"
    for n in ns:
        code = ("import json, sys, time, resource; import numpy as np; sys.path.insert(0, %r); "
                "from smcflow.compaction import BeamModel, compact; from smcflow.mesostructure import generate_stack; "
                "from smcflow.compaction import warm_up; warm_up(); "
                "n = %d; L = 50e-3 * np.sqrt(n / 600); s = generate_stack(n, 25e-3, 1e-3, 0.1e-3, L, seed=0); "
                "t = time.perf_counter(); r = compact(s, %s, 0.3); w = time.perf_counter() - t; "
                "print(json.dumps(dict(n=n, size=L, model=%r, wall_s=w, events=r.events, releases=r.releases, "
                "dofs=r.mesh.n_nodes, mean_contact_force=float(r.final.contact_forces.mean()), "
                "maxrss_mb=[int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM')][0] / 1024)))"
                ) % (str(ROOT), n, model, kind)
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
        d = json.loads(p.stdout.strip().splitlines()[-1])
        scale.append(d)
        print(json.dumps(d), flush=True)
    key = "scale" if kind == "shear" else f"scale_{kind}"
    out = {key: scale, f"{key}_load": os.getloadavg()}
    if len(scale) > 1:
        out[f"{key}_exponent" if kind != "shear" else "scale_exponent"] = power_law(
            [d["n"] for d in scale], [d["wall_s"] for d in scale])[1]
    return out


CLI_600 = ["compact", "--model", "shear", "--n", "600", "--length", "25e-3", "--width", "1e-3",
           "--thickness", "0.1e-3", "--size", "50e-3", "--shear-modulus", "1e9", "--phi-target", "0.30",
           "--seed", "0"]


def _timed(cmd: list[str], env: dict) -> tuple[float, str]:
    """Wall clock of a fresh process (imports included) and its standard output."""
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env)
    return time.perf_counter() - t, p.stdout


def first_call(repeat: int = 3) -> dict:
    """The user's view of the compile: numba's cache emptied (NUMBA_CACHE_DIR, a fresh folder),
    (a) the set-up's warm-up in a fresh process: the cold compile; (b) then `smcflow compact` on
    the 600-bundle case in a fresh process, as after `smcflow bootstrap`: the first call
    (``repeat`` fresh processes, the median; the cache is only read); (c) `smcflow compact` on a
    second empty cache, which compiles what it needs itself (no set-up)."""
    py = [sys.executable, "-c", "from smcflow.compaction import warm_up; print(warm_up())"]
    cli = [sys.executable, "-m", "smcflow.cli.main", *CLI_600]
    out: dict = dict(load_before=os.getloadavg())
    with tempfile.TemporaryDirectory() as c1, tempfile.TemporaryDirectory() as c2:
        env = dict(os.environ, NUMBA_CACHE_DIR=c1, PYTHONPATH=str(ROOT))
        out["cold_compile_warm_up_s"], _ = _timed(py, env)
        walls, seconds = [], []
        for _ in range(repeat):
            w, text = _timed(cli, env)
            walls.append(w)
            seconds.append(float(next(ln.split()[1] for ln in text.splitlines() if ln.startswith("seconds "))))
        out.update(first_call_after_setup_s=float(np.median(walls)), first_call_walls_s=walls,
                   first_call_reported_seconds=seconds)
        env2 = dict(env, NUMBA_CACHE_DIR=c2)
        out["cold_first_call_without_setup_s"], _ = _timed(cli, env2)
    out["load_after"] = os.getloadavg()
    print(json.dumps(out), flush=True)
    return out


#: one beam run in a fresh process (its own numba cache warm-up and peak RSS, VmHWM): the source
#: tree on sys.path, then N, the model kind and Young's modulus; prints one JSON line
_BEAM_RUN = """
import json, os, sys, time
sys.path.insert(0, sys.argv[1])
import numpy as np
from smcflow.compaction import BeamModel, compact
from smcflow.mesostructure import generate_stack
n, kind, young = int(sys.argv[2]), sys.argv[3], float(sys.argv[4])
model = BeamModel(kind, 1e9, young)
compact(generate_stack(40, 10e-3, 1e-3, 0.1e-3, 15e-3, seed=0), model, 0.2)   # compile or load the kernels
L = 50e-3 * np.sqrt(n / 600)
s = generate_stack(n, 25e-3, 1e-3, 0.1e-3, L, seed=0)
load = os.getloadavg()
t = time.perf_counter()
r = compact(s, model, 0.3)
w = time.perf_counter() - t
f = r.final.contact_forces
print(json.dumps(dict(n=n, size=L, model=kind, young=young, wall_s=w, events=r.events, releases=r.releases,
                      refactorizations=r.refactorizations, factor_s=r.factor_seconds, nodes=r.mesh.n_nodes,
                      mean_contact_force=float(f.mean()), platen_force=r.final.platen_force,
                      load_before=load, load_after=os.getloadavg(),
                      maxrss_mb=[int(l.split()[1]) for l in open("/proc/self/status")
                                 if l.startswith("VmHWM")][0] / 1024)))
"""


def _beam_run(tree: Path, n: int, kind: str, cap: float) -> dict:
    """One beam run (:data:`_BEAM_RUN`) of the code in ``tree``, stopped after ``cap`` seconds."""
    cmd = [sys.executable, "-c", _BEAM_RUN, str(tree), str(n), kind, repr(E_TIMO)]
    env = dict(os.environ, PYTHONPATH=str(tree))
    load = os.getloadavg()
    t = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env, timeout=cap)
    except subprocess.TimeoutExpired:
        return dict(n=n, model=kind, finished=False, cap_s=cap, wall_s=time.perf_counter() - t, load_before=load,
                    load_after=os.getloadavg())
    d = json.loads(p.stdout.strip().splitlines()[-1])
    d["finished"] = True
    return d


def _baseline_tree(commit: str, into: Path) -> Path:
    """The ``smcflow`` package of ``commit`` (git archive), to run the old code side by side."""
    tar = subprocess.run(["git", "-C", str(ROOT), "archive", commit, "smcflow"], capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", str(into)], input=tar.stdout, check=True)
    return into


def beams_section(ns, baseline: str, cap: float) -> dict:
    """Timoshenko Ψ = 0.3 and bending to 30 %: the baseline commit and this tree side by side at
    600 bundles (alternating, in fresh processes), then this tree at each N of ``ns`` (L = 50 mm
    √(N/600)), each run stopped after ``cap`` seconds (recorded as not finished)."""
    rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                         text=True).stdout.strip()
    out: dict = dict(machine=dict(cpus=os.cpu_count(), load=os.getloadavg()), baseline=baseline, tree=rev,
                     cap_s=cap, side_by_side=[], scale=[])
    with tempfile.TemporaryDirectory() as tmp:
        old = _baseline_tree(baseline, Path(tmp))
        for kind in ("timoshenko", "bending"):
            pair = dict(model=kind, baseline=_beam_run(old, 600, kind, cap), tree=_beam_run(ROOT, 600, kind, cap))
            if pair["baseline"]["finished"] and pair["tree"]["finished"]:
                pair["speedup"] = pair["baseline"]["wall_s"] / pair["tree"]["wall_s"]
            out["side_by_side"].append(pair)
            print(json.dumps(pair), flush=True)
            _save_beams(out)
    for n in ns:
        for kind in ("timoshenko", "bending"):
            d = _beam_run(ROOT, n, kind, cap)
            out["scale"].append(d)
            print(json.dumps(d), flush=True)
            _save_beams(out)
    return out


def _save_beams(out: dict) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "compaction_beams.json").write_text(json.dumps(out, indent=1, default=float))
    (RESULTS / "compaction_beams_table.md").write_text(_beams_table(out))


def _beam_row(label: str, d: dict) -> str:
    load = f"{d['load_before'][0]:.2f} → {d['load_after'][0]:.2f}"
    if not d.get("finished"):
        return f"| {label} | {d['n']} | > {d['cap_s']:.0f} (stopped) | – | – | – | {load} |"
    return (f"| {label} | {d['n']} | {d['wall_s']:.1f} | {d['events']} ({d['releases']} releases) | "
            f"{d['refactorizations']} ({d['factor_s']:.1f} s) | {d['maxrss_mb']:.0f} | {load} |")


def _beams_table(out: dict) -> str:
    """The beam section's table (markdown), from its JSON."""
    lines = ["| model, code | N | wall s | events | refactorisations (s) | peak RSS MB | load (1 min) |",
             "|---|---|---|---|---|---|---|"]
    for p in out["side_by_side"]:
        lines.append(_beam_row(f"{p['model']}, baseline {out['baseline']}", p["baseline"]))
        lines.append(_beam_row(f"{p['model']}, this tree {out['tree']}", p["tree"]))
    for d in out["scale"]:
        lines.append(_beam_row(f"{d['model']}, this tree {out['tree']}", d))
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ sampled φ (issue 17)
SAMPLED_RECORD = (0.1, 0.2)

_SAMPLED_RUN = """
import json, sys, time; import numpy as np; sys.path.insert(0, {root!r})
from smcflow.compaction import BeamModel, compact, compact_sampled, warm_up
from smcflow.mesostructure import generate_stack
mode, n, samples, dump = {mode!r}, {n}, {samples}, {dump!r}
model = BeamModel('shear', 1e9)
small = generate_stack(40, 10e-3, 1e-3, 0.1e-3, 15e-3, seed=0)
warm_up() if mode == 'events' else compact_sampled(small, model, 0.2, samples=4)   # compiled kernels, not timed
L = 50e-3 * np.sqrt(n / 600); s = generate_stack(n, 25e-3, 1e-3, 0.1e-3, L, seed=0)
t = time.perf_counter()
r = (compact(s, model, 0.3, record_phi={rec!r}) if mode == 'events'
     else compact_sampled(s, model, 0.3, record_phi={rec!r}, samples=samples))
w = time.perf_counter() - t
np.savez(dump, **{{f'force{{i}}': st.force for i, st in enumerate(r.states)}},
         **{{f'v{{i}}': st.deflection for i, st in enumerate(r.states)}})
print(json.dumps(dict(mode=mode, n=n, size=L, wall_s=w, steps=r.events, factorizations=r.refactorizations,
                      factor_s=r.factor_seconds, nodes=r.mesh.n_nodes, platen_force=r.final.platen_force,
                      maxrss_mb=[int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM')][0] / 1024)))
"""


def _sampled_process(mode: str, n: int, samples: int, dump: Path) -> dict:
    """One run (``mode`` "events" or "sampled") of the N-bundle shear case in its own process."""
    code = _SAMPLED_RUN.format(root=str(ROOT), mode=mode, n=n, samples=samples, dump=str(dump), rec=SAMPLED_RECORD)
    load = os.getloadavg()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    d = json.loads(p.stdout.strip().splitlines()[-1])
    d["load_before"], d["load_after"] = load, os.getloadavg()
    print(json.dumps(d), flush=True)
    return d


def _state_difference(n: int, a: Path, b: Path) -> dict:
    """The unique parts of two runs' states (:func:`smcflow.compaction.sampled.state_difference`:
    forces of every row, deflections of the loaded bundles, platen force) at each record point."""
    from types import SimpleNamespace

    from smcflow.compaction import TOP
    from smcflow.compaction.sampled import state_difference
    s = generate_stack(n, 25e-3, 1e-3, 0.1e-3, 50e-3 * np.sqrt(n / 600), seed=0)
    mesh = build_mesh(s)
    za, zb = np.load(a), np.load(b)

    def state(z, i):
        f = z[f"force{i}"]
        return SimpleNamespace(mesh=mesh, force=f, deflection=z[f"v{i}"], platen_force=float(f[mesh.con_kind == TOP].sum()))
    return dict(phi=list(SAMPLED_RECORD) + [0.3],
                states=[state_difference(state(za, i), state(zb, i)) for i in range(len(SAMPLED_RECORD) + 1)])


def sampled_series(ns, events_up_to: int, samples: int) -> dict:
    """Sampled mode vs N (and the event path up to ``events_up_to``), each run in its own process,
    one at a time; states compared where both ran; exponents fitted from 2400 up."""
    rows = []
    tmp = Path(tempfile.mkdtemp())
    for n in ns:
        row = dict(n=n, sampled=_sampled_process("sampled", n, samples, tmp / f"s{n}.npz"))
        if n <= events_up_to:
            row["events"] = _sampled_process("events", n, samples, tmp / f"e{n}.npz")
            row["difference"] = _state_difference(n, tmp / f"e{n}.npz", tmp / f"s{n}.npz")
        rows.append(row)
        _save_sampled(dict(samples=samples, rows=rows))
    return _save_sampled(dict(samples=samples, rows=rows))


def _sampled_reading(rows) -> list[str]:
    """What the table says, from its own figures: iterations and cost per factorisation vs N."""
    lines = ["Per N, sampled mode: active-set iterations (= factorisations) and mean seconds per "
             "factorisation (from scratch each iteration: QDLDL with AMD below 12 000 unknowns, nested "
             "dissection from there on, `compaction._ldl`):", ""]
    for r in rows:
        s_ = r["sampled"]
        lines.append(f"- N = {r['n']}: {s_['factorizations']} iterations over {s_['steps']} positions "
                     f"({s_['factorizations'] / s_['steps']:.1f} per position), "
                     f"{1e3 * s_['factor_s'] / max(s_['factorizations'], 1):.1f} ms per factorisation, "
                     f"{100 * s_['factor_s'] / s_['wall_s']:.0f} % of the run")
    return lines + ["", "The largest force differences sit on rows at very short elements (nodes merged within 1e-9 of "
                    "the bundle length): at N = 1200 the worst row is on a 1.8 nm element, k = GS/l ≈ 6e10 N/m, so a "
                    "deflection round-off of 1e-19 m is 6e-9 N; both solutions satisfy nodal equilibrium only to that "
                    "level (the deflections agree to ΔV above).", ""]


def _fit(rows, key, lo=2400):
    pts = [(r["n"], r[key]["wall_s"]) for r in rows if key in r and r["n"] >= lo]
    if len(pts) < 2:
        return None
    return power_law([p[0] for p in pts], [p[1] for p in pts])[1]


def _save_sampled(out: dict) -> dict:
    out["exponent_sampled_from_2400"] = _fit(out["rows"], "sampled")
    out["exponent_events_from_2400"] = _fit(out["rows"], "events")
    out["cpus"] = os.cpu_count()
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "compaction_sampled.json").write_text(json.dumps(out, indent=1, default=float))
    lines = ["# Sampled-φ mode vs the event path (shear, 25 × 1 × 0.1 mm, G = 1 GPa, L = 50 mm √(N/600), seed 0, "
             "→ φ = 30 %)", "",
             f"`python benchmarks/compaction_benchmark.py --only-sampled` — {out['samples']} platen positions "
             "(equally spaced in τ, plus the record points φ = 0.1, 0.2); each run in its own process, one at a "
             "time, compiled kernels loaded before the clock starts; peak RSS = VmHWM; load = 1-min load average "
             f"before/after (this machine: {out['cpus']} cores, shared). differences over the three states "
             "(φ = 0.1, 0.2, 0.3) of what the QP determines: every row's force λ, the deflections V of the loaded "
             "bundles (ΔV / platen gap), the platen force.", "",
             "| N | nodes | sampled s | factorisations (s) | RSS MB | load | events s | events | RSS MB | load | "
             "‖Δλ‖₂/‖λ‖₂ | max Δλ / platen force | max Δλ / max λ | ΔV | loaded sets equal |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in out["rows"]:
        s_, e = r["sampled"], r.get("events")
        ld = lambda d: f"{d['load_before'][0]:.1f}/{d['load_after'][0]:.1f}"
        cells = [str(r["n"]), str(s_["nodes"]), f"{s_['wall_s']:.1f}",
                 f"{s_['factorizations']} ({s_['factor_s']:.1f})", f"{s_['maxrss_mb']:.0f}", ld(s_)]
        if e:
            df = r["difference"]["states"]
            cells += [f"{e['wall_s']:.1f}", str(e["steps"]), f"{e['maxrss_mb']:.0f}", ld(e),
                      f"{max(d['force_l2'] for d in df):.1e}", f"{max(d['force_max'] for d in df):.1e}",
                      f"{max(d['force_max_of_max'] for d in df):.1e}", f"{max(d['deflection'] for d in df):.1e}",
                      str(all(d["same_loaded"] for d in df))]
        else:
            cells += ["—"] * 9
        lines.append("| " + " | ".join(cells) + " |")
    ex_s, ex_e = out["exponent_sampled_from_2400"], out["exponent_events_from_2400"]
    lines += ["", f"Fitted exponent (time ∝ N^k, N ≥ 2400): sampled k = {ex_s if ex_s is None else round(ex_s, 2)}, "
              f"event path k = {ex_e if ex_e is None else round(ex_e, 2)}.", ""]
    lines += _sampled_reading(out["rows"])
    (RESULTS / "compaction_sampled.md").write_text("\n".join(lines))
    return out
def _child_run(cmd: list[str], env: dict) -> tuple[float, float, str]:
    """Wall clock and CPU time (user + system, its children's included) of a fresh process run in the
    tree ``env["PYTHONPATH"]`` (its working folder: ``python -c``/``-m`` put it first on sys.path),
    and its standard output."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env, cwd=env["PYTHONPATH"])
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime), p.stdout


_WARM_CALL = ("import json, time; from smcflow.compaction import BeamModel, compact; "
              "from smcflow.mesostructure import generate_stack; "
              "s = generate_stack(600, 25e-3, 1e-3, 0.1e-3, 50e-3, seed=0); m = BeamModel('shear', 1e9); "
              "compact(s, m, 0.3); w = []\n"
              "for _ in range(%d):\n t = time.perf_counter(); compact(s, m, 0.3); w.append(time.perf_counter() - t)\n"
              "print(json.dumps(w))")


def compile_rows(tree: str, repeat: int = 3) -> dict:
    """The compile figures of the source tree ``tree`` (PYTHONPATH), each on fresh numba caches:
    cold compile of the 600-bundle shear `smcflow compact` (empty cache), cold full warm_up (empty
    cache), first call after that set-up (``repeat`` fresh processes), warm call (in-process,
    ``repeat`` runs after one)."""
    out: dict = dict(tree=tree, load_before=os.getloadavg())
    py = sys.executable
    warm = [py, "-c", "from smcflow.compaction import warm_up; print(warm_up())"]
    with tempfile.TemporaryDirectory() as c1, tempfile.TemporaryDirectory() as c2:
        js = str(Path(c1) / "c.json")
        cli = [py, "-m", "smcflow.cli.main", *CLI_600, "--json", js]
        env = dict(os.environ, NUMBA_CACHE_DIR=c1, PYTHONPATH=tree)
        w, cpu, _ = _child_run(cli, env)
        rep = json.loads(Path(js).read_text())
        out["cold_cli_600"] = dict(wall_s=w, cpu_s=cpu, seconds=rep["seconds"], solver_seconds=rep["solver_seconds"],
                                   load=os.getloadavg())
        env2 = dict(env, NUMBA_CACHE_DIR=c2)
        w, cpu, _ = _child_run(warm, env2)
        out["cold_warm_up"] = dict(wall_s=w, cpu_s=cpu, load=os.getloadavg())
        probe = [py, "-c", "import inspect; from smcflow.compaction import warm_up; "
                           "print('processes' in inspect.signature(warm_up).parameters)"]
        if _child_run(probe, env)[2].strip() == "True":
            with tempfile.TemporaryDirectory() as c3:
                two = [py, "-c", "from smcflow.compaction import warm_up; print(warm_up(processes=2))"]
                w, cpu, _ = _child_run(two, dict(env, NUMBA_CACHE_DIR=c3))
                out["cold_warm_up_two_processes"] = dict(wall_s=w, cpu_s=cpu, load=os.getloadavg())
        first = [_child_run(cli, env2)[:2] + (json.loads(Path(js).read_text())["seconds"],) for _ in range(repeat)]
        out["first_call_after_setup"] = dict(wall_s=float(np.median([f[0] for f in first])),
                                             cpu_s=float(np.median([f[1] for f in first])),
                                             reported_seconds=[f[2] for f in first], walls_s=[f[0] for f in first],
                                             load=os.getloadavg())
        _, _, text = _child_run([py, "-c", _WARM_CALL % repeat], env2)
        walls = json.loads(text.strip().splitlines()[-1])
        out["warm_call"] = dict(wall_s=float(np.median(walls)), walls_s=walls, load=os.getloadavg())
    print(json.dumps(out), flush=True)
    return out


def compile_section(trees: dict, repeat: int) -> dict:
    """:func:`compile_rows` for each labelled tree, in turn (side by side on the same machine state)."""
    rows = {label: compile_rows(path, repeat) for label, path in trees.items()}
    return dict(machine=dict(cpus=os.cpu_count()), trees=trees, rows=rows,
                command="smcflow " + " ".join(CLI_600), floors=dict(cold_compile_s=30.0, first_call_s=10.0))


def _write_compile(out: dict) -> None:
    """benchmarks/results/compaction_compile.json and .md."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "compaction_compile.json").write_text(json.dumps(out, indent=1, default=float))
    lines = ["# Compaction kernels: compile time", "",
             f"`{out['command']}`; numba caches emptied (a fresh `NUMBA_CACHE_DIR`) for each cold row. Wall "
             "clock and CPU (user + system) of a fresh process, imports included; the machine is shared "
             "(2 cores): the load average is that after each row. Written by "
             "`python benchmarks/compaction_benchmark.py --only-compile`.", "",
             "| tree | row | wall s | CPU s | load (1 min) |", "|---|---|---|---|---|"]
    names = [("cold_cli_600", "cold compile on an empty cache: shear 600 `smcflow compact`"),
             ("cold_warm_up", "cold compile on an empty cache: the full warm_up (every path)"),
             ("cold_warm_up_two_processes", "the same, warm_up(processes=2): two processes side by side"),
             ("first_call_after_setup", "first call after set-up (fresh process, median)"),
             ("warm_call", "warm call (`compact`, in-process, median)")]
    for label, r in out["rows"].items():
        for key, text in names:
            if key not in r:
                continue
            d = r[key]
            lines.append(f"| {label} | {text} | {d['wall_s']:.1f} | {d.get('cpu_s', float('nan')):.1f} | "
                         f"{d['load'][0]:.2f} |")
    (RESULTS / "compaction_compile.md").write_text("\n".join(lines) + "\n")


def _save(out: dict) -> None:
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "compaction_benchmark.json").write_text(json.dumps(out, indent=1, default=float))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="100 bundles only, no 5000-bundle scale run")
    ap.add_argument("--skip-listing", action="store_true")
    ap.add_argument("--timo-iters", type=int, default=1500)
    ap.add_argument("--scale", type=int, nargs="*", default=[600, 1200, 2400, 5000])
    ap.add_argument("--scale-model", choices=["shear", "timoshenko"], default="shear",
                    help="model of --only-scale (Timoshenko: Ψ = 0.3)")
    ap.add_argument("--only-scale", action="store_true", help="only the scale series; merged into the JSON")
    ap.add_argument("--only-reduced", action="store_true",
                    help="only the listing's default (reduced) problem, both solvers; merged into the JSON")
    ap.add_argument("--only-default", action="store_true",
                    help="only the listing's default run and smcflow on its 600 bundles (median of 5), side by "
                         "side; recorded under 'default_repeat' in the JSON")
    ap.add_argument("--only-first-call", action="store_true",
                    help="only the cold compile and the first `smcflow compact` after set-up; merged into the JSON")
    ap.add_argument("--only-beams", action="store_true",
                    help="only the beam models (Timoshenko Ψ = 0.3, bending) at 600 bundles beside a baseline commit "
                         "and at --beam-scale sizes; written to benchmarks/results/compaction_beams.json")
    ap.add_argument("--beam-scale", type=int, nargs="*", default=[5000])
    ap.add_argument("--beam-baseline", default="7c6bc92", help="commit whose code runs beside this tree")
    ap.add_argument("--beam-cap", type=float, default=300.0, help="seconds after which a beam run is stopped")
    ap.add_argument("--only-sampled", action="store_true",
                    help="only the sampled-φ mode vs N, the event path side by side (compaction_sampled.json/.md)")
    ap.add_argument("--sampled-ns", type=int, nargs="*", default=[600, 1200, 2400, 5000, 10000, 20000])
    ap.add_argument("--sampled-events-up-to", type=int, default=5000)
    ap.add_argument("--samples", type=int, default=300, help="platen positions of the sampled mode")
    ap.add_argument("--only-compile", action="store_true",
                    help="only the compile rows (cold, first call after set-up, warm); "
                         "benchmarks/results/compaction_compile.json and .md")
    ap.add_argument("--compile-tree", action="append", default=[], metavar="LABEL=PATH",
                    help="another source tree measured side by side with this one (--only-compile)")
    ap.add_argument("--compile-repeat", type=int, default=3)
    a = ap.parse_args()
    if a.only_sampled:
        sampled_series(a.sampled_ns, a.sampled_events_up_to, a.samples)
        return
    if a.only_beams:
        beams_section(a.beam_scale, a.beam_baseline, a.beam_cap)
        return
    if a.only_compile:
        trees = dict(t.split("=", 1) for t in a.compile_tree)
        trees = {"this tree": str(ROOT), **trees}
        out = compile_section(trees, a.compile_repeat)
        _write_compile(out)
        return
    if a.only_first_call:
        out = json.loads((RESULTS / "compaction_benchmark.json").read_text())
        out.setdefault("first_call", []).append(first_call())
        _save(out)
        return
    if not a.only_scale:
        warm_up()
    if a.only_default:
        out = json.loads((RESULTS / "compaction_benchmark.json").read_text())
        base = listing(["--n", "600", "--phimax", "0.3"])
        s = generate_stack(600, 25e-3, 1e-3, 0.1e-3, 50e-3, seed=0)
        own, _ = ours(s, BeamModel("shear", 1e9), 0.3, repeat=5)
        out.setdefault("default_repeat", []).append(dict(listing=base, smcflow=own, load=os.getloadavg(),
                                                         speedup=base["wall_s"] / own["wall_s"]))
        _save(out)
        print(json.dumps(out["default_repeat"][-1], indent=1, default=float))
        return
    if a.only_reduced:
        out = json.loads((RESULTS / "compaction_benchmark.json").read_text())
        out["reduced_600"] = compare_reduced(600, Path(tempfile.mkdtemp()))
        _save(out)
        print(json.dumps(out["reduced_600"], indent=1, default=float))
        return
    if a.only_scale:
        out = json.loads((RESULTS / "compaction_benchmark.json").read_text())
        out.update(scale_series(a.scale, a.scale_model))
        _save(out)
        return
    out: dict = dict(machine=dict(cpus=os.cpu_count(), load=os.getloadavg()))
    tmp = Path(tempfile.mkdtemp())
    ns = [100] if a.quick else [100, 600]
    if not a.skip_listing:
        out["compare"] = []
        for n in ns:
            out["compare"].append(compare_with_listing(n, tmp))
            _save(out)
        out["listing_default_600"] = listing(["--n", "600", "--phimax", "0.3"])
        out["reduced_600"] = compare_reduced(600, tmp)
        out["speedup_vs_listing_default"] = (out["listing_default_600"]["wall_s"]
                                             / out["compare"][-1]["smcflow_exact_own_phi"]["wall_s"])
        _save(out)
        s, npz = stack_for_listing(600, tmp)
        # the listing's Timoshenko branch builds a dense N × N diagonal (102 GiB with every crossing
        # of 600 bundles): it can only run with its default reduction (crossings < 20 layers apart);
        # smcflow keeps every crossing, a larger problem
        tl = listing(["--input", str(npz), "--young", str(E_TIMO), "--phimax", "0.3",
                      "--itermax", str(a.timo_iters)])
        H = s.height
        tau = H * (1 - tl["phi0"] / tl["phi_final"])
        mesh = build_mesh(s, 2e-4)
        to, _ = ours(s, BeamModel("timoshenko", 1e9, E_TIMO), float(mesh.phi(tau)), mesh=mesh)
        out["timoshenko_equal_phi"] = dict(listing=tl, smcflow=to, speedup=tl["wall_s"] / to["wall_s"])
        _save(out)
    s = generate_stack(600, 25e-3, 1e-3, 0.1e-3, 50e-3, seed=0)
    out["timoshenko_600_to_30"], _ = ours(s, BeamModel("timoshenko", 1e9, E_TIMO), 0.3)
    _save(out)
    # fibermat 1.0.12 side by side: benchmarks/compaction_vs_fibermat.py (same bundles, both rules)
    out.update(scale_series([600, 1200] if a.quick else a.scale))
    _save(out)
    print(json.dumps(out, indent=1, default=float))


if __name__ == "__main__":
    main()
