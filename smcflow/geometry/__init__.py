"""Integral-geometry descriptors of random stacks (thesis §2.3): r, α, c, φ*, populations; bundle sections.

See docs/design.md §2–3.
"""
from smcflow.geometry.angular_factor import (angular_factor, angular_factor_cos, angular_factor_density,
                                             angular_factor_sin_gamma, angular_factor_uniform,
                                             angular_factor_uniform_std)
from smcflow.geometry.aspect_ratio import (aspect_ratio, aspect_ratio_elliptical, aspect_ratio_planar,
                                           aspect_ratio_surface, aspect_ratio_tape, generalised_dimensions)
from smcflow.geometry.population import (bidisperse_fractions, measuring_operator, phase_equilibrium,
                                         population_equilibrium, solve_lagrangian)
from smcflow.geometry.section import section_properties
from smcflow.geometry.shape_parameter import (expected_crossings, shape_parameter_convex,
                                              shape_parameter_from_crossings, shape_parameter_tape)
from smcflow.geometry.volume_fraction import (bulky_fraction, bulky_fraction_convex, bulky_fraction_disks,
                                              bulky_fraction_fibres, bulky_fraction_spheres, bulky_fraction_tapes,
                                              bulky_thickness, bundles_per_layer, packed_fraction_planar,
                                              packed_fraction_spheres)

__all__ = [
    "angular_factor", "angular_factor_cos", "angular_factor_density", "angular_factor_uniform",
    "angular_factor_uniform_std", "angular_factor_sin_gamma",
    "aspect_ratio", "aspect_ratio_planar", "aspect_ratio_surface", "aspect_ratio_elliptical", "aspect_ratio_tape",
    "generalised_dimensions",
    "shape_parameter_convex", "shape_parameter_tape", "shape_parameter_from_crossings", "expected_crossings",
    "bulky_fraction", "bulky_fraction_fibres", "bulky_fraction_disks", "bulky_fraction_tapes",
    "bulky_fraction_convex", "bulky_fraction_spheres", "packed_fraction_spheres", "packed_fraction_planar",
    "bulky_thickness", "bundles_per_layer",
    "measuring_operator", "solve_lagrangian", "bidisperse_fractions", "phase_equilibrium",
    "population_equilibrium",
    "section_properties",
]
