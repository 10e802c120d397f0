"""World sources of the composed env (:mod:`navrl.core.composed`): which world each robot drives on.

:class:`TerrainWorlds` shares a :class:`~navrl.worlds.pool.WorldPool` of heightmaps among the
batch (robots point into it); :class:`OccupancyWorlds` gives every robot its own occupancy grid,
generated from a world id; :class:`FloorPlanWorlds` serves office floor plans (named scenes and
procedural ones) from a bounded cache shared by the batch. All draw a row's world from that row's
generator only.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, WorldSource
from navrl.core.config import check_memory, check_range
from navrl.worlds.floorplan import (
    WALL,
    FloorPlan,
    FloorPlanStack,
    disc_free,
    map_factor,
    open_floor_distance,
    reachable_cells,
)
from navrl.worlds.floorplan_scenes import CEILING_M, CELL_M, FloorPlanConfig, generate_floorplan, scene
from navrl.worlds.generators import TerrainConfig
from navrl.worlds.occupancy import (
    OccupancyStack,
    OccupancyWorldConfig,
    check_obstacles_fit,
    disc_clearance,
    nearest_rectangle,
    obstacle_cells,
    rasterize,
)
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
        check_obstacles_fit(config, keep_clear, type(config).__name__)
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
        ny, nx = self.config.shape
        check_memory(
            f"num_envs={n} and OccupancyWorldConfig.bounds_m={self.config.bounds_m!r}, "
            f"resolution_m={self.config.resolution_m!r} ({ny} x {nx} cells)",
            n * ny * nx,
            "one occupancy grid per robot",
        )
        self.grids = np.zeros((n, ny, nx), np.uint8)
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
        out = np.empty(len(rows))
        nearest_rectangle(self.obstacles, rows, pose, float(w.resolution_m), *map(float, w.origin), out)
        return out

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``bounds_m``; privileged (a planner that reads them says so): ``grids`` (N, H, W), ``resolution_m``."""
        return {"bounds_m": self.bounds_m, "grids": self.grids, "resolution_m": self.config.resolution_m}


class FloorPlanWorlds(WorldSource):
    """Office floor plans (seed 001, :mod:`navrl.worlds.floorplan`) shared by the batch: named scenes, then generated.

    World ids: ``0 .. S-1`` are ``scenes`` in order, id ``S + k`` is
    ``generate_floorplan(procedural, k)``. A new episode draws an id uniformly from
    ``[0, S + procedural_worlds)`` with its row's generator, always (so the draws do not depend on
    the options); the reset option ``world`` names any id instead (ids >= S need ``procedural``).

    Storage: every plan is padded with wall to one (H, W) that holds the largest scene and
    ``procedural.max_size_m``; all plans have their origin at (0, 0), so ``bounds_m`` is that extent,
    one frame for every row (maps, spawners and the camera see the same grid). Scenes keep slots
    0 .. S-1; procedural plans live in at most ``pool_size`` more slots, generated on first use and
    reused least recently used first (a slot a row still flies in is never reused; when all are,
    acquiring another world raises ``RuntimeError``). ``env.world[i]`` is robot i's slot.

    Collision (:meth:`collides`): the drone's disc of ``radius_m`` touches a cell at least
    ``flight_height_m`` tall or leaves the plan. :meth:`reachable` is the coverage ground truth of a
    row's world (:func:`~navrl.worlds.floorplan.reachable_cells` on the padded plan, ``map_cell_m``
    cells, the largest flyable region), computed once per slot fill.
    """

    def __init__(
        self,
        scenes: Sequence[str] = ("A", "D"),
        procedural: FloorPlanConfig | None = None,
        procedural_worlds: int = 0,
        *,
        flight_height_m: float = 1.8,
        radius_m: float = 0.3,
        height_tol_m: float = 0.2,
        map_cell_m: float = 0.4,
        pool_size: int = 64,
    ) -> None:
        name = type(self).__name__
        plans = [scene(s) for s in scenes]
        for field, value, low in (("procedural_worlds", procedural_worlds, 0), ("pool_size", pool_size, 1)):
            if not isinstance(value, int) or isinstance(value, bool) or value < low:
                raise ValueError(f"{name}.{field} must be an integer >= {low}; got {value!r}")
        if procedural is not None and not isinstance(procedural, FloorPlanConfig):
            raise ValueError(f"{name}.procedural must be a FloorPlanConfig or None; got {procedural!r}")
        if procedural_worlds and procedural is None:
            raise ValueError(f"{name}.procedural_worlds needs a procedural config; got {procedural_worlds}")
        if not plans and not procedural_worlds:
            raise ValueError(f"{name} serves no world: give scenes or procedural_worlds > 0")
        check_range(f"{name}.flight_height_m", flight_height_m, 0.0, CEILING_M, low_open=True, high_open=True)
        check_range(f"{name}.radius_m", radius_m, 0.0, 2.0, low_open=True)
        check_range(f"{name}.height_tol_m", height_tol_m, 0.0, 0.5 * CEILING_M, high_open=True)
        side = procedural.max_cells if procedural is not None else 0
        ny, nx = max([side, *(p.shape[0] for p in plans)]), max([side, *(p.shape[1] for p in plans)])
        map_factor(CELL_M, (ny, nx), map_cell_m, f"{name}.map_cell_m")
        self.scenes = tuple(scenes)
        self.procedural = procedural
        self.world_count = len(plans) + procedural_worlds
        """Ids new episodes draw from: [0, world_count)."""
        self.flight_height_m, self.radius_m, self.height_tol_m = flight_height_m, radius_m, height_tol_m
        self.map_cell_m, self.pool_size = map_cell_m, pool_size
        self.shape = (ny, nx)
        """(H, W) render cells of every stored plan."""
        self.bounds_m = (0.0, 0.0, round(nx * CELL_M, 9), round(ny * CELL_M, 9))
        slots = max(len(plans), 1)
        self._heights = np.full((slots, ny, nx), CEILING_M, np.float32)
        self._labels = np.full((slots, ny, nx), WALL, np.uint8)
        self._open = np.zeros((slots, ny, nx), np.uint8)
        self._ids = np.full(slots, -1, np.int64)
        self._layouts: list[tuple[Any, ...] | None] = [None] * slots
        """Name, rooms, room kinds, doors and door rooms of every slot's plan (its cells live in the stack)."""
        self._reach: list[NDArray[np.bool_] | None] = [None] * slots
        self._cache: OrderedDict[int, int] = OrderedDict()
        """Procedural world id -> slot, least recently used first."""
        self._world = np.zeros(0, np.int64)
        for k, plan in enumerate(plans):
            self._store(k, k, plan)

    def bind(self, env: ComposedEnv) -> None:
        self._world = env.world  # the env's array (written in place), so reachable(row) knows each row's slot

    # ------------------------------------------------------------------ storage
    def _store(self, slot: int, world_id: int, plan: FloorPlan) -> None:
        ny, nx = plan.shape
        self._heights[slot] = CEILING_M
        self._labels[slot] = WALL
        self._heights[slot, :ny, :nx] = plan.heights
        self._labels[slot, :ny, :nx] = plan.labels
        self._open[slot] = open_floor_distance(self._heights[slot])
        self._ids[slot] = world_id
        self._layouts[slot] = (plan.name, plan.rooms, plan.room_kinds, plan.doors, plan.door_rooms)
        self._reach[slot] = None

    def _slot_for(self, world_id: int, busy: set[int]) -> int:
        s = len(self.scenes)
        if world_id < s:
            return world_id
        if self.procedural is None:
            raise ValueError(
                f"reset option 'world': id {world_id} names no world; FloorPlanWorlds serves ids 0..{s - 1} "
                f"(scenes {', '.join(self.scenes)}) and has no procedural config"
            )
        slot = self._cache.get(world_id)
        if slot is not None:
            self._cache.move_to_end(world_id)
            return slot
        if len(self._cache) < self.pool_size:
            slot = s + len(self._cache)
            if slot >= len(self._ids):
                self._grow(min(max(2 * len(self._ids), slot + 1), s + self.pool_size))
        else:
            free = [k for k in self._cache.values() if k not in busy]
            if not free:
                raise RuntimeError(
                    f"FloorPlanWorlds.pool_size ({self.pool_size}) is too small: every procedural slot holds "
                    f"a world some row flies in; raise it to at least the number of distinct worlds in use"
                )
            slot = free[0]
            del self._cache[int(self._ids[slot])]
        self._store(slot, world_id, generate_floorplan(self.procedural, world_id - s))
        self._cache[world_id] = slot
        return slot

    def _grow(self, slots: int) -> None:
        extra = slots - len(self._ids)
        ny, nx = self.shape
        self._heights = np.concatenate([self._heights, np.full((extra, ny, nx), CEILING_M, np.float32)])
        self._labels = np.concatenate([self._labels, np.full((extra, ny, nx), WALL, np.uint8)])
        self._open = np.concatenate([self._open, np.zeros((extra, ny, nx), np.uint8)])
        self._ids = np.concatenate([self._ids, np.full(extra, -1, np.int64)])
        self._layouts += [None] * extra
        self._reach += [None] * extra

    # ------------------------------------------------------------------ the WorldSource part
    def acquire(self, env: ComposedEnv, rows: NDArray[np.int64], opts: dict[str, NDArray[Any]]) -> None:
        """Row i draws an id (always), then takes that world or the one ``opts["world"]`` names."""
        others = np.ones(env.num_envs, np.bool_)
        others[rows] = False
        busy = set(env.world[others].tolist())
        for i in rows.tolist():
            draw = int(env.row_rng(i).integers(self.world_count))
            slot = self._slot_for(int(opts["world"][i]) if "world" in opts else draw, busy)
            env.world[i] = slot
            busy.add(slot)

    def world_id(self, env: ComposedEnv, row: int) -> int:
        return int(self._ids[env.world[row]])

    @property
    def stack(self) -> FloorPlanStack:
        """Every stored plan and the grid, the first arguments of the floor-plan and camera kernels (``*stack``).

        The arrays are replaced when the cache grows: read this property at each use."""
        return FloorPlanStack(self._heights, self._labels, 0.0, 0.0, CELL_M, CEILING_M)

    @property
    def open_floor(self) -> NDArray[np.uint8]:
        """(P, H, W) :func:`~navrl.worlds.floorplan.open_floor_distance` of every stored plan, slot by slot like
        :attr:`stack` (the depth camera strides over open floor with it); replaced when the cache grows."""
        return self._open

    def free(self, world: NDArray[np.int64], x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Whether drones at (x, y) on slots ``world`` are clear at flight height (one slot per point)."""
        out = np.empty(len(x), np.bool_)
        xs, ys = np.ascontiguousarray(x, np.float64), np.ascontiguousarray(y, np.float64)
        disc_free(*self.stack, np.ascontiguousarray(world, np.int64), xs, ys, self.radius_m, self.flight_height_m, out)
        return out

    def collides(self, env: ComposedEnv, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_]:
        return ~self.free(env.world, x, y)

    def plan(self, env: ComposedEnv, row: int) -> FloorPlan:
        """The plan robot ``row`` flies in, padded to the common shape, with its rooms and doors (privileged;
        its arrays are views of the stack)."""
        slot = int(env.world[row])
        layout = self._layouts[slot]
        if layout is None:
            raise RuntimeError(f"row {row} has no world yet (reset the env first)")
        name, rooms, kinds, doors, door_rooms = layout
        return FloorPlan(
            name, self._heights[slot], self._labels[slot], CELL_M, (0.0, 0.0), CEILING_M,
            rooms=rooms, room_kinds=kinds, doors=doors, door_rooms=door_rooms,
        )  # fmt: skip

    def reachable(self, row: int) -> NDArray[np.bool_]:
        """Coverage ground truth of row ``row``'s world: bool (H / k, W / k) on the ``map_cell_m`` grid of ``bounds_m``
        (cached per slot)."""
        slot = int(self._world[row])
        truth = self._reach[slot]
        if truth is None:
            padded = FloorPlan(str(self._ids[slot]), self._heights[slot], self._labels[slot], CELL_M)
            truth = reachable_cells(
                padded, self.map_cell_m, self.flight_height_m, self.radius_m, None, self.height_tol_m
            )
            self._reach[slot] = truth
        return truth

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``bounds_m``; privileged (a planner that reads them says so): ``world`` (N,) slot of every row in
        ``heights`` (P, H, W) [m] and ``labels`` (P, H, W); ``world_id`` (N,); ``cell_m``; ``origin`` (x0, y0);
        ``ceiling_m``; ``flight_height_m`` and ``radius_m`` of the collision test."""
        return {
            "bounds_m": self.bounds_m,
            "world": env.world,
            "world_id": self._ids[env.world],
            "heights": self._heights,
            "labels": self._labels,
            "cell_m": CELL_M,
            "origin": (0.0, 0.0),
            "ceiling_m": CEILING_M,
            "flight_height_m": self.flight_height_m,
            "radius_m": self.radius_m,
        }
