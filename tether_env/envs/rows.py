"""Packed row layouts of an episode batch, declared once (names -> columns).

Each row array of :class:`tether_env.envs.batch.EpisodeBatch` is a float64 array whose columns are
named by one ``Layout`` here; compiled code reads start columns through the ``index`` namedtuples
(``PRM_COL``, ``CTRL_COL``, ``TALLY_COL``, ``ROW_WORK_COL``, ``REWARD_COL``, ``OBS_COL``: the
layout's name and ``_COL``, as in ``prm[PRM_COL.mu + j]``) and Python code slices by name
(``prm[PRM["mu"]]``).

* ``prm`` (B, N_PRM): the episode's physics and manoeuvre constants (no reward weights: those are
  the task version's row, :data:`tether_env.envs.tasks.WEIGHTS`);
* ``ctrl`` (B, N_CTRL): the reel offset and the previous action;
* ``tally`` (B, N_TALLY): episode totals;
* ``work`` (B, N_ROW_WORK): per-row scratch;
* ``parts`` (B, N_REWARD): this step's reward terms (their sum is the reward);
* ``obs``: the observation, ``OBS_BASE`` then the previous action and the task version's fields.
"""

from __future__ import annotations

from ..physics.frames import KINEMATICS
from ..physics.kernel import N_WORK
from ..physics.layout import Layout

# --- episode constants (prm) -------------------------------------------------------------------
PRM = Layout(
    "Prm",
    [
        ("e", 1),
        ("mu", 3),
        ("c", 1),  # C [m]
        ("damping", 1),
        ("law_kind", 1),
        ("law_start", 1),
        ("law_span", 1),
        ("li", 3),
        ("lf", 3),
        ("action_scale", 1),  # U [m/rad]
        ("offset_limit", 1),  # [m]
        ("spin0", 1),
        ("tau", 1),
        ("theta_end", 1),
        ("steps_per_orbit", 1),
        ("dtheta", 1),  # control interval [rad]
        ("max_eta", 1),
        ("length_tolerance", 1),
        ("inertia0", 1),  # Eq 60 at the initial lengths [m^2]
        ("slope_mode", 1),
        # the length each tether's remaining length and offset are measured in [m]: l_f - l_i
        # (transfer), max_j |l_f - l_i| (reconfigure: a tether may barely change), max_j l_j
        # (station keeping: no change)
        ("length_scale", 3),
        ("family", 1),  # the manoeuvre's code (``config.MANOEUVRES``)
        # 1: the tidal acceleration is on (always, in the tasks). A row value, not a literal True,
        # so that the env and physics.simulate share one compiled kernel.advance
        ("gravity_gradient", 1),
    ],
)
PRM_COL = PRM.index
N_PRM = PRM.size
# --- control state (ctrl) ----------------------------------------------------------------------
CTRL = Layout(
    "Ctrl",
    [("offset", 3), ("rate", 3), ("slope", 3), ("theta_k", 1), ("prev_action", 6)],
)
CTRL_COL = CTRL.index
N_CTRL = CTRL.size
# --- episode totals (tally) --------------------------------------------------------------------
TALLY = Layout(
    "Tally",
    [
        ("evals", 1),
        ("slack_evals", 1),
        ("min_strain", 3),
        ("max_strain", 3),
        ("collapse_anomaly", 1),
        ("steps", 1),
        ("nonfinite", 1),
    ],
)
TALLY_COL = TALLY.index
N_TALLY = TALLY.size
# --- per-row scratch (work): kernel scratch, one target, kinematics and per-tether buffers -----
ROW_WORK = Layout(
    "RowWork",
    [
        ("kernel", N_WORK),
        ("target", 1),
        ("out_pos", 9),
        ("out_vel", 9),
        ("kinematics", KINEMATICS.size),
        ("lengths", 3),
        ("rates", 3),
        ("strain", 3),
        ("steady", 3),
        ("strain_rate", 3),
        ("mean_steady_strain", 1),  # eps_bar of the last observation (0 if none)
    ],
)
ROW_WORK_COL = ROW_WORK.index
N_ROW_WORK = ROW_WORK.size
# --- reward parts (per step): the union over task versions, unused ones stay 0 -----------------
REWARD_NAMES = (
    "slack",
    "ripple",
    "tracking",
    "effort",
    "final_length",
    "collapse",
    "success",
    "alive",
    "saturation",
    "slack_depth",
    "first_slack",
)
REWARD = Layout("Reward", [(name, 1) for name in REWARD_NAMES])
REWARD_COL = REWARD.index
N_REWARD = REWARD.size
# --- termination codes -------------------------------------------------------------------------
END_NONE, END_HORIZON, END_COLLAPSE, END_OUT_OF_PLANE, END_LENGTH, END_NONFINITE, END_SLACK = range(
    7
)
END_REASONS = (
    "",
    "horizon",
    "collapse",
    "out_of_plane",
    "length_out_of_range",
    "nonfinite",
    "slack",  # task version 1 only: the first slack substep ends the episode
)
# Unstretched lengths must stay within [LENGTH_MIN_FACTOR, LENGTH_MAX_FACTOR] x the manoeuvre's
# shorter / longer length; the offset saturation keeps them there, this is a safety net.
LENGTH_MIN_FACTOR, LENGTH_MAX_FACTOR = 0.25, 2.0
# --- observation -------------------------------------------------------------------------------
OBS_SPIN_SCALE = 10.0
OBS_SPIN_ERROR_SCALE = 10.0
OBS_ETA_RATE_SCALE = 0.5
OBS_TAU_SCALE = 1.5
# Normalised observations are saturated at +-OBS_LIMIT (documented in the env docstring); only a
# collapsing formation (strain ~ -0.5, i.e. ~ -1000 eps_bar) reaches it.
OBS_LIMIT = 100.0
# The base entries of every task version (see the env docstring's table); the previous action (3
# or 6 numbers) and the task version's own fields follow.
OBS_BASE = Layout(
    "Obs",
    [
        ("strain", 3),
        ("min_strain", 3),
        ("max_strain", 3),
        ("remaining_length", 3),
        ("reel_rate", 3),
        ("offset", 3),
        ("phase", 1),
        ("remaining_time", 1),
        ("sin_2beta", 1),
        ("cos_2beta", 1),
        ("spin", 1),
        ("spin_error", 1),
        ("eta", 2),
        ("eta_rate", 2),
        ("spin0", 1),
        ("tau", 1),
    ],
)
OBS_COL = OBS_BASE.index
N_OBS_BASE = OBS_BASE.size
# What a manoeuvre appends after the task version's fields (index: ``config.MANOEUVRES``): the
# reconfiguration's targets, l_f,j / l_i,j - 1 (in [0, 1] on Reconfigure-v2 and its stiff twin);
# station keeping's orbit, e and (cos, sin) of the true anomaly (the tidal forcing varies along an
# eccentric orbit).
FAMILY_TRANSFER, FAMILY_RECONFIGURE, FAMILY_STATION_KEEP = 0, 1, 2
FAMILY_FIELDS: tuple[tuple[tuple[str, int], ...], ...] = (
    (),
    (("target_length", 3),),
    (("eccentricity", 1), ("anomaly", 2)),
)
