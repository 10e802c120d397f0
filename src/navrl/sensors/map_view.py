"""An observation entry that is a map's crop around each robot: any :class:`~navrl.core.parts.Map` with one.

The sensor knows maps only through the core's protocol (``env.maps[name].crop(env, rows)`` and
``crop_space(env)``, the ``gym.Space`` of that crop); it never imports ``navrl.mapping`` (the layer
above it). The 2D traversability grid and a 3D voxel map are observed
the same way. The map is read when the observation is built, after the step's map update.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Map, Sensor


class MapCropSensor(Sensor):
    """Dict entry ``key`` (default: the map's name): ``env.maps[map_name].crop(env, rows)``."""

    def __init__(self, map_name: str = "map", key: str | None = None) -> None:
        self.map_name = map_name
        self.key = map_name if key is None else key

    def _map(self, env: ComposedEnv) -> Map:
        maps = getattr(env, "maps", {})
        if self.map_name not in maps:
            raise ValueError(f"MapCropSensor.map_name {self.map_name!r} names no map of the env; it has {sorted(maps)}")
        return maps[self.map_name]

    def space(self, env: ComposedEnv) -> gym.Space[Any]:
        return self._map(env).crop_space(env)

    def read(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[Any]:
        return self._map(env).crop(env, rows)
