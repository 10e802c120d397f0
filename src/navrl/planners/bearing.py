"""Scripted reference policies: bearing-only driving and uniform random actions.

Both know only what zero-range sensing gives (the angle to the goal); they are the "scripted
policy" of ``navrl demo`` and the floor every learned agent must clear.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.planners.reads import Reads, fields_of, observed
from navrl.robots.grid_yaw import FORWARD, LEFT, RIGHT


def _state(obs: Any) -> NDArray[np.float32]:
    return obs["state"] if isinstance(obs, dict) else np.asarray(obs)


class BearingOnly:
    """Turn toward the goal while the angle to it exceeds half a turn step, else drive forward.

    Knows: the angle to the goal (the observation's ``goal_bearing`` field, located through
    ``info["observation_fields"]``; without env info, RoughTerrain's column 2). Ignores the terrain.
    """

    name = "bearing-only"
    reads = (Reads("navrl/RoughTerrain-v0", obs=("goal_bearing",)),)
    privileged = False

    def __init__(self, turn_step_deg: float = 15.0) -> None:
        self.threshold = math.radians(turn_step_deg) / 2

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        bearing = observed(obs, fields_of(info), "goal_bearing", type(self).__name__)[..., 0]
        return np.where(bearing > self.threshold, LEFT, np.where(bearing < -self.threshold, RIGHT, FORWARD))


class RandomPolicy:
    """Uniformly random actions from its own seeded generator. Knows nothing."""

    name = "random"
    reads = (Reads("navrl/RoughTerrain-v0"),)
    """Nothing but the number of rows."""
    privileged = False

    def __init__(self, n_actions: int = 3, seed: int = 0) -> None:
        self.n_actions = n_actions
        self.rng = np.random.default_rng(seed)

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        n = len(_state(obs)) if np.ndim(_state(obs)) > 1 else 1
        return self.rng.integers(self.n_actions, size=n)
