"""Global planners of ``navrl/WaypointExplore-v0`` (seed 004 §3.5, §4.5): a random walk and a frontier planner.

Both give waypoint offsets (dx, dy) [m], batched, clipped to the env's action box (``max_offset_m``).

- :class:`RandomWalk` (the seed's baseline, Fig. 4.5b / 4.7b): offsets ~ N(0, sigma I), sigma a
  *variance* (the seed's Sigma = sigma I; the standard deviation per axis is sqrt(sigma)), clipped to
  the box; a row whose leg the naive navigator would stop before a collision draws again ("the
  waypoint was resampled if it was not reachable", §3.5.2), at most ``max_resamples`` times, after
  which it stays where it is (offset 0, a leg of no step: 0 reward, no collision). The seed's code
  resamples against its map of the true walls; here against the navigator's own test
  (``planner_info()["waypoint_blocked"]``), which is privileged.
- :class:`FrontierPlanner` (a classical reference the seed did not have; Yamauchi 1997, read in 3D): on
  the flight layer of the drone's *own* voxel map (occupied -> obstacle, seen at least once (a visible
  detection, below the threshold too: the office needs two) or visited -> free, else unknown; the 8 cells
  around the drone's count as free unless occupied: the env gives the map the obstacles near the drone,
  and the first view of a drone beside a voxel edge can miss its neighbours), a goal is a free cell whose
  own column or one of its four axial neighbours' holds an *open* voxel on any layer: one not yet seen to
  the threshold, not occupied or visited, and either seen once or 6-adjacent to a free voxel (so the
  unknown inside walls or above the ceiling, enclosed by obstacles, is no goal). In the mazes (one layer)
  this is the classical frontier (a free cell with an unknown 4-neighbour); in the office it also sends
  the drone to the floor and the tops of the furniture it has not seen, which a flight-layer frontier
  misses (the layer runs out of frontiers at ~3,800 of the ~4,800 voxels a random walk sees). A
  breadth-first search (8-connected, no corner cutting, start expanded whatever it holds) finds the nearest
  goal of a cluster (8-connected) of at least ``min_cluster`` cells, in three passes: goals with an open
  voxel on the flight layer beyond ``min_distance_cells`` of the drone (the classical frontier, first: it
  opens the most per waypoint); then such goals nearer (a drone that started facing a wall and saw nothing
  turns round); then goals whose open voxels lie on other layers, beyond ``view_distance_m`` (the camera
  sees down only ahead: such a goal is approached from farther off). A goal cell that a leg has ended at
  ``max_tries`` times in an episode is dropped (its open voxels cannot be seen from there, e.g. behind
  furniture: without it the drone swings between two such goals; the planner keeps these counts per row
  and clears them when ``new_episode`` says the row began again).
  The waypoint is the centre of the farthest cell of the path whose straight segment from
  the drone runs through known free cells at least ``radius_m + margin_m`` from obstacles
  (:func:`~navrl.mapping.frontiers.segment_clear`) and lies in the box, else the next path cell. No goal
  reachable: offset 0 (done). One numba kernel over robots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_range
from navrl.core.kernels import batch_kernel
from navrl.mapping.frontiers import NEIGHBOUR_DX, NEIGHBOUR_DY, label8, segment_clear, trace_path
from navrl.planners.reads import Reads

ENV_ID = "navrl/WaypointExplore-v0"
MAP = "voxel_map"


def _info(info: Any, key: str, who: str) -> Any:
    if not isinstance(info, dict) or key not in info:
        raise ValueError(f"{who}.act needs planner_info()[{key!r}] of {ENV_ID} (pass env.planner_info() as info)")
    return info[key]


@dataclass(frozen=True)
class RandomWalkConfig:
    """The seed's random walk (module docstring)."""

    sigma: float = 20.0
    """Variance of each offset component [m^2], > 0 (seed: Sigma = sigma I; code's full system: 20)."""
    seed: int = 0
    """Seed of the planner's generator (one stream for the batch)."""
    max_resamples: int = 100
    """Draws after the first for a row whose leg would collide, in [0, 10000]; then it stays (offset 0)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if isinstance(self.sigma, bool) or not isinstance(self.sigma, int | float) or not math.isfinite(self.sigma):
            raise ValueError(f"{name}.sigma must be a finite number > 0 (a variance [m^2]); got {self.sigma!r}")
        check_range(f"{name}.sigma", self.sigma, 0.0, 1e6, low_open=True)
        r = self.max_resamples
        if not isinstance(r, int) or isinstance(r, bool) or not 0 <= r <= 10_000:
            raise ValueError(f"{name}.max_resamples must be an integer in [0, 10000]; got {r!r}")


class RandomWalk:
    """Seed 004's random-walk global planner: Gaussian waypoint offsets, resampled where the leg would collide."""

    reads = (Reads(ENV_ID, info=("max_offset_m", "waypoint_blocked")),)
    privileged = True
    """``waypoint_blocked`` tests a leg against the true world (the seed's resampling)."""

    def __init__(self, config: RandomWalkConfig | None = None) -> None:
        self.config = RandomWalkConfig() if config is None else config
        self.name = f"random-walk:{self.config.sigma:g}"
        self.rng = np.random.default_rng(self.config.seed)
        self.resampled = 0
        """Draws made again so far (legs that would have collided)."""
        self.gave_up = 0
        """Rows that stayed after ``max_resamples`` draws."""

    def reset(self) -> None:
        self.rng = np.random.default_rng(self.config.seed)
        self.resampled = self.gave_up = 0

    def act(self, obs: Any, info: Any = None) -> NDArray[np.float32]:
        m = float(_info(info, "max_offset_m", "RandomWalk"))
        blocked = _info(info, "waypoint_blocked", "RandomWalk")
        n = len(np.asarray(next(iter(obs.values())) if isinstance(obs, dict) else obs))
        std = math.sqrt(self.config.sigma)
        out = np.clip(self.rng.normal(0.0, std, (n, 2)), -m, m)
        bad = np.asarray(blocked(out), np.bool_)
        for _ in range(self.config.max_resamples):
            if not bad.any():
                break
            rows = np.flatnonzero(bad)
            self.resampled += len(rows)
            out[rows] = np.clip(self.rng.normal(0.0, std, (len(rows), 2)), -m, m)
            bad[rows] = np.asarray(blocked(out), np.bool_)[rows]
        self.gave_up += int(bad.sum())
        out[bad] = 0.0
        return out.astype(np.float32)


@dataclass(frozen=True)
class FrontierPlannerConfig:
    """The frontier planner (module docstring)."""

    min_cluster: int = 2
    """Frontier clusters (8-connected) of fewer cells are not goals, in [1, 1000]."""
    min_distance_cells: float = 1.5
    """Frontier cells this close to the drone's cell (centre to centre, cells) are not goals, in [0, 10]."""
    view_distance_m: float = 2.0
    """Goals whose open voxels all lie off the flight layer are not taken this close to the drone (centre to
    centre, horizontal) [m], in [0, 20]: the camera sees a voxel 1.3 m below it only 1.3 m ahead or farther
    (vertical field of view 90 deg), so such a goal is approached from farther off (the drone faces along its
    leg)."""
    max_tries: int = 2
    """A goal cell taken this many times in an episode is no goal for the rest of it (its open voxels could
    not be seen from where the legs end: the drone would swing between two such goals), in [1, 255]."""
    margin_m: float = 0.1
    """Extra clearance of the straight leg from obstacle voxels beyond the drone's radius [m], in [0, 2]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        c = self.min_cluster
        if not isinstance(c, int) or isinstance(c, bool) or not 1 <= c <= 1000:
            raise ValueError(f"{name}.min_cluster must be an integer in [1, 1000]; got {c!r}")
        check_range(f"{name}.min_distance_cells", self.min_distance_cells, 0.0, 10.0)
        check_range(f"{name}.view_distance_m", self.view_distance_m, 0.0, 20.0)
        t = self.max_tries
        if not isinstance(t, int) or isinstance(t, bool) or not 1 <= t <= 255:
            raise ValueError(f"{name}.max_tries must be an integer in [1, 255]; got {t!r}")
        check_range(f"{name}.margin_m", self.margin_m, 0.0, 2.0)


@nb.njit(cache=True)
def _open_columns(cells: NDArray[np.uint16], thr: NDArray[np.int64], layer: int, out: NDArray[np.uint8]) -> None:
    """``out[iy, ix]``: bit 1 when column (ix, iy) of one robot's map ``cells`` (Z, Y, X) holds an *open* voxel
    (module docstring) on ``layer``, bit 2 when on another layer. Open: not yet visible, occupied or visited,
    and either seen once already or 6-adjacent to a voxel seen (at least once) or visited and not occupied;
    unknown voxels enclosed by obstacles (inside walls, above the ceiling) are not."""
    nz, ny, nx = cells.shape
    out[:] = 0
    for iz in range(nz):
        bit = 1 if iz == layer else 2
        for iy in range(ny):
            for ix in range(nx):
                if out[iy, ix] & bit:
                    continue
                v = int(cells[iz, iy, ix])
                if (v & 15) == thr[0] or ((v >> 8) & 15) == thr[2] or ((v >> 4) & 15) == thr[1]:
                    continue
                if (v & 15) > 0:
                    out[iy, ix] |= bit
                    continue
                for d in range(6):
                    jz = iz + (1 if d == 0 else -1 if d == 1 else 0)
                    jy = iy + (1 if d == 2 else -1 if d == 3 else 0)
                    jx = ix + (1 if d == 4 else -1 if d == 5 else 0)
                    if 0 <= jz < nz and 0 <= jy < ny and 0 <= jx < nx:
                        w = int(cells[jz, jy, jx])
                        if ((w >> 8) & 15) != thr[2] and ((w & 15) > 0 or ((w >> 4) & 15) == thr[1]):
                            out[iy, ix] |= bit
                            break


@nb.njit(cache=True)
def _bfs_goal(
    grid: NDArray[np.uint8], goal: NDArray[np.int32], sx: int, sy: int, ignored: NDArray[np.bool_],
    parent: NDArray[np.int64],
) -> int:  # fmt: skip
    """Breadth-first search from cell (sx, sy) over free cells of ``grid`` (1; 8-connected, no corner cutting,
    the start expanded whatever it holds) to the nearest cell with ``goal > 0`` not ``ignored``; its flat index
    (``parent`` holds the tree, as :func:`~navrl.mapping.frontiers.bfs_frontier`'s), or -1."""
    ny, nx = grid.shape
    parent[:] = -1
    queue = np.empty(ny * nx, np.int64)
    start = sy * nx + sx
    parent[start], queue[0] = start, start
    head, tail = 0, 1
    while head < tail:
        c = queue[head]
        head += 1
        cy, cx = c // nx, c % nx
        if goal[cy, cx] > 0 and not ignored[cy, cx]:
            return c
        for d in range(8):
            jx, jy = cx + NEIGHBOUR_DX[d], cy + NEIGHBOUR_DY[d]
            if jx < 0 or jy < 0 or jx >= nx or jy >= ny or parent[jy * nx + jx] != -1 or grid[jy, jx] != 1:
                continue
            if d >= 4 and not (grid[cy, jx] == 1 and grid[jy, cx] == 1):
                continue
            parent[jy * nx + jx] = c
            queue[tail] = jy * nx + jx
            tail += 1
    return -1


@batch_kernel("px", min_parallel=8)
def frontier_waypoints(
    cells: NDArray[np.uint16],
    thr: NDArray[np.int64],
    layer: NDArray[np.int64],
    origin: NDArray[np.float64],
    c: float,
    px: NDArray[np.float64],
    py: NDArray[np.float64],
    max_offset: float,
    keep: float,
    min_cluster: int,
    min_distance: float,
    view_distance: float,
    tries: NDArray[np.uint8],
    max_tries: int,
    out: NDArray[np.float64],
    found: NDArray[np.bool_],
) -> None:
    """Row k's waypoint offset (module docstring) into ``out[k]``; ``found[k]``: a frontier was reachable."""
    ny, nx = cells.shape[2], cells.shape[3]
    reach = math.ceil(keep) + 1
    for k in nb.prange(len(px)):
        grid = np.zeros((ny, nx), np.uint8)
        for iy in range(ny):
            for ix in range(nx):
                v = cells[k, layer[k], iy, ix]
                if ((v >> 8) & 15) == thr[2]:
                    grid[iy, ix] = 2
                elif (v & 15) > 0 or ((v >> 4) & 15) == thr[1]:
                    grid[iy, ix] = 1
        ax, ay = (px[k] - origin[k, 0]) / c, (py[k] - origin[k, 1]) / c
        sx, sy = min(max(math.floor(ax), 0), nx - 1), min(max(math.floor(ay), 0), ny - 1)
        for iy in range(max(sy - 1, 0), min(sy + 2, ny)):  # the drone's surroundings (module docstring)
            for ix in range(max(sx - 1, 0), min(sx + 2, nx)):
                if grid[iy, ix] == 0:
                    grid[iy, ix] = 1
        open_col = np.empty((ny, nx), np.uint8)
        _open_columns(cells[k], thr, layer[k], open_col)
        kind = np.zeros((ny, nx), np.uint8)  # bit 1: a frontier of the flight layer, bit 2: of another layer
        for iy in range(ny):
            for ix in range(nx):
                if grid[iy, ix] != 1:
                    continue
                for d in range(-1, 4):  # its own column, then the four axial neighbours
                    jx = ix + (0 if d < 0 else NEIGHBOUR_DX[d])
                    jy = iy + (0 if d < 0 else NEIGHBOUR_DY[d])
                    if 0 <= jx < nx and 0 <= jy < ny:
                        kind[iy, ix] |= open_col[jy, jx]
        goal = np.empty((ny, nx), np.int32)
        ignored = np.zeros((ny, nx), np.bool_)
        parent = np.empty(ny * nx, np.int64)
        target = -1
        for phase in range(3):  # flight-layer goals beyond min_distance, then near ones, then other layers'
            bit = 2 if phase == 2 else 1
            near = view_distance if phase == 2 else min_distance if phase == 0 else 0.0
            label8((kind & bit) > 0, min_cluster, goal)
            r = math.ceil(near)
            ignored[:] = False
            for iy in range(max(sy - r, 0), min(sy + r + 1, ny)):
                for ix in range(max(sx - r, 0), min(sx + r + 1, nx)):
                    ignored[iy, ix] = (ix - sx) ** 2 + (iy - sy) ** 2 <= near * near
            ignored[sy, sx] = True
            for iy in range(ny):
                for ix in range(nx):
                    if tries[k, iy, ix] >= max_tries:
                        ignored[iy, ix] = True
            target = _bfs_goal(grid, goal, sx, sy, ignored, parent)
            if target >= 0:
                break
        out[k, 0], out[k, 1], found[k] = 0.0, 0.0, target >= 0
        if target < 0:
            continue
        path = np.empty((ny * nx, 2), np.int32)
        length = trace_path(parent, target, nx, path)
        best = 1
        for j in range(length - 1, 0, -1):
            bx, by = path[j, 0] + 0.5, path[j, 1] + 0.5
            if abs(bx - ax) * c > max_offset or abs(by - ay) * c > max_offset:
                continue
            if segment_clear(grid, ax, ay, bx, by, keep, reach):
                best = j
                break
        if best == length - 1:  # the leg ends at the goal: one try of it
            tries[k, target // nx, target % nx] += 1
        dx, dy = (path[best, 0] + 0.5 - ax) * c, (path[best, 1] + 0.5 - ay) * c
        out[k, 0], out[k, 1] = min(max(dx, -max_offset), max_offset), min(max(dy, -max_offset), max_offset)


class FrontierPlanner:
    """Nearest-frontier global planner on the drone's own voxel map (module docstring); knows no ground truth."""

    reads = (
        Reads(
            ENV_ID,
            info=(
                "pose",
                "new_episode",
                "flight_z_m",
                "max_offset_m",
                "radius_m",
                f"{MAP}_cells",
                f"{MAP}_thresholds",
                f"{MAP}_origin_m",
                f"{MAP}_cell_m",
            ),
        ),
    )
    privileged = False

    def __init__(self, config: FrontierPlannerConfig | None = None) -> None:
        self.config = FrontierPlannerConfig() if config is None else config
        self.name = "waypoint-frontier"
        self.found = np.zeros(0, np.bool_)
        """(N,) whether each row had a reachable frontier at the last call (False: it stays, done)."""
        self.tries = np.zeros((0, 0, 0), np.uint8)
        """(N, Y, X) times each row took each map cell as its goal in the current episode (``max_tries``)."""

    def reset(self) -> None:
        self.found = np.zeros(0, np.bool_)
        self.tries = np.zeros((0, 0, 0), np.uint8)

    def act(self, obs: Any, info: Any = None) -> NDArray[np.float32]:
        who = "FrontierPlanner"
        cells = _info(info, f"{MAP}_cells", who)
        thr = np.ascontiguousarray(_info(info, f"{MAP}_thresholds", who), np.int64)
        origin = np.ascontiguousarray(_info(info, f"{MAP}_origin_m", who), np.float64)
        cxy, cz = _info(info, f"{MAP}_cell_m", who)
        pose = np.asarray(_info(info, "pose", who), np.float64)
        z = float(_info(info, "flight_z_m", who))
        n = len(pose)
        layer = np.clip(np.floor((z - origin[:, 2]) / cz).astype(np.int64), 0, cells.shape[1] - 1)
        keep = (float(_info(info, "radius_m", who)) + self.config.margin_m) / cxy
        out, self.found = np.zeros((n, 2)), np.zeros(n, np.bool_)
        if self.tries.shape != (n, *cells.shape[2:]):
            self.tries = np.zeros((n, *cells.shape[2:]), np.uint8)
        self.tries[np.asarray(_info(info, "new_episode", who), np.bool_)] = 0
        frontier_waypoints(
            cells, thr, layer, origin, float(cxy), np.ascontiguousarray(pose[:, 0]), np.ascontiguousarray(pose[:, 1]),
            float(_info(info, "max_offset_m", who)), keep, self.config.min_cluster,
            float(self.config.min_distance_cells), float(self.config.view_distance_m / cxy), self.tries,
            self.config.max_tries, out, self.found,
        )  # fmt: skip
        return out.astype(np.float32)


__all__ = ["FrontierPlanner", "FrontierPlannerConfig", "RandomWalk", "RandomWalkConfig", "frontier_waypoints"]
