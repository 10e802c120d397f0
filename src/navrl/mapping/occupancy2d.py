"""A 2D traversability grid built from depth images at flight height (seed 001, §4.2.2), and its egocentric crop.

Every step, each robot's depth image (:class:`~navrl.sensors.camera.DepthCamera`) becomes a point
cloud through the camera's intrinsics and the pose it was rendered from; pixels with no return
(depth at the camera's maximum range) are dropped. Points within ``height_tol_m`` of the flight
height (the camera's z) mark their map cell **obstacle**, for good (obstacles are never cleared:
the seed's conservative merge); points below that band (the floor, low furniture) mark their
cell **traversable**; points above it (the ceiling) say nothing about flight height. Then one 2D
ray per image column, from the drone along that column's direction, marks the cells it crosses
**hovered traversable** up to the first obstacle cell of the map or the camera's range
(horizontal): the space the drone flies through but cannot see below itself (the seed's ray
tracing; the drone's own cell is marked and never stops a ray, since at 0.4 m it often holds the
wall beside it).

Each point is binned 1 mm beyond its depth along its ray (:data:`SURFACE_DEPTH_M`), inside the
surface it hit: plan faces lie on map cell boundaries (doorway jambs, walls on the 0.4 m grid),
and rounding would put about half the points of such a face into the free cell in front of it (a
doorway's cells marked obstacle, for good, seal its room in the map).

Values: 0 unknown, 1 traversable (seen), 2 obstacle, 3 hovered traversable; a cell only moves up
the order 0 < 3 < 1 < 2. The seed tells hovered from seen only in its pictures; the observation
(:meth:`OccupancyGrid2D.crop`) merges them. The seed's map grows as the drone explores; here each
robot owns a fixed array covering the world's bounds (``env.worlds.bounds_m``, which the cell
size must divide), which holds the same cells. Cell (ix, iy) of ``grid[row, iy, ix]`` covers
``[x0 + ix * c, x0 + (ix + 1) * c) x [y0 + iy * c, ...)``.

``known`` is the area [m^2] of cells that are not unknown (the seed's A_t, in m^2); ``coverage``
is the fraction of the world's ground-truth reachable cells (``env.worlds.reachable(row)``, bool
on this grid) that are known: a reachable cell seen as an obstacle counts too, since it is mapped.
Both are counted in the update kernel as cells change, so reading them costs nothing.

Crop: one-hot uint8 ``(4, C, C)`` of channels unknown, traversable (1 or 3), obstacle, drone,
centred on the drone at the map's cell size. Heading-up (default): row 0 is ahead of the drone and
column 0 on its left, the grid sampled at the nearest cell (so it turns with the drone);
``north_up``: row 0 is north (+y) and column 0 west (-x), which is the grid slice around the
drone's cell flipped to image rows. Outside the map reads unknown; the centre pixel is the drone.

Kernels are numba (``prange`` over robots): the update walks 3,072 pixels and 64 rays per robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Map
from navrl.core.config import check_range
from navrl.core.kernels import batch_kernel
from navrl.sensors.camera import DepthCamera, plan_stack

UNKNOWN, TRAVERSABLE, OBSTACLE, HOVERED = 0, 1, 2, 3
"""Cell values of the grid (HOVERED: traversable, reached by ray tracing only)."""
CROP_CHANNELS = ("unknown", "traversable", "obstacle", "drone")
"""Channels of the one-hot crop."""
SURFACE_DEPTH_M = 1e-3
"""A point is binned this far beyond its depth along its ray, inside the surface it hit [m] (module docstring)."""


@dataclass(frozen=True)
class OccupancyGrid2DConfig:
    """Cell size, height band and crop of the traversability map (seed 001: 0.4 m cells, a 61 x 61 crop)."""

    cell_m: float = 0.4
    """Map cell size [m], in (0, 2]; it must divide the world's size (seed 001: 0.4)."""
    height_tol_m: float = 0.2
    """Points within this of the flight height [m] are obstacles, in (0, ceiling / 2) (the seed gives none)."""
    crop_size: int = 61
    """Side C of the egocentric crop [cells], odd, in [1, 201] (seed 001: 61; 41 for the small task)."""
    north_up: bool = False
    """Crop with north up instead of heading-up (the seed does not say whether its crop turns)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.cell_m", self.cell_m, 0.0, 2.0, low_open=True)
        check_range(f"{name}.height_tol_m", self.height_tol_m, 0.0, 100.0, low_open=True)
        c = self.crop_size
        if not isinstance(c, int | np.integer) or isinstance(c, bool) or not 1 <= c <= 201 or c % 2 == 0:
            raise ValueError(f"{name}.crop_size must be an odd integer in [1, 201]; got {c!r}")
        if not isinstance(self.north_up, bool):
            raise ValueError(f"{name}.north_up must be a bool; got {self.north_up!r}")


@nb.njit(cache=True)
def _integrate_one(
    g: NDArray[np.uint8],
    reach: NDArray[np.bool_],
    counts: NDArray[np.int64],
    x0: float,
    y0: float,
    cell: float,
    depth: NDArray[np.float32],
    pose: NDArray[np.float64],
    col_tan: NDArray[np.float64],
    row_tan: NDArray[np.float64],
    max_range: float,
    tol: float,
    ray_range: float,
) -> None:
    """One robot's view into its grid ``g`` (module docstring); ``counts`` += (newly known, newly known reachable)."""
    ny, nx = g.shape
    x, y = pose[0], pose[1]  # the band is relative to the camera's height pose[3]
    cos_yaw, sin_yaw = math.cos(pose[2]), math.sin(pose[2])
    known = known_reachable = 0
    for j in range(col_tan.shape[0]):  # the point cloud
        ex = cos_yaw - sin_yaw * col_tan[j]  # horizontal offset per metre of depth
        ey = sin_yaw + cos_yaw * col_tan[j]
        for r in range(row_tan.shape[0]):
            d = depth[r, j]
            if d >= max_range:
                continue  # no return
            dz = row_tan[r] * d
            if dz > tol:
                continue  # above the band: the ceiling says nothing about flight height
            db = d + SURFACE_DEPTH_M  # bin the point just behind the surface it hit (module docstring)
            mx = math.floor((x + db * ex - x0) / cell)
            my = math.floor((y + db * ey - y0) / cell)
            if 0 <= mx < nx and 0 <= my < ny:
                # raise the cell in the order 0 < 3 < 1 < 2, written out: a helper (inlined or not) and
                # counters kept in an array made this loop 2.5-5x slower
                v = OBSTACLE if dz >= -tol else TRAVERSABLE
                old = g[my, mx]
                if old == UNKNOWN:
                    g[my, mx] = v
                    known += 1
                    if reach[my, mx]:
                        known_reachable += 1
                elif old == HOVERED or (old == TRAVERSABLE and v == OBSTACLE):
                    g[my, mx] = v
    px, py = (x - x0) / cell, (y - y0) / cell  # the hovered rays, in cells
    ix0, iy0 = math.floor(px), math.floor(py)
    if not (0 <= ix0 < nx and 0 <= iy0 < ny):
        counts[0] += known
        counts[1] += known_reachable
        return
    if g[iy0, ix0] == UNKNOWN:  # hovered is the lowest known value: it only fills unknown cells
        g[iy0, ix0] = HOVERED
        known += 1
        known_reachable += reach[iy0, ix0]
    reach_cells = ray_range / cell
    for j in range(col_tan.shape[0]):
        norm = math.sqrt(1.0 + col_tan[j] * col_tan[j])
        dx = (cos_yaw - sin_yaw * col_tan[j]) / norm
        dy = (sin_yaw + cos_yaw * col_tan[j]) / norm
        ix, iy = ix0, iy0
        if dx > 0.0:
            step_x, t_max_x, t_delta_x = 1, (ix + 1 - px) / dx, 1.0 / dx
        elif dx < 0.0:
            step_x, t_max_x, t_delta_x = -1, (ix - px) / dx, -1.0 / dx
        else:
            step_x, t_max_x, t_delta_x = 0, math.inf, math.inf
        if dy > 0.0:
            step_y, t_max_y, t_delta_y = 1, (iy + 1 - py) / dy, 1.0 / dy
        elif dy < 0.0:
            step_y, t_max_y, t_delta_y = -1, (iy - py) / dy, -1.0 / dy
        else:
            step_y, t_max_y, t_delta_y = 0, math.inf, math.inf
        while True:
            if t_max_x < t_max_y:
                t = t_max_x
                ix += step_x
                t_max_x += t_delta_x
            else:
                t = t_max_y
                iy += step_y
                t_max_y += t_delta_y
            if t > reach_cells or ix < 0 or ix >= nx or iy < 0 or iy >= ny or g[iy, ix] == OBSTACLE:
                break
            if g[iy, ix] == UNKNOWN:
                g[iy, ix] = HOVERED
                known += 1
                known_reachable += reach[iy, ix]
    counts[0] += known
    counts[1] += known_reachable


@batch_kernel("rows", min_parallel=8)
def integrate_views(
    grid: NDArray[np.uint8],
    reachable: NDArray[np.bool_],
    counts: NDArray[np.int64],
    x0: float,
    y0: float,
    cell: float,
    depth: NDArray[np.float32],
    pose: NDArray[np.float64],
    rows: NDArray[np.int64],
    col_tan: NDArray[np.float64],
    row_tan: NDArray[np.float64],
    max_range: float,
    tol: float,
    ray_range: float,
) -> None:
    """Integrate the views ``depth[i]`` (H, W) taken from ``pose[i]`` (x, y, yaw, z) into ``grid[i]`` for i in ``rows``.

    ``counts[i]`` (2,) grows by the cells that became known and known-and-reachable (``reachable[i]``).
    """
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        g, reach, cnt, view, at = grid[i], reachable[i], counts[i], depth[i], pose[i]
        _integrate_one(g, reach, cnt, x0, y0, cell, view, at, col_tan, row_tan, max_range, tol, ray_range)


@batch_kernel("rows", min_parallel=16)
def crop_maps(
    grid: NDArray[np.uint8],
    x0: float,
    y0: float,
    cell: float,
    pose: NDArray[np.float64],
    rows: NDArray[np.int64],
    north_up: bool,
    out: NDArray[np.uint8],
) -> None:
    """``out[k]`` (4, C, C): the one-hot crop of ``grid[rows[k]]`` around ``pose[rows[k]]`` (module docstring)."""
    ny, nx = grid.shape[1], grid.shape[2]
    size = out.shape[2]
    half = size // 2
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        g = grid[i]
        if north_up:
            c, s = 0.0, 1.0  # exact: a rotation by pi / 2 in floating point would shift boundary cells
        else:
            c, s = math.cos(pose[i, 2]), math.sin(pose[i, 2])
        px, py = (pose[i, 0] - x0) / cell, (pose[i, 1] - y0) / cell
        out[k] = 0
        for r in range(size):
            ahead = half - r  # [cells]
            for q in range(size):
                left = half - q
                mx = math.floor(px + ahead * c - left * s)
                my = math.floor(py + ahead * s + left * c)
                v = g[my, mx] if 0 <= mx < nx and 0 <= my < ny else UNKNOWN
                ch = 0 if v == UNKNOWN else (2 if v == OBSTACLE else 1)
                out[k, ch, r, q] = 1
        out[k, :, half, half] = 0
        out[k, 3, half, half] = 1


class OccupancyGrid2D(Map):
    """The traversability map of every robot, fed by ``camera`` (module docstring).

    ``grid`` (N, Hm, Wm) uint8 holds the cell values; ``crop(env, rows)`` is the observation,
    ``crop_space(env)`` its space (for :class:`~navrl.sensors.map_view.MapCropSensor`).
    """

    def __init__(self, config: OccupancyGrid2DConfig, camera: DepthCamera, name: str = "map") -> None:
        self.config = config
        self.camera = camera
        self.name = name
        self.grid = np.zeros((0, 0, 0), np.uint8)
        """(N, Hm, Wm) cell values of every robot's map (0 unknown, 1 traversable, 2 obstacle, 3 hovered)."""
        self.origin_m = (0.0, 0.0)
        """World (x, y) of the corner of cell [0, 0] [m]."""
        self._counts = np.zeros((0, 2), np.int64)  # known cells, known reachable cells
        self._reachable = np.zeros((0, 0, 0), np.bool_)
        self._reachable_cells = np.zeros(0, np.int64)
        self._has_truth = False
        self._all = np.zeros(0, np.int64)

    @property
    def shape(self) -> tuple[int, int]:
        """(Hm, Wm) cells of one robot's map."""
        return self.grid.shape[1], self.grid.shape[2]

    def bind(self, env: ComposedEnv) -> None:
        c, n = self.config, env.num_envs
        x0, y0, x1, y1 = env.worlds.bounds_m
        cells = []
        for side, length in (("y", y1 - y0), ("x", x1 - x0)):
            k = length / c.cell_m
            if length <= 0 or abs(k - round(k)) > 1e-6:
                raise ValueError(
                    f"OccupancyGrid2DConfig.cell_m must divide the world's size ({length:g} m in {side}); "
                    f"got {c.cell_m!r}"
                )
            cells.append(round(k))
        stack = getattr(env.worlds, "stack", None)
        if stack is not None and not c.height_tol_m < 0.5 * plan_stack(stack).ceiling_m:
            raise ValueError(
                f"OccupancyGrid2DConfig.height_tol_m must be below half the ceiling "
                f"({0.5 * plan_stack(stack).ceiling_m:g} m); got {c.height_tol_m!r}"
            )
        self.origin_m = (float(x0), float(y0))
        self.grid = np.zeros((n, *cells), np.uint8)
        self._counts = np.zeros((n, 2), np.int64)
        self._has_truth = callable(getattr(env.worlds, "reachable", None))
        self._reachable = np.zeros((n, *cells), np.bool_)
        self._reachable_cells = np.zeros(n, np.int64)
        self._all = np.arange(n, dtype=np.int64)

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        rows = np.asarray(rows, np.int64)
        self.grid[rows] = UNKNOWN
        self._counts[rows] = 0
        if self._has_truth:
            hm, wm = self.shape
            for i in rows.tolist():
                truth = np.asarray(env.worlds.reachable(i), np.bool_)  # type: ignore[attr-defined]
                if truth.ndim != 2 or truth.shape[0] > hm or truth.shape[1] > wm:
                    raise ValueError(
                        f"worlds.reachable({i}) must be a bool grid of at most {(hm, wm)}; got {truth.shape}"
                    )
                self._reachable[i] = False  # a smaller plan at the same origin: padded with unreachable cells
                self._reachable[i, : truth.shape[0], : truth.shape[1]] = truth
                self._reachable_cells[i] = int(truth.sum())
        self._integrate(rows)

    def update(self, env: ComposedEnv) -> None:
        self._integrate(self._all)

    def _integrate(self, rows: NDArray[np.int64]) -> None:
        if rows.size == 0:
            return
        cam = self.camera
        cc = cam.config
        maps = self.grid, self._reachable, self._counts, *self.origin_m, self.config.cell_m
        view = cam._col_tan, cam._row_tan, cc.max_range_m, self.config.height_tol_m, cc.max_range_m
        integrate_views(*maps, cam.depth, cam.pose, rows, *view)

    def known(self, env: ComposedEnv) -> NDArray[np.float64]:
        """(N,) known area [m^2]: cells traversable, hovered or obstacle times the cell area."""
        return self._counts[:, 0].astype(np.float64) * self.config.cell_m**2

    def coverage(self, env: ComposedEnv) -> NDArray[np.float64] | None:
        """(N,) fraction of the world's reachable cells known; None when the world gives no ``reachable``."""
        if not self._has_truth:
            return None
        return self._counts[:, 1].astype(np.float64) / np.maximum(self._reachable_cells, 1)

    def crop_space(self, env: ComposedEnv) -> gym.spaces.Box:
        c = self.config.crop_size
        return gym.spaces.Box(0, 1, (len(CROP_CHANNELS), c, c), np.uint8)

    def crop(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.uint8]:
        sel = self._all if rows is None else np.asarray(rows, np.int64)
        c = self.config.crop_size
        out = np.empty((len(sel), len(CROP_CHANNELS), c, c), np.uint8)
        pose = np.ascontiguousarray(env.state.pose, np.float64)
        crop_maps(self.grid, *self.origin_m, self.config.cell_m, pose, sel, self.config.north_up, out)
        return out

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``{name}_grid`` (N, Hm, Wm) the cell values (what the robot knows, not privileged); ``{name}_cell_m``;
        ``{name}_origin_m`` (x0, y0) of cell [0, 0]."""
        return {
            f"{self.name}_grid": self.grid,
            f"{self.name}_cell_m": self.config.cell_m,
            f"{self.name}_origin_m": self.origin_m,
        }
