"""Baselines of ``navrl/WaypointNav3D-v0`` (seed 004 §3.3; the seed's own was a human pilot).

:class:`WaypointAStar` (privileged, an upper bound): A* on the true voxel grid of where the drone's body
fits (:class:`~navrl.worlds.flight_worlds.VoxelGrid`, 0.25 m = one move), 8-connected in the plane plus
up / down, no corner cutting, a step costing its length times ``1 + clearance_weight`` next to an
obstacle; the goal set is every free voxel whose centre lies within ``goal_radius_m`` of the waypoint
horizontally. **No path, terminate**: an empty goal set in the start's component (the waypoint is
invalid) ends the waypoint at once. Else it follows the path with the six moves: climb or descend to
the level of the path point ``lookahead_m`` ahead, turn to it while it lies more than half a turn step
off the heading, else fly forward, checking the exact body test before each forward move (blocked:
re-plan from where it is); it terminates once the waypoint is nearer than ``goal_radius_m``.

:class:`ReactiveNavigator` (depth and waypoint only, what the learned agent sees): terminate when the
waypoint is nearer than ``terminate_m``; turn to its bearing; fly forward while the centre of the depth
image is clear (``clear_m``), else turn left and skirt the obstacle for ``detour_steps`` forward moves;
terminate after ``patience`` steps without ``progress_m`` of progress (it declares the waypoint invalid).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_range
from navrl.planners.reads import Reads, fields_of, observed
from navrl.robots.waypoint_drone import DOWN, FORWARD, LEFT, RIGHT, TERMINATE, UP, WaypointDroneConfig, move
from navrl.worlds.flight_worlds import VoxelGrid, body_free
from navrl.worlds.floorplan import FloorPlanStack

ENV_ID = "navrl/WaypointNav3D-v0"
PRECISE_STEPS = 4
"""Forward moves :class:`WaypointAStar` flies voxel by voxel after a blocked one."""


# ---------------------------------------------------------------------------------------- A*
@nb.njit(cache=True)
def _push(keys: NDArray[np.float64], items: NDArray[np.int64], size: int, key: float, item: int) -> int:
    i = size
    keys[i], items[i] = key, item
    while i > 0:
        p = (i - 1) // 2
        if keys[p] <= keys[i]:
            break
        keys[p], keys[i] = keys[i], keys[p]
        items[p], items[i] = items[i], items[p]
        i = p
    return size + 1


@nb.njit(cache=True)
def _pop(keys: NDArray[np.float64], items: NDArray[np.int64], size: int) -> tuple[int, int]:
    top = items[0]
    size -= 1
    keys[0], items[0] = keys[size], items[size]
    i = 0
    while True:
        lo, r, c = i, 2 * i + 1, 2 * i + 2
        if r < size and keys[r] < keys[lo]:
            lo = r
        if c < size and keys[c] < keys[lo]:
            lo = c
        if lo == i:
            break
        keys[lo], keys[i] = keys[i], keys[lo]
        items[lo], items[i] = items[i], items[lo]
        i = lo
    return top, size


@nb.njit(cache=True)
def astar3d(
    free: NDArray[np.bool_], cost: NDArray[np.float32], start: int, goal: NDArray[np.bool_], gx: float, gy: float,
    goal_r: float,
) -> NDArray[np.int64]:  # fmt: skip
    """Voxel indices (flat, z-major) of a cheapest path from ``start`` to a voxel of ``goal``, empty if none.

    Moves: 8 in the plane (diagonals only when both side voxels are free) and 2 vertical, each costing its
    length [voxels] times the mean ``cost`` factor of its two voxels; h = max(horizontal distance to
    (gx, gy) [voxels] - goal_r, 0), admissible since every factor is >= 1."""
    nz, ny, nx = free.shape
    n = nz * ny * nx
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    keys = np.empty(10 * n + 1)
    items = np.empty(10 * n + 1, np.int64)
    g[start] = 0.0
    size = _push(keys, items, 0, 0.0, start)
    found = -1
    while size > 0:
        c, size = _pop(keys, items, size)
        if closed[c]:
            continue
        closed[c] = True
        if goal.ravel()[c]:
            found = c
            break
        cz, cy, cx = c // (ny * nx), (c // nx) % ny, c % nx
        for d in range(10):
            dz = 1 if d == 8 else -1 if d == 9 else 0
            dy = (-1, -1, -1, 0, 0, 1, 1, 1, 0, 0)[d]
            dx = (-1, 0, 1, -1, 1, -1, 0, 1, 0, 0)[d]
            zz, yy, xx = cz + dz, cy + dy, cx + dx
            if not (0 <= zz < nz and 0 <= yy < ny and 0 <= xx < nx) or not free[zz, yy, xx]:
                continue
            if dx != 0 and dy != 0 and not (free[cz, cy, xx] and free[cz, yy, cx]):
                continue
            m = (zz * ny + yy) * nx + xx
            step = math.sqrt(2.0) if dx != 0 and dy != 0 else 1.0
            ng = g[c] + step * 0.5 * (cost[cz, cy, cx] + cost[zz, yy, xx])
            if ng < g[m]:
                g[m] = ng
                parent[m] = c
                h = max(math.hypot(xx + 0.5 - gx, yy + 0.5 - gy) - goal_r, 0.0)
                size = _push(keys, items, size, ng + h, m)
    if found < 0:
        return np.zeros(0, np.int64)
    length = 1
    k = found
    while parent[k] >= 0:
        k = parent[k]
        length += 1
    path = np.empty(length, np.int64)
    k = found
    for i in range(length - 1, -1, -1):
        path[i] = k
        k = parent[k]
    return path


def clearance_cost(free: NDArray[np.bool_], weight: float) -> NDArray[np.float32]:
    """Cost factor per voxel: 1, or ``1 + weight`` where a horizontal neighbour (8) is not free."""
    blocked = ~free
    near = np.zeros_like(free)
    padded = np.pad(blocked, ((0, 0), (1, 1), (1, 1)), constant_values=True)
    ny, nx = free.shape[1:]
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            near |= padded[:, 1 + dy : 1 + dy + ny, 1 + dx : 1 + dx + nx]
    return np.where(near, 1.0 + weight, 1.0).astype(np.float32)


@dataclass(frozen=True)
class WaypointAStarConfig:
    """Goal set, cost and path following of :class:`WaypointAStar`."""

    goal_radius_m: float = 0.4
    """Goal voxels lie this close to the waypoint, and it terminates this close [m] (inside the 0.5 m
    reach radius, for the path follower's slack), in (0, 5]."""
    clearance_weight: float = 2.0
    """Extra cost factor of a voxel beside an obstacle, in [0, 100]."""
    lookahead_m: float = 0.6
    """Pursuit point along the path [m], in (0, 5]."""


class WaypointAStar:
    """Privileged A* on the true voxel grid; terminates at the waypoint or when no path exists (module docstring).

    Knows: **the whole world** (privileged): the voxel grid of where its body fits (``voxels``, ``world``),
    the plan's heights for the exact body test before a forward move (``heights``, ``labels``, ``cell_m``,
    ``origin``, ``ceiling_m``, ``radius_m``, ``half_height_m``); its pose and height (``pose``, ``z``), the
    waypoint (``goal``), its moves (``vehicle``) and which rows began an episode (``new_episode``).
    It does not read the waypoint's validity: no path means invalid.
    """

    name = "waypoint-a-star"
    reads = (Reads(ENV_ID, info=("pose", "z", "goal", "new_episode", "vehicle", "world", "voxels", "heights",
                                 "labels", "cell_m", "origin", "ceiling_m", "radius_m", "half_height_m")),)  # fmt: skip
    privileged = True

    def __init__(self, config: WaypointAStarConfig | None = None) -> None:
        self.config = config or WaypointAStarConfig()
        c = self.config
        check_range("WaypointAStarConfig.goal_radius_m", c.goal_radius_m, 0.0, 5.0, low_open=True)
        check_range("WaypointAStarConfig.clearance_weight", c.clearance_weight, 0.0, 100.0)
        check_range("WaypointAStarConfig.lookahead_m", c.lookahead_m, 0.0, 5.0, low_open=True)
        self.paths: list[NDArray[np.float64] | None] = []
        """Per row: (k, 3) x, y, z of its path's voxel centres; None: terminate (no path)."""
        self._goals = np.zeros((0, 2))
        self.precise = np.zeros(0, np.int64)
        """Per row: forward moves left to fly voxel by voxel (after a blocked forward move)."""
        self._costs: dict[int, NDArray[np.float32]] = {}

    def plan(self, info: dict[str, Any], row: int) -> NDArray[np.float64] | None:
        """The path of ``row`` from its voxel to the waypoint, None when there is none."""
        grid: VoxelGrid = info["voxels"](int(info["world"][row]))
        x, y, _ = info["pose"][row]
        gx, gy = info["goal"][row]
        iz, iy, ix = grid.index(float(x), float(y), float(info["z"][row]))
        v = grid.voxel_m
        nz, ny, nx = grid.free.shape
        _, yy, xx = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
        cx, cy, _ = grid.centre(0, yy, xx)
        comp = grid.labels[iz, iy, ix]
        if comp == 0:  # its voxel's centre is not free: the nearest free voxel of its level
            level = np.argwhere(grid.free[iz])
            if not len(level):
                return None
            jy, jx = level[np.argmin(np.hypot(level[:, 0] - iy, level[:, 1] - ix))]
            iy, ix, comp = int(jy), int(jx), grid.labels[iz, jy, jx]
        goal = (np.hypot(cx - gx, cy - gy) < self.config.goal_radius_m) & (grid.labels == comp)
        if not goal.any():
            return None
        key = id(grid)
        if key not in self._costs:
            self._costs = {key: clearance_cost(grid.free, self.config.clearance_weight)} if len(self._costs) > 16 \
                else {**self._costs, key: clearance_cost(grid.free, self.config.clearance_weight)}  # fmt: skip
        fx, fy = (gx - grid.origin_m[0]) / v, (gy - grid.origin_m[1]) / v
        start = (iz * ny + iy) * nx + ix
        flat = astar3d(grid.free, self._costs[key], start, goal, fx, fy, self.config.goal_radius_m / v)
        pz, py, px = flat // (ny * nx), (flat // nx) % ny, flat % nx
        return np.stack(grid.centre(pz, py, px), axis=1)

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        pose, goal, vehicle = info["pose"], info["goal"], info["vehicle"]
        n = len(pose)
        if len(self.paths) != n:
            self.paths, self._goals, self.precise = [None] * n, np.full((n, 2), np.nan), np.zeros(n, np.int64)
        changed = info["new_episode"] | np.any(goal != self._goals, axis=1)
        self.precise[changed] = 0
        for i in np.flatnonzero(changed).tolist():
            self.paths[i] = self.plan(info, i)
        self._goals = goal.copy()
        actions = np.full(n, TERMINATE, np.int64)
        for i in range(n):
            d = math.hypot(goal[i, 0] - pose[i, 0], goal[i, 1] - pose[i, 1])
            path = self.paths[i]
            if path is None or d < self.config.goal_radius_m:
                continue
            if self.precise[i] == 0:
                actions[i] = self._follow(info, i, path, vehicle, self.config.lookahead_m)
            if self.precise[i] > 0 or actions[i] == -1:  # blocked: voxel by voxel along the path for a while
                self.precise[i] = max(self.precise[i], PRECISE_STEPS)
                actions[i] = self._follow(info, i, path, vehicle, 0.0)
            if actions[i] == -1:  # still blocked: re-plan from here
                self.paths[i] = path = self.plan(info, i)
                retry = TERMINATE if path is None else self._follow(info, i, path, vehicle, 0.0)
                actions[i] = LEFT if retry == -1 else retry  # turning is always safe
            if actions[i] == FORWARD and self.precise[i] > 0:
                self.precise[i] -= 1
        return actions

    def _follow(
        self, info: dict[str, Any], i: int, path: NDArray[np.float64], vehicle: WaypointDroneConfig, lookahead: float
    ) -> int:
        """The move towards the path point ``lookahead`` [m] ahead; -1 when flying forward would collide."""
        x, y, yaw = info["pose"][i]
        z = float(info["z"][i])
        near = int(np.argmin(np.hypot(path[:, 0] - x, path[:, 1] - y) + np.abs(path[:, 2] - z)))
        if lookahead <= 0.0:  # the voxel after the nearest one (the nearest may lie behind)
            tx, ty, tz = path[min(near + 1, len(path) - 1)]
        else:
            ahead = np.flatnonzero(np.hypot(path[near:, 0] - x, path[near:, 1] - y) >= lookahead)
            tx, ty, tz = path[near + int(ahead[0])] if len(ahead) else path[-1]
        if abs(tz - z) > 0.5 * vehicle.climb_m:
            return UP if tz > z else DOWN
        err = math.remainder(math.atan2(ty - y, tx - x) - yaw, 2 * math.pi)
        if abs(err) > 0.5 * math.radians(vehicle.turn_deg):
            return LEFT if err > 0 else RIGHT
        nxt, nz = move(info["pose"][i : i + 1], info["z"][i : i + 1], np.array([FORWARD]), vehicle)
        x0, y0 = info["origin"]
        stack = FloorPlanStack(info["heights"], info["labels"], x0, y0, info["cell_m"], info["ceiling_m"])
        out = np.empty(1, np.bool_)
        body_free(*stack, info["world"][i : i + 1], nxt[:, 0].copy(), nxt[:, 1].copy(), nz.copy(),
                  float(info["radius_m"]), float(info["half_height_m"]), out)  # fmt: skip
        return FORWARD if out[0] else -1


# ---------------------------------------------------------------------------------------- reactive
@dataclass(frozen=True)
class ReactiveNavigatorConfig:
    """Thresholds of :class:`ReactiveNavigator` (the env's camera: 90 deg, square pixels)."""

    range_m: float = 10.0
    """The depth and distance cap of the observation [m] (the env's camera range), > 0."""
    hfov_deg: float = 90.0
    """The camera's horizontal field of view [deg] (square pixels), in (0, 180)."""
    terminate_m: float = 0.4
    """Terminate when the waypoint is nearer [m] (inside the 0.5 m reach radius), > 0."""
    clear_m: float = 0.75
    """Forward is blocked by a point nearer than this [m] (a 0.25 m step + the 0.25 m body + 0.25 m margin)
    inside the corridor the body sweeps, > 0."""
    half_width_m: float = 0.35
    """Half width of that corridor [m] (the body's 0.25 m radius + 0.1 m), > 0."""
    half_height_m: float = 0.2
    """Half height of that corridor [m] (the body's 0.1 m + 0.1 m), > 0."""
    turn_deg: float = 10.0
    """The env's rotation step [deg] (it turns while the bearing exceeds half of it), > 0."""
    detour_steps: int = 6
    """Forward moves it skirts an obstacle for before turning back to the bearing, >= 0."""
    patience: int = 80
    """Terminate after this many steps without ``progress_m`` of progress, >= 1."""
    progress_m: float = 0.25
    """Progress that resets the patience [m], > 0."""


class ReactiveNavigator:
    """Depth-only reactive flight to the waypoint (module docstring).

    Knows: the depth image and the waypoint's distance and bearing (observation fields ``depth`` and
    ``goal``: what the learned agent sees), its own size and step (config) and which rows began an episode
    (``new_episode``). No map, no pose, no height. Forward is blocked when a pixel's point lies nearer than
    ``clear_m`` inside the corridor the body sweeps (lateral offset ``D tan(phi)`` and vertical offset
    ``D tan(psi)`` of a pixel of depth D within the half width and half height). Blocked with every blocking
    point below the camera and the view above clear of ceiling for 0.5 m: it ascends (over a desk or a
    monitor); else it turns left and skirts the obstacle.
    """

    name = "waypoint-reactive"
    reads = (Reads(ENV_ID, obs=("depth", "goal"), info=("new_episode",)),)
    privileged = False

    def __init__(self, config: ReactiveNavigatorConfig | None = None) -> None:
        self.config = c = config or ReactiveNavigatorConfig()
        for fname in ("range_m", "terminate_m", "clear_m", "half_width_m", "half_height_m", "turn_deg", "progress_m"):
            check_range(f"ReactiveNavigatorConfig.{fname}", getattr(c, fname), 0.0, 1000.0, low_open=True)
        check_range("ReactiveNavigatorConfig.hfov_deg", c.hfov_deg, 0.0, 180.0, low_open=True, high_open=True)
        check_range("ReactiveNavigatorConfig.detour_steps", c.detour_steps, 0, 10_000)
        check_range("ReactiveNavigatorConfig.patience", c.patience, 1, 100_000)
        self.best = np.zeros(0)
        self.waiting = self.detour = np.zeros(0, np.int64)

    def _tangents(self, h: int, w: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        f = 0.5 * w / math.tan(0.5 * math.radians(self.config.hfov_deg))
        rows = (0.5 * h - np.arange(h, dtype=np.float64) - 0.5) / f
        cols = (0.5 * w - np.arange(w, dtype=np.float64) - 0.5) / f
        return rows.astype(np.float64), cols.astype(np.float64)

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        c = self.config
        fields = fields_of(info)
        goal = observed(obs, fields, "goal", type(self).__name__)
        depth = np.asarray(observed(obs, fields, "depth", type(self).__name__))[:, 0] * c.range_m  # (N, H, W) [m]
        n = len(goal)
        new = np.asarray(info["new_episode"], np.bool_) if isinstance(info, dict) else np.zeros(n, np.bool_)
        if len(self.best) != n:
            self.best, self.waiting, self.detour = np.full(n, np.inf), np.zeros(n, np.int64), np.zeros(n, np.int64)
        d = goal[:, 0] * c.range_m
        theta = np.arctan2(goal[:, 1], goal[:, 2])
        # a new episode, or a new waypoint (after its own terminate): start afresh
        fresh = new | (self.waiting < 0)
        self.best[fresh], self.waiting[fresh], self.detour[fresh] = np.inf, 0, 0
        better = d < self.best - c.progress_m
        self.best[better] = d[better]
        self.waiting = np.where(better, 0, self.waiting + 1)
        t_row, t_col = self._tangents(*depth.shape[1:])
        rise = depth * t_row[None, :, None]  # height of each pixel's point above the camera [m]
        near = (depth < c.clear_m) & (np.abs(depth * t_col[None, None, :]) < c.half_width_m)
        blocking = near & (np.abs(rise) < c.half_height_m)
        clear = ~blocking.any(axis=(1, 2))
        below = ~(blocking & (rise > -0.5 * c.half_height_m)).any(axis=(1, 2))
        headroom = ~((rise > 0) & (rise < 0.5 + c.half_height_m) & near).any(axis=(1, 2))
        half = 0.5 * math.radians(c.turn_deg)
        steer = np.where(theta > half, LEFT, np.where(theta < -half, RIGHT, FORWARD))
        climb = ~clear & below & headroom
        start_detour = ~clear & ~climb & (self.detour == 0)
        self.detour[start_detour] = c.detour_steps + 1
        skirting = (self.detour > 0) & ~climb
        action = np.where(climb, UP, np.where(skirting, np.where(clear, FORWARD, LEFT), steer))
        self.detour = np.where(skirting & clear, self.detour - 1, self.detour)
        stop = (d < c.terminate_m) | (self.waiting >= c.patience)
        action = np.where(stop, TERMINATE, action)
        self.waiting[stop] = -1  # its own terminate: the next observation is a new waypoint
        return action.astype(np.int64)
