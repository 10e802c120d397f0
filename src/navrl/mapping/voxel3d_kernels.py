"""Numba kernels of the 3D voxel map (:mod:`navrl.mapping.voxel3d`): one view per robot, detections, crops.

Every voxel is one ``uint16`` of four 4-bit detection counters (nibble ``k`` = bits ``4k .. 4k + 3``):
:data:`VISIBLE`, :data:`VISITED`, :data:`OBSTACLE`, :data:`TARGET`. A counter counts detections up to
its threshold and stays there: the voxel *has* state k once counter k equals threshold k, for good.
``counts[i]`` (5,) of a robot holds its voxels in each state and, last, its known voxels (any state).

Hand-written kernels: no library traverses a batch of small per-robot voxel grids on a CPU, and a
per-voxel numpy traversal is ~100x slower (the Python reference of the tests is the slow form).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.kernels import batch_kernel

VISIBLE, VISITED, OBSTACLE, TARGET = 0, 1, 2, 3
"""Counter (nibble) index of each detected state."""
KNOWN = 4
"""Column of ``counts`` holding the known voxels (any state)."""
SURFACE_DEPTH_M = 1e-3
"""A depth point is binned this far beyond its depth along its ray, inside the surface it hit [m] (the 2D
map's rule: floors, walls and ceilings on voxel boundaries land in the solid voxel, not the free one)."""

# crop codes (the order of :data:`navrl.mapping.voxel3d.STATES`)
C_UNKNOWN, C_VISIBLE, C_VISITED, C_OCCUPIED, C_TARGET, C_AGENT = 0, 1, 2, 3, 4, 5


@nb.njit(cache=True, inline="always")
def _reached(v: int, k: int, thr: NDArray[np.int64]) -> bool:
    return ((v >> (4 * k)) & 15) == thr[k]


@nb.njit(cache=True, inline="always")
def _bump(
    g: NDArray[np.uint16], iz: int, iy: int, ix: int, k: int, thr: NDArray[np.int64], cnt: NDArray[np.int64]
) -> bool:
    """One detection of state ``k`` in voxel (ix, iy, iz) of ``g``; True when it made the voxel state k."""
    v = int(g[iz, iy, ix])
    c = (v >> (4 * k)) & 15
    if c >= thr[k]:
        return False
    known = (
        ((v & 15) == thr[0])
        or (((v >> 4) & 15) == thr[1])
        or (((v >> 8) & 15) == thr[2])
        or (((v >> 12) & 15) == thr[3])
    )
    g[iz, iy, ix] = v + (1 << (4 * k))
    if c + 1 < thr[k]:
        return False
    cnt[k] += 1
    if not known:
        cnt[KNOWN] += 1
    return True


@nb.njit(cache=True)
def detect_voxel(
    g: NDArray[np.uint16], iz: int, iy: int, ix: int, k: int, thr: NDArray[np.int64], cnt: NDArray[np.int64]
) -> bool:
    """Kernel-level entry point (call it from numba): one detection of state ``k`` in voxel (ix, iy, iz) of one
    robot's map ``g`` with counts ``cnt``; True when it made the voxel state k (counters stop at threshold)."""
    return _bump(g, iz, iy, ix, k, thr, cnt)


@nb.njit(cache=True)
def _clear_line(
    g: NDArray[np.uint16], px: float, py: float, pz: float, ix: int, iy: int, iz: int, thr_obstacle: int
) -> bool:
    """Whether the segment from (px, py, pz) [voxels] to the centre of voxel (ix, iy, iz) crosses no occupied
    voxel, the start and end voxels excepted (3D Amanatides & Woo traversal; outside the grid is free)."""
    nz, ny, nx = g.shape
    ax, ay, az = math.floor(px), math.floor(py), math.floor(pz)
    dx, dy, dz = ix + 0.5 - px, iy + 0.5 - py, iz + 0.5 - pz
    left_x, left_y, left_z = abs(ix - ax), abs(iy - ay), abs(iz - az)
    n = left_x + left_y + left_z
    if n <= 1:
        return True  # the end voxel is the start voxel or its neighbour: nothing in between
    inf = math.inf
    if left_x > 0:
        sx = 1 if ix > ax else -1
        t_x = ((ax + 1 if sx > 0 else ax) - px) / dx
        d_x = abs(1.0 / dx)
    else:
        sx, t_x, d_x = 0, inf, inf
    if left_y > 0:
        sy = 1 if iy > ay else -1
        t_y = ((ay + 1 if sy > 0 else ay) - py) / dy
        d_y = abs(1.0 / dy)
    else:
        sy, t_y, d_y = 0, inf, inf
    if left_z > 0:
        sz = 1 if iz > az else -1
        t_z = ((az + 1 if sz > 0 else az) - pz) / dz
        d_z = abs(1.0 / dz)
    else:
        sz, t_z, d_z = 0, inf, inf
    for _ in range(n - 1):  # every voxel entered before the end voxel
        if t_x <= t_y and t_x <= t_z:
            ax += sx
            left_x -= 1
            t_x = t_x + d_x if left_x > 0 else inf
        elif t_y <= t_z:
            ay += sy
            left_y -= 1
            t_y = t_y + d_y if left_y > 0 else inf
        else:
            az += sz
            left_z -= 1
            t_z = t_z + d_z if left_z > 0 else inf
        if 0 <= ax < nx and 0 <= ay < ny and 0 <= az < nz and ((int(g[az, ay, ax]) >> 8) & 15) == thr_obstacle:
            return False
    return True


@nb.njit(cache=True)
def _sector_box(yaw: float, half: float, radius: float) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1) bounding the circular sector of ``radius`` between headings ``yaw`` -+ ``half`` (< pi)
    with its apex at the origin: the apex, the arc's ends and the axis points on the arc."""
    a0, a1 = yaw - half, yaw + half
    x0 = min(0.0, radius * math.cos(a0), radius * math.cos(a1))
    x1 = max(0.0, radius * math.cos(a0), radius * math.cos(a1))
    y0 = min(0.0, radius * math.sin(a0), radius * math.sin(a1))
    y1 = max(0.0, radius * math.sin(a0), radius * math.sin(a1))
    for k in range(4):  # the axis directions 0, pi / 2, pi, 3 pi / 2 inside the arc reach the radius
        d = (k * 0.5 * math.pi - yaw + math.pi) % (2.0 * math.pi) - math.pi
        if abs(d) <= half:
            if k == 0:
                x1 = radius
            elif k == 1:
                y1 = radius
            elif k == 2:
                x0 = -radius
            else:
                y0 = -radius
    return x0, y0, x1, y1


@nb.njit(cache=True)
def see_from(
    g: NDArray[np.uint16],
    cnt: NDArray[np.int64],
    ox: float,
    oy: float,
    oz: float,
    cell_xy: float,
    cell_z: float,
    thr: NDArray[np.int64],
    cx: float,
    cy: float,
    cz: float,
    yaw: float,
    tan_h: float,
    tan_v: float,
    vision_range: float,
) -> None:
    """One *visible* detection in every voxel of one robot's map ``g`` (Z, Y, X) (counts ``cnt``, origin
    (ox, oy, oz)) that a camera at world (cx, cy, cz), level along ``yaw``, sees (:func:`integrate_views`'s
    rule). The kernel-level entry point for callers that integrate many views of a robot in one kernel."""
    nz, ny, nx = g.shape
    r2 = vision_range * vision_range
    half_h, half_v = math.atan(tan_h), math.atan(tan_v)
    cos_y, sin_y = math.cos(yaw), math.sin(yaw)
    px, py, pz = (cx - ox) / cell_xy, (cy - oy) / cell_xy, (cz - oz) / cell_z  # camera [voxels]
    ex0, ey0, ex1, ey1 = _sector_box(yaw, half_h, vision_range)  # the pyramid's horizontal footprint [m]
    x_lo, x_hi = max(math.floor(px + ex0 / cell_xy), 0), min(math.floor(px + ex1 / cell_xy), nx - 1)
    y_lo, y_hi = max(math.floor(py + ey0 / cell_xy), 0), min(math.floor(py + ey1 / cell_xy), ny - 1)
    reach_z = vision_range * math.sin(half_v)  # |up| <= R sin(vfov / 2) inside the pyramid and range
    z_lo, z_hi = max(math.floor(pz - reach_z / cell_z), 0), min(math.floor(pz + reach_z / cell_z), nz - 1)
    thr_v, thr_o = thr[VISIBLE], thr[OBSTACLE]
    for iz in range(z_lo, z_hi + 1):
        up = oz + (iz + 0.5) * cell_z - cz
        for iy in range(y_lo, y_hi + 1):
            ry = oy + (iy + 0.5) * cell_xy - cy
            for ix in range(x_lo, x_hi + 1):
                if (int(g[iz, iy, ix]) & 15) == thr_v:
                    continue  # seen already: nothing changes
                rx = ox + (ix + 0.5) * cell_xy - cx
                f = rx * cos_y + ry * sin_y
                if f <= 0.0:
                    continue
                left = ry * cos_y - rx * sin_y
                if abs(left) > f * tan_h or abs(up) > f * tan_v or rx * rx + ry * ry + up * up > r2:
                    continue
                if _clear_line(g, px, py, pz, ix, iy, iz, thr_o):
                    _bump(g, iz, iy, ix, VISIBLE, thr, cnt)


@batch_kernel("rows", min_parallel=8)
def integrate_views(
    cells: NDArray[np.uint16],
    origin: NDArray[np.float64],
    cell_xy: float,
    cell_z: float,
    thr: NDArray[np.int64],
    rows: NDArray[np.int64],
    body: NDArray[np.float64],
    forward: float,
    tan_h: float,
    tan_v: float,
    vision_range: float,
    depth: NDArray[np.float32],
    pix_i: NDArray[np.int64],
    pix_j: NDArray[np.int64],
    pix_left: NDArray[np.float64],
    pix_up: NDArray[np.float64],
    depth_cap: float,
    counts: NDArray[np.int64],
) -> None:
    """One update of robot ``rows[k]``'s map ``cells[rows[k]]`` (Z, Y, X), in this order: its body voxel
    visited; depth points of its image obstacles; every voxel it sees visible.

    ``body[i]`` = (x, y, yaw, z) of the robot; the camera sits ``forward`` [m] ahead of it, level, looking
    along yaw. ``depth[i]`` (H, W) is sampled at pixels (``pix_i[p]``, ``pix_j[p]``) whose rays run along
    (1, ``pix_left[p]``, ``pix_up[p]``) in FLU; pixels at or beyond ``depth_cap`` are dropped; ``depth`` of
    shape (0, 0, 0) detects nothing. A voxel is seen when its centre lies in the view pyramid
    (forward f > 0, |left| <= f ``tan_h``, |up| <= f ``tan_v``) within ``vision_range`` of the camera and
    :func:`_clear_line` holds. ``origin[i]`` is the world (x, y, z) of voxel [0, 0, 0]'s corner.
    """
    nz, ny, nx = cells.shape[1], cells.shape[2], cells.shape[3]
    with_depth = depth.shape[0] > 0
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        g, cnt = cells[i], counts[i]
        ox, oy, oz = origin[i, 0], origin[i, 1], origin[i, 2]
        yaw = body[i, 2]
        cos_y, sin_y = math.cos(yaw), math.sin(yaw)
        bx, by = math.floor((body[i, 0] - ox) / cell_xy), math.floor((body[i, 1] - oy) / cell_xy)
        bz = math.floor((body[i, 3] - oz) / cell_z)
        if 0 <= bx < nx and 0 <= by < ny and 0 <= bz < nz:
            _bump(g, bz, by, bx, VISITED, thr, cnt)
        cx, cy, cz = body[i, 0] + forward * cos_y, body[i, 1] + forward * sin_y, body[i, 3]
        if with_depth:
            for p in range(pix_i.shape[0]):
                d = depth[i, pix_i[p], pix_j[p]]
                if d >= depth_cap:
                    continue
                db = d + SURFACE_DEPTH_M  # inside the surface: distance to the image plane scales the ray
                left = pix_left[p]
                qx = math.floor((cx + db * (cos_y - sin_y * left) - ox) / cell_xy)
                qy = math.floor((cy + db * (sin_y + cos_y * left) - oy) / cell_xy)
                qz = math.floor((cz + db * pix_up[p] - oz) / cell_z)
                if 0 <= qx < nx and 0 <= qy < ny and 0 <= qz < nz:
                    _bump(g, qz, qy, qx, OBSTACLE, thr, cnt)
        see_from(g, cnt, ox, oy, oz, cell_xy, cell_z, thr, cx, cy, cz, yaw, tan_h, tan_v, vision_range)


@batch_kernel("rows", min_parallel=64)
def add_points(
    cells: NDArray[np.uint16],
    origin: NDArray[np.float64],
    cell_xy: float,
    cell_z: float,
    thr: NDArray[np.int64],
    rows: NDArray[np.int64],
    kind: int,
    points: NDArray[np.float64],
    valid: NDArray[np.bool_],
    counts: NDArray[np.int64],
) -> None:
    """One detection of state ``kind`` in the voxel of each world point ``points[k, m]`` (x, y, z) with
    ``valid[k, m]``, in robot ``rows[k]``'s map; points outside the map are dropped."""
    nz, ny, nx = cells.shape[1], cells.shape[2], cells.shape[3]
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        g, cnt = cells[i], counts[i]
        for m in range(points.shape[1]):
            if not valid[k, m]:
                continue
            qx = math.floor((points[k, m, 0] - origin[i, 0]) / cell_xy)
            qy = math.floor((points[k, m, 1] - origin[i, 1]) / cell_xy)
            qz = math.floor((points[k, m, 2] - origin[i, 2]) / cell_z)
            if 0 <= qx < nx and 0 <= qy < ny and 0 <= qz < nz:
                _bump(g, qz, qy, qx, kind, thr, cnt)


@nb.njit(cache=True, inline="always")
def _code(v: int, thr: NDArray[np.int64]) -> int:
    """The one state a voxel shows: target > occupied > visited > visible > unknown."""
    if ((v >> 12) & 15) == thr[3]:
        return C_TARGET
    if ((v >> 8) & 15) == thr[2]:
        return C_OCCUPIED
    if ((v >> 4) & 15) == thr[1]:
        return C_VISITED
    if (v & 15) == thr[0]:
        return C_VISIBLE
    return C_UNKNOWN


@batch_kernel("rows", min_parallel=16)
def crop_maps(
    cells: NDArray[np.uint16],
    origin: NDArray[np.float64],
    cell_xy: float,
    cell_z: float,
    thr: NDArray[np.int64],
    rows: NDArray[np.int64],
    body: NDArray[np.float64],
    channel_of: NDArray[np.int64],
    n_layers: int,
    out: NDArray[np.uint8],
) -> None:
    """``out[k]`` (S * Cz, C, C): the one-hot crop of robot ``rows[k]``'s map around its voxel (north up:
    row 0 is +y, column 0 is -x; layer 0 the lowest of ``n_layers``); channel ``channel_of[code] * Cz +
    layer``, none where ``channel_of[code]`` is -1. Outside the map reads unknown; the centre is the agent
    (when the crop has that channel)."""
    nz, ny, nx = cells.shape[1], cells.shape[2], cells.shape[3]
    size = out.shape[2]
    half = size // 2
    half_z = n_layers // 2
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        g = cells[i]
        bx = math.floor((body[i, 0] - origin[i, 0]) / cell_xy)
        by = math.floor((body[i, 1] - origin[i, 1]) / cell_xy)
        bz = math.floor((body[i, 3] - origin[i, 2]) / cell_z)
        code = np.zeros((n_layers, size, size), np.uint8)  # C_UNKNOWN where the map ends
        q_lo, q_hi = max(0, half - bx), min(size, nx - bx + half)  # columns inside the map
        for layer in range(n_layers):
            iz = bz - half_z + layer
            if not 0 <= iz < nz:
                continue
            for r in range(size):
                iy = by + half - r
                if 0 <= iy < ny:
                    for q in range(q_lo, q_hi):
                        code[layer, r, q] = _code(int(g[iz, iy, bx - half + q]), thr)
        if channel_of[C_AGENT] >= 0:  # else the robot's voxel shows what the map holds there
            code[half_z, half, half] = C_AGENT
        for state in range(channel_of.shape[0]):  # one plane per channel, written in order
            ch = channel_of[state]
            if ch < 0:
                continue
            for layer in range(n_layers):
                plane = out[k, ch * n_layers + layer]
                for r in range(size):
                    for q in range(size):
                        plane[r, q] = 1 if code[layer, r, q] == state else 0
