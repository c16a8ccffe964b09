"""Side-by-side compaction benchmark against fibermat 1.0.12 (issue #4).

fibermat (F. Mahé's PyPI package, the thesis author's own code) is a peer to measure against: it is
run, never imported into smcflow. It lives in a separate venv (``/work/fibermat-venv``, with
``pandas<2.2`` and ``numpy<2``) and is driven here through a subprocess of that venv's python
running this same file with ``--worker`` (the worker imports only numpy and fibermat).

One run of this script, in one process tree:

1. fibermat, its own 600 bundles (``Mat(600, length=25, width=1, thickness=0.1, size=50,
   shear=1000 MPa, seed=0)``, periodic ``Net``, gravity ``Stack`` with every crossing kept
   (``threshold=None``), ``Mesh``), its shear model ``fibermat.model.shear.Shear`` (one DoF per node,
   K_e = (π/4) G b h / l_e [[1, −1], [−1, 1]]: an elliptical section), solved by
   ``fibermat.solve`` up to ``packing = Z0 / Z_f``. Z_f is the platen gap of φ = 30 % with
   smcflow's definition φ = Σ l w e / (L² Z), Eq. (3.26) (rectangular volume: Z_f = 2 mm here).
   fibermat stops at the first event beyond the target; its state at Z_f is interpolated linearly
   between the two bracketing events (the path is piecewise linear between events, Eqs. (3.20)–(3.25)).
2. smcflow on its own stack: ``compact(generate_stack(600, 25e-3, 1e-3, 1e-4, 50e-3, seed=0),
   BeamModel("shear", 1e9), 0.30)``, median of ``--repeat`` runs.
3. smcflow on fibermat's bundles, i.e. the same problem: an smcflow ``Stack`` built from
   fibermat's Mat (centres, orientations, gravity layers) and fibermat's own crossings and abscissae,
   ``BeamModel("shear", 1e9, section="ellipse")`` (the same element stiffness), to the same Z_f:
   (a) the exact path (contacts released when their force would turn tensile), median of runs;
   (b) fibermat's rule (``rule="listing"``: every touching row is active and stays
   active), which should reproduce fibermat's path and forces;
   (c) smcflow's own crossing detection (``stack_bundles``) of the same bundles, exact path.

Writes benchmarks/results/compaction_vs_fibermat.json and .md. This is a timing run: run it on an
otherwise idle machine (the load average before and after is recorded), no ``nice``.

Usage: python benchmarks/compaction_vs_fibermat.py [--n 600] [--repeat 3] [--itermax 100000]
           [--dump DIR] [--fibermat-npz FILE]
  (``--fibermat-npz`` reuses the dump of an earlier fibermat run, e.g. one kept with ``--dump``,
  instead of re-running it; the md then says so.) About 6 min on this machine; fibermat's worker
  peaks at ~5.2 GB of RAM (it keeps the full state after each of its ~2 100 events).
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

HERE = Path(__file__).resolve()
ROOT = HERE.parents[1]
RESULTS = ROOT / "benchmarks" / "results"
FIBERMAT_PY = Path("/work/fibermat-venv/bin/python")

# problem of the issue (SI): 25 × 1 × 0.1 mm bundles, L = 50 mm, G = 1 GPa, φ = 30 %
LENGTH, WIDTH, THICK, SIZE, G, PHI = 25e-3, 1e-3, 1e-4, 50e-3, 1e9, 0.30
MM = 1e-3  # fibermat works in mm, MPa and N


# ----------------------------------------------------------------------------------------------
# worker: runs inside /work/fibermat-venv (numpy < 2, pandas < 2.2, fibermat 1.0.12)
# ----------------------------------------------------------------------------------------------
def worker(out: str, n: int, seed: int, phi: float, itermax: int) -> None:
    import warnings

    import scipy.sparse.linalg as spla

    import fibermat
    from fibermat import Mat, Mesh, Net, Stack, solve
    from fibermat.model.shear import Shear

    class KeepEvents(Shear):
        """fibermat's Shear model; only the post-processing ``set`` is replaced: it keeps the lists of
        event states that ``fibermat.solve`` built instead of interpolating them (fibermat's
        interpolation copies them ~4 times: 9.4 GB of RAM at 1000 events of the 600-bundle case)."""

        def set(self, x_, q_, **_):
            self.x_list, self.q_list = x_, q_

    stamps = []

    def linear_solve(a, b):  # fibermat's default linear solver, timed once per event
        ts = time.perf_counter()
        r = spla.spsolve(a, b)
        stamps.append((ts, time.perf_counter()))
        return r

    t0 = time.perf_counter()
    mat = Mat(n, length=LENGTH / MM, width=WIDTH / MM, thickness=THICK / MM, size=SIZE / MM,
              shear=G * 1e-6, seed=seed)
    net = Net(mat, periodic=True)
    stack = Stack(net)  # gravity stacking (linprog); threshold=None keeps every crossing
    mesh = Mesh(stack)
    model = KeepEvents(mesh)
    t1 = time.perf_counter()
    z0 = float((mesh.z.values + 0.5 * mesh.h.values).max())  # fibermat's initial platen gap
    vol = float((mat.l * mat.b * mat.h).sum())  # rectangular volume, as smcflow's φ (3.26)
    zf = vol / ((SIZE / MM) ** 2 * phi)
    packing = z0 / zf
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t2, c2 = time.perf_counter(), time.process_time()
        sol = solve(model, packing=packing, itermax=itermax, solve=linear_solve, verbose=False)
        t3, c3 = time.perf_counter(), time.process_time()
    X, Q = sol.x_list, sol.q_list  # [u, f] and [F, H] after every event
    Z = np.asarray(sol.Z.y)  # platen gap after every event, mm
    err = np.asarray(sol.err.y)
    nK = model.K.shape[0]
    C = model.C.tocsr()
    # rows: 3 per (node i <= constraint j): bottom under i, contact i-j, top over j
    m = mesh.index.values <= mesh.constraint.values
    ri = mesh.index.values[m]
    rj = mesh.constraint.values[m]
    fib = mesh.fiber.values
    is_end = ri == rj
    pa, pb = fib[ri], fib[rj]
    # platen force and number of active contact rows (gap <= fibermat's tol) after every event
    top_force = np.array([x[nK + 2::3].sum() for x in X])
    n_active_contacts = np.empty(len(Z), np.int64)
    for k in range(len(Z)):
        gap = Q[k][nK:] - C @ X[k][:nK]
        n_active_contacts[k] = int(np.sum(gap[1::3][~is_end] <= 1e-6))
    reached = bool(Z[-1] <= zf * (1 + 1e-12))
    if reached:
        k = int(np.flatnonzero(Z <= zf)[0])  # first event at or beyond the target
        w = (Z[k - 1] - zf) / (Z[k - 1] - Z[k]) if k > 0 else 1.0
        xf = X[k - 1] + w * (X[k] - X[k - 1]) if k > 0 else X[k]
        qf = Q[k - 1] + w * (Q[k] - Q[k - 1]) if k > 0 else Q[k]
        act_f = n_active_contacts[k - 1]  # the active set on the segment [k-1, k]
    else:
        xf, qf, act_f = X[-1], Q[-1], n_active_contacts[-1]
    ff = xf[nK:]
    gapf = qf[nK:] - C @ xf[:nK]
    # crossings of the final (stacked) net, excluding end nodes (A == B)
    nm = stack.A.values < stack.B.values
    np.savez_compressed(
        out, version=fibermat.__version__ if hasattr(fibermat, "__version__") else "",
        l=mat.l.values, b=mat.b.values, h=mat.h.values, x=mat.x.values, y=mat.y.values,
        z=mat.z.values, u=mat.u.values, v=mat.v.values,
        A=stack.A.values[nm], B=stack.B.values[nm], sA=stack.sA.values[nm], sB=stack.sB.values[nm],
        xA=stack.xA.values[nm], yA=stack.yA.values[nm],
        nodes=len(mesh), dofs=nK, rows=C.shape[0], z0=z0, zf=zf, packing=packing, reached=reached,
        setup_s=t1 - t0, solve_s=t3 - t2, solve_cpu_s=c3 - c2, Z=Z, top_force=top_force, n_active_contacts=n_active_contacts,
        err_max=float(err.max()), f_contact=ff[1::3][~is_end], gap_contact=gapf[1::3][~is_end],
        pair_a=pa[~is_end], pair_b=pb[~is_end], f_top=ff[2::3], f_bottom=ff[0::3],
        f_contact_last=X[-1][nK + 1::3][~is_end], step_time_s=np.asarray(stamps) - t2, Z_last=Z[-1], active_contacts_final=act_f,
        maxrss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)


# ----------------------------------------------------------------------------------------------
# driver: runs in smcflow's venv
# ----------------------------------------------------------------------------------------------
def run_fibermat(n: int, seed: int, npz: Path, itermax: int) -> dict:
    cmd = [str(FIBERMAT_PY), str(HERE), "--worker", str(npz), "--n", str(n), "--seed", str(seed),
           "--itermax", str(itermax)]
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise RuntimeError(f"fibermat worker failed (rc {p.returncode}):\n{p.stderr[-3000:]}")
    return dict(process_wall_s=wall)


def fibermat_stack(d):
    """smcflow Stack of fibermat's bundles with fibermat's crossings and gravity layers (SI)."""
    from smcflow.mesostructure.stack import Stack
    n = d["l"].size
    h = d["h"] * MM
    layer_f = d["z"] / d["h"] - 0.5  # fibermat's z is the centre: (layer + 1/2) h
    layer = np.rint(layer_f).astype(np.int64)
    if np.max(np.abs(layer_f - layer)) > 1e-6:
        raise RuntimeError("fibermat's gravity stack is not on integer layers")
    p = np.arctan2(d["v"], d["u"])  # fibermat: in-plane angle in [−π/2, π/2)
    flip = p < 0
    theta = np.where(flip, p + np.pi, p)
    length = d["l"] * MM
    # fibermat abscissa is measured from the centre along (u, v); smcflow's from the start end
    # (centre − l/2 (cos θ, sin θ)) along (cos θ, sin θ)
    A, B = d["A"].astype(np.int64), d["B"].astype(np.int64)
    sA = np.where(flip[A], -d["sA"], d["sA"]) * MM + 0.5 * length[A]
    sB = np.where(flip[B], -d["sB"], d["sB"]) * MM + 0.5 * length[B]
    size = SIZE
    pts = np.mod(np.c_[d["xA"], d["yA"]] * MM + 0.5 * size, size)
    return Stack(x=np.mod(d["x"] * MM + 0.5 * size, size), y=np.mod(d["y"] * MM + 0.5 * size, size),
                 theta=theta, length=length, width=d["b"] * MM, thickness=h, size=size,
                 pairs=np.c_[A, B], points=pts, abscissae=np.c_[sA, sB], layer=layer,
                 descriptors=dict(source="fibermat"))


def smc_run(stack, model, phi, **kw):
    from smcflow.compaction import compact
    t, c = time.perf_counter(), time.process_time()
    r = compact(stack, model, phi, **kw)
    return time.perf_counter() - t, time.process_time() - c, r


def summarize(r, wall_s) -> dict:
    from smcflow.compaction import CONTACT
    st = r.final
    fc = st.force[r.mesh.con_kind == CONTACT]
    thr = 1e-9 * max(fc.max(), 0.0)
    area = r.mesh.area
    return dict(wall_s=wall_s, events=r.events, releases=r.releases, refactorizations=r.refactorizations,
                phi_initial=float(r.mesh.phi(0.0)), phi_final=st.phi, platen_gap_m=r.mesh.height - st.tau,
                dofs=int(r.model.dofs_per_node * r.mesh.n_nodes), rows=r.mesh.n_constraints,
                active_contacts=int(r.contacts[-1]), loaded_contacts=int(np.sum(fc > thr)),
                tensile_contacts=int(np.sum(fc < -thr)),
                mean_contact_force_N=float(fc[fc > thr].mean()), sum_contact_force_N=float(fc[fc > thr].sum()),
                platen_force_N=st.platen_force, platen_stress_Pa=st.platen_force / area)


def median_runs(stack, model, phi, repeat, **kw):
    walls, cpus, r = [], [], None
    for _ in range(repeat):
        w, c, r = smc_run(stack, model, phi, **kw)
        walls.append(w)
        cpus.append(c)
    s = summarize(r, float(np.median(walls)))
    s.update(wall_s_runs=walls, cpu_s=float(np.median(cpus)), cpu_s_runs=cpus)
    return s, r


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "load average: " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worker", help="(internal) run fibermat and dump to this .npz")
    ap.add_argument("--n", type=int, default=600)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=3, help="smcflow runs per case (median)")
    ap.add_argument("--fibermat-npz", help="reuse this fibermat dump instead of running fibermat")
    ap.add_argument("--itermax", type=int, default=100000, help="fibermat's event limit (its default, 1000, "
                    "stops the 600-bundle case at φ ≈ 18 %%)")
    ap.add_argument("--dump", help="directory for fibermat's dump (default: a temporary directory)")
    ap.add_argument("--tag", default="", help="suffix of the result files (default: none)")
    a = ap.parse_args()
    if a.worker:
        worker(a.worker, a.n, a.seed, PHI, a.itermax)
        return

    sys.path.insert(0, str(ROOT))
    from smcflow.compaction import CONTACT, BeamModel, build_mesh
    from smcflow.mesostructure import generate_stack, stack_bundles

    import hashlib
    src = {f: hashlib.sha256((ROOT / "smcflow" / "compaction" / f).read_bytes()).hexdigest()[:12]
           for f in ("solver.py", "_contact_space.py", "_kernels.py", "mesh.py")}
    git = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    out: dict = dict(n=a.n, seed=a.seed, cpus=os.cpu_count(), uptime_before=uptime(),
                     smcflow_commit=git.stdout.strip(), smcflow_compaction_sha256=src)
    RESULTS.mkdir(parents=True, exist_ok=True)
    npz = Path(a.fibermat_npz) if a.fibermat_npz else Path(a.dump or tempfile.mkdtemp()) / "fibermat_dump.npz"
    if not a.fibermat_npz:
        out["fibermat_process"] = run_fibermat(a.n, a.seed, npz, a.itermax)
        out["fibermat_reused_dump"] = False
    else:
        out["fibermat_reused_dump"] = str(npz)
    d = dict(np.load(npz))
    fc = d["f_contact"]
    thr = 1e-9 * fc.max()
    fm = dict(setup_s=float(d["setup_s"]), solve_s=float(d["solve_s"]),
              solve_cpu_s=float(d["solve_cpu_s"]) if "solve_cpu_s" in d else float("nan"), steps=int(d["Z"].size - 1),
              reached=bool(d["reached"]), nodes=int(d["nodes"]), dofs=int(d["dofs"]), rows=int(d["rows"]),
              crossings=int(d["A"].size), phi_initial=float(PHI * d["zf"] / d["z0"]),
              platen_gap_initial_m=float(d["z0"]) * MM, platen_gap_final_m=float(d["zf"]) * MM,
              packing=float(d["packing"]), err_max=float(d["err_max"]),
              active_contacts=int(d["active_contacts_final"]), loaded_contacts=int(np.sum(fc > thr)),
              tensile_contacts=int(np.sum(fc < -thr)), min_force_N=float(fc.min()),
              mean_contact_force_N=float(fc[fc > thr].mean()), sum_contact_force_N=float(fc[fc > thr].sum()),
              platen_force_N=float(d["f_top"].sum()), bottom_force_N=float(d["f_bottom"].sum()),
              platen_stress_Pa=float(d["f_top"].sum()) / SIZE ** 2,
              min_gap_contact_m=float(d["gap_contact"].min()) * MM,
              overshoot_last_step=dict(platen_gap_m=float(d["Z_last"]) * MM,
                                       phi=float(PHI * d["zf"] / d["Z_last"])),
              maxrss_mb=float(d["maxrss_mb"]))
    if "step_time_s" in d and d["step_time_s"].size:
        st = d["step_time_s"]
        fm["linear_solve_s"] = float(np.sum(st[:, 1] - st[:, 0]))
        fm["time_at_event_s"] = {str(k): float(st[k - 1, 1]) for k in (250, 500, 1000, 2000) if k <= len(st)}
    out["fibermat"] = fm
    out["fibermat"].update(out.get("fibermat_process", {}))
    print(json.dumps(dict(fibermat=fm), default=float), flush=True)

    # (2) smcflow on its own stack, the issue's call
    s_own = generate_stack(a.n, LENGTH, WIDTH, THICK, SIZE, seed=a.seed)
    out["smcflow_own"], _ = median_runs(s_own, BeamModel("shear", G), PHI, a.repeat)
    out["smcflow_own"]["crossings"] = int(s_own.pairs.shape[0])
    print(json.dumps(dict(smcflow_own=out["smcflow_own"]), default=float), flush=True)

    # (3) smcflow on fibermat's bundles and crossings, to fibermat's final platen gap
    s_fm = fibermat_stack(d)
    mesh = build_mesh(s_fm)
    if abs(mesh.height - fm["platen_gap_initial_m"]) > 1e-12:
        raise RuntimeError(f"bulky heights differ: smcflow {mesh.height} m, fibermat {fm['platen_gap_initial_m']} m")
    phi_same = float(mesh.volume / (mesh.area * fm["platen_gap_final_m"]))
    ell = BeamModel("shear", G, section="ellipse")
    out["smcflow_same_exact"], r_ex = median_runs(s_fm, ell, phi_same, a.repeat, mesh=mesh)
    print(json.dumps(dict(smcflow_same_exact=out["smcflow_same_exact"]), default=float), flush=True)
    out["smcflow_same_fibermat_rule"], r_fr = median_runs(s_fm, ell, phi_same, max(1, a.repeat - 1),
                                                          mesh=mesh, rule="listing")
    print(json.dumps(dict(smcflow_same_fibermat_rule=out["smcflow_same_fibermat_rule"]), default=float), flush=True)
    # per-contact comparison, matched by (lower, upper) bundle pair (one crossing per pair in fibermat)
    key_fm = d["pair_a"].astype(np.int64) * a.n + d["pair_b"].astype(np.int64)
    m = mesh.con_kind == CONTACT
    key_sm = s_fm.pairs[mesh.con_pair[m], 0] * a.n + s_fm.pairs[mesh.con_pair[m], 1]
    per = {}
    if np.unique(key_fm).size == key_fm.size and np.unique(key_sm).size == key_sm.size:
        o_fm, o_sm = np.argsort(key_fm), np.argsort(key_sm)
        if np.array_equal(key_fm[o_fm], key_sm[o_sm]):
            ffm = fc[o_fm]
            for name, r in (("fibermat_rule", r_fr), ("exact", r_ex)):
                fsm = r.final.force[m][o_sm]
                per[name] = dict(max_abs_diff_N=float(np.max(np.abs(fsm - ffm))),
                                 rel_l2_diff=float(np.linalg.norm(fsm - ffm) / np.linalg.norm(ffm)),
                                 same_loaded_set=bool(np.array_equal(fsm > thr, ffm > thr)))
    out["per_contact_vs_fibermat"] = per or "contact sets could not be matched one to one"
    # φ path: platen force vs platen gap. Both paths are piecewise linear between events and the force
    # is continuous, so smcflow's path interpolated at fibermat's event gaps is exact.
    zf_ev = d["Z"] * MM
    keep = zf_ev >= fm["platen_gap_final_m"] * (1 - 1e-12)
    path = dict(fibermat_events_compared=int(keep.sum()))
    for name, r in (("fibermat_rule", r_fr), ("exact", r_ex)):
        gs_ = np.r_[r.mesh.height, r.mesh.height - r.tau]
        fs_ = np.r_[0.0, r.platen_force]
        f_at = np.interp(zf_ev[keep], gs_[::-1], fs_[::-1])
        path[name] = dict(max_abs_diff_N=float(np.max(np.abs(f_at - d["top_force"][keep]))),
                          max_rel_diff_to_final=float(np.max(np.abs(f_at - d["top_force"][keep]))
                                                      / fm["platen_force_N"]))
    out["platen_force_path_vs_fibermat"] = path
    # (3c) smcflow's own crossing detection of the same bundles
    s_re = stack_bundles(s_fm.x, s_fm.y, s_fm.theta, s_fm.length, s_fm.width, s_fm.thickness, SIZE)
    out["smcflow_same_bundles_own_crossings"], _ = median_runs(
        s_re, ell, phi_same_for(s_re, fm), 1)
    out["smcflow_same_bundles_own_crossings"].update(
        crossings=int(s_re.pairs.shape[0]), same_layers=bool(np.array_equal(s_re.layer, s_fm.layer)))
    ratio = lambda k: fm["solve_s"] / out[k]["wall_s"]  # noqa: E731
    cratio = lambda k: fm["solve_cpu_s"] / out[k]["cpu_s"]  # noqa: E731
    out["speedup"] = dict(vs_smcflow_same_exact=ratio("smcflow_same_exact"),
                          vs_smcflow_same_fibermat_rule=ratio("smcflow_same_fibermat_rule"),
                          vs_smcflow_own=ratio("smcflow_own"),
                          cpu_vs_smcflow_same_exact=cratio("smcflow_same_exact"),
                          cpu_vs_smcflow_same_fibermat_rule=cratio("smcflow_same_fibermat_rule"),
                          cpu_vs_smcflow_own=cratio("smcflow_own"))
    out["uptime_after"] = uptime()
    (RESULTS / f"compaction_vs_fibermat{a.tag}.json").write_text(json.dumps(out, indent=1, default=float))
    (RESULTS / f"compaction_vs_fibermat{a.tag}.md").write_text(render(out))
    print(render(out))


def phi_same_for(stack, fm) -> float:
    """φ of fibermat's final platen gap for a stack of the same bundles (its own bulky height)."""
    from smcflow.compaction import build_mesh
    mesh = build_mesh(stack)
    return float(mesh.volume / (mesh.area * fm["platen_gap_final_m"]))


def render(o: dict) -> str:
    fm, ex, fr, own = o["fibermat"], o["smcflow_same_exact"], o["smcflow_same_fibermat_rule"], o["smcflow_own"]
    rc = o["smcflow_same_bundles_own_crossings"]
    sp = o["speedup"]
    rows = [("fibermat 1.0.12 `solve(Shear(mesh))`", fm["solve_s"], fm["steps"], fm["active_contacts"],
             fm["loaded_contacts"], fm["tensile_contacts"], fm["mean_contact_force_N"], fm["platen_force_N"],
             fm["platen_stress_Pa"]),
            ("smcflow, fibermat's rule (bonded, no release)", fr["wall_s"], fr["events"], fr["active_contacts"],
             fr["loaded_contacts"], fr["tensile_contacts"], fr["mean_contact_force_N"], fr["platen_force_N"],
             fr["platen_stress_Pa"]),
            ("smcflow, exact path (release)", ex["wall_s"], ex["events"], ex["active_contacts"],
             ex["loaded_contacts"], ex["tensile_contacts"], ex["mean_contact_force_N"], ex["platen_force_N"],
             ex["platen_stress_Pa"]),
            (f"smcflow exact, own crossings of the same bundles ({rc['crossings']})", rc["wall_s"], rc["events"],
             rc["active_contacts"], rc["loaded_contacts"], rc["tensile_contacts"], rc["mean_contact_force_N"],
             rc["platen_force_N"], rc["platen_stress_Pa"])]
    L = ["# Compaction: smcflow vs fibermat 1.0.12 (generated by benchmarks/compaction_vs_fibermat.py)", "",
         f"{o['n']} bundles 25 × 1 × 0.1 mm, L = 50 mm, G = 1 GPa, shear model, seed {o['seed']}, "
         f"{o['cpus']} cores.", "",
         f"* load before: `{o['uptime_before']}`", f"* load after: `{o['uptime_after']}`", ""]
    if not fm["reached"]:
        L += [f"**fibermat stopped before the target** ({fm['steps']} events): its figures are at its last event.", ""]
    if o.get("fibermat_reused_dump"):
        L += [f"fibermat figures come from an earlier dump (`{o['fibermat_reused_dump']}`), not this run.", ""]
    L += ["## Same problem: fibermat's bundles, crossings and gravity layers", "",
          f"fibermat: {fm['crossings']} crossings, {fm['nodes']} nodes ({fm['dofs']} DoFs), {fm['rows']} rows; "
          f"platen gap {1e3 * fm['platen_gap_initial_m']:.2f} mm → {1e3 * fm['platen_gap_final_m']:.4f} mm "
          f"(φ = {100 * fm['phi_initial']:.2f} % → 30 %, φ = Σ l w e / (L² Z)); setup (Mat/Net/Stack/Mesh/"
          f"model) {fm['setup_s']:.1f} s, solver {fm['solve_s']:.1f} s ({fm['steps']} events; "
          f"{fm.get('linear_solve_s', float('nan')):.1f} s of it in the sparse KKT solves), worker process "
          f"{fm.get('process_wall_s', float('nan')):.1f} s, max RSS {fm['maxrss_mb']:.0f} MB. "
          f"smcflow uses `section=\"ellipse\"` here (fibermat's K_e = (π/4) G b h / l_e).", "",
          "| run | wall s | events | active contacts | loaded (f > 1e-9 max) | tensile | mean force N (loaded) "
          "| platen force N | platen stress Pa |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        L.append(f"| {r[0]} | {r[1]:.2f} | {r[2]} | {r[3]} | {r[4]} | {r[5]} | {r[6]:.5f} | {r[7]:.2f} | {r[8]:.1f} |")
    L += ["", f"Speed-up of smcflow (same problem): **{sp['vs_smcflow_same_exact']:.0f}×** (exact path), "
          f"{sp['vs_smcflow_same_fibermat_rule']:.0f}× (fibermat's rule) in wall time; in CPU time (process_time, "
          f"less sensitive to other jobs on the machine) {sp['cpu_vs_smcflow_same_exact']:.0f}× and "
          f"{sp['cpu_vs_smcflow_same_fibermat_rule']:.0f}× (fibermat {fm['solve_cpu_s']:.1f} s CPU, smcflow exact "
          f"{ex['cpu_s']:.2f} s CPU). smcflow wall times are medians of "
          f"{len(ex['wall_s_runs'])} runs: exact {', '.join(f'{w:.2f}' for w in ex['wall_s_runs'])} s.", ""]
    per = o["per_contact_vs_fibermat"]
    if isinstance(per, dict):
        for k, v in per.items():
            L.append(f"* per-contact forces, smcflow {k} vs fibermat: max |Δf| = {v['max_abs_diff_N']:.3g} N, "
                     f"relative L2 difference {v['rel_l2_diff']:.3g}, same loaded set: {v['same_loaded_set']}")
    else:
        L.append(f"* per-contact forces: {per}")
    p = o["platen_force_path_vs_fibermat"]
    L += [f"* platen force vs platen gap, at fibermat's {p['fibermat_events_compared']} events: smcflow "
          f"fibermat's rule max |ΔF| = {p['fibermat_rule']['max_abs_diff_N']:.3g} N "
          f"({p['fibermat_rule']['max_rel_diff_to_final']:.2g} of the final force); exact path "
          f"{p['exact']['max_abs_diff_N']:.3g} N ({p['exact']['max_rel_diff_to_final']:.2g})",
          f"* fibermat stops at the first event past the target (platen gap "
          f"{1e3 * fm['overshoot_last_step']['platen_gap_m']:.5f} mm, φ = {100 * fm['overshoot_last_step']['phi']:.4f} %); "
          "its figures above are interpolated to the target gap between the two bracketing events.",
          f"* smcflow's own crossing detection of the same bundles: {rc['crossings']} crossings vs fibermat's "
          f"{fm['crossings']}; same gravity layers: {rc['same_layers']}.", "",
          "## What fibermat's solver does differently (from its source, fibermat/solver.py)", "",
          "* It is event-driven too, not incremental with fixed steps: each iteration solves the KKT system "
          "[[K, Cᵀ], [C, 0]] restricted to the active rows for the rates and jumps to the next closing gap. But it "
          "re-extracts that submatrix of the whole system (all DoFs) and factorises it from scratch "
          "(`scipy.sparse.linalg.spsolve`) at every event, and stores the full state vectors at every event.",
          "* Contacts are exact (Lagrange multipliers, no penalty), but bilateral once closed: a row is active "
          "whenever its gap is ≤ `tol` = 1e-6 mm and is never released, so every touching crossing of the bulky "
          "stack is bonded from the start and forces may turn tensile (column 'tensile'). Rows within 1e-6 mm are "
          "snapped shut together, which merges nearly simultaneous events (fewer events than smcflow's rule "
          "and differences of order k·1 nm in the forces).",
          "* Its default `itermax` = 1000 ends the run silently before φ = 30 % here; this script passes "
          "`itermax`=100000. The worker replaces only the post-processing `set` of the model (fibermat "
          "interpolates the stored states, copying them several times), not the solver.", "",
          "## smcflow on its own stack (the issue's call)", "",
          f"`compact(generate_stack({o['n']}, 25e-3, 1e-3, 1e-4, 50e-3, seed={o['seed']}), BeamModel(\"shear\", 1e9), 0.30)` "
          f"(rectangular section): {own['crossings']} crossings, {own['dofs']} DoFs, φ {100 * own['phi_initial']:.2f} % → 30 %, "
          f"median {own['wall_s']:.2f} s (runs {', '.join(f'{w:.2f}' for w in own['wall_s_runs'])}), "
          f"{own['events']} events ({own['releases']} releases), {own['active_contacts']} active contacts, "
          f"mean contact force {own['mean_contact_force_N']:.4f} N, platen force {own['platen_force_N']:.1f} N "
          f"({own['platen_stress_Pa']:.0f} Pa). fibermat's solver time / this: **{sp['vs_smcflow_own']:.0f}×** "
          f"(CPU time {own['cpu_s']:.2f} s, ratio {sp['cpu_vs_smcflow_own']:.0f}×).", ""]
    return "\n".join(L) + "\n"


if __name__ == "__main__":
    main()
