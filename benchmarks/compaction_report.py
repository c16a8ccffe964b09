"""Render benchmarks/results/compaction_benchmark.json as a Markdown table (compaction_benchmark_table.md)."""
import json
from pathlib import Path

R = Path(__file__).resolve().parent / "results"
d = json.loads((R / "compaction_benchmark.json").read_text())
L = ["# Compaction benchmark (generated from compaction_benchmark.json)", "",
     f"machine: {d['machine']['cpus']} cores, load average at start {d['machine']['load']}", ""]
for c in d.get("compare", []):
    b, o = c["listing"], c["smcflow_exact_own_phi"]
    runs = f" (median of {len(o['walls_s'])}: {', '.join(f'{w:.2f}' for w in o['walls_s'])})" if "walls_s" in o else ""
    L += [f"## {c['n']} bundles, shear, same bundles, every crossing (listing --reduction 0)", "",
          "| run | wall s | events | mean force N (f > 1e-9 max) |", "|---|---|---|---|",
          f"| listing | {b['wall_s']:.2f} | {b['events']} | {c['mean_force_listing']:.6f} |",
          f"| smcflow, listing's rule (bonded, no release) | {c['smcflow_listing_rule']['wall_s']:.2f} | "
          f"{c['smcflow_listing_rule']['events']} | {c['mean_force_smcflow_listing_rule']:.6f} "
          f"({100 * c['rel_diff_listing_rule']:+.3f} %) |",
          f"| smcflow, exact path (release) | {c['smcflow_exact']['wall_s']:.2f} | {c['smcflow_exact']['events']} | "
          f"{c['mean_force_smcflow_exact']:.6f} ({100 * c['rel_diff_exact']:+.3f} %) |",
          f"| smcflow exact, own platen (no clearance) to φ = 30 %{runs} | {o['wall_s']:.2f} | {o['events']} | {o['mean_contact_force']:.4f} (contacts only) |",
          *([f"| same, contact-space formulation (network=False) | {c['smcflow_exact_own_phi_contact_space']['wall_s']:.2f} | "
             f"{c['smcflow_exact_own_phi_contact_space']['events']} | "
             f"{c['smcflow_exact_own_phi_contact_space']['mean_contact_force']:.4f} |"]
            if "smcflow_exact_own_phi_contact_space" in c else []),
          "", f"distinct event φ values: listing {c['phi_path_distinct_listing']}, smcflow listing-rule "
          f"{c['phi_path_distinct_ours']}, common (to 1e-9) {c['phi_path_common']}; "
          f"speed-up on the same problem: **{c['speedup_same_problem']:.1f}×**", ""]
if "listing_default_600" in d:
    L += [f"listing default (own bundles, crossings < 20 layers): {d['listing_default_600']['wall_s']:.1f} s, "
          f"{d['listing_default_600']['events']} events; smcflow (every crossing) is "
          f"**{d['speedup_vs_listing_default']:.1f}×** faster", ""]
for r in d.get("default_repeat", []):
    L += [f"repeat (`--only-default`): listing default {r['listing']['wall_s']:.1f} s; smcflow median of "
          f"{len(r['smcflow']['walls_s'])} runs {r['smcflow']['wall_s']:.2f} s "
          f"(runs {', '.join(f'{w:.2f}' for w in r['smcflow']['walls_s'])}) → **{r['speedup']:.1f}×**", ""]
if "reduced_600" in d:
    r = d["reduced_600"]
    L += [f"## The listing's default problem: crossings < {r['max_layer_gap']} layers apart, same 600 bundles", "",
          f"listing {r['listing']['wall_s']:.1f} s ({r['listing']['events']} events, {r['listing']['dofs']} DoFs); smcflow "
          f"`max_layer_gap={r['max_layer_gap']}` to the same platen travel {r['smcflow_same_travel']['wall_s']:.2f} s → "
          f"**{r['speedup_same_problem']:.1f}×**. To 30 % without clearance: {r['smcflow_reduced_30']['wall_s']:.2f} s, mean "
          f"force {100 * r['mean_force_reduced_vs_full']:+.2f} % vs every crossing "
          f"({r['smcflow_full_30']['wall_s']:.2f} s); {r['dropped_interpenetrating']} of the {r['dropped']} dropped "
          f"crossings interpenetrate (smallest gap {r['dropped_min_gap_over_e']:.2f} e).", ""]
if "timoshenko_equal_phi" in d:
    t = d["timoshenko_equal_phi"]
    L += ["## Timoshenko Ψ = 0.3 at equal φ", "",
          f"listing ({t['listing']['events']} events, to φ = {t['listing']['phi_final']:.4f}): {t['listing']['wall_s']:.1f} s; "
          f"smcflow to the same platen travel: {t['smcflow']['wall_s']:.1f} s → **{t['speedup']:.1f}×**", ""]
if "timoshenko_600_to_30" in d:
    t = d["timoshenko_600_to_30"]
    L += [f"smcflow Timoshenko Ψ = 0.3, 600 bundles, 4 % → 30 %: {t['wall_s']:.1f} s, {t['events']} events, "
          f"{t['releases']} releases, max RSS {t['maxrss_mb']:.0f} MB", ""]
L += ["fibermat 1.0.12: benchmarks/results/compaction_vs_fibermat.md", ""]
for key, title, exponent in (("scale", "shear", "scale_exponent"),
                             ("scale_timoshenko", "Timoshenko Ψ = 0.3", "scale_timoshenko_exponent")):
    if d.get(key):
        L += [f"## Scale ({title}, 30 %)", "", "| N | L mm | wall s | events | max RSS MB (own process) |",
              "|---|---|---|---|---|"]
        L += [f"| {s['n']} | {1e3 * s['size']:.1f} | {s['wall_s']:.1f} | {s['events']} | {s['maxrss_mb']:.0f} |"
              for s in d[key]]
        if exponent in d:
            L += ["", f"fitted exponent: time ∝ N^{d[exponent]:.2f}", ""]
(R / "compaction_benchmark_table.md").write_text("\n".join(L) + "\n")
print("\n".join(L))
