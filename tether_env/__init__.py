"""tether_env: validated simulator and RL benchmark for spinning three-tether satellite formations.

Layers: ``tether_env.physics`` (dynamics, integrator), ``tether_env.analysis`` (the paper's
closed-form results), ``tether_env.envs`` (Gymnasium tasks). Importing the package registers the
environments ``tether_env/Deploy-v0``, ``Retrieve-v0``, ``DeployStiff-v0`` and ``RetrieveStiff-v0``.
"""

from ._registration import ENV_IDS, register_envs

__version__ = "0.1.0"

register_envs()

__all__ = ["ENV_IDS", "__version__", "register_envs"]
