"""Trial schedulers of a sweep (``scheduler:``): validation and Tune's ASHA on the EvalCallback
reports, in env steps."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .grid import SweepSpec

SCHEDULERS = ("asha",)
SCHEDULER_METRICS = ("return", "success")
ASHA_KEYS = {"name", "metric", "grace_period", "reduction_factor"}
TIME_ATTR = "eval_timesteps"  # the schedulers' clock: env steps at the reported evaluation


def check_scheduler(name: str, scheduler: dict | None) -> None:
    """Validate a sweep's ``scheduler`` entry (see the module docstring)."""
    if scheduler is None:
        return
    where = f"sweep {name!r}: scheduler"
    if not isinstance(scheduler, dict) or scheduler.get("name") not in SCHEDULERS:
        raise ValueError(
            f"{where} must be a mapping with name one of {list(SCHEDULERS)}, got {scheduler!r}"
        )
    unknown = set(scheduler) - ASHA_KEYS
    if unknown:
        raise ValueError(f"{where}: unknown keys {sorted(unknown)}; valid: {sorted(ASHA_KEYS)}")
    metric = scheduler.get("metric", "return")
    if metric not in SCHEDULER_METRICS:
        raise ValueError(f"{where}.metric must be one of {list(SCHEDULER_METRICS)}, got {metric!r}")
    grace = scheduler.get("grace_period")
    if not isinstance(grace, int) or isinstance(grace, bool) or grace < 1:
        raise ValueError(f"{where}.grace_period must be an integer >= 1 env step, got {grace!r}")
    factor = scheduler.get("reduction_factor", 2)
    if not isinstance(factor, (int, float)) or isinstance(factor, bool) or not factor > 1:
        raise ValueError(f"{where}.reduction_factor must be a number > 1, got {factor!r}")


def make_scheduler(spec: SweepSpec, budget: int):
    """Tune's scheduler of the sweep (None: FIFO, every trial runs its budget)."""
    if spec.scheduler is None:
        return None
    from ray.tune.schedulers import ASHAScheduler

    if spec.scheduler["grace_period"] > budget:
        raise ValueError(
            f"sweep {spec.name!r}: scheduler.grace_period {spec.scheduler['grace_period']} "
            f"exceeds the trials' budget of {budget} env steps"
        )
    return ASHAScheduler(
        time_attr=TIME_ATTR,
        metric=spec.scheduler.get("metric", "return"),
        mode="max",
        # ASHA stops every trial whose clock reaches max_t; one step past the budget lets a trial
        # that survives every rung finish (save its model, report "final") on its own
        max_t=budget + 1,
        grace_period=spec.scheduler["grace_period"],
        reduction_factor=spec.scheduler.get("reduction_factor", 2),
    )
