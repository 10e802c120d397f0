"""2D occupancy-grid worlds with random rectangular obstacles (seed 002, section 3.1 and Table 4.1).

A world is a grid of ``resolution_m`` cells over ``bounds_m`` (60 m x 60 m at 0.5 m: 120 x 120
cells); a cell holds 1 where an obstacle is and 0 where the robot may drive. Obstacles are
axis-aligned rectangles whose corners lie on cell boundaries, so the grid *is* the world, not
an approximation of it: a ray cast through the grid (:mod:`navrl.sensors.lidar2d`) returns the
exact distance to the rectangles, which the tests check against shapely.

World ids: world ``k`` of a config is drawn from ``numpy.random.default_rng([seed, k])`` and
nothing else, so a world id names the same layout wherever it is used (test sets store ids).
Grids are stored ``grid[iy, ix]`` (row = y, column = x), cell ``(ix, iy)`` covering
``[x0 + ix * r, x0 + (ix + 1) * r) x [y0 + iy * r, y0 + (iy + 1) * r)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_interval, check_range
from navrl.core.kernels import batch_kernel

_MAX_CELLS = 20_000
"""Grid cells per side at most (a 20,000 x 20,000 grid is 400 MB per robot)."""
_CANDIDATE_FACTOR = 4
"""Obstacle candidates drawn per wanted obstacle in one block (most pass the goal-clearance test)."""


@dataclass(frozen=True)
class OccupancyWorldConfig:
    """Map bounds, grid resolution and obstacle generator of an occupancy-grid world (Table 4.1)."""

    bounds_m: tuple[float, float, float, float] = (-30.0, -30.0, 30.0, 30.0)
    """(x_min, y_min, x_max, y_max) of the map [m] (seed 002: [(-30, -30), (30, 30)])."""
    resolution_m: float = 0.5
    """Grid cell size [m] (seed 002: 0.5); the map size must be a whole number of cells."""
    obstacles: int = 15
    """Rectangular obstacles per world, in [0, 200] (seed 002: 0 to 15 by scenario)."""
    obstacle_size_m: tuple[float, float] = (1.0, 4.0)
    """Range of each side of an obstacle [m], rounded to whole cells (the seed does not say; this
    makes 15 obstacles cover about 2 % of the map, which matches its Figure 3.1)."""
    clear_radius_m: float = 2.0
    """No obstacle comes closer than this to the keep-clear point (the goal) [m], so every world
    can be solved; >= 0."""
    seed: int = 0
    """World seed: world k is drawn from ``default_rng([seed, k])``; test sets use their own."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        x0, y0, x1, y1 = self.bounds_m if len(self.bounds_m) == 4 else (0.0, 0.0, 0.0, 0.0)
        if len(self.bounds_m) != 4 or not all(math.isfinite(v) for v in self.bounds_m) or x1 <= x0 or y1 <= y0:
            raise ValueError(
                f"{name}.bounds_m must be (x_min, y_min, x_max, y_max) with min < max; got {self.bounds_m!r}"
            )
        check_range(f"{name}.resolution_m", self.resolution_m, 0.0, min(x1 - x0, y1 - y0), low_open=True)
        for side, length in (("x", x1 - x0), ("y", y1 - y0)):
            cells = length / self.resolution_m
            if not cells <= _MAX_CELLS:  # inf for 5e-324 m cells
                raise ValueError(
                    f"{name}.resolution_m must give at most {_MAX_CELLS} cells per side; got {cells:.3g} in {side} "
                    f"from bounds_m={self.bounds_m!r}, resolution_m={self.resolution_m!r}"
                )
            if abs(cells - round(cells)) > 1e-6:
                raise ValueError(
                    f"{name}.bounds_m must span a whole number of {self.resolution_m} m cells in {side}; got {length} m"
                )
        if not isinstance(self.obstacles, int) or isinstance(self.obstacles, bool) or not 0 <= self.obstacles <= 200:
            raise ValueError(f"{name}.obstacles must be an integer in [0, 200]; got {self.obstacles!r}")
        check_interval(f"{name}.obstacle_size_m", self.obstacle_size_m, self.resolution_m, min(x1 - x0, y1 - y0))
        check_range(f"{name}.clear_radius_m", self.clear_radius_m, 0.0, 0.25 * min(x1 - x0, y1 - y0))
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"{name}.seed must be an integer >= 0; got {self.seed!r}")

    @property
    def shape(self) -> tuple[int, int]:
        """(rows = y cells, columns = x cells) of the grid."""
        x0, y0, x1, y1 = self.bounds_m
        return round((y1 - y0) / self.resolution_m), round((x1 - x0) / self.resolution_m)

    @property
    def origin(self) -> tuple[float, float]:
        return self.bounds_m[0], self.bounds_m[1]


def obstacle_cells(config: OccupancyWorldConfig, world_id: int, keep_clear: tuple[float, float]) -> NDArray[np.int64]:
    """The obstacles of world ``world_id`` as cell rectangles ``(K, 4)``: ix0, iy0, ix1, iy1 (end exclusive).

    Rectangles may overlap (seed 002 places them independently); none comes within
    ``clear_radius_m`` of ``keep_clear``. Candidates are drawn in blocks of
    ``4 * obstacles`` and the first ``obstacles`` that pass are kept, so the result depends on
    the config and ``world_id`` only.
    """
    if not isinstance(world_id, int | np.integer) or world_id < 0:
        raise ValueError(f"world id must be an integer >= 0; got {world_id!r}")
    k = config.obstacles
    out = np.zeros((k, 4), np.int64)
    if k == 0:
        return out
    rng = np.random.default_rng([config.seed, int(world_id)])
    ny, nx = config.shape
    r = config.resolution_m
    lo = max(1, math.ceil(config.obstacle_size_m[0] / r - 1e-9))
    hi = max(lo, math.floor(config.obstacle_size_m[1] / r + 1e-9))
    gx = (keep_clear[0] - config.origin[0]) / r
    gy = (keep_clear[1] - config.origin[1]) / r
    clear = config.clear_radius_m / r
    if _draw_obstacles(rng, lo, hi, nx, ny, gx, gy, clear, out):
        return out
    raise RuntimeError(f"could not place {k} obstacles clear of {keep_clear}; the map is too small")  # pragma: no cover


@nb.njit(cache=True)
def _draw_obstacles(
    rng: np.random.Generator,
    lo: int,
    hi: int,
    nx: int,
    ny: int,
    gx: float,
    gy: float,
    clear: float,
    out: NDArray[np.int64],
) -> bool:
    """:func:`obstacle_cells`' search, compiled: blocks of ``4 K`` candidates (numba's ``Generator.integers``
    draws NumPy's numbers, element by element as NumPy does for an array bound); False if 1,000 blocks fail."""
    k = out.shape[0]
    m = _CANDIDATE_FACTOR * k
    found = 0
    for _ in range(1000):
        w = rng.integers(lo, hi + 1, size=m)
        h = rng.integers(lo, hi + 1, size=m)
        ix0 = np.empty(m, np.int64)
        iy0 = np.empty(m, np.int64)
        for i in range(m):
            ix0[i] = rng.integers(0, nx - w[i] + 1)
        for i in range(m):
            iy0[i] = rng.integers(0, ny - h[i] + 1)
        for i in range(m):
            if found == k:
                break
            dx = max(max(ix0[i] - gx, 0.0), gx - (ix0[i] + w[i]))
            dy = max(max(iy0[i] - gy, 0.0), gy - (iy0[i] + h[i]))
            if math.hypot(dx, dy) >= clear:
                out[found, 0], out[found, 1] = ix0[i], iy0[i]
                out[found, 2], out[found, 3] = ix0[i] + w[i], iy0[i] + h[i]
                found += 1
        if found == k:
            return True
    return False


def check_obstacles_fit(config: OccupancyWorldConfig, keep_clear: tuple[float, float], where: str) -> None:
    """Raise ``ValueError`` when not even the smallest obstacle fits anywhere on the map at least
    ``clear_radius_m`` from ``keep_clear`` (``obstacle_cells`` would search in vain). The distance of
    a point to a rectangle moved over the map is convex in the move, so its largest value is at a corner
    placement: checking the four corners decides."""
    if config.obstacles == 0:
        return
    ny, nx = config.shape
    r = config.resolution_m
    lo = max(1, math.ceil(config.obstacle_size_m[0] / r - 1e-9))
    if lo > min(nx, ny):
        raise ValueError(
            f"{where}.obstacle_size_m={config.obstacle_size_m!r} is larger than the map {config.bounds_m!r}"
        )
    gx = (keep_clear[0] - config.origin[0]) / r
    gy = (keep_clear[1] - config.origin[1]) / r
    best = 0.0
    for ix0 in (0, nx - lo):
        for iy0 in (0, ny - lo):
            dx = max(ix0 - gx, 0.0, gx - (ix0 + lo))
            dy = max(iy0 - gy, 0.0, gy - (iy0 + lo))
            best = max(best, math.hypot(dx, dy))
    if best < config.clear_radius_m / r:
        raise ValueError(
            f"{where}: no obstacle of obstacle_size_m min {config.obstacle_size_m[0]!r} m fits on the map "
            f"{config.bounds_m!r} at least clear_radius_m={config.clear_radius_m!r} m from the goal {keep_clear!r}; "
            "use smaller obstacles, fewer (obstacles=0) or a smaller clear_radius_m"
        )


def rects_m(config: OccupancyWorldConfig, cells: NDArray[np.int64]) -> NDArray[np.float64]:
    """Cell rectangles as metric ones ``(K, 4)``: x_min, y_min, x_max, y_max [m]."""
    r = config.resolution_m
    x0, y0 = config.origin
    return np.asarray(cells, np.float64) * r + np.array([x0, y0, x0, y0])


@batch_kernel("rows", min_parallel=64)
def rasterize(grids: NDArray[np.uint8], rows: NDArray[np.int64], cells: NDArray[np.int64]) -> None:
    """Write the obstacles ``cells[k]`` (K, 4) into ``grids[rows[k]]`` (cleared first)."""
    for k in nb.prange(rows.shape[0]):
        g = grids[rows[k]]
        g[:, :] = 0
        for j in range(cells.shape[1]):
            ix0, iy0, ix1, iy1 = cells[k, j, 0], cells[k, j, 1], cells[k, j, 2], cells[k, j, 3]
            for iy in range(iy0, iy1):
                for ix in range(ix0, ix1):
                    g[iy, ix] = 1


@batch_kernel("rows", min_parallel=256)
def nearest_rectangle(
    cells: NDArray[np.int64],
    rows: NDArray[np.int64],
    pose: NDArray[np.float64],
    resolution: float,
    x0: float,
    y0: float,
    out: NDArray[np.float64],
) -> None:
    """``out[k]``: distance [m] from the point ``pose[k, :2]`` to the nearest cell rectangle of
    ``cells[rows[k]]`` (K >= 1 rectangles ix0, iy0, ix1, iy1 on a grid whose corner is (x0, y0))."""
    for k in nb.prange(rows.shape[0]):
        px = pose[k, 0] - x0
        py = pose[k, 1] - y0
        best = math.inf
        for j in range(cells.shape[1]):
            c = cells[rows[k], j]
            dx = max(max(c[0] * resolution - px, 0.0), px - c[2] * resolution)
            dy = max(max(c[1] * resolution - py, 0.0), py - c[3] * resolution)
            best = min(best, dx * dx + dy * dy)
        out[k] = math.sqrt(best)


class OccupancyStack(NamedTuple):
    """Equally shaped occupancy grids and their geometry, in the order the grid kernels take them.

    Kernels are called with ``kernel(*occ, world, ...)`` (numba's parallel kernels cannot take
    tuples of arrays; see :class:`navrl.worlds.terrain.HeightmapStack`).
    """

    grids: NDArray[np.uint8]
    """(P, H, W) grids, ``grids[w, iy, ix]`` (1 = obstacle)."""
    x0: float
    """World x of the left edge of column 0 [m]."""
    y0: float
    """World y of the lower edge of row 0 [m]."""
    resolution: float
    """Cell size [m]."""


@batch_kernel("x", min_parallel=256)
def disc_clearance(
    grids: NDArray[np.uint8],
    x0: float,
    y0: float,
    resolution: float,
    world: NDArray[np.int64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    radius: float,
    out: NDArray[np.bool_],
) -> None:
    """``out[k]``: the disc of ``radius`` [m] at (x[k], y[k]) touches no occupied cell of ``grids[world[k]]``.

    Cells outside the grid count as free (leaving the map is a separate test).
    """
    ny, nx = grids.shape[1], grids.shape[2]
    r2 = radius * radius
    for k in nb.prange(x.shape[0]):
        g = grids[world[k]]
        px = (x[k] - x0) / resolution  # written out: a tuple-returning helper slows the parallel kernel
        py = (y[k] - y0) / resolution
        rc = radius / resolution
        ix_lo = max(math.floor(px - rc), 0)
        ix_hi = min(math.floor(px + rc), nx - 1)
        iy_lo = max(math.floor(py - rc), 0)
        iy_hi = min(math.floor(py + rc), ny - 1)
        free = True
        for iy in range(iy_lo, iy_hi + 1):
            for ix in range(ix_lo, ix_hi + 1):
                if g[iy, ix] != 0:
                    # squared distance from the centre to the cell, in metres
                    dx = max(max(ix - px, 0.0), px - (ix + 1)) * resolution
                    dy = max(max(iy - py, 0.0), py - (iy + 1)) * resolution
                    if dx * dx + dy * dy < r2:
                        free = False
        out[k] = free
