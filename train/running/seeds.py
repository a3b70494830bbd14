"""Seeds: training, EvalCallback and held-out evaluation never share a scenario stream.

A training or EvalCallback vector env of n sub-envs is seeded from one integer (its *entropy*):
sub-env i gets the i-th child of ``np.random.SeedSequence(entropy)`` (:func:`sub_env_seeds`),
so the n streams of a run are independent and two entropies share none (a plain vector env
seeded with s gives sub-env i the stream s + i, so runs seeded 0 and 1 would share 15 of 16).
Held-out evaluation keeps one episode per sub-env with seed HELD_OUT_SEED + i, no stream reused.

| use (``--seed S``, K sub-envs) | seeds of the sub-envs |
|---|---|
| training, 0 <= S < TRAIN_SEED_LIMIT | children 0 .. K - 1 of SeedSequence(S) |
| its r-th ``--resume`` | children r K .. r K + K - 1 of SeedSequence(S) |
| RLlib env runner w (``train.rllib``) | children w K .. w K + K - 1 of SeedSequence(S) |
| EvalCallback during training | children 0 .. K - 1 of SeedSequence(EVAL_CALLBACK_SEED + S) |
| held-out evaluation (``train.evaluate``, run reports) | HELD_OUT_SEED + i (plain) |
| unit tests of the shipped agents | TEST_SEED + i (plain) |

"children" are 64-bit states of the ``SeedSequence``'s spawned children (:func:`sub_env_seeds`);
"plain" seeds go to the vector env as one int, so sub-env i (one episode each) uses seed + i.
"""

from __future__ import annotations

import numpy as np

from tether_env.evaluation import HELD_OUT_SEED, TEST_SEED  # noqa: F401 - the benchmark's ranges

TRAIN_SEED_LIMIT = 1_000_000
EVAL_CALLBACK_SEED = 1_000_000


def sub_env_seeds(entropy: int, n_envs: int, first: int = 0) -> list[int]:
    """Seeds of sub-envs ``first`` .. ``first + n_envs - 1`` of a vector env seeded with
    ``entropy``: a 64-bit state of the matching children of ``np.random.SeedSequence(entropy)``
    (the same children as ``SeedSequence(entropy).spawn(first + n_envs)[first:]``)."""
    if first < 0 or n_envs < 0:
        raise ValueError(f"first and n_envs must be >= 0, got first={first}, n_envs={n_envs}")
    return [
        int(np.random.SeedSequence(int(entropy), spawn_key=(k,)).generate_state(1, np.uint64)[0])
        for k in range(first, first + n_envs)
    ]


def check_train_seed(seed: int) -> int:
    """Validate a training seed: it must stay below the EvalCallback entropies."""
    seed = int(seed)
    if not 0 <= seed < TRAIN_SEED_LIMIT:
        raise ValueError(
            f"--seed must lie in [0, {TRAIN_SEED_LIMIT - 1}] (training seeds stay below "
            f"{TRAIN_SEED_LIMIT}, which starts the EvalCallback range), got {seed}"
        )
    return seed


def eval_callback_seed(train_seed: int) -> int:
    """Entropy of the EvalCallback env of the run trained with ``train_seed``."""
    return EVAL_CALLBACK_SEED + check_train_seed(train_seed)
