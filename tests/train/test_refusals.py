"""Every command line refuses bad input before any work: a non-zero exit, one line on stderr
that names the flag, file or key, and nothing left behind (no run directory, no output
directory). Hypothesis draws the argument lists, as the env suite draws bad env input; the
default suite draws a few per kind, the slow suite many. No case builds an env or starts Ray:
each refusal comes from parsing or from the up-front checks."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tether_env
from agents.learners import backend_installed, default_backend
from train.running.config import ALGOS, RUN_KEYS, algo_class, constructor_args

# command -> the main of the module it runs (train/__main__.py, train/NAME.py), imported on use
# (train.rllib imports Ray inside main only)
COMMANDS: dict[str, Callable[[], Callable]] = {
    "python -m train": lambda: __import__("train.__main__", fromlist=["main"]).main,
    "python -m train.evaluate": lambda: __import__("train.evaluate", fromlist=["main"]).main,
    "python -m train.aggregate": lambda: __import__("train.aggregate", fromlist=["main"]).main,
    "python -m train.sweep": lambda: __import__("train.sweep", fromlist=["main"]).main,
    "python -m train.rllib": lambda: __import__("train.rllib", fromlist=["main"]).main,
    "python -m train.homotopy": lambda: __import__("train.homotopy", fromlist=["main"]).main,
    "python -m tether_env.paper": lambda: __import__("tether_env.paper", fromlist=["main"]).main,
}
NEEDS_RAY = ("python -m train.sweep", "python -m train.rllib")
# (command, flag, the arguments that make the rest of the command line valid)
BUDGETS = [
    ("python -m train", "--timesteps", []),
    ("python -m train", "--n-envs", []),
    ("python -m train.evaluate", "--episodes", []),
    ("python -m train.homotopy", "--episodes", ["--env", tether_env.DEFAULT_ENV_ID]),
    ("python -m train.rllib", "--timesteps", []),
    ("python -m train.rllib", "--num-envs", []),
    ("python -m train.rllib", "--train-batch-size", []),
    ("python -m train.sweep", "--timesteps", ["ppo_deploy"]),
    ("python -m train.sweep", "--num-samples", ["ppo_deploy"]),
]
OUTS = [
    ("python -m train", []),
    ("python -m train.evaluate", []),
    ("python -m train.aggregate", ["RUN"]),  # RUN: replaced by a directory that exists
    ("python -m train.sweep", ["ppo_deploy"]),
    ("python -m train.rllib", []),
    ("python -m tether_env.paper", []),
]


@dataclass
class Case:
    """One bad command line: ``make(root)`` writes its files under ``root`` and returns the
    arguments; the refusal must name every string of ``expect(root)``."""

    command: str
    make: Callable[[Path], list[str]]
    expect: Callable[[Path], list[str]]


def budget_cases() -> st.SearchStrategy[Case]:
    bad = st.integers(max_value=0).map(str) | st.sampled_from(["1.5", "ten", "", "1e3"])

    def case(entry, value):
        command, flag, rest = entry
        return Case(command, lambda root: [*rest, f"{flag}={value}"], lambda root: [flag])

    return st.builds(case, st.sampled_from(BUDGETS), bad)


def out_cases() -> st.SearchStrategy[Case]:
    """An --out under a file (it cannot be created, even by root)."""
    below = st.lists(st.sampled_from(["a", "run", "x y"]), min_size=0, max_size=2)

    def case(entry, parts):
        command, rest = entry

        def make(root: Path) -> list[str]:
            (root / "file").write_text("not a directory\n")
            (root / "RUN").mkdir()
            args = [str(root / "RUN") if a == "RUN" else a for a in rest]
            return [*args, "--out", str(Path(root / "file", *parts))]

        return Case(command, make, lambda root: ["--out", str(root / "file")])

    return st.builds(case, st.sampled_from(OUTS), below)


def yaml_cases() -> st.SearchStrategy[Case]:
    """A config or sweep file with an unclosed bracket inserted at a drawn line."""

    def case(command, lines, at):
        def make(root: Path) -> list[str]:
            text = yaml.safe_dump({"default": {"n_timesteps": 8, "gamma": 0.9, "n_envs": 2}})
            if command == "python -m train.sweep":
                text = yaml.safe_dump({"algo": "ppo", "timesteps": 8, "seeds": [0, 1]})
            rows = text.splitlines()
            rows.insert(min(at, len(rows)), "broken: [1, 2" + "\n  x: 1" * lines)
            (root / "bad.yml").write_text("\n".join(rows) + "\n")
            if command == "python -m train.sweep":
                return [str(root / "bad.yml")]
            return ["--config", str(root / "bad.yml")]

        return Case(command, make, lambda root: [f"{root / 'bad.yml'}:", "not valid YAML"])

    commands = st.sampled_from(["python -m train", "python -m train.sweep"])
    return st.builds(case, commands, st.integers(0, 2), st.integers(0, 4))


# the algos whose default backend is installed (SBX's need the jax extra)
INSTALLED_ALGOS = tuple(a for a in ALGOS if backend_installed(default_backend(a)))


def foreign_keys(algo: str) -> list[str]:
    """Constructor keys of the other algorithms' classes that ``algo``'s class does not take."""
    mine = constructor_args(algo_class(algo))
    others = set().union(*(constructor_args(algo_class(a)) for a in INSTALLED_ALGOS if a != algo))
    return sorted(others - mine - set(RUN_KEYS) - {"self"})


def algo_cases() -> st.SearchStrategy[Case]:
    """A config that sets another algorithm's keys: each is named."""

    @st.composite
    def case(draw):
        algo = draw(st.sampled_from(INSTALLED_ALGOS))
        keys = draw(st.lists(st.sampled_from(foreign_keys(algo)), min_size=1, max_size=3))

        def make(root: Path) -> list[str]:
            entry = {"n_timesteps": 8, **dict.fromkeys(keys, 1)}
            if algo.startswith("bc_"):
                entry["bc_warmstart"] = {"expert": "damper"}
            (root / "c.yml").write_text(yaml.safe_dump({"default": entry}))
            return ["--algo", algo, "--config", str(root / "c.yml")]

        return Case("python -m train", make, lambda root: [str(root / "c.yml"), *keys])

    return case()


def policy_cases() -> st.SearchStrategy[Case]:
    """A --policy path that is not an agent: an empty directory, a text file, a zip that is not
    a model."""

    def case(kind):
        def make(root: Path) -> list[str]:
            path = root / "agent"
            if kind == "dir":
                path.mkdir()
            elif kind == "file":
                path.write_text("hello\n")
            else:
                path.mkdir()
                (path / "model.zip").write_bytes(b"PK\x03\x04 truncated")
                (path / "config.yml").write_text("env_id: tether_env/Deploy-v2\nalgo: ppo\n")
            return ["--policy", str(path), "--out", str(root / "eval")]

        return Case("python -m train.evaluate", make, lambda root: [str(root / "agent")])

    return st.builds(case, st.sampled_from(["dir", "file", "zip"]))


def resume_cases() -> st.SearchStrategy[Case]:
    """A --resume of a run of another algorithm, env or seed: the flag and the run are named."""

    @st.composite
    def case(draw):
        algo, env_id = draw(st.sampled_from(ALGOS)), draw(st.sampled_from(tether_env.ENV_IDS))
        flag, other = draw(
            st.sampled_from(["--algo", "--env", "--seed"]).flatmap(
                lambda f: st.tuples(
                    st.just(f),
                    {
                        "--algo": st.sampled_from([a for a in ALGOS if a != algo]),
                        "--env": st.sampled_from([e for e in tether_env.ENV_IDS if e != env_id]),
                        "--seed": st.integers(1, 999_999).map(str),
                    }[f],
                )
            )
        )

        def make(root: Path) -> list[str]:
            run = root / "run"
            run.mkdir()
            config = {"env_id": env_id, "algo": algo, "seed": 0, "hyperparams": {}}
            (run / "config.yml").write_text(yaml.safe_dump(config))
            return ["--resume", str(run), flag, other]

        return Case("python -m train", make, lambda root: [flag, f"{algo} on {env_id}"])

    return case()


def cases() -> st.SearchStrategy[Case]:
    return st.one_of(
        budget_cases(), out_cases(), yaml_cases(), algo_cases(), policy_cases(), resume_cases()
    )


def tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def check_refused(case: Case, capsys) -> None:
    if case.command in NEEDS_RAY:
        pytest.importorskip("ray")
    main = COMMANDS[case.command]()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        argv = case.make(root)
        before, cwd = tree(root), os.getcwd()
        capsys.readouterr()
        os.chdir(root)  # a default run directory (runs/...) would appear here
        try:
            with pytest.raises(SystemExit) as exit_:
                main(argv)
        finally:
            os.chdir(cwd)
        err = capsys.readouterr().err
        assert exit_.value.code not in (0, None), (argv, err)
        assert err.startswith(f"{case.command}: error: ") and err.count("\n") == 1, (argv, err)
        for text in case.expect(root):
            assert text in err, (argv, text, err)
        assert tree(root) == before, (argv, tree(root) - before)


FEW = settings(
    max_examples=12,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
MANY = settings(FEW, max_examples=300)


@FEW
@given(case=cases())
def test_every_cli_refuses_bad_input_before_any_work(case, capsys):
    check_refused(case, capsys)


@pytest.mark.slow
@MANY
@given(case=cases())
def test_every_cli_refuses_bad_input_before_any_work_many(case, capsys):
    check_refused(case, capsys)


@pytest.mark.parametrize(
    "strategy", [budget_cases, out_cases, yaml_cases, algo_cases, policy_cases, resume_cases]
)
def test_each_kind_of_bad_input_is_refused(strategy, capsys):
    """One drawn case of each kind in the default suite (``cases()`` mixes them)."""

    @settings(FEW, max_examples=2)
    @given(case=strategy())
    def check(case):
        check_refused(case, capsys)

    check()


def test_a_yaml_error_names_its_line(tmp_path):
    from train.running.config import ConfigError, read_yaml

    path = tmp_path / "c.yml"
    path.write_text("default:\n  n_timesteps: 8\n  policy_kwargs: {net_arch: [64\n  gamma: 0.9\n")
    with pytest.raises(ConfigError, match=rf"^{path}:4:\d+: not valid YAML"):
        read_yaml(path)


def test_the_refused_keys_name_the_algorithm_they_belong_to(tmp_path):
    from train.running.runconfig import RunSpec, resolve

    config = tmp_path / "c.yml"
    config.write_text(yaml.safe_dump({"default": {"n_timesteps": 8, "n_epochs": 3}}))
    with pytest.raises(ValueError, match=r"takes no \['n_epochs'\]; they are PPO keys"):
        resolve(RunSpec(algo="sac", config_file=str(config)))
    config.write_text(yaml.safe_dump({"default": {"n_timesteps": 8, "seed": 3}}))
    with pytest.raises(ValueError, match=r"\['seed'\] are set by the run itself"):
        resolve(RunSpec(algo="ppo", config_file=str(config)))
    config.write_text(yaml.safe_dump({"default": {"n_timesteps": 8, "policy": "MlpPolcy"}}))
    with pytest.raises(ValueError, match="policy 'MlpPolcy' is not a policy of ppo"):
        resolve(RunSpec(algo="ppo", config_file=str(config)))


def test_every_shipped_config_passes_its_own_checks():
    """The checks refuse nothing the project ships (every entry of every YAML)."""
    from tests.train.running.test_cli import entry_installed, yaml_entries
    from train.running.config import HYPERPARAMS_DIR
    from train.running.runconfig import RunSpec, resolve

    for name, algo, env_id in yaml_entries():
        if not entry_installed(name, algo):
            continue  # an SBX entry without the jax extra
        resolve(RunSpec(env_id, algo, config_file=str(HYPERPARAMS_DIR / name)))
