"""Optional warm start: behaviour cloning of a classical controller into the agent's actor.

The expert (e.g. ``damper``) drives the training env with Gaussian exploration noise on its
actions (DART-style, so the data covers the states the imperfect clone will visit); every visited
raw observation is labelled with the expert's noise-free action. The VecNormalize observation
statistics are fitted on the data, then the actor's mean is regressed on the labels. The result
is a pure neural policy: no classical controller runs inside it at deployment. RL then fine-tunes
it on the task's reward (see ``freeze_actor_steps`` in :mod:`train.running.callbacks`, which first
lets the critic catch up so the first policy updates use meaningful advantages).

Config (``bc_warmstart`` in the hyperparameter YAML)::

    bc_warmstart: {expert: damper, rounds: 4, noise: 0.1, epochs: 30, learning_rate: 1e-3}
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch as th
from stable_baselines3.common.vec_env import VecEnv, VecNormalize, unwrap_vec_normalize

from agents.residual import BASE_CONTROLLERS


@dataclass(frozen=True)
class BCConfig:
    """Behaviour-cloning warm start (``noise`` in action units; ``rounds``: episodes per env)."""

    expert: str = "damper"
    rounds: int = 3
    noise: float = 0.1
    epochs: int = 30
    batch_size: int = 512
    learning_rate: float = 1e-3
    log_std: float = -2.5  # SAC: its state-dependent log std head is regressed to this value

    def __post_init__(self) -> None:
        if self.expert not in BASE_CONTROLLERS:
            raise ValueError(
                f"bc expert must be one of {sorted(BASE_CONTROLLERS)}, got {self.expert!r}"
            )
        if self.rounds < 1 or self.epochs < 1:
            raise ValueError(f"bc rounds and epochs must be >= 1, got {self.rounds}, {self.epochs}")


def collect(raw_env: VecEnv, config: BCConfig, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(raw observations, expert actions) from ``config.rounds`` episodes per sub-env."""
    expert = BASE_CONTROLLERS[config.expert](raw_env.get_attr("task")[0])
    rng = np.random.default_rng(seed)
    obs = raw_env.reset()
    episodes = np.zeros(raw_env.num_envs, dtype=int)
    observations, labels = [], []
    while episodes.min() < config.rounds:
        action, _ = expert.predict(obs)
        observations.append(obs.copy())
        labels.append(action.copy())
        noisy = np.clip(action + config.noise * rng.standard_normal(action.shape), -1.0, 1.0)
        obs, _, dones, _ = raw_env.step(noisy.astype(np.float32))
        episodes += dones
    return np.concatenate(observations), np.concatenate(labels)


def _actor_mean(policy, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor | None]:
    """(deterministic action, SAC's log std or None) of an SB3 policy, differentiably."""
    actor = getattr(policy, "actor", None)
    if actor is not None and hasattr(actor, "get_action_dist_params"):  # SAC: tanh(mean)
        mean, log_std, _ = actor.get_action_dist_params(obs)
        return th.tanh(mean), log_std
    if actor is not None:  # TD3: tanh-squashed deterministic actor
        return actor(obs), None
    features = policy.extract_features(obs, policy.pi_features_extractor)
    return policy.action_net(policy.mlp_extractor.forward_actor(features)), None


def _bc_loss(policy, obs: th.Tensor, labels: th.Tensor, log_std_target: float) -> th.Tensor:
    action, log_std = _actor_mean(policy, obs)
    loss = th.nn.functional.mse_loss(action, labels)
    if log_std is not None:  # SAC's exploration noise starts small, as PPO's log_std_init does
        loss = loss + 0.1 * th.nn.functional.mse_loss(
            log_std, th.full_like(log_std, log_std_target)
        )
    return loss


def _actor_parameters(policy) -> list:
    actor = getattr(policy, "actor", None)
    if actor is not None:
        return list(actor.parameters())
    return [
        p
        for name, p in policy.named_parameters()
        if not name.startswith(("value_net", "mlp_extractor.value_net", "log_std"))
    ]


def warm_start(model, train_env: VecEnv, config: BCConfig, seed: int, verbose: int = 1) -> dict:
    """Fit the VecNormalize obs statistics and the deterministic action of ``model`` to the expert.

    ``train_env`` is the (VecNormalize-wrapped) training env; returns fit statistics.
    """
    norm = unwrap_vec_normalize(train_env)
    raw_env = norm.venv if norm is not None else train_env
    raw_obs, labels = collect(raw_env, config, seed)
    if isinstance(norm, VecNormalize) and norm.norm_obs:
        norm.obs_rms.mean = raw_obs.mean(axis=0).astype(np.float64)
        norm.obs_rms.var = raw_obs.var(axis=0).astype(np.float64)
        norm.obs_rms.count = float(len(raw_obs))
        obs = norm.normalize_obs(raw_obs)
    else:
        obs = raw_obs
    policy = model.policy
    x = th.as_tensor(obs, dtype=th.float32)
    y = th.as_tensor(labels, dtype=th.float32)
    params = _actor_parameters(policy)
    optim = th.optim.Adam(params, lr=config.learning_rate)
    gen = th.Generator().manual_seed(seed)
    for _ in range(config.epochs):
        perm = th.randperm(len(x), generator=gen)
        for start in range(0, len(x), config.batch_size):
            idx = perm[start : start + config.batch_size]
            loss = _bc_loss(policy, x[idx], y[idx], config.log_std)
            optim.zero_grad()
            loss.backward()
            optim.step()
    with th.no_grad():
        final = float(th.nn.functional.mse_loss(_actor_mean(policy, x)[0], y))
    actor_target = getattr(policy, "actor_target", None)
    if actor_target is not None:  # TD3
        actor_target.load_state_dict(policy.actor.state_dict())
    if verbose:
        print(f"behaviour cloning of {config.expert!r}: {len(x)} samples, action MSE {final:.2e}")
    return {"samples": int(len(x)), "action_mse": final}
