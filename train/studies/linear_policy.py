"""``python -m train.linear_policy``: can a linear policy do a task, and how wide is the ridge a
linear policy sits on? Two measurements behind the ARS runs (``--algo ars``, :mod:`agents.ars`):

* ``--fit-damper NOISE`` (representability). The shaping + damper controller is run on
  ``--fit-episodes`` training-range scenarios with white noise of std NOISE added to its actions
  (so that its states include some off its own trajectory), a policy linear in the standardised
  observation, with a bias, is fitted to the damper's noise-free actions on those states by least
  squares, and the fit and the damper then run, clipped to the action range, on held-out
  scenarios. This is behaviour cloning, a diagnostic of the policy class: it says whether the
  linear policies ARS searches hold a solution, and it is not an agent. ``--tied`` also fits
  the policy with its weights tied across the tethers (ARS's ``tied_groups: tethers``).
* ``--ridge RUN_DIR`` (the ridge). The linear policy of an ARS run (its final model, or ``--best``
  its EvalCallback best), with the run's observation statistics frozen, is perturbed along random
  directions confined to one block of observation fields at a time (and the bias), w + s d, with
  d ~ N(0, 1) over the block's weights divided by sqrt(the block's width), so that the action
  moves by about s per unit of standardised input; each candidate runs the same ``--episodes``
  held-out scenarios. A last block moves every parameter by N(0, 1) at once, as ARS perturbs, so
  that s there is ARS's ``delta_std``.
* ``--phase-solve RUN_DIR`` (the late stage's subspace, ``subspace`` in :mod:`agents.ars`). The
  linear policy of an ARS run has its raw-unit weight on the schedule phase moved by ``--step``
  H for one action at a time (action j moves by H x phase, the bias taking the shift, as the
  stage's directions do): on ``--fit-episodes`` training-range scenarios that measures M, the
  response of the mean final-length error of each tether to each action's phase weight. The
  move d solving M d = -e in least squares (e the policy's mean errors there) is applied,
  ``--iterations`` times (Newton's method, M measured again at each), and the result is scored
  on the held-out scenarios beside the run's policy. It says whether the stage's subspace holds
  the final lengths near the policy, and how far; the solve is a measurement, not an agent.

The table prints to stdout; ``--out FILE.md`` writes it with the command line. Records:
``docs/figures/<task>/ars/``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

import tether_env
from tether_env.cli import ArgumentParser, refusals
from tether_env.evaluation import HELD_OUT_SEED, run_episodes, summarize

# the fields of each block of the observation (fields a layout lacks are left out)
BLOCKS = {
    "strains (now, min, max)": ("strain", "min_strain", "max_strain"),
    "lengths, reel rates, offsets": ("remaining_length", "reel_rate", "offset"),
    "phase, time left": ("phase", "remaining_time"),
    "geometry, spin, tau": (
        "sin_2beta",
        "cos_2beta",
        "spin",
        "spin_error",
        "eta",
        "eta_rate",
        "spin0",
        "tau",
    ),
    "targets, orbit (Reconfigure, StationKeep)": ("target_length", "eccentricity", "anomaly"),
    "previous action": ("prev_action",),
    "strain deviation and its rate": ("strain_deviation", "strain_deviation_rate"),
    "bias": (),
}
ALL_WEIGHTS = "all weights and the bias, N(0, 1) each (ARS's perturbation)"
FIT_SEED = 900_000  # training range (below the EvalCallback's and the held-out ranges)


@dataclass
class LinearActor:
    """a = clip(W z + b, -1, 1), z = clip((obs - mean) / sqrt(var + eps), -clip_obs, clip_obs):
    VecNormalize's standardisation, frozen, and a linear map (``predict`` as SB3's)."""

    mean: np.ndarray
    var: np.ndarray
    weight: np.ndarray  # (action_dim, obs_dim)
    bias: np.ndarray  # (action_dim,)
    clip_obs: float = 10.0
    epsilon: float = 1e-8

    def features(self, obs: np.ndarray) -> np.ndarray:
        z = (np.asarray(obs, dtype=np.float64) - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        action = self.features(obs) @ self.weight.T + self.bias
        return np.clip(action, -1.0, 1.0).astype(np.float32), state

    def moved(self, direction: np.ndarray, scale: float) -> LinearActor:
        """This actor with its parameters (weights row by row, then the bias) moved by
        ``scale`` x ``direction``, sb3-contrib's parameter vector order."""
        n = self.weight.size
        step = scale * np.asarray(direction, dtype=np.float64)
        return LinearActor(
            self.mean,
            self.var,
            self.weight + step[:n].reshape(self.weight.shape),
            self.bias + step[n:],
            self.clip_obs,
            self.epsilon,
        )


def layout_of(env_id: str):
    from tether_env.envs.core import observation_layout

    env = gym.make(env_id)
    task, dim = env.unwrapped.task, env.action_space.shape[0]
    env.close()
    return observation_layout(dim, task.version, task.family)


def block_columns(env_id: str) -> dict[str, list[int]]:
    """Observation columns of each block of :data:`BLOCKS` present in ``env_id``'s layout."""
    layout = layout_of(env_id)
    columns = {}
    for name, fields in BLOCKS.items():
        cols = [c for f in fields if f in layout for c in range(layout[f].start, layout[f].stop)]
        if cols or not fields:  # the bias block has no fields
            columns[name] = cols
    covered = sorted(c for cols in columns.values() for c in cols)
    if covered != list(range(layout.size)):
        missing = sorted(set(range(layout.size)) - set(covered))
        raise ValueError(f"{env_id}: observation columns {missing} are in no block of BLOCKS")
    return columns


def block_direction(actor: LinearActor, cols: list[int], rng) -> np.ndarray:
    """A random direction over one block's weights (the bias for an empty block), each weight
    N(0, 1) / sqrt(width): the action moves by ~1 per unit of standardised input."""
    a_dim, o_dim = actor.weight.shape
    direction = np.zeros(a_dim * o_dim + a_dim)
    if not cols:  # the bias
        direction[a_dim * o_dim :] = rng.normal(size=a_dim)
        return direction
    mask = np.zeros((a_dim, o_dim))
    mask[:, cols] = 1.0
    direction[: a_dim * o_dim] = (rng.normal(size=(a_dim, o_dim)) * mask).ravel()
    return direction / np.sqrt(len(cols))


def damper_states(env_id: str, noise: float, episodes: int, seed: int = FIT_SEED):
    """(states, actions): the damper's noise-free actions on the states of its ``episodes``
    runs from seeds ``seed``, ``seed + 1``, ... with white noise of std ``noise`` added to the
    actions it takes."""
    from agents.baselines import ShapingDamperPolicy
    from tether_env.envs.sb3 import TetherSB3VecEnv

    env = TetherSB3VecEnv(env_id, num_envs=episodes, seed=seed)
    env.seed([seed + i for i in range(episodes)])
    damper = ShapingDamperPolicy(env)
    rng = np.random.default_rng(seed)
    obs, done = env.reset(), np.zeros(episodes, dtype=bool)
    states, actions = [], []
    while not done.all():
        action, _ = damper.predict(obs)
        states.append(obs[~done])
        actions.append(action[~done])
        noisy = np.clip(action + rng.normal(0.0, noise, action.shape), -1.0, 1.0)
        obs, _, dones, _ = env.step(noisy.astype(np.float32))
        done |= dones
    env.close()
    return np.concatenate(states).astype(np.float64), np.concatenate(actions)


def fit_damper(
    env_id: str,
    noise: float,
    episodes: int,
    seed: int = FIT_SEED,
    groups: list[list[int]] | None = None,
) -> LinearActor:
    """The least-squares linear fit of the damper's actions on the states of its noisy runs
    (:func:`damper_states`); with ``groups`` (``agents.ars_directions.tether_groups``) tied as
    ARS's ``tied_groups`` ties it: action j = sum_k c_k (x_{g_k j} - m_k) / sigma_k + sum_c d_c
    z_c + e, one c_k per group (its pooled mean m_k and std sigma_k), one d_c per field in no
    group (z_c standardised), one bias e, the rows of the three tethers stacked."""
    x, y = damper_states(env_id, noise, episodes, seed)
    mean, var = x.mean(axis=0), x.var(axis=0)
    actor = LinearActor(mean, var, np.zeros((y.shape[1], x.shape[1])), np.zeros(y.shape[1]))
    z = actor.features(x)
    if groups is None:
        coef, *_ = np.linalg.lstsq(np.hstack([z, np.ones((len(x), 1))]), y, rcond=None)
        actor.weight, actor.bias = coef[:-1].T.copy(), coef[-1].copy()
        return actor
    std = np.sqrt(var + actor.epsilon)
    centre = np.array([mean[g].mean() for g in groups])
    spread = np.array(
        [
            np.sqrt(np.mean(std[g] ** 2 + (mean[g] - c) ** 2))
            for g, c in zip(groups, centre, strict=True)
        ]
    )
    grouped = {k for g in groups for k in g}
    common = [k for k in range(x.shape[1]) if k not in grouped]
    n_actions = y.shape[1]

    def rows(j):  # action j's features: its own field of each group, the common fields, 1
        own = (x[:, [g[j] for g in groups]] - centre) / spread
        return np.hstack([own, z[:, common], np.ones((len(x), 1))])

    stacked = np.vstack([rows(j) for j in range(n_actions)])
    coef, *_ = np.linalg.lstsq(stacked, y.T.reshape(-1), rcond=None)
    own, shared, bias = coef[: len(groups)], coef[len(groups) : -1], coef[-1]
    for j in range(n_actions):  # the tied raw function in the actor's standardised units
        actor.weight[j, common] = shared
        actor.bias[j] = bias
        for k, g in enumerate(groups):
            actor.weight[j, g[j]] = own[k] * std[g[j]] / spread[k]
            actor.bias[j] += own[k] * (mean[g[j]] - centre[k]) / spread[k]
    return actor


def run_actor(
    run_dir: str | Path, best: bool = False, model: str | None = None, stats: str | None = None
) -> LinearActor:
    """The linear actor of an ARS run (``model.zip``, ``best_model.zip`` with ``best``, or the
    file ``model`` names in the run directory, e.g. a checkpoint) with the run's observation
    statistics (the matching ``vecnormalize.pkl``, or the file ``stats`` names)."""
    import pickle

    from agents.ars import ARS

    run_dir = Path(run_dir)
    stem = "best_" if best else ""
    model_path = run_dir / (model or f"{stem}model.zip")
    stats_path = run_dir / (stats or f"{stem}vecnormalize.pkl")
    for path in (model_path, stats_path):
        if not path.is_file():
            raise FileNotFoundError(
                f"--ridge: {run_dir} has no {path.name} (an ARS run directory?)"
            )
    model = ARS.load(model_path, device="cpu")
    layers = [m for m in model.policy.action_net if hasattr(m, "weight")]
    if len(layers) != 1:
        raise ValueError(f"{run_dir}: the policy is not linear ({len(layers)} layers)")
    layer = layers[0]
    bias = layer.bias.detach().numpy() if layer.bias is not None else np.zeros(layer.out_features)
    with open(stats_path, "rb") as f:
        norm = pickle.load(f)
    return LinearActor(
        norm.obs_rms.mean,
        norm.obs_rms.var,
        layer.weight.detach().numpy().astype(np.float64),
        bias.astype(np.float64),
        float(norm.clip_obs),
        float(norm.epsilon),
    )


def score(env_id: str, policy, episodes: int, seed: int) -> dict:
    rows, _ = run_episodes(env_id, policy, episodes, seed, trace=False, chunk_size=episodes)
    return summarize(rows)


def row(name: str, summary: dict) -> str:
    counts = summary["failure_taxonomy"]["counts"]
    failures = ", ".join(f"{k} {v}" for k, v in counts.items() if v)
    first = ", ".join(f"{a:+.3f}" for a in summary["mean_first_actions"][0])
    return (
        f"| {name} | {100 * summary['success_rate']:.1f} % | {summary['return_mean']:.1f} | "
        f"{summary['slack_fraction_mean']:.4f} | {failures or '-'} | ({first}) |"
    )


def parser() -> ArgumentParser:
    p = ArgumentParser(prog="python -m train.linear_policy", description=__doc__.split("\n\n")[0])
    p.add_argument("--env", required=True, help="task id, e.g. tether_env/DeployStiff-v2")
    mode = p.add_mutually_exclusive_group(required=True)
    mode.add_argument("--fit-damper", type=float, metavar="NOISE", help="action noise std, >= 0")
    mode.add_argument("--ridge", metavar="RUN_DIR", help="an ARS run directory")
    mode.add_argument("--phase-solve", metavar="RUN_DIR", help="an ARS run directory")
    p.add_argument(
        "--best", action="store_true", help="--ridge, --phase-solve: the EvalCallback best model"
    )
    p.add_argument(
        "--model",
        help="--ridge, --phase-solve: this model file of the run directory (None: model.zip)",
    )
    p.add_argument(
        "--stats",
        help="--ridge, --phase-solve: these observation statistics of the run directory (None: "
        "the model's)",
    )
    p.add_argument(
        "--fit-episodes",
        type=int,
        default=32,
        help="--fit-damper: damper runs; --phase-solve: the scenarios M is measured on",
    )
    p.add_argument(
        "--step", type=float, default=0.2, help="--phase-solve: H, the move of each phase weight"
    )
    p.add_argument(
        "--iterations",
        type=int,
        default=2,
        help="--phase-solve: Newton steps (M measured again at each)",
    )
    p.add_argument(
        "--tied",
        action="store_true",
        help="--fit-damper: also fit the policy with its weights tied across the tethers",
    )
    p.add_argument("--episodes", type=int, default=32, help="held-out episodes per row")
    p.add_argument("--scales", type=float, nargs="+", default=[0.003, 0.03], help="--ridge: s")
    p.add_argument(
        "--directions", type=int, default=2, help="--ridge: directions per block (0: none)"
    )
    p.add_argument("--seed", type=int, default=HELD_OUT_SEED, help="first held-out seed")
    p.add_argument("--out", help="also write the table (markdown) here (None: stdout only)")
    return p


def main(argv: list[str] | None = None) -> int:
    p = parser()
    args = p.parse_args(argv)
    with refusals(p):
        if args.env not in tether_env.ENV_IDS:
            raise ValueError(f"--env: unknown id {args.env!r}; valid: {sorted(tether_env.ENV_IDS)}")
        noise = args.fit_damper
        if noise is not None and not (np.isfinite(noise) and noise >= 0):
            raise ValueError(f"--fit-damper must be a finite std >= 0, got {noise}")
        for name in ("episodes", "fit_episodes", "directions", "iterations"):
            if getattr(args, name) < (0 if name == "directions" else 1):
                flag = "--" + name.replace("_", "-")
                bound = 0 if name == "directions" else 1
                raise ValueError(f"{flag} must be >= {bound}, got {getattr(args, name)}")
        if any(not (np.isfinite(s) and s > 0) for s in args.scales):
            raise ValueError(f"--scales must be finite and > 0, got {args.scales}")
        if not (np.isfinite(args.step) and args.step > 0):
            raise ValueError(f"--step must be finite and > 0, got {args.step}")
        run_dir = args.ridge or args.phase_solve
        if args.tied and noise is None:
            raise ValueError("--tied goes with --fit-damper")
        if run_dir is None and (args.model or args.stats or args.best):
            raise ValueError("--best, --model and --stats go with --ridge or --phase-solve")
        actor = None
        if run_dir is not None:
            actor = run_actor(run_dir, args.best, args.model, args.stats)
        columns = block_columns(args.env)
    if actor is None:
        lines = fit_table(args)
    elif args.ridge is not None:
        lines = ridge_table(args, actor, columns)
    else:
        lines = phase_solve_table(args, actor)
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out:
        command = "python -m train.linear_policy " + " ".join(
            sys.argv[1:] if argv is None else argv
        )
        Path(args.out).write_text(f"`{command}`\n\n{text}")
    return 0


HEADER = [
    "| policy | success | mean return | slack fraction | failures | mean first action |",
    "|---|---|---|---|---|---|",
]


def fit_table(args) -> list[str]:
    from agents.ars_directions import tether_groups
    from agents.baselines import ShapingDamperPolicy

    actor = fit_damper(args.env, args.fit_damper, args.fit_episodes)
    env = gym.make(args.env)
    damper = ShapingDamperPolicy(env)
    groups = tether_groups(env.unwrapped.task) if args.tied else None
    env.close()
    tied = []
    if groups is not None:
        fit = fit_damper(args.env, args.fit_damper, args.fit_episodes, groups=groups)
        n = len(groups) + actor.weight.shape[1] - sum(map(len, groups)) + 1
        name = f"tied linear fit ({n} parameters; ARS's tied_groups: tethers)"
        tied = [row(name, score(args.env, fit, args.episodes, args.seed))]
    return [
        f"{args.env}: {args.episodes} held-out episodes (seeds {args.seed}+); the linear fit of "
        f"the damper on {args.fit_episodes} of its runs with action noise std {args.fit_damper:g}",
        "",
        *HEADER,
        row("shaping + damper", score(args.env, damper, args.episodes, args.seed)),
        row(
            f"linear fit of the damper ({actor.weight.size + len(actor.bias)} parameters)",
            score(args.env, actor, args.episodes, args.seed),
        ),
        *tied,
    ]


def which(args) -> str:
    """The policy a ridge table moves: best or final, or its model file and statistics."""
    if args.model or args.stats:
        model = args.model or ("best_model.zip" if args.best else "model.zip")
        return f"{model} (statistics: {args.stats or 'its own'})"
    return "best" if args.best else "final"


def phase_moved(actor: LinearActor, field: int, moves) -> LinearActor:
    """``actor`` with action j's raw-unit weight on ``field`` moved by ``moves[j]`` (W_jk +=
    m_j s_k, b_j += m_j mu_k: action j moves by m_j x_k, the stage's directions)."""
    std = np.sqrt(actor.var + actor.epsilon)
    weight, bias = actor.weight.copy(), actor.bias.copy()
    for j, move in enumerate(moves):
        weight[j, field] += move * std[field]
        bias[j] += move * actor.mean[field]
    return LinearActor(actor.mean, actor.var, weight, bias, actor.clip_obs, actor.epsilon)


def length_errors(env_id: str, policy, episodes: int, seed: int) -> tuple[np.ndarray, dict]:
    """Each episode's signed final-length error per tether [m], and the summary."""
    rows, _ = run_episodes(env_id, policy, episodes, seed, trace=False, chunk_size=episodes)
    return np.array([r["length_error_m"] for r in rows]), summarize(rows)


def phase_response(env_id: str, actor: LinearActor, field: int, step: float, episodes: int):
    """(mean final-length error per tether, M) of ``actor`` on ``episodes`` training-range
    scenarios: M[i, j] the change of tether i's mean error per unit of action j's phase weight,
    by a forward difference of ``step``."""
    n = actor.weight.shape[0]
    base = length_errors(env_id, actor, episodes, FIT_SEED)[0].mean(axis=0)
    response = np.zeros((n, n))
    for j in range(n):
        move = np.zeros(n)
        move[j] = step
        moved = length_errors(env_id, phase_moved(actor, field, move), episodes, FIT_SEED)[0]
        response[:, j] = (moved.mean(axis=0) - base) / step
    return base, response


def phase_solve_table(args, actor: LinearActor) -> list[str]:
    field = layout_of(args.env)["phase"].start
    fmt = lambda v: "(" + ", ".join(f"{x:+.2f}" for x in v) + ")"  # noqa: E731
    lines = [
        f"{args.env}: the {which(args)} linear policy of {args.phase_solve}; M measured on "
        f"{args.fit_episodes} training-range scenarios (seeds {FIT_SEED}+) with phase-weight "
        f"moves of {args.step:g}, {args.iterations} Newton step(s), scored on {args.episodes} "
        f"held-out episodes (seeds {args.seed}+)",
        "",
    ]
    total = np.zeros(actor.weight.shape[0])
    solved = actor
    for k in range(args.iterations):
        base, response = phase_response(args.env, solved, field, args.step, args.fit_episodes)
        move = np.linalg.lstsq(response, -base, rcond=None)[0]  # M may be singular
        total += move
        solved = phase_moved(actor, field, total)
        lines += [
            f"Newton step {k + 1}: mean final-length error per tether on the fit scenarios "
            f"{fmt(base)} m; the move d = {fmt(move)} (condition number of M "
            f"{np.linalg.cond(response):.1f})",
            "",
            "| M [m per unit of phase weight] | action 1 | action 2 | action 3 |",
            "|---|---:|---:|---:|",
            *(
                f"| tether {i + 1} | " + " | ".join(f"{x:+.2f}" for x in response[i]) + " |"
                for i in range(len(response))
            ),
            "",
        ]
    lines += [
        f"the total move of the phase weights: {fmt(total)}",
        "",
        "| policy | success | mean return | slack fraction | failures | mean first action | "
        "mean final-length error per tether [m] |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, policy in (("the run's policy", actor), ("moved by the solve", solved)):
        held, summary = length_errors(args.env, policy, args.episodes, args.seed)
        lines.append(f"{row(name, summary)} {fmt(held.mean(axis=0))} |")
    return lines


def ridge_table(args, actor: LinearActor, columns: dict[str, list[int]]) -> list[str]:
    rng = np.random.default_rng(0)
    lines = [
        f"{args.env}: {args.episodes} held-out episodes (seeds {args.seed}+) per row; the "
        f"{which(args)} linear policy of {args.ridge}, moved by s along "
        f"{args.directions} random directions per block",
        "",
        *HEADER,
        row("the run's policy", score(args.env, actor, args.episodes, args.seed)),
    ]
    blocks = [*columns.items(), (ALL_WEIGHTS, None)]
    for name, cols in blocks:
        for k in range(args.directions):
            if cols is None:  # every parameter N(0, 1), as ARS perturbs: s is ARS's delta_std
                direction = rng.normal(size=actor.weight.size + actor.bias.size)
            else:
                direction = block_direction(actor, cols, rng)
            for s in args.scales:
                summary = score(args.env, actor.moved(direction, s), args.episodes, args.seed)
                lines.append(row(f"{name}, direction {k + 1}, s = {s:g}", summary))
    return lines
