"""Record exports of real machine families (our own fixtures), units, marks, encodings, kinds,
the samples-sheet match and ``smcflow records`` (issue 14)."""
from __future__ import annotations

import json
import subprocess
import sys
import unicodedata
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from smcflow.calibration import _sniff
from smcflow.calibration.column_names import name_table, normalize_name
from smcflow.calibration.displacement_kinds import KINDS, compressive, decide_kind, to_platen_gap
from smcflow.calibration.records import read_records
from smcflow.calibration.samples_sheet import SampleInfo, match_sample, read_samples_sheet
from smcflow.calibration.squeeze_test import platen_gap
from smcflow.calibration.text_encoding import decode
from smcflow.calibration.units import UNITS, lookup_unit, to_si_factor
from smcflow.errors import InputError

DATA = Path(__file__).parent / "data" / "records"
ROOT = Path(__file__).parents[1]

# the curve every fixture holds (make_fixtures.py): t = 0.1 i s, 0.125 i mm, 12.5 i² N
I = np.arange(30)
T, D, F = I / 10, 0.125e-3 * I, 12.5 * I ** 2.0

# file -> format, encoding, (time, displacement, force) names, units, kind, displacement and force sign, name
FIXTURES = {
    "bluehill2_lab.csv": ("bluehill-2/3", "utf-8", ("Time", "Extension", "Load"), ("sec", "mm", "N"),
                          "extension", -1, -1, "bluehill2_lab"),
    "bluehill_flex_quoted.csv": ("bluehill-2/3", "utf-8", ("Time", "Extension", "Load"), ("s", "mm", "N"),
                                 "stroke", 1, 1, "7B"),
    "bluehill_universal_results.csv": ("bluehill-universal", "utf-8", ("Time", "Displacement", "Force"),
                                       ("s", "mm", "kN"), "stroke", 1, 1, "bluehill_universal_results"),
    "polish_cp1250.csv": ("bluehill-2/3", "cp1250", ("Godzina", "Przemieszczenie", "Obciążenie"),
                          ("s", "mm", "N"), "stroke", 1, 1, "PŁ-13"),
    "instron_longnames.csv": ("bluehill-universal", "utf-8",
                              ("Time measurement (s)", "Extension (mm)", "Primary load measurement (N)"),
                              ("s", "mm", "N"), "extension", -1, -1, "instron_longnames"),
    "mts793.dat": ("mts-793", "cp1252", ("Laufzeit", "Ch 1 Weg", "Ch 1 Kraft"), ("s", "mm", "kN"),
                   "extension", -1, -1, "SMC Würfel 3"),
    "mts_testsuite.csv": ("mts-testsuite", "utf-8-sig", ("Time", "Crosshead", "Load"), ("sec", "mm", "N"),
                          "stroke", 1, 1, "mts_testsuite"),
    "trapezium_sjis.csv": ("shimadzu-trapezium", "cp932", ("時間", "ｽﾄﾛｰｸ", "試験力"), ("sec", "mm", "N"),
                           "stroke", 1, 1, "1- 1"),
    "italian_cp1252.csv": ("localized", "cp1252", ("Tempo", "Corsa", "Carico"), ("s", "mm", "kN"),
                           "stroke", 1, 1, "IT-4"),
    "chinese_gbk.csv": ("localized", "gbk", ("时间（s）", "位移（mm）", "载荷（kN）"), ("s", "mm", "kN"),
                        "stroke", 1, 1, "CN-2"),
    "quoted_decimal_comma.csv": ("localized", "utf-8", ("Time", "Extension", "Load"), ("s", "mm", "N"),
                                 "stroke", 1, 1, "quoted_decimal_comma"),
    "curve.xlsx": ("excel-xlsx", "xlsx", ("Time", "Extension", "Load"), ("s", "mm", "N"), "extension",
                   -1, -1, "X-5"),
}


def _same(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("fname", sorted(FIXTURES))
def test_fixture_layouts(fname):
    fmt, enc, cols, units, kind, ds, fs, name = FIXTURES[fname]
    (r,) = read_records(DATA / fname)
    assert (r.layout, r.encoding, r.columns, r.units, r.kind, r.name) == (fmt, enc, cols, units, kind, name)
    _same(r.time, T)
    _same(r.displacement, ds * D)
    _same(r.force, fs * F)


def test_bluehill2_duplicate_first_time_and_results_block():
    (r,) = read_records(DATA / "bluehill2_lab.csv")
    assert r.first_line == 12 and "line 11 was dropped" in r.notes[0]
    # the file's own results line: Maximum Load (compression negative)
    assert float(r.metadata["Maximum Load"]) == pytest.approx(r.force.min(), rel=1e-12)


def test_universal_results_block_matches_curve():
    (r,) = read_records(DATA / "bluehill_universal_results.csv")
    assert r.force.max() == pytest.approx(10512.5, rel=1e-12)          # "Maximum Force (N)" of Results Table 1


def test_mts793_second_block_reported():
    (r,) = read_records(DATA / "mts793.dat")
    assert r.decimal == "," and r.delimiter == "\t" and len(r.time) == 30
    assert "line 43" in r.notes[0] and "not part of the curve" in r.notes[0]


def test_zwick_needs_units_and_reports_alternatives():
    with pytest.raises(InputError) as e:
        read_records(DATA / "zwick_testxpert.CSV")
    msg = str(e.value)
    assert "zwick_testxpert.CSV: line 8, column 'Zeit': no unit found" in msg
    assert "--columns time=Zeit:UNIT,displacement=Traversenweg:UNIT,force=Standardkraft:UNIT" in msg
    assert "'Prüfzeit'" in msg and "'Verformung'" in msg
    (r,) = read_records(DATA / "zwick_testxpert.CSV", columns="time=:s,displacement=:mm,force=:N")
    assert r.columns == ("Zeit", "Traversenweg", "Standardkraft") and r.layout == "zwick-testxpert"
    assert r.alternatives == (("time", "Prüfzeit"), ("displacement", "Verformung"))
    assert r.encoding == "cp1252" and r.label == "SMC_Ref_7" and r.name == "SMC_Ref_7"
    _same(r.time, T + 20)
    _same(r.displacement, D)
    _same(r.force, F)


def test_shimadzu_side_by_side_uneven_second_force():
    recs = read_records(DATA / "shimadzu_batch_uneven.csv")
    assert [r.name for r in recs] == ["S1", "S2"] and [len(r.time) for r in recs] == [30, 20]
    for r, k, n in zip(recs, (1, 2), (30, 20)):
        assert r.columns == ("Time", "Stroke", "Force") and r.units == ("sec", "mm", "N")
        assert r.alternatives == (("force", "Force"),)             # the kgf column, not chosen
        _same(r.time, T[:n])
        _same(r.force, k * F[:n])


# every refusal: the file, where, what was found and what to do
REFUSALS = {
    "ambiguous_grouping.csv": r"ambiguous_grouping\.csv: line 3, column 'Zeit': '1,000' could be 1\.000 .* or 1000 "
                              r".*re-export",
    "mixed_marks.csv": r"mixed_marks\.csv: the decimal mark is ambiguous: line 4, column 'Zeit' reads '0\.10' .* "
                       r"line 3, column 'Zeit' reads '0,00' .*re-export",
    "unit_mn.csv": r"unit_mn\.csv: line 2, column 'Force': force unit 'mn' could mean MN or mN; write it with its case",
    "results_only.xls": r"results_only\.xls: results table only, no curve: .*'Cycle'.*export the raw data",
    "specimen.is_tens": r"specimen\.is_tens: a binary Instron Bluehill file \(\.is_tens\).*export the sample as CSV "
                        r"from Bluehill",
    "zwick_testxpert.CSV": r"zwick_testxpert\.CSV: line 8, column 'Zeit': no unit found.*--columns",
}


@pytest.mark.parametrize("fname", sorted(REFUSALS))
def test_refusals(fname):
    with pytest.raises(InputError, match=REFUSALS[fname]):
        read_records(DATA / fname)


def test_refusals_of_written_files(tmp_path):
    def w(text, enc="utf-8", name="r.csv"):
        p = tmp_path / name
        p.write_bytes(text.encode(enc))
        return p

    body = "\n".join(f"{t:.1f},{d:.3f},{x:.1f}" for t, d, x in zip(T, 1e3 * D, F))
    with pytest.raises(InputError, match=r"r\.csv: no header row with time, displacement and force.*line 1 has "
                                         r"time 'Time', force 'Load' but no displacement column.*--columns"):
        read_records(w("Time,Foo,Load\n(s),(mm),(N)\n" + body))
    # a cp1250 header not in the name table under any encoding names the encodings tried
    with pytest.raises(InputError, match=r"encodings tried: cp1252, cp1250, gbk, latin-1\); line 1 has time .Čas."):
        read_records(w("Čas;Výška;Něco\ns;mm;N\n" + body.replace(",", ";"), enc="cp1250"))
    with pytest.raises(InputError, match=r"line 2, column 'Force': force unit 'Lb' refused|pound"):
        read_records(w("Time,Gap,Force\n(s),(mm),(Lb)\n" + body))
    with pytest.raises(InputError, match=r"line 2, column 'Gap': displacement unit 'Mm' refused: Mm would be a megametre"):
        read_records(w("Time,Gap,Force\n(s),(Mm),(N)\n" + body))
    with pytest.raises(InputError, match=r"line 8, column 'Time': empty time cell inside the data block"):
        lines = body.split("\n")
        lines[5] = "," + lines[5].split(",", 1)[1]
        read_records(w("Time,Gap,Force\n(s),(mm),(N)\n" + "\n".join(lines)))
    p = w("Zeit;Weg;Kraft\r\ns;mm;N\r\n" + body.replace(",", ";"), enc="utf-16")     # BOM written by the codec
    (r,) = read_records(p)
    assert r.encoding == "utf-16" and r.columns == ("Zeit", "Weg", "Kraft")
    _same(r.force, F)
    # the encoding refusal names the header line and both readings
    with pytest.raises(InputError, match=r"f: the header names \(line 3\) are found under more than one encoding"):
        class H(tuple):
            line = 3
        decode("Čas;x\n".encode("utf-8"), "f", lambda t: H((t[:3],)))
    with pytest.raises(InputError, match=r"binary file .*NUL"):
        read_records(w("Time\x00,Gap,Force\n" + body, name="r.bin"))


def test_name_table():
    from smcflow.calibration.column_names import TABLE_PATH, parse_table

    text = (ROOT / "smcflow" / TABLE_PATH).read_text(encoding="utf-8")
    table = parse_table(text)
    for name in ("godzina", "tempo", "corsa", "carico", "laufzeit", "ch 1 kraft", "time measurement",
                 "primary load measurement", "時間", "試験力", "ストローク", "时间", "位移", "载荷"):
        assert name in table["names"], name
    assert normalize_name("ｽﾄﾛｰｸ") == "ストローク" and normalize_name('"Crosshead "') == "crosshead"
    assert table["names"]["zeit"].priority > table["names"]["prüfzeit"].priority
    with pytest.raises(InputError, match="listed twice"):
        parse_table(text + '\n[[time]]\nname = "Time"\npriority = 1\n'.replace("[[time]]", "[[force]]"))
    with pytest.raises(InputError, match="needs names, units .* and a source"):
        parse_table(text + '\n[[default_units]]\nnames = ["Zeit"]\nunits = {time = "s", displacement = "mm", '
                           'force = "N"}\n')


# --------------------------------------------------------------------------------- units

def test_every_unit_of_the_table():
    for q, table in UNITS.items():
        for canon, (factor, spellings) in table.items():
            for sp in spellings:
                if factor is None:
                    with pytest.raises(InputError, match="refused"):
                        lookup_unit(q, sp)
                    continue
                assert lookup_unit(q, sp) == (canon, factor), (q, sp)
                assert to_si_factor(q, f"({sp})") == factor and to_si_factor(q, f"[{sp}]") == factor
                exact = {s_: c_ for c_, (_, sps) in table.items() for s_ in sps}
                for variant in {sp.upper(), sp.lower(), sp.title()} - {sp}:
                    if variant in exact:                    # itself a spelling: that unit (MN vs mN)
                        assert lookup_unit(q, variant)[0] == exact[variant] if table[exact[variant]][0] \
                            else True
                        continue
                    # another case is either the same unit or refused: never a different factor
                    try:
                        got = lookup_unit(q, variant)
                    except InputError as e:
                        assert "could mean" in str(e) or "refused" in str(e) or "unknown" in str(e)
                    else:
                        assert got[1] == factor, (q, sp, variant, got)


def test_unit_case_rules():
    assert lookup_unit("force", "mN") == ("mN", 1e-3)
    assert lookup_unit("force", "MN") == ("MN", 1e6)
    assert lookup_unit("force", "KN") == ("kN", 1e3)
    assert lookup_unit("time", "SEC") == ("s", 1.0)
    assert lookup_unit("time", "Min") == ("min", 60.0)
    assert lookup_unit("displacement", "µm") == lookup_unit("displacement", "μm") == ("µm", 1e-6)
    assert lookup_unit("displacement", "ｍｍ") == ("mm", 1e-3)         # full-width
    for q, u, both in (("force", "mn", "MN or mN"), ("time", "MS", "Ms or ms"),
                       ("displacement", "MM", "Mm or mm"), ("mass", "MG", "Mg or mg")):
        with pytest.raises(InputError, match=f"could mean {both}"):
            lookup_unit(q, u)
    with pytest.raises(InputError, match="unknown force unit 'tons'"):
        lookup_unit("force", "tons")


# -------------------------------------------------------------------------- decimal marks

def _cells(*cs):
    return [(c, k + 1, "X") for k, c in enumerate(cs)]


def test_decimal_evidence():
    assert _sniff.decide_decimal(_cells("44,7", "45,1"), delimiter=",") == (",", None)   # the case
    assert _sniff.decide_decimal(_cells("1,234.5", "12.5")) == (".", ",")
    assert _sniff.decide_decimal(_cells("1.234,5", "1,234")) == (",", ".")
    assert _sniff.decide_decimal(_cells("1.234.567", "3")) == (",", ".")
    assert _sniff.decide_decimal(_cells("2,05e-02", "1,234")) == (",", None)
    assert _sniff.decide_decimal(_cells("0,125", "1.500")) == (",", ".")   # "1.500" is then 1500
    assert _sniff.decide_decimal(_cells("1.234", "2.500"), delimiter=",") == (".", None)
    with pytest.raises(InputError, match="could be 1.234 .* or 1234"):
        _sniff.decide_decimal(_cells("1.234", "2.500"), delimiter=";")
    with pytest.raises(InputError, match="decimal mark is ambiguous"):
        _sniff.decide_decimal(_cells("0.5", "0,5"))
    with pytest.raises(InputError, match="declares ','"):
        _sniff.decide_decimal(_cells("0.5"), declared=",")
    with pytest.raises(InputError, match=r"line 1, column 'X': '12.34,5' is not a number"):
        _sniff.to_floats(["12.34,5"], ",", ".", "f", 1, "X")


def test_unquoted_decimal_commas_refused(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("Time,Gap,Force\n(s),(mm),(N)\n" + "\n".join(f"{i},5,{9 - i / 10:.1f},{i}".replace(".", ",")
                                                              for i in range(20)))
    with pytest.raises(InputError, match=r"r\.csv: line 3: 5 cells under a header of 3 columns \(line 1\).*"
                                         r"unquoted decimal commas"):
        read_records(p)


# ------------------------------------------------------------------------------ encodings

def test_encoding_rule():
    text = "Zeit;Weg;Kraft\n"

    def header_of(t):
        return t.split("\n")[0] if normalize_name(t.split(";")[0]) in name_table()["names"] else None

    raw = ("Zeit;Weg;Kraft\nPrüfer;Müller\n").encode("cp1252")
    d = decode(raw, "f", header_of)
    assert d.encoding == "cp1252" and "Müller" in d.text
    assert decode(text.encode(), "f", header_of).encoding == "utf-8"
    assert decode(b"\xef\xbb\xbf" + text.encode(), "f", header_of).encoding == "utf-8-sig"
    # two encodings read the header differently, both finding names: refused, both named
    with pytest.raises(InputError, match=r"header names are found under more than one encoding"):
        decode("Čas;x\n".encode("utf-8"), "f", lambda t: (t[:3],))


# -------------------------------------------------------------------------- displacement kinds

def test_displacement_kinds():
    F_ = np.array([0.0, 1.0, 5.0, 2.0])
    assert decide_kind([0.0, 1.0, 2.0, 2.5], F_) == "stroke"
    assert decide_kind([0.0, -1.0, -2.0, -2.5], F_) == "extension"
    assert decide_kind([5.0, 4.0, 3.0, 2.9], F_) == "gap"
    assert decide_kind([5.0, 4.0, 3.0, 2.9], F_, "position") == "position"
    assert decide_kind([5.0, 4.0, 3.0, 2.9], F_, declared="stroke") == "stroke"
    d = np.array([0.01, 0.02])
    assert set(KINDS) == {"gap", "position", "stroke", "extension"}
    _same(to_platen_gap(d, "gap"), d)
    _same(to_platen_gap(d, "position"), d)
    _same(to_platen_gap(d, "stroke", 0.15), 0.15 - d)
    _same(to_platen_gap(-d, "extension", 0.15), 0.15 - d)
    with pytest.raises(InputError, match="--open-position"):
        to_platen_gap(d, "stroke", None, "f", "Stroke")
    _same(compressive([0.0, -3.0, 1.0]), [0.0, 3.0, -1.0])
    # platen_gap (calibrate) decides with the same function as the reader (records)
    for fname in ("bluehill2_lab.csv", "mts_testsuite.csv", "bluehill_flex_quoted.csv"):
        (r,) = read_records(DATA / fname)
        Fc = compressive(r.force)
        assert decide_kind(r.displacement, Fc, r.name_kind) == r.kind
        _same(platen_gap(r, Fc, 0.01), to_platen_gap(r.displacement, r.kind, 0.01))


# -------------------------------------------------------------------------- samples sheet

def test_label_first_and_ambiguous_match(tmp_path):
    (r,) = read_records(DATA / "bluehill_flex_quoted.csv")
    assert r.label == "7B"
    sheet = {"7B": SampleInfo("7B", 0.1, 1860.0, 2),
             "bluehill_flex_quoted": SampleInfo("bluehill_flex_quoted", 0.2, 1860.0, 3)}
    assert match_sample(sheet, r).line == 2                      # the label decides, not the file stem
    assert match_sample({"bluehill_flex_quoted": sheet["bluehill_flex_quoted"]}, r) is None
    # two Bluehill exports with the same file name are told apart by their labels
    a = SimpleNamespace(source="a/Specimen_RawData_1.csv", name="1A", label="1A")
    b = SimpleNamespace(source="b/Specimen_RawData_1.csv", name="2A", label="2A")
    s = read_samples_sheet(_sheet(tmp_path))
    assert match_sample(s, a).mass == pytest.approx(0.0957) and match_sample(s, b).mass == pytest.approx(0.0961)
    # without a label: name, file name, stem; two rows hit -> refused naming both
    c = SimpleNamespace(source="runs/S1.csv", name="1A", label=None)
    s["S1"] = SampleInfo("S1", 0.1, None, 9)
    with pytest.raises(InputError, match=r"runs/S1\.csv: specimen '1A' matches two rows of the sample sheet: '1A' "
                                         r"\(its name, line 2\) and 'S1' \(its file stem, line 9\)"):
        match_sample(s, c)


def _sheet(tmp_path):
    p = tmp_path / "samples.csv"
    p.write_text("name;mass (g);density (kg/m3)\n1A;95,7;1860\n2A;96,1;1860\n", encoding="cp1252")
    return p


# ------------------------------------------------------------------------ smcflow records

def _smcflow(*args):
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, "-m", "smcflow.cli.main", *args], capture_output=True, text=True,
                          env=env, timeout=300)


def test_records_command(tmp_path):
    files = [str(DATA / f) for f in sorted(FIXTURES)] + [str(DATA / "unit_mn.csv"),
                                                          str(DATA / "shimadzu_batch_uneven.csv")]
    out = tmp_path / "records.json"
    p = _smcflow("records", *files, "--json", str(out))
    assert p.returncode == 0, p.stderr
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert set(doc) - {"written_by"} == {"records", "failed"}   # written_by: smcflow's mark (cli/_options.write_json)
    assert len(doc["records"]) == len(FIXTURES) + 2 and [f["file"] for f in doc["failed"]] == [files[-2]]
    for rec in doc["records"]:
        assert {"file", "name", "format", "encoding", "columns", "n", "time_s", "displacement_m",
                "force_N"} <= set(rec)
        assert set(rec["columns"]) == {"time", "displacement", "force"}
        assert set(rec["columns"]["displacement"]) == {"name", "unit", "kind"}
        assert set(rec["columns"]["time"]) == set(rec["columns"]["force"]) == {"name", "unit"}
    by = {(Path(r["file"]).name, r["name"]): r for r in doc["records"]}
    for fname, (fmt, enc, cols, units, kind, ds, fs, name) in FIXTURES.items():
        r = by[(fname, name)]
        assert (r["format"], r["encoding"], r["columns"]["displacement"]["kind"], r["n"]) == (fmt, enc, kind, 30)
        assert [r["columns"][q]["name"] for q in ("time", "displacement", "force")] == list(cols)
        _same(r["time_s"], [0.0, 2.9])
        _same(sorted(ds * np.array([0.0, D[-1]])), r["displacement_m"])
        _same(sorted(fs * np.array([0.0, F[-1]])), r["force_N"])
    assert by[("shimadzu_batch_uneven.csv", "S2")]["n"] == 20
    # readable table, and '-' for standard output
    p = _smcflow("records", str(DATA / "mts793.dat"))
    assert p.returncode == 0 and "mts-793" in p.stdout and "Ch 1 Kraft [kN]" in p.stdout
    p = _smcflow("records", str(DATA / "italian_cp1252.csv"), "--json", "-")
    assert json.loads(p.stdout)["records"][0]["name"] == "IT-4"
    # non-zero only if every file failed
    p = _smcflow("records", str(DATA / "unit_mn.csv"), str(DATA / "specimen.is_tens"))
    assert p.returncode != 0 and "FAILED" in p.stdout


# ---------------------------------------------------------------------------- property test

_NAMES = {"time": ["Time", "Zeit", "Tempo", "Godzina", "時間", "时间", "Czas", "Laufzeit"],
          "displacement": ["Extension", "Stroke", "Traversenweg", "Przemieszczenie", "ｽﾄﾛｰｸ", "位移", "Corsa",
                           "Crosshead"],
          "force": ["Load", "Force", "Standardkraft", "Obciążenie", "試験力", "载荷", "Carico", "Síla"]}
_UNITS = {"time": ["s", "sec", "SEC", "ms", "min", "Min", "MS"],
          "displacement": ["mm", "MM", "m", "µm", "um", "in", "Mm", "cm"],
          "force": ["N", "kN", "KN", "mN", "MN", "mn", "lbf", "kgf", "daN"]}


def _fmt(v: int, k: int, dec: str, group: str | None) -> str:
    s = f"{abs(v) / 10 ** k:.{k}f}" if k else str(abs(v))
    ip, _, fp = s.partition(".")
    if group and len(ip) > 3:
        parts = []
        while len(ip) > 3:
            parts.insert(0, ip[-3:])
            ip = ip[:-3]
        ip = group.join([ip] + parts)
    return ("-" if v < 0 else "") + ip + (dec + fp if fp else "")


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                   HealthCheck.too_slow])
@given(data=st.data())
def test_any_layout_reads_back_or_is_refused(tmp_path, data):
    n = data.draw(st.integers(12, 40))
    t = np.cumsum(data.draw(st.lists(st.integers(1, 5000), min_size=n, max_size=n)))
    d = np.array(data.draw(st.lists(st.integers(-200000, 200000), min_size=n, max_size=n)))
    f = np.array(data.draw(st.lists(st.integers(-9_000_000, 9_000_000), min_size=n, max_size=n)))
    ks = [data.draw(st.integers(0, 4)) for _ in range(3)]
    names = {q: data.draw(st.sampled_from(v)) for q, v in _NAMES.items()}
    units = {q: data.draw(st.sampled_from(v)) for q, v in _UNITS.items()}
    order = data.draw(st.permutations(["time", "displacement", "force"]))
    delim = data.draw(st.sampled_from([",", ";", "\t"]))
    dec = data.draw(st.sampled_from([".", ","]))
    group = data.draw(st.sampled_from([None, "." if dec == "," else ","]))
    quote = data.draw(st.booleans())
    inline = data.draw(st.booleans())
    enc = data.draw(st.sampled_from(["utf-8", "utf-8-sig", "cp1252", "cp1250", "cp932", "gbk"]))
    meta = data.draw(st.booleans())
    cols = {"time": t, "displacement": d, "force": f}
    kk = dict(zip(["time", "displacement", "force"], ks))
    if delim in (dec, group):
        quote = True
    q = (lambda s: f'"{s}"') if quote else (lambda s: s)
    lines = []
    if meta:
        lines += [f"Operator{delim}{q('A. Tester')}", f"Specimen label{delim}{q('P7')}", ""]
    if inline:
        lines.append(delim.join(q(f"{names[c]} ({units[c]})") for c in order))
    else:
        lines.append(delim.join(q(names[c]) for c in order))
        lines.append(delim.join(q(f"({units[c]})") for c in order))
    for i in range(n):
        lines.append(delim.join(q(_fmt(int(cols[c][i]), kk[c], dec, group)) for c in order))
    text = "\r\n".join(lines) + "\r\n"
    try:
        raw = text.encode("utf-8-sig" if enc == "utf-8-sig" else enc)
    except UnicodeEncodeError:
        assume(False)
    p = tmp_path / "rec.csv"
    p.write_bytes(raw)
    try:
        (r,) = read_records(p)
    except InputError as e:
        assert str(p) in str(e) and len(str(e)) > len(str(p)) + 20          # refused with a reason
        event("refused: " + str(e).split(": ", 1)[1][:150])
        return
    event("read")
    # read: the written columns, and the same SI numbers
    want = dict(zip(("time", "displacement", "force"), r.columns))
    for c in ("time", "displacement", "force"):
        assert normalize_name(want[c]) == normalize_name(unicodedata.normalize("NFKC", names[c]))
    for c, arr in zip(("time", "displacement", "force"), (r.time, r.displacement, r.force)):
        expect = cols[c] / 10 ** kk[c] * to_si_factor(c, units[c])
        np.testing.assert_allclose(arr, expect, rtol=1e-9, atol=0)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(data=st.data())
def test_structured_layouts_read_back_or_are_refused(tmp_path, data):
    # side-by-side batches (uneven), MTS 793 (declared marks, further blocks) and .xlsx workbooks
    layout = data.draw(st.sampled_from(["shimadzu", "mts793", "xlsx"]))
    k = data.draw(st.integers(1, 3)) if layout == "shimadzu" else 1
    lens = [data.draw(st.integers(12, 30)) for _ in range(k)]
    specs = []
    for n in lens:
        t = np.cumsum(data.draw(st.lists(st.integers(1, 999), min_size=n, max_size=n)))
        d = np.array(data.draw(st.lists(st.integers(-99999, 99999), min_size=n, max_size=n)))
        f = np.array(data.draw(st.lists(st.integers(-999999, 999999), min_size=n, max_size=n)))
        specs.append((t, d, f))
    ks = {"time": 2, "displacement": 3, "force": data.draw(st.integers(0, 3))}
    units = {q: data.draw(st.sampled_from(v)) for q, v in _UNITS.items()}
    order = data.draw(st.permutations(["time", "displacement", "force"]))
    p = tmp_path / {"shimadzu": "batch.csv", "mts793": "test.dat", "xlsx": "curve.xlsx"}[layout]
    if layout == "shimadzu":
        jp = data.draw(st.booleans())
        names = {"time": "時間", "displacement": "ｽﾄﾛｰｸ", "force": "試験力"} if jp else \
            {"time": "Time", "displacement": "Stroke", "force": "Force"}
        order = ["time", "force", "displacement"]
        lines = ['"Trapezium X","Text export"', "",
                 ",".join(",".join([f'"S{g + 1}"'] + ['""'] * 2) for g in range(k)),
                 ",".join(",".join(f'"{names[c]}"' for c in order) for _ in range(k)),
                 ",".join(",".join(f'"{units[c]}"' for c in order) for _ in range(k))]
        for i in range(max(lens)):
            cells = []
            for t, d, f in specs:
                cols = {"time": t, "displacement": d, "force": f}
                cells += [_fmt(int(cols[c][i]), ks[c], ".", None) if i < len(t) else "" for c in order]
            lines.append(",".join(cells))
        try:
            p.write_bytes(("\r\n".join(lines) + "\r\n").encode("cp932" if jp else "utf-8"))
        except UnicodeEncodeError:
            assume(False)
    elif layout == "mts793":
        dec = data.draw(st.sampled_from([",", "."]))
        names = {"time": "Laufzeit", "displacement": "Ch 1 Weg", "force": "Ch 1 Kraft"}
        t, d, f = specs[0]
        cols = {"time": t, "displacement": d, "force": f}
        lines = [f"MTS793|MPT|DEU|1|2|{dec}|{'.' if dec == ',' else ','}|:|49|1|1|A", "",
                 "Bediener Information", "Prüfer : \tXy", "Bediener Information Ende", "",
                 "Datenerfassung\t\t\tZeit:\t1\ts", "\t".join(["Datum"] + [names[c] for c in order]),
                 "\t".join(["d"] + [units[c] for c in order])]
        lines += ["\t".join(["46996"] + [_fmt(int(cols[c][i]), ks[c], dec, None) for c in order])
                  for i in range(len(t))]
        if data.draw(st.booleans()):
            lines += ["", "Datenerfassung\t\t\tZeit:\t2\ts", "Ch 1 Kraft\tCh 1 Weg", "kN\tmm", "1\t2"]
        try:
            p.write_bytes(("\r\n".join(lines) + "\r\n").encode("latin-1"))
        except UnicodeEncodeError:
            assume(False)
    else:
        import openpyxl

        names = {q: data.draw(st.sampled_from(v)) for q, v in _NAMES.items()}
        t, d, f = specs[0]
        cols = {"time": t, "displacement": d, "force": f}
        wb = openpyxl.Workbook()
        ws = wb.active
        ws.append([names[c] for c in order])
        ws.append([f"({units[c]})" for c in order])
        for i in range(len(t)):
            ws.append([float(cols[c][i]) / 10 ** ks[c] for c in order])
        wb.save(p)
    try:
        recs = read_records(p)
    except InputError as e:
        assert str(p) in str(e) and len(str(e)) > len(str(p)) + 20
        event(f"{layout} refused: " + str(e).split(": ", 1)[1][:140])
        return
    event(f"{layout} read")
    assert len(recs) == k
    for r, (t, d, f) in zip(recs, specs):
        for c, arr, want in zip(("time", "displacement", "force"), (r.time, r.displacement, r.force), (t, d, f)):
            np.testing.assert_allclose(arr, want / 10 ** ks[c] * to_si_factor(c, units[c]), rtol=1e-9, atol=0)


def test_calibrate_reads_like_records():
    # calibrate's batch reads through read_records: the same refusal, word for word
    from smcflow.calibration.batch import calibrate_files
    from smcflow.cli.records import records_document

    files = [DATA / "unit_mn.csv", DATA / "specimen.is_tens"]
    res = calibrate_files(files, mass=0.1, density=1860.0)
    doc = records_document(files)
    assert [r for _, _, r in res.failed] == [f["reason"] for f in doc["failed"]]
    assert not res.tests and not doc["records"]
