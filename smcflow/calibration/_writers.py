"""Writers reproducing testing-machine export layouts (used by ``synthetic``; internal).

Numbers are printed from values already rounded to 10 nm, 1 mN and 10 µs, so every layout holds
exactly the same record whatever its units and conventions.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

LAYOUTS = ("bluehill3", "bluehill_universal", "de_cp1252", "cz_cp1250", "shimadzu", "plain")


def _mm_int(x_m):
    """Displacement in units of 1e-5 mm as integers (exact decimal printing)."""
    return np.round(np.asarray(x_m) * 1e8).astype(np.int64)


def _fmt_fixed(ints, decimals):
    """Print integers scaled by 10^-decimals exactly."""
    neg = ints < 0
    a = np.abs(ints)
    q, r = np.divmod(a, 10 ** decimals)
    return [("-" if n else "") + f"{qq}.{rr:0{decimals}d}" for n, qq, rr in zip(neg, q, r)]


def _force_mN(F):
    return np.round(np.asarray(F) * 1e3).astype(np.int64)


def _time(t):
    return _fmt_fixed(np.round(np.asarray(t) * 1e5).astype(np.int64), 5)


def _thousands(s: str) -> str:
    """'14097.123' -> '14,097.123'."""
    sign = "-" if s.startswith("-") else ""
    s = s.lstrip("-")
    ip, _, fp = s.partition(".")
    groups = []
    while len(ip) > 3:
        groups.insert(0, ip[-3:])
        ip = ip[:-3]
    groups.insert(0, ip)
    return sign + ",".join(groups) + ("." + fp if fp else "")


def write(layout: str, path: Path, specimens: list, open_position: float) -> Path:
    """Write ``specimens`` = [(label, record dict, info dict), ...] in ``layout``; return the path."""
    path = Path(path)
    open_i = int(round(open_position * 1e8))
    if layout == "bluehill3":
        (label, r, info), = specimens
        ext = _fmt_fixed(_mm_int(r["reading"]) - open_i, 5)          # negative from the open position
        load = _fmt_fixed(-_force_mN(r["force"]), 6)                  # kN, compression negative
        lines = [f'"Sample : {info["material"]} squeeze flow {info["speed"]:g} mm/s"',
                 f'"Specimen label : {label}"',
                 '"Test date : 13/12/2026"',
                 '"Method : SMC_squeeze.im_comp"',
                 f'"Note : {info["note"]}"',
                 "",
                 '"Time","Extension","Load"',
                 '"(sec)","(mm)","(kN)"']
        lines += [f'"{a}","{b}","{c}"' for a, b, c in zip(_time(r["t"]), ext, load)]
        path.write_text("\r\n".join(lines) + "\r\n", encoding="ascii", errors="replace")
    elif layout == "bluehill_universal":
        (label, r, info), = specimens
        pos = _fmt_fixed(_mm_int(r["reading"]), 5)
        force = [_thousands(s) for s in _fmt_fixed(_force_mN(r["force"]), 3)]
        fmax = _thousands(_fmt_fixed(np.array([_force_mN(r["force"]).max()]), 3)[0])
        lines = [f'"Method : SMC squeeze {info["speed"]:g} mm per s"',
                 f'"Specimen label : {label}"',
                 f'"Material : {info["material"]}"',
                 f'"Note : {info["note"]}"',
                 "",
                 '"Results"',
                 '"Maximum Force (N)","Specimen label"',
                 f'"{fmax}","{label}"',
                 "",
                 '"Raw Data"',
                 '"Time (s)","Position (mm)","Force (N)"']
        lines += [f'"{a}","{b}","{c}"' for a, b, c in zip(_time(r["t"]), pos, force)]
        path.write_text("\r\n".join(lines) + "\r\n", encoding="utf-8")
    elif layout == "de_cp1252":
        (label, r, info), = specimens
        stroke = _fmt_fixed(open_i - _mm_int(r["reading"]), 5)        # Traversenweg from the open position
        last = _fmt_fixed(_force_mN(r["force"]), 6)                   # kN
        c = lambda s: s.replace(".", ",")
        lines = ["Prüfprotokoll;Fließpressversuch SMC",
                 f"Werkstoff;{info['material']}",
                 f"Probe;{label}",
                 "Prüfgeschwindigkeit;" + c(f"{info['speed']:g}") + " mm/s",
                 "Prüftemperatur;145 °C",
                 "Prüfer;Müller",
                 f"Hinweis;{info['note']}",
                 "",
                 "Zeit;Traversenweg;Last",
                 "s;mm;kN"]
        lines += [f"{c(a)};{c(b)};{c(d)}" for a, b, d in zip(_time(r["t"]), stroke, last)]
        path.write_bytes(("\r\n".join(lines) + "\r\n").encode("cp1252"))
    elif layout == "cz_cp1250":
        (label, r, info), = specimens
        gap = _fmt_fixed(_mm_int(r["reading"]), 5)
        sila = _fmt_fixed(_force_mN(r["force"]), 3)                   # N
        c = lambda s: s.replace(".", ",")
        lines = ["Zkušební protokol;Lisování SMC",
                 f"Materiál;{info['material']}",
                 f"Vzorek;{label}",
                 "Teplota;145 °C",
                 f"Poznámka;{info['note']} (syntetická data)",
                 "",
                 "Čas;Dráha;Síla",
                 "s;mm;N"]
        lines += [f"{c(a)};{c(b)};{c(d)}" for a, b, d in zip(_time(r["t"]), gap, sila)]
        path.write_bytes(("\r\n".join(lines) + "\r\n").encode("cp1250"))
    elif layout == "shimadzu":
        cols = []
        for label, r, info in specimens:
            stroke = _fmt_fixed(open_i - _mm_int(r["reading"]), 5)    # Stroke from the open position
            cols.append((label, _time(r["t"]), _fmt_fixed(_force_mN(r["force"]), 3), stroke))
        info = specimens[0][2]
        n = max(len(c[1]) for c in cols)
        lines = ['"Trapezium X","Text export"',
                 f'"Test name","{info["material"]} squeeze flow {info["speed"]:g} mm/s"',
                 '"Machine","AG-Xplus 100kN"',
                 f'"Note","{info["note"] if len(specimens) == 1 else "SYNTHETIC batch made by smcflow.calibration.synthetic from thesis Table " + info["table"] + "; not measurements"}"',
                 "",
                 ",".join(f'"{c[0]}","",""' for c in cols),
                 ",".join('"Time","Force","Stroke"' for _ in cols),
                 ",".join('"sec","N","mm"' for _ in cols)]
        for i in range(n):
            cells = []
            for _, tt, ff, ss in cols:
                cells += [tt[i], ff[i], ss[i]] if i < len(tt) else ["", "", ""]
            lines.append(",".join(cells))
        path.write_text("\r\n".join(lines) + "\r\n", encoding="utf-8")
    elif layout == "plain":
        (label, r, info), = specimens
        gap = _fmt_fixed(_mm_int(r["reading"]), 5)
        fk = _fmt_fixed(_force_mN(r["force"]), 6)
        lines = [f"# {info['note']}", "t_s,gap_mm,F_kN"]
        lines += [f"{a},{b},{c}" for a, b, c in zip(_time(r["t"]), gap, fk)]
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    else:
        raise ValueError(f"unknown layout {layout!r}; expected one of {LAYOUTS}")
    return path
