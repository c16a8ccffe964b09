"""The reader's column-wise judgement (cell shapes) gives what the cell-by-cell rules give.

:mod:`smcflow.calibration._sniff` judges a whole column by the distinct shapes of its cells
(digits 1–9 folded to 9); these tests draw random columns — plain numbers of either mark,
grouped numbers, exponents, blanks, text, signs, quoted newlines, non-ASCII digits — and compare
every column-wise answer (decimal mark and its refusals, numbers, first non-number, first blank)
with the cell-by-cell definition, message for message.
"""
from __future__ import annotations

import random

import numpy as np
import pytest

from smcflow.calibration import _sniff
from smcflow.errors import InputError

ODD = ["", " ", "abc", "nan", "1.2.3", "1,234.5", "1.234,5", "--1", "+1", "1e5", "1,5e-3", "１.5", "٣,٥",
       "1.\n2", "1_0", "inf", ",", ".", "1 2", "0.000", "1.000.000", "12,34.5", "+0,5E+3"]


def _cell(rnd):
    if rnd.random() < 0.05:
        return rnd.choice(ODD)
    s = rnd.choice(["", "-", "+", ""]) + rnd.choice(["0", "1", "12", "123", "1234", "5", "07", "999"])
    r = rnd.random()
    if r < 0.4:
        s += "." + rnd.choice(["", "5", "25", "234", "2345", "000"])
    elif r < 0.7:
        s += "," + rnd.choice(["", "5", "25", "234", "2345", "000"])
    if rnd.random() < 0.1:
        s += rnd.choice(["e5", "E-03", "e+2"])
    return " " + s + "\t" if rnd.random() < 0.1 else s


def _columns(rnd):
    cols = []
    for c in range(rnd.randint(1, 3)):
        n = rnd.randint(0, 12)
        if rnd.random() < 0.4:      # a column of one mark, as exports write them, maybe one odd cell
            mark = rnd.choice(".,")
            cells = [f"{rnd.randint(0, 2000)}{mark}{rnd.randint(0, 999):0{rnd.randint(1, 4)}d}" for _ in range(n)]
            if n and rnd.random() < 0.5:
                cells[rnd.randrange(n)] = _cell(rnd)
        else:
            cells = [_cell(rnd) for _ in range(n)]
        cols.append((cells, rnd.randint(1, 40), f"C{c}"))
    return cols


def _outcome(f):
    try:
        return "ok", f()
    except InputError as e:
        return "refused", str(e)


@pytest.mark.parametrize("seed", range(2))
def test_decimal_mark_and_numbers_column_wise_equal_cell_by_cell(seed):
    rnd = random.Random(seed)
    for _ in range(500):
        cols = _columns(rnd)
        cells = [(c, line + k, name) for cs, line, name in cols for k, c in enumerate(cs)]
        kw = dict(declared=rnd.choice([None, None, ".", ","]), delimiter=rnd.choice([",", ";", None]))
        by_cell = _outcome(lambda: _sniff.decide_decimal(cells, "f", **kw))
        assert _outcome(lambda: _sniff.decide_decimal_columns(cols, "f", **kw)) == by_cell, (cols, kw)
        if by_cell[0] != "ok":
            continue
        dec, grp = by_cell[1]
        for cs, line, name in cols:
            got = _outcome(lambda: _sniff.to_floats(cs, dec, grp, "f", line, name))
            # the cell-by-cell conversion: float() of each cell under the marks, or the first refusal
            want = []
            for k, c in enumerate(cs):
                ok, s = _sniff._convertible(c, dec, grp)
                if not ok:
                    want = None
                    break
                want.append(float(s))
            if want is None:
                assert got[0] == "refused" or (dec == "." and grp is None), (cs, dec, grp, got)
            else:
                assert got[0] == "ok" and np.array_equal(got[1], np.array(want, float)), (cs, dec, grp, got)


@pytest.mark.parametrize("seed", range(1))
def test_number_helpers_column_wise_equal_cell_by_cell(seed):
    rnd = random.Random(100 + seed)
    for _ in range(1000):
        cells = [_cell(rnd) for _ in range(rnd.randint(0, 10))] + rnd.choice([[], ["", "x"]])
        rnd.shuffle(cells)
        lead = next((k for k, c in enumerate(cells) if not _sniff.is_number(c)), len(cells))
        assert _sniff.leading_numbers(cells) == lead, cells
        assert _sniff.count_numbers(cells) == sum(_sniff.is_number(c) for c in cells), cells
        assert _sniff.first_blank(cells) == next((k for k, c in enumerate(cells) if not c.strip()), None), cells
        rows = [cells[i:i + 3] for i in range(0, len(cells), 3)] + [[]]
        assert _sniff.text_rows(rows) == [i for i, r in enumerate(rows)
                                          if not all(not c.strip() or _sniff.is_number(c) for c in r)], rows
