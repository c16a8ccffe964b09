"""Synthetic squeeze-test records from the thesis's fitted parameters (Tables 4.2–4.6).

**Everything written here is synthetic**: the force follows the visco-friction model (4.12) with
the evolution law (docs/model.md; (4.13) at constant speed) along the record's own speed, with
each specimen's μ, μ0#, k0, h0, R0 from Tables 4.2–4.6, on a machine whose behaviour follows
the thesis protocol (§4.3.4): approach at 15 mm/s from the 150 mm open position, deceleration
to the test speed at 9 mm, closing speed slightly below the command and falling at the end
(Fig. 4.11), compaction P0–P2 (a symmetric force-rate peak, §4.3.5.1), flow to 1.8 mm (or
90 kN), hold with creep and cure drop, slow opening. The load train deflects by
δ(F) = c F + s (1 − e^(−F/F_s)), protective films add to the gap, force and encoder noise
are white. The records are written exactly as instruments export them (see ``_writers``).

Run ``python -m smcflow.calibration.synthetic --out DIR`` to rebuild the example records
shipped in ``smcflow/data/records``.
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.special import ndtr

from smcflow.calibration import _writers
from smcflow.errors import InputError
from smcflow.rheology.squeeze import squeeze_stress_evolved

__all__ = ["SampleParams", "Series", "Machine", "SERIES", "flow_phase", "raw_record",
           "compliance_record", "write_example_records", "sample_mass", "main"]


@dataclass(frozen=True)
class SampleParams:
    """One specimen of Tables 4.2–4.6, SI: μ (Pa·s), μ0# (Pa·s), k0 (Pa), h0 (m), R0 (m)."""

    label: str
    mu: float
    mu0: float
    k0: float
    h0: float
    R0: float


@dataclass(frozen=True)
class Series:
    """A test series (one table): material, closing speed and specimens, SI units."""

    key: str
    material: str
    table: str
    speed: float
    density: float
    fiber_length: float
    bundle_width: float
    bundle_thickness: float
    fiber_fraction: float
    samples: tuple
    means: tuple = ()      # table means (μ, μ0#, k0, h0, R0), SI
    rel_spread: tuple = ()  # table relative errors of the same


def _series(key, material, table, speed_mm_s, density, lf_mm, wb_mm, eb_mm, phif, rows, means, rel):
    samples = tuple(SampleParams(str(lab), mu, mu0 * 1e6, k0 * 1e3, h0 * 1e-3, R0 * 1e-3)
                    for lab, mu, mu0, k0, h0, R0 in rows)
    m = (means[0], means[1] * 1e6, means[2] * 1e3, means[3] * 1e-3, means[4] * 1e-3)
    return Series(key, material, table, speed_mm_s * 1e-3, density, lf_mm * 1e-3, wb_mm * 1e-3,
                  eb_mm * 1e-3, phif, samples, m, rel)


#: Tables 4.2–4.6 of the thesis: (label, μ Pa·s, μ0# MPa·s, k0 kPa, h0 mm, R0 mm); materials §4.3.2
SERIES = {s.key: s for s in (
    _series("LF-SMC-30_0.5mm_s", "LF-SMC-30", "4.2", 0.5, 1860.0, 50, 1, 0.1, 0.30,
            [(30, 1527, 18.9, 1203, 6.19, 51.42), (35, 1374, 21.9, 1253, 6.53, 50.86),
             (36, 1065, 24.0, 1362, 6.46, 51.07), (37, 989, 19.5, 1305, 6.21, 51.66),
             (38, 1581, 21.1, 1359, 6.42, 51.33)],
            (1310, 21.7, 1300, 6.4, 51.3), (0.20, 0.11, 0.05, 0.03, 0.005)),
    # CF-SMC-50: §4.3.2 suggests 25 mm fibres (a 100 mm sample = four fibre lengths), but Tables
    # 4.8-4.9 are reproduced only with l_f = 50 mm: C0 − k0/(η0K) = φ − 1/(αr) is 0.62-0.70 there,
    # i.e. r ≈ 7.9 = (π/4)·50/5. We follow the tables.
    _series("CF-SMC-50_0.5mm_s", "CF-SMC-50", "4.3", 0.5, 1350.0, 50, 5, 0.5, 0.50,
            [(39, 178, 1.48, 101, 4.45, 51.44), (40, 163, 1.24, 55, 4.43, 52.08),
             (41, 186, 1.55, 97, 4.63, 50.73), (42, 257, 1.83, 165, 4.25, 52.38),
             (43, 166, 1.11, 62, 4.42, 51.46), (44, 175, 1.46, 95, 4.25, 52.4),
             (45, 147, 1.60, 74, 4.68, 50.19)],
            (182, 1.5, 93, 4.4, 51.5), (0.19, 0.13, 0.40, 0.05, 0.02)),
    _series("CF-SMC-50_1mm_s", "CF-SMC-50", "4.4", 1.0, 1350.0, 50, 5, 0.5, 0.50,
            [(46, 120, 1.16, -147, 4.30, 52.16), (47, 96, 1.45, -150, 4.14, 52.87),
             (48, 124, 1.46, -113, 4.41, 51.79), (49, 98, 0.99, -102, 4.25, 52.34)],
            (110, 1.3, -130, 4.3, 52.3), (0.13, 0.15, 0.15, 0.02, 0.01)),
    _series("HP-SMC-26_0.5mm_s", "HP-SMC-26", "4.5", 0.5, 1810.0, 25, 1, 0.1, 0.26,
            [(50, 169, 7.29, 531, 5.64, 50.79), (51, 181, 8.33, 772, 4.98, 51.93),
             (52, 140, 10.57, 746, 5.76, 50.96)],
            (163, 8.7, 680, 5.5, 51.2), (0.12, 0.20, 0.20, 0.07, 0.01)),
    _series("HP-SMC-26_1mm_s", "HP-SMC-26", "4.6", 1.0, 1810.0, 25, 1, 0.1, 0.26,
            [(53, 29.7, 7.2, 566, 4.85, 52.37), (54, 27.1, 8.0, 659, 4.84, 52.03),
             (55, 29.5, 10.5, 569, 5.61, 51.15), (56, 20.4, 6.0, 564, 4.50, 56.49)],
            (27, 7.9, 590, 5.0, 53.0), (0.15, 0.24, 0.08, 0.10, 0.05)),
)}


@dataclass(frozen=True)
class Machine:
    """Testing machine and protocol of the synthetic records (thesis §4.3.4), SI units."""

    open_position: float = 0.150
    approach_speed: float = 15e-3
    slow_down_from: float = 11e-3
    test_from: float = 9e-3
    final_gap: float = 1.8e-3
    max_force: float = 90e3
    rate: float = 50.0
    compliance_linear: float = 6e-9       # m/N
    compliance_seating: float = 4e-5      # m
    seating_force: float = 1.5e3          # N
    films: float = 0.1e-3                 # m, both films
    force_noise: float = 5.0              # N
    displacement_noise: float = 1e-6      # m
    compaction_width: float = 0.3e-3      # m of gap per standard deviation of the force-rate peak
    hold: float = 20.0                    # s

    def deflection(self, F):
        """Load-train deflection δ(F), m."""
        F = np.maximum(np.asarray(F, float), 0.0)
        return self.compliance_linear * F + self.compliance_seating * (1.0 - np.exp(-F / self.seating_force))


def sample_mass(p: SampleParams, density: float) -> float:
    """Mass (kg) of a cylindrical charge of radius R0 and thickness h0, inverse of Eq. (4.6)."""
    return density * np.pi * p.R0 ** 2 * p.h0


def _stress(p: SampleParams, h, eps_dot, eps_dot0):
    """Σ (4.12) with the evolution law along the given strain rate ((4.13) at constant speed), and R."""
    R = p.R0 * np.sqrt(p.h0 / h)
    return squeeze_stress_evolved(p.mu, p.mu0, p.k0, R, h, eps_dot, np.log(p.h0 / h), eps_dot0), R


def flow_phase(p: SampleParams, speed: float, h_end: float = 1.8e-3, n: int = 1500,
               speed_drop: float = 0.06) -> dict:
    """Noise-free flow phase P2–P3 of the model (4.12) with the evolution law for one specimen.

    The closing speed is v(h) = speed·(1 − speed_drop·x²), x the fraction of the flow stroke
    done (Fig. 4.11), integrated exactly for h(t).

    Returns
    -------
    dict
        ``t`` (s), ``h`` (m), ``v`` (m/s), ``eps_dot`` (1/s), ``stress`` (Pa), ``force`` (N).
    """
    hs = np.linspace(p.h0, h_end, n)
    L = p.h0 - h_end
    x = (p.h0 - hs) / L
    v = speed * (1.0 - speed_drop * x ** 2)
    # t(h) = ∫ dh / v(h), closed form of ∫ dx L/(speed (1 − a x²))
    a = np.sqrt(speed_drop)
    t = L / speed * np.arctanh(a * x) / a if speed_drop > 0 else L * x / speed
    e = v / hs
    s, R = _stress(p, hs, e, e[0])
    return {"t": t, "h": hs, "v": v, "eps_dot": e, "stress": s, "force": s * np.pi * R ** 2}


def _speed_profile(h, speed, m: Machine, h_end):
    """Closing speed as a function of the gap for the whole protocol."""
    v = np.where(h > m.slow_down_from, m.approach_speed, 0.0)
    ramp = (h - m.test_from) / (m.slow_down_from - m.test_from)
    v = np.where((h <= m.slow_down_from) & (h > m.test_from),
                 speed + (m.approach_speed - speed) * np.clip(ramp, 0, 1) ** 2, v)
    x = np.clip((m.test_from - h) / (m.test_from - h_end), 0.0, 1.0)
    return np.where(h <= m.test_from, speed * (0.985 - 0.06 * x ** 2), v)


@lru_cache(maxsize=32)
def _close(speed, m: Machine, h_end):
    """Time grid and true gap from the open position to h_end (RK4 on the gap; cached)."""
    dt = 1.0 / m.rate
    ts, hs = [0.0], [m.open_position]
    h, t, sub = m.open_position, 0.0, 8
    f = lambda hh: -float(_speed_profile(np.array(hh), speed, m, h_end))
    while h > h_end:
        hh = h
        for _ in range(sub):
            k = dt / sub
            k1 = f(hh); k2 = f(hh + 0.5 * k * k1); k3 = f(hh + 0.5 * k * k2); k4 = f(hh + k * k3)
            hh = hh + k * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
        t += dt
        if hh <= h_end:
            break
        h = hh
        ts.append(t)
        hs.append(h)
    ts, hs = np.array(ts), np.array(hs)
    ts.flags.writeable = False
    hs.flags.writeable = False
    return ts, hs


def raw_record(series: Series, p: SampleParams, rng: np.random.Generator,
               machine: Machine | None = None) -> dict:
    """A full raw squeeze-test record of one specimen: approach, compaction, flow, hold, opening.

    Returns
    -------
    dict
        ``t`` (s), ``reading`` (crosshead gap reading, m: true gap + films − δ(F) + noise),
        ``force`` (N, compression positive, with noise), ``truth`` (dict with the noise-free
        thickness, force and the time of P2).
    """
    m = machine or Machine()
    v_cmd = series.speed
    t, h = _close(v_cmd, m, m.final_gap)
    v = -np.gradient(h, t)
    v_true = _speed_profile(h, v_cmd, m, m.final_gap)
    if not (h[0] > p.h0 > h[-1]):
        raise InputError(f"specimen {p.label}: h0 = {p.h0} m outside the closing range")
    i2 = int(np.searchsorted(-h, -p.h0))          # first sample at or below h0
    t2 = t[i2 - 1] + (t[i2] - t[i2 - 1]) * (h[i2 - 1] - p.h0) / (h[i2 - 1] - h[i2])
    v0 = float(_speed_profile(np.array(p.h0), v_cmd, m, m.final_gap))
    e0 = v0 / p.h0
    F = np.zeros_like(t)
    flow = t >= t2
    sig, R = _stress(p, h[flow], v_true[flow] / h[flow], e0)
    F[flow] = sig * np.pi * R ** 2
    # stop the compression at the force limit
    over = np.nonzero(F > 0.98 * m.max_force)[0]
    i3 = int(over[0]) if over.size else len(t) - 1
    t, h, F = t[:i3 + 1], h[:i3 + 1], F[:i3 + 1]
    F2 = float(_stress(p, np.array(p.h0), e0, e0)[0] * np.pi * p.R0 ** 2)
    s = m.compaction_width / v0
    delta = s * np.sqrt(2.0 * np.log(10.0))
    t1 = t2 - delta
    comp = t < t2
    F[comp] = F2 * ndtr((t[comp] - t1) / s) / ndtr(delta / s)
    F[comp & (t < t1 - 6 * s)] = 0.0
    # hold (creep, cure drop), slow opening to 2 mm, return
    t3, F3, h3 = t[-1], F[-1], h[-1]
    dt = 1.0 / m.rate
    hold = m.hold * (1.0 + 0.15 * rng.random())          # operators do not open at the same second
    th = t3 + dt * np.arange(1, int(hold * m.rate) + 1)
    tau = th - t3
    Fh = F3 * (0.35 + 0.65 * np.exp(-tau / 2.0)) * (1.0 - 0.45 / (1.0 + np.exp(-(tau - 0.6 * hold) / 0.8)))
    hh = np.full_like(th, h3)
    topen = th[-1] + dt * np.arange(1, int((2e-3 - h3) / 0.02e-3 * m.rate) + 1)
    ho = h3 + 0.02e-3 * (topen - th[-1])
    Fo = Fh[-1] * np.exp(-(topen - th[-1]) / 0.4)
    tret = topen[-1] + dt * np.arange(1, int(2.0 * m.rate) + 1)
    hr = ho[-1] + 5e-3 * (tret - topen[-1])
    Fr = np.zeros_like(tret)
    T = np.concatenate([t, th, topen, tret])
    H = np.concatenate([h, hh, ho, hr])
    Ft = np.concatenate([F, Fh, Fo, Fr])
    Fm = Ft + m.force_noise * rng.standard_normal(T.size)
    reading = H + m.films - m.deflection(Ft) + m.displacement_noise * rng.standard_normal(T.size)
    return {"t": T, "reading": reading, "force": Fm,
            "truth": {"h": H, "force": Ft, "t2": t2, "t3": t3, "eps_dot0": e0, "speed0": v0}}


def compliance_record(rng: np.random.Generator, machine: Machine | None = None,
                      speed: float = 0.5e-3) -> dict:
    """Platens closing on no sample: reading = −δ(F) past contact, up to the force limit."""
    m = machine or Machine()
    dt = 1.0 / m.rate
    c = [m.open_position]
    while c[-1] > 1e-3:                                   # approach
        c.append(c[-1] - m.approach_speed * dt)
    Fg = np.linspace(0.0, m.max_force, 4001)
    dg = m.deflection(Fg)
    while c[-1] > -dg[-1]:                                # closing on the machine itself
        c.append(c[-1] - speed * dt)
    while c[-1] < 2e-3:                                   # unloading and opening
        c.append(c[-1] + 1e-3 * dt)
    c = np.array(c)
    F = np.interp(np.maximum(-c, 0.0), dg, Fg)
    t = dt * np.arange(c.size)
    return {"t": t, "reading": c + m.displacement_noise * rng.standard_normal(c.size),
            "force": F + m.force_noise * rng.standard_normal(c.size)}


def _quantize(rec: dict) -> dict:
    """Round to what the writers print (10 nm, 1 mN, 10 µs) so every layout holds the same numbers."""
    return {"t": np.round(rec["t"], 5), "reading": np.round(rec["reading"] * 1e8) / 1e8,
            "force": np.round(rec["force"], 3)}


NOTE = ("SYNTHETIC record made by smcflow.calibration.synthetic from the fitted parameters of "
        "thesis Table {table} ({material}, {speed:g} mm/s, specimen {label}); not a measurement")


def write_example_records(out: str | Path, seed: int = 20261213, machine: Machine | None = None) -> list[Path]:
    """Write the example record set (all layouts), the mass sheet and a README; return the files.

    Layout per series: LF-SMC-30 in Instron Bluehill 2/3, CF-SMC-50 0.5 mm/s as one Shimadzu
    Trapezium X batch, CF-SMC-50 1 mm/s in Bluehill Universal, HP-SMC-26 0.5 mm/s as German
    cp1252 exports, HP-SMC-26 1 mm/s as Czech cp1250 exports; ``formats/`` holds specimen 35
    (and its compliance record) in every layout, including plain CSV.
    """
    m = machine or Machine()
    out = Path(out)
    rng = np.random.default_rng(seed)
    written = []
    layouts = {"LF-SMC-30_0.5mm_s": "bluehill3", "CF-SMC-50_0.5mm_s": "shimadzu",
               "CF-SMC-50_1mm_s": "bluehill_universal", "HP-SMC-26_0.5mm_s": "de_cp1252",
               "HP-SMC-26_1mm_s": "cz_cp1250"}
    sheet = []
    for key, layout in layouts.items():
        s = SERIES[key]
        d = out / key
        d.mkdir(parents=True, exist_ok=True)
        comp = _quantize(compliance_record(rng, m, s.speed))
        meta = {"material": s.material, "label": "compliance", "speed": s.speed * 1e3, "table": s.table,
                "note": f"SYNTHETIC compliance record (platens closed on no sample) made by "
                        f"smcflow.calibration.synthetic; not a measurement"}
        recs = []
        for p in s.samples:
            r = _quantize(raw_record(s, p, rng, m))
            info = {"material": s.material, "label": p.label, "speed": s.speed * 1e3, "table": s.table,
                    "note": NOTE.format(table=s.table, material=s.material, speed=s.speed * 1e3,
                                        label=p.label)}
            recs.append((p.label, r, info))
            sheet.append((p.label, sample_mass(p, s.density) * 1e3, s.density))
        if layout == "shimadzu":
            written.append(_writers.write("shimadzu", d / "batch.csv", recs, m.open_position))
            written.append(_writers.write("shimadzu", d / "compliance.csv", [("compliance", comp, meta)],
                                          m.open_position))
        else:
            for label, r, info in recs:
                written.append(_writers.write(layout, d / f"{label}.csv", [(label, r, info)], m.open_position))
            written.append(_writers.write(layout, d / "compliance.csv", [("compliance", comp, meta)],
                                          m.open_position))
    # every layout for specimen 35 (same numbers), and its compliance record
    s = SERIES["LF-SMC-30_0.5mm_s"]
    p = next(q for q in s.samples if q.label == "35")
    r = _quantize(raw_record(s, p, np.random.default_rng(seed + 35), m))
    comp = _quantize(compliance_record(np.random.default_rng(seed + 1), m, s.speed))
    info = {"material": s.material, "label": "35", "speed": 0.5, "table": s.table,
            "note": NOTE.format(table=s.table, material=s.material, speed=0.5, label="35")}
    cinfo = dict(info, label="compliance", note="SYNTHETIC compliance record (platens closed on no sample)")
    d = out / "formats"
    d.mkdir(parents=True, exist_ok=True)
    for layout in _writers.LAYOUTS:
        written.append(_writers.write(layout, d / f"35_{layout}.csv", [("35", r, info)], m.open_position))
        if layout == "plain":          # a plain file carries no specimen name: list it by file stem
            sheet.append((f"35_{layout}", sample_mass(p, s.density) * 1e3, s.density))
        written.append(_writers.write(layout, d / f"compliance_{layout}.csv", [("compliance", comp, cinfo)],
                                      m.open_position))
    sheet_path = out / "samples.csv"
    with open(sheet_path, "w", encoding="utf-8", newline="\n") as f:
        f.write("name,mass (g),density (kg/m3)\n")
        for label, g, rho in sheet:
            f.write(f"{label},{g:.3f},{rho:.0f}\n")
    written.append(sheet_path)
    readme = out / "README.txt"
    readme.write_text(
        "SYNTHETIC squeeze-flow records - not measurements.\n\n"
        "Made by `python -m smcflow.calibration.synthetic --out <dir>` from the fitted parameters of\n"
        "the thesis's Tables 4.2-4.6 (mu, mu0#, k0, h0, R0 of each specimen), with the protocol of its\n"
        "section 4.3.4, a load-train compliance, 0.1 mm of films, 5 N force noise and 1 um encoder noise.\n"
        "Each folder is one test series written as a given instrument exports it:\n"
        "  LF-SMC-30_0.5mm_s   Instron Bluehill 2/3 (names row + units row (sec),(mm),(kN); Extension\n"
        "                      negative from the 150 mm open position; compressive Load negative)\n"
        "  CF-SMC-50_0.5mm_s   Shimadzu Trapezium X batch (Time/Force/Stroke triplets, units row)\n"
        "  CF-SMC-50_1mm_s     Instron Bluehill Universal (units inline, platen gap 'Position (mm)')\n"
        "  HP-SMC-26_0.5mm_s   German localized export, cp1252, ';' and decimal comma (Zeit;Traversenweg;Last)\n"
        "  HP-SMC-26_1mm_s     Czech localized export, cp1250, ';' and decimal comma (Cas;Draha;Sila, gap)\n"
        "  formats/            specimen 35 and its compliance record in every layout (same numbers),\n"
        "                      including plain CSV (t_s,gap_mm,F_kN: needs a column mapping)\n"
        "samples.csv maps each specimen to its mass (g) and density (kg/m3).\n"
        "Calibrate e.g.: smcflow calibrate LF-SMC-30_0.5mm_s/3*.csv --samples samples.csv --films 0.1mm \\\n"
        "                 --compliance LF-SMC-30_0.5mm_s/compliance.csv --open-position 150mm --json out.json\n",
        encoding="utf-8")
    written.append(readme)
    return written


def main(argv: list[str] | None = None) -> int:
    """``python -m smcflow.calibration.synthetic --out DIR [--seed N]``."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "data" / "records"))
    ap.add_argument("--seed", type=int, default=20261213)
    a = ap.parse_args(argv)
    files = write_example_records(a.out, a.seed)
    print(f"wrote {len(files)} files to {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
