import numpy as np
import pytest

from tether_env.physics import FormationParams, equilibrium_state


@pytest.fixture(scope="session")
def paper_params() -> FormationParams:
    """Equal masses, C_t = 1e5 at 1 km (the paper's Figs 2-4)."""
    return FormationParams(stiffness_m=1e8)


@pytest.fixture(scope="session")
def paper_state(paper_params):
    return equilibrium_state(paper_params, 0.6, (1000.0, 1000.0, 1000.0))


TWO_PI = 2 * np.pi
