"""Readers of testing-machine exports: layouts, encodings, units, and clear errors."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smcflow.calibration import compliance_from_record, platen_gap, read_records
from smcflow.calibration.records import parse_column_mapping
from smcflow.calibration.samples_sheet import read_samples_sheet
from smcflow.errors import InputError

RECORDS = Path(str(resources.files("smcflow") / "data" / "records"))
FORMATS = RECORDS / "formats"
PLAIN = "time=t_s:s,displacement=gap_mm:mm,force=F_kN:kN"
LAYOUTS = {"bluehill3": ("bluehill-2/3", "utf-8", ",", ".", ("sec", "mm", "kN")),
           "bluehill_universal": ("bluehill-universal", "utf-8", ",", ".", ("s", "mm", "N")),
           "de_cp1252": ("localized", "cp1252", ";", ",", ("s", "mm", "kN")),
           "cz_cp1250": ("localized", "cp1250", ";", ",", ("s", "mm", "N")),
           "shimadzu": ("shimadzu-trapezium", "utf-8", ",", ".", ("sec", "N", "mm")),
           "plain": ("plain", "utf-8", ",", ".", ("s", "mm", "kN"))}


@pytest.fixture(scope="module")
def specimen35():
    out = {}
    for lay in LAYOUTS:
        (rec,) = read_records(FORMATS / f"35_{lay}.csv", columns=PLAIN)
        (comp,) = read_records(FORMATS / f"compliance_{lay}.csv", columns=PLAIN)
        out[lay] = (rec, comp)
    return out


@pytest.mark.parametrize("lay", sorted(LAYOUTS))
def test_layout_detection(specimen35, lay):
    rec, _ = specimen35[lay]
    layout, enc, delim, dec, units = LAYOUTS[lay]
    assert (rec.layout, rec.encoding, rec.delimiter, rec.decimal) == (layout, enc, delim, dec)
    if lay == "shimadzu":
        assert rec.units == ("sec", "mm", "N")          # (time, displacement, force) = Time, Stroke, Force
    else:
        assert rec.units == units
    assert rec.time[0] == 0.0 and np.all(np.diff(rec.time) > 0)


def test_every_layout_holds_the_same_record(specimen35):
    # SI conversion, decimal marks, thousands separators, stroke/extension/gap conventions and
    # compressive sign: after conversion to a platen gap, every layout gives the same numbers
    ref_rec, ref_comp = specimen35["plain"]
    F_ref = ref_rec.force
    gap_ref = platen_gap(ref_rec, F_ref, 0.150)
    for lay, (rec, comp) in specimen35.items():
        F = -rec.force if rec.force[np.argmax(np.abs(rec.force))] < 0 else rec.force
        np.testing.assert_allclose(rec.time, ref_rec.time, rtol=0, atol=1e-12)
        np.testing.assert_allclose(F, F_ref, rtol=0, atol=1e-9)                       # N
        np.testing.assert_allclose(platen_gap(rec, F, 0.150), gap_ref, rtol=0, atol=1e-13)  # m
        c, c_ref = compliance_from_record(comp), compliance_from_record(ref_comp)
        np.testing.assert_allclose(c.deflection, c_ref.deflection, rtol=0, atol=1e-13)


def test_gap_kinds(specimen35):
    kinds = {"bluehill3": "extension", "bluehill_universal": "gap", "de_cp1252": "stroke",
             "cz_cp1250": "gap", "shimadzu": "stroke", "plain": "gap"}
    for lay, kind in kinds.items():
        rec, _ = specimen35[lay]
        F = np.abs(rec.force)
        if kind != "gap":
            with pytest.raises(InputError, match="--open-position"):
                platen_gap(rec, F, None)
        g = platen_gap(rec, F, 0.150, kind=kind)
        np.testing.assert_allclose(g, platen_gap(rec, F, 0.150), atol=0)


def test_shimadzu_batch_names():
    recs = read_records(RECORDS / "CF-SMC-50_0.5mm_s" / "batch.csv")
    assert [r.name for r in recs] == ["39", "40", "41", "42", "43", "44", "45"]
    assert len({len(r.time) for r in recs}) > 1                  # uneven specimen lengths


def test_compliance_matches_machine():
    # the measured δ(F) of the synthetic compliance record vs the machine's law, within 5 µm (0.3 % of the smallest flow gap)
    from smcflow.calibration.synthetic import Machine
    (c,) = read_records(FORMATS / "compliance_bluehill3.csv")
    comp = compliance_from_record(c)
    F = np.linspace(0, 85e3, 50)
    err = comp.deflection_at(F) - Machine().deflection(F)
    assert np.max(np.abs(err)) < 5e-6


def test_sample_sheet(tmp_path):
    sheet = read_samples_sheet(RECORDS / "samples.csv")
    assert sheet["35"].mass == pytest.approx(1860 * np.pi * 0.05086 ** 2 * 6.53e-3, rel=1e-4)
    assert sheet["35"].density == 1860.0
    p = tmp_path / "s.csv"
    p.write_text("Probe;Masse [kg];Dichte [g/cm3]\nA;0,0957;1,86\n", encoding="cp1252")
    with pytest.raises(InputError, match="name column"):
        read_samples_sheet(p)
    p.write_text("name;mass [kg];density [g/cm3]\nA;0,0957;1,86\n")
    s = read_samples_sheet(p)
    assert s["A"].mass == pytest.approx(0.0957) and s["A"].density == pytest.approx(1860.0)
    p.write_text("name,mass (g)\nA,95.7\nB,-3\n")
    with pytest.raises(InputError, match=r"line 3, column 'mass \(g\)': the mass: expected a positive value"):
        read_samples_sheet(p)
    p.write_text("name,mass (g)\nA,abc\n")
    with pytest.raises(InputError, match="line 2.*not a number"):
        read_samples_sheet(p)
    # the one unit rule: a bare header is SI, a cell may carry its own unit, every value range-checked
    p.write_text("name,mass,density\nA,95.7g,1.86g/cm3\nB,0.0957,1860\n")
    s = read_samples_sheet(p)
    assert s["A"].mass == pytest.approx(0.0957) and s["A"].density == pytest.approx(1860.0)
    assert s["B"].mass == pytest.approx(0.0957) and s["B"].density == pytest.approx(1860.0)
    p.write_text("name,mass\nA,95.7\n")
    with pytest.raises(InputError, match=r"line 2, column 'mass'.*95.7 looks like grams: write 0.0957 or 95.7g"):
        read_samples_sheet(p)
    p.write_text("name,mass (g),density\nA,95.7,1.86\n")
    with pytest.raises(InputError, match=r"line 2, column 'density'.*looks like g/cm³"):
        read_samples_sheet(p)


def _write(tmp_path, text, name="r.csv", enc="utf-8"):
    p = tmp_path / name
    p.write_bytes(text.encode(enc))
    return p


def _rows(n=20, bad=None):
    rows = []
    for i in range(n):
        t = f"{0.1 * i:.2f}"
        if bad == "time" and i == 7:
            t = "0.55"
        cell = "x1" if bad == "cell" and i == 5 else f"{10 - 0.1 * i:.3f}"
        rows.append(f"{t},{cell},{i * 0.5:.3f}")
    return rows


def test_reader_errors(tmp_path):
    with pytest.raises(InputError, match="empty"):
        read_records(_write(tmp_path, "  \n\n"))
    with pytest.raises(InputError, match="file not found"):
        read_records(tmp_path / "missing.csv")
    with pytest.raises(InputError, match="no header row with time, displacement and force"):
        read_records(_write(tmp_path, "a,b,c\n" + "\n".join(_rows())))
    with pytest.raises(InputError, match=r"line 8, column 'Extension': 'x1' is not a number"):
        read_records(_write(tmp_path, "Time,Extension,Load\n(s),(mm),(N)\n" + "\n".join(_rows(bad="cell"))))
    with pytest.raises(InputError, match=r"line 10, column 'Time': time 0.55 s is not after the previous 0.6 s"):
        read_records(_write(tmp_path, "Time,Extension,Load\n(s),(mm),(N)\n" + "\n".join(_rows(bad="time"))))
    with pytest.raises(InputError, match="no unit found for the time"):
        read_records(_write(tmp_path, "Time,Extension,Load\n" + "\n".join(_rows())))
    with pytest.raises(InputError, match="unknown force unit 'tons'"):
        read_records(_write(tmp_path, "Time (s),Gap (mm),Force (tons)\n" + "\n".join(_rows())))
    with pytest.raises(InputError, match="no header row holds the mapped columns"):
        read_records(_write(tmp_path, "a,b,c\n" + "\n".join(_rows())), columns="time=t:s,displacement=d:mm,force=f:N")
    with pytest.raises(InputError, match="missing force"):
        parse_column_mapping("time=t,displacement=d")


def test_localized_thousands_and_inline_units(tmp_path):
    # ';' delimiter, decimal comma and '.' thousands grouping, units in brackets, cp1252
    body = "\n".join(f"{0.5 * i:.1f};{150 - i:.3f};{1234.5 + i:.1f}".replace(".", ",") for i in range(20))
    body = body.replace("1234,", "1.234,")
    p = _write(tmp_path, "Prüfer;Müller\nZeit [s];Standardweg [mm];Standardkraft [N]\n" + body, enc="cp1252")
    (r,) = read_records(p)
    assert r.encoding == "cp1252" and r.decimal == ","
    np.testing.assert_allclose(r.force[:2], [1234.5, 1235.5])
    np.testing.assert_allclose(r.displacement[:2], [0.150, 0.149])



@settings(max_examples=25, deadline=None)
@given(layout=st.sampled_from(["bluehill3", "bluehill_universal", "de_cp1252", "cz_cp1250", "shimadzu",
                               "plain"]),
       n=st.integers(12, 60), seed=st.integers(0, 2 ** 31 - 1))
def test_round_trip_any_layout(tmp_path_factory, layout, n, seed):
    # any record written in any layout reads back to the same SI numbers (10 nm, 1 mN, 10 µs grid)
    from smcflow.calibration import _writers
    rng = np.random.default_rng(seed)
    t = np.round(np.cumsum(rng.uniform(0.001, 0.05, n)), 5)
    reading = np.round(rng.uniform(1e-3, 0.149, n) * 1e8) / 1e8
    force = np.round(rng.uniform(-50.0, 9e4, n), 3)
    info = {"material": "X", "label": "1", "speed": 0.5, "table": "-", "note": "SYNTHETIC"}
    p = _writers.write(layout, tmp_path_factory.mktemp("rt") / "r.csv",
                       [("1", {"t": t, "reading": reading, "force": force}, info)], 0.150)
    (r,) = read_records(p, columns=PLAIN)
    F = -r.force if layout == "bluehill3" else r.force
    kind = {"bluehill3": "extension", "de_cp1252": "stroke", "shimadzu": "stroke"}.get(layout, "gap")
    np.testing.assert_allclose(r.time, t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(F, force, rtol=0, atol=1e-9)
    np.testing.assert_allclose(platen_gap(r, F, 0.150, kind=kind), reading, rtol=0, atol=1e-13)
