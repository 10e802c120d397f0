"""Frontier-based exploration (Yamauchi 1997, seed 001 Appendix A's first row) and a random-action baseline.

:class:`FrontierExplorer`, per robot and step, on the robot's own 2D map only:

1. **Plan** (:func:`~navrl.mapping.frontiers.bfs_frontier`): the nearest reachable frontier cell by BFS
   path length from the drone's cell (frontier = traversable next to unknown, 4-neighbours by default;
   8-connected clusters of fewer than ``min_cluster_cells`` are skipped) and the BFS path to it.
2. **Re-plan** only on an event (``replan="target"``): the target is no longer a frontier (it was seen),
   a path cell ahead is no longer traversable (blocked), the drone is farther than ``replan_distance_m``
   from its path, or the end of a truncated path is reached. ``replan="always"`` plans every step.
3. **Follow** the path with the env's own primitives (``info["vehicle"]``). Each path cell's *aim point*
   is its centre moved away from neighbouring obstacle cells by up to ``wall_offset_cells``
   (:func:`~navrl.mapping.frontiers.aim_point`): the centre line of a two-cell doorway or corridor is a
   cell edge, and a 0.3 m drone at the centre of a doorway cell touches the jamb. The *far* point is the
   farthest aim point up to ``lookahead_m`` away whose straight segment from the drone keeps clear of
   obstacle cells (pure pursuit that does not cut corners); the *near* point is the next one along the
   path. The drone flies forward when the step is safe and the heading is within
   ``heading_tolerance_steps`` turn steps of the far point (or one turn step of the near point), else it
   turns toward the far point. A step is *safe* when it ends in a known traversable cell, at least
   ``radius_m + clearance_margin_m`` from every obstacle cell taken as a whole square, or no closer than
   the drone is now. Facing the path with an unsafe step, the drone looks at the target when it is within
   ``lookahead_m + reach_m``, else turns on one way until a safe step heads within 90 deg of the near
   point (a fixed turn direction cannot dither between two headings). Only forward and the two turns are
   used, in A1 too: the camera looks where the drone flies, while sideways and backward steps enter
   cells the camera has not seen.
4. **Look** when the target is reached (within ``reach_m``) and still a frontier: turn toward its unknown
   neighbours for up to ``look_steps`` steps. A target still a frontier after that, or one the drone has
   come no closer to (fewer path cells left than ever) for ``stall_steps`` steps, is given up for the
   episode (never chosen again).
5. **Stop** when no reachable frontier is left: :attr:`FrontierExplorer.done` turns True for the row (for
   the env's optional map-agnostic stop and the tables) and the drone hovers, alternating turn left and
   turn right. It stays done until the row's next episode (hovering reveals nothing new).

**Knows** (:attr:`FrontierExplorer.reads`): its own map (``map_grid`` (N, Hm, Wm) uint8, ``map_cell_m``,
``map_origin_m`` (x0, y0) or (N, 2): :meth:`~navrl.mapping.occupancy2d.OccupancyGrid2D.planner_info` of
the map named "map", not privileged), its pose (``pose``), its primitives, step, speeds and radius
(``vehicle``, a :class:`~navrl.robots.kinematic_drone.KinematicDroneConfig`) and which rows began an
episode (``new_episode``, whose memory is cleared). Nothing of the world.

**Defaults** chosen on procedural plans only (``FloorPlanConfig(seed=1000)``, world ids 0-23 of both
families, 8 starts each: 384 episodes of at most 2,800 steps, the camera's 47.2 deg and 4 m emulated by
64 rays at flight height marking the 0.4 m map as the seed's map does, the floor plans' own disc
collision test). With the defaults: coverage 99.0 %, success (coverage >= 80 %) 98.4 %, collisions
1.6 %. One change at a time: ``lookahead_m`` 0.8: 2.9 % collisions; ``clearance_margin_m`` 0.05: 2.3 %
(0.07 or more shuts the two-cell doorways: 86 % coverage); ``wall_offset_cells`` 0.35: 6.2 %;
``look_steps`` 4 / 6 / 8 / 10 / 12: 2.1 / 2.1 / 0.5 / 1.3 / 1.3 % (within the noise of 384 episodes,
about +-0.6 points); ``stall_steps`` 20: unchanged. Every collision looked at was with a wall end or
column part in a cell the map held as (hovered) traversable: the camera had seen through the cell but
never hit that part (a 47 deg camera does not see beside the drone).

One numba kernel runs steps 1-5 for every robot (``prange`` over rows); a plan is a BFS that stops at the
first frontier, so only rows that re-plan pay for a search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.config import build, check_choice, check_range
from navrl.core.kernels import batch_kernel
from navrl.mapping.frontiers import (
    NEIGHBOUR_DX,
    NEIGHBOUR_DY,
    UNKNOWN,
    aim_point,
    bfs_frontier,
    clearance,
    is_frontier,
    is_traversable,
    segment_clear,
    trace_path,
)
from navrl.planners.reads import Reads

ENV_ID = "navrl/IndoorExplore-v0"
MAP_KEYS = ("map_grid", "map_cell_m", "map_origin_m")
"""planner_info keys of the robot's own map (OccupancyGrid2D named "map")."""
REPLAN_RULES = ("target", "always")
_PLAN, _FOLLOW, _LOOK, _DONE = 0, 1, 2, 3
_WINDOW = 8  # path cells searched ahead of the progress index for the one nearest the drone


def _check_int(field: str, value: Any, low: int, high: int) -> None:
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or not low <= value <= high:
        raise ValueError(f"{field} must be an integer in [{low}, {high}]; got {value!r}")


@dataclass(frozen=True)
class FrontierExplorerConfig:
    """Re-planning, path following and give-up rules of :class:`FrontierExplorer` (module docstring)."""

    replan: str = "target"
    """"target": re-plan on events only (target seen, path blocked, off the path; Yamauchi); "always":
    re-plan every step (the nearest frontier each step)."""
    clearance_margin_m: float = 0.0
    """A forward step may not end closer than ``radius_m`` + this to an obstacle cell (a whole square) unless
    it ends no closer than the drone is now [m], in [-0.3, 1]. The square is conservative: navrl's walls
    are 0.1 m slabs through their cells' centres."""
    heading_tolerance_steps: float = 0.5
    """Turn while the heading error exceeds this many turn steps (``dt * yaw_rate``), else fly forward, in
    (0, 4]; half a step is the least that cannot oscillate (the heading lands within half a step)."""
    lookahead_m: float = 1.0
    """Aim at the farthest path point in line of sight up to this far from the drone [m], in (0, 10]."""
    reach_m: float = 0.4
    """The target is reached within this distance of its cell's centre [m], in (0, 5]."""
    replan_distance_m: float = 1.0
    """Re-plan when the drone is farther than this from every path cell ahead [m], in (0, 10]."""
    plan_clearance_cells: float = 0.0
    """BFS radius_cells: a cell with an obstacle cell centre this near (in cells) is not planned through,
    in [0, 4]. At 0.4 m cells navrl's two-cell doorways lie 4-adjacent to their jambs, so 1 or more shuts
    them; clearance comes from ``wall_offset_cells`` and the forward-step check instead."""
    wall_offset_cells: float = 0.5
    """Each path point moves from its cell's centre away from neighbouring obstacle cells by this much per
    obstacle (diagonal ones along the diagonal), each coordinate clipped to the cell [cells], in [0, 0.5]."""
    frontier_connectivity: int = 4
    """Frontier rule: a traversable cell with an unknown 4-neighbour (4) or any neighbour (8)."""
    min_cluster_cells: int = 1
    """Frontier clusters (8-connected) smaller than this are not targets [cells], in [1, 1000]."""
    look_steps: int = 16
    """Steps spent turning toward a reached target's unknown neighbours before it is given up, in [0, 1000]
    (16 turns of 0.25 rad: more than half a circle)."""
    stall_steps: int = 40
    """A target the drone has come no closer to (in path cells left) for this many steps is given up, in
    [1, 10000]."""
    path_cells: int = 512
    """Path cells kept per robot, in [2, 100000]; a longer path is followed to its last kept cell, then
    re-planned."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.replan", self.replan, REPLAN_RULES)
        check_range(f"{name}.clearance_margin_m", self.clearance_margin_m, -0.3, 1.0)
        check_range(f"{name}.heading_tolerance_steps", self.heading_tolerance_steps, 0.0, 4.0, low_open=True)
        check_range(f"{name}.lookahead_m", self.lookahead_m, 0.0, 10.0, low_open=True)
        check_range(f"{name}.reach_m", self.reach_m, 0.0, 5.0, low_open=True)
        check_range(f"{name}.replan_distance_m", self.replan_distance_m, 0.0, 10.0, low_open=True)
        check_range(f"{name}.plan_clearance_cells", self.plan_clearance_cells, 0.0, 4.0)
        check_range(f"{name}.wall_offset_cells", self.wall_offset_cells, 0.0, 0.5)
        check_choice(f"{name}.frontier_connectivity", self.frontier_connectivity, (4, 8))
        _check_int(f"{name}.min_cluster_cells", self.min_cluster_cells, 1, 1000)
        _check_int(f"{name}.look_steps", self.look_steps, 0, 1000)
        _check_int(f"{name}.stall_steps", self.stall_steps, 1, 10000)
        _check_int(f"{name}.path_cells", self.path_cells, 2, 100000)


def _primitive(primitives: NDArray[np.float64], vector: tuple[float, float, float], name: str) -> int:
    hits = np.flatnonzero(np.all(np.isclose(primitives, vector), axis=1))
    if not len(hits):
        raise ValueError(f"FrontierExplorer needs a {name} primitive {vector} in info['vehicle'].primitives")
    return int(hits[0])


def _drone_info(info: Any, keys: tuple[str, ...], who: str) -> tuple[NDArray[np.float64], Any]:
    if not isinstance(info, dict) or any(k not in info for k in keys):
        raise ValueError(f"{who}.act needs the env's planner_info() with {', '.join(keys)} (navrl/IndoorExplore-v0)")
    pose = np.ascontiguousarray(info["pose"], np.float64)
    if pose.ndim != 2 or pose.shape[1] < 3:
        raise ValueError(f"{who}.act needs info['pose'] (N, 3) x, y, yaw; got {pose.shape}")
    return pose, info["vehicle"]


class FrontierExplorer:
    """Yamauchi's nearest-frontier exploration on the robot's own map, batched (see the module docstring)."""

    name = "frontier"
    reads = (Reads(ENV_ID, info=(*MAP_KEYS, "pose", "vehicle", "new_episode")),)
    privileged = False

    def __init__(self, config: FrontierExplorerConfig | dict[str, Any] | None = None) -> None:
        self.config = build(FrontierExplorerConfig, config)
        self.reset()

    def reset(self, n: int = 0, map_shape: tuple[int, int] = (0, 0)) -> None:
        """Forget every row's memory (and size it for ``n`` rows of ``map_shape`` maps)."""
        self._shape = (n, *map_shape)
        self._mode = np.zeros(n, np.int64)
        self._goal = np.zeros((n, 2), np.int64)
        self._path = np.zeros((n, self.config.path_cells, 2), np.int32)
        self._counts = np.zeros((n, 8), np.int64)  # explore_step's docstring
        self._ignored = np.zeros(self._shape, np.bool_)
        self.done = np.zeros(n, np.bool_)
        """(N,) rows with no reachable frontier left (hovering until their next episode)."""
        self.replans = np.zeros(n, np.int64)
        """(N,) searches run per row since its episode began (diagnostics)."""

    @property
    def goals(self) -> NDArray[np.int64]:
        """(N, 2) each row's current target cell (ix, iy) (meaningless where :attr:`done`)."""
        return self._goal

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        """Actions (N,) for ``navrl/IndoorExplore-v0`` (A1 or A2), from ``info`` = the env's planner_info()."""
        who = type(self).__name__
        pose, vehicle = _drone_info(info, (*MAP_KEYS, "pose", "vehicle", "new_episode"), who)
        grid = np.ascontiguousarray(info["map_grid"])
        n = pose.shape[0]
        if grid.dtype != np.uint8 or grid.ndim != 3 or grid.shape[0] != n:
            raise ValueError(
                f"{who}.act needs info['map_grid'] uint8 (N, Hm, Wm) for N = {n}; got {grid.dtype} {grid.shape}"
            )
        new = np.asarray(info["new_episode"], np.bool_)
        if new.shape != (n,):
            raise ValueError(f"{who}.act needs info['new_episode'] (N,) for N = {n}; got {new.shape}")
        cell = float(info["map_cell_m"])
        origin = np.ascontiguousarray(np.broadcast_to(np.asarray(info["map_origin_m"], np.float64), (n, 2)))
        if grid.shape != self._shape:
            self.reset(n, grid.shape[1:])
        prims = np.asarray(vehicle.primitives, np.float64)
        forward = _primitive(prims, (1.0, 0.0, 0.0), "forward")
        left = _primitive(prims, (0.0, 0.0, 1.0), "turn left")
        right = _primitive(prims, (0.0, 0.0, -1.0), "turn right")
        step_m = vehicle.step_duration_s * vehicle.linear_speed_mps
        turn_rad = vehicle.step_duration_s * vehicle.yaw_rate_radps
        c = self.config
        tol = turn_rad * c.heading_tolerance_steps
        out = np.empty(n, np.int64)
        explore_step(
            grid, pose, new, origin, cell, step_m, tol, max(tol, turn_rad), forward, left, right,
            c.plan_clearance_cells, c.frontier_connectivity == 8, c.min_cluster_cells, c.lookahead_m, c.reach_m,
            c.replan_distance_m, vehicle.radius_m + c.clearance_margin_m, c.wall_offset_cells, c.look_steps,
            c.stall_steps, c.replan == "always",
            self._mode, self._goal, self._path, self._counts, self._ignored, self.replans, out,
        )  # fmt: skip
        self.done = self._mode == _DONE
        return out


# ----------------------------------------------------------------------------- the kernel
@nb.njit(cache=True)
def _bearing_error(px: float, py: float, yaw: float, ax: float, ay: float) -> float:
    """Angle from the heading ``yaw`` to the point (ax, ay) seen from (px, py), in [-pi, pi)."""
    err = math.atan2(ay - py, ax - px) - yaw
    return (err + math.pi) % (2.0 * math.pi) - math.pi


@nb.njit(cache=True)
def _forward_ok(
    grid: NDArray[np.uint8], px: float, py: float, yaw: float, step_c: float, keep_c: float, here: float, reach: int
) -> bool:
    """A forward step from (px, py, yaw) (cell units) ends in a known traversable cell (or the drone's own),
    at least ``keep_c`` from every obstacle square but the drone's cell, or no closer than ``here`` (now)."""
    cx, cy = math.floor(px), math.floor(py)
    fx, fy = px + step_c * math.cos(yaw), py + step_c * math.sin(yaw)
    ix, iy = math.floor(fx), math.floor(fy)
    if ix < 0 or iy < 0 or ix >= grid.shape[1] or iy >= grid.shape[0]:
        return False
    if not (is_traversable(grid[iy, ix]) or (ix == cx and iy == cy)):
        return False
    ahead = clearance(grid, fx, fy, reach, cx, cy)
    return ahead >= keep_c or ahead >= here


@nb.njit(cache=True)
def _turn_toward(err: float, left: int, right: int) -> int:
    return left if err >= 0.0 else right


@batch_kernel("pose", min_parallel=64)
def explore_step(
    grids: NDArray[np.uint8],
    pose: NDArray[np.float64],
    new: NDArray[np.bool_],
    origin: NDArray[np.float64],
    cell: float,
    step_m: float,
    tol: float,
    near_tol: float,
    forward: int,
    left: int,
    right: int,
    radius_cells: float,
    diagonal: bool,
    min_cluster: int,
    lookahead: float,
    reach: float,
    replan_dist: float,
    keep_out: float,
    wall_offset: float,
    look_steps: int,
    stall_steps: int,
    always: bool,
    mode: NDArray[np.int64],
    goal: NDArray[np.int64],
    path: NDArray[np.int32],
    counts: NDArray[np.int64],
    ignored: NDArray[np.bool_],
    replans: NDArray[np.int64],
    out: NDArray[np.int64],
) -> None:
    """One decision of every robot (module docstring); ``counts`` columns: kept path length, full path
    length, progress index, stall counter, look counter, hover flip, escape turn (0 none, 1 left, 2 right),
    fewest path cells left to the target so far (progress is a new low: re-planning toward the same
    target keeps it).
    Lengths in metres are turned into cells."""
    ny, nx = grids.shape[1], grids.shape[2]
    lookahead_c, reach_c, replan_c, keep_c = lookahead / cell, reach / cell, replan_dist / cell, keep_out / cell
    step_c = step_m / cell
    keep_reach = math.ceil(keep_c) + 1
    for k in nb.prange(pose.shape[0]):
        grid = grids[k]
        if new[k]:
            mode[k] = _PLAN
            ignored[k] = False
            counts[k, :] = 0
            goal[k, 0], goal[k, 1] = -1, -1
            replans[k] = 0
        px, py, yaw = (pose[k, 0] - origin[k, 0]) / cell, (pose[k, 1] - origin[k, 1]) / cell, pose[k, 2]
        cx = min(max(math.floor(px), 0), nx - 1)
        cy = min(max(math.floor(py), 0), ny - 1)
        if mode[k] == _FOLLOW or mode[k] == _LOOK:
            if not is_frontier(grid, goal[k, 0], goal[k, 1], diagonal) or (always and mode[k] == _FOLLOW):
                mode[k] = _PLAN  # seen (or, with replan="always", every step; a look runs its course)
        if mode[k] == _FOLLOW:
            for j in range(counts[k, 2] + 1, counts[k, 0]):  # the cells ahead (the drone's may hold furniture)
                if not is_traversable(grid[path[k, j, 1], path[k, j, 0]]):
                    mode[k] = _PLAN  # blocked
                    break
        action = -1
        for _ in range(4):  # a step can give up a target and plan again; each pass settles one mode
            m = mode[k]
            if m == _PLAN:
                parent = np.empty(nx * ny, np.int64)
                g = bfs_frontier(grid, cx, cy, radius_cells, diagonal, min_cluster, ignored[k], parent)
                replans[k] += 1
                if g < 0:
                    mode[k] = _DONE
                    continue
                counts[k, 1] = trace_path(parent, g, nx, path[k])
                counts[k, 0] = min(counts[k, 1], path.shape[1])
                counts[k, 2], counts[k, 4] = 0, 0
                if goal[k, 0] != g % nx or goal[k, 1] != g // nx:  # a new target (the same one keeps its
                    goal[k, 0], goal[k, 1] = g % nx, g // nx  # stall count and escape turn)
                    counts[k, 3], counts[k, 6], counts[k, 7] = 0, 0, counts[k, 1]
                mode[k] = _FOLLOW
            elif m == _FOLLOW:
                n_path, i0 = counts[k, 0], counts[k, 2]
                best, best_d = i0, 1e18
                for j in range(i0, min(i0 + _WINDOW, n_path)):
                    d = math.hypot(path[k, j, 0] + 0.5 - px, path[k, j, 1] + 0.5 - py)
                    if d < best_d:
                        best, best_d = j, d
                if best_d > replan_c:
                    mode[k] = _PLAN  # off the path
                    continue
                counts[k, 2] = best
                if counts[k, 1] - best < counts[k, 7]:  # progress: fewer path cells left than ever before
                    counts[k, 7], counts[k, 3] = counts[k, 1] - best, 0
                else:
                    counts[k, 3] += 1
                if counts[k, 3] > stall_steps:
                    ignored[k, goal[k, 1], goal[k, 0]] = True
                    mode[k] = _PLAN
                    continue
                goal_d = math.hypot(goal[k, 0] + 0.5 - px, goal[k, 1] + 0.5 - py)
                if goal_d <= reach_c:
                    mode[k] = _PLAN if counts[k, 0] < counts[k, 1] else _LOOK
                    counts[k, 4] = 0
                    continue
                here = clearance(grid, px, py, keep_reach, math.floor(px), math.floor(py))
                i0 = counts[k, 2]
                near_x, near_y = -1.0, -1.0  # the first aim point after the progress index, half a step away
                ax, ay = aim_point(grid, path[k, i0, 0], path[k, i0, 1], wall_offset)
                for j in range(i0, n_path):  # the far point: the farthest aim in line of sight, up to lookahead
                    bx, by = aim_point(grid, path[k, j, 0], path[k, j, 1], wall_offset)
                    far = math.hypot(bx - px, by - py)
                    if j > i0 and far >= 0.5 * step_c and near_x < 0.0:
                        near_x, near_y = bx, by
                    if far >= 0.5 * step_c and not segment_clear(grid, px, py, bx, by, min(keep_c, here), keep_reach):
                        break
                    if far >= 0.5 * step_c or math.hypot(ax - px, ay - py) < 0.5 * step_c:
                        ax, ay = bx, by
                    if far >= lookahead_c:
                        break
                if near_x < 0.0:
                    near_x, near_y = ax, ay
                e_far = _bearing_error(px, py, yaw, ax, ay)
                e_near = _bearing_error(px, py, yaw, near_x, near_y)
                free = _forward_ok(grid, px, py, yaw, step_c, keep_c, here, keep_reach)
                if counts[k, 6] > 0:  # escaping: keep turning one way until a safe step heads within 90 deg of
                    if free and abs(e_near) < 0.5 * math.pi:  # the near point
                        action = forward
                        counts[k, 6] = 0
                    else:
                        action = left if counts[k, 6] == 1 else right
                elif (abs(e_far) <= tol or abs(e_near) <= near_tol) and free:
                    action = forward
                elif abs(e_far) <= tol or abs(e_near) <= tol:  # facing the path, but the step is unsafe
                    tx, ty = goal[k, 0] + 0.5, goal[k, 1] + 0.5
                    if goal_d <= lookahead_c + reach_c and segment_clear(grid, px, py, tx, ty, 0.0, 0):
                        # just short of a target in sight: look at its unknown side from here
                        mode[k] = _LOOK
                        counts[k, 4] = 0
                        continue
                    counts[k, 6] = 1 if e_near >= 0.0 else 2
                    action = left if counts[k, 6] == 1 else right
                else:
                    action = _turn_toward(e_far, left, right)
                break
            elif m == _LOOK:
                if counts[k, 4] >= look_steps:
                    ignored[k, goal[k, 1], goal[k, 0]] = True
                    mode[k] = _PLAN
                    continue
                counts[k, 4] += 1
                gx, gy = goal[k, 0], goal[k, 1]
                sx, sy, count = 0.0, 0.0, 0
                for d in range(8 if diagonal else 4):
                    jx, jy = gx + NEIGHBOUR_DX[d], gy + NEIGHBOUR_DY[d]
                    if 0 <= jx < nx and 0 <= jy < ny and grid[jy, jx] == UNKNOWN:
                        sx += jx + 0.5
                        sy += jy + 0.5
                        count += 1
                err = _bearing_error(px, py, yaw, sx / count, sy / count) if count > 0 else 0.0
                action = _turn_toward(err, left, right) if abs(err) > tol else left  # in view: scan
                break
            else:  # done: hover, alternating the turns
                counts[k, 5] = 1 - counts[k, 5]
                action = left if counts[k, 5] == 1 else right
                break
        out[k] = action if action >= 0 else left


# ----------------------------------------------------------------------------- random baseline
@dataclass(frozen=True)
class RandomExplorerConfig:
    """Seed of :class:`RandomExplorer`."""

    seed: int = 0
    """Row i draws from the stream of seed + i, in [0, 2^62] (a one-row explorer seeded s + i repeats row i)."""

    def __post_init__(self) -> None:
        _check_int(f"{type(self).__name__}.seed", self.seed, 0, 2**62)


_MASK64 = np.uint64(0xFFFFFFFFFFFFFFFF)


def _splitmix64(x: NDArray[np.uint64]) -> NDArray[np.uint64]:
    """SplitMix64's output function (Steele, Lea & Flood 2014): a counter-based stream, vectorised."""
    with np.errstate(over="ignore"):
        z = x + np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return (z ^ (z >> np.uint64(31))) & _MASK64


class RandomExplorer:
    """Uniformly random primitives, one reproducible stream per row. Knows nothing but the number of rows
    (the length of ``info["pose"]``) and of actions (``info["vehicle"].primitives``).

    Row i's t-th action (t counts its calls, across episodes) is ``SplitMix64(SplitMix64(seed + i) + t)``
    mapped to ``[0, K)`` by a 64-bit multiply-shift: counter-based, so a row's actions do not depend on the
    batch size and a batch of N costs a few array operations (no per-row generator objects). The counters
    start afresh when the number of rows changes or on :meth:`reset`.
    """

    name = "random"
    reads = (Reads(ENV_ID, info=("pose", "vehicle"), note="pose: only its length (the number of rows)"),)
    privileged = False

    def __init__(self, config: RandomExplorerConfig | dict[str, Any] | None = None, *, seed: int | None = None) -> None:
        """``seed``, when given, replaces the config's (``RandomExplorer(seed=s)``, as the planner registry calls
        its random policies)."""
        self.config = build(RandomExplorerConfig, config)
        if seed is not None:
            self.config = RandomExplorerConfig(seed=seed)
        self.reset()

    def reset(self, n: int = 0) -> None:
        """Restart every row's stream (sized for ``n`` rows)."""
        self._calls = np.zeros(n, np.uint64)
        self._keys = _splitmix64(np.uint64(self.config.seed) + np.arange(n, dtype=np.uint64))
        self.done = np.zeros(n, np.bool_)
        """(N,) always False: the random baseline never stops."""

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        pose, vehicle = _drone_info(info, ("pose", "vehicle"), type(self).__name__)
        n, k = pose.shape[0], len(vehicle.primitives)
        if n != len(self._calls):
            self.reset(n)
        with np.errstate(over="ignore"):
            bits = _splitmix64(self._keys + self._calls)
        self._calls += np.uint64(1)
        # multiply-shift to [0, k): the top 32 bits times k, shifted down 32 (bias below k / 2^32)
        return (((bits >> np.uint64(32)) * np.uint64(k)) >> np.uint64(32)).astype(np.int64)
