"""tether_env: validated simulator and RL benchmark for spinning three-tether satellite formations.

Layers: ``tether_env.physics`` (dynamics, integrator), ``tether_env.analysis`` (the paper's
closed-form results), ``tether_env.envs`` (Gymnasium tasks). Importing the package registers the
environments ``tether_env/Deploy-v2``, ``Retrieve-v2``, ``DeployStiff-v2`` and ``RetrieveStiff-v2``
(the current task version) and their frozen v1 and v0 predecessors. numba's on-disk cache is
keyed by the package's source (:mod:`tether_env._numba_cache`).
"""

from ._numba_cache import use_source_keyed_cache

use_source_keyed_cache()  # before any compiled function is defined

from ._registration import DEFAULT_ENV_ID, ENV_IDS, register_envs  # noqa: E402

__version__ = "0.1.0"

register_envs()

__all__ = ["DEFAULT_ENV_ID", "ENV_IDS", "__version__", "register_envs"]
