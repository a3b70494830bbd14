"""agents.learners: every algo name has its backends (a variant trains on SB3 only), a bad backend
is refused naming the valid ones, each class comes from its backend's package, and a backend
whose package is missing names the extra that installs it."""

from __future__ import annotations

import sys

import pytest

from agents.learners import (
    BACKENDS,
    JAX_EXTRA,
    LEARNERS,
    SB3,
    SBX,
    MissingBackendError,
    backend_installed,
    backend_of,
    backends,
    base_algo,
    check_backend,
    default_backend,
    learner_class,
    loaded_learner_classes,
)
from tests.conftest import JAX_GROUP
from train.running.config import ALGOS, FROM_SCRATCH_ALGOS


def test_every_algo_has_backends_and_a_variant_trains_on_sb3_only():
    for algo in ALGOS:
        assert set(backends(algo)) <= set(BACKENDS) and default_backend(algo) == backends(algo)[0]
        if algo not in FROM_SCRATCH_ALGOS:
            assert backends(algo) == (SB3,) and base_algo(algo) in FROM_SCRATCH_ALGOS, algo
    assert backends("sac") == (SB3, SBX) and backends("tqc") == backends("crossq") == (SBX,)
    assert default_backend("bc_sac") == SB3 and base_algo("bc_sac") == "sac"


@pytest.mark.parametrize(
    ("algo", "backend", "valid"),
    [("sac", "jax", ["sb3", "sbx"]), ("tqc", SB3, ["sbx"]), ("bc_sac", SBX, ["sb3"])],
)
def test_a_bad_backend_is_refused_naming_the_valid_ones(algo, backend, valid):
    with pytest.raises(ValueError, match=rf"backend {backend!r} is not a backend of {algo}; "):
        check_backend(algo, backend)
    with pytest.raises(ValueError) as err:
        learner_class(algo, backend)
    assert str(valid) in str(err.value)


def test_an_unknown_algo_lists_the_valid_ones():
    with pytest.raises(ValueError, match="unknown algo 'dqn'; valid algos") as err:
        backends("dqn")
    assert "'crossq'" in str(err.value) and "bc_" in str(err.value)


@pytest.mark.parametrize(
    "backend", [pytest.param(b, marks=[JAX_GROUP] if b == "sbx" else []) for b in BACKENDS]
)
def test_each_class_comes_from_its_backends_package(backend):
    if not backend_installed(backend):
        pytest.skip(f"{backend} is not installed")
    for algo in ALGOS:
        if backend in backends(algo):
            cls = learner_class(algo, backend)
            assert backend_of(cls) == backend, (algo, cls)
    # the backend's own classes (a project class built on it, agents.ars.ARS, is not one)
    assert set(loaded_learner_classes(backend)) == {
        a for a in FROM_SCRATCH_ALGOS if ":" not in LEARNERS[a].get(backend, ":")
    }


def test_a_missing_sbx_names_the_jax_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "sbx", None)  # import sbx now fails as if not installed
    with pytest.raises(MissingBackendError, match="tqc on backend sbx needs the sbx") as err:
        learner_class("tqc")
    assert JAX_EXTRA in str(err.value)
    assert isinstance(err.value, ValueError)  # the command lines refuse it in one line
    monkeypatch.delitem(sys.modules, "sbx")
    assert loaded_learner_classes(SBX) == {}  # a hint never imports the library


def test_a_missing_sb3_contrib_names_the_train_extra(monkeypatch):
    monkeypatch.delitem(sys.modules, "agents.ars", raising=False)
    monkeypatch.setitem(sys.modules, "sb3_contrib", None)  # as if not installed
    with pytest.raises(
        MissingBackendError, match="ars on backend sb3 needs the sb3_contrib"
    ) as err:
        learner_class("ars")
    assert 'pip install -e ".[train]"' in str(err.value)


def test_backend_of_refuses_a_class_of_no_backend():
    with pytest.raises(ValueError, match="is not a class of a backend"):
        backend_of(dict)
