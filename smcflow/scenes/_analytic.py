"""The ``analytic`` level: the homogeneous radial squeeze in closed form (internal).

Force from :func:`smcflow.rheology.squeeze_force_analytic` (Eq. (4.12) with ε# evolving by the
law ε# = (ε0# − κε)⁺ e^(−ε), κ = αrC − ε0#, which is (4.13) exactly at constant speed;
docs/model.md, "Evolution law"); front radius R = R0 √(h0/h) (4.7); the regime ratio of the
two terms of (4.12), M̄ = (3/2)(R/h)² μ/μ#, which is the platen average of the local
M(r) = 3 μ (R² − r²)/(h² μ#) built from the local squeeze pressure (docs/design.md §3, issue 6), and
p_seg = (M + 1) e^(−M) (5.2).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from smcflow.rheology import mu_hash, network_strain, p_seg, radius, squeeze_force_analytic
from smcflow.scenes._level import LevelResult


def local_M(r: np.ndarray, R: float, h: float, mu: float, mu_h: float) -> np.ndarray:
    """Local viscous/friction ratio of the radial squeeze, M(r) = 3 μ (R² − r²)/(h² μ#).

    Its area average over the disc is (3/2)(R/h)² μ/μ#, the ratio of the two terms of
    Eq. (4.12); it reduces to Eq. (5.1), M = μ ε̇ /(η σ#), with the local viscous stress.
    """
    r = np.asarray(r, float)
    if mu_h <= 0:
        return np.full(r.shape, np.inf)
    return 3.0 * mu * np.maximum(R * R - r * r, 0.0) / (h * h * mu_h)


def solve(scene, card, out: Path, *, progress: bool = True, log=print, n: int = 801) -> LevelResult:
    """Closed-form force history and disc fields of a homogeneous radial squeeze."""
    charge = scene.charges[0]
    R0, h0 = charge.shape.radius, charge.thickness
    h_end, v = scene.press.final_gap, scene.press.speed
    evolution = scene.material.evolution
    log(f"analytic: Eq. (4.12) with evolution {'on (law of Eq. (4.13))' if evolution else 'off (eps# frozen)'}, "
        f"h0 = {h0:g} m -> {h_end:g} m at {v:g} m/s, R0 = {R0:g} m")
    t, gap, force = squeeze_force_analytic(card, h0, R0, h_end, v, evolution=evolution, n=n)
    R = np.asarray(radius(gap, h0, R0))
    eps = np.log(h0 / gap)
    eh = (np.asarray(network_strain(eps, card.eps_hash, card.kappa)) if evolution
          else np.full_like(eps, card.eps_hash))
    muh = np.asarray(mu_hash(card.HK, eh))
    with np.errstate(divide="ignore"):
        M_avg = np.where(muh > 0, 1.5 * (R / gap) ** 2 * card.mu / np.where(muh > 0, muh, 1.0), np.inf)
    stopped = None
    lim = scene.press.force_limit
    if lim is not None and np.any(force > lim):
        k = int(np.argmax(force > lim))
        k = max(k, 1)
        t, gap, force, R, eh, muh, M_avg = (a[:k + 1] for a in (t, gap, force, R, eh, muh, M_avg))
        stopped = f"force limit {lim:g} N reached at gap {gap[-1]:.4g} m"
        log("analytic: " + stopped)
    # p_seg over the disc at the last time: area-weighted mean of the local law
    rr = np.linspace(0.0, R[-1], 401)
    Mloc = local_M(rr, R[-1], gap[-1], card.mu, float(muh[-1]))
    ps = np.asarray(p_seg(Mloc))
    w = rr / max(rr.sum(), 1e-300)
    scalars = {
        "front_radius_final_m": float(R[-1]),
        "charge_volume_m3": float(np.pi * R0 ** 2 * h0),
        "charge_volume_error": float(abs(np.pi * R[-1] ** 2 * gap[-1] - np.pi * R0 ** 2 * h0) / (np.pi * R0 ** 2 * h0)),
        "fibre_mass_error": 0.0,
        "M_platen_average_final": float(M_avg[-1]),
        "p_seg_mean_final": float((ps * w).sum()),
        "p_seg_max_final": float(ps.max()),
        "eps_hash_final": float(eh[-1]),
        "phi_final": card.phi,
        "stopped": stopped,
        "model": "Eq. (4.12) closed form, " + ("evolution law, (4.13) at constant speed" if evolution
                                                else "eps# frozen"),
    }
    fields = _write_vtk(out, R[-1], gap[-1], card, float(muh[-1]), v / gap[-1], float(eh[-1])) if scene.outputs.vtk else ()
    return LevelResult(t, gap, force, R, scalars, None, fields,
                       columns={"eps_hash": eh, "M_platen_average": np.minimum(M_avg, 1e300)})


def _write_vtk(out: Path, R: float, h: float, card, muh: float, eps_dot: float, eh: float) -> tuple[Path, ...]:
    """The disc at the final gap as a triangulated VTU (mid-plane), fields per point."""
    import meshio

    nr, nt = 24, 72
    rs = np.linspace(0.0, R, nr + 1)
    th = np.linspace(0.0, 2 * np.pi, nt, endpoint=False)
    pts = [(0.0, 0.0, 0.5 * h)]
    for r in rs[1:]:
        pts += [(r * np.cos(a), r * np.sin(a), 0.5 * h) for a in th]
    pts = np.array(pts)
    tri = []
    for k in range(nt):
        tri.append((0, 1 + k, 1 + (k + 1) % nt))
    for i in range(1, nr):
        a0, a1 = 1 + (i - 1) * nt, 1 + i * nt
        for k in range(nt):
            k1 = (k + 1) % nt
            tri += [(a0 + k, a1 + k, a1 + k1), (a0 + k, a1 + k1, a0 + k1)]
    r = np.hypot(pts[:, 0], pts[:, 1])
    Mloc = local_M(r, R, h, card.mu, muh)
    U = np.zeros_like(pts)
    # gap-averaged radial velocity of the squeeze, u = r ε̇ / 2 (time derivative of (4.7))
    U[:, 0] = 0.5 * eps_dot * pts[:, 0]
    U[:, 1] = 0.5 * eps_dot * pts[:, 1]
    data = {"M": np.minimum(Mloc, 1e30), "pSeg": np.asarray(p_seg(Mloc)), "phi": np.full(len(pts), card.phi),
            "epsHash": np.full(len(pts), eh), "alpha.charge": np.ones(len(pts)), "U": U}
    vdir = out / "vtk"
    vdir.mkdir(exist_ok=True)
    path = vdir / "analytic_final.vtu"
    meshio.write(path, meshio.Mesh(pts, [("triangle", np.array(tri))], point_data=data))
    return (path,)
