"""The learning algorithms an agent is trained with: its algo name and backend -> the class.

Two backends share one model format and one set of tools:

* ``sb3``: Stable-Baselines3 (torch), the ``train`` extra;
* ``sbx``: SBX, Stable-Baselines-Jax (the ``jax`` extra, ``pip install -e ".[jax]"``). Its
  off-policy classes subclass SB3's ``OffPolicyAlgorithm``: SB3's vector envs, VecNormalize,
  callbacks, ``predict`` and zip archive serve them unchanged (the archive holds the pickled
  JAX states in its ``data`` member instead of torch ``.pth`` members).

The first backend listed for an algorithm is its default (``sac``: ``sb3``). A variant name
(``bc_sac``, ``residual_ppo``) trains on ``sb3`` only: the behaviour-cloned warm start writes
torch weights. Each class is imported on use, so importing this module (or ``agents``, or
``train``) imports neither library, and JAX only when an SBX algorithm is asked for.
"""

from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path

SB3, SBX = "sb3", "sbx"
BACKENDS = (SB3, SBX)
JAX_EXTRA = 'pip install -e ".[jax]"'
# the package each backend imports, and the extra that installs it
BACKEND_PACKAGES = {
    SB3: ("stable_baselines3", 'pip install -e ".[train]"'),
    SBX: ("sbx", JAX_EXTRA),
}
# algorithm -> {backend: class name in the backend's package, or "module:Class" for a class of
# this project built on the backend}; the first backend is the default
LEARNERS = {
    "ppo": {SB3: "PPO"},
    # sb3-contrib's ARS (the train extra), its +/- pairs on common scenarios: agents.ars
    "ars": {SB3: "agents.ars:ARS"},
    "sac": {SB3: "SAC", SBX: "SAC"},
    "td3": {SB3: "TD3"},
    "tqc": {SBX: "TQC"},
    "crossq": {SBX: "CrossQ"},
}
VARIANT_PREFIXES = ("residual_", "bc_")  # a learned correction / a behaviour-cloned start


class MissingBackendError(ImportError, ValueError):
    """A backend whose package is not installed; the message names the extra that installs it
    (a ValueError too: the command lines refuse it in one line, as other bad input)."""


def base_algo(algo: str) -> str:
    """The algorithm under a variant name: ``bc_sac`` -> ``sac``; ``tqc`` -> ``tqc``."""
    for prefix in VARIANT_PREFIXES:
        algo = algo.removeprefix(prefix)
    return algo


def backends(algo: str) -> tuple[str, ...]:
    """The backends ``algo`` trains on, its default first; ValueError for an unknown algo."""
    base = base_algo(algo)
    if base not in LEARNERS:
        raise ValueError(
            f"unknown algo {algo!r}; valid algos: {sorted(LEARNERS)} and their residual_ and bc_ "
            "variants"
        )
    if base != algo:  # a variant's warm start and frozen actor are torch code
        return (SB3,)
    return tuple(LEARNERS[base])


def default_backend(algo: str) -> str:
    """The backend ``algo`` trains on when its config names none (``sac``: ``sb3``)."""
    return backends(algo)[0]


def check_backend(algo: str, backend: object) -> str:
    """``backend`` if ``algo`` trains on it; else ValueError naming both and the valid values."""
    valid = backends(algo)
    if backend not in valid:
        raise ValueError(f"backend {backend!r} is not a backend of {algo}; valid: {list(valid)}")
    return str(backend)


def backend_installed(backend: str) -> bool:
    """Whether the package of ``backend`` can be imported (without importing it)."""
    return importlib.util.find_spec(BACKEND_PACKAGES[backend][0]) is not None


def learner_class(algo: str, backend: str | None = None) -> type:
    """The class ``algo`` trains with on ``backend`` (None: its default), imported now;
    MissingBackendError names the extra to install when the backend's package is missing."""
    backend = check_backend(algo, default_backend(algo) if backend is None else backend)
    package, install = BACKEND_PACKAGES[backend]
    try:
        module = importlib.import_module(package)
    except ModuleNotFoundError as exc:
        if exc.name != package:  # the package is there but broken: not a missing extra
            raise
        raise MissingBackendError(
            f"{algo} on backend {backend} needs the {package} package; install it with {install}"
        ) from None
    name = LEARNERS[base_algo(algo)][backend]
    if ":" in name:
        module_name, name = name.split(":")
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:  # a library the class builds on (sb3-contrib)
            if exc.name is None or exc.name.split(".")[0] == module_name.split(".")[0]:
                raise  # this project's own module is broken: not a missing extra
            raise MissingBackendError(
                f"{algo} on backend {backend} needs the {exc.name} package; install it with "
                f"{install}"
            ) from None
    return getattr(module, name)


def backend_of(cls: type) -> str:
    """The backend of a learner class (or of a model's class): the package that defines it or,
    for a class of this project (``agents.ars.ARS``), the first base class's package that is a
    backend's."""
    for base in cls.__mro__:
        package = base.__module__.split(".")[0]
        for backend, (name, _) in BACKEND_PACKAGES.items():
            if name == package:
                return backend
    raise ValueError(f"{cls.__qualname__} is not a class of a backend; valid: {list(BACKENDS)}")


def loaded_learner_classes(backend: str) -> dict[str, type]:
    """algo -> class of every algorithm on ``backend``, if its package is imported already
    (an empty dict otherwise: a refusal's hint never imports a library)."""
    import sys

    module = sys.modules.get(BACKEND_PACKAGES[backend][0])
    if module is None:
        return {}
    return {
        algo: getattr(module, names[backend])
        for algo, names in LEARNERS.items()
        if backend in names and ":" not in names[backend]
    }


def save_for_acting(model, path: str | Path) -> None:
    """Save ``model`` to ``path`` with what acting needs only. SB3's archive is saved whole; an
    SBX model's archive pickles its critics' and every optimiser's states too (tens of MB for a
    wide critic, all a resume needs), so its acting copy keeps the actor's state (parameters,
    and CrossQ's batch statistics) without its optimiser state, and drops the critics."""
    if backend_of(type(model)) == SBX:
        policy = model.policy
        policy.actor_state = policy.actor_state.replace(opt_state=None)
        policy.qf_state = None
        # the model's own references to the actor and critic modules: SB3 pickles each
        # attribute apart, and the actor holds the policy (SBX's gSDE hook), so a second copy
        model.actor = model.qf = None
    model.save(path)
