"""Terrain heightmaps and batched queries on them.

A :class:`Terrain` is a regular grid of heights ``heights[iy, ix]`` [m] sampled at the points
``(origin_x + ix * cell_m, origin_y + iy * cell_m)``; between grid points the surface is
bilinear. The map covers ``[origin_x, origin_x + (W - 1) * cell_m]`` in x and the same in y.
Queries outside the map clamp to the border (callers detect leaving the map themselves).

Kernels are numba functions over a *stack* of equally shaped heightmaps ``(P, H, W)`` with one
world index per query, so a batch of robots on a shared pool of worlds is sampled in one call;
they take the stack and its grid first, as a :class:`HeightmapStack` unpacks (``kernel(*hm, ...)``).
The scalars :func:`bilinear_at` and :func:`bilinear_grad_at` are exported for other kernels
(robots, sensors) to inline. They are written out in full, not built on shared helpers: nested
inlined helpers made the parallel attitude and patch kernels 1.5-1.8x slower (measured, issue 14).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np
from numpy.typing import ArrayLike, NDArray

from navrl.core.kernels import batch_kernel

F32 = np.float32


class HeightmapStack(NamedTuple):
    """A stack of equally shaped heightmaps and their grid, in the order the terrain kernels take them.

    ``heights[w, iy, ix]`` is the height [m] of world ``w`` at ``(ox + ix / inv_cell, oy + iy / inv_cell)``.
    Kernels are called with ``kernel(*hm, world, ...)``: numba's parallel kernels cannot take
    tuples of arrays (a ``prange`` body reaching an array through a tuple argument loses its
    writes and runs ~1,000x slower on a large stack, numba issues #2651 and #7135), so the tuple is
    unpacked at the call.
    """

    heights: NDArray[np.float32]
    """(P, H, W) heights [m]."""
    inv_cell: float
    """1 / grid spacing [1/m]."""
    ox: float
    """World x of column 0 [m]."""
    oy: float
    """World y of row 0 [m]."""


def heightmap_stack(heights: NDArray[np.float32], cell_m: float, origin: tuple[float, float]) -> HeightmapStack:
    """The :class:`HeightmapStack` of ``heights`` (P, H, W) with spacing ``cell_m`` [m] and ``origin`` [m]."""
    return HeightmapStack(heights, 1.0 / float(cell_m), float(origin[0]), float(origin[1]))


@nb.njit(cache=True, inline="always")
def bilinear_at(h: NDArray[np.float32], inv_cell: float, ox: float, oy: float, x: float, y: float) -> float:
    """Height of the bilinear surface of the 2D grid ``h`` at (x, y), clamped to the map."""
    ny, nx = h.shape
    fx = min(max((x - ox) * inv_cell, 0.0), nx - 1.0)
    fy = min(max((y - oy) * inv_cell, 0.0), ny - 1.0)
    ix = min(int(fx), nx - 2)
    iy = min(int(fy), ny - 2)
    tx = fx - ix
    ty = fy - iy
    h00 = h[iy, ix]
    h01 = h[iy, ix + 1]
    h10 = h[iy + 1, ix]
    h11 = h[iy + 1, ix + 1]
    return (h00 * (1.0 - tx) + h01 * tx) * (1.0 - ty) + (h10 * (1.0 - tx) + h11 * tx) * ty


@nb.njit(cache=True, inline="always")
def bilinear_grad_at(
    h: NDArray[np.float32], inv_cell: float, ox: float, oy: float, x: float, y: float
) -> tuple[float, float, float]:
    """(height, dh/dx, dh/dy) of the bilinear surface at (x, y); the gradient is zero off the map."""
    ny, nx = h.shape
    rx = (x - ox) * inv_cell
    ry = (y - oy) * inv_cell
    inside_x = 0.0 <= rx <= nx - 1.0
    inside_y = 0.0 <= ry <= ny - 1.0
    fx = min(max(rx, 0.0), nx - 1.0)
    fy = min(max(ry, 0.0), ny - 1.0)
    ix = min(int(fx), nx - 2)
    iy = min(int(fy), ny - 2)
    tx = fx - ix
    ty = fy - iy
    h00 = h[iy, ix]
    h01 = h[iy, ix + 1]
    h10 = h[iy + 1, ix]
    h11 = h[iy + 1, ix + 1]
    z = (h00 * (1.0 - tx) + h01 * tx) * (1.0 - ty) + (h10 * (1.0 - tx) + h11 * tx) * ty
    gx = ((h01 - h00) * (1.0 - ty) + (h11 - h10) * ty) * inv_cell if inside_x else 0.0
    gy = ((h10 - h00) * (1.0 - tx) + (h11 - h01) * tx) * inv_cell if inside_y else 0.0
    return z, gx, gy


@batch_kernel(rows_arg="x")
def sample_heights(
    stack: NDArray[np.float32],
    inv_cell: float,
    ox: float,
    oy: float,
    world: NDArray[np.int64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    out: NDArray[np.float32],
) -> None:
    """``out[m, k]`` = height of world ``world[m]`` at ``(x[m, k], y[m, k])``."""
    m_count, k_count = x.shape
    for m in nb.prange(m_count):
        h = stack[world[m]]
        for k in range(k_count):
            out[m, k] = bilinear_at(h, inv_cell, ox, oy, x[m, k], y[m, k])


@batch_kernel(rows_arg="x")
def sample_height_grad(
    stack: NDArray[np.float32],
    inv_cell: float,
    ox: float,
    oy: float,
    world: NDArray[np.int64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """``out[m, k] = (height, dh/dx, dh/dy)`` of world ``world[m]`` at ``(x[m, k], y[m, k])``."""
    m_count, k_count = x.shape
    for m in nb.prange(m_count):
        h = stack[world[m]]
        for k in range(k_count):
            z, gx, gy = bilinear_grad_at(h, inv_cell, ox, oy, x[m, k], y[m, k])
            out[m, k, 0] = z
            out[m, k, 1] = gx
            out[m, k, 2] = gy


@dataclass
class Terrain:
    """A heightmap with its cell size and origin; see the module docstring for the conventions.

    Query helpers accept any broadcastable ``x``, ``y`` arrays [m] and return arrays of their
    broadcast shape: :meth:`height` [m], :meth:`gradient` (dh/dx, dh/dy) [-],
    :meth:`slope` [rad] and :meth:`normal` (unit, z up).
    """

    heights: NDArray[np.float32]
    """(H, W) heights [m]."""
    cell_m: float
    """Grid spacing [m]."""
    origin: tuple[float, float] = (0.0, 0.0)
    """World coordinates of ``heights[0, 0]`` [m]."""

    def __post_init__(self) -> None:
        self.heights = np.ascontiguousarray(self.heights, dtype=F32)
        if self.heights.ndim != 2 or min(self.heights.shape) < 2:
            raise ValueError(f"Terrain.heights must be a 2D array of at least 2 x 2; got {self.heights.shape}")
        if not np.isfinite(self.heights).all():
            raise ValueError("Terrain.heights must be finite everywhere")
        if not (self.cell_m > 0 and np.isfinite(self.cell_m)):
            raise ValueError(f"Terrain.cell_m must be in (0, inf); got {self.cell_m!r}")
        self.origin = (float(self.origin[0]), float(self.origin[1]))

    @property
    def shape(self) -> tuple[int, int]:
        return self.heights.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) [m]."""
        ny, nx = self.heights.shape
        ox, oy = self.origin
        return ox, ox + (nx - 1) * self.cell_m, oy, oy + (ny - 1) * self.cell_m

    def contains(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.bool_]:
        x0, x1, y0, y1 = self.extent
        x, y = np.asarray(x), np.asarray(y)
        return (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)

    def _query(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.float64], tuple[int, ...]]:
        xb, yb = np.broadcast_arrays(np.asarray(x, np.float64), np.asarray(y, np.float64))
        shape = xb.shape
        flat_x = np.ascontiguousarray(xb.reshape(1, -1))
        flat_y = np.ascontiguousarray(yb.reshape(1, -1))
        out = np.empty((1, flat_x.shape[1], 3))
        hm = heightmap_stack(self.heights[None], self.cell_m, self.origin)
        sample_height_grad(*hm, np.zeros(1, np.int64), flat_x, flat_y, out)
        return out[0], shape

    def height(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        out, shape = self._query(x, y)
        return out[:, 0].reshape(shape)

    def gradient(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """(..., 2) array of (dh/dx, dh/dy)."""
        out, shape = self._query(x, y)
        return out[:, 1:].reshape((*shape, 2))

    def slope(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Angle of the surface to the horizontal [rad]."""
        g = self.gradient(x, y)
        return np.arctan(np.hypot(g[..., 0], g[..., 1]))

    def normal(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """(..., 3) unit surface normal, z up: normalise(-dh/dx, -dh/dy, 1)."""
        g = self.gradient(x, y)
        n = np.stack([-g[..., 0], -g[..., 1], np.ones(g.shape[:-1])], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def grid_slope(self) -> NDArray[np.float32]:
        """Slope angle [rad] at every grid point, from central differences."""
        gy, gx = np.gradient(self.heights, self.cell_m)
        return np.arctan(np.hypot(gx, gy)).astype(F32)

    def stats(self) -> dict[str, float]:
        """Height mean / std / min / max [m] and slope distribution (mean, percentiles, fractions) [deg]."""
        h = self.heights
        slope = np.degrees(self.grid_slope())
        out = {
            "height_mean_m": float(h.mean()),
            "height_std_m": float(h.std()),
            "height_min_m": float(h.min()),
            "height_max_m": float(h.max()),
            "slope_mean_deg": float(slope.mean()),
            "slope_max_deg": float(slope.max()),
        }
        for q in (50, 90, 99):
            out[f"slope_p{q}_deg"] = float(np.percentile(slope, q))
        for limit in (15, 30, 45, 60):
            out[f"slope_frac_over_{limit}deg"] = float((slope > limit).mean())
        return out
