"""Physical parameters of the three-tether formation.

Paper nomenclature -> field names:

=============  ===================  ==========================================================
paper          field                meaning
=============  ===================  ==========================================================
mu_i           ``mass_ratios``      m_i / m, i = 1, 2, 3 (sum to 1)
C              ``stiffness_m``      EA / (m Omega^2) in metres
e              ``eccentricity``     orbital eccentricity, 0 <= e < 1
(not in paper) ``damping``          Kelvin-Voigt time constant of the tether material in units
                                    of 1/Omega: tension = EA (eps + damping * d eps / d(Omega t))
                                    while taut. The paper has none (0).
=============  ===================  ==========================================================

Time is measured in units of 1/Omega (Omega = mean orbital rate), lengths in metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validation as check


@dataclass(frozen=True)
class FormationParams:
    """Parameters of the tethered formation and its orbit (frozen; use ``dataclasses.replace``).

    Attributes:
        mass_ratios: (mu_1, mu_2, mu_3), positive, sum 1.
        stiffness_m: C = EA/(m Omega^2) [m], > 0. The paper's Figs 6-8 use 1e8 m; C_t = C/l_t0.
        eccentricity: e in [0, 1). The centre of mass follows a Keplerian orbit.
        damping: Kelvin-Voigt material damping time constant [1/Omega], >= 0. Default 0 (paper).
        gravity_gradient: include the O(1/R^3) tidal acceleration (True, the paper's model). Set
            False only for verification (spin angular momentum is then exactly conserved).
    """

    mass_ratios: tuple[float, float, float] = (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0)
    stiffness_m: float = 1e8
    eccentricity: float = 0.0
    damping: float = 0.0
    gravity_gradient: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass_ratios", tuple(check.mass_ratios(self.mass_ratios).tolist()))
        object.__setattr__(
            self, "stiffness_m", check.positive_float("stiffness_m", self.stiffness_m)
        )
        object.__setattr__(
            self, "eccentricity", check.in_range("eccentricity", self.eccentricity, 0.0, 1.0)
        )
        damping = check.finite_float("damping", self.damping)
        if damping < 0.0:
            raise ValueError(f"damping must be >= 0 (allowed range [0, inf)), got {self.damping!r}")
        object.__setattr__(self, "damping", damping)
        object.__setattr__(self, "gravity_gradient", bool(self.gravity_gradient))

    @property
    def mu(self) -> np.ndarray:
        """Mass ratios as a float64 array of shape (3,)."""
        return np.asarray(self.mass_ratios, dtype=np.float64)

    def stiffness_ratio(self, length_m: float) -> float:
        """C_t = C / l_t0 for a reference unstretched length ``length_m`` [m]."""
        return self.stiffness_m / check.positive_float("length_m", length_m)
