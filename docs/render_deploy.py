"""The README's picture: one Deploy-v2 episode under the sine law and under the damper, drawn by the
env's own ``rgb_array`` renderer at the same control steps.

    python docs/render_deploy.py            # writes docs/figures/deploy_v2.png

Top row: the paper's open-loop sine law (the zero action); bottom row: the shaping + damper
controller; each column is the same control step of the same held-out scenario (seed
``HELD_OUT_SEED``). Slack tethers are drawn dashed in red. No network, no training: a few seconds
after the package has compiled.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import tether_env  # noqa: F401 - registers the ids
from agents import ShapingDamperPolicy, SineLawPolicy
from tether_env.evaluation import HELD_OUT_SEED
from tether_env.figures import agg_figure

ENV_ID = "tether_env/Deploy-v2"
OUT = Path(__file__).resolve().parent / "figures" / "deploy_v2.png"
# control steps drawn: the start (where the sine law's rate jump slackens a tether), the
# manoeuvre, and the settled end (this episode lasts 836 steps)
STEPS = (3, 120, 400, 830)
POLICIES = {"open-loop sine law": SineLawPolicy, "shaping + damper": ShapingDamperPolicy}
PIXEL_WIDTH = 1600


def frames(policy_class, steps: tuple[int, ...], seed: int) -> list[np.ndarray]:
    """The renderer's frames of one episode at each control step in ``steps`` (the last frame of
    the episode if it ends first)."""
    env = gym.make(ENV_ID, render_mode="rgb_array")
    obs, _ = env.reset(seed=seed)
    policy = policy_class(env)
    shots, step, done = [], 0, False
    while len(shots) < len(steps) and not done:
        if step == steps[len(shots)]:
            shots.append(env.render())
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        done, step = terminated or truncated, step + 1
    shots += [env.render()] * (len(steps) - len(shots))
    env.close()
    return shots


def picture(out: Path, steps: tuple[int, ...] = STEPS, seed: int = HELD_OUT_SEED) -> Path:
    """Draw the rows of ``POLICIES`` side by side and save them as a PNG at ``out``."""
    rows = {label: frames(policy, steps, seed) for label, policy in POLICIES.items()}
    height, width = next(iter(rows.values()))[0].shape[:2]
    cols = len(steps)
    fig_w = 10.0
    fig = agg_figure((fig_w, fig_w * len(rows) * height / (cols * width) + 0.4))
    grid = fig.subplots(len(rows), cols, squeeze=False)
    for r, (label, shots) in enumerate(rows.items()):
        for c, shot in enumerate(shots):
            ax = grid[r, c]
            ax.imshow(shot)
            ax.set_xticks([])
            ax.set_yticks([])
            if c == 0:
                ax.set_ylabel(label, fontsize=8)
            if r == 0:
                ax.set_title(f"control step {steps[c]}", fontsize=8)
    fig.suptitle(f"{ENV_ID}, held-out seed {seed}: deploy 500 -> 1000 m", fontsize=9)
    fig.subplots_adjust(left=0.03, right=0.995, top=0.9, bottom=0.01, wspace=0.02, hspace=0.04)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=PIXEL_WIDTH / fig_w)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=OUT, help="PNG to write")
    p.add_argument("--seed", type=int, default=HELD_OUT_SEED, help="scenario seed")
    args = p.parse_args(argv)
    print(picture(args.out, seed=args.seed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
