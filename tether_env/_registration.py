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

TASKS = {
    "Deploy": {**SOFT, **DEPLOY},
    "Retrieve": {**SOFT, **RETRIEVE},
    "DeployStiff": {**STIFF, **DEPLOY},
    "RetrieveStiff": {**STIFF, **RETRIEVE},
}
# The task family (issue 24): new tasks on the same kernel, the reel the only actuator, released
# in version 2 only. Reconfigure: from Deploy's start (the equilateral 500 m triangle, spin U[6,
# 8]) to a target triangle drawn per reset (``tether_env.envs.targets``); ReconfigureStiff: the
# same with the paper's stiffness, as DeployStiff is Deploy's (STIFF).
RECONFIGURE = {
    "initial_lengths_m": (500.0,) * 3,
    "final_lengths_m": (1000.0,) * 3,  # not read: the targets are drawn
    "spin_rate_range": (6.0, 8.0),
    "manoeuvre": "reconfigure",
    "target_lengths_range_m": (500.0, 1000.0),
}
FAMILY_TASKS = {
    "Reconfigure": {**SOFT, **RECONFIGURE},
    "ReconfigureStiff": {**STIFF, **RECONFIGURE},
    # StationKeep: hold Retrieve's 1000 m triangle for 3 orbits (and a quarter orbit to bring the
    # lengths back) near the critical spin on an eccentric orbit (benchmarks/station_keeping.py)
    "StationKeep": {
        **SOFT,
        "initial_lengths_m": (1000.0,) * 3,
        "final_lengths_m": (1000.0,) * 3,
        "spin_rate_range": (0.65, 1.2),
        "eccentricity_range": (0.0, 0.3),
        "duration_orbits_range": (3.0, 3.0),
        "settle_orbits": 0.25,
        "manoeuvre": "station_keep",
    },
}
FAMILY_VERSION = 2
# Every version has the same dynamics, scenarios, action and success; the reward, termination and
# observations are the version's (``tether_env.envs.tasks``; the env docstring's Version History).
# Released versions stay registered unchanged so their results reproduce: each id names its
# version, and the env takes every value the id does not set from that version's module
# (``TASK_CONSTANTS``, ``DEFAULT_WEIGHTS``: ``TaskConfig.for_version``), never from a class
# default. (The modules are not imported here: ``import tether_env`` stays light.)
VERSION_KWARGS = {version: {"version": version} for version in (2, 1, 0)}
ENV_KWARGS = {
    f"tether_env/{name}-v{version}": {**kwargs, **extra}
    for version, extra in VERSION_KWARGS.items()
    for name, kwargs in TASKS.items()
}
ENV_KWARGS.update(
    {
        f"tether_env/{name}-v{FAMILY_VERSION}": {**kwargs, **VERSION_KWARGS[FAMILY_VERSION]}
        for name, kwargs in FAMILY_TASKS.items()
    }
)
ENV_IDS = tuple(ENV_KWARGS)
DEFAULT_ENV_ID = "tether_env/Deploy-v2"


# Gymnasium's passive env checker is off for these ids. Its defect (Gymnasium 1.4.0,
# docs/upstream_gymnasium_checker.md): when the first reset of a gym.make env raises, say for a
# reset option refused by name, the checker keeps no data and the first step after a valid reset
# dies with "TypeError: cannot unpack non-iterable NoneType object". Nothing is lost by turning it
# off: the suite runs Gymnasium's full check_env on every id (tests/envs/test_conformance.py),
# which checks all the passive checker does. gym.make(id, disable_env_checker=False) turns it on.
DISABLE_ENV_CHECKER = True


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
            disable_env_checker=DISABLE_ENV_CHECKER,
        )
