"""Ensembles and sweeps of a scene, run through one executor interface.

An ensemble is a scene run many times with something varied (the scene's ``[ensemble]`` table):

``mesostructure``
    each member generates its own random stack (seed = ensemble seed + member) and uses the
    angular factor α it measures, so ε# = (φ α r − 1)⁺ (4.1) and μ# = H K ε# (4.11) scatter
    as the mesostructure does;
``material``
    each member draws μ, H·K, C from the calibration's standard errors
    (:func:`smcflow.scenes.perturbed_card`);
``speed``
    the members sweep the press ``speeds``.

Members run through an :class:`Executor`: :class:`LocalExecutor` (local processes,
``concurrent.futures``) by default, :class:`DaskExecutor` when a Dask scheduler address is
given. Large single cases scale out through OpenFOAM's own MPI decomposition instead
(``[numerics] parallel``). The force-vs-gap curves are aggregated into mean ± standard
deviation bands (and min/max) per press speed.
"""
from __future__ import annotations

import concurrent.futures as cf
import csv
import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Protocol, Sequence

import numpy as np

from smcflow.errors import InputError
from smcflow.ownership import save_figure
from smcflow.scenes.fidelity import choose_fidelity
from smcflow.scenes.scene import Ensemble, Scene, load_scene
from smcflow.scenes.scene_size import check_scene_size

__all__ = ["Executor", "LocalExecutor", "DaskExecutor", "make_executor", "Member", "ensemble_members",
           "run_member", "run_ensemble", "force_bands", "Bands"]


class Executor(Protocol):
    """Maps a picklable function over items, returning results in item order."""

    name: str

    def map(self, fn: Callable[[Any], Any], items: Sequence[Any], progress: bool = False) -> list: ...

    def close(self) -> None: ...


class LocalExecutor:
    """Local worker processes (``concurrent.futures.ProcessPoolExecutor``); ``workers=1`` runs
    in this process (no pool)."""

    def __init__(self, workers: int | None = None):
        import os

        self.workers = int(workers or max(1, (os.cpu_count() or 1)))
        if self.workers < 1:
            raise InputError(f"workers: expected at least 1, got {workers}")
        self.name = f"local processes ({self.workers})"

    def map(self, fn, items, progress: bool = False) -> list:
        from tqdm.auto import tqdm

        items = list(items)
        if self.workers == 1 or len(items) <= 1:
            return [fn(x) for x in tqdm(items, disable=not progress, desc="ensemble", unit="run")]
        import multiprocessing as mp

        out: list = [None] * len(items)
        # spawn: workers must not inherit numba/OpenMP state or open OpenFOAM pipes from the parent
        with cf.ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn")) as pool:
            futs = {pool.submit(fn, x): i for i, x in enumerate(items)}
            for f in tqdm(cf.as_completed(futs), total=len(futs), disable=not progress, desc="ensemble", unit="run"):
                out[futs[f]] = f.result()
        return out

    def close(self) -> None:
        pass


class DaskExecutor:
    """A Dask distributed cluster at ``address`` (e.g. ``tcp://host:8786``), or a
    ``distributed.Client`` given directly."""

    def __init__(self, address: str | Any, timeout: float = 10.0):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - dask is a declared dependency
            raise InputError("scheduler: running on a Dask cluster needs the 'distributed' package "
                             "(pip install dask distributed)") from None
        if isinstance(address, str):
            try:
                self.client = Client(address, timeout=f"{timeout}s")
            except OSError as e:
                raise InputError(f"scheduler: cannot reach the Dask scheduler at {address!r} ({e}); "
                                 "start one with `dask scheduler` or leave scheduler unset for local processes") from None
            self._own = True
        else:
            self.client, self._own = address, False
        self.name = f"dask {self.client.scheduler.address}"

    def map(self, fn, items, progress: bool = False) -> list:
        from distributed import as_completed
        from tqdm.auto import tqdm

        items = list(items)
        futs = self.client.map(fn, items, pure=False)
        for _ in tqdm(as_completed(futs), total=len(futs), disable=not progress, desc="ensemble", unit="run"):
            pass
        return self.client.gather(futs)

    def close(self) -> None:
        if self._own:
            self.client.close()


def make_executor(scheduler: str | None = None, workers: int | None = None, timeout: float = 10.0) -> Executor:
    """The executor for an address: Dask when ``scheduler`` is given (connection ``timeout`` s),
    else local processes (``workers``, default all cores)."""
    return DaskExecutor(scheduler, timeout) if scheduler else LocalExecutor(workers)


@dataclass(frozen=True)
class Member:
    """One ensemble member: the scene to run (already varied), its folder, what was varied."""

    index: int
    scene: Scene
    out_dir: Path
    seed: int
    speed: float
    varied: dict
    measured_alpha: bool = False


def ensemble_members(scene: Scene, out_dir: str | Path, ensemble: Ensemble | None = None,
                     standard_errors: dict | None = None) -> list[Member]:
    """Expand a scene's ensemble into members (deterministic in the ensemble seed).

    Parameters
    ----------
    scene : Scene
        The base scene.
    out_dir : path
        Ensemble folder; member ``k`` runs in ``out_dir/member_k``.
    ensemble : Ensemble, optional
        Default: ``scene.ensemble``.
    standard_errors : dict, optional
        Standard errors of μ, H·K, C for ``material`` variation (from the calibration).

    Returns
    -------
    list of Member
    """
    from smcflow.rheology import MaterialCard
    from smcflow.scenes.material import perturbed_card, resolve_material

    ens = ensemble or scene.ensemble
    if ens is None:
        raise InputError("ensemble: the scene has no [ensemble] table")
    out = Path(out_dir)
    speeds = ens.speeds or (scene.press.speed,)
    if speeds[0] is None:
        raise InputError("ensemble: a speed-profile press cannot be swept over speeds; give [press] speed")
    per_speed = max(1, ens.realizations // len(speeds)) if "speed" in ens.vary else ens.realizations
    rng = np.random.default_rng(ens.seed)
    base_card: MaterialCard | None = None
    if "material" in ens.vary or scene.material.records:
        # calibrate once for the whole ensemble: members start from the batch's card
        rm = resolve_material(dataclasses.replace(scene.material, friction=True, evolution=True),
                              log=lambda m: None)
        out.mkdir(parents=True, exist_ok=True)
        card_path = rm.card.write(out / "material.toml")
        scene = dataclasses.replace(scene, material=dataclasses.replace(
            scene.material, card=card_path, records=(), options={}))
        if "material" in ens.vary:
            base_card = rm.card
            se = dict(standard_errors if standard_errors is not None else rm.standard_errors)
            if not se:
                raise InputError("ensemble: vary = ['material'] needs standard errors: calibrate from records, "
                                 "or pass standard_errors = {'mu': ..., 'HK': ..., 'C': ...}")
    members = []
    k = 0
    for v in (speeds if "speed" in ens.vary else speeds[:1]):
        for _ in range(per_speed):
            s = scene
            varied: dict = {}
            if "speed" in ens.vary:
                s = dataclasses.replace(s, press=dataclasses.replace(s.press, speed=float(v), speed_profile=()))
                varied["speed"] = float(v)
            if base_card is not None:
                c = perturbed_card(base_card, se, rng)
                over = dict(s.material.overrides)
                over.update(mu=c.mu, HK=c.HK, C=c.C)
                s = dataclasses.replace(s, material=dataclasses.replace(s.material, overrides=over))
                varied.update(mu=c.mu, HK=c.HK, C=c.C)
            seed = ens.seed + k
            if "mesostructure" in ens.vary:
                s = dataclasses.replace(s, mesostructure=dataclasses.replace(s.mesostructure, seed=seed))
                varied["mesostructure_seed"] = seed
            s = dataclasses.replace(s, ensemble=None, outputs=dataclasses.replace(s.outputs, plots=False))
            members.append(Member(k, s, out / f"member_{k:03d}", seed, float(s.press.speed), varied,
                                  "mesostructure" in ens.vary))
            k += 1
    return members


def run_member(member: Member) -> dict:
    """Run one member (in a worker); returns its gap/force curve and summary."""
    from smcflow.scenes.descriptors import scene_descriptors
    from smcflow.scenes.material import resolve_material
    from smcflow.scenes.pipeline import run_scene

    scene = member.scene
    varied = dict(member.varied)
    if member.measured_alpha:
        # this member's own stack sets its α; the run then uses that α (and needs no second stack)
        card = resolve_material(scene.material, log=lambda m: None).card
        d = scene_descriptors(card, scene.mesostructure, log=lambda m: None)
        over = dict(scene.material.overrides)
        over["alpha"] = min(1.0, float(d.alpha_measured))
        scene = dataclasses.replace(scene, mesostructure=None,
                                    material=dataclasses.replace(scene.material, overrides=over))
        varied.update(alpha=over["alpha"], phi_star_measured=d.phi_star_measured)
    t0 = time.perf_counter()
    # the ensemble's size, all members together, was checked by run_ensemble before any started
    summary = run_scene(scene, member.out_dir, progress=False, allow_large=True)
    from smcflow.scenes._level import read_level

    res = read_level(member.out_dir)
    return {"index": member.index, "speed": member.speed, "varied": varied, "gap": res.gap.tolist(),
            "force": res.force.tolist(), "max_force_N": summary["max_force_N"],
            "fidelity_used": summary["fidelity_used"], "seconds": time.perf_counter() - t0}


@dataclass(frozen=True)
class Bands:
    """Mean ± standard deviation and min/max of the force on a common gap grid (m, N)."""

    gap: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    n: int


def force_bands(curves: Sequence[tuple[np.ndarray, np.ndarray]], n_grid: int = 200) -> Bands:
    """Aggregate force-vs-gap curves into bands on the gap range they all cover.

    Parameters
    ----------
    curves : sequence of (gap, force)
        One per member; gaps in m (decreasing in time), forces in N.
    n_grid : int
        Points of the common grid.

    Returns
    -------
    Bands
    """
    if not curves:
        raise InputError("force_bands: no curves")
    g_hi = min(float(np.max(g)) for g, _ in curves)
    g_lo = max(float(np.min(g)) for g, _ in curves)
    if g_lo >= g_hi:
        raise InputError("force_bands: the curves share no common gap range")
    grid = np.linspace(g_hi, g_lo, n_grid)
    F = np.array([np.interp(grid[::-1], np.asarray(g)[::-1], np.asarray(f)[::-1])[::-1]
                  if np.asarray(g)[0] > np.asarray(g)[-1] else np.interp(grid, g, f) for g, f in curves])
    std = F.std(axis=0, ddof=1) if len(F) > 1 else np.zeros(n_grid)
    return Bands(grid, F.mean(axis=0), std, F.min(axis=0), F.max(axis=0), len(F))


_ENSEMBLE_NAMES = ("material.toml", "ensemble.json", "ensemble_bands.csv", "plots")


def _claim_ensemble_folder(out: Path, scene: Scene) -> None:
    """Refuse a folder where a file the ensemble writes exists but is not smcflow's (no
    ``ensemble.json`` of an earlier ensemble there); then mark the folder as an ensemble's."""
    from smcflow.scenes.pipeline import check_results_folder

    marker = out / "ensemble.json"
    ours = False
    if marker.is_file():
        try:
            ours = isinstance(json.loads(marker.read_text(encoding="utf-8")), dict)
        except (ValueError, UnicodeDecodeError):
            ours = False
        if not ours:
            raise InputError(f"{marker}: not written by smcflow; smcflow never overwrites it: give another --out")
    if not ours:
        check_results_folder(out, scene, written=_ENSEMBLE_NAMES)
    out.mkdir(parents=True, exist_ok=True)
    if not ours:
        marker.write_text(json.dumps({"scene": scene.name, "status": "running"}, indent=2))


def run_ensemble(scene: Scene | str | Path, out_dir: str | Path, *, executor: Executor | None = None,
                 standard_errors: dict | None = None, progress: bool = True, scheduler: str | None = None,
                 allow_large: bool = False) -> dict:
    """Run a scene's ensemble and aggregate it.

    Writes ``ensemble.json`` (members and band statistics), ``ensemble_bands.csv`` and
    ``plots/ensemble_force_gap.png`` into ``out_dir``.

    Parameters
    ----------
    scene : Scene or path
        Scene with an ``[ensemble]`` table.
    out_dir : path
        Ensemble folder.
    executor : Executor, optional
        Default: :func:`make_executor` from ``scheduler`` (else the scene's) and the scene's ``workers``.
    standard_errors : dict, optional
        For ``material`` variation when the scene gives a card instead of records.
    progress : bool
        Progress bar.
    scheduler : str, optional
        Dask scheduler address, when no ``executor`` is given (default: the scene's).
    allow_large : bool
        ``--allow-large``: start even when all realizations together exceed the machine
        (:func:`smcflow.scenes.scene_size.check_scene_size`, runs = realizations).

    Returns
    -------
    dict
        Summary with ``members``, ``executor``, ``bands`` (per speed: max-force mean, std, n).
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    out = Path(out_dir)
    if scene.ensemble is None:
        raise InputError("ensemble: the scene has no [ensemble] table")
    # sizes before work starts (no folder claimed, no executor started), whoever calls
    check_scene_size(scene, choose_fidelity(scene).level, allow_large, runs=scene.ensemble.realizations)
    _claim_ensemble_folder(out, scene)
    members = ensemble_members(scene, out, standard_errors=standard_errors)
    own = executor is None
    if own:
        executor = make_executor(scheduler or scene.ensemble.scheduler, scene.ensemble.workers)
    t0 = time.perf_counter()
    try:
        results = executor.map(run_member, members, progress=progress)
    finally:
        if own:
            executor.close()
    seconds = time.perf_counter() - t0
    by_speed: dict[float, list] = {}
    for r in results:
        by_speed.setdefault(r["speed"], []).append(r)
    bands = {}
    rows = []
    for v, rs in sorted(by_speed.items()):
        b = force_bands([(np.array(r["gap"]), np.array(r["force"])) for r in rs])
        mf = np.array([r["max_force_N"] for r in rs])
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(b.mean > 0, b.std / b.mean, 0.0)
        bands[f"{v:g}"] = {"n": b.n, "max_force_mean_N": float(mf.mean()),
                           "force_rel_spread_max": float(rel.max()),
                           "force_rel_spread_mean": float(rel.mean()),
                           "max_force_std_N": float(mf.std(ddof=1)) if len(mf) > 1 else 0.0,
                           "max_force_rel_spread": float(mf.std(ddof=1) / mf.mean()) if len(mf) > 1 else 0.0}
        rows += [(v, g, m, s, lo, hi) for g, m, s, lo, hi in zip(b.gap, b.mean, b.std, b.lo, b.hi)]
        bands[f"{v:g}"]["_bands"] = b
    with open(out / "ensemble_bands.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["speed_m_s", "gap_m", "force_mean_N", "force_std_N", "force_min_N", "force_max_N"])
        for row in rows:
            w.writerow([f"{x:.10g}" for x in row])
    _plot_bands(out, scene, bands, results)
    summary = {"scene": scene.name, "executor": executor.name, "members": len(results),
               "vary": list(scene.ensemble.vary), "seconds": seconds,
               "bands": {k: {kk: vv for kk, vv in d.items() if kk != "_bands"} for k, d in bands.items()},
               "runs": [{k: r[k] for k in ("index", "speed", "varied", "max_force_N", "fidelity_used", "seconds")}
                        for r in results]}
    (out / "ensemble.json").write_text(json.dumps(summary, indent=2))
    return summary


def _plot_bands(out: Path, scene: Scene, bands: dict, results: list) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    (out / "plots").mkdir(exist_ok=True)
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for v, d in bands.items():
        b = d["_bands"]
        for r in results:
            if f"{r['speed']:g}" == v:
                ax.plot(np.array(r["gap"]) * 1e3, np.array(r["force"]) * 1e-3, color="0.8", lw=0.6)
        line, = ax.plot(b.gap * 1e3, b.mean * 1e-3, lw=1.8, label=f"v = {float(v) * 1e3:g} mm/s: mean (n = {b.n})")
        ax.fill_between(b.gap * 1e3, (b.mean - b.std) * 1e-3, (b.mean + b.std) * 1e-3, color=line.get_color(),
                        alpha=0.3, label="± 1 std")
    ax.invert_xaxis()
    ax.set_xlabel("gap h (mm)")
    ax.set_ylabel("platen force F (kN)")
    ax.set_title(f"{scene.name}: ensemble of {len(results)} runs")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, out / "plots" / "ensemble_force_gap.png", dpi=110)
    plt.close(fig)
