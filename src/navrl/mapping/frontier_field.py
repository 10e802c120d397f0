"""The distance to the nearest frontier on each robot's own 2D map, as an observation (issue 16).

:class:`FrontierField` is a :class:`~navrl.core.parts.Map` over an
:class:`~navrl.mapping.occupancy2d.OccupancyGrid2D`: after every map update it runs one multi-source
search per robot (:func:`~navrl.mapping.frontiers.frontier_distances`: path length in cells from
every cell to the nearest frontier, over traversable cells, the moves of the frontier explorer's
search) and is observed, like the map, as a crop centred on the robot (heading-up by default):
``Box(0, 1, (1, C, C), float32)``, ``min(d / scale_cells, 1)``, 1 where no frontier is reachable
and on unknown and obstacle cells, interpolated bilinearly between cell centres (a nearest-cell crop
hardly changes when the robot turns by one 0.25 rad step, and the field near it is what a follower
steers by). It is derived from the robot's own map only (nothing of the world): the same knowledge
as the map crop, in the form a path follower needs, since the field falls along a shortest path to
the nearest frontier (what the frontier explorer follows).

The map it reads must come before it in the recipe's maps (maps update in order).
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Map
from navrl.core.kernels import batch_kernel
from navrl.mapping.frontiers import frontier_distances
from navrl.mapping.occupancy2d import OccupancyGrid2D


@nb.njit(cache=True)
def _value(dist: NDArray[np.int32], i: int, mx: int, my: int, scale: float) -> float:
    if mx < 0 or my < 0 or mx >= dist.shape[2] or my >= dist.shape[1] or dist[i, my, mx] < 0:
        return 1.0
    return min(dist[i, my, mx] / scale, 1.0)


@batch_kernel("rows", min_parallel=16)
def crop_field(
    dist: NDArray[np.int32],
    x0: float,
    y0: float,
    cell: float,
    pose: NDArray[np.float64],
    rows: NDArray[np.int64],
    north_up: bool,
    scale: float,
    out: NDArray[np.float32],
) -> None:
    """``out[k, 0]`` (C, C): ``min(d / scale, 1)`` of ``dist[rows[k]]`` (1 where d < 0 or outside the map) at
    the points :func:`~navrl.mapping.occupancy2d.crop_maps` samples (row 0 ahead, column 0 left, one cell
    apart), bilinearly interpolated between cell centres: the crop moves smoothly with the pose, so a turn
    of a fraction of a cell's angle still shows."""
    size = out.shape[2]
    half = size // 2
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        if north_up:
            c, s = 0.0, 1.0
        else:
            c, s = math.cos(pose[i, 2]), math.sin(pose[i, 2])
        px, py = (pose[i, 0] - x0) / cell - 0.5, (pose[i, 1] - y0) / cell - 0.5  # in cell-centre coordinates
        for r in range(size):
            ahead = half - r
            for q in range(size):
                left = half - q
                u, v = px + ahead * c - left * s, py + ahead * s + left * c
                mx, my = math.floor(u), math.floor(v)
                fx, fy = u - mx, v - my
                top = (1 - fx) * _value(dist, i, mx, my, scale) + fx * _value(dist, i, mx + 1, my, scale)
                bottom = (1 - fx) * _value(dist, i, mx, my + 1, scale) + fx * _value(dist, i, mx + 1, my + 1, scale)
                out[k, 0, r, q] = (1 - fy) * top + fy * bottom


class FrontierField(Map):
    """Distance to the nearest frontier of ``grid`` per robot and cell, observed as a crop (module docstring)."""

    def __init__(self, grid: OccupancyGrid2D, scale_cells: float = 64.0, name: str = "frontier") -> None:
        if not isinstance(scale_cells, int | float) or isinstance(scale_cells, bool) or not scale_cells > 0:
            raise ValueError(f"FrontierField.scale_cells must be a number > 0; got {scale_cells!r}")
        self.grid, self.scale_cells, self.name = grid, float(scale_cells), name
        self.distance = np.zeros((0, 0, 0), np.int32)
        """(N, Hm, Wm) path length [cells] to the nearest frontier of each robot's map, -1 where none is reachable."""
        self._all = np.zeros(0, np.int64)

    def bind(self, env: ComposedEnv) -> None:
        self.distance = np.full((env.num_envs, *self.grid.shape), -1, np.int32)
        self._all = np.arange(env.num_envs, dtype=np.int64)

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        rows = np.asarray(rows, np.int64)
        if rows.size:
            frontier_distances(self.grid.grid, rows, self.distance)

    def update(self, env: ComposedEnv) -> None:
        frontier_distances(self.grid.grid, self._all, self.distance)

    def known(self, env: ComposedEnv) -> NDArray[np.float64]:
        return self.grid.known(env)

    def crop_space(self, env: ComposedEnv) -> gym.spaces.Box:
        c = self.grid.config.crop_size
        return gym.spaces.Box(0, 1, (1, c, c), np.float32)

    def crop(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.float32]:
        sel = self._all if rows is None else np.asarray(rows, np.int64)
        c = self.grid.config.crop_size
        out = np.empty((len(sel), 1, c, c), np.float32)
        pose = np.ascontiguousarray(env.state.pose, np.float64)
        g = self.grid
        crop_field(self.distance, *g.origin_m, g.config.cell_m, pose, sel, g.config.north_up, self.scale_cells, out)
        return out

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``{name}_distance`` (N, Hm, Wm) int32: the field (from the robot's own map, not privileged)."""
        return {f"{self.name}_distance": self.distance}
