"""``python -m smcflow.cli`` is the ``smcflow`` command: same program name, messages and exit codes."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "smcflow.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def test_python_m_smcflow_cli_runs_the_command(tmp_path):
    r = _run("--help", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Usage: smcflow ")
    assert "squeeze" in r.stdout


def test_python_m_smcflow_cli_reports_a_mistake_as_smcflow_does(tmp_path):
    r = _run("squeeze", "--fidelity", "analytic", "--mu", "1000", "--h0", "6mm", "--h-end", "2mm",
             "--R0", "50mm", "--speed", "-1mm/s", cwd=tmp_path)
    assert r.returncode == 2
    errors = [line for line in r.stderr.splitlines() if line.startswith("error:")]
    assert errors == ["error: smcflow squeeze: Invalid value for '--speed': expected a positive value "
                      "(a press speed, m/s), got -0.001"], r.stderr
    assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []
