"""Soak of the native vector env: many steps of every v2 id with random actions and random reset
options; nothing may be non-finite, no reset may raise, and resident memory must stay flat.

Usage: python benchmarks/soak.py [--steps N] [--num-envs K] [--ids ID ...] [--seed S]

Each id runs ``--steps`` env steps (summed over sub-envs; default 10^6) through
``TetherFormationVectorEnv`` with ``autoreset_mode="disabled"``: every ended sub-env is restarted
by ``reset(options={"reset_mask": ended, ...})`` with options drawn at random from the task's
own ranges (a random subset of the Scenario fields, and ``nominal`` at random), so the
option path of the reset runs as often as episodes end. Observations, rewards and every float
info must be finite. The resident set size (RSS: Python's, numba's and the compiled code's
allocations) is read after the first tenth of the steps and at the end; the growth is reported
and must stay below ``RSS_GROWTH_LIMIT``. Prints one line per id; exits 1 if any id fails.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import tether_env  # noqa: E402
from tether_env.envs.config import OPTION_KEYS  # noqa: E402
from tether_env.envs.targets import draw_target_lengths  # noqa: E402
from tether_env.envs.vector_env import TetherFormationVectorEnv  # noqa: E402

V2_IDS = tuple(env_id for env_id in tether_env.ENV_IDS if env_id.endswith("-v2"))
# 1 MB over ~10^6 steps is about one byte per step: an array, Scenario or info leaked per step
# or per reset shows after its first megabyte (measured growth: see docs/troubleshooting.md)
RSS_GROWTH_LIMIT = 1_000_000
# fraction of the tilt limit the drawn tilt stays within (a larger one is a valid refusal)
TILT_SHARE = 0.5


def resident_bytes() -> int:
    """This process's resident set size now [bytes] (Linux ``/proc``; elsewhere the peak)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        import resource

        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        return peak if sys.platform == "darwin" else peak * 1024


def random_options(rng: np.random.Generator, task) -> dict:
    """Reset options drawn from ``task``'s own ranges: a random subset of the Scenario fields
    (each valid on its own and together) and ``nominal`` at random."""
    spin = rng.uniform(*task.spin_rate_range)
    mu1 = 1.0 / 3.0 + rng.uniform(-task.mass_ratio_spread, task.mass_ratio_spread)
    tilt = rng.normal(0.0, task.tilt_std_deg)
    limit = TILT_SHARE * task.max_out_of_plane_deg
    spread = task.stiffness_spread
    drawn = {
        "spin_rate": spin,
        "duration_orbits": rng.uniform(*task.duration_orbits_range),
        "eccentricity": rng.uniform(*task.eccentricity_range),
        "out_of_plane_rate": tuple(rng.normal(0.0, task.out_of_plane_rate_std, 2)),
        "tilt_deg": float(np.clip(tilt, -limit, limit)),
        "spin_rate_error": tuple(
            task.spin_rate_error_scale * (1.0 + spin) * rng.normal(0.0, 1.0, 2)
        ),
        "stiffness_m": task.stiffness_m * (1.0 + rng.uniform(-spread, spread)),
        "mass_ratios": (mu1, 0.5 * (1.0 - mu1), 0.5 * (1.0 - mu1)),
        "initial_lengths_m": task.initial_lengths_m,
        # a reconfiguration's targets are drawn per reset (its final_lengths_m is a placeholder)
        "final_lengths_m": (
            draw_target_lengths(rng, task)
            if task.manoeuvre == "reconfigure"
            else task.final_lengths_m
        ),
        "nominal": bool(rng.integers(2)),
    }
    assert set(drawn) == set(OPTION_KEYS), sorted(set(OPTION_KEYS) ^ set(drawn))
    return {k: drawn[k] for k in OPTION_KEYS if rng.random() < 0.5}


@dataclass
class SoakResult:
    env_id: str
    steps: int = 0
    episodes: int = 0
    resets_with_options: int = 0
    failures: list[str] = field(default_factory=list)
    rss_growth_bytes: int = 0
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.failures and self.rss_growth_bytes < RSS_GROWTH_LIMIT

    def line(self) -> str:
        verdict = "ok" if self.ok else "FAIL " + "; ".join(self.failures[:3])
        return (
            f"{self.env_id:28s} {self.steps:>10,} steps {self.episodes:>7,} episodes "
            f"({self.resets_with_options:,} resets with options)  RSS growth "
            f"{self.rss_growth_bytes / 1e3:+8.1f} kB  {self.steps / self.seconds:>9,.0f} "
            f"steps/s  {verdict}"
        )


def non_finite_infos(infos: dict) -> list[str]:
    """The float info keys with a non-finite entry where their mask is set."""
    bad = []
    for key, value in infos.items():
        if key.startswith("_") or not isinstance(value, np.ndarray) or value.dtype.kind != "f":
            continue
        mask = infos.get(f"_{key}", np.ones(value.shape[0], dtype=bool))
        if not np.all(np.isfinite(value[mask])):
            bad.append(key)
    return bad


def make(env_id: str, num_envs: int, **kwargs) -> gym.vector.VectorEnv:
    env = gym.make_vec(
        env_id,
        num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode="disabled",
        **kwargs,
    )
    assert isinstance(env.unwrapped, TetherFormationVectorEnv), type(env.unwrapped)
    return env


def warm_up(env_id: str, seed: int) -> None:
    """Run every path the soak takes (step, episode end, masked reset with options) on 2
    sub-envs of short episodes, so that numba compiles them before the RSS baseline."""
    env = make(env_id, 2, duration_orbits_range=(0.01, 0.02), settle_orbits=0.01)
    task, rng = env.unwrapped.task, np.random.default_rng(seed)
    env.reset(seed=seed, options=random_options(rng, task) or None)
    resets = 0
    while resets < 4:
        *_, terminated, truncated, _ = env.step(rng.uniform(-1.0, 1.0, (2, task.action_dim)))
        if (ended := terminated | truncated).any():
            env.reset(options={**random_options(rng, task), "reset_mask": ended})
            resets += 1
    env.close()


def soak(env_id: str, steps: int, num_envs: int = 64, seed: int = 0) -> SoakResult:
    """Step ``env_id``'s native vector env for ``steps`` env steps (see the module docstring)."""
    warm_up(env_id, seed)
    result = SoakResult(env_id)
    env = make(env_id, num_envs)
    task = env.unwrapped.task
    rng = np.random.default_rng(seed)
    obs, infos = env.reset(seed=seed)
    calls = max(1, steps // num_envs)
    baseline, start = None, time.perf_counter()
    for call in range(calls):
        actions = rng.uniform(-1.0, 1.0, (num_envs, task.action_dim))
        obs, rewards, terminated, truncated, infos = env.step(actions)
        result.steps += num_envs
        where = f"step {call}"
        if not (np.all(np.isfinite(obs)) and np.all(np.isfinite(rewards))):
            result.failures.append(f"non-finite observation or reward at {where}")
        if bad := non_finite_infos(infos):
            result.failures.append(f"non-finite infos {bad} at {where}")
        ended = terminated | truncated
        if ended.any():
            result.episodes += int(ended.sum())
            options = random_options(rng, task)
            try:
                obs, infos = env.reset(options={**options, "reset_mask": ended})
            except Exception as exc:  # noqa: BLE001 - any raise is the finding to report
                result.failures.append(f"reset raised {type(exc).__name__}: {exc} ({options})")
                break
            result.resets_with_options += bool(options)
            if not np.all(np.isfinite(obs)):
                result.failures.append(f"non-finite observation after the reset at {where}")
        if call == calls // 10:
            baseline = resident_bytes()
        if len(result.failures) > 10:
            break
    result.seconds = time.perf_counter() - start
    result.rss_growth_bytes = resident_bytes() - (baseline or resident_bytes())
    env.close()
    return result


def main(argv: list[str] | None = None) -> int:
    from tether_env.cli import ArgumentParser, nonnegative_int, positive_int

    p = ArgumentParser(prog="python benchmarks/soak.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=positive_int, default=1_000_000, help="env steps per id")
    p.add_argument("--num-envs", type=positive_int, default=64, help="sub-envs of the vector env")
    p.add_argument("--ids", nargs="+", default=list(V2_IDS), choices=tether_env.ENV_IDS)
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed of actions and options")
    args = p.parse_args(argv)
    results = [soak(env_id, args.steps, args.num_envs, args.seed) for env_id in args.ids]
    for r in results:
        print(r.line(), flush=True)
    return 0 if all(r.ok for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
