"""Partially observed variants of classic-control tasks, for testing recurrent agents.

``gymnasium.make("CartPole-v1")`` observes (cart position, cart velocity, pole angle, pole angular
velocity); :class:`KeepObservationEntries` with ``keep=(0, 2)`` hides both velocities, so a policy
must infer them from the history: a feed-forward agent sees one frame and cannot.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class KeepObservationEntries(gym.ObservationWrapper):
    """Observe only the entries ``keep`` of a 1-D ``Box`` observation."""

    def __init__(self, env: gym.Env, keep: Sequence[int]) -> None:
        super().__init__(env)
        space = env.observation_space
        if not isinstance(space, spaces.Box) or len(space.shape) != 1:
            raise ValueError(f"KeepObservationEntries needs a 1-D Box observation space; got {space}")
        keep = [int(i) for i in keep]
        if not keep or len(set(keep)) != len(keep) or not all(0 <= i < space.shape[0] for i in keep):
            raise ValueError(f"keep must list distinct entries in [0, {space.shape[0]}); got {keep}")
        self.keep = np.asarray(keep)
        self.observation_space = spaces.Box(space.low[self.keep], space.high[self.keep], dtype=space.dtype)

    def observation(self, observation: Any) -> Any:
        return observation[self.keep]


def cartpole_without_velocities(**kwargs: Any) -> gym.Env:
    """CartPole-v1 observing only cart position and pole angle."""
    return KeepObservationEntries(gym.make("CartPole-v1", **kwargs), keep=(0, 2))
