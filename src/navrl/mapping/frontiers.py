"""Frontiers of a 2D traversability map (Yamauchi 1997) and the nearest one a robot can reach.

The map is one robot's grid ``grid[iy, ix]`` (row = y) of :class:`~navrl.mapping.occupancy2d.OccupancyGrid2D`
values: 0 unknown, 1 traversable, 2 obstacle, 3 hovered traversable (treated as 1 everywhere here).
Cells are named ``(ix, iy)`` (column, row), as a world point ``(x, y)`` lies in cell
``(floor((x - x0) / c), floor((y - y0) / c))``.

- **Frontier cell** (:func:`frontier_cells`): a traversable cell with an unknown 4-neighbour (default;
  ``connectivity=8`` also counts diagonal neighbours). Issue 16 says "traversable next to unknown"; the
  4-neighbour reading is the default because a cell that touches the unknown only at a corner is mostly
  the corner of a wall seen from one side, whose unknown cell lies behind the wall's end and is revealed
  by the same views as its 4-adjacent frontier. Cells outside the grid are not unknown (the map covers
  the whole sealed world).
- **Clusters** (:func:`frontier_clusters`): 8-connected components of frontier cells (Yamauchi's frontier
  regions), labelled 1.. in raster order of their first cell (row-major), as ``scipy.ndimage.label``
  numbers them; clusters smaller than ``min_size`` cells are dropped (label 0).
- **Reachable** (:func:`nearest_reachable_frontier`): breadth-first search from the robot's cell over
  *passable* cells, 8-connected without cutting corners (a diagonal step needs both cells beside it
  passable too), every step costing 1. A cell is passable when it is traversable and no obstacle cell's
  centre lies within ``radius_cells`` of its centre (centre-to-centre distance in cells; 0: every
  traversable cell). This is the documented simpler rule in place of a disc test against obstacle
  squares: with 0.4 m cells, a 0.3 m drone and navrl's 0.8 m (two-cell) doorways, a doorway's cells are
  4-adjacent to its jambs, so any radius of a cell or more closes the doorway; a planner keeps its
  clearance when it follows the path instead (:class:`~navrl.planners.frontier.FrontierExplorer`). The
  start cell is expanded whatever it holds (the drone's own cell may hold furniture) and is the goal when
  it is a frontier itself. Unknown and obstacle cells are never entered. The first frontier cell taken
  from the queue is a nearest one by path length. :func:`any_reachable_frontier` answers for a batch of
  maps at once (the map-agnostic stop: no reachable frontier left).
- **Clearance** (:func:`clearance`, :func:`segment_clear`, :func:`aim_point`): distances from a point to
  the obstacle cells, each taken as a whole square (cells outside the grid count as obstacles), in cell
  units, for a planner that follows a path on the map.

Kernels are hand-written numba (scipy is a test-only dependency here, and a planner calls the search for
one robot at a time from inside its own batched kernel, where no library call reaches): the search stops
at the first frontier it dequeues, so re-planning near an unexplored region visits a few dozen cells.
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.kernels import batch_kernel

UNKNOWN, TRAVERSABLE, OBSTACLE, HOVERED = 0, 1, 2, 3
"""Cell values of the map (:mod:`navrl.mapping.occupancy2d`)."""

NEIGHBOUR_DX = np.array([1, -1, 0, 0, 1, -1, 1, -1], np.int64)
NEIGHBOUR_DY = np.array([0, 0, 1, -1, 1, 1, -1, -1], np.int64)
"""Neighbour offsets (ix, iy): the four axial ones first, then the diagonals."""


# ----------------------------------------------------------------------------- cell tests (numba)
@nb.njit(cache=True)
def is_traversable(v: int) -> bool:
    return v == TRAVERSABLE or v == HOVERED


@nb.njit(cache=True)
def is_frontier(grid: NDArray[np.uint8], ix: int, iy: int, diagonal: bool) -> bool:
    """Cell (ix, iy) of ``grid`` (Hm, Wm) is traversable with an unknown neighbour (4, or 8 if ``diagonal``)."""
    ny, nx = grid.shape
    if ix < 0 or iy < 0 or ix >= nx or iy >= ny or not is_traversable(grid[iy, ix]):
        return False
    for d in range(8 if diagonal else 4):
        jx, jy = ix + NEIGHBOUR_DX[d], iy + NEIGHBOUR_DY[d]
        if 0 <= jx < nx and 0 <= jy < ny and grid[jy, jx] == UNKNOWN:
            return True
    return False


@nb.njit(cache=True)
def is_passable(grid: NDArray[np.uint8], ix: int, iy: int, radius_cells: float) -> bool:
    """Cell (ix, iy) is traversable and no obstacle cell centre lies within ``radius_cells`` of its centre."""
    ny, nx = grid.shape
    if ix < 0 or iy < 0 or ix >= nx or iy >= ny or not is_traversable(grid[iy, ix]):
        return False
    reach = math.floor(radius_cells)
    r2 = radius_cells * radius_cells
    for jy in range(max(iy - reach, 0), min(iy + reach + 1, ny)):
        for jx in range(max(ix - reach, 0), min(ix + reach + 1, nx)):
            if grid[jy, jx] == OBSTACLE and (jx - ix) ** 2 + (jy - iy) ** 2 <= r2:
                return False
    return True


@nb.njit(cache=True)
def _frontier_mask(grid: NDArray[np.uint8], diagonal: bool, out: NDArray[np.bool_]) -> None:
    for iy in range(grid.shape[0]):
        for ix in range(grid.shape[1]):
            out[iy, ix] = is_frontier(grid, ix, iy, diagonal)


@nb.njit(cache=True)
def label8(mask: NDArray[np.bool_], min_size: int, out: NDArray[np.int32]) -> int:
    """8-connected components of ``mask`` into ``out`` (1.. in raster order of their first cell, 0 elsewhere),
    dropping components of fewer than ``min_size`` cells; returns how many are kept. A stack flood fill."""
    ny, nx = mask.shape
    out[:] = 0
    stack = np.empty(ny * nx, np.int64)
    members = np.empty(ny * nx, np.int64)
    count = 0
    for iy0 in range(ny):
        for ix0 in range(nx):
            if not mask[iy0, ix0] or out[iy0, ix0] != 0:
                continue
            count += 1
            out[iy0, ix0] = count
            stack[0] = iy0 * nx + ix0
            top, size = 1, 0
            while top > 0:
                top -= 1
                c = stack[top]
                members[size] = c
                size += 1
                cy, cx = c // nx, c % nx
                for jy in range(max(cy - 1, 0), min(cy + 2, ny)):
                    for jx in range(max(cx - 1, 0), min(cx + 2, nx)):
                        if mask[jy, jx] and out[jy, jx] == 0:
                            out[jy, jx] = count
                            stack[top] = jy * nx + jx
                            top += 1
            if size < min_size:  # too small: erase it (-1 keeps it from being found again) and reuse its label
                for m in range(size):
                    out[members[m] // nx, members[m] % nx] = -1
                count -= 1
    for iy in range(ny):
        for ix in range(nx):
            if out[iy, ix] < 0:
                out[iy, ix] = 0
    return count


@nb.njit(cache=True)
def bfs_frontier(
    grid: NDArray[np.uint8],
    sx: int,
    sy: int,
    radius_cells: float,
    diagonal: bool,
    min_cluster: int,
    ignored: NDArray[np.bool_],
    parent: NDArray[np.int64],
) -> int:
    """Breadth-first search from cell (sx, sy) to the nearest frontier cell (module docstring).

    ``parent`` (Hm * Wm,) is scratch: on return it holds each reached cell's predecessor (flat index
    ``iy * Wm + ix``; the start holds itself; -1 unreached). Frontier cells marked in ``ignored`` (Hm, Wm),
    and with ``min_cluster > 1`` those of 8-connected clusters smaller than that, are not goals (they are
    crossed like any passable cell). Returns the goal's flat index, or -1 when no frontier is reachable.
    """
    ny, nx = grid.shape
    parent[:] = -1
    eligible = np.empty((0, 0), np.int32)
    if min_cluster > 1:
        mask = np.empty((ny, nx), np.bool_)
        _frontier_mask(grid, diagonal, mask)
        eligible = np.empty((ny, nx), np.int32)
        label8(mask, min_cluster, eligible)
    near = radius_cells >= 1.0  # other cells' obstacles count
    passable = np.full(ny * nx if near else 0, -1, np.int8)  # lazily computed: -1 not yet, 0 no, 1 yes
    queue = np.empty(ny * nx, np.int64)
    start = sy * nx + sx
    parent[start] = start
    queue[0] = start
    head, tail = 0, 1
    while head < tail:
        c = queue[head]
        head += 1
        cy, cx = c // nx, c % nx
        if not ignored[cy, cx] and is_frontier(grid, cx, cy, diagonal) and (min_cluster <= 1 or eligible[cy, cx] > 0):
            return c
        for d in range(8):
            jx, jy = cx + NEIGHBOUR_DX[d], cy + NEIGHBOUR_DY[d]
            if jx < 0 or jy < 0 or jx >= nx or jy >= ny:
                continue
            j = jy * nx + jx
            if parent[j] != -1:
                continue
            if near:  # passable = traversable and no obstacle centre within the radius (cached)
                if d >= 4 and not (  # diagonal: both cells beside the step must pass too (no corner cutting)
                    _passable_cached(grid, jx, cy, radius_cells, passable)
                    and _passable_cached(grid, cx, jy, radius_cells, passable)
                ):
                    continue
                if not _passable_cached(grid, jx, jy, radius_cells, passable):
                    continue
            else:  # radius < 1 cell: passable = traversable
                if d >= 4 and not (is_traversable(grid[cy, jx]) and is_traversable(grid[jy, cx])):
                    continue
                if not is_traversable(grid[jy, jx]):
                    continue
            parent[j] = c
            queue[tail] = j
            tail += 1
    return -1


@nb.njit(cache=True)
def _passable_cached(grid: NDArray[np.uint8], ix: int, iy: int, radius_cells: float, cache: NDArray[np.int8]) -> bool:
    nx = grid.shape[1]
    if ix < 0 or iy < 0 or ix >= nx or iy >= grid.shape[0]:
        return False
    j = iy * nx + ix
    if cache[j] < 0:
        cache[j] = 1 if is_passable(grid, ix, iy, radius_cells) else 0
    return cache[j] == 1


@nb.njit(cache=True)
def trace_path(parent: NDArray[np.int64], goal: int, nx: int, out: NDArray[np.int32]) -> int:
    """Write the path start -> ``goal`` found by :func:`bfs_frontier` as (ix, iy) rows into ``out`` (L, 2),
    at most ``L`` cells from the start's end; returns the full path length in cells (start and goal included)."""
    length = 1
    c = goal
    while parent[c] != c:
        c = parent[c]
        length += 1
    c = goal
    for k in range(length - 1, -1, -1):
        if k < out.shape[0]:
            out[k, 0] = c % nx
            out[k, 1] = c // nx
        c = parent[c]
    return length


# ----------------------------------------------------------------------------- clearance on the map (numba)
@nb.njit(cache=True)
def aim_point(grid: NDArray[np.uint8], ix: int, iy: int, offset: float) -> tuple[float, float]:
    """Cell (ix, iy)'s aim point in cell units: its centre moved ``offset`` away from each neighbouring
    obstacle cell (or the grid's edge), diagonal ones along the diagonal, clipped to the cell."""
    ny, nx = grid.shape
    sx, sy = 0.0, 0.0
    for dy in range(-1, 2):
        for dx in range(-1, 2):
            if dx == 0 and dy == 0:
                continue
            jx, jy = ix + dx, iy + dy
            if jx < 0 or jy < 0 or jx >= nx or jy >= ny or grid[jy, jx] == OBSTACLE:
                w = 1.0 if dx == 0 or dy == 0 else 1.0 / math.sqrt(2.0)
                sx -= dx * w
                sy -= dy * w
    ax = min(max(offset * sx, -0.5), 0.5)
    ay = min(max(offset * sy, -0.5), 0.5)
    return ix + 0.5 + ax, iy + 0.5 + ay


@nb.njit(cache=True)
def clearance(grid: NDArray[np.uint8], px: float, py: float, reach: int, skip_x: int, skip_y: int) -> float:
    """Distance [cells] from point (px, py) (cell units) to the nearest obstacle square (or cell outside the
    grid) within ``reach`` cells, cell (skip_x, skip_y) not counted (the drone's own: it may hold furniture
    beside the drone); ``reach + 1`` when there is none."""
    ny, nx = grid.shape
    cx, cy = math.floor(px), math.floor(py)
    best = reach + 1.0
    for jy in range(cy - reach, cy + reach + 1):
        for jx in range(cx - reach, cx + reach + 1):
            if (0 <= jx < nx and 0 <= jy < ny and grid[jy, jx] != OBSTACLE) or (jx == skip_x and jy == skip_y):
                continue
            dx = max(max(jx - px, 0.0), px - (jx + 1))
            dy = max(max(jy - py, 0.0), py - (jy + 1))
            best = min(best, math.sqrt(dx * dx + dy * dy))
    return best


@nb.njit(cache=True)
def segment_clear(grid: NDArray[np.uint8], ax: float, ay: float, bx: float, by: float, keep: float, reach: int) -> bool:
    """The segment (ax, ay) -> (bx, by) (cell units), sampled every quarter cell after its start, runs through
    known traversable cells at least ``keep`` cells from every obstacle square; the start's cell counts as
    traversable and not as an obstacle (see :func:`clearance`)."""
    ny, nx = grid.shape
    sx, sy = math.floor(ax), math.floor(ay)
    n = max(1, math.ceil(4.0 * math.hypot(bx - ax, by - ay)))
    for i in range(1, n + 1):
        x, y = ax + (bx - ax) * i / n, ay + (by - ay) * i / n
        ix, iy = math.floor(x), math.floor(y)
        if ix < 0 or iy < 0 or ix >= nx or iy >= ny:
            return False
        if not (is_traversable(grid[iy, ix]) or (ix == sx and iy == sy)):
            return False
        if clearance(grid, x, y, reach, sx, sy) < keep:
            return False
    return True


# ----------------------------------------------------------------------------- Python API
def _check_grid(grid: Any, who: str, batched: bool = False) -> NDArray[np.uint8]:
    g = np.asarray(grid)
    dims = (2, 3) if batched else (2,)
    if g.dtype != np.uint8 or g.ndim not in dims or 0 in g.shape:
        shape = "(Hm, Wm) or (N, Hm, Wm)" if batched else "(Hm, Wm)"
        raise ValueError(f"{who}: grid must be a non-empty uint8 array {shape}; got {g.dtype} {g.shape}")
    if g.max() > HOVERED:
        raise ValueError(f"{who}: grid values must be 0..3 (unknown, traversable, obstacle, hovered); got {g.max()}")
    return np.ascontiguousarray(g)


def _check_connectivity(connectivity: Any, who: str) -> bool:
    if connectivity not in (4, 8) or isinstance(connectivity, bool):
        raise ValueError(f"{who}: connectivity must be 4 or 8; got {connectivity!r}")
    return bool(connectivity == 8)


def _check_int(field: str, value: Any, low: int, high: int) -> int:
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or not low <= value <= high:
        raise ValueError(f"{field} must be an integer in [{low}, {high}]; got {value!r}")
    return int(value)


def frontier_cells(grid: NDArray[np.uint8], connectivity: int = 4) -> NDArray[np.bool_]:
    """Frontier mask, bool of ``grid``'s shape ((Hm, Wm) or batched (N, Hm, Wm)): traversable cells (1 or 3)
    with an unknown 4-neighbour (``connectivity=8``: any of the 8 neighbours)."""
    g = _check_grid(grid, "frontier_cells", batched=True)
    diagonal = _check_connectivity(connectivity, "frontier_cells")
    out = np.empty(g.shape, np.bool_)
    for g2, o2 in zip(g.reshape(-1, *g.shape[-2:]), out.reshape(-1, *g.shape[-2:]), strict=True):
        _frontier_mask(g2, diagonal, o2)
    return out


def frontier_clusters(
    grid: NDArray[np.uint8], min_size: int = 1, connectivity: int = 4
) -> tuple[NDArray[np.int32], int]:
    """8-connected clusters of the frontier cells of ``grid`` (Hm, Wm): labels int32 (Hm, Wm), 1..count in
    raster order of each cluster's first cell and 0 elsewhere, and count; clusters of fewer than
    ``min_size`` cells are dropped. ``connectivity`` is the frontier rule's (:func:`frontier_cells`)."""
    g = _check_grid(grid, "frontier_clusters")
    min_size = _check_int("frontier_clusters min_size", min_size, 1, g.size)
    mask = frontier_cells(g, connectivity)
    labels = np.empty(g.shape, np.int32)
    count = label8(mask, min_size, labels)
    return labels, int(count)


def _check_search(radius_cells: Any, connectivity: Any, min_cluster_size: Any, size: int, who: str) -> bool:
    if not (isinstance(radius_cells, int | float) and 0.0 <= radius_cells <= 16.0) or isinstance(radius_cells, bool):
        raise ValueError(f"{who}: radius_cells must be in [0, 16]; got {radius_cells!r}")
    _check_int(f"{who} min_cluster_size", min_cluster_size, 1, size)
    return _check_connectivity(connectivity, who)


def nearest_reachable_frontier(
    grid: NDArray[np.uint8],
    start_cell: tuple[int, int],
    radius_cells: float = 0.0,
    *,
    connectivity: int = 4,
    min_cluster_size: int = 1,
    ignored: NDArray[np.bool_] | None = None,
) -> tuple[tuple[int, int], NDArray[np.int64]] | None:
    """The nearest frontier cell reachable from ``start_cell`` = (ix, iy) by BFS over passable cells of
    ``grid`` (Hm, Wm) (module docstring: traversable, no obstacle centre within ``radius_cells``; 8-connected
    without corner cutting) and the path to it, (L, 2) rows (ix, iy) from the start to the goal, both
    included (L - 1 steps); None when no frontier is reachable. Frontier cells marked in ``ignored`` (Hm, Wm)
    and those of clusters smaller than ``min_cluster_size`` are not goals."""
    who = "nearest_reachable_frontier"
    g = _check_grid(grid, who)
    ny, nx = g.shape
    try:
        sx, sy = (int(v) for v in start_cell)
    except (TypeError, ValueError):
        raise ValueError(f"{who}: start_cell must be a pair (ix, iy) of integers; got {start_cell!r}") from None
    if not (0 <= sx < nx and 0 <= sy < ny):
        raise ValueError(
            f"{who}: start_cell must lie in the grid (ix in [0, {nx}), iy in [0, {ny})); got {start_cell!r}"
        )
    diagonal = _check_search(radius_cells, connectivity, min_cluster_size, g.size, who)
    if ignored is None:
        ignored_arr = np.zeros(g.shape, np.bool_)
    else:
        ignored_arr = np.ascontiguousarray(ignored, np.bool_)
        if ignored_arr.shape != g.shape:
            raise ValueError(f"{who}: ignored must have the grid's shape {g.shape}; got {ignored_arr.shape}")
    parent = np.empty(g.size, np.int64)
    goal = bfs_frontier(g, sx, sy, float(radius_cells), diagonal, int(min_cluster_size), ignored_arr, parent)
    if goal < 0:
        return None
    path = np.empty((g.size, 2), np.int32)
    length = trace_path(parent, goal, nx, path)
    return (int(goal % nx), int(goal // nx)), path[:length].astype(np.int64)


def any_reachable_frontier(
    grids: NDArray[np.uint8],
    start_cells: NDArray[np.int64],
    radius_cells: float = 0.0,
    *,
    connectivity: int = 4,
    min_cluster_size: int = 1,
) -> NDArray[np.bool_]:
    """(N,) whether each robot's map ``grids`` (N, Hm, Wm) holds a frontier reachable from its cell
    ``start_cells`` (N, 2) (ix, iy) (:func:`nearest_reachable_frontier` is not None, row by row): the
    map-agnostic stop of seed 001 §6.2 (no reachable frontier left). Start cells are clipped to the grid."""
    who = "any_reachable_frontier"
    g = _check_grid(grids, who, batched=True)
    if g.ndim != 3:
        raise ValueError(f"{who}: grids must be (N, Hm, Wm); got {g.shape}")
    cells = np.asarray(start_cells)
    if cells.shape != (g.shape[0], 2) or not np.issubdtype(cells.dtype, np.integer):
        raise ValueError(
            f"{who}: start_cells must be integers (N, 2) = ({g.shape[0]}, 2); got {cells.dtype} {cells.shape}"
        )
    diagonal = _check_search(radius_cells, connectivity, min_cluster_size, g[0].size, who)
    hi = np.array([g.shape[2] - 1, g.shape[1] - 1])
    cells = np.ascontiguousarray(np.clip(cells, 0, hi), np.int64)
    out = np.empty(g.shape[0], np.bool_)
    _any_frontier(g, cells, float(radius_cells), diagonal, int(min_cluster_size), out)
    return out


@batch_kernel("cells", min_parallel=16)
def _any_frontier(
    grids: NDArray[np.uint8],
    cells: NDArray[np.int64],
    radius_cells: float,
    diagonal: bool,
    min_cluster: int,
    out: NDArray[np.bool_],
) -> None:
    ny, nx = grids.shape[1], grids.shape[2]
    for k in nb.prange(cells.shape[0]):
        parent = np.empty(ny * nx, np.int64)
        ignored = np.zeros((ny, nx), np.bool_)
        g = bfs_frontier(grids[k], cells[k, 0], cells[k, 1], radius_cells, diagonal, min_cluster, ignored, parent)
        out[k] = g >= 0


@batch_kernel("rows", min_parallel=16)
def frontier_distances(grid: NDArray[np.uint8], rows: NDArray[np.int64], out: NDArray[np.int32]) -> None:
    """``out[i]`` (Hm, Wm) for each ``i`` of ``rows``: the path length [cells] from every cell of ``grid[i]``
    to its nearest frontier cell (4-neighbour rule), by the search's moves (8-connected over traversable
    cells, no corner cutting, every step 1: a multi-source BFS from all frontier cells, so the value at
    the robot's traversable cell is what :func:`nearest_reachable_frontier` finds); -1 where no frontier
    is reachable, and on unknown and obstacle cells."""
    ny, nx = grid.shape[1], grid.shape[2]
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        g, d = grid[i], out[i]
        queue = np.empty(ny * nx, np.int64)
        tail = 0
        for y in range(ny):
            for x in range(nx):
                if is_frontier(g, x, y, False):
                    d[y, x] = 0
                    queue[tail] = y * nx + x
                    tail += 1
                else:
                    d[y, x] = -1
        head = 0
        while head < tail:
            c = queue[head]
            head += 1
            cy, cx = c // nx, c % nx
            for n in range(8):
                jx, jy = cx + NEIGHBOUR_DX[n], cy + NEIGHBOUR_DY[n]
                if jx < 0 or jy < 0 or jx >= nx or jy >= ny or d[jy, jx] != -1 or not is_traversable(g[jy, jx]):
                    continue
                if n >= 4 and not (is_traversable(g[cy, jx]) and is_traversable(g[jy, cx])):
                    continue
                d[jy, jx] = d[cy, cx] + 1
                queue[tail] = jy * nx + jx
                tail += 1
