"""The benchmark's evaluation protocol: held-out seeds, episodes and the per-policy summary.

Every table of the benchmark (``train.evaluate``, run reports, docs/results.md) scores a policy
the same way: one episode per sub-env of the registered env's native vector env, episode i reset
with seed ``HELD_OUT_SEED + i`` (training and EvalCallback seeds lie below that range, see
``train/seeds.py``), the deterministic action of any SB3-style predictor
(``predict(obs, deterministic=True)``), and :func:`summarize` of the per-episode metrics. This
module imports no deep-learning stack, so ``import tether_env`` stays light.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from .physics.state import to_orbital_frame

HELD_OUT_SEED = 2_000_000
TEST_SEED = 3_000_000  # unit tests of the shipped agents: seeds TEST_SEED + i

EPISODE_KEYS = (
    "is_success",
    "slack_fraction",
    "ripple",
    "max_strain",
    "min_strain",
    "final_length_error_m",
    "termination_reason",
    "episode_steps",
)


@dataclass
class Trace:
    """One episode of one policy, row 0 of the batch: theta [rad], lengths [m], strain,
    orbital-frame positions (steps, 3 satellites, x0 y0 z0) [m]."""

    theta: list = field(default_factory=list)
    lengths: list = field(default_factory=list)
    strain: list = field(default_factory=list)
    position: list = field(default_factory=list)

    def record(self, env) -> None:
        """Append sub-env 0 of ``env`` (a ``TetherFormationVectorEnv``)."""
        try:
            params, state = env.formation_state(0)
        except ValueError:  # the state went non-finite: the trace ends at the last finite one
            return
        self.theta.append(state.anomaly_rad)
        self.lengths.append(state.unstretched_lengths_m.copy())
        self.strain.append(state.strain())
        pos, _ = to_orbital_frame(
            state.position_m[None],
            state.velocity[None],
            np.array([state.anomaly_rad]),
            params.eccentricity,
        )
        self.position.append(pos[0])

    def arrays(self) -> dict:
        return {k: np.asarray(getattr(self, k)) for k in ("theta", "lengths", "strain", "position")}


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (scipy's ``proportion_ci``); (0, 1) for
    no trials."""
    from scipy.stats import binomtest

    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(int(successes), int(n)).proportion_ci(confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def run_episodes(
    env_id: str,
    policy,
    episodes: int,
    seed: int,
    trace: bool = True,
    options: dict | None = None,
    **env_kwargs,
):
    """One episode per sub-env (sub-env i seeded with ``seed + i``, reset with ``options``, env
    built with ``env_kwargs``); returns (per-episode dicts, Trace of episode 0 or None)."""
    env = gym.make_vec(
        env_id, num_envs=episodes, vectorization_mode="vector_entry_point", **env_kwargs
    )
    formation = env.unwrapped  # its formation_state() feeds the trace plots
    obs, _ = env.reset(seed=seed, options=options)
    done = np.zeros(episodes, dtype=bool)
    returns = np.zeros(episodes)
    out: list[dict] = [{} for _ in range(episodes)]
    rec = Trace() if trace else None
    if rec is not None:
        rec.record(formation)
    while not done.all():
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        returns += np.where(done, 0.0, reward)
        end = (terminated | truncated) & ~done
        if rec is not None and not done[0]:
            rec.record(formation)
        for i in np.flatnonzero(end):
            out[i] = {k: _plain(info[k][i]) for k in EPISODE_KEYS if k in info}
            out[i].update(seed=int(seed + i), episode_return=float(returns[i]))
        done |= end
    env.close()
    return out, rec


def _plain(value):
    return value.item() if hasattr(value, "item") else value


def summarize(episodes: list[dict]) -> dict:
    """Aggregate metrics of a list of per-episode dicts."""
    n = len(episodes)
    col = lambda key: np.array([e[key] for e in episodes], dtype=float)  # noqa: E731
    succ = int(col("is_success").sum())
    low, high = wilson_interval(succ, n)
    ret = col("episode_return")
    return {
        "episodes": n,
        "success_rate": succ / n,
        "success_ci95": [low, high],
        "return_mean": float(ret.mean()),
        "return_std": float(ret.std()),
        "slack_fraction_mean": float(col("slack_fraction").mean()),
        "ripple_median": float(np.median(col("ripple"))),
        "max_strain_mean": float(col("max_strain").mean()),
        "final_length_error_m_mean": float(col("final_length_error_m").mean()),
        "final_length_error_m_median": float(np.median(col("final_length_error_m"))),
    }
