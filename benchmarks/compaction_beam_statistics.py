"""Beam-model contact-force statistics at φ = 30 % against Eq. (3.31) (issue 4), and why they depart.

What it measures (benchmarks/results/compaction_beam_statistics.{json,md}):

1. **series**: realizations of 25 × 1 × 0.1 mm bundles on a 50 mm torus (seeds 1000 + k, like
   tests/test_compaction_statistics.py), compacted with smcflow to φ = 30 %; per realization the
   mean bundle-on-bundle contact force f at 30 % and along the path, divided by f#(λ = φ*/φ; Ψ(l)),
   Eq. (3.31) (φ* = the realization's numerical bulky fraction, l = bundle length, as in the thesis
   §3.4.3); the onset of load (first event with a platen force above 1e-6 of the final one); the
   pooled KS distance of f/⟨f⟩ to the exponential law (3.27).
2. **rigidity**: an independent check of the onset, not using the compaction solver. A state of
   zero elastic energy is a rigid motion of every bundle, V = a + b s (Timoshenko/bending) or V = a
   (shear); the largest platen travel τ_c for which such motions keep every gap ≥ 0 is a linear
   programme (maximise τ, HiGHS). Up to φ_c = φ(τ_c) the exact minimiser carries no force at all.
3. **listing**: the thesis listing (``SMCFLOW_THESIS_LISTING``, ``benchmarks/_listing.py``; its Timoshenko branch
   ``--young``, default reduction) on the same bundles (``--input``), to 30 %, against smcflow.

Per-realization results are cached (``--cache``) so runs can be resumed or extended.

Usage:
  python benchmarks/compaction_beam_statistics.py series --n 600 --young 5.625e12 --seeds 20
  python benchmarks/compaction_beam_statistics.py series --n 600 --shear-only --seeds 20
  python benchmarks/compaction_beam_statistics.py rigidity --n 600 --seeds 5
  python benchmarks/compaction_beam_statistics.py listing --n 100 150
  python benchmarks/compaction_beam_statistics.py report
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
RESULTS = ROOT / "benchmarks" / "results"
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _listing import require_listing  # noqa: E402
CACHE = Path(tempfile.gettempdir()) / "smcflow_beam_statistics"

from smcflow.compaction import CONTACT, BeamModel, build_mesh, compact, rigid_motion_bound  # noqa: E402
from smcflow.mesostructure import generate_stack  # noqa: E402
from smcflow.statmech import fit_forces, mean_contact_force  # noqa: E402

L_B, W_B, E_B, G, SIZE, PHI = 25e-3, 1e-3, 0.1e-3, 1e9, 50e-3, 0.30
#: bulky fraction of Eq. (3.34), φ* = 1/(α r), α = 1 (isotropic), r = l/w = 25: 4 % (thesis §3.4.2.3)
PHI_STAR_334 = W_B / L_B
RECORD = (0.06, 0.07, 0.08, 0.09, 0.10, 0.11, 0.12, 0.15, 0.20, 0.25)


def psi_of(young: float) -> float:
    """Ψ(l) = (e/l)√(E/G) with l the bundle length, Eq. (3.29) (as in the thesis' figures)."""
    return E_B / L_B * np.sqrt(young / G)


def key(n, young, seed):
    return f"n{n}_E{'inf' if not np.isfinite(young) else f'{young:.4g}'}_s{seed}"


def realization(n: int, young: float, seed: int, cache: Path) -> dict:
    """One compaction to 30 % (cached): ratios along the path, onset, final forces."""
    f_json, f_npz = cache / (key(n, young, seed) + ".json"), cache / (key(n, young, seed) + ".npz")
    if f_json.exists() and f_npz.exists():
        d = json.loads(f_json.read_text())
        d["forces"] = np.load(f_npz)["forces"]
        return d
    s = generate_stack(n, L_B, W_B, E_B, SIZE, seed=seed)
    model = BeamModel("shear", G) if not np.isfinite(young) else BeamModel("timoshenko", G, young)
    t = time.perf_counter()
    r = compact(s, model, PHI, record_phi=RECORD)
    wall = time.perf_counter() - t
    phi0 = float(r.mesh.phi(0.0))
    path = []
    for st in r.states:
        f = st.contact_forces
        fmax = st.force.max() if st.force.size else 0.0
        loaded = int(np.sum(st.force > 1e-9 * fmax)) if fmax > 0 else 0
        th = float(mean_contact_force(st.phi, phi0, L_B, W_B, E_B, G, young))
        path.append(dict(phi=st.phi, mean=float(f.mean()) if f.size else 0.0, theory=th,
                         ratio=float(f.mean() / th) if f.size and th > 0 else None,
                         platen=st.platen_force, loaded_rows=loaded))
    fin = r.final
    f = fin.contact_forces
    pf = r.platen_force
    above = np.flatnonzero(pf > 1e-6 * pf[-1])
    onset = float(r.phi[above[0]]) if above.size else None
    d = dict(n=n, young=young, psi=psi_of(young) if np.isfinite(young) else None, seed=seed,
             phi0=phi0, phi_onset=onset, events=r.events, releases=r.releases, seconds=wall,
             mean=float(f.mean()), theory=path[-1]["theory"], ratio=float(f.mean() / path[-1]["theory"]),
             ks=fit_forces(f / f.mean()).ks, n_forces=int(f.size),
             tiny_forces=int(np.sum(f < 1e-9 * f.max())), gap_min_over_e=float(fin.gap.min() / E_B),
             path=path)
    cache.mkdir(parents=True, exist_ok=True)
    f_json.write_text(json.dumps(d, indent=1))
    np.savez(f_npz, forces=f)
    d["forces"] = f
    return d


def summarize(rows: list[dict]) -> dict:
    ratios = np.array([r["ratio"] for r in rows])
    pooled = np.concatenate([r["forces"] / r["forces"].mean() for r in rows])
    fit = fit_forces(pooled)
    onset = np.array([r["phi_onset"] / r["phi0"] for r in rows if r["phi_onset"]])
    young = rows[0]["young"]
    means = np.array([r["mean"] for r in rows])
    th334 = float(mean_contact_force(PHI, PHI_STAR_334, L_B, W_B, E_B, G, young))
    r334 = means / th334
    path_334 = np.array([[p["mean"] / float(mean_contact_force(p["phi"], PHI_STAR_334, L_B, W_B, E_B, G, young))
                          for p in r["path"]] for r in rows])
    # the thesis listing's procedure: its top platen starts c = 2e above the stack and its φ ignores c,
    # so its nominal 30 % is the true φ_L = 1/(cA/V + 1/0.30) (0.273 for 600 bundles, 0.214 for 150);
    # its forces there, against (3.31) at the nominal 30 % with the numerical φ*
    v_over_a = rows[0]["n"] * L_B * W_B * E_B / SIZE ** 2
    phi_l = 1.0 / (2 * E_B / v_over_a + 1.0 / PHI)
    f_l, r_l = [], []
    for r in rows:
        ph = np.array([p["phi"] for p in r["path"]])
        fm = np.array([p["mean"] for p in r["path"]])
        k = int(np.searchsorted(ph, phi_l))
        x = np.log(phi_l / ph[k - 1]) / np.log(ph[k] / ph[k - 1])
        fk = np.exp((1 - x) * np.log(fm[k - 1]) + x * np.log(fm[k]))  # log-log interpolation
        f_l.append(fk)
        r_l.append(fk / r["theory"])
    path_phi = [p["phi"] for p in rows[0]["path"]]
    path_ratio = np.array([[p["ratio"] if p["ratio"] is not None else 0.0 for p in r["path"]] for r in rows])
    return dict(n=rows[0]["n"], young=rows[0]["young"], psi=rows[0]["psi"], realizations=len(rows),
                seeds=[r["seed"] for r in rows],
                ratio_mean=float(ratios.mean()), ratio_std=float(ratios.std(ddof=1)) if len(rows) > 1 else None,
                ratio_sem=float(ratios.std(ddof=1) / np.sqrt(len(rows))) if len(rows) > 1 else None,
                ratio_min=float(ratios.min()), ratio_max=float(ratios.max()),
                mean_force=float(means.mean()), mean_force_cv=float(means.std() / means.mean()),
                theory_phi_star_334=th334, ratio_334_mean=float(r334.mean()),
                ratio_334_std=float(r334.std(ddof=1)) if len(rows) > 1 else None,
                path_ratio_334_mean=path_334.mean(axis=0).tolist(),
                listing_nominal_phi_true=phi_l, listing_nominal_mean_force=float(np.mean(f_l)),
                listing_nominal_ratio_mean=float(np.mean(r_l)),
                listing_nominal_ratio_std=float(np.std(r_l, ddof=1)) if len(rows) > 1 else None,
                ks_pooled=fit.ks, cv_pooled=fit.cv, tail_fraction_pooled=fit.tail_fraction,
                ks_per_realization_mean=float(np.mean([r["ks"] for r in rows])),
                onset_over_phi0_mean=float(onset.mean()) if onset.size else None,
                onset_over_phi0_min=float(onset.min()) if onset.size else None,
                onset_over_phi0_max=float(onset.max()) if onset.size else None,
                phi0_mean=float(np.mean([r["phi0"] for r in rows])),
                seconds_mean=float(np.mean([r["seconds"] for r in rows])),
                path_phi=path_phi, path_ratio_mean=path_ratio.mean(axis=0).tolist(),
                path_mean_force=np.array([[p["mean"] for p in r["path"]] for r in rows]).mean(axis=0).tolist(),
                path_loaded_rows_mean=np.array([[p["loaded_rows"] for p in r["path"]] for r in rows]).mean(axis=0).tolist(),
                per_realization=[{k: v for k, v in r.items() if k not in ("forces", "path")} for r in rows])


def rigid_onset(mesh, rotation: bool = True) -> tuple[float, float]:
    """Largest platen travel τ_c reachable by rigid bundle motions only (LP), and φ(τ_c)."""
    tau = rigid_motion_bound(mesh, rotation)
    return tau, float(mesh.phi(tau))


def cmd_series(a) -> None:
    youngs = [np.inf] if a.shear_only else [a.young]
    for young in youngs:
        for k in range(a.seeds):
            d = realization(a.n, young, 1000 + k, Path(a.cache))
            print(json.dumps({x: d[x] for x in ("n", "psi", "seed", "phi0", "phi_onset", "ratio", "ks", "seconds")}),
                  flush=True)


def cmd_rigidity(a) -> None:
    out = []
    for k in range(a.seeds):
        s = generate_stack(a.n, L_B, W_B, E_B, SIZE, seed=1000 + k)
        mesh = build_mesh(s)
        t = time.perf_counter()
        tau_r, phi_r = rigid_onset(mesh, True)
        tau_t, phi_t = rigid_onset(mesh, False)
        d = dict(n=a.n, seed=1000 + k, phi0=float(mesh.phi(0.0)), phi_c_rotation=phi_r, phi_c_translation=phi_t,
                 ratio_rotation=phi_r / float(mesh.phi(0.0)), seconds=time.perf_counter() - t)
        print(json.dumps(d), flush=True)
        out.append(d)
    p = Path(a.cache) / f"rigidity_n{a.n}.json"
    p.parent.mkdir(parents=True, exist_ok=True)
    old = json.loads(p.read_text()) if p.exists() else []
    seen = {d["seed"] for d in out}
    p.write_text(json.dumps([d for d in old if d["seed"] not in seen] + out, indent=1))


def cmd_listing(a) -> None:
    """The listing's Timoshenko branch and smcflow on the same bundles, at several platen travels.

    The listing's top platen starts c = 2e above the stack and its φ ignores c: φ_L = V/(A(H − τ))
    while the platens are H + c − τ apart. To stop it at a true φ_t it is given
    --phimax = 1/(1/φ_t − cA/V); smcflow is then run on the mesh with the same clearance to the
    listing's final travel (the listing stops at its first event beyond phimax).
    """
    out = []
    c = 2 * E_B
    for n in a.n:
        seed = 1000
        s = generate_stack(n, L_B, W_B, E_B, SIZE, seed=seed)
        tmp = Path(tempfile.mkdtemp())
        npz = tmp / "b.npz"
        np.savez(npz, x=s.x, y=s.y, theta=s.theta, length=s.length)
        mesh = build_mesh(s, c)
        v_over_a = mesh.volume / mesh.area
        for phi_t in a.phi:
            dump = tmp / "f.npz"
            pm = 1.0 / (1.0 / phi_t - c / v_over_a)
            cmd = [sys.executable, str(require_listing()), "--json", "--input", str(npz), "--young", str(a.young),
                   "--phimax", repr(pm), "--dump", str(dump)]
            if a.reduction is not None:
                cmd += ["--reduction", str(a.reduction)]
            t = time.perf_counter()
            p = subprocess.run(cmd, capture_output=True, text=True, check=True)
            lst = json.loads(p.stdout.strip().splitlines()[-1])
            lst["wall_s"] = time.perf_counter() - t
            fb = np.load(dump)["contact_forces"]  # every compressive row (bundle and platen rows), N
            h_l = v_over_a / lst["phi0"]  # the listing's H
            tau = h_l * (1 - lst["phi0"] / lst["phi_final"])
            phit = float(mesh.phi(tau))
            r = compact(s, BeamModel("timoshenko", G, a.young), phit, mesh=mesh)
            fo = r.final.force
            rl = compact(s, BeamModel("timoshenko", G, a.young), phit, mesh=mesh, rule="listing")
            fl = rl.final.force
            con = rl.mesh.con_kind == CONTACT
            def mean_pos(x):
                x = x[x > 1e-9 * max(np.abs(x).max(), 1e-300)]
                return float(x.mean()) if x.size else 0.0
            d = dict(n=n, seed=seed, young=a.young, psi=psi_of(a.young), phi_true=phit, listing=lst,
                     listing_mean_compressive_rows=mean_pos(fb), listing_sum_compressive_rows=float(fb.sum()),
                     smcflow_exact=dict(mean_compressive_rows=mean_pos(fo), sum_rows=float(fo.sum()),
                                        mean_contacts=mean_pos(r.final.contact_forces),
                                        platen=r.final.platen_force, events=r.events, releases=r.releases),
                     smcflow_listing_rule=dict(mean_compressive_rows=mean_pos(fl),
                                               sum_compressive_rows=float(fl[fl > 0].sum()),
                                               platen=rl.final.platen_force,
                                               rows_tensile=int(np.sum(fl < -1e-9 * np.abs(fl).max())),
                                               contacts_tensile=int(np.sum(con & (fl < -1e-9 * np.abs(fl).max()))),
                                               events=rl.events))
            print(json.dumps(d, default=float), flush=True)
            out.append(d)
    p = Path(a.cache) / "listing.json"
    p.parent.mkdir(parents=True, exist_ok=True)
    old = json.loads(p.read_text()) if p.exists() else []
    new = {(d["n"], round(d["phi_true"], 3)) for d in out}
    keep = [d for d in old if (d["n"], round(d["phi_true"], 3)) not in new]
    p.write_text(json.dumps(sorted(keep + out, key=lambda d: (d["n"], d["phi_true"])), indent=1, default=float))


def cmd_check_interp(a) -> None:
    """Direct runs to the listing's true φ_L, against the log-log interpolation used in ``report``."""
    v_over_a = a.n * L_B * W_B * E_B / SIZE ** 2
    phi_l = 1.0 / (2 * E_B / v_over_a + 1.0 / PHI)
    out = []
    for k in range(a.seeds):
        seed = 1000 + k
        cached = realization(a.n, a.young, seed, Path(a.cache))
        ph = np.array([p["phi"] for p in cached["path"]])
        fm = np.array([p["mean"] for p in cached["path"]])
        i = int(np.searchsorted(ph, phi_l))
        x = np.log(phi_l / ph[i - 1]) / np.log(ph[i] / ph[i - 1])
        fi = float(np.exp((1 - x) * np.log(fm[i - 1]) + x * np.log(fm[i])))
        s = generate_stack(a.n, L_B, W_B, E_B, SIZE, seed=seed)
        r = compact(s, BeamModel("timoshenko", G, a.young), phi_l)
        fd = float(r.final.contact_forces.mean())
        out.append(dict(n=a.n, young=a.young, seed=seed, phi_l=phi_l, direct=fd, interpolated=fi, rel=fi / fd - 1))
        print(json.dumps(out[-1]), flush=True)
    p = Path(a.cache) / f"interp_n{a.n}.json"
    p.write_text(json.dumps(out, indent=1))


def cmd_report(a) -> None:
    cache = Path(a.cache)
    series = {}
    for f in sorted(cache.glob("n*_E*_s*.json")):
        d = json.loads(f.read_text())
        d["forces"] = np.load(f.with_suffix(".npz"))["forces"]
        series.setdefault((d["n"], d["young"]), []).append(d)
    out = dict(series=[summarize(sorted(v, key=lambda r: r["seed"])) for _, v in sorted(series.items(),
                                                                                     key=lambda kv: (kv[0][0], -kv[0][1]))])
    rig = {}
    for f in sorted(cache.glob("rigidity_n*.json")):
        rows = json.loads(f.read_text())
        x = np.array([r["ratio_rotation"] for r in rows])
        rig[rows[0]["n"]] = dict(rows=rows, phi_c_over_phi0_mean=float(x.mean()), min=float(x.min()), max=float(x.max()))
    out["rigidity"] = rig
    lf = cache / "listing.json"
    out["listing"] = json.loads(lf.read_text()) if lf.exists() else []
    out["interpolation_check"] = {f.stem: json.loads(f.read_text()) for f in sorted(cache.glob("interp_n*.json"))}
    for sm in out["series"]:
        # scatter of the ratio: explained by the realization's φ* (the tallest column sets H)?
        pr = sm["per_realization"]
        if len(pr) > 2:
            x = np.array([r["phi0"] for r in pr])
            y = np.array([r["ratio"] for r in pr])
            sm["corr_ratio_phi0"] = float(np.corrcoef(x, y)[0, 1])
            on = np.array([r["phi_onset"] or np.nan for r in pr])
            sm["phi_onset_mean"] = float(np.nanmean(on))
            sm["phi_onset_cv"] = float(np.nanstd(on) / np.nanmean(on))
            sm["phi0_cv"] = float(x.std() / x.mean())
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "compaction_beam_statistics.json").write_text(json.dumps(out, indent=1, default=float))
    (RESULTS / "compaction_beam_statistics.md").write_text(render_md(out))
    print(json.dumps({"series": [{k: s[k] for k in ("n", "psi", "realizations", "ratio_mean", "ratio_std", "ks_pooled",
                                                     "cv_pooled", "onset_over_phi0_mean")} for s in out["series"]],
                      "rigidity": {n: {k: v for k, v in r.items() if k != "rows"} for n, r in rig.items()}}, indent=1))


def _f(x, fmt="{:.3f}"):
    return "—" if x is None else fmt.format(x)


def render_md(out: dict) -> str:
    """Tables of the measured figures (the interpretation is in the lead's notes / the docstring)."""
    L = ["# Beam-model contact-force statistics at φ = 30 % vs Eq. (3.31) (issue 4)", "",
         "Generated by `benchmarks/compaction_beam_statistics.py report` from the cached runs "
         "(`series`, `rigidity`, `listing` sub-commands). Bundles 25 × 1 × 0.1 mm on a 50 mm torus, "
         "G = 1 GPa, seeds 1000 + k; ratio = mean bundle-on-bundle contact force at 30 % / f#(λ = φ*/φ; Ψ(l)), "
         "Eq. (3.31), φ* = the realization's numerical bulky fraction, Ψ(l) = (e/l)√(E/G) with l = 25 mm "
         "(Eq. (3.29); E = 5.625 TPa → Ψ = 0.3, E = 1 TPa → Ψ = 0.126). Onset = first event whose platen "
         "force exceeds 1e-6 of the final one.", "",
         "## Series at φ = 30 %", "",
         "| model | Ψ | N | realizations | mean ratio | sd | sem | min–max | corr(ratio, φ*) | pooled KS | cv | "
         "P(f > 3⟨f⟩) | ⟨φ*⟩ | onset φ | onset/φ* | s/run |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in out["series"]:
        name = "shear" if s["psi"] is None else "Timoshenko"
        L.append(f"| {name} | {_f(s['psi'])} | {s['n']} | {s['realizations']} | **{s['ratio_mean']:.3f}** | "
                 f"{_f(s['ratio_std'])} | {_f(s['ratio_sem'])} | {s['ratio_min']:.3f}–{s['ratio_max']:.3f} | "
                 f"{_f(s.get('corr_ratio_phi0'), '{:.2f}')} | {s['ks_pooled']:.3f} | {s['cv_pooled']:.3f} | "
                 f"{s['tail_fraction_pooled']:.3f} | {s['phi0_mean']:.4f} | {_f(s.get('phi_onset_mean'), '{:.4f}')} | "
                 f"{_f(s['onset_over_phi0_mean'], '{:.2f}')} | {s['seconds_mean']:.1f} |")
    L += ["", "## Same, with the bulky fraction of Eq. (3.34), φ* = 1/(α r) = 4 % (isotropic, r = 25)", "",
          "| model | Ψ | N | mean force at 30 %, N | cv of the mean force | (3.31) with φ* = 4 %, N | ratio | sd |",
          "|---|---|---|---|---|---|---|---|"]
    for s in out["series"]:
        name = "shear" if s["psi"] is None else "Timoshenko"
        L.append(f"| {name} | {_f(s['psi'])} | {s['n']} | {s['mean_force']:.4g} | {s['mean_force_cv']:.3f} | "
                 f"{s['theory_phi_star_334']:.4g} | **{s['ratio_334_mean']:.3f}** | {_f(s['ratio_334_std'])} |")
    L += ["", "## The thesis listing's procedure: nominal φ = 30 % with a 2e top clearance", "",
          "The listing (and the thesis' Appendix I, I.6–I.8) starts the top platen 2e above the stack and computes "
          "φ = V/(A(H − τ)) without that clearance: its nominal 30 % is a true φ_L = 1/(2eA/V + 1/0.30). The mean "
          "force there (log-log interpolated between the two recorded φ around it) against (3.31) at the nominal "
          "30 % with the numerical φ*:", "",
          "| model | Ψ | N | true φ at nominal 30 % | mean force, N | ratio to (3.31) | sd |", "|---|---|---|---|---|---|---|"]
    for s in out["series"]:
        name = "shear" if s["psi"] is None else "Timoshenko"
        L.append(f"| {name} | {_f(s['psi'])} | {s['n']} | {s['listing_nominal_phi_true']:.4f} | "
                 f"{s['listing_nominal_mean_force']:.4g} | **{s['listing_nominal_ratio_mean']:.3f}** | "
                 f"{_f(s['listing_nominal_ratio_std'])} |")
    L += ["", "## Mean ratio to (3.31) along the path (mean over the realizations)", ""]
    phis = out["series"][0]["path_phi"] if out["series"] else []
    L.append("| model | Ψ | N | " + " | ".join(f"φ = {p:.2f}" for p in phis) + " |")
    L.append("|---|---|---|" + "---|" * len(phis))
    for s in out["series"]:
        name = "shear" if s["psi"] is None else "Timoshenko"
        L.append(f"| {name} | {_f(s['psi'])} | {s['n']} | " + " | ".join(f"{x:.3f}" for x in s["path_ratio_mean"]) + " |")
        L.append(f"| (φ* = 4 %) | {_f(s['psi'])} | {s['n']} | " + " | ".join(f"{x:.3f}" for x in s["path_ratio_334_mean"])
                 + " |")
    if out["rigidity"]:
        L += ["", "## Rigid-motion bound (linear programme, independent of the compaction solver)", "",
              "Largest φ reachable with every bundle moving rigidly (V = a + b s) and every gap ≥ 0: the "
              "exact minimiser stores no energy and carries no force below it. With translations only "
              "(the shear model's null space) it is φ* itself.", "",
              "| N | realizations | φ_c/φ* mean | min–max | translation only: φ_c/φ* |", "|---|---|---|---|---|"]
        for n, r in sorted(out["rigidity"].items(), key=lambda kv: int(kv[0])):
            tr = max(x["phi_c_translation"] / x["phi0"] for x in r["rows"])
            L.append(f"| {n} | {len(r['rows'])} | {r['phi_c_over_phi0_mean']:.3f} | {r['min']:.3f}–{r['max']:.3f} | "
                     f"{tr:.6f} (max) |")
        L += ["", "Per realization (φ_c from the LP vs the solver's onset, when both were run):", "",
              "| N | seed | φ* | φ_c (LP) | solver onset φ |", "|---|---|---|---|---|"]
        onsets = {(r["n"], r["seed"]): r["phi_onset"] for s in out["series"] if s["psi"] is not None
                  and abs(s["psi"] - 0.3) < 1e-9 for r in s["per_realization"]}
        for n, r in sorted(out["rigidity"].items(), key=lambda kv: int(kv[0])):
            for x in r["rows"]:
                L.append(f"| {n} | {x['seed']} | {x['phi0']:.4f} | {x['phi_c_rotation']:.4f} | "
                         f"{_f(onsets.get((int(n), x['seed'])), '{:.4f}')} |")
    if out["listing"]:
        L += ["", "## Thesis listing (its Timoshenko branch: contacts never released) on the same bundles", "",
              "Seed 1000, Ψ = 0.3, the listing's default reduction. Compared at the same platen travel (φ is the "
              "true volume fraction between the platens; the listing's top platen starts 2e above the stack, so "
              "smcflow runs with that clearance here and the force starts later than in the series above). "
              "Means over rows with a compressive force > 1e-9 of the largest (bundle and platen rows).", "",
              "| N | φ | listing: mean row force, N | listing: Σ rows, N | listing s | smcflow exact: mean row / platen, N | "
              "smcflow with the listing's rule: mean row / platen, N, tensile rows |",
              "|---|---|---|---|---|---|---|"]
        for d in out["listing"]:
            x, lr = d["smcflow_exact"], d["smcflow_listing_rule"]
            L.append(f"| {d['n']} | {d['phi_true']:.4f} | {d['listing_mean_compressive_rows']:.4g} | "
                     f"{d['listing_sum_compressive_rows']:.4g} | {d['listing']['wall_s']:.0f} | "
                     f"{x['mean_compressive_rows']:.4g} / {x['platen']:.4g} | "
                     f"{lr['mean_compressive_rows']:.4g} / {lr['platen']:.4g}, {lr['rows_tensile']} |")
    L += findings(out)
    return "\n".join(L) + "\n"


def findings(out: dict) -> list[str]:
    """The interpretation, with the numbers looked up in ``out`` (a missing series prints —)."""
    ser = {(x["n"], None if x["psi"] is None else round(x["psi"], 3)): x for x in out["series"]}

    def g(n, psi, k, fmt="{:.2f}"):
        x = ser.get((n, psi))
        return "—" if x is None or x.get(k) is None else fmt.format(x[k])

    rig = out["rigidity"].get("600") or out["rigidity"].get(600) or {}
    onsets = {(r["n"], r["seed"]): r["phi_onset"] for x in out["series"] if x["psi"] is not None
              for r in x["per_realization"]}
    dev = [onsets[(int(n), q["seed"])] / q["phi_c_rotation"] - 1 for n, rr in out["rigidity"].items()
           for q in rr["rows"] if (int(n), q["seed"]) in onsets]
    t3 = ser.get((600, 0.3))
    t1 = ser.get((600, 0.126))

    def expo(x, young):
        """d ln f/d ln φ between the last two recorded φ: measured and (3.31)."""
        if x is None:
            return "—", "—"
        ph, fm = x["path_phi"], x["path_mean_force"]
        th = [float(mean_contact_force(q, PHI_STAR_334, L_B, W_B, E_B, G, young)) for q in ph[-2:]]
        lg = np.log(ph[-1] / ph[-2])
        return f"{np.log(fm[-1] / fm[-2]) / lg:.2f}", f"{np.log(th[1] / th[0]) / lg:.2f}"

    ic = out.get("interpolation_check", {})
    interp = "; ".join(f"N = {v[0]['n']}: max |interpolated/direct − 1| = {max(abs(q['rel']) for q in v):.3f} "
                       f"over {len(v)} seeds" for v in ic.values() if v) or "not run"
    last = {}
    for d in out["listing"]:
        if d["n"] not in last or d["phi_true"] > last[d["n"]]["phi_true"]:
            last[d["n"]] = d
    lst = "; ".join(f"N = {n}, φ = {d['phi_true']:.3f}: listing/smcflow = "
                    f"{d['listing_mean_compressive_rows'] / d['smcflow_exact']['mean_compressive_rows']:.3f}"
                    for n, d in sorted(last.items())) or "not run"
    e3, e3t = expo(t3, 5.625e12)
    e1, e1t = expo(t1, 1e12)
    along = ", ".join(f"{r:.2f} at {q:.2f}" for q, r in zip(t3["path_phi"], t3["path_ratio_mean"])) if t3 else "—"
    rows_on = ", ".join(f"{r:.0f} at {q:.2f}" for q, r in zip(t3["path_phi"], t3["path_loaded_rows_mean"])
                        if 0.085 < q < 0.125) if t3 else "—"
    L = ["", "## Findings", "",
         f"1. **Beams carry no load until φ_c ≈ {rig.get('phi_c_over_phi0_mean', float('nan')):.2f} φ\* "
         f"(N = 600).** A bundle of the bending/Timoshenko models has two rigid modes (translation, rotation); in "
         "the bulky stack each bundle rests on about one crossing, so the network is a mechanism: the platen "
         "travel is absorbed by rigid tilts (linearised kinematics, V = a + b s) at zero energy until the "
         f"loaded rows reach the Maxwell count ≈ 2N (N = 600, Ψ = 0.3, mean loaded rows: {rows_on}), against ≈ N "
         "for the shear model, whose only rigid mode, the translation, is blocked from the start. The linear "
         "programme on rigid motions, which does not use the compaction solver, gives the same onset as the "
         f"solver on every realization where both were run ({len(dev)} realizations, solver onset / φ_c − 1 in "
         f"[{min(dev) if dev else float('nan'):.1e}, {max(dev) if dev else float('nan'):.1e}], the solver's onset "
         "being the first event above 1e-6 of the final platen force), for both Ψ: the onset is a property of "
         "the stack. (3.31) assumes a stiffness from λ = 1 (φ = φ\*): for beams that reference state does not exist.",
         f"2. **Then the force rises faster than (3.31) and crosses it.** Mean ratio along the path (N = 600, "
         f"Ψ = 0.3, numerical φ\*): {along}. The local exponent d ln f/d ln φ between the last two recorded φ is "
         f"{e3} against {e3t} for (3.31) (Ψ = 0.126: {e1} against {e1t}). The agreement near 25–30 % is a "
         "crossing, not the law: the shape of f#(φ) (Figs 3.18–3.19, right) is not that of (3.31) for beams.",
         f"3. **The numerical φ\* is the wrong normalisation for beams.** φ\* = V/(A H) is set by the tallest "
         f"column (an extreme value; cv {g(600, 0.3, 'phi0_cv', '{:.3f}')} over the seeds), which beams tilt away: "
         f"their force at 30 % does not follow it (cv of the mean force {g(600, 0.3, 'mean_force_cv', '{:.3f}')}, "
         f"corr(ratio, φ\*) = {g(600, 0.3, 'corr_ratio_phi0')}). With φ\* of Eq. (3.34), 1/(α r) = 4 %, the "
         f"ratio is {g(600, 0.3, 'ratio_334_mean', '{:.3f}')} ± {g(600, 0.3, 'ratio_334_std', '{:.3f}')} "
         f"(Ψ = 0.3) and {g(600, 0.126, 'ratio_334_mean', '{:.3f}')} ± {g(600, 0.126, 'ratio_334_std', '{:.3f}')} "
         f"(Ψ = 0.126), against {g(600, 0.3, 'ratio_mean', '{:.3f}')} and {g(600, 0.126, 'ratio_mean', '{:.3f}')} "
         f"with the numerical φ\* (shear: {g(600, None, 'ratio_334_mean', '{:.3f}')} and "
         f"{g(600, None, 'ratio_mean', '{:.3f}')}).",
         f"4. **Finite N (stack thickness).** At fixed L = 50 mm, N = 150 is only ≈ 5 bundle thicknesses at "
         f"30 %: the shear model is {g(150, None, 'ratio_mean')}× (3.31) there too, Ψ = 0.3 "
         f"{g(150, 0.3, 'ratio_mean')}×, Ψ = 0.126 {g(150, 0.126, 'ratio_mean')}×; N = 300: shear "
         f"{g(300, None, 'ratio_mean')}×, Ψ = 0.3 {g(300, 0.3, 'ratio_mean')}×; N = 600: "
         f"{g(600, None, 'ratio_mean')}×, {g(600, 0.3, 'ratio_mean')}×, {g(600, 0.126, 'ratio_mean')}×; N = 1200 "
         f"({g(1200, 0.3, 'realizations', '{}')} realizations): shear {g(1200, None, 'ratio_mean')}×, Ψ = 0.3 "
         f"{g(1200, 0.3, 'ratio_mean')}× (with φ\* = 4 %: {g(1200, None, 'ratio_334_mean')}× and "
         f"{g(1200, 0.3, 'ratio_334_mean')}×). The beam excess over the shear model shrinks with N as well. "
         "The 150-bundle xfail measures mostly this thickness effect, not a beam-specific failure.",
         "5. **The thesis' own procedure reproduces its claim.** Its listing (Appendix I, I.6–I.7: top rows "
         "h0 = e(H + 1 − layer), φ = V/(A·H e)) starts the top platen 2e above the stack and computes φ without "
         "that clearance, so its \"30 %\" is a true φ_L = 1/(2eA/V + 1/0.3): 27.3 % for 600 bundles, 21.4 % for "
         f"150. There, against (3.31) at the nominal 30 % with the numerical φ\*: shear "
         f"{g(600, None, 'listing_nominal_ratio_mean', '{:.3f}')}, Ψ = 0.3 "
         f"{g(600, 0.3, 'listing_nominal_ratio_mean', '{:.3f}')}, Ψ = 0.126 "
         f"{g(600, 0.126, 'listing_nominal_ratio_mean', '{:.3f}')} (N = 600), and even "
         f"{g(150, 0.3, 'listing_nominal_ratio_mean', '{:.3f}')} for Ψ = 0.3 at N = 150: all within 15 %. "
         f"(Forces interpolated log-log between the recorded φ; direct runs to φ_L: {interp}.) The listing's "
         f"Timoshenko branch itself, on the same bundles and at the same travel, gives the same mean row force as "
         f"smcflow at the largest φ compared ({lst}; its bonded contacts carry small forces before the onset): "
         "the solver is not the cause.",
         f"6. **Force distribution.** Pooled KS to the exponential (3.27): Ψ = 0.3 "
         f"{g(600, 0.3, 'ks_pooled', '{:.3f}')} (cv {g(600, 0.3, 'cv_pooled', '{:.3f}')}), Ψ = 0.126 "
         f"{g(600, 0.126, 'ks_pooled', '{:.3f}')} (cv {g(600, 0.126, 'cv_pooled', '{:.3f}')}): the exponential "
         f"law holds for the beam models (< 0.05); the shear model is narrower, KS "
         f"{g(600, None, 'ks_pooled', '{:.3f}')}, cv {g(600, None, 'cv_pooled', '{:.3f}')}.",
         "7. **Formula checks.** mean_contact_force uses Ψ(l) with l the bundle length, as it must: (3.31) is "
         "the integral of (3.30), whose element length is lλ (the λ, λ³ factors), so Ψ in (3.31) is Ψ(l) of the "
         "bundle, λ carrying the element length; arctan(λ/Ψ) requires a bending compliance (lλ)³/(12EI), i.e. "
         "(3.30) as printed lacks the 12 (the same 12EI as in (3.33) and (3.42)). The thesis' E = 6000 GPa "
         "(Fig. 3.18) is Ψ = 0.310, the tests' 5.625 TPa Ψ = 0.300."]
    return L


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cache", default=str(CACHE))
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("series")
    p.add_argument("--n", type=int, default=600)
    p.add_argument("--young", type=float, default=5.625e12)
    p.add_argument("--shear-only", action="store_true")
    p.add_argument("--seeds", type=int, default=20)
    p = sub.add_parser("rigidity")
    p.add_argument("--n", type=int, default=600)
    p.add_argument("--seeds", type=int, default=5)
    p = sub.add_parser("listing")
    p.add_argument("--n", type=int, nargs="+", default=[100])
    p.add_argument("--phi", type=float, nargs="+", default=[0.06, 0.08, 0.10, 0.12, 0.15, 0.20, 0.30])
    p.add_argument("--young", type=float, default=5.625e12)
    p.add_argument("--reduction", type=int, default=None)
    p = sub.add_parser("check-interp")
    p.add_argument("--n", type=int, default=600)
    p.add_argument("--young", type=float, default=5.625e12)
    p.add_argument("--seeds", type=int, default=3)
    sub.add_parser("report")
    a = ap.parse_args()
    dict(series=cmd_series, rigidity=cmd_rigidity, listing=cmd_listing, report=cmd_report,
         **{"check-interp": cmd_check_interp})[a.cmd](a)


if __name__ == "__main__":
    main()
