"""Realistic full press records, randomised, for testing the calibration end to end (synthetic).

**Everything made here is synthetic.** A record follows the thesis protocol (§4.3.4) from the
open position to the opening after the hold, with every phase a real testing machine adds:

1. a dwell at the open position (150 mm), a fast approach (≈ 15 mm/s), sometimes a pause in it;
2. a deceleration to the command speed a few millimetres above the charge;
3. the compaction of the stacked plies: small seating steps as the ply interfaces close, then the
   compaction peak of the force rate, symmetric about its inflection P1 (the picture of
   §4.3.5.1), ending at the start of the flow h0 (P2 = P1 + (P1 − P0));
4. the flow from h0 to the final gap, at a closing speed slightly below the command that sags a
   few percent near the end (Fig. 4.11); the force is the visco-friction stress (4.12) with the
   evolution law of :mod:`smcflow.rheology.evolution` *along that sagging speed*
   (:func:`smcflow.rheology.squeeze_stress_evolved`; (4.13) at constant speed), or the press's
   force limit stops it;
5. the servo stop, a hold with relaxation, the opening.

The machine adds a nonlinear load-train compliance with a seating term,
δ(F) = c F + s (1 − e^(−F/F_s)); the films (nominally 0.1 mm, true thickness drawn with a stated
uncertainty); white force noise of tens of newtons, a load-cell offset and drift, encoder noise and
thermal drift of the displacement; sample rates from 10 Hz to 1 kHz. The displacement channel
reads the platen distance h + films − δ(F) (what the crosshead reports), written in one of the
instrument layouts of :mod:`smcflow.calibration._writers`, so the real reader
:func:`smcflow.calibration.read_records` reads it back.

:func:`random_spec` draws a record's parameters from :data:`RANGES` with an explicit
``numpy.random.Generator``; :func:`press_record` makes it; :func:`compliance_record` makes the
compliance record of the same machine (platens closed slowly on no sample) that the calibrator
is given, with the nominal film thickness and its uncertainty (:attr:`PressSpec.films_nominal`,
:attr:`PressSpec.films_se`). docs/calibration.md states the ranges.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
from scipy.special import expit, ndtr

from smcflow.calibration import _writers
from smcflow.calibration.fit import jacobian
from smcflow.calibration.synthetic import SERIES
from smcflow.errors import InputError
from smcflow.rheology.squeeze import squeeze_stress_evolved

__all__ = ["RANGES", "TABLES", "PressSpec", "random_spec", "press_record", "compliance_record",
           "write_press_record", "flow_force", "ideal_covariance", "ideal_within_probability"]

#: Series whose means seed the materials (Tables 4.2–4.5). Table 4.6 (HP-SMC-26 at 1 mm/s,
#: μ ≈ 27 Pa·s) is left out: its viscous stress is ~5 % of the total at the end of the flow, so a
#: 10 µm film uncertainty alone moves μ by more than 10 % (docs/calibration.md).
TABLES = ("LF-SMC-30_0.5mm_s", "CF-SMC-50_0.5mm_s", "CF-SMC-50_1mm_s", "HP-SMC-26_0.5mm_s")

#: Ranges of the randomised parameters (uniform unless said; SI units).
RANGES = {
    "mu_factor": (0.7, 1.4),            # μ = table mean × factor (redrawn upward, see viscous_share)
    "mu0_factor": (0.7, 1.4),           # μ0# = table mean × factor
    "k0_over_tau0": (-1.5, 0.9),        # k0 / (μ0# ε̇0): both signs, k0 < −τ0# included
    "h0": (0.85, 1.15),                 # × the table's mean h0
    "R0": (0.045, 0.056),               # m
    "speed_factor": (0.8, 1.25),        # command speed = table speed × factor
    "speed_deficit": (0.0, 0.02),       # closing speed below the command
    "sag": (0.02, 0.07),                # speed lost by the end of the flow
    "sag_power": (2.0, 4.0),            # sag ∝ x^p, x the fraction of the flow stroke done
    "final_gap": (1.6e-3, 2.4e-3),      # m
    "max_force": (80e3, 120e3),         # N, press force limit
    "approach_speed": (12e-3, 18e-3),   # m/s
    "decel_above": (3e-3, 8e-3),        # m above the stack top where the deceleration starts
    "decel_length": (1e-3, 2.5e-3),     # m of gap over which the speed comes down
    "compaction_width": (0.15e-3, 0.35e-3),  # m of gap per standard deviation of the rate peak
    "plies": (2, 8),                    # integer, inclusive
    "ply_step": (0.002, 0.01),          # seating step of one ply interface, × force at h0
    "compliance_linear": (3e-9, 9e-9),  # m/N
    "compliance_seating": (10e-6, 40e-6),  # m
    "seating_force": (1.5e3, 4e3),      # N
    "films_nominal": 0.1e-3,            # m, what the calibrator is told
    "films_se": 0.01e-3,                # m, its standard uncertainty (true ~ N(nominal, se²))
    "force_noise": (10.0, 60.0),        # N, white
    "force_offset": (-50.0, 50.0),      # N, load cell not zeroed
    "force_drift": (-0.2, 0.2),         # N/s
    "gap_noise": (0.3e-6, 2e-6),        # m, white
    "gap_drift": (-0.1e-6, 0.1e-6),     # m/s, thermal
    "rate": (10.0, 1000.0),             # Hz, log-uniform
    "dwell": (0.5, 2.0),                # s at the open position
    "pause_probability": 0.5,           # a pause during the approach
    "pause": (0.5, 5.0),                # s
    "hold": (3.0, 12.0),                # s
    "stop_time": (0.05, 0.3),           # s for the servo to stop the platen
    "residual": (0.3, 0.7),             # force kept at rest after the stop, × force at P3
    "relaxation_time": (0.5, 4.0),      # s
    "viscous_share": 0.35,              # floor of the viscous share of the stress at the end
}

_LAYOUTS = ("bluehill3", "bluehill_universal", "de_cp1252", "cz_cp1250", "shimadzu")


@dataclass(frozen=True)
class PressSpec:
    """Every parameter of one synthetic press record, SI units (the truth the calibrator must find).

    Material: ``mu``, ``mu0``, ``k0`` (Pa·s, Pa·s, Pa; k0 at this record's ε̇0), ``h0``, ``R0`` (m),
    ``density`` and the bundle geometry of ``table``. Protocol, machine and instrument: the rest.
    """

    table: str
    mu: float
    mu0: float
    k0: float
    h0: float
    R0: float
    density: float
    speed: float
    speed_deficit: float
    sag: float
    sag_power: float
    final_gap: float
    max_force: float
    open_position: float
    approach_speed: float
    decel_above: float
    decel_length: float
    compaction_width: float
    plies: int
    ply_steps: tuple
    compliance_linear: float
    compliance_seating: float
    seating_force: float
    films: float
    films_nominal: float
    films_se: float
    force_noise: float
    force_offset: float
    force_drift: float
    gap_noise: float
    gap_drift: float
    rate: float
    dwell: float
    pause: float
    pause_at: float
    hold: float
    stop_time: float
    residual: float
    relaxation_time: float
    layout: str

    @property
    def v_flow(self) -> float:
        """Closing speed at the start of the flow, m/s."""
        return self.speed * (1.0 - self.speed_deficit)

    @property
    def eps_dot0(self) -> float:
        """Strain rate at the start of the flow ε̇0 = v(h0)/h0, 1/s."""
        return self.v_flow / self.h0

    @property
    def tau0(self) -> float:
        """Initial friction stress τ0# = μ0# ε̇0, Pa."""
        return self.mu0 * self.eps_dot0

    @property
    def mass(self) -> float:
        """Charge mass, kg (Eq. (4.6) inverted)."""
        return self.density * np.pi * self.R0 ** 2 * self.h0

    @property
    def diameter(self) -> float:
        """Diameter of the compacted charge at the start of the flow, 2 R0, m."""
        return 2.0 * self.R0

    @property
    def stack_top(self) -> float:
        """Gap at which the platen meets the top ply (force < 0.1 % of its value at h0 above), m."""
        return self.h0 + (np.sqrt(2.0 * np.log(10.0)) * 2.0 + 3.0) * self.compaction_width

    def deflection(self, F):
        """Load-train deflection δ(F) = c F + s (1 − e^(−F/F_s)), m."""
        F = np.maximum(np.asarray(F, float), 0.0)
        return (self.compliance_linear * F
                + self.compliance_seating * (1.0 - np.exp(-F / self.seating_force)))

    def to_dict(self) -> dict:
        """The spec as plain Python values (for reports)."""
        d = asdict(self)
        d["ply_steps"] = list(d["ply_steps"])
        return d


def _u(rng, key):
    lo, hi = RANGES[key]
    return float(rng.uniform(lo, hi))


def flow_speed(spec: PressSpec, h: np.ndarray) -> np.ndarray:
    """Closing speed over the flow, m/s: v = v_flow (1 − sag x^p), x = (h0 − h)/(h0 − h_end)."""
    x = np.clip((spec.h0 - np.asarray(h, float)) / (spec.h0 - spec.final_gap), 0.0, 1.0)
    return spec.v_flow * (1.0 - spec.sag * x ** spec.sag_power)


def flow_force(spec: PressSpec, h: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Force of the flow (N) at gaps ``h`` closing at ``v``: Eq. (4.12) with the evolution law.

    Σ = (3/2)(R/h)² μ ε̇ + (μ0# − k0 ε/ε̇0)⁺ e^(−ε) ε̇ along the record's own ε̇ = v/h
    (:func:`smcflow.rheology.squeeze_stress_evolved`), F = π R² Σ, R = R0 √(h0/h) (4.7).
    """
    h = np.asarray(h, float)
    R = spec.R0 * np.sqrt(spec.h0 / h)
    s = squeeze_stress_evolved(spec.mu, spec.mu0, spec.k0, R, h, np.asarray(v, float) / h,
                               np.log(spec.h0 / h), spec.eps_dot0)
    return np.pi * R ** 2 * s


def _viscous_share(spec: PressSpec) -> float:
    h = np.array([spec.final_gap])
    v = flow_speed(spec, h)
    R = spec.R0 * np.sqrt(spec.h0 / h)
    visc = 1.5 * (R / h) ** 2 * spec.mu * v / h
    return float(visc[0] / (flow_force(spec, h, v)[0] / (np.pi * R[0] ** 2)))


def random_spec(rng: np.random.Generator, table: str | None = None, layout: str | None = None,
                **fixed) -> PressSpec:
    """Draw a record's parameters from :data:`RANGES` (explicit generator; ``fixed`` overrides).

    μ is redrawn (up to the top of its range, then raised) until the viscous stress is at least
    ``RANGES["viscous_share"]`` of the total at the final gap, where μ is identified.
    """
    key = table or TABLES[int(rng.integers(len(TABLES)))]
    if key not in SERIES:
        raise InputError(f"table {key!r}: expected one of {', '.join(SERIES)}")
    s = SERIES[key]
    mu_m, mu0_m, _, h0_m, _ = s.means
    plies = int(rng.integers(RANGES["plies"][0], RANGES["plies"][1] + 1))
    lo, hi = np.log(RANGES["rate"][0]), np.log(RANGES["rate"][1])
    films = RANGES["films_nominal"] + RANGES["films_se"] * float(np.clip(rng.standard_normal(), -3, 3))
    d = dict(
        table=key, mu=mu_m * _u(rng, "mu_factor"), mu0=mu0_m * _u(rng, "mu0_factor"), k0=0.0,
        h0=h0_m * _u(rng, "h0"), R0=_u(rng, "R0"), density=s.density,
        speed=s.speed * _u(rng, "speed_factor"), speed_deficit=_u(rng, "speed_deficit"),
        sag=_u(rng, "sag"), sag_power=_u(rng, "sag_power"), final_gap=_u(rng, "final_gap"),
        max_force=_u(rng, "max_force"), open_position=0.150,
        approach_speed=_u(rng, "approach_speed"), decel_above=_u(rng, "decel_above"),
        decel_length=_u(rng, "decel_length"), compaction_width=_u(rng, "compaction_width"),
        plies=plies, ply_steps=tuple(float(rng.uniform(*RANGES["ply_step"])) for _ in range(plies - 1)),
        compliance_linear=_u(rng, "compliance_linear"), compliance_seating=_u(rng, "compliance_seating"),
        seating_force=_u(rng, "seating_force"), films=films,
        films_nominal=RANGES["films_nominal"], films_se=RANGES["films_se"],
        force_noise=_u(rng, "force_noise"), force_offset=_u(rng, "force_offset"),
        force_drift=_u(rng, "force_drift"), gap_noise=_u(rng, "gap_noise"),
        gap_drift=_u(rng, "gap_drift"), rate=float(np.exp(rng.uniform(lo, hi))),
        dwell=_u(rng, "dwell"),
        pause=_u(rng, "pause") if rng.random() < RANGES["pause_probability"] else 0.0,
        pause_at=float(rng.uniform(0.2, 0.8)), hold=_u(rng, "hold"), stop_time=_u(rng, "stop_time"),
        residual=_u(rng, "residual"), relaxation_time=_u(rng, "relaxation_time"),
        layout=layout or _LAYOUTS[int(rng.integers(len(_LAYOUTS)))])
    ratio = _u(rng, "k0_over_tau0")
    d.update(fixed)
    spec = PressSpec(**d)
    if "k0" not in fixed:
        spec = replace(spec, k0=ratio * spec.tau0)
    if "mu" not in fixed:
        for _ in range(40):
            if _viscous_share(spec) >= RANGES["viscous_share"]:
                break
            spec = replace(spec, mu=spec.mu * 1.15)
    return spec


def _closing(spec: PressSpec):
    """Gap h(t), speed v(t) of the closing, from the open position to the end of the servo stop.

    Built as t(h) = ∫ dh / v(h) on a fine gap grid (exact for the piecewise speed law), with the
    dwell and the approach pause inserted as time shifts; then the servo stop.
    """
    h_dec = spec.stack_top + spec.decel_above
    h_const = h_dec - spec.decel_length
    if h_const <= spec.stack_top:
        raise InputError("press record: the deceleration ends below the top of the stack")
    hg = np.concatenate([np.linspace(spec.open_position, h_dec, 400, endpoint=False),
                         np.linspace(h_dec, spec.final_gap, 20000)])
    vc = spec.v_flow
    s = np.clip((hg - h_const) / spec.decel_length, 0.0, 1.0)
    smooth = s * s * (3.0 - 2.0 * s)
    v = np.where(hg >= h_dec, spec.approach_speed, vc + (spec.approach_speed - vc) * smooth)
    v = np.where(hg <= spec.h0, flow_speed(spec, hg), v)
    dt = np.diff(hg) * -1.0 / (0.5 * (v[1:] + v[:-1]))
    tg = np.concatenate([[0.0], np.cumsum(dt)]) + spec.dwell
    # pause in the approach: the platen stands still for spec.pause seconds
    if spec.pause > 0:
        hp = spec.open_position - spec.pause_at * (spec.open_position - h_dec)
        ip = int(np.searchsorted(-hg, -hp))
        tg = np.concatenate([tg[:ip], [tg[ip - 1] + 1e-9 + spec.pause], tg[ip:] + spec.pause])
        hg = np.concatenate([hg[:ip], [hg[ip - 1]], hg[ip:]])
        v = np.concatenate([v[:ip], [0.0], v[ip:]])
        v[ip - 1] = 0.0
    tg = np.concatenate([[0.0], tg])
    hg = np.concatenate([[spec.open_position], hg])
    v = np.concatenate([[0.0], v])
    return tg, hg, v


def press_record(spec: PressSpec, rng: np.random.Generator) -> dict:
    """A full raw record of ``spec``: approach, compaction, flow, stop, hold, opening.

    Returns
    -------
    dict
        ``t`` (s), ``reading`` (displacement channel: platen distance h + films − δ(F) + noise and
        drift, m), ``force`` (measured compressive force, N) and ``truth``: the noise-free gap and
        force, ``t2`` and ``h0`` of the start of the flow, ``t3`` and ``h3`` of its end,
        ``eps_dot0``, ``stopped`` (``"final gap"`` or ``"force limit"``).
    """
    tg, hg, vg = _closing(spec)
    dt = 1.0 / spec.rate
    i2 = int(np.searchsorted(-hg, -spec.h0))
    t2 = float(np.interp(-spec.h0, -hg[i2 - 1:i2 + 1], tg[i2 - 1:i2 + 1]))
    # flow phase, finely: where does the force limit stop the press?
    fl = hg <= spec.h0
    Ff = flow_force(spec, hg[fl], vg[fl])
    over = np.nonzero(Ff > spec.max_force)[0]
    if over.size:
        k = int(over[0])
        t_stop, h_stop, stopped = float(tg[fl][k]), float(hg[fl][k]), "force limit"
    else:
        t_stop, h_stop, stopped = float(tg[-1]), float(hg[-1]), "final gap"
    v_stop = float(np.interp(-h_stop, -hg, vg))
    t_end_close = t_stop + spec.stop_time
    t_hold_end = t_end_close + spec.hold
    n_open = 2.0
    t_total = t_hold_end + n_open
    t = np.arange(0.0, t_total, dt)
    # gap and speed at the sampling times
    h = np.interp(t, tg, hg)
    v = np.interp(t, tg, vg)
    stopping = (t > t_stop) & (t <= t_end_close)
    tau = (t[stopping] - t_stop) / spec.stop_time
    v[stopping] = v_stop * (1.0 - tau)
    h[stopping] = h_stop - v_stop * spec.stop_time * (tau - 0.5 * tau * tau)
    h_rest = h_stop - 0.5 * v_stop * spec.stop_time
    rest = t > t_end_close
    h[rest] = h_rest
    v[rest] = 0.0
    opening = t > t_hold_end
    h[opening] = h_rest + 3e-3 * (t[opening] - t_hold_end)
    # force: flow along the actual speed, compaction and ply seating before it
    F = np.zeros_like(t)
    flow = (t >= t2) & (t <= t_end_close)
    F[flow] = flow_force(spec, h[flow], v[flow])
    F2 = float(flow_force(spec, np.array([spec.h0]), np.array([spec.v_flow]))[0])
    s_t = spec.compaction_width / spec.v_flow
    delta = np.sqrt(2.0 * np.log(10.0))
    t1 = t2 - delta * s_t
    comp = t < t2
    F[comp] = F2 * ndtr((t[comp] - t1) / s_t) / ndtr(delta)
    for j, a in enumerate(spec.ply_steps):        # ply interfaces closing before the compaction
        tj = t1 - (3.2 + 1.4 * j / max(len(spec.ply_steps), 1)) * s_t
        F += np.where(comp, a * F2 * expit((t - tj) / (0.15 * s_t)), 0.0)
    F[t < t1 - 6 * s_t] = 0.0
    i3 = int(np.nonzero(t <= t_stop)[0][-1])
    F3 = float(F[i3])
    # stop and hold: the flow force falls with the speed, a residual network stress relaxes
    after = t > t_stop
    lam = np.clip((t - t_stop) / spec.stop_time, 0.0, 1.0)
    resid = spec.residual * F3 * lam * np.exp(-np.maximum(t - t_end_close, 0.0) / spec.relaxation_time)
    F = np.where(after, np.where(flow, F, 0.0) + resid, F)
    F[opening] = F[opening] * np.exp(-(t[opening] - t_hold_end) / 0.2)
    reading = (h + spec.films - spec.deflection(F) + spec.gap_drift * t
               + spec.gap_noise * rng.standard_normal(t.size))
    Fm = F + spec.force_offset + spec.force_drift * t + spec.force_noise * rng.standard_normal(t.size)
    return {"t": t, "reading": reading, "force": Fm,
            "truth": {"h": h, "force": F, "t2": t2, "h0": spec.h0, "t3": t_stop, "h3": h_stop,
                      "eps_dot0": spec.eps_dot0, "stopped": stopped}}


def compliance_record(spec: PressSpec, rng: np.random.Generator, speed: float = 0.1e-3) -> dict:
    """The same machine closed on no sample, slowly (``speed``), to its force limit and back.

    Approach at the record's approach speed to 0.3 mm above contact, then ``speed`` through the
    loading; reading = −δ(F) past contact (plus the same noise and drift as the test); force from
    δ(F). Sampled at the record's rate.
    """
    dt = 1.0 / spec.rate
    above = 0.3e-3
    t_app = (spec.open_position - above) / spec.approach_speed
    Fg = np.linspace(0.0, spec.max_force, 4001)
    dg = spec.deflection(Fg)
    t_slow = (above + dg[-1]) / speed
    t_back = (dg[-1] + 1e-3) / 1e-3
    t = np.arange(0.0, spec.dwell + t_app + t_slow + t_back, dt)
    c = np.where(t < spec.dwell, spec.open_position,
                 spec.open_position - spec.approach_speed * (t - spec.dwell))
    c = np.where(t >= spec.dwell + t_app, above - speed * (t - spec.dwell - t_app), c)
    tb = spec.dwell + t_app + t_slow
    c = np.where(t >= tb, -dg[-1] + 1e-3 * (t - tb), c)
    F = np.interp(np.maximum(-c, 0.0), dg, Fg)
    return {"t": t,
            "reading": c + spec.gap_drift * t + spec.gap_noise * rng.standard_normal(t.size),
            "force": F + spec.force_offset + spec.force_drift * t
            + spec.force_noise * rng.standard_normal(t.size)}


def _quantize(rec: dict) -> dict:
    return {"t": np.round(rec["t"], 5), "reading": np.round(rec["reading"] * 1e8) / 1e8,
            "force": np.round(rec["force"], 3)}


def write_press_record(spec: PressSpec, rng: np.random.Generator, out: str | Path,
                       name: str) -> tuple[Path, Path, dict]:
    """Write a record and its machine's compliance record in ``spec.layout``; return both paths and truth.

    Files: ``out/name.csv`` and ``out/name_compliance.csv``, readable by
    :func:`smcflow.calibration.read_records`. The ``truth`` dict is that of :func:`press_record`.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rec = press_record(spec, rng)
    comp = compliance_record(spec, rng)
    note = (f"SYNTHETIC press record made by smcflow.calibration.press_records (seeded from thesis "
            f"Table {SERIES[spec.table].table} means); not a measurement")
    info = {"material": SERIES[spec.table].material, "label": name, "speed": spec.speed * 1e3,
            "table": SERIES[spec.table].table, "note": note}
    cinfo = dict(info, label="compliance", note="SYNTHETIC compliance record (platens closed on no sample)")
    p = _writers.write(spec.layout, out / f"{name}.csv", [(name, _quantize(rec), info)], spec.open_position)
    c = _writers.write(spec.layout, out / f"{name}_compliance.csv", [("compliance", _quantize(comp), cinfo)],
                       spec.open_position)
    return p, c, rec["truth"]


def _design(spec: PressSpec, h: np.ndarray, e: np.ndarray, ed0: float, offset: float = 0.0) -> np.ndarray:
    """Force design matrix πR² ∂Σ/∂(μ, μ0#, k0) along h(t), with the gap read ``offset`` too thick
    (h0 and the charge radius R0 = √(m/(ρπh0)) (4.6) follow from the shifted gap, as in a fit)."""
    hs, h0 = h + offset, spec.h0 + offset
    R0 = np.sqrt(spec.mass / (spec.density * np.pi * h0))
    es, eds = e * h / hs, ed0 * spec.h0 / h0
    active = spec.mu0 * ed0 - spec.k0 * np.log(spec.h0 / h) > 0
    return jacobian(hs, es, h0, R0, eds, active) * (np.pi * R0 ** 2 * h0 / hs)[:, None]


def ideal_covariance(spec: PressSpec, record: dict, films_se: float | None = None) -> np.ndarray:
    """Covariance of (μ, μ0#, k0) that a record itself allows, (3, 3): its force noise and the
    stated uncertainty of its films (the calibrator is told their nominal thickness).

    The ideal calibrator knows the true gap history, flow window P2–P3 and compliance. The model is
    linear in (μ, μ0#, k0) along h(t) (docs/model.md), A = πR² ∂Σ/∂(μ, μ0#, k0)
    (:func:`smcflow.calibration.fit.jacobian`); a film error δ enters as a fourth parameter, the gap
    read δ too thick, with column a_δ = ∂F/∂δ and the prior δ ~ N(0, films_se²) (default the
    record's ``films_se``; 0: the films known). The Bayesian Cramér–Rao bound of the white force
    noise σ_F is then the (μ, μ0#, k0) block of (Jᵀ J / σ_F² + diag(0, 0, 0, 1/films_se²))⁻¹,
    J = [A, a_δ]: what the data and the stated film uncertainty together allow. Any real calibrator
    does no better.
    """
    truth, t = record["truth"], record["t"]
    m = (t >= truth["t2"]) & (t <= truth["t3"])
    h = truth["h"][m]
    e = -np.gradient(h, t[m]) / h
    ed0 = truth["eps_dot0"]
    A = _design(spec, h, e, ed0)
    info = A.T @ A / spec.force_noise ** 2
    se = spec.films_se if films_se is None else films_se
    if se <= 0:
        return np.linalg.inv(info)
    p = np.array([spec.mu, spec.mu0, spec.k0])
    d = 1e-6
    a_d = (_design(spec, h, e, ed0, d) @ p - A @ p) / d
    J = np.column_stack([A, a_d])
    info4 = J.T @ J / spec.force_noise ** 2
    info4[3, 3] += 1.0 / se ** 2
    return np.linalg.inv(info4)[:3, :3]


def ideal_within_probability(spec: PressSpec, record: dict, rng: np.random.Generator,
                             draws: int = 20000, films_se: float | None = None) -> float:
    """Probability that the ideal calibrator (:func:`ideal_covariance`) falls within issue 13's
    tolerances: 10 % of μ, 5 % of μ0#, max(15 % of |k0|, 5 % of μ0# ε̇0) of k0 (Monte Carlo)."""
    tol = np.array([0.10 * spec.mu, 0.05 * spec.mu0, max(0.15 * abs(spec.k0), 0.05 * spec.tau0)])
    d = rng.multivariate_normal(np.zeros(3), ideal_covariance(spec, record, films_se), draws)
    return float(np.all(np.abs(d) <= tol, axis=1).mean())
