"""Agent rows over the native vector env: row 3 f + i is the Parallel env's satellite i of
formation f (seed s + f), with its one-hot id, through resets and autoresets."""

from __future__ import annotations

import numpy as np
import pytest

from tether_env.multiagent import satellites
from tether_env.multiagent.vector import SharedParameterVectorEnv

pytest.importorskip("pettingzoo")
from tether_env.multiagent import AGENTS, parallel_env  # noqa: E402

ID = "tether_env/Retrieve-v1"  # ends at the first slack substep: short episodes, autoresets


def test_agent_rows_are_the_parallel_env_s_agents_through_autoresets():
    n, seed = 2, 40
    venv = SharedParameterVectorEnv(ID, num_formations=n, autoreset_mode="same_step")
    pars = [parallel_env(ID) for _ in range(n)]
    rows, infos = venv.reset(seed=seed)
    obs = [p.reset(seed=seed + f)[0] for f, p in enumerate(pars)]
    assert rows.shape == (3 * n, venv.single_observation_space.shape[0])
    assert infos["scenario"][3] == pars[1].formation.scenario
    rng = np.random.default_rng(1)
    ends = 0
    for _ in range(30):
        actions = rng.uniform(-0.5, 0.5, (3 * n, 1)).astype(np.float32)
        rows, rewards, terms, truncs, infos = venv.step(actions)
        for f, par in enumerate(pars):
            obs, reward, term, _, _ = par.step(
                {a: actions[3 * f + i] for i, a in enumerate(AGENTS)}
            )
            ended, got = term["satellite_1"], slice(3 * f, 3 * f + 3)
            np.testing.assert_array_equal(rewards[got], reward["satellite_1"])
            np.testing.assert_array_equal(terms[got], ended)
            last = np.stack(infos["final_obs"][got]) if ended else rows[got]
            np.testing.assert_array_equal(last[:, :-3], np.stack([obs[a] for a in AGENTS]))
            np.testing.assert_array_equal(rows[got][:, -3:], np.eye(3))  # the agent ids
            if ended:
                ends += 1
                assert infos["final_info"]["termination_reason"][got].tolist() == ["slack"] * 3
                par.reset()  # the autoreset goes on with the formation's generator
                local = satellites.local_observations(par.state(), venv.task)
                np.testing.assert_array_equal(rows[got][:, :-3], local)
    assert ends >= 2
    assert venv.observation_space.contains(rows)


def test_a_reset_mask_names_agent_rows_of_whole_formations():
    venv = SharedParameterVectorEnv(ID, num_formations=2, autoreset_mode="disabled")
    first, _ = venv.reset(seed=0)
    venv.step(np.zeros((6, 1), dtype=np.float32))
    mask = np.array([False] * 3 + [True] * 3)
    rows, infos = venv.reset(seed=[None, 7], options={"reset_mask": mask})
    assert infos["_scenario"].tolist() == mask.tolist()
    par = parallel_env(ID)
    np.testing.assert_array_equal(rows[3][:-3], par.reset(seed=7)[0]["satellite_1"])
    with pytest.raises(ValueError, match="three agent rows of a formation together"):
        venv.reset(options={"reset_mask": np.array([True, False, False, False, False, False])})
    with pytest.raises(ValueError, match=r"one row per agent, got \(4, 1\)"):
        venv.step(np.zeros((4, 1)))
