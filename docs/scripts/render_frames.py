"""Render one frame of every registered env into ``docs/assets/frames/<Name>-v0.png`` (the env pages show them).

Regenerate with ``python docs/scripts/render_frames.py`` (about two minutes: each env compiles its
kernels once). Each frame is ``render()`` of the env seeded 0 after 40 seeded random actions.
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import navrl

OUT = Path(__file__).resolve().parents[1] / "assets" / "frames"
STEPS = 40


def render(env_id: str, out: Path = OUT) -> Path:
    """Save ``env_id``'s frame after ``STEPS`` random actions (seeded) and return its path."""
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(STEPS):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    frame = np.asarray(env.render())
    env.close()
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{env_id.split('/')[-1]}.png"
    tmp = path.with_suffix(".tmp.png")
    plt.imsave(tmp, frame)
    tmp.replace(path)  # atomic: a page never shows half a PNG
    return path


if __name__ == "__main__":
    for env_id in sys.argv[1:] or navrl.ENV_IDS:
        print(render(env_id))
