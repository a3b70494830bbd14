"""A curriculum in tether stiffness, training side only (``stiffness_curriculum:`` in the YAML).

The stiff tasks' tether (C = 1e8 m) leaves no room to explore: white noise of std 3e-4 of the
action range is about what the shaping + damper controller survives on DeployStiff-v2, and the
tolerance grows as 1/C (measured with ``python -m train.control_precision`` and with the damper
under white noise at C = 1e6, 1e7, 3e7 and 1e8: roughly 3e-2, 3e-3, 1e-3 and 3e-4; docs/results.md).
A Gaussian policy then either explores too widely to see a taut episode or, with a std the
damper survives, moves its mean by a fraction of that std per update.

:class:`StiffnessCurriculum` trains on a softer tether first and stiffens it to the task's own
while the exploration shrinks with it:

* C(t) = ``start`` (C_task / ``start``)^f, f = clip((t - ``begin``) / (``end`` - ``begin``), 0, 1),
  set as the training env's ``stiffness_m`` (each episode still draws C (1 + U(-s, s)) with the
  task's spread s) at every rollout start and once before training;
* each log-std parameter named in ``log_std_caps`` (``log_std``; ``start_log_std`` of
  :class:`agents.policies.StartStdPolicy`) is clamped to at most its cap + p ln(``start`` / C(t))
  before every rollout, p = ``std_exponent`` (default 1): the std shrinks in proportion to
  (1/C)^p; with p = 1 as the tolerance does;
* with ``lr_exponent`` q > 0, the optimiser's learning rate is the configured schedule times
  (``start`` / C(t))^q: Adam moves each weight by about the learning rate per step whatever the
  gradient's size, so the mean action's step-to-step jitter scales with it, and a tolerance that
  shrinks as 1/C asks for a learning rate that shrinks too.

From ``end`` on the training env is the task. The observation carries strains over the episode's
own mean steady strain, so a policy's inputs keep their scale across C. Nothing of a classical
controller enters: this is a schedule over a reset parameter, the exploration and the step size,
as the scenario curriculum (:class:`train.running.callbacks.TaskCurriculum`) is one over scenario
ranges. EvalCallback and the held-out report always run the task.
"""

from __future__ import annotations

import math
from dataclasses import replace

import torch as th
from stable_baselines3.common.callbacks import BaseCallback

KEYS = ("start", "begin", "end", "log_std_caps", "std_exponent", "lr_exponent")


class ScaledSchedule:
    """A learning-rate schedule times a factor (picklable: SB3 saves the schedule with the
    model, and a resume unwraps it to its ``base`` before scaling again)."""

    def __init__(self, base, factor: float) -> None:
        self.base = base.base if isinstance(base, ScaledSchedule) else base
        self.factor = float(factor)

    def __call__(self, progress_remaining: float) -> float:
        return self.factor * self.base(progress_remaining)


def _exponent(spec: dict, key: str, default: float) -> float:
    """``spec[key]`` (or ``default``) as a float in [0, 2]; anything else is refused by name."""
    value = spec.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 <= value <= 2.0:
        raise ValueError(f"stiffness_curriculum.{key} must be a number in [0, 2], got {value!r}")
    return float(value)


class StiffnessCurriculum(BaseCallback):
    """See the module docstring; ``spec``: ``{start, begin, end, log_std_caps, std_exponent,
    lr_exponent}`` (the caps optional: without them only the stiffness and, with q > 0, the
    learning rate move; p defaults to 1, q to 0)."""

    def __init__(self, spec: dict) -> None:
        super().__init__()
        spec = dict(spec)
        unknown = sorted(set(spec) - set(KEYS))
        if unknown:
            raise ValueError(f"stiffness_curriculum: unknown key(s) {unknown}; valid: {list(KEYS)}")
        for key in ("start", "begin", "end"):
            if key not in spec:
                raise ValueError(f"stiffness_curriculum.{key} is required, got {spec}")
        try:  # YAML 1.1 reads 1.0e6 (no sign in the exponent) as a string: accept its text
            self.start = float(spec["start"])
        except (TypeError, ValueError):
            self.start = math.nan
        if not (math.isfinite(self.start) and self.start > 0):
            raise ValueError(
                f"stiffness_curriculum.start must be a stiffness C > 0 [m], got {spec['start']!r}"
            )
        for key in ("begin", "end"):
            value = spec[key]
            if isinstance(value, bool) or not isinstance(value, int | float) or value != int(value):
                raise ValueError(
                    f"stiffness_curriculum.{key} must be a whole number of env steps, got {value!r}"
                )
        self.begin, self.end = int(spec["begin"]), int(spec["end"])
        if not 0 <= self.begin < self.end:
            raise ValueError(
                "stiffness_curriculum: need 0 <= begin < end (env steps), got "
                f"begin={spec['begin']!r}, end={spec['end']!r}"
            )
        caps = spec.get("log_std_caps") or {}
        if not isinstance(caps, dict):
            raise ValueError(f"stiffness_curriculum.log_std_caps must be a mapping, got {caps!r}")
        self.caps = {}
        for name, cap in caps.items():
            if not (isinstance(cap, int | float) and math.isfinite(cap)):
                raise ValueError(
                    f"stiffness_curriculum.log_std_caps.{name} must be a finite number, got {cap!r}"
                )
            self.caps[str(name)] = float(cap)
        self.exponent = _exponent(spec, "std_exponent", 1.0)
        self.lr_exponent = _exponent(spec, "lr_exponent", 0.0)
        self.nominal: float | None = None

    def fraction(self, steps: int) -> float:
        """How far the stiffness has moved from ``start`` to the task's at env step ``steps``
        (geometrically): 0 up to ``begin``, 1 from ``end``."""
        return min(1.0, max(0.0, (steps - self.begin) / (self.end - self.begin)))

    def stiffness(self, steps: int) -> float:
        """C(t) [m] (needs the task's C: after :meth:`apply` has seen the env once)."""
        if self.nominal is None:
            raise RuntimeError("StiffnessCurriculum.stiffness: apply() has not seen the env yet")
        if self.fraction(steps) >= 1.0:
            return self.nominal
        return self.start * (self.nominal / self.start) ** self.fraction(steps)

    def apply(self, env, steps: int) -> float:
        """Set ``env``'s task stiffness to C(``steps``) and return it."""
        task = env.get_attr("task")[0]
        if self.nominal is None:
            self.nominal = float(task.stiffness_m)
        stiffness = self.stiffness(steps)
        if task.stiffness_m != stiffness:
            env.set_attr("task", replace(task, stiffness_m=stiffness))
        return stiffness

    def log_std_caps(self, steps: int) -> dict[str, float]:
        """Each capped parameter's bound at env step ``steps``: cap + p ln(start / C(t))."""
        shift = self.exponent * math.log(self.start / self.stiffness(steps))
        return {name: cap + shift for name, cap in self.caps.items()}

    def cap_policy(self, policy, steps: int) -> None:
        """Clamp ``policy``'s capped log-std parameters to their bounds at ``steps``."""
        params = dict(policy.named_parameters())
        with th.no_grad():
            for name, bound in self.log_std_caps(steps).items():
                if name not in params:
                    raise ValueError(
                        f"stiffness_curriculum.log_std_caps: the policy "
                        f"({type(policy).__name__}) has no parameter {name!r}; its log-std "
                        f"parameters: {sorted(p for p in params if 'log_std' in p)}"
                    )
                params[name].clamp_(max=bound)

    def lr_factor(self, steps: int) -> float:
        """The learning rate's factor at env step ``steps``: (start / C(t))^q."""
        return (self.start / self.stiffness(steps)) ** self.lr_exponent

    def scale_learning_rate(self, model, steps: int) -> None:
        """Set ``model``'s learning-rate schedule to the configured one times the factor."""
        if self.lr_exponent > 0.0:
            model.lr_schedule = ScaledSchedule(model.lr_schedule, self.lr_factor(steps))

    def _on_training_start(self) -> None:
        self.cap_policy(self.model.policy, self.num_timesteps)
        self.scale_learning_rate(self.model, self.num_timesteps)

    def _on_rollout_start(self) -> None:
        stiffness = self.apply(self.training_env, self.num_timesteps)
        self.cap_policy(self.model.policy, self.num_timesteps)
        self.scale_learning_rate(self.model, self.num_timesteps)
        self.logger.record("train/stiffness_m", stiffness)

    def _on_step(self) -> bool:
        return True
