"""Every default a ``--help`` names is the code's: the parsers print their defaults themselves
(``tether_env.cli.DefaultsHelpFormatter``), no help string writes one by hand, and the values a
help text computes from the code (the main job, the default env and algorithm, the seed range,
the run directory) are checked here against their sources."""

from __future__ import annotations

import argparse
import re

import pytest

import tether_env
from tether_env.cli import ArgumentParser, DefaultsHelpFormatter

PARSERS = {
    "python -m train": "train.running.cli",
    "python -m train.evaluate": "train.reporting.evaluate",
    "python -m train.aggregate": "train.reporting.aggregate",
    "python -m train.sweep": "train.distributed.sweep",
    "python -m train.rllib": "train.distributed.rllib",
    "python -m train.homotopy": "train.studies.homotopy",
    "python -m tether_env.paper": "tether_env.paper.cli",
}


def parser(prog: str) -> argparse.ArgumentParser:
    import importlib

    return importlib.import_module(PARSERS[prog]).parser()


def rendered(prog: str, monkeypatch) -> str:
    monkeypatch.setenv("COLUMNS", "10000")  # one line per option: the checks read whole lines
    return parser(prog).format_help()


def options(p: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in p._actions if not isinstance(a, argparse._HelpAction)]


@pytest.mark.parametrize("prog", PARSERS)
def test_every_cli_prints_its_defaults_from_the_code(prog, monkeypatch):
    p = parser(prog)
    assert isinstance(p, ArgumentParser) and p.formatter_class is DefaultsHelpFormatter
    assert p.prog == prog
    text = rendered(prog, monkeypatch)
    for action in options(p):
        assert action.help, (prog, action.dest)
        assert "(default:" not in action.help, (prog, action.dest, "a default written by hand")
        if action.default not in (None, argparse.SUPPRESS, False) and not action.required:
            assert f"(default: {action.default})" in text, (prog, action.dest)


@pytest.mark.parametrize("prog", PARSERS)
def test_the_env_ids_a_help_names_are_registered_and_its_default_is_the_default(prog, monkeypatch):
    text = rendered(prog, monkeypatch)
    assert set(re.findall(r"tether_env/\w+-v\d+", text)) <= set(tether_env.ENV_IDS)
    for named in re.findall(r"\((?:None|default): (tether_env/\w+-v\d+)", text):
        assert named == tether_env.DEFAULT_ENV_ID, (prog, named)


def test_the_train_help_describes_the_main_job_the_code_runs(monkeypatch):
    from train.running.callbacks import ProgressLines
    from train.running.config import DEFAULT_ALGO
    from train.running.runconfig import RunSpec, resolve
    from train.running.rundir import RUN_DIR_PATTERN, default_run_dir
    from train.running.seeds import TRAIN_SEED_LIMIT

    text = " ".join(rendered("python -m train", monkeypatch).split())
    config = resolve(RunSpec(env_id=None, algo=None, seed=None))
    hp = config["hyperparams"]
    assert (
        f"main job: {config['algo'].upper()} from scratch on {config['env_id']} for "
        f"{hp['n_timesteps']:,} env steps" in text
    )
    assert f"on {hp['report_episodes']} held-out episodes" in text
    assert f"(None: {DEFAULT_ALGO}, or the run's" in text and config["algo"] == DEFAULT_ALGO
    assert f"(None: {tether_env.DEFAULT_ENV_ID}, or the run's" in text
    assert f"in [0, {TRAIN_SEED_LIMIT - 1}]" in text and "(None: 0, or" in text
    assert config["seed"] == 0
    interval = ProgressLines(1).interval_s
    assert f"a line every {interval:g} s otherwise" in text
    assert f"(None: {RUN_DIR_PATTERN})" in text
    pattern = RUN_DIR_PATTERN.replace("ALGO", "ppo").replace("ENV", "Deploy-v2")
    pattern = pattern.replace("SEED", "7").replace("TIMESTAMP", r"\d{8}-\d{6}")
    assert re.fullmatch(pattern, default_run_dir("tether_env/Deploy-v2", "ppo", 7).as_posix())


def test_the_evaluate_help_and_docstring_name_the_held_out_seed(monkeypatch):
    import train.reporting.evaluate
    from tether_env.evaluation import HELD_OUT_SEED

    text = rendered("python -m train.evaluate", monkeypatch)
    assert f"keep it >= {HELD_OUT_SEED:_}" in text
    assert f"(default: {HELD_OUT_SEED})" in text
    doc = " ".join(train.reporting.evaluate.__doc__.split())
    (named,) = re.findall(r"S defaults to the held-out range, ([\d_]+)", doc)
    assert int(named) == HELD_OUT_SEED
    baselines = ", ".join(train.reporting.evaluate.BASELINES)
    assert f"(None: {baselines}; sine is always in)" in " ".join(text.split())


def test_the_homotopy_help_names_the_paths_it_runs(monkeypatch):
    from train.studies.homotopy import DEFAULT_PATHS, PATHS

    assert set(DEFAULT_PATHS) <= set(PATHS)
    text = rendered("python -m train.homotopy", monkeypatch)
    assert f"(None: {' and '.join(DEFAULT_PATHS)})" in text


def test_the_rllib_help_names_the_default_env_and_run_directory(monkeypatch):
    from train.running.rundir import RUN_DIR_PATTERN

    text = rendered("python -m train.rllib", monkeypatch)
    assert f"(None: {tether_env.DEFAULT_ENV_ID} for training" in text
    assert RUN_DIR_PATTERN.replace("ALGO", "rllib") in text
