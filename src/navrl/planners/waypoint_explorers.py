"""Global planners of ``navrl/WaypointExplore-v0`` (seed 004 §3.5, §4.5): a random walk and a frontier planner.

Both give waypoint offsets (dx, dy) [m], batched, clipped to the env's action box (``max_offset_m``).

- :class:`RandomWalk` (the seed's baseline, Fig. 4.5b / 4.7b): offsets ~ N(0, sigma I), sigma a
  *variance* (the seed's Sigma = sigma I; the standard deviation per axis is sqrt(sigma)), clipped to
  the box; a row whose leg the naive navigator would stop before a collision draws again ("the
  waypoint was resampled if it was not reachable", §3.5.2), at most ``max_resamples`` times, after
  which it stays where it is (offset 0, a leg of no step: 0 reward, no collision). The seed's code
  resamples against its map of the true walls; here against the navigator's own test
  (``planner_info()["waypoint_blocked"]``), which is privileged.
- :class:`FrontierPlanner` (a classical reference the seed did not have; Yamauchi 1997): on the flight
  layer of the drone's *own* voxel map (occupied -> obstacle, seen at least once (a visible detection, below
  the threshold too: the office needs two) or visited -> free, else unknown), a
  breadth-first search (:func:`navrl.mapping.frontiers.bfs_frontier`, 8-connected, no corner cutting)
  (the 8 cells around the drone's count as free unless occupied: the env gives the map the obstacles
  near the drone, and the first view of a drone beside a voxel edge can miss its neighbours) to the
  nearest frontier cell (free with a 4-adjacent unknown cell) of a cluster of at least
  ``min_cluster`` cells, frontier cells within ``min_distance_cells`` of the drone not counted (the
  drone faces along its leg, so one beside it stays unknown until it flies there); the waypoint is the
  centre of the farthest cell of the path whose straight segment from the drone runs through known free
  cells at least ``radius_m + margin_m`` from obstacles (:func:`~navrl.mapping.frontiers.segment_clear`)
  and lies in the box, else the next path cell. No frontier reachable: offset 0 (done). One numba
  kernel over robots.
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
from navrl.mapping.frontiers import bfs_frontier, segment_clear, trace_path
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
    margin_m: float = 0.1
    """Extra clearance of the straight leg from obstacle voxels beyond the drone's radius [m], in [0, 2]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        c = self.min_cluster
        if not isinstance(c, int) or isinstance(c, bool) or not 1 <= c <= 1000:
            raise ValueError(f"{name}.min_cluster must be an integer in [1, 1000]; got {c!r}")
        check_range(f"{name}.min_distance_cells", self.min_distance_cells, 0.0, 10.0)
        check_range(f"{name}.margin_m", self.margin_m, 0.0, 2.0)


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
        ignored = np.zeros((ny, nx), np.bool_)
        r = math.ceil(min_distance)
        for iy in range(max(sy - r, 0), min(sy + r + 1, ny)):
            for ix in range(max(sx - r, 0), min(sx + r + 1, nx)):
                ignored[iy, ix] = (ix - sx) ** 2 + (iy - sy) ** 2 <= min_distance * min_distance
        parent = np.empty(ny * nx, np.int64)
        goal = bfs_frontier(grid, sx, sy, 0.0, False, min_cluster, ignored, parent)
        out[k, 0], out[k, 1], found[k] = 0.0, 0.0, goal >= 0
        if goal < 0:
            continue
        path = np.empty((ny * nx, 2), np.int32)
        length = trace_path(parent, goal, nx, path)
        if length < 2:
            continue
        best = 1
        for j in range(length - 1, 0, -1):
            bx, by = path[j, 0] + 0.5, path[j, 1] + 0.5
            if abs(bx - ax) * c > max_offset or abs(by - ay) * c > max_offset:
                continue
            if segment_clear(grid, ax, ay, bx, by, keep, reach):
                best = j
                break
        dx, dy = (path[best, 0] + 0.5 - ax) * c, (path[best, 1] + 0.5 - ay) * c
        out[k, 0], out[k, 1] = min(max(dx, -max_offset), max_offset), min(max(dy, -max_offset), max_offset)


class FrontierPlanner:
    """Nearest-frontier global planner on the drone's own voxel map (module docstring); knows no ground truth."""

    reads = (
        Reads(
            ENV_ID,
            info=(
                "pose",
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

    def reset(self) -> None:
        self.found = np.zeros(0, np.bool_)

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
        frontier_waypoints(
            cells, thr, layer, origin, float(cxy), np.ascontiguousarray(pose[:, 0]), np.ascontiguousarray(pose[:, 1]),
            float(_info(info, "max_offset_m", who)), keep, self.config.min_cluster,
            float(self.config.min_distance_cells), out, self.found,
        )  # fmt: skip
        return out.astype(np.float32)


__all__ = ["FrontierPlanner", "FrontierPlannerConfig", "RandomWalk", "RandomWalkConfig", "frontier_waypoints"]
