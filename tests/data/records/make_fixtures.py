"""Write the record fixtures of tests/test_records.py (run once; the files are committed).

Every fixture holds the same curve, written the way one machine family writes it (our own bytes,
the structure of the real exports described in docs/records.md): sample i = 0..29 has
t = 0.1 i s, a displacement reading of 0.125 i mm (a stroke; negative where the layout writes an
extension) and a force of 12.5 i² N (negative where the machine writes compression negative).
``.xls`` needs xlwt (only to write the fixture; smcflow reads .xls with xlrd).
"""
from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).parent
N = 30
T = [i / 10 for i in range(N)]
D = [0.125 * i for i in range(N)]          # mm
F = [12.5 * i * i for i in range(N)]       # N


def f(x, nd):
    return f"{x:.{nd}f}"


def c(s):
    return s.replace(".", ",")


def write(name, lines, enc="utf-8", eol="\r\n", bom=b""):
    (HERE / name).write_bytes(bom + (eol.join(lines) + eol).encode(enc))


def main():
    # Instron Bluehill 2: lab-sheet header, results lines, names + units rows, first time twice
    rows = ["0.00,0.000,-0.4,0.00000"] + [f"{f(t, 2)},{f(-d, 3)},{f(-x, 1)},{f(-d / 25, 5)}"
                                          for t, d, x in zip(T, D, F)]
    write("bluehill2_lab.csv", ['Course,"SMC squeeze"', 'Lab Section Number,"3"', "Crosshead Rate,7.50,mm/min",
                                'Material,"SMC test compound"', "Diameter,60.00,mm",
                                f"Maximum Load,{f(-F[-1], 1)},N", 'Notes During Test,""', "",
                                "Time,Extension,Load,Strain 1", "(sec),(mm),(N),(mm/mm)"] + rows)
    # Bluehill 2/3 flexure: "Group : key,"value",unit" lines, every number quoted
    write("bluehill_flex_quoted.csv",
          ['Break (Cursor) : Flexure stress at Break (Cursor),"12.34567",MPa',
           'Specimen properties : Support span,"80.00000",mm',
           'Specimen properties : Specimen label,"7B"', "",
           "Time,Extension,Load,Flexure stress", "(s),(mm),(N),(MPa)"]
          + [f'"{f(t, 5)}","{f(d, 5)}","{f(x, 5)}","{f(x / 100, 5)}"' for t, d, x in zip(T, D, F)])
    # Bluehill Universal: results tables above the curve, empty leading column, kN
    write("bluehill_universal_results.csv",
          ["Results Table 1", ",Maximum Force,Time at Maximum Force", ",(N),(s)",
           f'"1","{f(F[-1], 2)}","{f(T[-1], 2)}"', "", "Results Table 2", "", "",
           "1,Time,Displacement,Force,Tensile stress", ",(s),(mm),(kN),(MPa)"]
          + [f'"","{f(t, 4)}","{f(d, 4)}","{f(x / 1000, 5)}","{f(x / 2827.4, 4)}"' for t, d, x in zip(T, D, F)])
    # Bluehill in Polish: cp1250, ';', quoted decimal commas, label under "Etykietka próbki"
    write("polish_cp1250.csv",
          ['Test : Tempo 1;"7,50000";mm/min', 'Właściwości próbki : Etykietka próbki;"PŁ-13"',
           'Właściwości próbki : Grubość;"4,20000";mm', "",
           "Godzina;Przemieszczenie;Obciążenie;Odkształcenie 1", "(s);(mm);(N);(mm/mm)"]
          + [f'"{c(f(t, 5))}";"{c(f(d, 5))}";"{c(f(x, 5))}";"0,00000"' for t, d, x in zip(T, D, F)], enc="cp1250")
    # Instron long names, no units row, compression negative
    write("instron_longnames.csv", ["Time measurement (s),Primary load measurement (N),Extension (mm)"]
          + [f"{t:g},{-x:g},{-d:g}" for t, d, x in zip(T, D, F)], eol="\n")
    # MTS 793 (German): declared marks, Latin-1, tab, operator block, a second block at the end
    write("mts793.dat",
          ["MTS793|MPT|DEU|1|2|,|.|:|49|1|1|A", "",
           "Bediener Information\t\t\t\t\t\tZeit:\t1,5\ts\t01.09.2026 10:00:00",
           "Datum : \t01.09.2026", "Prüfer : \tKh", "Probenbezeichnung :  \tSMC Würfel 3",
           "Bediener Information Ende", "",
           "Datenerfassung\t\t\t\t\t\tZeit:\t4,5\ts\t01.09.2026 10:00:03",
           "Datum\tLaufzeit\tCh 1 Kraft Sollwert\tCh 1 Kraft\tCh 1 Weg",
           "d\ts\tkN\tkN\tmm"]
          + [f"46996\t{c(f(t, 6))}\t-1\t{c(f(-x / 1000, 6))}\t{c(f(-d, 6))}" for t, d, x in zip(T, D, F)]
          + ["", "Datenerfassung\t\t\t\t\t\tZeit:\t4,6\ts\t01.09.2026 10:00:03", "Ch 1 Kraft\tCh 1 Weg",
             "kN\tmm", "0,5\t0,001", "-11,25\t-3,6"], enc="latin-1")
    # MTS TestSuite: UTF-8 BOM, "Key: value" lines, all quoted, time last, trailing blanks in names
    write("mts_testsuite.csv",
          ['"File Path: C:\\Data\\SMC_03 (Timed).csv   "', '"Test: SMC squeeze"', '"Test Run: SMC_03"',
           '"Date: 1/9/2026 10:00:00 AM"', '""', '""', '"Crosshead ","Load ","Time "', '"mm","N","sec"']
          + [f'"{f(d, 12)}","{f(x, 10)}","{f(t, 12)}"' for t, d, x in zip(T, D, F)], bom=b"\xef\xbb\xbf")
    # ZwickRoell testXpert III: Latin-1, "key   value unit" preamble, $ lines, ';', e-notation
    # with decimal commas, no units row, two candidates for time and for displacement
    e = lambda x: c(f"{x:.12e}")
    write("zwick_testxpert.CSV",
          ["$C:\\ProgramData\\Zwick\\testXpert III\\data\\SMC_Würfel.zs2",
           "Prüfung                                 Verfahren B", "Vorkraft                                0,1 N",
           "Prüfgeschwindigkeit                     7,5 mm/min", "Probenkennung                           SMC_Ref_7",
           "Prüfer                                  ", "$",
           "          Verformung;       Standardkraft;                Zeit;        Traversenweg;            Prüfzeit"]
          + [f"  {e(d * 0.98)};  {e(x)};  {e(t + 20)};  {e(d)};  {e(t)}" for t, d, x in zip(T, D, F)],
          enc="latin-1")
    # Shimadzu Trapezium in Japanese: Shift-JIS, settings blocks, lines ending in a comma
    write("trapezium_sjis.csv",
          ['"試験名","試験ﾓｰﾄﾞ","試験種類","ｺﾝﾄﾛｰﾙ"', '"smc_test.tai","ｼﾝｸﾞﾙ","圧縮","ｽﾄﾛｰｸ"', "",
           '"形状:","ﾊﾞｯﾁ数:","ｻﾌﾞﾊﾞｯﾁ数:"', '"丸棒",1,1', '"名前:","直径","高さ",', '"寸法単位:","mm","mm",',
           '" 1 - 1","60.0000","8.0000",', "", '" 1- 1"', '"時間","試験力","ｽﾄﾛｰｸ",', '"sec","N","mm",']
          + [f'"{f(t, 2)}",{x:g},{f(d, 3).lstrip("0") if d < 1 else f(d, 3)},' for t, d, x in zip(T, D, F)],
          enc="cp932")
    # Italian localized export: cp1252, ';', decimal comma, kN
    write("italian_cp1252.csv",
          ["Prova;Compressione SMC", "Velocità;7,5 mm/min", "Etichetta provino;IT-4", "",
           "Tempo;Corsa;Carico", "s;mm;kN"]
          + [f"{c(f(t, 2))};{c(f(d, 3))};{c(f(x / 1000, 5))}" for t, d, x in zip(T, D, F)], enc="cp1252")
    # Chinese export: GBK, units inline with full-width brackets
    write("chinese_gbk.csv", ["试样标识,CN-2", "试验日期,2026-09-01", "", "时间（s）,位移（mm）,载荷（kN）"]
          + [f"{f(t, 2)},{f(d, 3)},{f(x / 1000, 5)}" for t, d, x in zip(T, D, F)], enc="gbk")
    # Shimadzu Trapezium X side-by-side batch: uneven lengths and a second Force column (kgf)
    n2 = 20
    lines = ['"Trapezium X","Text export"', "",
             '"S1","","","","S2","","",""',
             ",".join(['"Time","Force","Stroke","Force"'] * 2), ",".join(['"sec","N","mm","kgf"'] * 2)]
    for i in range(N):
        a = [f(T[i], 2), f(F[i], 1), f(D[i], 3), f(F[i] / 9.80665, 4)]
        b = [f(T[i], 2), f(2 * F[i], 1), f(D[i], 3), f(2 * F[i] / 9.80665, 4)] if i < n2 else ["", "", "", ""]
        lines.append(",".join(a + b))
    write("shimadzu_batch_uneven.csv", lines)
    # the case: quoted decimal commas in a comma-delimited file ("44,7" is 44.7, not 447)
    write("quoted_decimal_comma.csv", ["Time,Extension,Load", "(s),(mm),(N)"]
          + [f'"{c(f(t, 1))}","{c(f(d, 3))}","{c(f(x, 1))}"' for t, d, x in zip(T, D, F)])
    # refused: every number could be a decimal comma or a digit grouping
    write("ambiguous_grouping.csv", ["Zeit;Traversenweg;Last", "s;mm;N"]
          + [f"{1 + i / 10:.3f};{1 + i / 8:.3f};{1 + i / 4:.3f}".replace(".", ",") for i in range(N)])
    # refused: decimal points and decimal commas in one file
    write("mixed_marks.csv", ["Zeit;Traversenweg;Last", "s;mm;N"]
          + [(f"{f(t, 2)};{f(d, 3)};{f(x, 1)}" if i % 2 else c(f"{f(t, 2)};{f(d, 3)};{f(x, 1)}"))
             for i, (t, d, x) in enumerate(zip(T, D, F))])
    # refused: "mn" could be mN or MN
    write("unit_mn.csv", ["Time,Gap,Force", "(s),(mm),(mn)"]
          + [f"{f(t, 2)},{f(10 - d, 3)},{f(x, 1)}" for t, d, x in zip(T, D, F)])
    # binary Bluehill sample file (our own bytes, NULs as in the binary format)
    (HERE / "specimen.is_tens").write_bytes(b"\x00\x00\x01\x00BLUEHILL-SAMPLE\x00\x07\x00" + bytes(range(256)))
    # workbooks: a curve in the second sheet (.xlsx), a results table only (.xls)
    import openpyxl

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "Results"
    ws.append(["Specimen label", "Maximum Load (N)"])
    ws.append(["X-5", F[-1]])
    ws2 = wb.create_sheet("Raw Data")
    ws2.append(["Specimen label : X-5"])
    ws2.append([])
    ws2.append(["Time", "Extension", "Load"])
    ws2.append(["(s)", "(mm)", "(N)"])
    for t, d, x in zip(T, D, F):
        ws2.append([t, -d, -x])
    wb.save(HERE / "curve.xlsx")
    try:
        import xlwt
    except ImportError:
        print("xlwt missing: results_only.xls not rewritten")
        return
    book = xlwt.Workbook()
    sh = book.add_sheet("Results1")
    for j, h in enumerate(["Cycle", "Energy recovery /%", "Modulus /MPa", "Maximum stress /MPa"]):
        sh.write(0, j, h)
    for i in range(1, 8):
        for j, v in enumerate([i, 80 + i / 2, 1.9 - i / 10, 0.4 - i / 100]):
            sh.write(i, j, v)
    book.save(str(HERE / "results_only.xls"))


if __name__ == "__main__":
    main()
