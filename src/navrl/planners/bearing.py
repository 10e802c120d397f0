"""Scripted reference policies: bearing-only driving and uniform random actions.

Both know only what zero-range sensing gives (the angle to the goal); they are the "scripted
policy" of ``navrl demo`` and the floor every learned agent must clear.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.robots.grid_yaw import FORWARD, LEFT, RIGHT


def _state(obs: Any) -> NDArray[np.float32]:
    return obs["state"] if isinstance(obs, dict) else np.asarray(obs)


class BearingOnly:
    """Turn toward the goal while the angle to it exceeds half a turn step, else drive forward.

    Knows: the angle to the goal (observation column 2). Ignores the terrain entirely.
    """

    name = "bearing-only"

    def __init__(self, turn_step_deg: float = 15.0) -> None:
        self.threshold = math.radians(turn_step_deg) / 2

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        bearing = _state(obs)[..., 2]
        return np.where(bearing > self.threshold, LEFT, np.where(bearing < -self.threshold, RIGHT, FORWARD))


class RandomPolicy:
    """Uniformly random actions from its own seeded generator. Knows nothing."""

    name = "random"

    def __init__(self, n_actions: int = 3, seed: int = 0) -> None:
        self.n_actions = n_actions
        self.rng = np.random.default_rng(seed)

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        n = len(_state(obs)) if np.ndim(_state(obs)) > 1 else 1
        return self.rng.integers(self.n_actions, size=n)
