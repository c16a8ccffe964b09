"""Side-by-side with the thesis's own generator (Appendix I.4, reconstructed in
``../shared/baselines/thesis_appendix_I.py``) on the same bundles.

The baseline is run in a subprocess with ``--input bundles.npz --reduction 0``: once up to its
mesh step (``# ~~~ I.5 Mesh ~~~``) to read its crossing table, and once whole with
``--phimax 0`` (no compaction event) for its JSON summary. It needs pandas (a test dependency).
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smcflow.mesostructure import stack_bundles

import os

BASELINE = Path(__file__).resolve().parents[2] / "shared" / "baselines" / "thesis_appendix_I.py"

# The thesis's listing is reference material kept beside the repository (../shared), not in it: a
# fresh clone skips these tests with the reason; in CI (CI set) the listing must be there and they run.
pytestmark = pytest.mark.skipif(
    not BASELINE.is_file() and not os.environ.get("CI"),
    reason=f"the thesis's Appendix I listing is not at {BASELINE} (reference material outside the "
           "repository; CI provides it)")

# runs the unmodified baseline source up to its mesh step and saves its crossing table
_RUN_STACKING = r'''
import sys, numpy as np
src = open(sys.argv[1]).read()
head = src.split("# ~~~ I.5 Mesh ~~~")[0]
out = sys.argv[2]
sys.argv = [sys.argv[1]] + sys.argv[3:]
g = {"__name__": "thesis_appendix_I"}
exec(compile(head, sys.argv[0], "exec"), g)
np.savez(out, pairs=g["intersection_ids"], sint=g["sint"], layer=g["layer"])
'''

NEAR_VERTICAL = 1e-6   # rad from π/2: tan() of the baseline loses ~1e-6 m there
GRAZING = 1e-9         # m from a bundle end: inclusive end tests may differ


@pytest.fixture(scope="module")
def same_bundles(tmp_path_factory):
    import pandas  # noqa: F401  (the baseline needs it: a test dependency, fail loudly if missing)
    assert BASELINE.exists(), f"baseline not found at {BASELINE}"
    rng = np.random.default_rng(7)
    n, L, l = 300, 50e-3, 25e-3
    x, y, th = rng.random(n) * L, rng.random(n) * L, rng.random(n) * np.pi
    th[::30] = np.pi / 2          # exactly vertical: singular for y = tan(θ) x + b
    th[7::30] = np.pi / 2 + 1e-9  # near-vertical
    th[5::30] = 0.0               # parallel to the x axis
    d = tmp_path_factory.mktemp("baseline")
    np.savez(d / "bundles.npz", x=x, y=y, theta=th, length=np.full(n, l))
    args = ["--input", str(d / "bundles.npz"), "--size", str(L), "--reduction", "0"]
    r = subprocess.run([sys.executable, "-c", _RUN_STACKING, str(BASELINE), str(d / "out.npz"), *args],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    j = subprocess.run([sys.executable, str(BASELINE), *args, "--phimax", "0", "--json"],
                       capture_output=True, text=True, timeout=300)
    assert j.returncode == 0, j.stderr
    ours = stack_bundles(x, y, th, np.full(n, l), 1e-3, 0.1e-3, L)
    return ours, dict(np.load(d / "out.npz")), json.loads(j.stdout.strip().splitlines()[-1]), th


def _allowed(k, th, ab, length=25e-3):
    i, j = k
    vert = abs(th[i] - np.pi / 2) < NEAR_VERTICAL or abs(th[j] - np.pi / 2) < NEAR_VERTICAL
    graze = min(ab[0], ab[1], length - ab[0], length - ab[1]) < GRAZING
    return vert or graze


def test_same_crossing_pairs_and_abscissae_as_the_thesis_generator(same_bundles):
    ours, base, _, th = same_bundles
    mine = {tuple(p): a for p, a in zip(ours.pairs.tolist(), ours.abscissae.tolist())}
    theirs = {}
    for p, a in zip(base["pairs"].tolist(), base["sint"].tolist()):
        theirs.setdefault(tuple(p), []).append(a)
    assert set(mine) == set(theirs)  # the same crossing pairs (i < j)
    differences = []
    for k, a in mine.items():
        rows = theirs[k]
        err = min(max(abs(a[0] - b[0]), abs(a[1] - b[1])) for b in rows)
        if len(rows) > 1 or err > 1e-9:
            differences.append((k, len(rows), err))
    # every difference is a near-vertical (or grazing) case where the baseline's tan() is wrong:
    # abscissae off by up to ~1e-5 m, or the same crossing kept twice from two periodic copies
    listed = [(k, rows, err) for k, rows, err in differences if not _allowed(k, th, mine[k])]
    assert listed == [], f"differences outside near-vertical/grazing cases: {listed[:5]}"
    # ... and they do occur: this is what the robust test fixes
    assert len(differences) > 0
    print(f"\n{len(mine)} crossings agree to 1e-9 m except {len(differences)} near-vertical ones "
          f"(max abscissa error {max(e for _, _, e in differences):.2e} m, "
          f"{sum(r > 1 for _, r, _ in differences)} duplicated by the baseline)")


def test_same_layers_and_summary_as_the_thesis_generator(same_bundles):
    ours, base, summary, _ = same_bundles
    assert np.array_equal(ours.layer, base["layer"])
    assert summary["layers"] == ours.descriptors["layers"]
    assert summary["phi0"] == pytest.approx(ours.descriptors["phi_bulky"], rel=1e-12)
    # the baseline's count includes its periodic duplicates of near-vertical crossings
    dup = base["pairs"].shape[0] - np.unique(base["pairs"], axis=0).shape[0]
    assert summary["intersections"] == ours.descriptors["crossings"] + dup
