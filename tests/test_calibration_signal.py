"""The numpy Savitzky–Golay filter and peak finder of calibration equal scipy.signal's."""
from __future__ import annotations

import numpy as np
import pytest

from smcflow.calibration import _signal as S

ss = pytest.importorskip("scipy.signal")


def test_find_peaks_same_peaks_and_prominences_as_scipy():
    rng = np.random.default_rng(0)
    for trial in range(800):
        n = int(rng.integers(3, 300))
        x = [rng.normal(size=n), np.round(rng.normal(size=n) * 3),                  # noise, plateaus
             np.sin(np.linspace(0, 20, n)) + 0.05 * rng.normal(size=n),
             np.repeat(rng.integers(0, 4, size=n // 3 + 1), 3)[:n].astype(float)][trial % 4]
        h, pr = float(rng.uniform(-1, 1)), float(rng.uniform(0, 1.5))
        a, pa = ss.find_peaks(x, height=h, prominence=pr)
        b, pb = S.find_peaks(x, height=h, prominence=pr)
        assert np.array_equal(a, b) and np.array_equal(pa["prominences"], pb["prominences"]), (x, h, pr)


@pytest.mark.parametrize("deriv", [0, 1])
def test_savgol_filter_equals_scipy_to_rounding(deriv):
    rng = np.random.default_rng(1 + deriv)
    for _ in range(100):
        n, w = int(rng.integers(25, 400)), int(rng.integers(2, 12)) * 2 + 1
        x = np.cumsum(rng.normal(size=n))
        X = np.stack([x, x[::-1], 2 * x], axis=1)
        for a, b in ((ss.savgol_filter(x, w, 2, deriv=deriv), S.savgol_filter(x, w, 2, deriv=deriv)),
                     (ss.savgol_filter(X, w, 2, deriv=deriv, axis=0), S.savgol_filter(X, w, 2, deriv=deriv, axis=0))):
            assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a))
        assert np.allclose(ss.savgol_coeffs(w, 2), S.savgol_coeffs(w, 2), rtol=0, atol=1e-14)


def test_the_calibrate_command_does_not_import_scipy_signal_nor_ndimage():
    import subprocess
    import sys
    code = ("import sys, smcflow.cli.calibrate, smcflow.calibration.batch; "
            "print(sorted(m for m in sys.modules if m.startswith(('scipy.signal', 'scipy.ndimage'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_uniform_filter1d_bit_for_bit_as_scipy():
    nd = pytest.importorskip("scipy.ndimage")
    rng = np.random.default_rng(3)
    for _ in range(1500):
        n, size = int(rng.integers(1, 500)), int(rng.integers(1, 60))
        x = np.cumsum(rng.normal(size=n)) * 10 ** rng.uniform(-3, 6)
        assert np.array_equal(nd.uniform_filter1d(x, size, mode="nearest"), S.uniform_filter1d(x, size)), (n, size)
