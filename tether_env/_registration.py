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

V0_KWARGS = {
    "Deploy": {**SOFT, **DEPLOY},
    "Retrieve": {**SOFT, **RETRIEVE},
    "DeployStiff": {**STIFF, **DEPLOY},
    "RetrieveStiff": {**STIFF, **RETRIEVE},
}
# v1: same dynamics, scenarios and action; the v1 reward, termination and observation (see the
# env docstring's Version History). v0 stays registered unchanged so its results reproduce.
V1 = {"version": 1, "phase_per_step_rad": 0.8}
ENV_KWARGS = {
    **{f"tether_env/{name}-v1": {**kwargs, **V1} for name, kwargs in V0_KWARGS.items()},
    **{f"tether_env/{name}-v0": dict(kwargs) for name, kwargs in V0_KWARGS.items()},
}
ENV_IDS = tuple(ENV_KWARGS)
DEFAULT_ENV_ID = "tether_env/Deploy-v1"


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
