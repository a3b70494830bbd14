"""Seed ranges: training, EvalCallback and held-out evaluation never share a scenario stream.

Sub-env i of a vector env seeded with s uses seed s + i for its whole stream of episodes, so
disjoint ranges of s + i give disjoint scenario streams.

| use | seeds |
|---|---|
| training (``--seed S``, n_envs K) | S .. S + K - 1, with S + K <= TRAIN_SEED_LIMIT |
| EvalCallback during training | EVAL_CALLBACK_SEED + 1000 S .. + n_eval_envs |
| held-out evaluation (``train.evaluate``, run reports, docs/results.md) | HELD_OUT_SEED + i |
| unit tests of the shipped agents | TEST_SEED + i |
"""

from __future__ import annotations

TRAIN_SEED_LIMIT = 1_000_000
EVAL_CALLBACK_SEED = 1_000_000
HELD_OUT_SEED = 2_000_000
TEST_SEED = 3_000_000


def check_train_seed(seed: int, n_envs: int) -> int:
    """Validate a training seed; its sub-env seeds must stay below the EvalCallback range."""
    seed = int(seed)
    if seed < 0 or seed + n_envs > TRAIN_SEED_LIMIT:
        raise ValueError(
            f"--seed must lie in [0, {TRAIN_SEED_LIMIT - n_envs}] for n_envs={n_envs} (training "
            f"seeds stay below {TRAIN_SEED_LIMIT}, which starts the EvalCallback range), got {seed}"
        )
    return seed


def eval_callback_seed(train_seed: int) -> int:
    """First seed of the EvalCallback env of the run trained with ``train_seed``."""
    return EVAL_CALLBACK_SEED + 1000 * (int(train_seed) % 1000)
