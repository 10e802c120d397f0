"""World sources of the composed env (:mod:`navrl.core.composed`): which world each robot drives on.

:class:`TerrainWorlds` shares a :class:`~navrl.worlds.pool.WorldPool` of heightmaps among the
batch (robots point into it); :class:`OccupancyWorlds` gives every robot its own occupancy grid,
generated from a world id. Both draw a row's world from that row's generator only.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, WorldSource
from navrl.worlds.generators import TerrainConfig
from navrl.worlds.occupancy import OccupancyStack, OccupancyWorldConfig, disc_clearance, obstacle_cells, rasterize
from navrl.worlds.pool import WorldPool, WorldPoolConfig
from navrl.worlds.terrain import Terrain

OCCUPANCY_WORLD_IDS = 2**31
"""Training occupancy worlds are drawn from ids [0, 2^31) of the config's world seed."""


class TerrainWorlds(WorldSource):
    """A pool of terrain worlds shared by the batch; ``scale`` (N,) scales each robot's heights (1 = real map)."""

    def __init__(self, terrain: TerrainConfig, pool: WorldPoolConfig, max_episode_steps: int) -> None:
        self.pool = WorldPool(terrain, pool, max_episode_steps)
        x0, y0 = self.pool.origin
        self.bounds_m = (x0, y0, x0 + self.pool.size_m, y0 + self.pool.size_m)
        self.scale = np.ones(0)

    def bind(self, env: ComposedEnv) -> None:
        self.scale = np.ones(env.num_envs)

    def acquire(self, env: ComposedEnv, rows: NDArray[np.int64], opts: dict[str, NDArray[Any]]) -> None:
        """Row i draws a pool slot (always, so its draws do not depend on the options), then takes
        that slot's world at the current batch step, or the world named by ``opts["world"]``."""
        for i in rows:
            slot = int(env.row_rng(int(i)).integers(self.pool.config.size))
            if "world" in opts:
                env.world[i] = self.pool.acquire_world(int(opts["world"][i]), np.delete(env.world, i))
            else:
                env.world[i] = self.pool.acquire_slot(slot, env.step_count)

    def world_id(self, env: ComposedEnv, row: int) -> int:
        return self.pool.world_id_at(int(env.world[row]))

    def terrain(self, env: ComposedEnv, row: int) -> Terrain:
        """The (unscaled) terrain robot ``row`` drives on (privileged)."""
        return self.pool.terrain(int(env.world[row]))

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``world`` (N,) index into ``heights``; ``world_id`` (N,) ids (stable keys for caching plans);
        ``heights`` (P, H, W) the pool's heightmaps; ``cell_m``; ``origin`` (x0, y0); ``map_size_m``."""
        p = self.pool
        return {
            "world": env.world,
            "world_id": p._world_of[env.world],
            "heights": p.stack,
            "cell_m": p.cell_m,
            "origin": p.origin,
            "map_size_m": p.size_m,
        }


class OccupancyWorlds(WorldSource):
    """One occupancy grid per robot, world ``k`` of the config drawn from its id (:mod:`navrl.worlds.occupancy`).

    ``env.world`` is the row itself (grid ``grids[i]`` is robot i's); ``world_id`` holds the ids.
    """

    def __init__(self, config: OccupancyWorldConfig, keep_clear: tuple[float, float]) -> None:
        self.config = config
        self.keep_clear = keep_clear
        self.bounds_m = config.bounds_m
        self.grids = np.zeros((0, *config.shape), np.uint8)
        """Occupancy grid of every robot's world, ``grids[i, iy, ix]`` (1 = obstacle)."""
        self.obstacles = np.zeros((0, config.obstacles, 4), np.int64)
        """Obstacle rectangles of every robot's world in cells: ix0, iy0, ix1, iy1 (end exclusive)."""
        self.world_ids = np.zeros(0, np.int64)
        self._rows = np.zeros(0, np.int64)

    def bind(self, env: ComposedEnv) -> None:
        n = env.num_envs
        self.grids = np.zeros((n, *self.config.shape), np.uint8)
        self.obstacles = np.zeros((n, self.config.obstacles, 4), np.int64)
        self.world_ids = np.zeros(n, np.int64)
        self._rows = np.arange(n, dtype=np.int64)
        env.world[:] = self._rows

    def acquire(self, env: ComposedEnv, rows: NDArray[np.int64], opts: dict[str, NDArray[Any]]) -> None:
        """Row i draws a world id (unless given) and rasterises that world's obstacles into its grid."""
        for i in rows.tolist():
            wid = int(opts["world"][i]) if "world" in opts else int(env.row_rng(i).integers(OCCUPANCY_WORLD_IDS))
            self.world_ids[i] = wid
            self.obstacles[i] = obstacle_cells(self.config, wid, self.keep_clear)
        rasterize(self.grids, rows, self.obstacles[rows])

    def world_id(self, env: ComposedEnv, row: int) -> int:
        return int(self.world_ids[row])

    @property
    def occupancy(self) -> OccupancyStack:
        """Every robot's grid and the grid geometry, the first arguments of the grid kernels (``*occupancy``)."""
        x0, y0 = self.config.origin
        return OccupancyStack(self.grids, float(x0), float(y0), float(self.config.resolution_m))

    def free(
        self, grid_rows: NDArray[np.int64], x: NDArray[np.float64], y: NDArray[np.float64], radius: float
    ) -> NDArray[np.bool_]:
        """Whether discs of ``radius`` at (x, y) on grids ``grid_rows`` touch no obstacle."""
        out = np.empty(len(x), np.bool_)
        disc_clearance(*self.occupancy, grid_rows, np.ascontiguousarray(x), np.ascontiguousarray(y), radius, out)
        return out

    def collides(self, env: ComposedEnv, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_]:
        return ~self.free(self._rows, x, y, env.robot.radius_m)

    def nearest_obstacle(self, rows: NDArray[np.int64], pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """Distance [m] from each robot of ``rows`` to its nearest obstacle rectangle (inf without any)."""
        if self.obstacles.shape[1] == 0:
            return np.full(len(rows), np.inf)
        w = self.config
        rect = self.obstacles[rows] * w.resolution_m  # (m, K, 4) in metres from the origin
        px = (pose[:, 0] - w.origin[0])[:, None]
        py = (pose[:, 1] - w.origin[1])[:, None]
        dx = np.maximum(np.maximum(rect[..., 0] - px, 0.0), px - rect[..., 2])
        dy = np.maximum(np.maximum(rect[..., 1] - py, 0.0), py - rect[..., 3])
        return np.sqrt((dx * dx + dy * dy).min(axis=1))

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``bounds_m``; privileged (a planner that reads them says so): ``grids`` (N, H, W), ``resolution_m``."""
        return {"bounds_m": self.bounds_m, "grids": self.grids, "resolution_m": self.config.resolution_m}
