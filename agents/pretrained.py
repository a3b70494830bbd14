"""Trained SB3 agents shipped with the package, loaded as SB3-style predictors on raw observations.

Layout: ``agents/pretrained/<EnvName>/<algo>/`` holds ``model.zip`` (SB3), ``vecnormalize.json``
(observation mean/var of the training VecNormalize), ``config.yml`` (the resolved training config,
including the residual spec if any), ``command.txt``, ``run.json`` (seed, git revision) and
``results.json`` (held-out evaluation). A training run directory has the same files, so
:func:`load_agent` loads either.

>>> from agents import available_pretrained, load_pretrained
>>> agent = load_pretrained("tether_env/Deploy-v1", "ppo")
>>> action, _ = agent.predict(obs, deterministic=True)   # obs straight from the env
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from .learners import backend_of

PRETRAINED_DIR = Path(__file__).parent / "pretrained"
ENV_NAMESPACE = "tether_env/"
MODEL_FILE, STATS_FILE, CONFIG_FILE = "model.zip", "vecnormalize.json", "config.yml"
# optional metadata, parsed (and checked) when present: PretrainedAgent.run_info / .results
RUN_FILE, RESULTS_FILE, COMMAND_FILE = "run.json", "results.json", "command.txt"
STATS_KEYS = ("obs_mean", "obs_var", "epsilon", "clip_obs")
CONFIG_KEYS = ("env_id", "algo")


class PretrainedAgentError(ValueError):
    """An unknown (env, algo) pair or an agent directory that cannot be loaded."""


def model_class(config: dict) -> type:
    """The class that saved an agent's model: its config's algo on its ``backend`` (a config
    from before backends: the algo's default, ``sb3``), :func:`agents.learners.learner_class`;
    an unknown algo or backend, or a backend not installed, raises naming the valid ones or the
    extra to install."""
    from .learners import learner_class

    backend = (config.get("hyperparams") or {}).get("backend")
    try:
        return learner_class(config.get("algo", "ppo"), backend)
    except ValueError as exc:  # MissingBackendError is one
        raise PretrainedAgentError(str(exc)) from None


class PretrainedAgent:
    """A trained policy with SB3's ``predict`` that takes the env's *raw* observations.

    It applies the training VecNormalize's observation normalisation itself, and for residual
    agents adds the scaled correction to the base controller's action.
    """

    def __init__(self, model: Any, obs_stats: dict | None, config: dict, path: Path | None = None):
        self.model = model
        self.config = config
        self.env_id: str = config.get("env_id", "")
        self.algo: str = config.get("algo", "")
        self.backend: str = backend_of(type(model))  # sb3, sbx
        self.path = path
        self.run_info: dict | None = None  # run.json (seed, git revision, ...), if shipped
        self.results: dict | None = None  # results.json (held-out evaluation), if shipped
        self._stats = obs_stats if obs_stats and obs_stats.get("norm_obs", True) else None
        if self._stats is not None:
            self._mean = np.asarray(obs_stats["obs_mean"], dtype=np.float64)
            self._std = np.sqrt(
                np.asarray(obs_stats["obs_var"], dtype=np.float64) + obs_stats["epsilon"]
            )
            self._clip = float(obs_stats["clip_obs"])
        hp = config.get("hyperparams", {})
        self.residual = None
        if hp.get("residual"):
            from .residual import ResidualSpec

            self.residual = ResidualSpec(**hp["residual"])
            self._base = self.residual.make_base(self.training_task())

    def training_task(self):
        """The ``TaskConfig`` of the training env (registered kwargs of ``env_id`` and the
        config's ``env_kwargs``, without reward weights)."""
        from tether_env._registration import ENV_KWARGS
        from tether_env.envs.interface import make_task

        if self.env_id not in ENV_KWARGS:
            raise PretrainedAgentError(
                f"{self!r}: unknown training env id {self.env_id!r}; valid: {sorted(ENV_KWARGS)}"
            )
        hp = self.config.get("hyperparams", {})
        env_kwargs = {k: v for k, v in (hp.get("env_kwargs") or {}).items() if k != "reward"}
        return make_task({**ENV_KWARGS[self.env_id], **env_kwargs})

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        """VecNormalize's obs transform: clip((obs - mean) / sqrt(var + eps), +-clip_obs)."""
        obs = np.asarray(observation, dtype=np.float64)
        if self._stats is None:
            return obs.astype(np.float32)
        return np.clip((obs - self._mean) / self._std, -self._clip, self._clip).astype(np.float32)

    @property
    def observation_shape(self) -> tuple[int, ...]:
        """Shape of one observation of the agent's training env."""
        return tuple(self.model.observation_space.shape)

    def check_env(self, env, allow_other_task: bool = False) -> None:
        """Raise unless ``env`` is the training env's task and version: its observation and action
        spaces (always), and the task name and version of its env id ("tether_env/Deploy-v1" ->
        ("Deploy", 1)); an env without an id (a vector env built directly) is compared by its
        ``TaskConfig`` (lengths, stiffness, version). ``allow_other_task`` skips the task check
        (e.g. a Deploy agent scored on Retrieve on purpose), never the space check."""
        unwrapped = getattr(env, "unwrapped", env)
        obs_space = getattr(unwrapped, "single_observation_space", None) or env.observation_space
        act_space = getattr(unwrapped, "single_action_space", None) or env.action_space
        env_id = _env_id(env)
        name = env_id or type(unwrapped).__name__
        for what, mine, theirs in (
            ("observation", self.model.observation_space, obs_space),
            ("action", self.model.action_space, act_space),
        ):
            if tuple(mine.shape) != tuple(theirs.shape):
                raise PretrainedAgentError(
                    f"{self!r} was trained on {self.env_id} with {what} space shape "
                    f"{tuple(mine.shape)}; {name} has {what} space shape {tuple(theirs.shape)}"
                )
        if allow_other_task:
            return
        override = "pass allow_other_task=True (--allow-other-task) to run it there anyway"
        if env_id is not None:
            if task_and_version(env_id) != task_and_version(self.env_id):
                raise PretrainedAgentError(
                    f"{self!r} was trained on {self.env_id}, not on {env_id}; {override}"
                )
            return
        task = getattr(unwrapped, "task", None)
        if task is None:
            raise PretrainedAgentError(
                f"cannot tell the task of {name} (no env id, no task); {override}"
            )
        mine = self.training_task()
        differ = [k for k in TASK_IDENTITY if getattr(task, k) != getattr(mine, k)]
        if differ:
            raise PretrainedAgentError(
                f"{self!r} was trained on {self.env_id}; {name}'s task differs in {differ} "
                f"({', '.join(f'{k}={getattr(task, k)!r}' for k in differ)}); {override}"
            )

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """SB3 ``PolicyPredictor.predict`` on raw observations, shape (n_obs,) or (n, n_obs)."""
        obs = np.asarray(observation, dtype=np.float64)
        if obs.shape[-1:] != self.observation_shape:
            raise PretrainedAgentError(
                f"{self!r} was trained on {self.env_id} with observations of shape "
                f"{self.observation_shape}; got shape {obs.shape[-1:]} (an env of another task "
                f"version?)"
            )
        action, state = self.model.predict(self.normalize(obs), state, episode_start, deterministic)
        if self.residual is not None:
            base, _ = self._base.predict(obs)
            action = self.residual.compose(base, action, obs).astype(np.float32)
        return action, state

    def __repr__(self) -> str:
        return (
            f"PretrainedAgent(env_id={self.env_id!r}, algo={self.algo!r}, path={str(self.path)!r})"
        )


SHARED_PARAMETER_AGENTS = "shared-parameter PPO (decentralised)"  # config["agents"] of such runs


class SharedParameterAgent(PretrainedAgent):
    """A decentralised agent (``python -m train.decentralised train``): one policy shared by the
    three satellites, each acting on its own satellite's observation and a one-hot agent id
    (``tether_env.multiagent.satellites``). ``predict`` takes the single env's raw observation
    and returns the joint action, so it runs wherever a central agent runs."""

    def __init__(self, model: Any, obs_stats: dict | None, config: dict, path: Path | None = None):
        from types import SimpleNamespace

        from .decentralised import SharedParameterPolicy

        super().__init__(model, obs_stats, config, path)
        self.task = self.training_task()
        # the rows' observation statistics, applied as the training VecNormalize applied them
        rows = None if self._stats is None else SimpleNamespace(normalize_obs=self.normalize)
        self._shared = SharedParameterPolicy(model, self.task, rows)

    @property
    def observation_shape(self) -> tuple[int, ...]:
        """Shape of one observation of the single env (the model's are the satellites' rows)."""
        from tether_env.envs import interface

        return tuple(interface.observation_space(self.task).shape)

    def check_env(self, env, allow_other_task: bool = False) -> None:
        unwrapped = getattr(env, "unwrapped", env)
        obs_space = getattr(unwrapped, "single_observation_space", None) or env.observation_space
        if tuple(obs_space.shape) != self.observation_shape:
            raise PretrainedAgentError(
                f"{self!r} was trained on {self.env_id} with observation space shape "
                f"{self.observation_shape}; the env has {tuple(obs_space.shape)}"
            )
        if allow_other_task:
            return
        env_id = _env_id(env)
        if env_id is not None and task_and_version(env_id) != task_and_version(self.env_id):
            raise PretrainedAgentError(
                f"{self!r} was trained on {self.env_id}, not on {env_id}; pass "
                "allow_other_task=True (--allow-other-task) to run it there anyway"
            )

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """The joint action of the three satellites for a raw single-env observation, shape
        (n_obs,) or (n, n_obs)."""
        obs = np.asarray(observation, dtype=np.float32)
        if obs.shape[-1:] != self.observation_shape:
            raise PretrainedAgentError(
                f"{self!r} was trained on {self.env_id} with observations of shape "
                f"{self.observation_shape}; got shape {obs.shape[-1:]}"
            )
        return self._shared.predict(obs, state, episode_start, deterministic)

    def __repr__(self) -> str:
        return f"SharedParameterAgent(env_id={self.env_id!r}, path={str(self.path)!r})"


# the TaskConfig fields that tell the tasks apart when an env carries no id
TASK_IDENTITY = ("initial_lengths_m", "final_lengths_m", "stiffness_m", "version", "manoeuvre")


def task_and_version(env_id: str) -> tuple[str, int | None]:
    """("Deploy", 1) for "tether_env/Deploy-v1" (Gymnasium's id grammar)."""
    from gymnasium.envs.registration import parse_env_id

    try:
        _, name, version = parse_env_id(env_id)
    except Exception as exc:  # gymnasium raises its own error types for a malformed id
        raise PretrainedAgentError(f"{env_id!r} is not an env id ({exc})") from exc
    return name, version


def _env_id(env) -> str | None:
    """The env id of a Gymnasium env / vector env (its spec) or of the SB3 adapter, else None."""
    unwrapped = getattr(env, "unwrapped", env)
    spec = getattr(env, "spec", None) or getattr(unwrapped, "spec", None)
    return getattr(spec, "id", None) or getattr(unwrapped, "env_id", None)


def load_agent(path: str | Path) -> PretrainedAgent:
    """Load an agent directory (shipped agent or training run dir) or a ``model.zip`` in one."""
    path = Path(path)
    directory = path.parent if path.suffix == ".zip" else path
    model_path = path if path.suffix == ".zip" else path / MODEL_FILE
    if not model_path.is_file():
        raise PretrainedAgentError(f"no {MODEL_FILE} in {str(directory)!r}")
    config_path = directory / CONFIG_FILE
    if not config_path.is_file() and directory.name == "checkpoints":  # a run's checkpoint
        config_path = directory.parent / CONFIG_FILE
    if not config_path.is_file():
        raise PretrainedAgentError(f"no {CONFIG_FILE} next to {str(model_path)!r}")
    config = _read_config(config_path)
    stats_path = stats_for(model_path)
    if stats_path.is_file():
        stats = _read_stats(stats_path)
    elif (config.get("hyperparams") or {}).get("normalize"):
        raise PretrainedAgentError(
            f"{str(model_path)!r} was trained with VecNormalize but {stats_path.name} is missing"
        )
    else:
        stats = None
    run_info = _read_json(directory / RUN_FILE) if (directory / RUN_FILE).is_file() else None
    results = _read_json(directory / RESULTS_FILE) if (directory / RESULTS_FILE).is_file() else None
    if (directory / COMMAND_FILE).is_file():
        _read_text(directory / COMMAND_FILE)
    cls = model_class(config)
    # schedules are pickled closures; they are not needed to act, so replace them
    custom = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0, "clip_range": lambda _: 0.0}
    try:
        model = cls.load(model_path, device="cpu", custom_objects=custom)
    except Exception as exc:
        raise PretrainedAgentError(
            f"could not load the model file {str(model_path)!r} ({type(exc).__name__}: {exc}); "
            f"it may be corrupt. Shipped agents: {_listing()}"
        ) from exc
    kind = (
        SharedParameterAgent if config.get("agents") == SHARED_PARAMETER_AGENTS else PretrainedAgent
    )
    agent = kind(model, stats, config, directory)
    agent.run_info, agent.results = run_info, results
    return agent


def _corrupt(path: Path, what: str) -> PretrainedAgentError:
    return PretrainedAgentError(
        f"could not read {str(path)!r}: {what}; the file may be corrupt or truncated. "
        f"Shipped agents: {_listing()}"
    )


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise _corrupt(path, f"{type(exc).__name__}: {exc}") from exc


def _read_json(path: Path) -> dict:
    """A JSON object from ``path``; anything else raises PretrainedAgentError naming the file."""
    try:
        data = json.loads(_read_text(path))
    except json.JSONDecodeError as exc:
        raise _corrupt(path, f"invalid JSON ({exc})") from exc
    if not isinstance(data, dict):
        raise _corrupt(path, f"expected a JSON object, got {type(data).__name__}")
    return data


def _read_config(path: Path) -> dict:
    """The resolved training config (YAML mapping with ``CONFIG_KEYS``)."""
    import yaml

    try:
        config = yaml.safe_load(_read_text(path))
    except yaml.YAMLError as exc:
        raise _corrupt(path, f"invalid YAML ({exc})") from exc
    if not isinstance(config, dict):
        raise _corrupt(path, f"expected a YAML mapping, got {type(config).__name__}")
    missing = [k for k in CONFIG_KEYS if k not in config]
    if missing:
        raise _corrupt(path, f"missing key(s) {missing}")
    if not isinstance(config.get("hyperparams") or {}, dict):
        raise _corrupt(path, "hyperparams must be a mapping")
    return config


def _read_stats(path: Path) -> dict:
    """VecNormalize statistics (JSON, or the pickle of a run's checkpoint): ``STATS_KEYS``,
    equal-length finite mean/var, var >= 0."""
    stats = _read_pickled_stats(path) if path.suffix == ".pkl" else _read_json(path)
    missing = [k for k in STATS_KEYS if k not in stats]
    if missing:
        raise _corrupt(path, f"missing key(s) {missing}")
    try:
        mean = np.asarray(stats["obs_mean"], dtype=np.float64)
        var = np.asarray(stats["obs_var"], dtype=np.float64)
        scalars = np.array([stats["epsilon"], stats["clip_obs"]], dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise _corrupt(path, f"non-numeric statistics ({exc})") from exc
    ok = (
        mean.ndim == 1
        and mean.shape == var.shape
        and np.all(np.isfinite(mean))
        and np.all(np.isfinite(var))
        and np.all(var >= 0.0)
        and np.all(np.isfinite(scalars))
    )
    if not ok:
        raise _corrupt(
            path,
            f"obs_mean {mean.shape} and obs_var {var.shape} must be equal-length finite vectors "
            "with var >= 0, epsilon and clip_obs finite",
        )
    return stats


def _read_pickled_stats(path: Path) -> dict:
    """The statistics of a ``VecNormalize`` pickled by SB3's ``CheckpointCallback`` (a training
    run's own file: unpickling runs code, so shipped agents carry JSON instead)."""
    import pickle

    try:
        with open(path, "rb") as f:
            norm = pickle.load(f)
        return stats_dict(norm)
    except (OSError, pickle.UnpicklingError, AttributeError, EOFError) as exc:
        raise _corrupt(path, f"not a VecNormalize pickle ({exc})") from exc


def stats_for(model_path: Path) -> Path:
    """The VecNormalize statistics saved with a model: model.zip -> vecnormalize.json,
    best_model.zip -> best_vecnormalize.json, a run's checkpoint model_N_steps.zip -> SB3
    ``CheckpointCallback``'s model_vecnormalize_N_steps.pkl."""
    name = model_path.stem
    if name == "model":
        return model_path.with_name(STATS_FILE)
    if name == "best_model":
        return model_path.with_name("best_" + STATS_FILE)
    if name.startswith("model_") and name.endswith("_steps"):
        return model_path.with_name("model_vecnormalize_" + name.removeprefix("model_") + ".pkl")
    return model_path.with_name(STATS_FILE)


def stats_dict(norm) -> dict:
    """Plain observation statistics of a ``VecNormalize`` (the JSON format of ``STATS_FILE``);
    identity (mean 0, var 1) when observations are not normalised (SB3 then keeps no
    ``obs_rms``)."""
    if norm.norm_obs:
        mean, var = norm.obs_rms.mean, norm.obs_rms.var
    else:
        mean = np.zeros(norm.observation_space.shape)
        var = np.ones(norm.observation_space.shape)
    return {
        "obs_mean": np.asarray(mean).tolist(),
        "obs_var": np.asarray(var).tolist(),
        "clip_obs": float(norm.clip_obs),
        "epsilon": float(norm.epsilon),
        "norm_obs": bool(norm.norm_obs),
    }


def _env_dir_name(env_id: str) -> str:
    return env_id.removeprefix(ENV_NAMESPACE)


def available_pretrained() -> list[tuple[str, str]]:
    """The shipped ``(env_id, algo)`` pairs, e.g. ``("tether_env/Deploy-v1", "ppo")``."""
    if not PRETRAINED_DIR.is_dir():
        return []
    return sorted(
        (ENV_NAMESPACE + model.parent.parent.name, model.parent.name)
        for model in PRETRAINED_DIR.glob(f"*/*/{MODEL_FILE}")
    )


def _listing() -> str:
    return ", ".join(f"({env!r}, {algo!r})" for env, algo in available_pretrained()) or "none"


def pretrained_path(env_id: str, algo: str) -> Path:
    """Directory of a shipped agent; unknown env ids / algos raise with the valid ones."""
    pairs = available_pretrained()
    envs = sorted({env for env, _ in pairs})
    full_id = env_id if env_id.startswith(ENV_NAMESPACE) else ENV_NAMESPACE + env_id
    if full_id not in envs:
        raise PretrainedAgentError(
            f"no pretrained agents for env {env_id!r}; envs with agents: {envs}"
        )
    algos = sorted(a for env, a in pairs if env == full_id)
    if algo not in algos:
        raise PretrainedAgentError(
            f"no pretrained {algo!r} agent for {full_id!r}; valid algos: {algos}"
        )
    return PRETRAINED_DIR / _env_dir_name(full_id) / algo


def load_pretrained(env_id: str, algo: str) -> PretrainedAgent:
    """The shipped agent for ``env_id`` (``"tether_env/Deploy-v0"`` or ``"Deploy-v0"``) and ``algo``
    (``"ppo"``, ``"sac"``, ``"residual_ppo"``, ...; see :func:`available_pretrained`)."""
    return load_agent(pretrained_path(env_id, algo))
