"""2.5D plans flown in 3D: a world source whose drone has a body at a height, and the voxel grid of where it fits.

:class:`FlightWorlds` serves 2.5D floor plans (:mod:`navrl.worlds.floorplan`: ``heights[iy, ix]`` the top
of a solid box from the floor, walls to the ceiling, outside the plan a wall) to a drone that flies at
any height (seed 004's local navigation, issue 18). World id k is ``plan_of(k)``; plans are generated
on first use and kept in at most ``pool_size`` slots (least recently used first, never a slot a row
still flies in), padded with wall to one shape with one origin, so the camera kernel and the spawner see
one frame for every row. A new episode draws its id uniformly from ``[0, world_count)`` with its row's
generator, always (so draws do not depend on the options); the reset option ``world`` names any id.

**Body and collision.** The drone is a vertical cylinder of radius ``radius_m`` and half height
``half_height_m`` centred at (x, y, z). It collides (:func:`body_free`) when a render cell whose
square lies closer than the radius to (x, y) (or any cell outside the plan) has a top at or above the
body's bottom ``z - half_height_m``, when the bottom reaches the floor (z - h <= 0) or when the top
reaches the ceiling (z + h >= ceiling). In 2.5D "a box under the body reaches its bottom" is exactly
"the body touches an occupied cell".

**Voxel grid** (:meth:`FlightWorlds.voxels`): the same test at the centres of ``voxel_m`` cubes
covering the plan and a ``margin_m`` band around it (never free: beyond the walls), voxel
(ix, iy, iz) centred at ``(X0 + (ix + 1/2) v, Y0 + (iy + 1/2) v, (iz + 1/2) v)`` with
``(X0, Y0) = origin - margin``, stored ``free[iz, iy, ix]``, with its 6-connected components
(``labels``, 1.. in raster order, 0 off the free set). The drone's moves (0.25 m) are one voxel, so a
start's component is where it can fly; the waypoint spawner and the privileged A* read it.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, WorldSource
from navrl.core.config import check_range
from navrl.core.kernels import batch_kernel
from navrl.worlds.floorplan import WALL, FloorPlan, FloorPlanStack, open_floor_distance


@batch_kernel("x", min_parallel=256)
def body_free(
    heights: NDArray[np.float32],
    labels: NDArray[np.uint8],
    x0: float,
    y0: float,
    cell_m: float,
    ceiling_m: float,
    world: NDArray[np.int64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    z: NDArray[np.float64],
    radius: float,
    half_height: float,
    out: NDArray[np.bool_],
) -> None:
    """``out[k]``: the cylinder at (x[k], y[k], z[k]) on ``heights[world[k]]`` is clear (module docstring);
    called as ``body_free(*stack, world, x, y, z, radius, half_height, out)``."""
    ny, nx = heights.shape[1], heights.shape[2]
    r2 = radius * radius
    rc = radius / cell_m
    for k in nb.prange(x.shape[0]):
        bottom, top = z[k] - half_height, z[k] + half_height
        free = bottom > 0.0 and top < ceiling_m
        h = heights[world[k]]
        px = (x[k] - x0) / cell_m
        py = (y[k] - y0) / cell_m
        iy_lo, iy_hi = math.floor(py - rc), math.floor(py + rc)
        ix_lo, ix_hi = math.floor(px - rc), math.floor(px + rc)
        iy = iy_lo
        while free and iy <= iy_hi:
            dy = max(max(iy - py, 0.0), py - (iy + 1)) * cell_m
            for ix in range(ix_lo, ix_hi + 1):
                dx = max(max(ix - px, 0.0), px - (ix + 1)) * cell_m
                if dx * dx + dy * dy < r2 and (iy < 0 or iy >= ny or ix < 0 or ix >= nx or h[iy, ix] >= bottom):
                    free = False
                    break
            iy += 1
        out[k] = free


@nb.njit(cache=True)
def _label6(free: NDArray[np.bool_], out: NDArray[np.int32]) -> int:
    """6-connected components of ``free`` (nz, ny, nx): ``out`` 1..count on it in raster order, 0 off it."""
    nz, ny, nx = free.shape
    out[:] = 0
    queue = np.empty(nz * ny * nx, np.int64)
    count = 0
    for s in range(nz * ny * nx):
        sz, sy, sx = s // (ny * nx), (s // nx) % ny, s % nx
        if not free[sz, sy, sx] or out[sz, sy, sx] != 0:
            continue
        count += 1
        out[sz, sy, sx] = count
        head, tail = 0, 1
        queue[0] = s
        while head < tail:
            c = queue[head]
            head += 1
            cz, cy, cx = c // (ny * nx), (c // nx) % ny, c % nx
            for d in range(6):
                zz = cz + (1 if d == 0 else -1 if d == 1 else 0)
                yy = cy + (1 if d == 2 else -1 if d == 3 else 0)
                xx = cx + (1 if d == 4 else -1 if d == 5 else 0)
                if 0 <= zz < nz and 0 <= yy < ny and 0 <= xx < nx and free[zz, yy, xx] and out[zz, yy, xx] == 0:
                    out[zz, yy, xx] = count
                    queue[tail] = (zz * ny + yy) * nx + xx
                    tail += 1
    return count


@dataclass(frozen=True)
class VoxelGrid:
    """Where the drone's body fits in one world, on ``voxel_m`` cubes (module docstring)."""

    free: NDArray[np.bool_]
    """(nz, ny, nx) the body is clear at the voxel's centre."""
    labels: NDArray[np.int32]
    """(nz, ny, nx) 6-connected component of each free voxel (1..), 0 elsewhere."""
    origin_m: tuple[float, float]
    """(X0, Y0): the corner of voxel column (0, 0) [m]."""
    voxel_m: float

    def index(self, x: float, y: float, z: float) -> tuple[int, int, int]:
        """(iz, iy, ix) of the voxel holding (x, y, z), clipped to the grid."""
        nz, ny, nx = self.free.shape
        v = self.voxel_m
        ix = min(max(math.floor((x - self.origin_m[0]) / v), 0), nx - 1)
        iy = min(max(math.floor((y - self.origin_m[1]) / v), 0), ny - 1)
        return min(max(math.floor(z / v), 0), nz - 1), iy, ix

    def centre(self, iz: Any, iy: Any, ix: Any) -> tuple[Any, Any, Any]:
        """World (x, y, z) [m] of voxel centres (scalars or arrays)."""
        v = self.voxel_m
        return self.origin_m[0] + (ix + 0.5) * v, self.origin_m[1] + (iy + 0.5) * v, (iz + 0.5) * v


class FlightWorlds(WorldSource):
    """2.5D plans ``plan_of(0 .. world_count - 1)`` flown by a drone with a body (module docstring)."""

    def __init__(
        self,
        plan_of: Callable[[int], FloorPlan],
        world_count: int,
        *,
        min_shape: tuple[int, int] = (0, 0),
        radius_m: float = 0.25,
        half_height_m: float = 0.1,
        voxel_m: float = 0.25,
        margin_m: float = 1.0,
        pool_size: int = 32,
    ) -> None:
        name = type(self).__name__
        for fname, value in (("world_count", world_count), ("pool_size", pool_size)):
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name}.{fname} must be an integer >= 1; got {value!r}")
        check_range(f"{name}.radius_m", radius_m, 0.0, 2.0, low_open=True)
        check_range(f"{name}.half_height_m", half_height_m, 0.0, 1.0, low_open=True)
        check_range(f"{name}.voxel_m", voxel_m, 0.0, 2.0, low_open=True)
        check_range(f"{name}.margin_m", margin_m, 0.0, 20.0)
        first = plan_of(0)
        self.plan_of, self.world_count, self.pool_size = plan_of, world_count, pool_size
        self.radius_m, self.half_height_m, self.voxel_m, self.margin_m = radius_m, half_height_m, voxel_m, margin_m
        self.cell_m, self.ceiling_m = first.cell_m, first.ceiling_m
        self.origin_m: tuple[float, float] = (float(first.origin_m[0]), float(first.origin_m[1]))
        self.shape = (max(first.shape[0], min_shape[0]), max(first.shape[1], min_shape[1]))
        """(H, W) render cells of every stored plan."""
        x0, y0 = self.origin_m
        self.bounds_m = (x0, y0, round(x0 + self.shape[1] * self.cell_m, 9), round(y0 + self.shape[0] * self.cell_m, 9))
        self._heights = np.zeros((0, *self.shape), np.float32)
        self._labels = np.zeros((0, *self.shape), np.uint8)
        self._open = np.zeros((0, *self.shape), np.uint8)
        self._ids = np.zeros(0, np.int64)
        self._voxels: list[VoxelGrid | None] = []
        self._cache: OrderedDict[int, int] = OrderedDict()
        """World id -> slot, least recently used first."""
        self._store(self._new_slot(), 0, first)

    # ------------------------------------------------------------------ storage
    def _new_slot(self) -> int:
        slot = len(self._ids)
        ny, nx = self.shape
        self._heights = np.concatenate([self._heights, np.full((1, ny, nx), self.ceiling_m, np.float32)])
        self._labels = np.concatenate([self._labels, np.full((1, ny, nx), WALL, np.uint8)])
        self._open = np.concatenate([self._open, np.zeros((1, ny, nx), np.uint8)])
        self._ids = np.concatenate([self._ids, [-1]])
        self._voxels.append(None)
        return slot

    def _store(self, slot: int, world_id: int, plan: FloorPlan) -> None:
        if (plan.cell_m, tuple(plan.origin_m), plan.ceiling_m) != (self.cell_m, self.origin_m, self.ceiling_m):
            raise ValueError(f"plan {plan.name!r} of world {world_id} differs in cell_m, origin_m or ceiling_m")
        ny, nx = plan.shape
        if ny > self.shape[0] or nx > self.shape[1]:
            raise ValueError(f"plan {plan.name!r} of world {world_id} ({nx} x {ny} cells) exceeds {self.shape}")
        self._heights[slot] = self.ceiling_m
        self._labels[slot] = WALL
        self._heights[slot, :ny, :nx] = plan.heights
        self._labels[slot, :ny, :nx] = plan.labels
        self._open[slot] = open_floor_distance(self._heights[slot])
        self._ids[slot] = world_id
        self._voxels[slot] = None
        self._cache[world_id] = slot

    def _slot_for(self, world_id: int, busy: set[int]) -> int:
        slot = self._cache.get(world_id)
        if slot is not None:
            self._cache.move_to_end(world_id)
            return slot
        if len(self._cache) < self.pool_size:
            slot = self._new_slot()
        else:
            free = [s for s in self._cache.values() if s not in busy]
            if not free:
                raise RuntimeError(f"FlightWorlds.pool_size ({self.pool_size}) is too small for the worlds in use")
            slot = free[0]
            del self._cache[int(self._ids[slot])]
        self._store(slot, world_id, self.plan_of(world_id))
        return slot

    # ------------------------------------------------------------------ the WorldSource part
    def acquire(self, env: ComposedEnv, rows: NDArray[np.int64], opts: dict[str, NDArray[Any]]) -> None:
        """Row i draws an id (always), then takes that world or the one ``opts["world"]`` names."""
        others = np.ones(env.num_envs, np.bool_)
        others[rows] = False
        busy = set(env.world[others].tolist())
        for i in rows.tolist():
            draw = int(env.row_rng(i).integers(self.world_count))
            world_id = int(opts["world"][i]) if "world" in opts else draw
            env.world[i] = self._slot_for(world_id, busy)
            busy.add(int(env.world[i]))

    def world_id(self, env: ComposedEnv, row: int) -> int:
        return int(self._ids[env.world[row]])

    @property
    def stack(self) -> FloorPlanStack:
        """Every stored plan (``*stack`` of the floor-plan and camera kernels); read it at each use."""
        x0, y0 = self.origin_m
        return FloorPlanStack(self._heights, self._labels, float(x0), float(y0), self.cell_m, self.ceiling_m)

    @property
    def open_floor(self) -> NDArray[np.uint8]:
        """(P, H, W) open-floor distance of every slot (the camera strides over bare floor with it)."""
        return self._open

    def free(
        self, world: NDArray[np.int64], x: NDArray[np.float64], y: NDArray[np.float64], z: NDArray[np.float64]
    ) -> NDArray[np.bool_]:
        """Whether the body is clear at (x, y, z) on slots ``world`` (one slot per point)."""
        out = np.empty(len(x), np.bool_)
        xs, ys, zs = (np.ascontiguousarray(v, np.float64) for v in (x, y, z))
        w = np.ascontiguousarray(world, np.int64)
        body_free(*self.stack, w, xs, ys, zs, self.radius_m, self.half_height_m, out)
        return out

    def collides(self, env: ComposedEnv, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_]:
        return ~self.free(env.world, x, y, env.state.z)

    def voxels(self, slot: int) -> VoxelGrid:
        """The voxel grid of the world in ``slot`` (computed once per slot fill)."""
        grid = self._voxels[slot]
        if grid is None:
            v, m = self.voxel_m, self.margin_m
            x0, y0, x1, y1 = self.bounds_m
            nx, ny = math.ceil((x1 - x0 + 2 * m) / v - 1e-9), math.ceil((y1 - y0 + 2 * m) / v - 1e-9)
            nz = math.floor(self.ceiling_m / v + 1e-9)
            iz, iy, ix = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
            origin = (x0 - m, y0 - m)
            cx, cy, cz = origin[0] + (ix + 0.5) * v, origin[1] + (iy + 0.5) * v, (iz + 0.5) * v
            pts = [np.ascontiguousarray(a.ravel(), np.float64) for a in (cx, cy, cz)]
            free = self.free(np.full(cx.size, slot, np.int64), *pts).reshape(cx.shape)
            labels = np.empty(free.shape, np.int32)
            _label6(free, labels)
            grid = VoxelGrid(free, labels, origin, v)
            self._voxels[slot] = grid
        return grid

    def plan(self, env: ComposedEnv, row: int) -> FloorPlan:
        """The (padded) plan robot ``row`` flies in (privileged; views of the stack)."""
        slot = int(env.world[row])
        return FloorPlan(str(self._ids[slot]), self._heights[slot], self._labels[slot], self.cell_m, self.origin_m,
                         self.ceiling_m)  # fmt: skip

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``bounds_m``; privileged (a planner that reads them says so): ``world`` (N,) slot of every row,
        ``world_id`` (N,), ``heights`` / ``labels`` (P, H, W), ``cell_m``, ``origin``, ``ceiling_m``;
        ``voxels`` (a function slot -> :class:`VoxelGrid`), ``radius_m``, ``half_height_m``."""
        return {
            "bounds_m": self.bounds_m,
            "world": env.world,
            "world_id": self._ids[env.world],
            "heights": self._heights,
            "labels": self._labels,
            "cell_m": self.cell_m,
            "origin": self.origin_m,
            "ceiling_m": self.ceiling_m,
            "voxels": self.voxels,
            "radius_m": self.radius_m,
            "half_height_m": self.half_height_m,
        }
