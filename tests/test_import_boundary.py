"""The library boundary: ``import tether_env``, ``gym.make`` of every id and the benchmark's
evaluation protocol (``tether_env.evaluation``) load no deep-learning stack (torch,
Stable-Baselines3, JAX, SBX) and no multi-agent library (PettingZoo), nor do the numpy-only
multi-agent modules and the decentralised laws; only ``tether_env.envs.sb3`` loads SB3, on
request, and only the Parallel env (``tether_env.multiagent.parallel``) loads PettingZoo."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = (
    "torch",
    "stable_baselines3",
    "rich",
    "tqdm",
    "pettingzoo",
    "supersuit",
    "jax",
    "sbx",
    "flax",
)

_PROBE = """
import json, sys
import gymnasium as gym
import tether_env
for env_id in tether_env.ENV_IDS:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point").reset(seed=0)
import tether_env.physics, tether_env.analysis, tether_env.envs, tether_env.paper
import tether_env.multiagent.satellites, tether_env.multiagent.vector, agents.decentralised
import numpy as np
from tether_env.evaluation import HELD_OUT_SEED, run_episodes, summarize

class Zero:  # the sine law, through the benchmark's own protocol
    def predict(self, obs, deterministic=True):
        return np.zeros((obs.shape[0], 3), np.float32), None

summarize(run_episodes("tether_env/Deploy-v0", Zero(), 2, HELD_OUT_SEED)[0])
loaded = sorted(m for m in %r if m in sys.modules)
print(json.dumps({"ids": list(tether_env.ENV_IDS), "loaded": loaded}))
"""


def _probe(code: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", code], capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_and_make_load_no_torch_or_sb3():
    result = _probe(_PROBE % (HEAVY,))
    assert len(result["ids"]) >= 4
    assert result["loaded"] == []


def _probe_importing(line: str, every_id: bool) -> list[str]:
    """The probe's loaded heavy modules after ``line`` is imported too; without ``every_id``
    the probe skips its make-every-id loop (the part that takes seconds)."""
    code = (_PROBE % (HEAVY,)).replace(
        "import tether_env.physics,", f"{line}\nimport tether_env.physics,"
    )
    if not every_id:
        start, end = code.index("for env_id in"), code.index("import tether_env.physics")
        code = code[:start] + code[code.index(line, start, end) :]
    return _probe(code)["loaded"]


def test_the_probe_can_fail():
    # the probe sees pettingzoo once the Parallel env is imported (skipped without the extra)
    import pytest

    pytest.importorskip("pettingzoo")
    assert "pettingzoo" in _probe_importing("from tether_env.multiagent import env", False)


@pytest.mark.slow
def test_the_whole_probe_sees_the_sb3_adapter_and_the_parallel_env():
    # every id made, then the SB3 adapter and the Parallel env: torch and pettingzoo show
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("pettingzoo")
    line = "import tether_env.envs.sb3\nfrom tether_env.multiagent import env"
    loaded = _probe_importing(line, True)
    assert "torch" in loaded and "stable_baselines3" in loaded and "pettingzoo" in loaded
