"""Physics core: parameters, reel laws, the compiled integrator, states and simulation.

Imports only numpy, numba and scipy (and ``tether_env.errors``).
"""

from .critical import (
    BoundaryNotBracketedError,
    bisect_boundary,
    simulated_critical_spin_rate,
)
from .equilibrium import (
    SlackStartWarning,
    equilibrium_state,
    perturbed_equilibrium_state,
    steady_spin_unstretched_l30,
)
from .kernel import advance, new_stats
from .orbit import anomaly_from_time, anomaly_rate, tidal_factor, time_from_anomaly
from .params import FormationParams
from .reel import ConstantLengths, CosineLaw, QuinticLaw, ReelLaw, ReelRateOffset, SineLaw
from .simulate import (
    SubstepStats,
    Trajectory,
    default_steps_per_orbit,
    fastest_frequency,
    simulate,
)
from .state import (
    FormationState,
    angular_momentum,
    energy,
    jacobi_integral,
    paper_coordinates,
    state_from_paper,
    strains,
)

__all__ = [
    "BoundaryNotBracketedError",
    "ConstantLengths",
    "CosineLaw",
    "FormationParams",
    "FormationState",
    "QuinticLaw",
    "ReelLaw",
    "ReelRateOffset",
    "SineLaw",
    "SlackStartWarning",
    "SubstepStats",
    "Trajectory",
    "advance",
    "angular_momentum",
    "bisect_boundary",
    "anomaly_from_time",
    "anomaly_rate",
    "default_steps_per_orbit",
    "energy",
    "equilibrium_state",
    "fastest_frequency",
    "jacobi_integral",
    "new_stats",
    "paper_coordinates",
    "perturbed_equilibrium_state",
    "simulate",
    "simulated_critical_spin_rate",
    "state_from_paper",
    "steady_spin_unstretched_l30",
    "strains",
    "tidal_factor",
    "time_from_anomaly",
]
