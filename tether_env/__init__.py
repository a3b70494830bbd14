"""tether_env: validated simulator and RL benchmark for spinning three-tether satellite formations.

Layers: ``tether_env.physics`` (dynamics, integrator), ``tether_env.analysis`` (the paper's
closed-form results), ``tether_env.envs`` (Gymnasium tasks). Importing the package registers the
environments ``tether_env/Deploy-v1``, ``Retrieve-v1``, ``DeployStiff-v1`` and ``RetrieveStiff-v1``
(the current task version) and their frozen v0 predecessors.
"""

from ._registration import DEFAULT_ENV_ID, ENV_IDS, register_envs

__version__ = "0.1.0"

register_envs()

__all__ = ["DEFAULT_ENV_ID", "ENV_IDS", "__version__", "register_envs"]
