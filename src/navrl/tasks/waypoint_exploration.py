"""Seed 004's global exploration (§3.5): waypoint worlds, the naive navigator, the map along a leg, its terms.

A global planner gives a waypoint offset (dx, dy); a **navigator** flies the leg to it in navigation
steps, and the voxel map (:mod:`navrl.mapping.voxel3d`) is updated at every one of them.

- :class:`WaypointWorlds`: seed 004's toy mazes and office (:mod:`navrl.worlds.waypoint_scenes`) as
  2.5D plans with their ground truth: ``blocked`` render cells at flight height (what the drone's
  disc may not touch) and the map's voxels that hold anything (:meth:`WaypointWorlds.occupied_voxels`).
- :class:`NaiveNavigator` (the seed code's ``_move_by_delta_position``): a straight line in
  :data:`STEP_M` = 0.1 m steps, ``floor(|d| / 0.1)`` of them (the remainder is not flown, as in the
  code); the first step whose position the drone's disc cannot occupy is not taken: the drone stops
  at the previous one and the leg is a collision (the code's ``success = False``, reward -10, done).
  The drone looks along the leg (the code estimates the orientation from the motion).
- :class:`WaypointVoxelMap`: a :class:`~navrl.mapping.voxel3d.VoxelMap3D` that integrates every
  navigation step of the robot's last leg (visited, then visibility), after giving the map the ground
  truth's occupied voxels as obstacle detections (``threshold_obstacle`` of them): all at reset
  (``obstacles="all"``, the code's ``reset(..., detected_obstacles=obstacles)``) or those within
  ``vision_range_m`` + one voxel diagonal of the leg before it is flown (``"near"``, §3.5.1: "obstacle
  information about the immediate surrounding of the UAV, as it moved around, was provided directly"):
  every wall that can block a sight line of the leg is known, so visibility is exact against the true
  world. ``known`` is the *seen* volume (visible voxels x voxel volume): the seed counts "unknown cells
  that become detected".
- Kernels (numba): :mod:`navrl.tasks.waypoint_kernels` (the navigator's disc test; every step of every leg
  integrated in one call; the true obstacles near a leg).
- :class:`LegMonitor` writes the leg into the task state: ``collided`` and ``nav_steps`` (an extra
  attribute of :class:`~navrl.core.terms.TaskState` the terms below read).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Monitor, Opts, Robot, Spawner, WorldSource, rejection_sample
from navrl.core.config import check_choice, check_nested, check_range
from navrl.core.terms import TaskState
from navrl.mapping.voxel3d import VoxelMap3D, VoxelMapConfig
from navrl.tasks.waypoint_kernels import STEP_M, discs_free, fly_legs, integrate_legs, reveal_near
from navrl.worlds.floorplan import WALL, FloorPlan, FloorPlanStack
from navrl.worlds.waypoint_scenes import (
    TOY_MAZES,
    TOY_MAZES_TRAIN,
    MazeConfig,
    generate_maze,
    toy_maze,
    toy_maze_starts,
    viktoria_office,
)

FAMILIES = ("maze", "office")
MAX_GENERATED = 2000


@dataclass(frozen=True)
class WaypointWorldConfig:
    """Which worlds episodes fly in: toy mazes and generated mazes (``family="maze"``), or office variants."""

    family: str = "maze"
    """'maze' (seed 004's toy maps, 61 x 61 cells of 1 m) or 'office' (its *Viktoria* room)."""
    toy_mazes: tuple[str, ...] = TOY_MAZES_TRAIN
    """Toy layouts, world ids 0 .. T-1 in this order (:data:`~navrl.worlds.waypoint_scenes.TOY_MAZES`)."""
    generated_mazes: int = 0
    """Generated mazes (ids T .. T + G - 1: ``generate_maze(maze, k)``), in [0, 2000]."""
    maze: MazeConfig = field(default_factory=MazeConfig)
    """Grid, walls and seed of the generated mazes (the toy layouts use its cells and ceiling)."""
    office_variants: tuple[int, ...] = (0,)
    """Office variants, world ids 0 .. V-1 in this order (0: the fixed layout), for ``family="office"``."""
    start_clearance_m: float = 0.5
    """Drawn starts keep this clearance from anything at flight height [m], in [0, 5] (toy layouts with the
    code's start points use those)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.family", self.family, FAMILIES)
        check_nested(self)
        if not isinstance(self.toy_mazes, tuple) or not all(t in TOY_MAZES for t in self.toy_mazes):
            raise ValueError(f"{name}.toy_mazes must be a tuple of names from {TOY_MAZES}; got {self.toy_mazes!r}")
        g = self.generated_mazes
        if not isinstance(g, int) or isinstance(g, bool) or not 0 <= g <= MAX_GENERATED:
            raise ValueError(f"{name}.generated_mazes must be an integer in [0, {MAX_GENERATED}]; got {g!r}")
        v = self.office_variants
        if not isinstance(v, tuple) or not v or not all(isinstance(k, int) and k >= 0 for k in v):
            raise ValueError(f"{name}.office_variants must be a non-empty tuple of integers >= 0; got {v!r}")
        if self.family == "maze" and not self.toy_mazes and not g:
            raise ValueError(f"{name} serves no maze: give toy_mazes or generated_mazes > 0")
        check_range(f"{name}.start_clearance_m", self.start_clearance_m, 0.0, 5.0)

    @property
    def count(self) -> int:
        """World ids new episodes draw from: [0, count)."""
        return len(self.toy_mazes) + self.generated_mazes if self.family == "maze" else len(self.office_variants)


# ----------------------------------------------------------------------------- worlds
def _plan(c: WaypointWorldConfig, world_id: int) -> FloorPlan:
    if c.family == "office":
        return viktoria_office(c.office_variants[world_id])
    if world_id < len(c.toy_mazes):
        return toy_maze(c.toy_mazes[world_id], c.maze)
    return generate_maze(c.maze, world_id - len(c.toy_mazes))


class WaypointWorlds(WorldSource):
    """Seed 004's mazes or office rooms (one family per env), every world in its own slot (slot = world id).

    Plans of one family share shape and origin (the mazes: ``MazeConfig``'s grid; the office: one room), so
    ``bounds_m`` is one frame for every row. Mazes are built on first use. A new episode draws its id
    uniformly from ``[0, config.count)`` with its row's generator, always; the reset option ``world`` names
    any id. ``blocked[slot, iy, ix]``: the render cell's box reaches above ``flight_z_m - half_height_m``
    (cells outside the plan are walls); the drone's disc of ``radius_m`` must not touch one.
    """

    def __init__(self, config: WaypointWorldConfig, flight_z_m: float, radius_m: float, half_height_m: float) -> None:
        self.config, self.flight_z_m, self.radius_m, self.half_height_m = config, flight_z_m, radius_m, half_height_m
        first = _plan(config, 0)
        self.cell_m, self.origin_m, self.ceiling_m = first.cell_m, first.origin_m, first.ceiling_m
        self.bounds_m = first.bounds_m
        self.blocked = np.ones((config.count, *first.shape), np.bool_)
        self.heights = np.zeros((config.count, *first.shape), np.float32)
        self.labels = np.full((config.count, *first.shape), WALL, np.uint8)
        """(P, H, W) semantic classes of every slot (the RGB camera's materials)."""
        self._built = np.zeros(config.count, np.bool_)
        self._store(0, first)

    def _store(self, slot: int, plan: FloorPlan) -> None:
        if plan.shape != self.blocked.shape[1:] or plan.origin_m != self.origin_m:
            raise ValueError(f"world {slot} ({plan.name}) has another grid than world 0; one family shares one grid")
        self.heights[slot] = plan.heights
        self.labels[slot] = plan.labels
        self.blocked[slot] = plan.heights > self.flight_z_m - self.half_height_m
        self._built[slot] = True

    def acquire(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        for i in rows.tolist():
            draw = int(env.row_rng(i).integers(self.config.count))
            wid = int(opts["world"][i]) if "world" in opts else draw
            if wid >= self.config.count:
                raise ValueError(
                    f"reset option 'world': id {wid} names no world; this env serves 0..{self.config.count - 1}"
                )
            if not self._built[wid]:
                self._store(wid, _plan(self.config, wid))
            env.world[i] = wid

    def world_id(self, env: ComposedEnv, row: int) -> int:
        return int(env.world[row])

    @property
    def stack(self) -> FloorPlanStack:
        """Every slot's plan (``*stack`` of the floor-plan and camera kernels; unbuilt slots are empty)."""
        x0, y0 = self.origin_m
        return FloorPlanStack(self.heights, self.labels, float(x0), float(y0), self.cell_m, self.ceiling_m)

    def free(
        self, world: NDArray[np.int64], x: NDArray[np.float64], y: NDArray[np.float64], r: float
    ) -> NDArray[np.bool_]:
        """Whether discs of radius ``r`` at (x, y) on worlds ``world`` (one per point) touch nothing blocked."""
        out = np.empty(len(x), np.bool_)
        discs_free(self.blocked, self.origin_m[0], self.origin_m[1], self.cell_m, np.ascontiguousarray(world, np.int64),
                   np.ascontiguousarray(x, np.float64), np.ascontiguousarray(y, np.float64), float(r), out)  # fmt: skip
        return out

    def collides(self, env: ComposedEnv, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_]:
        return ~self.free(env.world, x, y, self.radius_m)

    def occupied_voxels(self, slot: int, vm: VoxelMapConfig, origin: NDArray[np.float64]) -> NDArray[np.float64]:
        """(P, 3) centres of the voxels of a map with config ``vm`` and origin ``origin`` that hold anything of
        world ``slot`` (a render cell of their footprint reaches into them, they reach below the floor or above
        the ceiling, or they lie outside the plan), only those 26-adjacent to a free voxel."""
        nz, ny, nx = vm.shape
        k = round(vm.cell_xy_m / self.cell_m)
        if abs(k * self.cell_m - vm.cell_xy_m) > 1e-9:
            raise ValueError(f"VoxelMapConfig.cell_xy_m must be a whole number of {self.cell_m} m render cells")
        kx, ky = (
            round((self.origin_m[0] - origin[0]) / self.cell_m),
            round((self.origin_m[1] - origin[1]) / self.cell_m),
        )
        tops = np.full((ny * k, nx * k), np.inf, np.float32)
        h = self.heights[slot]
        tops[ky : ky + h.shape[0], kx : kx + h.shape[1]] = h
        column = tops.reshape(ny, k, nx, k).max(axis=(1, 3))
        zb = origin[2] + np.arange(nz) * vm.cell_z_m
        occ = (column[None] > zb[:, None, None]) | (zb < 0.0)[:, None, None]
        occ |= (zb + vm.cell_z_m > self.ceiling_m + 1e-9)[:, None, None]
        free = np.pad(~occ, 1)
        near = np.zeros_like(occ)
        for dz in range(3):
            for dy in range(3):
                for dx in range(3):
                    near |= free[dz : dz + nz, dy : dy + ny, dx : dx + nx]
        iz, iy, ix = np.nonzero(occ & near)
        pts = np.stack([origin[0] + (ix + 0.5) * vm.cell_xy_m, origin[1] + (iy + 0.5) * vm.cell_xy_m,
                        origin[2] + (iz + 0.5) * vm.cell_z_m], axis=1)  # fmt: skip
        return np.ascontiguousarray(pts)

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``bounds_m``; privileged: ``world`` (N,), ``blocked`` (W, H, W) render cells, ``cell_m``, ``origin``."""
        return {"bounds_m": self.bounds_m, "world": env.world, "blocked": self.blocked, "cell_m": self.cell_m,
                "origin": self.origin_m}  # fmt: skip


class WaypointSpawner(Spawner):
    """Starts: the code's start points of a toy layout (one drawn uniformly), else uniform over the plan with
    the disc of ``start_clearance_m`` clear at flight height; heading uniform. ``start`` options are checked."""

    draws = 3

    def __init__(self, config: WaypointWorldConfig) -> None:
        self.config = config
        self._starts = [toy_maze_starts(t) for t in config.toy_mazes] if config.family == "maze" else []

    def place(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        if "start" in opts:
            env.pose[rows] = opts["start"][rows]
            env.check_on_map(rows, "start", env.pose[rows, :2])
            w: Any = env.worlds
            bad = ~w.free(env.world[rows], env.pose[rows, 0], env.pose[rows, 1], env.robot.radius_m)
            if bad.any():
                k = int(np.argmax(bad))
                raise ValueError(f"reset option start={env.pose[rows[k]].tolist()} of row {rows[k]} collides")
        else:
            rejection_sample(env, rows, self, opts)
        env.goal[rows] = env.pose[rows, :2]

    def propose(
        self, env: ComposedEnv, rows: NDArray[np.int64], u: NDArray[np.float64], opts: Opts
    ) -> tuple[NDArray[np.bool_], tuple[NDArray[Any], ...]]:
        x0, y0, x1, y1 = env.worlds.bounds_m
        xy = np.stack([x0 + (x1 - x0) * u[..., 0], y0 + (y1 - y0) * u[..., 1]], -1)
        for k, i in enumerate(rows.tolist()):
            wid = int(env.world[i])
            if wid < len(self._starts) and len(self._starts[wid]):
                s = self._starts[wid]
                xy[k] = s[np.minimum((u[k, :, 0] * len(s)).astype(np.int64), len(s) - 1)]
        w: Any = env.worlds
        clear = max(self.config.start_clearance_m, env.robot.radius_m)
        per = np.repeat(env.world[rows], u.shape[1])
        ok = w.free(per, xy[..., 0].ravel(), xy[..., 1].ravel(), clear).reshape(u.shape[:2])
        pose = np.concatenate([xy, (np.pi * (2.0 * u[..., 2] - 1.0))[..., None]], -1)
        return ok, (pose,)

    def accept(self, env: ComposedEnv, rows: NDArray[np.int64], values: tuple[NDArray[Any], ...]) -> None:
        env.pose[rows] = values[0]


# ----------------------------------------------------------------------------- the navigator
class NaiveNavigator(Robot):
    """The seed code's naive navigator (module docstring): ``Box(-max_offset_m, max_offset_m, (2,))`` offsets.

    After :meth:`step`, the leg of every row: ``leg_start`` (N, 2), ``leg_dir`` (N, 2) unit, ``leg_steps`` (N,)
    navigation steps flown, ``leg_hit`` (N,) whether it stopped before a collision.
    """

    def __init__(self, max_offset_m: float, flight_z_m: float, radius_m: float) -> None:
        self.max_offset_m, self.flight_z_m, self.radius_m = max_offset_m, flight_z_m, radius_m
        self.action_space = gym.spaces.Box(-max_offset_m, max_offset_m, (2,), np.float32)
        self.leg_start, self.leg_dir = np.zeros((0, 2)), np.zeros((0, 2))
        self.leg_steps, self.leg_hit = np.zeros(0, np.int64), np.zeros(0, np.bool_)

    def bind(self, env: ComposedEnv) -> None:
        n = env.num_envs
        self.leg_start, self.leg_dir = np.zeros((n, 2)), np.zeros((n, 2))
        self.leg_steps, self.leg_hit = np.zeros(n, np.int64), np.zeros(n, np.bool_)

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        env.state.z[rows] = self.flight_z_m
        env.state.roll[rows] = env.state.pitch[rows] = 0.0
        env.state.velocity[rows] = 0.0

    def legs(
        self, env: ComposedEnv, offsets: NDArray[np.floating]
    ) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.bool_]]:
        """(unit direction (N, 2), steps (N,), hit (N,)) of legs ``offsets`` (N, 2) from the current poses."""
        d = np.asarray(offsets, np.float64)
        if d.shape != (env.num_envs, 2) or not np.isfinite(d).all():
            raise ValueError(f"waypoint offsets must be finite with shape ({env.num_envs}, 2); got {d.shape}")
        length = np.hypot(d[:, 0], d[:, 1])
        n = np.floor(length / STEP_M + 1e-9).astype(np.int64)  # code: int(magnitude / step_length)
        u = np.where(length[:, None] > 0, d / np.maximum(length, 1e-12)[:, None], 0.0)
        w: Any = env.worlds
        steps, hit = np.empty(env.num_envs, np.int64), np.empty(env.num_envs, np.bool_)
        p = env.state.pose
        fly_legs(w.blocked, w.origin_m[0], w.origin_m[1], w.cell_m, env.world, np.ascontiguousarray(p[:, 0]),
                 np.ascontiguousarray(p[:, 1]), np.ascontiguousarray(u[:, 0]), np.ascontiguousarray(u[:, 1]), n,
                 self.radius_m, steps, hit)  # fmt: skip
        return u, steps, hit

    def would_collide(self, env: ComposedEnv, offsets: NDArray[np.floating]) -> NDArray[np.bool_]:
        """(N,) whether the leg to each offset (N, 2), clipped to the action box, would stop before a collision."""
        return self.legs(env, np.clip(offsets, -self.max_offset_m, self.max_offset_m))[2]

    def step(self, env: ComposedEnv, actions: NDArray[Any]) -> NDArray[np.bool_]:
        u, steps, hit = self.legs(env, actions)
        p = env.state.pose
        self.leg_start[:] = p[:, :2]
        self.leg_dir[:], self.leg_steps[:], self.leg_hit[:] = u, steps, hit
        p[:, :2] += (steps * STEP_M)[:, None] * u
        moved = steps > 0
        p[moved, 2] = np.arctan2(u[moved, 1], u[moved, 0])
        env.state.velocity[:] = actions
        return np.ones(env.num_envs, np.bool_)

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``max_offset_m``, ``flight_z_m``, ``radius_m``; privileged: ``waypoint_blocked(offsets) -> (N,)``
        (whether this navigator would stop before each waypoint: what the seed's random walk resamples on)."""
        return {"max_offset_m": self.max_offset_m, "flight_z_m": self.flight_z_m, "radius_m": self.radius_m,
                "waypoint_blocked": lambda offsets: self.would_collide(env, offsets)}  # fmt: skip


# ----------------------------------------------------------------------------- the map along a leg
class WaypointVoxelMap(VoxelMap3D):
    """The voxel map updated at every navigation step of the navigator's leg (module docstring)."""

    def __init__(self, config: VoxelMapConfig, obstacles: str = "near", name: str = "voxel_map") -> None:
        check_choice("WaypointVoxelMap.obstacles", obstacles, ("near", "all"))
        super().__init__(config, None, name)
        self.obstacles = obstacles
        self.reach_m = config.vision_range_m + math.sqrt(2 * config.cell_xy_m**2 + config.cell_z_m**2)
        self._truth = np.zeros((0, 3))
        """True occupied voxel centres of every world met so far: world w's at ``_first[w]``, ``_length[w]`` of them."""
        self._first, self._length, self._used = np.zeros(0, np.int64), np.zeros(0, np.int64), 0

    def _include(self, env: ComposedEnv, slots: NDArray[np.int64], origin: NDArray[np.float64]) -> None:
        """Append the true occupied voxels of worlds ``slots`` not yet held (a buffer doubled as it fills)."""
        w: Any = env.worlds
        if len(self._first) < len(w.blocked):
            self._first = np.concatenate([self._first, np.full(len(w.blocked) - len(self._first), -1, np.int64)])
            self._length = np.concatenate([self._length, np.zeros(len(w.blocked) - len(self._length), np.int64)])
        for s in np.unique(slots[self._first[slots] < 0]).tolist():
            pts = w.occupied_voxels(s, self.config, origin)
            while self._used + len(pts) > len(self._truth):
                self._truth = np.concatenate([self._truth, np.zeros((max(len(self._truth), len(pts)), 3))])
            self._truth[self._used : self._used + len(pts)] = pts
            self._first[s], self._length[s] = self._used, len(pts)
            self._used += len(pts)

    def _reveal(
        self, env: ComposedEnv, rows: NDArray[np.int64], a: NDArray[np.float64], b: NDArray[np.float64]
    ) -> None:
        """Obstacle detections (``threshold_obstacle`` each) of the true occupied voxels near segments
        ``a[i]`` -> ``b[i]`` (N, 2) of robots ``rows``."""
        if rows.size == 0:
            return
        w: Any = env.worlds
        world = np.ascontiguousarray(env.world, np.int64)
        self._include(env, world[rows], self.origin_m[rows[0]])
        c = self.config
        reach = np.inf if self.obstacles == "all" else self.reach_m
        reveal_near(self._truth, self._first, self._length, world, rows, np.ascontiguousarray(a, np.float64),
                    np.ascontiguousarray(b, np.float64), float(w.flight_z_m), float(reach), c.threshold_obstacle,
                    self.cells, self.origin_m, c.cell_xy_m, c.cell_z_m, self._thr, self.counts)  # fmt: skip

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        rows = np.asarray(rows, np.int64)
        pose = self._env_pose(env)
        self.clear(rows, pose)
        self._reveal(env, rows, pose[:, :2], pose[:, :2])
        self.integrate(rows, pose)

    def update(self, env: ComposedEnv) -> None:
        """Every navigation step of every robot's last leg, in one kernel call (:func:`integrate_legs`);
        :attr:`newly_seen` holds the voxels the whole leg made visible."""
        nav: Any = env.robot
        start, u, steps = nav.leg_start, nav.leg_dir, nav.leg_steps
        moved = np.flatnonzero(steps > 0)
        self.newly_seen[:] = 0
        if moved.size == 0:
            return
        pose = self._env_pose(env)  # the legs' ends (the navigator has moved): the map's bounds hold there
        self.check_inside(moved, pose)
        if self.obstacles == "near":
            self._reveal(env, moved, start, start + (steps * STEP_M)[:, None] * u)
        c = self.config
        before = self.seen.copy()
        view = c.camera_forward_m, math.tan(0.5 * c.hfov_rad), math.tan(0.5 * c.vfov_rad), c.vision_range_m
        legs = np.ascontiguousarray(start), np.ascontiguousarray(u), np.ascontiguousarray(steps, np.int64)
        facing = np.ascontiguousarray(pose[:, 2]), np.ascontiguousarray(pose[:, 3])
        integrate_legs(self.cells, self.origin_m, c.cell_xy_m, c.cell_z_m, self._thr, moved, *legs, *facing, *view,
                       self.counts)  # fmt: skip
        self.newly_seen[:] = self.seen - before

    def known(self, env: ComposedEnv) -> NDArray[np.float64]:
        """(N,) seen volume [m^3]: visible voxels times the voxel volume."""
        return self.seen.astype(np.float64) * self.config.voxel_m3


class LegMonitor(Monitor):
    """Writes the navigator's leg into the task state: ``collided`` (the leg stopped before a collision) and
    ``nav_steps`` (N,) navigation steps flown."""

    def update(self, env: ComposedEnv, state: TaskState) -> None:
        nav: Any = env.robot
        state.collided = nav.leg_hit.copy()
        state.nav_steps = nav.leg_steps.copy()  # type: ignore[attr-defined]


# ----------------------------------------------------------------------------- terms
REWARDS = ("paper", "seed-code")


def length_shaping(steps: NDArray[np.int64]) -> NDArray[np.float64]:
    """The seed code's leg-length factor: (s / 10)^4 below 10 navigation steps, (s / 10)^(1/4) from 10 on."""
    s = np.asarray(steps, np.float64) / 10.0
    return np.where(s < 1.0, s**4, s**0.25)


def exploration_reward(
    state: TaskState, vision_cells: float, voxel_m3: float, shaping: str = "paper"
) -> NDArray[np.float64]:
    """§3.5.1: newly seen cells / vision-volume cells / navigation steps (``"seed-code"``: x 25 x
    :func:`length_shaping`); 0 on a collision (the collision term replaces it) and for a leg of no step."""
    if state.known is None or state.known_prev is None:
        raise ValueError("exploration_reward needs a map (TaskState.known)")
    steps = np.asarray(state.nav_steps, np.int64)  # type: ignore[attr-defined]  # set by LegMonitor
    new = np.rint((state.known - state.known_prev) / voxel_m3)
    r = new / (vision_cells * np.maximum(steps, 1))
    if shaping == "seed-code":
        r = 25.0 * r * length_shaping(steps)
    collided = np.zeros(len(r), np.bool_) if state.collided is None else state.collided
    return np.where(collided | (steps == 0), 0.0, r)


def leg_collided(state: TaskState) -> NDArray[np.bool_]:
    """The leg stopped before a collision (set by :class:`LegMonitor`)."""
    return np.zeros(state.distance.shape, np.bool_) if state.collided is None else state.collided.copy()


def explored_enough(state: TaskState, cells: int, voxel_m3: float) -> NDArray[np.bool_]:
    """At least ``cells`` voxels seen (the code's toy maps are solved at 3,000); never when ``cells`` is 0."""
    if cells <= 0 or state.known is None:
        return np.zeros(state.distance.shape, np.bool_)
    return np.asarray(np.rint(state.known / voxel_m3) >= cells)
