"""Registration of the Gymnasium ids (entry points and native vector entry points)."""

from __future__ import annotations

import gymnasium as gym

DEPLOY = {
    "initial_lengths_m": (500.0,) * 3,
    "final_lengths_m": (1000.0,) * 3,
    "spin_rate_range": (6.0, 8.0),
}
RETRIEVE = {
    "initial_lengths_m": (1000.0,) * 3,
    "final_lengths_m": (500.0,) * 3,
    "spin_rate_range": (0.8, 1.75),
}
SOFT = {"stiffness_m": 1e6, "control_interval_deg": 1.0, "spin_rate_error_scale": 1e-2}
STIFF = {"stiffness_m": 1e8, "control_interval_deg": 0.1, "spin_rate_error_scale": 1e-3}

ENV_KWARGS = {
    "tether_env/Deploy-v0": {**SOFT, **DEPLOY},
    "tether_env/Retrieve-v0": {**SOFT, **RETRIEVE},
    "tether_env/DeployStiff-v0": {**STIFF, **DEPLOY},
    "tether_env/RetrieveStiff-v0": {**STIFF, **RETRIEVE},
}
ENV_IDS = tuple(ENV_KWARGS)


def register_envs() -> None:
    """Register every env id (idempotent)."""
    for env_id, kwargs in ENV_KWARGS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="tether_env.envs.formation_env:TetherFormationEnv",
            vector_entry_point="tether_env.envs.vector_env:TetherFormationVectorEnv",
            kwargs=dict(kwargs),
            disable_env_checker=False,
        )
