"""Task configuration (constructor kwargs) and per-episode scenarios of the formation envs."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .. import _validation as check
from ..analysis import critical_spin_rate
from ..physics.simulate import check_phase_per_step
from .targets import check_target_lengths, draw_target_lengths
from .tasks import NEWEST_VERSION, TASK_VERSIONS, RewardWeights, task_module
from .tasks.weights import VERSION_VALUE

ACTION_MODES = ("hold", "value_slope")
# What the reel does (the index is the compiled ``family`` code of a row): "transfer" runs the
# sine law from ``initial_lengths_m`` to ``final_lengths_m`` (Deploy, Retrieve); "reconfigure"
# runs it, per tether, to a target triangle drawn per reset from ``target_lengths_range_m``
# (:mod:`tether_env.envs.targets`), and the observation gains the targets; "station_keep" holds
# ``initial_lengths_m`` (= ``final_lengths_m``) constant, and the observation gains the orbit.
MANOEUVRES = ("transfer", "reconfigure", "station_keep")
# The largest eccentricity a scenario may have (the Kepler solver and the step-size rule are
# validated up to it); ``eccentricity_range`` is refused at construction beyond it.
MAX_ECCENTRICITY = 0.9


@dataclass(frozen=True)
class TaskConfig:
    """Everything that defines a task; every field is a constructor kwarg of ``TetherFormationEnv``.

    Lengths in m, angles as named, rates d/dtheta. Ranges are (low, high) of uniform draws. A
    field left out takes the value of ``version``'s module (``TASK_CONSTANTS``; ``reward``: its
    ``DEFAULT_WEIGHTS``; a ``RewardWeights`` or dict given fills the weights it leaves out from
    them), on every path: ``TaskConfig(version=0)`` is v0 as released and ``TaskConfig()`` the
    newest version. No value lives in this class, so no edit here can change a released version.
    To change a task's version, use :meth:`with_version` (what the task changes from its own
    version carries over, the rest is the new version's); ``dataclasses.replace(task,
    version=v)`` passes every field, so it keeps the old version's values under the new number.
    :meth:`for_version` builds version ``v`` with named overrides.

    ``manoeuvre`` (:data:`MANOEUVRES`) says what the reel does; with ``"reconfigure"`` each
    episode's target triangle is drawn from ``target_lengths_range_m`` (:mod:`.targets`) and
    ``final_lengths_m`` is not read.
    """

    stiffness_m: float = VERSION_VALUE
    initial_lengths_m: tuple[float, float, float] = VERSION_VALUE
    final_lengths_m: tuple[float, float, float] = VERSION_VALUE
    spin_rate_range: tuple[float, float] = VERSION_VALUE
    duration_orbits_range: tuple[float, float] = VERSION_VALUE
    settle_orbits: float = VERSION_VALUE
    control_interval_deg: float = VERSION_VALUE
    spin_rate_error_scale: float = VERSION_VALUE
    out_of_plane_rate_std: float = VERSION_VALUE
    tilt_std_deg: float = VERSION_VALUE
    eccentricity_range: tuple[float, float] = VERSION_VALUE
    stiffness_spread: float = VERSION_VALUE
    mass_ratio_spread: float = VERSION_VALUE
    action_scale_factor: float = VERSION_VALUE
    offset_limit_fraction: float = VERSION_VALUE
    action_mode: str = VERSION_VALUE
    max_out_of_plane_deg: float = VERSION_VALUE
    success_length_tolerance: float = VERSION_VALUE
    phase_per_step_rad: float = VERSION_VALUE
    damping: float = VERSION_VALUE
    manoeuvre: str = VERSION_VALUE
    target_lengths_range_m: tuple[float, float] | None = VERSION_VALUE
    version: int = NEWEST_VERSION
    reward: RewardWeights | dict | None = None

    def __post_init__(self) -> None:
        if isinstance(self.version, bool) or self.version not in TASK_VERSIONS:
            raise ValueError(f"version must be one of {TASK_VERSIONS}, got {self.version!r}")
        object.__setattr__(self, "version", int(self.version))
        pinned = task_module(self.version).TASK_CONSTANTS
        for name in pinned:
            if getattr(self, name) is VERSION_VALUE:
                object.__setattr__(self, name, pinned[name])
        check.positive_float("stiffness_m", self.stiffness_m)
        li = check.triple("initial_lengths_m", self.initial_lengths_m)
        lf = check.triple("final_lengths_m", self.final_lengths_m)
        holds = self.manoeuvre == "station_keep"
        if holds and not np.array_equal(lf, li):
            raise ValueError(
                f"final_lengths_m must equal initial_lengths_m when manoeuvre='station_keep' (the "
                f"lengths are held), got {self.initial_lengths_m!r} -> {self.final_lengths_m!r}"
            )
        if not holds and np.any(np.abs(lf - li) < 1e-9 * li):
            raise ValueError(
                f"final_lengths_m must differ from initial_lengths_m for every tether, got "
                f"{self.initial_lengths_m!r} -> {self.final_lengths_m!r}"
            )
        object.__setattr__(self, "initial_lengths_m", tuple(float(x) for x in li))
        object.__setattr__(self, "final_lengths_m", tuple(float(x) for x in lf))
        for name in RANGE_FIELDS:
            _check_range(name, getattr(self, name))
        if self.duration_orbits_range[0] <= 0:
            raise ValueError(
                f"duration_orbits_range must be > 0, got {self.duration_orbits_range!r}"
            )
        for k in (0, 1):
            check.in_range(
                f"eccentricity_range[{k}]", self.eccentricity_range[k], 0.0, MAX_ECCENTRICITY
            )
        for name in (
            "settle_orbits",
            "control_interval_deg",
            "action_scale_factor",
            "offset_limit_fraction",
            "max_out_of_plane_deg",
            "success_length_tolerance",
        ):
            check.positive_float(name, getattr(self, name))
        for name in (
            "spin_rate_error_scale",
            "out_of_plane_rate_std",
            "tilt_std_deg",
            "stiffness_spread",
            "mass_ratio_spread",
            "damping",
        ):
            if check.finite_float(name, getattr(self, name)) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        check_phase_per_step(self.phase_per_step_rad)
        check.in_range("stiffness_spread", self.stiffness_spread, 0.0, 1.0)
        check.in_range("mass_ratio_spread", self.mass_ratio_spread, 0.0, 1.0 / 6.0)
        if self.action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {self.action_mode!r}")
        self._check_manoeuvre()
        if self.reward is None:
            object.__setattr__(self, "reward", RewardWeights.for_version(self.version))
        elif not isinstance(self.reward, RewardWeights):
            reward = RewardWeights.for_version(self.version, **dict(self.reward))
            object.__setattr__(self, "reward", reward)
        elif not self.reward.is_complete():  # the weights it leaves out are the version's
            reward = RewardWeights.for_version(self.version, **self.reward.given())
            object.__setattr__(self, "reward", reward)
        task_module(self.version).check_weights(self.reward, self.offset_limit_fraction)
        self._check_spin_above_critical()

    @classmethod
    def for_version(cls, version: int = NEWEST_VERSION, **overrides) -> TaskConfig:
        """The task of ``version`` as released, with ``overrides`` applied: every other field from
        its module's ``TASK_CONSTANTS`` (and its ``DEFAULT_WEIGHTS``; ``reward`` as a dict is
        merged over them), passed explicitly, so not even a patched class default is read."""
        valid = not isinstance(version, bool) and version in TASK_VERSIONS
        pinned = task_module(version).TASK_CONSTANTS if valid else {}  # else __post_init__ raises
        return cls(**{**pinned, **overrides, "version": version})

    def with_version(self, version: int) -> TaskConfig:
        """This task in task ``version``: every field (and weight) in which it differs from its
        own version's values carries over, every other one is ``version``'s (``TaskConfig(
        version=0, damping=0.25).with_version(2)`` is v2 with damping 0.25). Not
        ``dataclasses.replace(task, version=v)``, which keeps every value of the old version."""
        own = task_module(self.version)
        changed = {
            name: getattr(self, name)
            for name, value in own.TASK_CONSTANTS.items()
            if getattr(self, name) != value
        }
        weights = self.reward.given()
        reward = {k: v for k, v in weights.items() if v != own.DEFAULT_WEIGHTS[k]}
        return TaskConfig.for_version(version, **changed, reward=reward)

    def _check_spin_above_critical(self) -> None:
        """Every drawable spin exceeds the critical spin (Eq 54) of every drawable mass ratio."""
        worst = max(
            critical_spin_rate((mu1, 0.5 * (1.0 - mu1), 0.5 * (1.0 - mu1)))
            for mu1 in (
                1.0 / 3.0 - self.mass_ratio_spread,
                1.0 / 3.0,
                1.0 / 3.0 + self.mass_ratio_spread,
            )
        )
        if self.spin_rate_range[0] <= worst:
            raise ValueError(
                f"spin_rate_range must lie above the critical spin {worst:.4f} (paper Eq 54) of "
                f"every mass ratio mu_1 = 1/3 +- mass_ratio_spread={self.mass_ratio_spread!r}, "
                f"got {self.spin_rate_range!r}"
            )

    def _check_manoeuvre(self) -> None:
        if self.manoeuvre not in MANOEUVRES:
            raise ValueError(f"manoeuvre must be one of {MANOEUVRES}, got {self.manoeuvre!r}")
        if self.manoeuvre != "reconfigure":
            if self.target_lengths_range_m is not None:
                raise ValueError(
                    f"target_lengths_range_m must be None unless manoeuvre='reconfigure' (the "
                    f"targets of {self.manoeuvre!r} are final_lengths_m), got "
                    f"{self.target_lengths_range_m!r}"
                )
            return
        _check_range("target_lengths_range_m", self.target_lengths_range_m)
        low, high = (float(x) for x in self.target_lengths_range_m)
        if low <= 0.0 or low == high:
            raise ValueError(
                f"target_lengths_range_m must be a (low, high) pair with 0 < low < high [m], "
                f"got {self.target_lengths_range_m!r}"
            )
        object.__setattr__(self, "target_lengths_range_m", (low, high))
        draw_target_lengths(np.random.default_rng(0), self)  # refuses a range with no taut target

    @property
    def family(self) -> int:
        """The compiled code of the manoeuvre (its index in :data:`MANOEUVRES`)."""
        return MANOEUVRES.index(self.manoeuvre)

    @property
    def control_interval_rad(self) -> float:
        return math.radians(self.control_interval_deg)

    @property
    def action_dim(self) -> int:
        return 3 if self.action_mode == "hold" else 6


# The (low, high) fields, drawn uniformly per episode (what a curriculum can anneal).
RANGE_FIELDS = ("spin_rate_range", "duration_orbits_range", "eccentricity_range")


def control_steps(duration_orbits, task: TaskConfig):
    """Upper bound on the control steps of an episode whose sine law lasts ``duration_orbits``
    (a number, or an array of them): ceil((tau + settle) 360 deg / control interval) + 1."""
    orbits = np.asarray(duration_orbits, dtype=np.float64) + task.settle_orbits
    return np.ceil(orbits * 360.0 / task.control_interval_deg).astype(np.int64) + 1


def max_episode_steps(task: TaskConfig) -> int:
    """Upper bound on control steps per episode for ``task``'s scenario range."""
    return int(control_steps(task.duration_orbits_range[1], task))


def episode_steps(scenario: Scenario, task: TaskConfig) -> int:
    """Upper bound on the control steps of one episode of ``scenario``."""
    return int(control_steps(scenario.duration_orbits, task))


def _check_range(name: str, value) -> None:
    try:
        pair = [check.finite_float(name, v) for v in value]
    except TypeError as exc:
        raise ValueError(f"{name} must be a (low, high) pair, got {value!r}") from exc
    if len(pair) != 2:
        raise ValueError(f"{name} must be a (low, high) pair, got {len(pair)} values: {value!r}")
    low, high = pair
    if low > high:
        raise ValueError(f"{name} must have low <= high, got {value!r}")


@dataclass(frozen=True)
class Scenario:
    """One episode's physical setup (what ``reset(options=...)`` can override, by field name).

    Attributes:
        spin_rate: beta'_0, nominal initial spin (d beta/d theta).
        duration_orbits: tau of the sine law (orbits).
        eccentricity: e.
        out_of_plane_rate: (eta'_1, eta'_2) initial out-of-plane rates of satellites 1 and 2.
        tilt_deg: rigid tilt of the formation plane about the local vertical [deg].
        spin_rate_error: (d beta'_1, d beta'_2) added to the spin of satellites 1 and 2.
        stiffness_m: C [m].
        mass_ratios: (mu_1, mu_2, mu_3).
        initial_lengths_m, final_lengths_m: l_j0,i and l_j0,f [m].
    """

    spin_rate: float
    duration_orbits: float
    eccentricity: float
    out_of_plane_rate: tuple[float, float]
    tilt_deg: float
    spin_rate_error: tuple[float, float]
    stiffness_m: float
    mass_ratios: tuple[float, float, float]
    initial_lengths_m: tuple[float, float, float]
    final_lengths_m: tuple[float, float, float]


SCENARIO_KEYS = tuple(f.name for f in fields(Scenario))
OPTION_KEYS = (*SCENARIO_KEYS, "nominal")


def sample_scenario(rng: np.random.Generator, task: TaskConfig, options: dict | None) -> Scenario:
    """Draw a scenario from ``task``'s ranges with ``rng`` and apply ``options`` overrides."""
    options = dict(options or {})
    unknown = sorted(set(options) - set(OPTION_KEYS))
    if unknown:
        raise ValueError(
            f"unknown reset option(s) {unknown}; valid options are {list(OPTION_KEYS)}"
        )
    nominal = bool(options.pop("nominal", False))
    # Every draw is made whatever the overrides, so a seed gives the same stream of scenarios.
    spin = rng.uniform(*task.spin_rate_range)
    tau = rng.uniform(*task.duration_orbits_range)
    ecc = rng.uniform(*task.eccentricity_range)
    eta_rate = rng.normal(0.0, task.out_of_plane_rate_std, 2)
    tilt = rng.normal(0.0, task.tilt_std_deg)
    spin_err_unit = rng.normal(0.0, 1.0, 2)
    stiff = task.stiffness_m * (1.0 + rng.uniform(-task.stiffness_spread, task.stiffness_spread))
    mu1 = 1.0 / 3.0 + rng.uniform(-task.mass_ratio_spread, task.mass_ratio_spread)
    targets = task.final_lengths_m
    if task.manoeuvre == "reconfigure":
        targets = draw_target_lengths(rng, task)
    if nominal:
        ecc, eta_rate, tilt, spin_err_unit = 0.0, np.zeros(2), 0.0, np.zeros(2)
        stiff, mu1 = task.stiffness_m, 1.0 / 3.0
    spin = options.pop("spin_rate", spin)
    values = dict(
        spin_rate=spin,
        duration_orbits=tau,
        eccentricity=ecc,
        out_of_plane_rate=eta_rate,
        tilt_deg=tilt,
        spin_rate_error=task.spin_rate_error_scale * (1.0 + float(spin)) * spin_err_unit,
        stiffness_m=stiff,
        mass_ratios=(mu1, 0.5 * (1.0 - mu1), 0.5 * (1.0 - mu1)),
        initial_lengths_m=task.initial_lengths_m,
        final_lengths_m=targets,
    )
    values.update(options)
    return validate_scenario(values, task)


def _pair(name: str, value) -> tuple[float, float]:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(2, float(arr))
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite number or pair (satellites 1, 2), got {value!r}")
    return (float(arr[0]), float(arr[1]))


def validate_scenario(values: dict, task: TaskConfig) -> Scenario:
    """Check a scenario's physical validity; errors name the field, value and allowed range."""
    mu = tuple(check.mass_ratios(values["mass_ratios"]).tolist())
    spin = check.finite_float("spin_rate", values["spin_rate"])
    critical = critical_spin_rate(mu)
    if spin <= critical:
        raise ValueError(
            f"spin_rate must exceed the critical spin {critical:.4f} (paper Eq 54) for "
            f"mass_ratios={mu!r}, got {spin!r}"
        )
    tilt = check.finite_float("tilt_deg", values["tilt_deg"])
    if abs(tilt) >= task.max_out_of_plane_deg:
        raise ValueError(
            f"tilt_deg must lie in (-{task.max_out_of_plane_deg}, {task.max_out_of_plane_deg}) "
            f"(the out-of-plane termination limit), got {tilt!r}"
        )
    li = check.triple("initial_lengths_m", values["initial_lengths_m"])
    lf = check.triple("final_lengths_m", values["final_lengths_m"])
    if task.manoeuvre == "reconfigure":
        check_target_lengths(lf, li, spin, mu, task)
    elif task.manoeuvre == "station_keep":
        if not np.array_equal(lf, li):
            raise ValueError(
                f"final_lengths_m must equal initial_lengths_m={tuple(li.tolist())!r} in a "
                f"station-keeping episode (the lengths are held), got {tuple(lf.tolist())!r}"
            )
    elif np.any(np.abs(lf - li) < 1e-9 * li):
        raise ValueError(f"final_lengths_m must differ from initial_lengths_m, got {tuple(lf)!r}")
    return Scenario(
        spin_rate=spin,
        duration_orbits=check.positive_float("duration_orbits", values["duration_orbits"]),
        eccentricity=check.in_range("eccentricity", values["eccentricity"], 0.0, MAX_ECCENTRICITY),
        out_of_plane_rate=_pair("out_of_plane_rate", values["out_of_plane_rate"]),
        tilt_deg=tilt,
        spin_rate_error=_pair("spin_rate_error", values["spin_rate_error"]),
        stiffness_m=check.positive_float("stiffness_m", values["stiffness_m"]),
        mass_ratios=mu,
        initial_lengths_m=tuple(float(x) for x in li),
        final_lengths_m=tuple(float(x) for x in lf),
    )
