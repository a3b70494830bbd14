"""Golden records of the released task versions v0, v1 and v2 (recorded at commit 9554f03).

Each case is one env (an id, extra kwargs, single env or native vector env and its autoreset
mode), a seed and a seeded action program; :func:`rollout` plays it and yields, step by step, a
flat dict of numpy arrays: observation, reward, terminated, truncated and every info key (nested
dicts and dataclasses flattened to ``info/key/field`` paths, strings kept as strings). The test
(``tests/envs/test_golden.py``) replays every case and compares bit for bit with the records.

Re-record (only for a deliberate change of a released version, which should never happen)::

    python -m tests.envs.golden.record

The task family's ids (issue 24) have their own records, made when each id was released
(:func:`family_cases`, ``records_family.npz``; ``python -m tests.envs.golden.record --family``
records them and only them). A new id's cases are added with ``--family --add``, which records
only the cases the file lacks and keeps every stored array as it is.
"""

from __future__ import annotations

import dataclasses
import hashlib
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import tether_env  # noqa: F401  (registers the ids)

RECORDS = Path(__file__).with_name("records.npz")
FAMILY_RECORDS = Path(__file__).with_name("records_family.npz")
SEP = "|"  # between the case name, the key and the field of a record
BLOCK = 50  # steps per digest in the records of slow cases
# In the other cases a key whose per-step value holds more numbers than this (an observation) is
# stored as one digest per step, the others as the values themselves.
MAX_STORED_NUMBERS = 2


@dataclasses.dataclass(frozen=True)
class Case:
    """One recorded rollout: ``kind`` is ``single``, ``next_step`` or ``same_step`` (a native
    vector env of ``num_envs`` rows in that autoreset mode); ``steps`` env steps are played."""

    env_id: str
    kind: str
    seed: int
    steps: int
    kwargs: tuple = ()
    num_envs: int = 3
    options: tuple = ()  # reset options of the first reset (the Python path), if any
    slow: bool = False

    @property
    def name(self) -> str:
        extra = ",".join(f"{k}={v}" for k, v in self.kwargs)
        opts = ",".join(f"{k}={v}" for k, v in self.options)
        return f"{self.env_id.split('/')[1]}:{self.kind}:{self.seed}:{extra}:{opts}"


SLOPE = (("action_mode", "value_slope"),)
# A short episode (~0.3 orbits of sine law and settling, ~110 soft steps) so that the default
# suite sees many episode ends and autoresets; the ids' own tasks are played as released too.
SHORT = (("duration_orbits_range", (0.15, 0.25)), ("settle_orbits", 0.1))


def cases() -> list[Case]:
    out = []
    for v in (0, 1, 2):
        soft, stiff = f"tether_env/Deploy-v{v}", f"tether_env/DeployStiff-v{v}"
        retrieve, retrieve_stiff = f"tether_env/Retrieve-v{v}", f"tether_env/RetrieveStiff-v{v}"
        out += [
            # the released tasks as registered: a full soft episode each, then the next one
            Case(soft, "single", 100 + v, 1300),
            Case(retrieve, "single", 110 + v, 1300, SLOPE),
            Case(stiff, "single", 120 + v, 400),
            Case(retrieve_stiff, "single", 130 + v, 400, SLOPE),
            Case(soft, "single", 140 + v, 300, options=(("duration_orbits", 0.6),)),
            # short episodes: many ends (failure and horizon) and autoresets
            Case(soft, "single", 150 + v, 600, SHORT),
            Case(retrieve, "single", 160 + v, 600, SHORT + SLOPE),
            Case(soft, "next_step", 200 + v, 400, SHORT),
            Case(retrieve, "same_step", 210 + v, 400, SHORT + SLOPE),
            Case(stiff, "same_step", 220 + v, 200),
            Case(retrieve_stiff, "next_step", 230 + v, 200, SLOPE),
            Case(retrieve, "next_step", 240 + v, 300, SHORT, options=(("spin_rate", 1.2),)),
            # slow: a whole stiff episode, and whole soft episodes in a vector env (stored as
            # digests of blocks of steps, to keep the records small)
            Case(stiff, "single", 300 + v, 10700, slow=True),
            Case(soft, "same_step", 310 + v, 1500, SLOPE, slow=True),
        ]
    return out


def family_cases() -> list[Case]:
    """The task family's ids, recorded when each was released: a whole episode, short episodes
    in the single env and both autoreset modes of the vector env, a target given as an option
    (the stiff id as the stiff transfers are: 400 and 200 steps, and its whole episode and a
    short one, ended, in the slow suite)."""
    reconfigure, station = "tether_env/Reconfigure-v2", "tether_env/StationKeep-v2"
    reconfigure_stiff = "tether_env/ReconfigureStiff-v2"
    target = (("final_lengths_m", (900.0, 800.0, 700.0)),)
    return [
        Case(reconfigure, "single", 400, 1100),
        Case(reconfigure, "single", 410, 500, SHORT + SLOPE),
        Case(reconfigure, "next_step", 420, 300, SHORT),
        Case(reconfigure, "same_step", 430, 300, SHORT + SLOPE, options=target),
        Case(station, "single", 440, 1300),
        Case(station, "single", 450, 500, SHORT + SLOPE, options=(("eccentricity", 0.3),)),
        Case(station, "next_step", 460, 300, SHORT),
        Case(station, "same_step", 470, 300, SHORT + SLOPE),
        Case(reconfigure_stiff, "single", 480, 400),
        Case(reconfigure_stiff, "single", 485, 400, SLOPE, options=target),
        Case(reconfigure_stiff, "same_step", 490, 200, SLOPE),
        Case(reconfigure_stiff, "next_step", 495, 200, options=target),
        Case(reconfigure_stiff, "single", 500, 10700, slow=True),
        Case(reconfigure_stiff, "same_step", 505, 1400, SHORT, slow=True),
    ]


def actions(rng: np.random.Generator, shape: tuple, episode: np.ndarray, k: np.ndarray):
    """The action of each row at step ``k`` of its ``episode``: every other episode is pushed
    at +1 (it collapses on Deploy), the others cycle through blocks of 40 steps of zero, small
    noise, saturating (+-1, +-1.5: clipped) and uniform actions. Every draw is made every step."""
    noise = rng.normal(0.0, 0.3, shape)
    saturating = rng.choice(np.array([-1.5, -1.0, 1.0, 1.5]), shape)
    uniform = rng.uniform(-1.0, 1.0, shape)
    block = (k // 40) % 4
    pick = [np.zeros(shape), noise, saturating, uniform]
    a = np.choose(block[:, None], pick)
    return np.where((episode % 2 == 1)[:, None], 1.0, a)


def flatten(value, prefix: str, out: dict) -> None:
    """``value`` as flat numpy arrays under ``prefix`` (dicts and dataclasses by key or field,
    object arrays element by element, a top-level ``None`` as the string 'None')."""
    if isinstance(value, dict):
        for key in sorted(value):
            flatten(value[key], f"{prefix}/{key}", out)
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            flatten(getattr(value, f.name), f"{prefix}/{f.name}", out)
    elif isinstance(value, np.ndarray) and value.dtype == object:
        for i, item in enumerate(value):
            if item is not None:  # a row without the key (its ``_key`` mask is recorded)
                flatten(item, f"{prefix}[{i}]", out)
    elif value is None:
        out[prefix] = np.asarray("None")
    elif isinstance(value, str):
        out[prefix] = np.asarray(value)
    else:
        out[prefix] = np.asarray(value)


def make(case: Case):
    kwargs = dict(case.kwargs)
    if case.kind == "single":
        return gym.make(case.env_id, **kwargs).unwrapped
    return gym.make_vec(
        case.env_id,
        num_envs=case.num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode=case.kind,
        **kwargs,
    )


def rollout(case: Case):
    """Play ``case``; yield (step, flat dict) for the reset (step 0) and every step after."""
    env = make(case)
    rng = np.random.default_rng(case.seed)
    single = case.kind == "single"
    n = 1 if single else case.num_envs
    dim = (env.action_space if single else env.single_action_space).shape[0]
    options = dict(case.options) or None
    obs, info = env.reset(seed=case.seed, options=options)
    out: dict = {"obs": obs}
    flatten(info, "info", out)
    yield 0, out
    episode, k = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    restart = np.zeros(n, dtype=bool)  # next_step: the row's next step is its reset
    for step in range(1, case.steps + 1):
        act = actions(rng, (n, dim), episode, k)
        obs, reward, terminated, truncated, info = env.step(act[0] if single else act)
        out = {"obs": obs, "reward": np.asarray(reward), "terminated": np.asarray(terminated)}
        out["truncated"] = np.asarray(truncated)
        flatten(info, "info", out)
        yield step, out
        ended = np.atleast_1d(terminated) | np.atleast_1d(truncated)
        k = np.where(ended | restart, 0, k + 1)
        if single and ended[0]:
            obs, info = env.reset()  # the next episode from the env's own generator
            out = {"obs": obs}
            flatten(info, "info", out)
            yield step, {f"reset/{key}": value for key, value in out.items()}
        if case.kind == "next_step":
            restart = ended
        episode += ended
    env.close()


def canonical(values: np.ndarray) -> np.ndarray:
    """Numbers as float64 (exact for every dtype the envs return: bool, int, float32, float64),
    so a change of integer or bool type is no drift but any change of value is; strings as is."""
    return values if values.dtype.kind == "U" else values.astype(np.float64)


def digests(values: np.ndarray, block_steps: int) -> np.ndarray:
    """One 8-byte digest per block of ``block_steps`` steps of ``values`` (steps first)."""
    values = canonical(values)
    out = []
    for start in range(0, values.shape[0], block_steps):
        block = values[start : start + block_steps]
        if block.dtype.kind == "U":
            data = "\0".join(block.ravel().tolist()).encode()
        else:
            data = np.ascontiguousarray(block).tobytes()
        digest = hashlib.blake2b(data + repr(block.shape).encode(), digest_size=8).digest()
        out.append(np.frombuffer(digest, dtype=np.uint64)[0])
    return np.asarray(out, dtype=np.uint64)


def hashed(case: Case, values: np.ndarray) -> bool:
    """Whether the record of ``values`` is stored as digests (see :data:`MAX_STORED_NUMBERS`)."""
    return case.slow or values[0].size > MAX_STORED_NUMBERS


def block_steps(case: Case, values: np.ndarray) -> int:
    return BLOCK if case.slow else 1


def collect(case: Case) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """key -> (steps at which the key is present, its values stacked over those steps)."""
    per_key: dict[str, tuple[list, list]] = {}
    for step, out in rollout(case):
        for key, value in out.items():
            steps, values = per_key.setdefault(key, ([], []))
            steps.append(step)
            values.append(value)
    return {
        key: (np.asarray(steps, dtype=np.int64), np.stack(values))
        for key, (steps, values) in per_key.items()
    }


def record(path: Path = RECORDS, recorded: list[Case] | None = None) -> None:
    np.savez_compressed(path, **recorded_arrays(cases() if recorded is None else recorded))


def add_records(path: Path, recorded: list[Case]) -> None:
    """Record the cases of ``recorded`` that ``path`` lacks into it; every array stored there
    stays as it is (a new id's records, the released ones untouched)."""
    with np.load(path) as data:
        arrays = {name: data[name] for name in data.files}
    stored = {name.split(SEP)[0] for name in arrays}
    arrays.update(recorded_arrays([c for c in recorded if c.name not in stored]))
    np.savez_compressed(path, **arrays)


def recorded_arrays(recorded: list[Case]) -> dict[str, np.ndarray]:
    """The record arrays of ``recorded``, by ``case|key|steps`` and ``case|key|values``."""
    arrays: dict[str, np.ndarray] = {}
    for case in recorded:
        per_key = collect(case)
        for key, (steps, values) in per_key.items():
            # as differences, which compress to almost nothing (steps = their cumulative sum)
            arrays[f"{case.name}{SEP}{key}{SEP}steps"] = np.diff(steps, prepend=0).astype(np.int32)
            stored = digests(values, block_steps(case, values)) if hashed(case, values) else values
            arrays[f"{case.name}{SEP}{key}{SEP}values"] = stored
        print(case.name, len(per_key), "keys", file=sys.stderr)
    return arrays


if __name__ == "__main__":
    if "--family" in sys.argv[1:] and "--add" in sys.argv[1:]:
        add_records(FAMILY_RECORDS, family_cases())
    elif "--family" in sys.argv[1:]:
        record(FAMILY_RECORDS, family_cases())
    else:
        record()
