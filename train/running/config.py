"""Hyperparameters: rl-baselines3-zoo-style YAML keyed by env id, resolved into one flat dict.

``--config`` also accepts a run directory's (or shipped agent's) ``config.yml``, so
``python -m train --env E --algo A --seed S --config agents/pretrained/<E>/<A>/config.yml``
retrains a shipped agent.

``train/hyperparams/<algo>.yml`` maps env ids (and ``default``) to entries. An env's entry is
merged over ``default`` (one level; ``policy_kwargs``, ``env_kwargs``, ``normalize`` are replaced
whole, not merged). Keys (zoo names where zoo has one):

* ``n_timesteps``, ``n_envs``, ``policy``, ``normalize`` (bool or VecNormalize kwargs, also as
  zoo's string),
  ``policy_kwargs`` (dict, or a zoo-style ``"dict(...)"`` string), ``env_kwargs`` (constructor
  kwargs of the env, e.g. ``reward: {slack: 2.0}``);
* ``residual`` (``{base: damper, scale: 0.2}``: learn a correction on a classical controller,
  see :mod:`agents.residual`);
* ``bc_warmstart`` (behaviour cloning of a baseline into the actor, :mod:`train.running.bc`),
  ``freeze_actor_steps`` (critic-only steps after it), ``freeze_obs_stats`` (default true with a
  warm start: the observation statistics stay those the actor was cloned with);
* ``curriculum`` (``{duration_orbits_range: [6, 8], steps: 1500000}``: start the training env's
  scenario ranges there and anneal them linearly to the task's own,
  :class:`train.running.callbacks.TaskCurriculum`);
* ``stiffness_curriculum`` (``{start: 1.0e6, begin: 1000000, end: 4000000, log_std_caps:
  {log_std: -3.5}}``: train on a softer tether first, stiffened geometrically to the task's own
  between ``begin`` and ``end``, the exploration std capped in proportion to (1/C)^std_exponent,
  :class:`train.running.stiffness.StiffnessCurriculum`);
* ``truncated_starts`` (``{share: 0.5, steps: 64}``: over-sample episode starts by cutting that
  share of the sub-envs' episodes short as time-limit truncations,
  :class:`train.running.envs.TruncatedStarts`; training env only);
* ``failure_replay`` (``{share: 0.25, capacity: 256}``: start that share of new training episodes
  from the scenarios of recently failed ones, :class:`train.running.replay.FailureReplay`; training
  env only);
* ``eval_freq``, ``n_eval_episodes``, ``save_freq``, ``report_episodes`` (run bookkeeping, in
  env steps summed over sub-envs / episodes);
* ``backend`` (``sb3`` or ``sbx``: the library the algorithm runs on, :mod:`agents.learners`;
  default the algorithm's first, ``sb3`` where it has one; ``tqc`` and ``crossq`` run on
  ``sbx`` only);
* everything else is passed to the SB3 algorithm's constructor (``learning_rate: lin_3e-4`` is a
  linear schedule, as in zoo).
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import yaml

from agents.learners import default_backend, learner_class, loaded_learner_classes

# Names say how an agent was made: a plain algorithm name ("ppo") learned with that algorithm
# from scratch; "bc_" agents start from a behaviour clone of the damper; "residual_" agents learn a
# correction on top of it. The config of each is checked against its name (``check_provenance``).
ALGOS = ("ppo", "sac", "td3", "tqc", "crossq", "ars", "residual_ppo", "bc_ppo", "bc_sac")
DEFAULT_ALGO = "ppo"  # python -m train's algorithm: the main job, PPO from scratch
FROM_SCRATCH_ALGOS = ("ppo", "sac", "td3", "tqc", "crossq", "ars")
_SCRATCH = "from scratch (no behaviour cloning, no classical controller in the policy or loop)"
PROVENANCE = {
    "ppo": f"PPO {_SCRATCH}",
    "sac": f"SAC {_SCRATCH}",
    "td3": f"TD3 {_SCRATCH}",
    "tqc": f"TQC {_SCRATCH}",
    "crossq": f"CrossQ {_SCRATCH}",
    "ars": f"ARS (augmented random search) {_SCRATCH}",
    "residual_ppo": "residual PPO: a learned correction added to the shaping + damper controller",
    "bc_ppo": "behaviour clone of the shaping + damper controller, fine-tuned with PPO",
    "bc_sac": "behaviour clone of the shaping + damper controller, fine-tuned with SAC",
}
# next to the groups, not in running: the sweeps, the decentralised runs and rl-zoo3 read it too
HYPERPARAMS_DIR = Path(__file__).parent.parent / "hyperparams"
DEFAULT_KEY = "default"
LINEAR_PREFIX = "lin_"  # zoo's linear schedule, "lin_3e-4"
# algorithm kwargs that take a number or a schedule string (:func:`schedule`)
SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")
RUN_KEYS = (
    "n_timesteps",
    "n_envs",
    "policy",
    "normalize",
    "policy_kwargs",
    "env_kwargs",
    "residual",
    "eval_freq",
    "n_eval_episodes",
    "n_eval_envs",
    "save_freq",
    "report_episodes",
    "bc_warmstart",
    "freeze_actor_steps",
    "freeze_obs_stats",
    "curriculum",
    "stiffness_curriculum",
    "truncated_starts",
    "failure_replay",
    "backend",
)
BACKEND_KEY = "backend"
# constructor arguments the run itself passes (a config that sets one would collide with it)
RUN_SET_ARGS = (
    "policy",
    "env",
    "seed",
    "device",
    "tensorboard_log",
    "verbose",
    "_init_setup_model",
)
# config keys the run turns into constructor arguments itself
# action_noise_std -> action_noise (NormalActionNoise); candidate_episodes -> ARS's
# n_eval_episodes (episodes per candidate; the run key n_eval_episodes is the EvalCallback's)
TRANSLATED_KEYS = ("action_noise_std", "candidate_episodes")


class ConfigError(ValueError):
    """A configuration file that cannot be used: the message names the file, and the line or
    the key."""


def read_yaml(path: str | Path) -> Any:
    """The YAML document in ``path``; a missing file, or one that does not parse, raises with
    the file and, for a syntax error, its line and column."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{str(path)!r} does not exist (or is not a file)")
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        what = getattr(exc, "problem", None) or type(exc).__name__
        raise ConfigError(f"{where}: not valid YAML: {what}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a text file ({exc.reason})") from None


def algo_class(algo: str, backend: str | None = None) -> type:
    """The class ``algo`` trains with on ``backend`` (None: the algorithm's default), imported
    on use (:func:`agents.learners.learner_class`: SBX, and so JAX, only when asked for)."""
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; valid algos: {list(ALGOS)}")
    return learner_class(algo, backend)


def constructor_args(cls: type) -> set[str]:
    """The keyword arguments of an SB3 algorithm's constructor."""
    import inspect

    names: set[str] = set()
    for klass in cls.__mro__:  # a subclass passing **kwargs on (agents.ars.ARS) takes its base's
        if "__init__" not in vars(klass):
            continue
        params = inspect.signature(klass.__init__).parameters.values()
        names |= {p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)} - {
            "self"
        }
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            break
    return names


def check_algo_keys(algo: str, hyperparams: dict, source: str) -> None:
    """Refuse a config whose algorithm keys ``algo``'s SB3 class does not take, naming them, the
    classes that do take them (a config written for another algorithm) and ``source``; and keys
    the run sets itself."""
    _, algo_kwargs = split(hyperparams)
    backend = hyperparams.get(BACKEND_KEY) or default_backend(algo)
    cls = algo_class(algo, backend)
    takes = constructor_args(cls) - set(RUN_SET_ARGS)
    collide = sorted(set(algo_kwargs) & set(RUN_SET_ARGS))
    if collide:
        raise ConfigError(
            f"{source}: {collide} are set by the run itself (--seed, the policy key), not by "
            "the config; remove them"
        )
    unknown = sorted(set(algo_kwargs) - takes - set(TRANSLATED_KEYS))
    if not unknown:
        return
    owners = sorted(  # among the classes of the same backend (no other library is imported)
        {
            other.__name__
            for other in loaded_learner_classes(backend).values()
            if other is not cls and set(unknown) <= constructor_args(other)
        }
    )
    library = cls.__module__.split(".")[0]
    hint = f"; they are {' and '.join(owners)} keys: a config for another algorithm?"
    raise ConfigError(
        f"{source}: {algo} trains with {library}'s {cls.__name__}, which takes no {unknown}"
        + (hint if owners else " (nor are they run keys, train.running.config.RUN_KEYS)")
    )


# the keys whose value may be a zoo-style "dict(...)" string (parse_dict_string)
ZOO_KEYS = ("policy_kwargs", "env_kwargs", "normalize")


def load_hyperparams(algo: str, env_id: str, config_file: str | Path | None = None) -> dict:
    """The resolved hyperparameters of ``algo`` on ``env_id`` (from ``config_file`` if given)."""
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; valid algos: {list(ALGOS)}")
    path = Path(config_file) if config_file else HYPERPARAMS_DIR / f"{algo}.yml"
    if not path.is_file():
        raise FileNotFoundError(f"hyperparameter file {str(path)!r} does not exist")
    table = read_yaml(path) or {}
    if not isinstance(table, dict):
        raise ConfigError(f"{path}: expected a mapping of env ids to hyperparameters")
    if "hyperparams" in table and "env_id" in table:  # a run's / shipped agent's config.yml
        if table["env_id"] != env_id or table.get("algo", algo) != algo:
            raise ConfigError(
                f"{path} is the config of {table.get('algo')} on {table['env_id']}, "
                f"not of {algo} on {env_id}"
            )
        if not isinstance(table["hyperparams"], dict):
            raise ConfigError(f"{path}: hyperparams must be a mapping")
        return _parsed(copy.deepcopy(table["hyperparams"]), path)
    if env_id not in table and DEFAULT_KEY not in table:
        raise ConfigError(
            f"{path} has no entry for {env_id!r} and no {DEFAULT_KEY!r} entry; "
            f"entries: {sorted(map(str, table))}"
        )
    for key in (DEFAULT_KEY, env_id):
        if not isinstance(table.get(key) or {}, dict):
            raise ConfigError(f"{path}: the {key!r} entry must be a mapping of hyperparameters")
    resolved = copy.deepcopy(table.get(DEFAULT_KEY, {}) or {})
    resolved.update(copy.deepcopy(table.get(env_id, {}) or {}))
    return _parsed(resolved, path)


def _parsed(resolved: dict, path: Path) -> dict:
    """``resolved`` with its zoo strings parsed (a run's config.yml writes a policy_kwargs that
    holds a torch class as one) and its schedule strings checked."""
    for key in ZOO_KEYS:  # zoo: "dict(...)", "{...}"
        if isinstance(resolved.get(key), str):
            try:
                resolved[key] = parse_dict_string(resolved[key])
            except ValueError as exc:
                raise ConfigError(f"{path}: {key}: {exc}") from None
    for key in SCHEDULE_KEYS:
        if key in resolved:
            schedule(resolved[key], f"{path}: {key}")  # refuse a bad schedule string up front
    return resolved


def check_provenance(algo: str, hyperparams: dict) -> bool:
    """True if the config learns from scratch; raises if it contradicts the algo's name."""
    warm = bool(hyperparams.get("bc_warmstart"))
    residual = bool(hyperparams.get("residual"))
    if algo in FROM_SCRATCH_ALGOS and (warm or residual):
        what = "bc_warmstart" if warm else "residual"
        raise ValueError(
            f"algo {algo!r} means learned from scratch, but the config sets {what!r}; use "
            f"{'bc_' + algo if warm else 'residual_' + algo!r} for that agent"
        )
    if algo.startswith("bc_") and not warm:
        raise ValueError(f"algo {algo!r} needs a bc_warmstart entry in its config")
    return algo in FROM_SCRATCH_ALGOS


def parse_dict_string(text: str) -> dict:
    """A zoo-style ``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"`` or ``"{'a': 1}"`` string
    -> dict, parsed as a literal (no ``eval``): dicts, ``dict(key=...)`` calls, lists, tuples,
    numbers, strings, booleans, None, and ``nn.NAME`` for a ``torch.nn`` module class."""
    import ast

    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"cannot parse {text!r} as a dict(...) string: {exc.msg}") from None
    value = _literal(tree.body, text)
    if not isinstance(value, dict):
        raise ValueError(f"expected a dict(...) or {{...}} string, got {text!r}")
    return value


def _literal(node, text: str) -> Any:
    """The value of one node of a zoo dict string; anything but a literal is refused."""
    import ast

    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict":
        if node.args or any(k.arg is None for k in node.keywords):
            raise ValueError(f"dict(...) takes keyword arguments only, in {text!r}")
        return {k.arg: _literal(k.value, text) for k in node.keywords}
    if isinstance(node, ast.Dict):
        if any(k is None for k in node.keys):
            raise ValueError(f"** unpacking is not allowed, in {text!r}")
        return {
            _literal(k, text): _literal(v, text)
            for k, v in zip(node.keys, node.values, strict=True)
        }
    if isinstance(node, (ast.List, ast.Tuple)):
        items = [_literal(item, text) for item in node.elts]
        return items if isinstance(node, ast.List) else tuple(items)
    if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
        if node.value.id == "nn":
            return torch_module_class(node.attr, text)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        operand = _literal(node.operand, text)
        if isinstance(operand, (int, float)) and not isinstance(operand, bool):
            return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.Constant):
        return node.value
    raise ValueError(
        f"{ast.unparse(node)!r} in {text!r} is not a literal; a dict string may hold numbers, "
        "strings, booleans, None, lists, tuples, dicts and nn.NAME (a torch.nn module class)"
    )


def torch_module_class(name: str, text: str = "") -> type:
    """``torch.nn.NAME`` if it is a module class (``nn.Tanh``, ``nn.ReLU``), else ValueError."""
    import torch.nn as nn

    cls = getattr(nn, name, None)
    if not (isinstance(cls, type) and issubclass(cls, nn.Module)):
        where = f" in {text!r}" if text else ""
        raise ValueError(f"nn.{name}{where} is not a torch.nn module class (e.g. nn.Tanh)")
    return cls


def split(hyperparams: dict) -> tuple[dict, dict]:
    """(run keys, algorithm constructor kwargs)."""
    run = {k: v for k, v in hyperparams.items() if k in RUN_KEYS}
    algo_kwargs = {k: v for k, v in hyperparams.items() if k not in RUN_KEYS}
    return run, algo_kwargs


def schedule(value: Any, key: str = "learning_rate"):
    """``"lin_3e-4"`` -> SB3's ``LinearSchedule`` from 3e-4 at the start to 0 at the end (zoo's
    convention); numbers pass through; any other string is refused, naming ``key``."""
    if not isinstance(value, str):
        return value
    from stable_baselines3.common.utils import LinearSchedule

    number = value[len(LINEAR_PREFIX) :] if value.startswith(LINEAR_PREFIX) else None
    try:
        start = float(number) if number is not None else math.nan
    except ValueError:
        start = math.nan
    if not (math.isfinite(start) and start > 0):
        raise ValueError(
            f"{key}: {value!r} is not a schedule; use a number or {LINEAR_PREFIX}START with "
            "START a finite number > 0 (e.g. lin_3e-4: linear from 3e-4 to 0)"
        )
    return LinearSchedule(start, 0.0, 1.0)


def to_yaml(data: dict) -> str:
    """YAML text of a resolved config (tuples become lists)."""
    return yaml.safe_dump(_plain(data), sort_keys=False)


def _plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        # YAML has no torch class: a zoo key that holds one is written as the zoo string that
        # the loader parses back (_parsed)
        return {
            str(k): _zoo_string(v) if k in ZOO_KEYS and _holds_module_class(v) else _plain(v)
            for k, v in obj.items()
        }
    if _is_module_class(obj):
        raise ValueError(f"a torch class ({obj.__name__}) outside {ZOO_KEYS} cannot be written")
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if hasattr(obj, "item"):
        return obj.item()
    return obj


def _is_module_class(obj: Any) -> bool:
    import torch.nn as nn

    return isinstance(obj, type) and issubclass(obj, nn.Module)


def _holds_module_class(obj: Any) -> bool:
    if isinstance(obj, dict):
        return any(_holds_module_class(v) for v in obj.values())
    if isinstance(obj, (list, tuple)):
        return any(_holds_module_class(v) for v in obj)
    return _is_module_class(obj)


def _zoo_string(obj: Any) -> str:
    """The zoo-style literal :func:`parse_dict_string` reads back to ``obj`` (``nn.NAME`` for a
    torch.nn module class)."""
    if isinstance(obj, dict):
        if all(isinstance(k, str) and k.isidentifier() for k in obj):
            return "dict(" + ", ".join(f"{k}={_zoo_string(v)}" for k, v in obj.items()) + ")"
        return "{" + ", ".join(f"{k!r}: {_zoo_string(v)}" for k, v in obj.items()) + "}"
    if isinstance(obj, list):
        return "[" + ", ".join(_zoo_string(v) for v in obj) + "]"
    if isinstance(obj, tuple):
        return "(" + "".join(f"{_zoo_string(v)}, " for v in obj).rstrip(" ") + ")"
    if _is_module_class(obj):
        return f"nn.{obj.__name__}"
    if hasattr(obj, "item"):
        obj = obj.item()
    return repr(obj)
