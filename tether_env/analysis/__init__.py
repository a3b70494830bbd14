"""Closed-form results of the paper (steady spin, design limits, deployment, breathing mode).

Paper symbols -> code: mu_i -> ``mass_ratios``; beta'_e, beta'_0 -> ``spin_rate`` (relative to the
orbital frame, units of the orbital rate); lambda_j/l_j -> normalised tension k_j; C -> stiffness_m
(m); C_t = C/l_0. Tether 1 joins satellites 1-2, tether 2 joins 2-3, tether 3 joins 3-1.
Corrections of printed equations are listed in docs/errata.md.
"""

from tether_env.analysis.continuous_spin import equal_mass_tension
from tether_env.analysis.deployment import (
    deployment_critical_spin_rate,
    spin_rate_after_length_change,
)
from tether_env.analysis.equilibrium import (
    EquilibriumGeometry,
    equilibrium_geometry,
    equilibrium_strains,
    stretched_lengths,
    third_tether_length,
)
from tether_env.analysis.steady_spin import (
    critical_spin_rate,
    critical_stiffness,
    critical_stiffness_ratio,
    max_steady_spin_tensions,
    steady_spin_tensions,
)
from tether_env.analysis.triangle_spin import (
    min_steady_spin_tension,
    reconfiguration_is_taut,
    reconfiguration_spin_margin,
    steady_spin_tensions_any,
    triangle_critical_spin_rate,
)
from tether_env.analysis.vibration import breathing_frequency, in_plane_modes

__all__ = [
    "EquilibriumGeometry",
    "breathing_frequency",
    "critical_spin_rate",
    "critical_stiffness",
    "critical_stiffness_ratio",
    "deployment_critical_spin_rate",
    "equal_mass_tension",
    "equilibrium_geometry",
    "equilibrium_strains",
    "in_plane_modes",
    "max_steady_spin_tensions",
    "min_steady_spin_tension",
    "reconfiguration_is_taut",
    "reconfiguration_spin_margin",
    "spin_rate_after_length_change",
    "steady_spin_tensions",
    "steady_spin_tensions_any",
    "stretched_lengths",
    "third_tether_length",
    "triangle_critical_spin_rate",
]
