"""Running a sweep: Ray (local or a cluster), Tune's Tuner over the grid with its scheduler,
restoring an interrupted sweep, and writing the results."""

from __future__ import annotations

import os
from dataclasses import asdict
from pathlib import Path

import yaml

from ...running.config import to_yaml
from .grid import SweepSpec, param_space, trial_budget
from .ranking import result_rows
from .report import RESULTS_JSON, RESULTS_MD, write_results
from .schedulers import make_scheduler
from .trial import run_trial

SWEEP_FILE = "sweep.yml"
THREAD_VARS = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def thread_env(threads: int) -> dict[str, str]:
    """Environment of a trial's worker: ``threads`` numba/OpenMP threads, idle threads sleep."""
    return {**{var: str(threads) for var in THREAD_VARS}, "OMP_WAIT_POLICY": "PASSIVE"}


def init_ray(address: str | None, num_cpus: int | None, threads: int) -> str:
    """Connect to ``address`` / ``RAY_ADDRESS`` or start a local Ray; returns which it did."""
    import ray

    runtime_env = {"env_vars": thread_env(threads)}
    target = address or os.environ.get("RAY_ADDRESS")
    if target:
        ray.init(address=target, runtime_env=runtime_env)
        return f"cluster at {target}"
    ray.init(num_cpus=num_cpus, include_dashboard=False, runtime_env=runtime_env)
    return f"local Ray with {int(ray.cluster_resources().get('CPU', 0))} CPUs"


def run_sweep(
    spec: SweepSpec | None,
    out: str | Path,
    address: str | None = None,
    num_cpus: int | None = None,
    resume: bool = False,
    verbose: int = 1,
) -> dict:
    """Run (or, with ``resume``, restore and finish) a sweep; writes and returns the results."""
    import ray
    from ray import tune

    out = Path(out).resolve()
    if resume:
        if not tune.Tuner.can_restore(str(out)):
            raise FileNotFoundError(f"{out} holds no Ray Tune sweep to resume")
        spec = SweepSpec(**yaml.safe_load((out / SWEEP_FILE).read_text()))
    elif (out / SWEEP_FILE).exists():
        raise FileExistsError(f"{out} already holds a sweep; use --resume {out}")
    assert spec is not None
    out.mkdir(parents=True, exist_ok=True)
    (out / SWEEP_FILE).write_text(to_yaml(asdict(spec)))
    trainable = tune.with_resources(run_trial, {"cpu": spec.cpus_per_trial})
    # the base config is read here only for a scheduler (else inside each trial, as it runs)
    scheduler = (
        None if resume or spec.scheduler is None else make_scheduler(spec, trial_budget(spec))
    )
    mode = init_ray(address, num_cpus, spec.cpus_per_trial)
    if verbose:
        print(f"sweep {spec.name}: {mode}; output in {out}")
    try:
        if resume:
            tuner = tune.Tuner.restore(str(out), trainable, resume_errored=True)
        else:
            tuner = tune.Tuner(
                trainable,
                param_space=param_space(spec, out / "runs"),
                tune_config=tune.TuneConfig(
                    num_samples=spec.num_samples,
                    scheduler=scheduler,
                    trial_dirname_creator=lambda t: t.trial_id,
                ),
                run_config=tune.RunConfig(
                    name=out.name,
                    storage_path=str(out.parent),
                    verbose=min(verbose, 1),
                    failure_config=tune.FailureConfig(max_failures=spec.max_failures),
                    checkpoint_config=tune.CheckpointConfig(num_to_keep=1),
                ),
            )
        rows = result_rows(tuner.fit())
    finally:
        ray.shutdown()
    summary = write_results(out, spec, rows)
    if verbose:
        print(f"\n{(out / RESULTS_MD).read_text()}\nwrote {out / RESULTS_MD}, {out / RESULTS_JSON}")
    return summary
