"""Calibration inputs pass the one range check (issue 16): unit mistakes in a record's columns, a
sample record given as the compliance record, a mass or density in habitual units, and one unit
table for flags and file headers."""
from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smcflow import quantities
from smcflow.calibration import compliance_from_record, process_record, read_records
from smcflow.calibration import units
from smcflow.calibration.compliance import MAX_DEFLECTION
from smcflow.errors import InputError

RECORDS = Path(__file__).parents[1] / "smcflow" / "data" / "records"
SERIES = RECORDS / "LF-SMC-30_0.5mm_s"
MM_AS_M = "time=Time:s,displacement=Extension:m,force=Load:kN"
MASS, DENSITY = 0.095635, 1860.0        # specimen 30 of samples.csv


def test_a_mm_column_mapped_as_m_is_refused_with_the_millimetres_advice():
    # the shipped record's 'Extension' is in mm (0 … −148 mm); mapped as m it travels 148 m
    rec = read_records(SERIES / "30.csv", columns=MM_AS_M)[0]
    with pytest.raises(InputError) as e:
        process_record(rec, MASS, DENSITY, open_position=0.150)
    msg = str(e.value)
    assert "the displacement column 'Extension', read in 'm', travels" in msg
    assert "outside the plausible range [1e-05, 0.2] m of a gap or thickness" in msg
    assert "looks like millimetres: give the column's unit as mm" in msg
    assert "--columns displacement=Extension:mm" in msg
    # the same record with its own units goes through
    assert process_record(read_records(SERIES / "30.csv")[0], MASS, DENSITY, open_position=0.150).fit.mu > 0


def test_a_gap_column_in_mm_mapped_as_m_is_refused(tmp_path):
    # a gap channel 6.6 … 1.8 (mm) declared as metres: 6.6 m of gap is impossible
    t = np.arange(0.0, 20.0, 0.02)
    gap = np.linspace(6.6, 1.8, t.size)
    force = np.linspace(0.0, 40.0, t.size)
    p = tmp_path / "gap.csv"
    p.write_text("t,gap,F\n" + "\n".join(f"{a:.3f},{b:.5f},{c:.4f}" for a, b, c in zip(t, gap, force)) + "\n")
    rec = read_records(p, columns="time=t:s,displacement=gap:m,force=F:kN")[0]
    with pytest.raises(InputError, match=r"travels: 4\.8 m is outside the plausible range .*4\.8 looks like "
                                         r"millimetres: give the column's unit as mm .*displacement=gap:mm"):
        process_record(rec, MASS, DENSITY)


def test_a_through_the_calibrate_command(tmp_path):
    p = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "calibrate", str(SERIES / "30.csv"),
                        "--samples", str(RECORDS / "samples.csv"), "--open-position", "150mm",
                        "--columns", MM_AS_M, "--json", str(tmp_path / "o.json"), "--quiet"],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "Traceback" not in p.stderr
    assert "looks like millimetres: give the column's unit as mm" in p.stderr
    assert not (tmp_path / "o.json").exists()


def test_b_a_sample_record_as_compliance_is_refused():
    with pytest.raises(InputError, match=r"compliance record '35': the platens travel 6\.\d+ mm under load .*"
                                         r"this looks like a sample record"):
        compliance_from_record(read_records(SERIES / "35.csv")[0])
    # the shipped compliance record is a stiff machine curve, well within the limit
    c = compliance_from_record(read_records(SERIES / "compliance.csv")[0])
    assert 0 < c.deflection[-1] < 0.5 * MAX_DEFLECTION


def test_b_a_compliance_record_in_mm_mapped_as_m_gets_the_unit_advice():
    with pytest.raises(InputError, match=r"looks like millimetres: give the column's unit as mm .*; if that "
                                         r"unit is right, this looks like a sample record"):
        compliance_from_record(read_records(SERIES / "compliance.csv", columns=MM_AS_M)[0])


@pytest.mark.parametrize("mass, density, advice", [
    (95.635, DENSITY, "95.635 looks like grams: write 0.095635 or 95.635g"),     # grams as kg
    (MASS, 1.86, "1.86 looks like g/cm³: write 1860 or 1.86g/cm3"),            # g/cm³ as kg/m³
    (MASS * 1e-3, DENSITY, "outside the plausible range [0.0001, 10] kg"),       # kg written as g
])
def test_c_mass_and_density_in_habitual_units_are_refused_by_the_range_check(mass, density, advice):
    rec = read_records(SERIES / "30.csv")[0]
    with pytest.raises(InputError, match=re.escape(advice)):
        process_record(rec, mass, density, open_position=0.150)


def test_c_the_flags_and_the_sheet_pass_the_same_check(tmp_path):
    with pytest.raises(InputError, match="95 looks like grams: write 0.095 or 95g"):
        quantities.check("--mass", 95, "sample_mass")
    with pytest.raises(InputError, match="1.86 looks like g/cm³: write 1860"):
        quantities.check("--density", 1.86, "density")
    from smcflow.calibration.samples_sheet import read_samples_sheet
    sheet = tmp_path / "s.csv"
    sheet.write_text("name,mass (g),density (kg/m3)\n30,0.095635,1860\n")      # kilograms in a g column
    with pytest.raises(InputError, match=r"line 2, column 'mass \(g\)': 9\.5635e-05 kg is outside"):
        read_samples_sheet(sheet)


def test_one_unit_table_for_flags_and_file_headers():
    # every factor of the header units is the one table's, and so is every flag suffix's
    for q, table in units.UNITS.items():
        for canon, (factor, _) in table.items():
            if factor is not None:
                assert factor == quantities.SI_FACTORS[canon], (q, canon)
    spellings = {"um": "µm", "μm": "µm", "um/s": "µm/s", "kg/m^3": "kg/m3", "kg/m³": "kg/m3",
                 "g/cm^3": "g/cm3", "g/cm³": "g/cm3", "g/cc": "g/cm3", "g/ml": "g/cm3", "°": "deg"}
    for kind in quantities.KINDS.values():
        for suffix, factor in kind.units.items():
            assert factor == quantities.SI_FACTORS[spellings.get(suffix, suffix)], suffix
    # the case rules of the header units are unchanged: mN is not MN, mn is refused
    assert units.lookup_unit("force", "mN") == ("mN", 1e-3)
    assert units.lookup_unit("force", "MN") == ("MN", 1e6)
    with pytest.raises(InputError, match="could mean MN or mN"):
        units.lookup_unit("force", "mn")
    assert quantities.parse_quantity("0.5mm/s", "speed") == pytest.approx(5e-4)
    assert math.isclose(quantities.parse_quantity("30deg", "angle"), math.pi / 6)
