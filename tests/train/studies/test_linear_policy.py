"""train.studies.linear_policy: the linear actor is the ARS policy it is read from, the blocks
cover the observation, the fit is a least-squares fit, and bad input is refused up front."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.vec_env import VecNormalize

import tether_env
from agents.ars import ARS
from tether_env.envs.sb3 import TetherSB3VecEnv
from train.studies import linear_policy as lp

SOFT = "tether_env/Deploy-v2"


@pytest.fixture(scope="module")
def ars_run(tmp_path_factory):
    """An ARS run directory after one update (model.zip, vecnormalize.pkl), and its env."""
    run_dir = tmp_path_factory.mktemp("ars_run")
    env = VecNormalize(TetherSB3VecEnv(SOFT, num_envs=4, seed=0), norm_reward=False)
    model = ARS("LinearPolicy", env, n_delta=2, seed=1, policy_kwargs={"with_bias": True})
    model.learn(1)
    model.weights = th.as_tensor(np.random.default_rng(0).normal(0, 0.05, model.n_params))
    model.weights = model.weights.float()
    model.policy.load_from_vector(model.weights)
    model.save(run_dir / "model.zip")
    env.save(str(run_dir / "vecnormalize.pkl"))
    return run_dir, model, env


def test_the_actor_acts_as_the_ars_policy_on_normalised_observations(ars_run):
    run_dir, model, env = ars_run
    actor = lp.run_actor(run_dir)
    with open(run_dir / "vecnormalize.pkl", "rb") as f:
        norm = pickle.load(f)
    raw = env.venv.reset()
    expected, _ = model.predict(norm.normalize_obs(raw), deterministic=True)
    np.testing.assert_allclose(actor.predict(raw)[0], expected, atol=1e-5)
    assert np.abs(expected).max() > 0.01  # the weights act: not a comparison of zeros


def test_moving_the_actor_moves_the_ars_parameter_vector_in_its_order(ars_run):
    run_dir, model, env = ars_run
    actor = lp.run_actor(run_dir)
    direction = np.random.default_rng(1).normal(size=model.n_params)
    moved = actor.moved(direction, 0.1)
    model.policy.load_from_vector((model.weights + 0.1 * th.as_tensor(direction)).float())
    raw = env.venv.reset()
    expected, _ = model.predict(env.normalize_obs(raw), deterministic=True)
    model.policy.load_from_vector(model.weights)
    np.testing.assert_allclose(moved.predict(raw)[0], expected, atol=1e-5)


@pytest.mark.parametrize("env_id", [e for e in tether_env.ENV_IDS if e.endswith("-v2")])
def test_the_blocks_cover_every_observation_column_once(env_id):
    columns = lp.block_columns(env_id)
    flat = [c for cols in columns.values() for c in cols]
    assert sorted(flat) == list(range(lp.layout_of(env_id).size)) and len(set(flat)) == len(flat)
    assert columns["bias"] == []


def test_a_block_direction_moves_only_that_block(ars_run):
    run_dir, _, _ = ars_run
    actor = lp.run_actor(run_dir)
    a_dim, o_dim = actor.weight.shape
    rng = np.random.default_rng(2)
    d = lp.block_direction(actor, [3, 4], rng)
    weights = d[: a_dim * o_dim].reshape(a_dim, o_dim)
    assert np.count_nonzero(weights[:, [3, 4]]) == 2 * a_dim
    assert np.count_nonzero(weights) == 2 * a_dim and not d[a_dim * o_dim :].any()
    bias = lp.block_direction(actor, [], rng)
    assert not bias[: a_dim * o_dim].any() and np.count_nonzero(bias[a_dim * o_dim :]) == a_dim


def damper_runs():
    """The fits' states, collected here on their own (the oracle's copy): the damper's actions on
    2 runs of it from the fit seeds with action noise 0.05."""
    from agents.baselines import ShapingDamperPolicy

    env = TetherSB3VecEnv(SOFT, num_envs=2, seed=lp.FIT_SEED)
    env.seed([lp.FIT_SEED, lp.FIT_SEED + 1])
    damper = ShapingDamperPolicy(env)
    rng = np.random.default_rng(lp.FIT_SEED)
    obs, done, xs, ys = env.reset(), np.zeros(2, dtype=bool), [], []
    while not done.all():
        action, _ = damper.predict(obs)
        xs.append(obs[~done])
        ys.append(action[~done])
        noisy = np.clip(action + rng.normal(0.0, 0.05, action.shape), -1.0, 1.0)
        obs, _, dones, _ = env.step(noisy.astype(np.float32))
        done |= dones
    x, y = np.concatenate(xs).astype(float), np.concatenate(ys)
    return x, y


def test_the_fit_is_the_least_squares_fit_of_the_damper_on_its_states():
    actor = lp.fit_damper(SOFT, 0.05, 2)
    # refit by the normal equations on fresh copies of the same states: the same coefficients
    x, y = damper_runs()
    np.testing.assert_allclose(actor.mean, x.mean(0))
    np.testing.assert_allclose(actor.var, x.var(0))
    z = np.hstack([actor.features(x), np.ones((len(x), 1))])
    residual = y - (z @ np.vstack([actor.weight.T, actor.bias]))
    # the residual is orthogonal to every feature: the normal equations hold
    assert np.abs(z.T @ residual).max() < 1e-6 * len(x)


def test_the_tied_fit_is_tied_and_the_least_squares_fit_in_its_own_features():
    from agents.ars_directions import tether_groups

    task = TetherSB3VecEnv(SOFT, num_envs=1, seed=0).task
    groups = tether_groups(task)
    actor = lp.fit_damper(SOFT, 0.05, 2, groups=groups)
    full = lp.fit_damper(SOFT, 0.05, 2)
    std = np.sqrt(actor.var + actor.epsilon)
    w = actor.weight / std  # raw units: a = w x + b
    b = actor.bias - w @ actor.mean
    for g in groups:
        np.testing.assert_allclose([w[j, k] for j, k in enumerate(g)], w[0, g[0]], rtol=1e-9)
        for j in range(3):
            assert not np.any(w[j, [k for i, k in enumerate(g) if i != j]])
    common = [k for k in range(w.shape[1]) if all(k not in g for g in groups)]
    np.testing.assert_allclose(w[:, common], np.repeat(w[:1, common], 3, 0), rtol=1e-9)
    np.testing.assert_allclose(b, b[0], rtol=1e-9)
    # the tied class is smaller: its residual on the fit's states is not below the full fit's,
    # and the residual of the stacked tethers is orthogonal to each tied feature
    x, y = damper_runs()
    residual = y - (actor.features(x) @ actor.weight.T + actor.bias)
    residual_full = y - (full.features(x) @ full.weight.T + full.bias)
    assert (residual**2).sum() >= (residual_full**2).sum() * (1 - 1e-9)
    features = (
        [np.stack([x[:, g[j]] for j in range(3)], axis=1) for g in groups]
        + [np.repeat(x[:, [c]], 3, axis=1) for c in common]
        + [np.ones_like(y)]
    )
    scale = len(x) * max(1.0, np.abs(x).max())
    for f in features:  # sum over tethers and states of feature x residual
        assert abs((f * residual).sum()) < 1e-6 * scale * np.abs(f).max()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--env", "tether_env/Nope", "--fit-damper", "0.1"], "--env: unknown id"),
        (["--env", SOFT, "--fit-damper", "-1"], "--fit-damper must be a finite std >= 0"),
        (["--env", SOFT, "--fit-damper", "0", "--episodes", "0"], "--episodes must be >= 1"),
        (["--env", SOFT, "--ridge", "/nonexistent"], "has no model.zip"),
        (["--env", SOFT, "--ridge", "x", "--scales", "0"], "--scales must be finite and > 0"),
        (["--env", SOFT, "--fit-damper", "0", "--stats", "s.pkl"], "go with --ridge"),
        (["--env", SOFT, "--ridge", "x", "--tied"], "--tied goes with --fit-damper"),
        (["--env", SOFT, "--ridge", "x", "--directions", "-1"], "--directions must be >= 0"),
        (["--env", SOFT, "--phase-solve", "x", "--step", "0"], "--step must be finite and > 0"),
        (["--env", SOFT, "--phase-solve", "x", "--iterations", "0"], "--iterations must be >= 1"),
    ],
)
def test_bad_input_is_refused_in_one_line(args, message, capsys):
    with pytest.raises(SystemExit) as exc:
        lp.main(args)
    err = capsys.readouterr().err
    assert exc.value.code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_a_ridge_table_of_a_checkpoint_under_other_statistics(ars_run, tmp_path, capsys):
    run_dir, _, _ = ars_run
    (run_dir / "other.pkl").write_bytes((run_dir / "vecnormalize.pkl").read_bytes())
    out = tmp_path / "ridge.md"
    args = ["--env", SOFT, "--ridge", str(run_dir), "--stats", "other.pkl", "--directions", "0"]
    assert lp.main([*args, "--episodes", "2", "--out", str(out)]) == 0
    text = out.read_text()
    assert "model.zip (statistics: other.pkl)" in text and "--stats other.pkl" in text
    rows = [line for line in text.splitlines() if line.startswith("| the run's policy |")]
    assert len(rows) == 1 and rows[0].count("|") == 7  # one row: no directions, 6 columns
    first = rows[0].split("|")[6].strip()
    actor = lp.run_actor(run_dir)
    episodes, _ = lp.run_episodes(SOFT, actor, 2, lp.HELD_OUT_SEED, trace=False, chunk_size=2)
    assert (
        first
        == "("
        + ", ".join(f"{a:+.3f}" for a in lp.summarize(episodes)["mean_first_actions"][0])
        + ")"
    )


def test_a_phase_move_moves_one_action_by_the_raw_phase(ars_run):
    run_dir, _, env = ars_run
    actor = lp.run_actor(run_dir)
    field = lp.layout_of(SOFT)["phase"].start
    raw = env.venv.reset()
    raw[:, field] = np.linspace(0.0, 1.0, len(raw))
    moved = lp.phase_moved(actor, field, [0.0, 0.02, -0.01])
    change = moved.predict(raw)[0] - actor.predict(raw)[0]
    np.testing.assert_allclose(change[:, 0], 0.0, atol=1e-6)
    np.testing.assert_allclose(change[:, 1], 0.02 * raw[:, field], atol=1e-6)
    np.testing.assert_allclose(change[:, 2], -0.01 * raw[:, field], atol=1e-6)


def test_a_phase_solve_table_measures_the_response_and_scores_the_solve(ars_run, tmp_path):
    run_dir, _, _ = ars_run
    out = tmp_path / "solve.md"
    args = ["--env", SOFT, "--phase-solve", str(run_dir), "--fit-episodes", "2", "--episodes"]
    assert lp.main([*args, "2", "--step", "0.5", "--iterations", "2", "--out", str(out)]) == 0
    text = out.read_text()
    assert "M measured on 2 training-range scenarios" in text and "moves of 0.5, 2 Newton" in text
    matrix = [line for line in text.splitlines() if line.startswith("| tether ")][:3]
    assert text.count("| tether 1 |") == 2  # M measured again at the second step
    response = np.array([[float(x) for x in line.split("|")[2:5]] for line in matrix])
    assert np.isfinite(response).all() and np.abs(response).max() > 0  # the moves act
    rows = [line for line in text.splitlines() if line.startswith(("| the run's", "| moved by"))]
    assert len(rows) == 2 and all(line.count("|") == 8 for line in rows)
