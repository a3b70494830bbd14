"""Decentralised control: shared-parameter PPO over agent rows, and the held-out table.

    python -m train.decentralised train --env tether_env/Deploy-v2 --seed 1 --out RUN_DIR
    python -m train.decentralised evaluate --env tether_env/Deploy-v2 \\
        --env tether_env/Retrieve-v2 --episodes 200 [--agent RUN_DIR ...] [--json FILE]

``train``: PPO from scratch with one policy shared by the three satellites
(:class:`tether_env.multiagent.sb3.SharedParameterSB3VecEnv`: each satellite's observation and a
one-hot agent id per row, over the main job's training env ``train.running.envs.make_raw_env``:
seeds, truncated starts and episode statistics as there). The hyperparameters are the main job's
(``train/hyperparams/ppo.yml`` for the env id, or ``--config``), resolved once; ``n_envs`` counts
formations and ``n_timesteps`` and ``curriculum.steps`` formation steps, as for the central
agent, so both see the same number of formation steps (SB3 counts three agent-row steps per
formation step, and each rollout holds 3 ``n_envs`` ``n_steps`` rows). The run directory holds
config.yml, command.txt, run.json, model.zip, the VecNormalize statistics and the held-out
report (results.json, results.md) of ``report_episodes`` episodes.

``evaluate``: the benchmark's held-out protocol (``tether_env.evaluation.run_episodes``,
episode i on seed 2_000_000 + i) for the sine law, the sine law per satellite, the central
shaping + damper, the damper per satellite (:mod:`agents.decentralised`) and any trained
shared-parameter runs; prints a Markdown table per env with the failure taxonomy and what the
local damper loses against the central one on the same seeds, and writes them as JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import tether_env
from agents import ShapingDamperPolicy, SineLawPolicy
from agents.decentralised import (
    DecentralisedPolicy,
    SharedParameterPolicy,
    local_dampers,
    local_sine_laws,
    strain_only_dampers,
)
from agents.pretrained import SHARED_PARAMETER_AGENTS
from tether_env.envs.config import TaskConfig
from tether_env.envs.interface import make_task
from tether_env.evaluation import FAILURE_CLASSES, HELD_OUT_SEED, run_episodes, summarize
from tether_env.multiagent import satellites

from ..reporting.tables import markdown_table
from ..running.config import HYPERPARAMS_DIR, load_hyperparams, split, to_yaml
from ..running.runconfig import DEFAULTS, check_hyperparams
from ..running.rundir import (
    MODEL_FILE,
    append_command,
    git_revision,
    library_versions,
    merge_run_json,
)
from ..running.seeds import check_train_seed

ALGO = "ppo"  # shared-parameter PPO from scratch: the main job's algorithm and config
AGENTS_LABEL = SHARED_PARAMETER_AGENTS  # config["agents"]: load_agent loads such runs as such
MADE_BY = (
    "PPO from scratch with one policy shared by the three satellites (decentralised: each reels "
    "its own tether from its own satellite's observation)"
)
DEFAULT_ENVS = ("tether_env/Deploy-v2", "tether_env/Retrieve-v2")
RESULTS_FILE = "results.json"


def registered_task(env_id: str) -> TaskConfig:
    """The task of a registered id (its registered kwargs)."""
    import gymnasium as gym

    return make_task(dict(gym.spec(env_id).kwargs))


# --- training ----------------------------------------------------------------------------------
def resolve(env_id: str, seed: int, timesteps=None, n_formations=None, config_file=None) -> dict:
    """The run's one config: the main job's PPO entry for ``env_id`` with the CLI overrides,
    checked as ``python -m train`` checks its own
    (:func:`train.running.runconfig.check_hyperparams`)."""
    hp = {**DEFAULTS, **load_hyperparams(ALGO, env_id, config_file)}
    hp = with_row_phase_index(hp, env_id)
    if n_formations is not None:
        hp["n_envs"] = n_formations
    if timesteps is not None:
        hp["n_timesteps"] = timesteps
    source = str(config_file or HYPERPARAMS_DIR / f"{ALGO}.yml")
    return {
        "env_id": env_id,
        "algo": ALGO,
        "agents": AGENTS_LABEL,
        "seed": check_train_seed(seed),
        "from_scratch": check_hyperparams(ALGO, env_id, hp, source),
        "hyperparams": hp,
        "units": "n_envs: formations; n_timesteps, curriculum.steps: formation steps "
        f"({satellites.N_AGENTS} agent-row steps each)",
    }


def with_row_phase_index(hp: dict, env_id: str) -> dict:
    """A phase-dependent policy (``agents.policies.StartStdPolicy`` and its kin read the schedule
    phase at ``phase_index``, a column of the single env's observation) reads the phase at its
    column of the agent row instead, unless the config names the column itself."""
    from agents.policies import POLICIES

    kwargs = dict(hp.get("policy_kwargs") or {})
    if hp.get("policy") not in POLICIES or "phase_index" in kwargs:
        return hp
    kwargs["phase_index"] = satellites.local_layout(registered_task(env_id))["phase"].start
    return {**hp, "policy_kwargs": kwargs}


def make_env(config: dict):
    """The training env: agent rows over ``train.running.envs.make_raw_env``, then VecNormalize."""
    from stable_baselines3.common.vec_env import VecNormalize

    from tether_env.multiagent.sb3 import SharedParameterSB3VecEnv

    from ..running.envs import make_raw_env, normalize_kwargs

    hp = config["hyperparams"]
    run, _ = split(hp)
    formations = make_raw_env(
        config["env_id"],
        hp["n_envs"],
        config["seed"],
        run.get("env_kwargs"),
        None,
        0,
        run.get("truncated_starts"),
        run.get("failure_replay"),
    )
    env = SharedParameterSB3VecEnv(formations, formations.unwrapped.task)
    kwargs = normalize_kwargs(run.get("normalize"), hp.get("gamma"))
    return env if kwargs is None else VecNormalize(env, **kwargs)


def train(config: dict, run_dir: Path, argv: list[str] | None = None, held_out: bool = True):
    """Train a resolved config into ``run_dir``; returns (run_dir, the held-out summary)."""
    import torch as th

    from ..running.callbacks import ProgressLines, TaskCurriculum, save_stats
    from ..running.run import build_model

    th.set_num_threads(1)
    if (run_dir / MODEL_FILE).exists() or (run_dir / "config.yml").exists():
        raise FileExistsError(f"{run_dir} already holds a run")
    append_command(run_dir, argv, module="train.decentralised")
    (run_dir / "config.yml").write_text(to_yaml(config))
    hp = config["hyperparams"]
    env = make_env(config)
    model = build_model(config, env, run_dir)
    total = satellites.N_AGENTS * hp["n_timesteps"]
    callbacks = [ProgressLines(total)]
    if hp.get("curriculum"):
        spec = dict(hp["curriculum"])
        spec["steps"] = satellites.N_AGENTS * int(spec["steps"])  # SB3 counts agent-row steps
        curriculum = TaskCurriculum(spec)
        curriculum.apply(env, 0)
        callbacks.append(curriculum)
    start = time.time()
    model.learn(total, callback=callbacks, tb_log_name="ppo_shared")
    model.save(run_dir / MODEL_FILE)
    save_stats(env, run_dir)
    env.close()
    merge_run_json(
        run_dir,
        env_id=config["env_id"],
        algo=config["algo"],
        agents=AGENTS_LABEL,
        seed=config["seed"],
        from_scratch=bool(config["from_scratch"]),
        made_by=MADE_BY,
        git=git_revision(),
        versions=library_versions("torch", "stable_baselines3", "gymnasium", "tether_env"),
        train_wall_s=time.time() - start,
        total_timesteps=int(model.num_timesteps),
        formation_steps=int(model.num_timesteps) // satellites.N_AGENTS,
    )
    summary = None
    if held_out:
        policy = load_shared_policy(run_dir)
        episodes, _ = run_episodes(
            config["env_id"], policy, hp["report_episodes"], HELD_OUT_SEED, trace=False
        )
        summary = summarize(episodes)
        (run_dir / RESULTS_FILE).write_text(json.dumps(summary, indent=1))
        (run_dir / "results.md").write_text(table([("shared-parameter PPO", summary)]) + "\n")
    return run_dir, summary


def load_shared_policy(run_dir: Path) -> SharedParameterPolicy:
    """The trained run in ``run_dir`` as a policy on single-env observations."""
    import yaml
    from stable_baselines3 import PPO

    config = yaml.safe_load((run_dir / "config.yml").read_text())
    task = registered_task(config["env_id"])
    model = PPO.load(run_dir / MODEL_FILE, device="cpu")
    normalize = None
    stats = run_dir / "vecnormalize.pkl"
    if stats.is_file():
        from stable_baselines3.common.vec_env import VecNormalize

        from tether_env.multiagent.sb3 import SharedParameterSB3VecEnv

        normalize = VecNormalize.load(
            str(stats), SharedParameterSB3VecEnv.make(config["env_id"], num_formations=1)
        )
        normalize.training = False
        if not normalize.norm_obs:
            normalize = None
    return SharedParameterPolicy(model, task, normalize)


# --- held-out table ----------------------------------------------------------------------------
CENTRAL_DAMPER = "shaping + damper (central)"
LOCAL_DAMPERS = ("shaping + damper per satellite", "shaping + damper per satellite, strain only")


def baselines(env_id: str) -> dict:
    """The classical laws of the table, by label, as policies on single-env observations."""
    task = registered_task(env_id)
    return {
        "sine law (central)": SineLawPolicy(task),
        "sine law per satellite": DecentralisedPolicy(local_sine_laws(task), task),
        CENTRAL_DAMPER: ShapingDamperPolicy(task),
        LOCAL_DAMPERS[0]: DecentralisedPolicy(local_dampers(task), task),
        LOCAL_DAMPERS[1]: DecentralisedPolicy(strain_only_dampers(task), task),
    }


def evaluate(env_id: str, episodes: int, agents=(), seed: int = HELD_OUT_SEED) -> dict:
    """Held-out summaries of the baselines and ``agents`` (run dirs) on ``env_id``, with the
    per-seed successes and each decentralised damper against the central one."""
    policies = baselines(env_id)
    for run_dir in agents:
        policies[f"shared-parameter PPO ({run_dir})"] = load_shared_policy(Path(run_dir))
    rows = {}
    for label, policy in policies.items():
        eps, _ = run_episodes(env_id, policy, episodes, seed, trace=False)
        rows[label] = {"summary": summarize(eps), "success": [bool(e["is_success"]) for e in eps]}
    central = rows[CENTRAL_DAMPER]
    return {
        "env_id": env_id,
        "episodes": episodes,
        "seed": seed,
        "policies": rows,
        "against_central_damper": {
            label: damper_loss(central, rows[label]) for label in LOCAL_DAMPERS
        },
    }


def damper_loss(central: dict, local: dict) -> dict:
    """What a decentralised damper loses against the central one on the same seeds (losses are
    central - local: negative where it gains)."""
    c, loc = np.array(central["success"]), np.array(local["success"])
    cs, ls = central["summary"], local["summary"]
    return {
        "success_rate_loss": cs["success_rate"] - ls["success_rate"],
        "return_mean_loss": cs["return_mean"] - ls["return_mean"],
        "ripple_median_ratio": ls["ripple_median"] / cs["ripple_median"],
        "central_only_successes": int((c & ~loc).sum()),
        "local_only_successes": int((loc & ~c).sum()),
    }


def table(rows) -> str:
    """Markdown table of (label, summary) rows: success with its 95 % CI, return, ripple and
    the failure taxonomy's counts."""
    headers = ["policy", "success % (95 % CI)", "return mean", "ripple median", *FAILURE_CLASSES]
    lines = []
    for label, s in rows:
        low, high = s["success_ci95"]
        counts = s["failure_taxonomy"]["counts"]
        lines.append(
            [
                label,
                f"{100 * s['success_rate']:.1f} ({100 * low:.1f}-{100 * high:.1f})",
                f"{s['return_mean']:.2f}",
                f"{s['ripple_median']:.4f}",
                *(counts[c] for c in FAILURE_CLASSES),
            ]
        )
    return markdown_table(headers, lines)


def report(result: dict) -> str:
    """The Markdown section of one env's evaluation (table and damper comparisons)."""
    rows = [(label, row["summary"]) for label, row in result["policies"].items()]
    lines = [
        f"**{result['env_id']}**, {result['episodes']} held-out episodes (seeds "
        f"{result['seed']} + i)",
        table(rows),
    ]
    for label, loss in result["against_central_damper"].items():
        lines.append(
            f"{label[0].upper()}{label[1:]} against the central damper: "
            f"{100 * -loss['success_rate_loss'] + 0.0:+.1f} points of success, "
            f"{-loss['return_mean_loss'] + 0.0:+.3f} mean return, ripple median x "
            f"{loss['ripple_median_ratio']:.3f}; seeds won by the central damper only: "
            f"{loss['central_only_successes']}, by this one only: {loss['local_only_successes']}."
        )
    return "\n\n".join(lines)


# --- command line ------------------------------------------------------------------------------
def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m train.decentralised", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="shared-parameter PPO from scratch")
    t.add_argument("--env", default=tether_env.DEFAULT_ENV_ID, choices=tether_env.ENV_IDS)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--timesteps", type=int, default=None, help="formation steps (None: config)")
    t.add_argument("--n-formations", type=int, default=None, help="None: the config's n_envs")
    t.add_argument("--config", default=None, metavar="FILE")
    t.add_argument("--out", default=None, metavar="RUN_DIR")
    t.add_argument("--no-report", action="store_true")
    e = sub.add_parser("evaluate", help="held-out table of the decentralised laws and agents")
    e.add_argument("--env", action="append", choices=tether_env.ENV_IDS, default=None)
    e.add_argument("--episodes", type=int, default=200)
    e.add_argument("--agent", action="append", default=[], metavar="RUN_DIR")
    e.add_argument("--json", default=None, metavar="FILE", help="write the results here")
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parser().parse_args(argv)
    if args.command == "train":
        config = resolve(args.env, args.seed, args.timesteps, args.n_formations, args.config)
        name = f"{args.env.split('/')[-1]}_s{args.seed}_{time.strftime('%Y%m%d-%H%M%S')}"
        run_dir = Path(args.out) if args.out else Path("runs") / "ppo_shared" / name
        _, summary = train(config, run_dir, argv, held_out=not args.no_report)
        if summary is not None:
            print(table([("shared-parameter PPO", summary)]))
        print(f"run directory: {run_dir}")
        return 0
    results = [evaluate(env_id, args.episodes, args.agent) for env_id in args.env or DEFAULT_ENVS]
    print("\n\n".join(report(r) for r in results))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1) + "\n")
    return 0
