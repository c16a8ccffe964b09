"""Visco-friction rheology of SMC (thesis Ch. 4–5) and the material card.

Descriptors φ (4.32), r (4.33), ε# (4.1), K (4.14); friction σ# (4.2), η (4.4), τ# (4.10),
μ# (4.11); radial squeeze R0 (4.6), R (4.7), Σ (4.12), first order (4.13)/(4.47); evolution
C0 (4.16), k0/(η0K) (Table 4.9) and the evolution law ε# = (ε0# − κε)⁺ e^(−ε), κ = αrC − ε0#
(docs/model.md), which gives (4.13) exactly at constant speed; regimes M (5.1), p_seg (5.2). SI units.
"""
from smcflow.rheology.bundle_geometry import BundleGeometry
from smcflow.rheology.descriptors import (aspect_ratio, bundle_fraction, eps_hash,
                                          shear_modulus_from_K, stiffness_K)
from smcflow.rheology.evolution import (C0, eta0_K, friction_stress, kappa_from_C, network_strain,
                                       relaxation_ratio)
from smcflow.rheology.friction import (friction_coefficient, friction_parameter_H, mu_hash,
                                       sigma_hash, tau_hash)
from smcflow.rheology.material_card import (DEFAULT_CARD_NAME, MaterialCard, card_from_fit, card_path, default_card,
                                            read_card, shipped_cards)
from smcflow.rheology.regimes import M, p_seg
from smcflow.rheology.squeeze import (R0, radius, squeeze_force_analytic, squeeze_force_at_gaps,
                                      squeeze_force_history, squeeze_stress, squeeze_stress_evolved,
                                      squeeze_stress_first_order)

__all__ = [
    "MaterialCard", "BundleGeometry", "card_from_fit", "default_card", "DEFAULT_CARD_NAME", "read_card", "card_path", "shipped_cards",
    "bundle_fraction", "aspect_ratio", "eps_hash", "stiffness_K", "shear_modulus_from_K",
    "sigma_hash", "friction_coefficient", "friction_parameter_H", "tau_hash", "mu_hash",
    "R0", "radius", "squeeze_stress", "squeeze_stress_first_order", "squeeze_stress_evolved",
    "squeeze_force_analytic", "squeeze_force_history", "squeeze_force_at_gaps",
    "C0", "eta0_K", "relaxation_ratio", "kappa_from_C", "network_strain", "friction_stress",
    "M", "p_seg",
]
