"""Numba kernels of ``navrl/WaypointExplore-v0`` (:mod:`navrl.tasks.waypoint_exploration`): legs and their maps.

- :func:`fly_legs` / :func:`discs_free`: the naive navigator's collision test, a disc against the blocked
  render cells of a 2.5D plan at flight height.
- :func:`integrate_legs`: every navigation step of every robot's leg integrated into its voxel map in one
  call (visited, then visibility, per step, in the order of the steps: what
  :meth:`~navrl.mapping.voxel3d.VoxelMap3D.integrate` does once per step, without a Python call per step:
  a 10 m leg is 100 steps).
- :func:`reveal_near`: obstacle detections of the true occupied voxels near each leg, straight into the map.

Hand-written: the per-step map update reads and writes each robot's own voxel array in a sequence no
array library expresses; one kernel call per waypoint replaces ~100 numba dispatches and their array
bookkeeping.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.kernels import batch_kernel
from navrl.mapping.voxel3d_kernels import OBSTACLE, VISITED, detect_voxel, see_from

STEP_M = 0.1
"""Length of one navigation step of the naive navigator [m] (code: ``step_length=0.1``)."""


@nb.njit(cache=True)
def _disc_blocked(blocked: NDArray[np.bool_], x0: float, y0: float, c: float, px: float, py: float, r: float) -> bool:
    """Whether a disc of radius ``r`` at (px, py) touches a blocked render cell or leaves the grid."""
    ny, nx = blocked.shape
    for iy in range(math.floor((py - r - y0) / c), math.floor((py + r - y0) / c) + 1):
        for ix in range(math.floor((px - r - x0) / c), math.floor((px + r - x0) / c) + 1):
            dx = max(max(x0 + ix * c - px, 0.0), px - (x0 + (ix + 1) * c))
            dy = max(max(y0 + iy * c - py, 0.0), py - (y0 + (iy + 1) * c))
            if dx * dx + dy * dy > r * r:
                continue
            if ix < 0 or iy < 0 or ix >= nx or iy >= ny or blocked[iy, ix]:
                return True
    return False


@batch_kernel("sx", min_parallel=64)
def fly_legs(
    blocked: NDArray[np.bool_],
    x0: float,
    y0: float,
    c: float,
    world: NDArray[np.int64],
    sx: NDArray[np.float64],
    sy: NDArray[np.float64],
    ux: NDArray[np.float64],
    uy: NDArray[np.float64],
    n: NDArray[np.int64],
    r: float,
    steps: NDArray[np.int64],
    hit: NDArray[np.bool_],
) -> None:
    """Row k flies from (sx, sy) along unit (ux, uy) in ``n[k]`` steps of :data:`STEP_M`: ``steps[k]`` are taken
    before the first step whose disc is blocked (``hit[k]``), or all of them."""
    for k in nb.prange(len(sx)):
        steps[k], hit[k] = n[k], False
        for j in range(1, n[k] + 1):
            if _disc_blocked(blocked[world[k]], x0, y0, c, sx[k] + j * STEP_M * ux[k], sy[k] + j * STEP_M * uy[k], r):
                steps[k], hit[k] = j - 1, True
                break


@batch_kernel("x", min_parallel=256)
def discs_free(
    blocked: NDArray[np.bool_],
    x0: float,
    y0: float,
    c: float,
    world: NDArray[np.int64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    r: float,
    out: NDArray[np.bool_],
) -> None:
    """``out[k]``: the disc of radius ``r`` at (x[k], y[k]) on ``blocked[world[k]]`` touches nothing blocked."""
    for k in nb.prange(len(x)):
        out[k] = not _disc_blocked(blocked[world[k]], x0, y0, c, x[k], y[k], r)


@batch_kernel("rows", min_parallel=8)
def integrate_legs(
    cells: NDArray[np.uint16],
    origin: NDArray[np.float64],
    cell_xy: float,
    cell_z: float,
    thr: NDArray[np.int64],
    rows: NDArray[np.int64],
    start: NDArray[np.float64],
    direction: NDArray[np.float64],
    steps: NDArray[np.int64],
    yaw: NDArray[np.float64],
    z: NDArray[np.float64],
    forward: float,
    tan_h: float,
    tan_v: float,
    vision_range: float,
    counts: NDArray[np.int64],
) -> None:
    """Robot ``i = rows[k]`` flew ``steps[i]`` steps of :data:`STEP_M` from ``start[i]`` (x, y) along unit
    ``direction[i]``, facing ``yaw[i]`` at height ``z[i]``: at each step j = 1 .. steps[i], at
    ``start + (j STEP_M) direction``, its body voxel gets a visited detection, then every voxel its camera
    (``forward`` [m] ahead) sees a visible one (:func:`~navrl.mapping.voxel3d_kernels.see_from`): one
    :func:`~navrl.mapping.voxel3d_kernels.integrate_views` without depth per step."""
    nz, ny, nx = cells.shape[1], cells.shape[2], cells.shape[3]
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        g, cnt = cells[i], counts[i]
        ox, oy, oz = origin[i, 0], origin[i, 1], origin[i, 2]
        cos_y, sin_y = math.cos(yaw[i]), math.sin(yaw[i])
        bz = math.floor((z[i] - oz) / cell_z)
        for j in range(1, steps[i] + 1):
            x = start[i, 0] + (j * STEP_M) * direction[i, 0]
            y = start[i, 1] + (j * STEP_M) * direction[i, 1]
            bx, by = math.floor((x - ox) / cell_xy), math.floor((y - oy) / cell_xy)
            if 0 <= bx < nx and 0 <= by < ny and 0 <= bz < nz:
                detect_voxel(g, bz, by, bx, VISITED, thr, cnt)
            cx, cy = x + forward * cos_y, y + forward * sin_y
            see_from(g, cnt, ox, oy, oz, cell_xy, cell_z, thr, cx, cy, z[i], yaw[i], tan_h, tan_v, vision_range)


@batch_kernel("rows", min_parallel=32)
def reveal_near(
    truth: NDArray[np.float64],
    first: NDArray[np.int64],
    length: NDArray[np.int64],
    world: NDArray[np.int64],
    rows: NDArray[np.int64],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    z: float,
    reach: float,
    times: int,
    cells: NDArray[np.uint16],
    origin: NDArray[np.float64],
    cell_xy: float,
    cell_z: float,
    thr: NDArray[np.int64],
    counts: NDArray[np.int64],
) -> None:
    """``times`` obstacle detections, in robot ``i = rows[k]``'s map, of every true occupied voxel centre of its
    world w = ``world[i]`` (``truth[first[w] : first[w] + length[w]]``) within ``reach`` of the segment
    ``a[i]`` -> ``b[i]`` (x, y) at height ``z`` (``reach`` inf: all of them); centres outside the map are dropped."""
    nz, ny, nx = cells.shape[1], cells.shape[2], cells.shape[3]
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        g, cnt, w = cells[i], counts[i], world[i]
        ax, ay = a[i, 0], a[i, 1]
        dx, dy = b[i, 0] - ax, b[i, 1] - ay
        ll = dx * dx + dy * dy
        for p in range(first[w], first[w] + length[w]):
            px, py, pz = truth[p, 0], truth[p, 1], truth[p, 2]
            t = 0.0 if ll == 0.0 else min(max(((px - ax) * dx + (py - ay) * dy) / ll, 0.0), 1.0)
            ex, ey, ez = px - ax - t * dx, py - ay - t * dy, pz - z
            if ex * ex + ey * ey + ez * ez > reach * reach:
                continue
            qx = math.floor((px - origin[i, 0]) / cell_xy)
            qy = math.floor((py - origin[i, 1]) / cell_xy)
            qz = math.floor((pz - origin[i, 2]) / cell_z)
            if 0 <= qx < nx and 0 <= qy < ny and 0 <= qz < nz:
                for _ in range(times):
                    detect_voxel(g, qz, qy, qx, OBSTACLE, thr, cnt)
