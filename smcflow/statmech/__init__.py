"""Statistical mechanics of contact forces in fibre stacks (thesis §3.4.2.1, App. 3.B).

See docs/design.md §3: mean force f#(λ; Ψ) (3.31)/(3.33), packing stress Σ(λ; Ψ) (3.39)/(3.40),
exponential force law (3.27)/(3.149), Gamma law of sums (3.150), fits of simulated forces and the
contact stiffness K of (4.2).
"""
from smcflow.statmech.fits import ForceFit, contact_stiffness, fit_forces, ks_exponential
from smcflow.statmech.force_law import exponential_cdf, exponential_pdf, gamma_sum_cdf, gamma_sum_pdf
from smcflow.statmech.mean_force import (mean_contact_force, mean_contact_force_series,
                                         normalized_mean_force, stretch_ratio)
from smcflow.statmech.packing_stress import normalized_packing_stress, packing_stress

__all__ = [
    "mean_contact_force", "mean_contact_force_series", "normalized_mean_force", "stretch_ratio",
    "normalized_packing_stress", "packing_stress",
    "exponential_pdf", "exponential_cdf", "gamma_sum_pdf", "gamma_sum_cdf",
    "ForceFit", "fit_forces", "ks_exponential", "contact_stiffness",
]
