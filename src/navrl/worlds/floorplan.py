"""Office floor plans (seed 001, §3.3.2 "Environment", §4.2.2, Appendix B): 2.5D worlds with semantic labels.

A :class:`FloorPlan` is a render grid of ``cell_m`` (0.05 m) cells stored ``grid[iy, ix]`` (row = y,
column = x), cell ``(ix, iy)`` covering ``[x0 + ix c, x0 + (ix + 1) c) x [y0 + iy c, y0 + (iy + 1) c)``
with ``(x0, y0) = origin_m``. ``heights[iy, ix]`` is the top [m] of what stands in the cell, a solid
box from the floor z = 0 up (2.5D: one height per cell; 0 = bare floor); walls reach the ceiling
``ceiling_m`` (3 m). ``labels[iy, ix]`` is the semantic class of that box (:data:`FLOOR` where the
height is 0). Rays that reach z = 0 see :data:`FLOOR`, rays that reach ``ceiling_m`` see
:data:`CEILING`. Plans are sealed (seed 001, Appendix B: no windows, no open doors to the outside):
everything outside the plan counts as wall.

Semantic classes (:data:`SEMANTIC_CLASSES`, 41): index 0 ``"unlabeled"``, then the 40 NYUDv2 classes in
their standard order (Gupta et al., 2013), so index k is NYUDv2's 40-class label k (the seed labels its
office with NYUDv2's classes, §3.3.2, and feeds 41 one-hot channels, §4.2.2). :data:`FILTERED_CLASSES`
are the seed's four "key classes" (door, wall, ceiling, floor). Doors are open doorways: a gap in a
wall whose frame (jamb) cells carry :data:`DOOR`.

Collision (issue 16, "the drone's 0.3 m disc touches anything at flight height"): the disc of radius
r at (x, y) collides when some render cell with ``height >= z`` (the flight height), or some cell
outside the plan, lies at a distance < r from (x, y) (:func:`clearance_ok`, kernel :func:`disc_free`).

Ground truth for coverage (:func:`reachable_cells`), on the map grid of ``cell_m`` (0.4 m) cells with
the plan's origin (the plan spans whole map cells), exactly:

1. *drone centres*: render-cell centres where the disc of ``radius_m`` is clear at ``flight_height_m``
   (the collision test above); the *reachable* ones are the 4-connected component of them holding
   ``start_xy`` (None: the largest component);
2. *free map cells*: map cells all of whose render cells are lower than
   ``flight_height_m - height_tol_m`` (nothing in them that the map's ±tolerance band could mark an
   obstacle, so a 2D ray at flight height can mark them traversable);
3. the ground truth is every free map cell in a 4-connected component of free map cells that contains
   a free map cell holding a reachable drone centre.

It counts the cells a drone that can go wherever its disc fits could see as traversable; cells behind
walls, inside furniture or in pockets cut off by tall furniture do not count. The navrl plans keep
every furniture top out of :data:`HEIGHT_GAP_M` (1.4-2.2 m), so any tolerance up to 0.4 m gives the
same ground truth on them and the map's obstacle band agrees with the collision test.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numba as nb
import numpy as np
from numpy.typing import ArrayLike, NDArray

from navrl.core.config import check_range
from navrl.core.kernels import batch_kernel

SEMANTIC_CLASSES: tuple[str, ...] = (
    "unlabeled", "wall", "floor", "cabinet", "bed", "chair", "sofa", "table", "door", "window", "bookshelf",
    "picture", "counter", "blinds", "desk", "shelves", "curtain", "dresser", "pillow", "mirror", "floor mat",
    "clothes", "ceiling", "books", "refrigerator", "television", "paper", "towel", "shower curtain", "box",
    "whiteboard", "person", "night stand", "toilet", "sink", "lamp", "bathtub", "bag", "otherstructure",
    "otherfurniture", "otherprop",
)  # fmt: skip
"""The 41 semantic classes: "unlabeled", then NYUDv2's 40 in their standard order (label k = NYUDv2 class k)."""
FILTERED_CLASSES = ("wall", "floor", "ceiling", "door")
"""The seed's four key classes (§4.2.2, ``O2 filtered``)."""


def class_index(name: str) -> int:
    """Index of the semantic class ``name`` in :data:`SEMANTIC_CLASSES` (ValueError listing them otherwise)."""
    if name not in SEMANTIC_CLASSES:
        raise ValueError(f"unknown semantic class {name!r}; the classes are {', '.join(SEMANTIC_CLASSES)}")
    return SEMANTIC_CLASSES.index(name)


UNLABELED = 0
WALL = SEMANTIC_CLASSES.index("wall")  # 1
FLOOR = SEMANTIC_CLASSES.index("floor")  # 2
DOOR = SEMANTIC_CLASSES.index("door")  # 8
CEILING = SEMANTIC_CLASSES.index("ceiling")  # 22
HEIGHT_GAP_M = (1.4, 2.2)
"""No furniture top of a navrl plan lies in [1.4, 2.2) m: low pieces end below, tall ones (and walls) above,
so nothing stands within 0.4 m of the 1.8 m flight height (the map's tolerance band, §4.2.2)."""


def _empty(cols: int, dtype: type) -> NDArray[Any]:
    return np.zeros((0, cols), dtype)


@dataclass(frozen=True, eq=False)
class FloorPlan:
    """One office floor plan on its render grid (module docstring), with its rooms and doors.

    The room and door fields describe the layout for tests, spawners and pictures; the world itself
    is ``heights`` and ``labels``.
    """

    name: str
    heights: NDArray[np.float32]
    """(H, W) top [m] of what stands in each cell; 0 = bare floor; walls reach ``ceiling_m``."""
    labels: NDArray[np.uint8]
    """(H, W) index into :data:`SEMANTIC_CLASSES` of what stands in each cell (:data:`FLOOR` where height is 0)."""
    cell_m: float = 0.05
    """Render-grid cell [m]."""
    origin_m: tuple[float, float] = (0.0, 0.0)
    """World (x, y) of the corner of cell [0, 0] [m]."""
    ceiling_m: float = 3.0
    """Ceiling height [m]."""
    rooms: NDArray[np.float64] = field(default_factory=lambda: _empty(4, np.float64))
    """(R, 4) free interior x0, y0, x1, y1 [m] of every room, corridor and hall (rectangles; an L-shaped
    corridor is two overlapping ones)."""
    room_kinds: tuple[str, ...] = ()
    """Kind of every room: "room", "corridor" or "hall"."""
    doors: NDArray[np.float64] = field(default_factory=lambda: _empty(4, np.float64))
    """(D, 4) x0, y0, x1, y1 [m] of every doorway gap (through the wall), or of the overlap where two
    rectangles of one space meet (an opening)."""
    door_rooms: NDArray[np.int64] = field(default_factory=lambda: _empty(2, np.int64))
    """(D, 2) the two rooms (indices into ``rooms``) each doorway joins."""

    def __post_init__(self) -> None:
        name = f"FloorPlan({self.name!r})"
        h, lab = self.heights, self.labels
        if not isinstance(h, np.ndarray) or h.ndim != 2 or h.dtype != np.float32 or min(h.shape) < 1:
            raise ValueError(f"{name}.heights must be a 2D float32 array; got {getattr(h, 'dtype', type(h))}")
        if not isinstance(lab, np.ndarray) or lab.shape != h.shape or lab.dtype != np.uint8:
            raise ValueError(f"{name}.labels must be a uint8 array of the shape of heights {h.shape}")
        check_range(f"{name}.cell_m", self.cell_m, 0.0, 2.0, low_open=True)
        check_range(f"{name}.ceiling_m", self.ceiling_m, 0.0, 100.0, low_open=True)
        if len(self.origin_m) != 2 or not all(math.isfinite(v) for v in self.origin_m):
            raise ValueError(f"{name}.origin_m must be a finite (x, y); got {self.origin_m!r}")
        if not np.all((h >= 0) & (h <= self.ceiling_m)):
            raise ValueError(f"{name}.heights must lie in [0, ceiling_m = {self.ceiling_m}]")
        if int(lab.max()) >= len(SEMANTIC_CLASSES):
            raise ValueError(f"{name}.labels must index SEMANTIC_CLASSES (< {len(SEMANTIC_CLASSES)})")
        if self.rooms.shape[1:] != (4,) or len(self.room_kinds) != len(self.rooms):
            raise ValueError(f"{name}.rooms must be (R, 4) with one room_kinds entry each")
        if self.doors.shape[1:] != (4,) or self.door_rooms.shape != (len(self.doors), 2):
            raise ValueError(f"{name}.doors must be (D, 4) with door_rooms (D, 2)")

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) of the render grid."""
        return self.heights.shape[0], self.heights.shape[1]

    @property
    def bounds_m(self) -> tuple[float, float, float, float]:
        """(x0, y0, x1, y1) of the plan [m]."""
        x0, y0 = self.origin_m
        ny, nx = self.shape
        return x0, y0, round(x0 + nx * self.cell_m, 9), round(y0 + ny * self.cell_m, 9)


class FloorPlanStack(NamedTuple):
    """Equally shaped plans and their grid, in the order the floor-plan kernels and the camera kernel take
    them (:data:`navrl.sensors.camera.PlanStack` is this class).

    Kernels are called with ``kernel(*stack, world, ...)`` (numba's parallel kernels cannot take tuples
    of arrays; see :class:`navrl.worlds.terrain.HeightmapStack`).
    """

    heights: NDArray[np.float32]
    """(P, H, W) top heights [m] (walls and everything outside a plan at ``ceiling_m``)."""
    labels: NDArray[np.uint8]
    """(P, H, W) semantic classes."""
    x0: float
    """World x of the left edge of column 0 [m]."""
    y0: float
    """World y of the lower edge of row 0 [m]."""
    cell_m: float
    """Render-grid cell [m]."""
    ceiling_m: float
    """Ceiling height [m]."""

    @property
    def origin_m(self) -> tuple[float, float]:
        """(x0, y0) [m], as :class:`FloorPlan` names it."""
        return self.x0, self.y0


def stack_plans(plans: Sequence[FloorPlan], shape: tuple[int, int] | None = None) -> FloorPlanStack:
    """The plans padded to one ``shape`` (default: the largest) with wall cells, as a :class:`FloorPlanStack`.

    Plans are aligned at their origin; all must share ``cell_m``, ``origin_m`` and ``ceiling_m``.
    """
    if not plans:
        raise ValueError("stack_plans needs at least one plan")
    p0 = plans[0]
    for p in plans[1:]:
        if (p.cell_m, tuple(p.origin_m), p.ceiling_m) != (p0.cell_m, tuple(p0.origin_m), p0.ceiling_m):
            raise ValueError(f"plans {p0.name!r} and {p.name!r} differ in cell_m, origin_m or ceiling_m")
    big = (max(p.shape[0] for p in plans), max(p.shape[1] for p in plans))
    shape = big if shape is None else shape
    if shape[0] < big[0] or shape[1] < big[1]:
        raise ValueError(f"stack shape {shape} is smaller than the largest plan {big}")
    heights = np.full((len(plans), *shape), p0.ceiling_m, np.float32)
    labels = np.full((len(plans), *shape), WALL, np.uint8)
    for k, p in enumerate(plans):
        ny, nx = p.shape
        heights[k, :ny, :nx] = p.heights
        labels[k, :ny, :nx] = p.labels
    x0, y0 = p0.origin_m
    return FloorPlanStack(heights, labels, float(x0), float(y0), float(p0.cell_m), float(p0.ceiling_m))


def free_at_height(plan: FloorPlan, z: float) -> NDArray[np.bool_]:
    """(H, W) render cells free at height ``z`` [m]: nothing in them reaches ``z`` (``heights < z``)."""
    return plan.heights < z


# ----------------------------------------------------------------------------- open floor
OPEN_CAP = 255
"""Largest value :func:`open_floor_distance` stores (uint8)."""


@nb.njit(cache=True)
def _open_floor(heights: NDArray[np.float32], out: NDArray[np.uint8]) -> None:
    """The two-pass chamfer transform with unit weights on 8 neighbours, which is exact for Chebyshev distance,
    on a grid with a border of zeros (outside is not floor)."""
    ny, nx = heights.shape
    d = np.zeros((ny + 2, nx + 2), np.int32)
    for iy in range(1, ny + 1):  # forward: the neighbours above and to the left
        for ix in range(1, nx + 1):
            if heights[iy - 1, ix - 1] == 0.0:
                d[iy, ix] = 1 + min(min(d[iy - 1, ix - 1], d[iy - 1, ix]), min(d[iy - 1, ix + 1], d[iy, ix - 1]))
    for iy in range(ny, 0, -1):  # backward: below and to the right
        for ix in range(nx, 0, -1):
            v = d[iy, ix]
            if v > 0:
                v = min(v, 1 + min(min(d[iy + 1, ix + 1], d[iy + 1, ix]), min(d[iy + 1, ix - 1], d[iy, ix + 1])))
                d[iy, ix] = v
            out[iy - 1, ix - 1] = min(v, OPEN_CAP)


def open_floor_distance(heights: NDArray[np.floating]) -> NDArray[np.uint8]:
    """(H, W) Chebyshev distance [cells] from each cell to the nearest cell that is not bare floor (height != 0;
    outside the grid counts as not floor), capped at :data:`OPEN_CAP`; 0 on non-floor cells.

    A cell of value D > 0 has bare floor in every cell within D - 1 of it (rows and columns): the
    depth camera's column cast strides over such runs (:func:`navrl.sensors.camera.render_columns`).
    """
    h = np.ascontiguousarray(heights, np.float32)
    if h.ndim != 2:
        raise ValueError(f"open_floor_distance needs a 2D height grid; got shape {h.shape}")
    out = np.zeros(h.shape, np.uint8)
    _open_floor(h, out)
    return out


# ----------------------------------------------------------------------------- collision
@batch_kernel("x", min_parallel=256)
def disc_free(
    heights: NDArray[np.float32],
    labels: NDArray[np.uint8],
    x0: float,
    y0: float,
    cell_m: float,
    ceiling_m: float,
    world: NDArray[np.int64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    radius: float,
    z: float,
    out: NDArray[np.bool_],
) -> None:
    """``out[k]``: the disc of ``radius`` [m] at (x[k], y[k]) touches no cell of ``heights[world[k]]`` with
    height >= ``z`` and no cell outside the plan (called as ``disc_free(*stack, world, x, y, r, z, out)``)."""
    ny, nx = heights.shape[1], heights.shape[2]
    r2 = radius * radius
    rc = radius / cell_m
    for k in nb.prange(x.shape[0]):
        h = heights[world[k]]
        px = (x[k] - x0) / cell_m  # written out: a tuple-returning helper slows the parallel kernel
        py = (y[k] - y0) / cell_m
        ix_lo = math.floor(px - rc)
        ix_hi = math.floor(px + rc)
        iy_lo = math.floor(py - rc)
        iy_hi = math.floor(py + rc)
        free = True
        for iy in range(iy_lo, iy_hi + 1):
            dy = max(max(iy - py, 0.0), py - (iy + 1)) * cell_m
            for ix in range(ix_lo, ix_hi + 1):
                dx = max(max(ix - px, 0.0), px - (ix + 1)) * cell_m
                if dx * dx + dy * dy < r2 and (iy < 0 or iy >= ny or ix < 0 or ix >= nx or h[iy, ix] >= z):
                    free = False
                    break
            if not free:
                break
        out[k] = free


def clearance_ok(plan: FloorPlan, x: ArrayLike, y: ArrayLike, radius_m: float, z: float) -> NDArray[np.bool_]:
    """Whether discs of ``radius_m`` at (x, y) [m] are clear at height ``z`` on ``plan`` (the collision test)."""
    xs = np.ascontiguousarray(np.atleast_1d(np.asarray(x, np.float64)))
    ys = np.ascontiguousarray(np.atleast_1d(np.asarray(y, np.float64)))
    if xs.shape != ys.shape or xs.ndim != 1:
        raise ValueError(f"clearance_ok needs x and y of one 1D shape; got {xs.shape} and {ys.shape}")
    check_range("clearance_ok radius_m", radius_m, 0.0, 10.0, low_open=True)
    out = np.empty(xs.shape[0], np.bool_)
    st = stack_plans([plan])
    disc_free(*st, np.zeros(xs.shape[0], np.int64), xs, ys, float(radius_m), float(z), out)
    return out


# ----------------------------------------------------------------------------- ground truth
@nb.njit(cache=True)
def _clear_centres(blocked: NDArray[np.bool_], rc: float, out: NDArray[np.bool_]) -> None:
    """``out[iy, ix]``: no blocked cell (nor any cell outside the grid) lies closer than ``rc`` cells to the
    centre of cell (ix, iy). Exact and separable: the squared distance from a centre to a cell square is
    f(dx)^2 + f(dy)^2 with f(d) = max(|d| - 1/2, 0), monotone in |d|, so a row pass finds the nearest
    blocked column per row and a column pass over the rows within rc + 1/2 finishes it."""
    ny, nx = blocked.shape
    near = np.empty((ny, nx), np.int64)  # |dx| to the nearest blocked cell of the row (outside counts)
    for iy in range(ny):
        last = -1
        for ix in range(nx):
            if blocked[iy, ix]:
                last = ix
            near[iy, ix] = ix - last
        last = nx
        for ix in range(nx - 1, -1, -1):
            if blocked[iy, ix]:
                last = ix
            near[iy, ix] = min(near[iy, ix], last - ix)
    r2 = rc * rc
    reach = math.ceil(rc + 0.5)
    for iy in range(ny):
        for ix in range(nx):
            ok = True
            for jy in range(iy - reach, iy + reach + 1):
                fy = max(abs(iy - jy) - 0.5, 0.0)
                if jy < 0 or jy >= ny:
                    fx = 0.0  # a row outside the grid is blocked everywhere
                else:
                    fx = max(near[jy, ix] - 0.5, 0.0)
                if fx * fx + fy * fy < r2:
                    ok = False
                    break
            out[iy, ix] = ok


@nb.njit(cache=True)
def _label4(mask: NDArray[np.bool_], out: NDArray[np.int64]) -> int:
    """4-connected components of ``mask``: ``out`` = 1..count on the mask, 0 off it; returns the count."""
    ny, nx = mask.shape
    out[:, :] = 0
    queue = np.empty(ny * nx, np.int64)
    count = 0
    for sy in range(ny):
        for sx in range(nx):
            if not mask[sy, sx] or out[sy, sx] != 0:
                continue
            count += 1
            out[sy, sx] = count
            head, tail = 0, 1
            queue[0] = sy * nx + sx
            while head < tail:
                cy, cx = queue[head] // nx, queue[head] % nx
                head += 1
                for k in range(4):
                    yy = cy + (1 if k == 0 else -1 if k == 1 else 0)
                    xx = cx + (1 if k == 2 else -1 if k == 3 else 0)
                    if 0 <= yy < ny and 0 <= xx < nx and mask[yy, xx] and out[yy, xx] == 0:
                        out[yy, xx] = count
                        queue[tail] = yy * nx + xx
                        tail += 1
    return count


def map_factor(plan_cell_m: float, shape: tuple[int, int], cell_m: float, field: str = "cell_m") -> int:
    """Render cells per map cell; ValueError naming ``field`` unless map cells tile the plan exactly."""
    k = round(cell_m / plan_cell_m) if cell_m > 0 else 0
    if k < 1 or abs(k * plan_cell_m - cell_m) > 1e-9 or shape[0] % k or shape[1] % k:
        raise ValueError(
            f"{field} must be a whole number of {plan_cell_m} m render cells that tiles the plan "
            f"({shape[1]} x {shape[0]} cells); got {cell_m!r}"
        )
    return k


def reachable_cells(
    plan: FloorPlan,
    cell_m: float = 0.4,
    flight_height_m: float = 1.8,
    radius_m: float = 0.3,
    start_xy: tuple[float, float] | None = None,
    height_tol_m: float = 0.2,
) -> NDArray[np.bool_]:
    """The coverage ground truth (module docstring): bool (H / k, W / k) on the map grid of ``cell_m``.

    ``start_xy`` must be a clear drone position (its render cell's centre clear); None takes the largest
    region a drone can fly in.
    """
    k = map_factor(plan.cell_m, plan.shape, cell_m)
    check_range("reachable_cells flight_height_m", flight_height_m, 0.0, plan.ceiling_m, low_open=True, high_open=True)
    check_range("reachable_cells radius_m", radius_m, 0.0, 10.0, low_open=True)
    check_range("reachable_cells height_tol_m", height_tol_m, 0.0, flight_height_m, high_open=True)
    h = plan.heights
    ny, nx = plan.shape
    centres = np.empty((ny, nx), np.bool_)
    _clear_centres(h >= flight_height_m, radius_m / plan.cell_m, centres)
    comp = np.empty((ny, nx), np.int64)
    count = _label4(centres, comp)
    if start_xy is not None:
        ix = math.floor((start_xy[0] - plan.origin_m[0]) / plan.cell_m)
        iy = math.floor((start_xy[1] - plan.origin_m[1]) / plan.cell_m)
        if not (0 <= ix < nx and 0 <= iy < ny and centres[iy, ix]):
            raise ValueError(f"reachable_cells start_xy {tuple(start_xy)} is not a clear drone position")
        reach = comp == comp[iy, ix]
    elif count == 0:
        return np.zeros((ny // k, nx // k), np.bool_)
    else:
        reach = comp == 1 + int(np.argmax(np.bincount(comp.ravel(), minlength=count + 1)[1:]))
    free = (h < flight_height_m - height_tol_m).reshape(ny // k, k, nx // k, k).all(axis=(1, 3))
    seeds = free & reach.reshape(ny // k, k, nx // k, k).any(axis=(1, 3))
    cells = np.empty(free.shape, np.int64)
    _label4(free, cells)
    keep = np.unique(cells[seeds])
    return np.isin(cells, keep[keep > 0])
