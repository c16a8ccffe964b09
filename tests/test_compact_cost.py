"""``smcflow compact``'s memory and time estimate against the benchmark's measured runs.

The estimate decides whether a run starts unasked (a day, 80 % of the memory: ``smcflow.job_size``)
and is what a user is told before a long run. It is fitted to the benchmark's runs; if the solver or
the benchmark changes, these measurements change and this test says whether the cost model still
holds (within a factor of 2.5 either way, the spread of this shared machine's speed over a day).
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from smcflow.cli import compact as cli_compact
from smcflow.cli.main import cli
from smcflow.geometry import expected_crossings

RESULTS = Path(__file__).resolve().parents[1] / "benchmarks" / "results"


def _measured():
    """(model, mode, n, size m, wall s, peak RSS MB) of the benchmark's runs from 1200 bundles on."""
    bench = json.loads((RESULTS / "compaction_benchmark.json").read_text())
    rows = [("shear", "events", r) for r in bench["scale"]]
    rows += [("timoshenko", "events", r) for r in bench.get("scale_timoshenko", [])]
    sampled = json.loads((RESULTS / "compaction_sampled.json").read_text())["rows"]
    rows += [("shear", "sampled", r["sampled"]) for r in sampled]
    return [(m, mode, r["n"], r["size"], r["wall_s"], r["maxrss_mb"]) for m, mode, r in rows if r["n"] >= 1200]


def test_the_benchmark_measured_every_costed_path():
    kinds = {(m, mode) for m, mode, *_ in _measured()}
    assert {("shear", "events"), ("shear", "sampled"), ("timoshenko", "events")} <= kinds
    assert max(n for m, mode, n, *_ in _measured() if (m, mode) == ("shear", "events")) >= 20000


@pytest.mark.parametrize("row", _measured(), ids=lambda r: f"{r[0]}-{r[1]}-{r[2]}")
def test_the_estimate_follows_the_measured_runs(row):
    model, mode, n, size, wall, rss_mb = row
    memory, seconds, words = cli_compact.cost_estimate(n, expected_crossings(n, 25e-3, size), model, mode)
    assert 1 / 2.5 <= seconds / wall <= 2.5, (seconds, wall, words)
    assert memory >= 0.5 * rss_mb * 1e6, (memory, rss_mb)      # the peak, Python and numba included


def test_a_run_of_days_is_refused_with_its_estimate():
    r = CliRunner().invoke(cli, ["compact", "--model", "timoshenko", "--young", "5.625TPa", "--n", "20000",
                                 "--size", "288.7mm", "--json", "-"])
    assert r.exit_code != 0
    message = str(r.exception) + r.output
    assert "days on one core" in message and "--allow-large" in message and "crossings^" in message


def test_a_long_run_says_how_long_it_will_take(monkeypatch, tmp_path):
    monkeypatch.setattr(cli_compact, "LONG_SECONDS", 0.0)
    r = CliRunner().invoke(cli, ["compact", "--n", "20", "--length", "5mm", "--size", "10mm",
                                 "--json", str(tmp_path / "c.json")])
    assert r.exit_code == 0, r.output
    assert "compacting 20 bundles" in r.output and "on one core (measured:" in r.output
    quiet = CliRunner().invoke(cli, ["compact", "--n", "20", "--length", "5mm", "--size", "10mm", "--quiet",
                                     "--json", str(tmp_path / "q.json")])
    assert quiet.exit_code == 0 and "on one core" not in quiet.output
