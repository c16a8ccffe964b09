"""What the realistic records allow: the best any calibrator can do on issue 13's 200-record floor.

Issue 13 asks that, on 200 randomised realistic records (``smcflow.calibration.press_records``),
≥ 97 % calibrate within 10 % (μ), 5 % (μ0#) and max(15 % k0, 5 % μ0# ε̇0), and that every other
record be refused with a reason. This study bounds that from above with an **ideal calibrator**:
it is given the true gap history h(t), the true flow window P2–P3 and the true compliance, so that
only the generator's white force noise (10–60 N per sample, 10 Hz – 1 kHz) and the stated
uncertainty of the films (0.1 mm ± 10 µm, 1σ; the calibrator is told 0.1 mm) remain — each case
also with the films known exactly. The
model is linear in (μ, μ0#, k0) along the record's own h(t) (docs/model.md), so least squares on
the force is efficient and its covariance is the Cramér–Rao bound Cov = σ_F² (AᵀA)⁻¹, A = πR² ∂Σ/∂p
(``smcflow.calibration.fit.jacobian``). Each record's probability of falling within the tolerances
follows by sampling that Gaussian; the best any refusal rule can do is to refuse the records in
the order of that probability (an oracle: a real calibrator only has estimates of it).

Run: ``python benchmarks/calibration_information_limit.py [--seeds 20261216 1 2]``; writes
``benchmarks/results/calibration_information_limit.json`` and ``.md``.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from smcflow.calibration import press_records as P

RESULTS = Path(__file__).resolve().parent / "results"
N_RECORDS = 200


def within_probabilities(seed: int, n: int = N_RECORDS, films_se: float | None = None) -> np.ndarray:
    """P(within the floor's tolerances) of each record of the floor test's sequence (``seed``), for
    the ideal calibrator (:func:`smcflow.calibration.press_records.ideal_within_probability`;
    ``films_se`` 0: the films known exactly, None: their stated uncertainty)."""
    rng = np.random.default_rng(seed)
    mc = np.random.default_rng(0)
    out = np.empty(n)
    for i in range(n):
        spec = P.random_spec(rng)
        raw = P.press_record(spec, rng)
        P.compliance_record(spec, rng)            # the floor test draws it too: same sequence
        out[i] = P.ideal_within_probability(spec, raw, mc, films_se=films_se)
    return out


def trade_off(p: np.ndarray) -> list[dict]:
    """Within share and expected unrefused outliers when the k least likely records are refused."""
    q = np.sort(p)
    n = q.size
    rows = []
    for k in range(0, n // 10 + 1):
        kept = q[k:]
        rows.append({"refused": k / n, "within": float(kept.sum() / n),
                     "outliers": float((1 - kept).sum() / n)})
    return rows


def at_within(rows: list[dict], share: float) -> dict:
    """The row with the most refusals that still keeps ``share`` within (the fewest outliers)."""
    ok = [r for r in rows if r["within"] >= share]
    return ok[-1] if ok else rows[0]


def _summary(p: np.ndarray) -> dict:
    rows = trade_off(p)
    best97 = at_within(rows, 0.97)
    clean = next((r for r in rows if r["outliers"] * N_RECORDS <= 0.05), rows[-1])
    return {"records": int(p.size), "expected_within_no_refusal": float(p.mean()),
            "at_97_percent_within": best97, "fewest_outliers_in_table": clean, "trade_off": rows}


def _lines(title: str, d: dict) -> list[str]:
    rows, b, c = d["trade_off"], d["at_97_percent_within"], d["fewest_outliers_in_table"]
    n = N_RECORDS
    out = [f"## {title}", "", "| refused | within | unrefused outside | per 200 records |", "|---|---|---|---|"]
    for r in rows[:: max(1, len(rows) // 12)]:
        out.append(f"| {100 * r['refused']:.2f} % | {100 * r['within']:.2f} % | {100 * r['outliers']:.2f} % | "
                   f"{r['outliers'] * n:.2f} |")
    out += ["", f"- No refusal: {100 * d['expected_within_no_refusal']:.2f} % within.",
            f"- Keeping ≥ 97 % within: at best {100 * b['refused']:.2f} % refused and {b['outliers'] * n:.2f} "
            f"records outside without a refusal per 200 (expected): a run of 200 records meets the floor "
            f"(none outside) with probability e^(−{b['outliers'] * n:.2f}) = {np.exp(-b['outliers'] * n):.2f}.",
            f"- Fewest outside in the table (refusing up to 10 %): {c['outliers'] * n:.2f} per 200 with "
            f"{100 * c['refused']:.2f} % refused, {100 * c['within']:.2f} % within.", ""]
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="*", default=[20261216, 1, 2])
    a = ap.parse_args()
    t0 = time.perf_counter()
    doc = {"seeds": a.seeds, "load": os.getloadavg()}
    lines = ["# The ideal calibrator on issue 13's realistic records", "",
             f"`python benchmarks/calibration_information_limit.py` (seeds {', '.join(map(str, a.seeds))}, "
             f"{N_RECORDS} records each: the floor test's sequences). The ideal calibrator knows h(t), the "
             "flow window and the compliance; the force noise's covariance is the Cramér–Rao bound; the "
             "films are either known or known to their stated ±10 µm. Refusals: an oracle that refuses "
             "the records least likely to be within, in that order (a real calibrator only estimates it).", ""]
    for key, fse, title in (("films_known", 0.0, "Films known exactly"),
                            ("films_stated", None, "Films known to their stated uncertainty (0.1 mm ± 10 µm)")):
        probabilities = {s: within_probabilities(s, films_se=fse) for s in a.seeds}   # once per seed
        per_seed = {s: _summary(p) for s, p in probabilities.items()}
        both = _summary(np.concatenate(list(probabilities.values())))
        doc[key] = {"all": both, "per_seed": {str(s): {k: v for k, v in d.items() if k != "trade_off"}
                                              for s, d in per_seed.items()}}
        lines += _lines(f"{title}: {len(a.seeds)} × {N_RECORDS} records", both)
        lines += ["Per seed, keeping ≥ 97 % within: " + "; ".join(
            f"{s}: {d['at_97_percent_within']['outliers'] * N_RECORDS:.2f} outside per 200 "
            f"(P(none) = {np.exp(-d['at_97_percent_within']['outliers'] * N_RECORDS):.2f})"
            for s, d in per_seed.items()), ""]
    doc["seconds"] = time.perf_counter() - t0
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "calibration_information_limit.json").write_text(json.dumps(doc, indent=1))
    (RESULTS / "calibration_information_limit.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
