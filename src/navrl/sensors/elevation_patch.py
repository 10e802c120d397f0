"""Elevation patch: a square of terrain heights in the vehicle frame (seed 000, local-range sensing).

``patch[i, j]`` is the terrain height, relative to the vehicle's height, at body coordinates
``u_i`` (forward) and ``v_j`` (left) on a ``cells x cells`` grid of cell centres covering
``size_m x size_m``: row ``i`` runs from back to front, column ``j`` from left to right, so the
patch drawn with ``origin="lower"`` shows the terrain as the driver sees it, forward up.
``placement="centered"`` puts the vehicle in the middle of the square (seed 000, "3 m box
centered"); ``"ahead"`` puts the square in front of it, its rear edge through the vehicle's centre
("3 m box ahead"). Values are clipped to ±``clip_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import gymnasium as gym
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Sensor
from navrl.core.config import check_choice, check_range
from navrl.core.kernels import batch_kernel
from navrl.worlds.terrain import bilinear_at

PLACEMENTS = ("centered", "ahead")


@dataclass(frozen=True)
class ElevationPatchConfig:
    """Size, resolution and placement of the elevation patch."""

    size_m: float = 3.2
    """Side of the square patch [m] (seed 000: 3.2 m)."""
    cells: int = 32
    """Samples per side (32 gives 0.1 m, the default terrain cell)."""
    placement: str = "ahead"
    """'centered' or 'ahead' (see the module docstring)."""
    clip_m: float = 4.0
    """Relative heights are clipped to [-clip_m, clip_m] [m]."""
    interpolation: str = "nearest"
    """'nearest' grid point (default: ~2.8x faster, exact when the patch grid matches the terrain
    cell) or 'bilinear' (the smooth surface the vehicle drives on)."""

    def __post_init__(self) -> None:
        check_range("ElevationPatchConfig.size_m", self.size_m, 0.0, 2000.0, low_open=True)
        if not isinstance(self.cells, int) or not 2 <= self.cells <= 256:
            raise ValueError(f"ElevationPatchConfig.cells must be an integer in [2, 256]; got {self.cells!r}")
        check_choice("ElevationPatchConfig.placement", self.placement, PLACEMENTS)
        check_range("ElevationPatchConfig.clip_m", self.clip_m, 0.0, 1000.0, low_open=True)
        check_choice("ElevationPatchConfig.interpolation", self.interpolation, ("nearest", "bilinear"))

    def body_offsets(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Body-frame (u forward, v left) coordinates of the sample rows and columns [m]."""
        d = self.size_m / self.cells
        centres = (np.arange(self.cells, dtype=np.float64) + 0.5) * d
        u = centres if self.placement == "ahead" else centres - 0.5 * self.size_m
        v = 0.5 * self.size_m - centres
        return u.astype(np.float64), v.astype(np.float64)


class PatchGeometry(NamedTuple):
    """Where the patch samples and how, in the order :func:`sample_patch` takes it (``*geometry``)."""

    u: NDArray[np.float64]
    """Body-frame forward coordinate of every sample row [m]."""
    v: NDArray[np.float64]
    """Body-frame left coordinate of every sample column [m]."""
    clip: float
    """Relative heights are clipped to [-clip, clip] [m]."""
    bilinear: bool
    """Bilinear interpolation (True) or the nearest grid point."""


@nb.njit(cache=True, inline="always")
def _touch_footprint(
    h: NDArray[np.float32], gx0: float, gy0: float, c: float, s: float, u: NDArray[np.float64], v: NDArray[np.float64]
) -> np.float32:
    """Read one height per cache line of the patch's bounding box, and return their sum.

    A software prefetch: these loads are independent, so the CPU overlaps their cache misses,
    and the sampling loop that follows finds its rows in L1. Robots sit at random places of
    tens of MB of heightmaps; without it the patch is bound by miss latency (~35 % slower).
    """
    ny, nx = h.shape
    x_lo = y_lo = math.inf
    x_hi = y_hi = -math.inf
    for a in (u[0], u[-1]):
        for b in (v[0], v[-1]):
            px = gx0 + c * a - s * b
            py = gy0 + s * a + c * b
            x_lo, x_hi = min(x_lo, px), max(x_hi, px)
            y_lo, y_hi = min(y_lo, py), max(y_hi, py)
    flat = h.ravel()
    acc = np.float32(0.0)
    x0, x1 = np.uint64(max(int(x_lo), 0)), np.uint64(min(int(x_hi) + 2, nx))
    for iy in range(max(int(y_lo), 0), min(int(y_hi) + 2, ny)):
        base = np.uint64(iy) * np.uint64(nx)
        for ix in range(x0, x1, np.uint64(16)):  # 16 float32 = one 64-byte line
            acc += flat[base + ix]
    return acc


@batch_kernel(rows_arg="x")
def sample_patch(
    stack: NDArray[np.float32],
    inv_cell: float,
    ox: float,
    oy: float,
    world: NDArray[np.int64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    yaw: NDArray[np.float64],
    z: NDArray[np.float64],
    u: NDArray[np.float64],
    v: NDArray[np.float64],
    clip: float,
    use_bilinear: bool,
    out: NDArray[np.float32],
) -> None:
    """``out[m, i, j]`` = height at body (u[i], v[j]) of vehicle m minus z[m], clipped.

    The hot path of local-range sensing: sample positions form an affine grid in heightmap
    units and are stepped incrementally; ``use_bilinear=False`` reads the nearest grid point.
    """
    ny, nx = stack.shape[1], stack.shape[2]
    reach = (max(abs(u[0]), abs(u[-1])) + max(abs(v[0]), abs(v[-1]))) * inv_cell + 2.0
    for m in nb.prange(x.shape[0]):
        h = stack[world[m]]
        c = math.cos(yaw[m]) * inv_cell
        s = math.sin(yaw[m]) * inv_cell
        gx0 = (x[m] - ox) * inv_cell
        gy0 = (y[m] - oy) * inv_cell
        zm = z[m] + 0.0 * _touch_footprint(h, gx0, gy0, c, s, u, v)
        if use_bilinear or not (reach <= gx0 <= nx - 1 - reach and reach <= gy0 <= ny - 1 - reach):
            for i in range(u.shape[0]):  # general path: clamped to the map, either interpolation
                bx = gx0 + c * u[i]
                by = gy0 + s * u[i]
                for j in range(v.shape[0]):
                    fx = bx - s * v[j]
                    fy = by + c * v[j]
                    if use_bilinear:
                        zz = bilinear_at(h, 1.0, 0.0, 0.0, fx, fy)
                    else:
                        zz = h[min(max(int(fy + 0.5), 0), ny - 1), min(max(int(fx + 0.5), 0), nx - 1)]
                    out[m, i, j] = min(max(zz - zm, -clip), clip)
        else:
            # nearest point, patch wholly inside the map: no clamping, and unsigned flat indices
            # (numba's signed 2D indexing adds a negative-index check to every load; ~25 % faster)
            flat = h.ravel()
            stride = np.uint64(nx)
            gx0 += 0.5
            gy0 += 0.5
            for i in range(u.shape[0]):
                bx = gx0 + c * u[i]
                by = gy0 + s * u[i]
                row = out[m, i]
                for j in range(v.shape[0]):
                    dz = flat[np.uint64(by + c * v[j]) * stride + np.uint64(bx - s * v[j])] - zm
                    row[j] = min(max(dz, -clip), clip)


class ElevationPatchSensor(Sensor):
    """The patch as the composed env's ``patch`` Dict entry, ``Box(-clip_m, clip_m, (1, cells, cells))``.

    The batch's patch is handed out without a copy (4 MB at N = 1,024) and never written again:
    every step samples into a new buffer, and a reset after the hand-out copies it first.
    """

    key = "patch"
    fields = ()

    def __init__(self, config: ElevationPatchConfig) -> None:
        self.config = config
        u, v = config.body_offsets()
        self._geometry = PatchGeometry(u, v, float(config.clip_m), config.interpolation == "bilinear")
        self.patch = np.zeros((0, 1, config.cells, config.cells), np.float32)
        self._shared = False

    def bind(self, env: ComposedEnv) -> None:
        k = self.config.cells
        self.patch = np.zeros((env.num_envs, 1, k, k), np.float32)

    def space(self, env: ComposedEnv) -> gym.spaces.Box:
        k, clip = self.config.cells, self.config.clip_m
        return gym.spaces.Box(-clip, clip, (1, k, k), np.float32)

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        self._sample(env, rows)

    def update(self, env: ComposedEnv) -> None:
        self._sample(env, None)

    def read(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.float32]:
        if rows is not None:
            return self.patch[rows]
        self._shared = True
        return self.patch

    def _sample(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> None:
        sel = slice(None) if rows is None else rows
        pose, world = env.pose[sel], env.world[sel]
        k = self.config.cells
        if rows is None:  # a new buffer each step: the last one was handed out as an observation
            self.patch = np.empty_like(self.patch)
            self._shared = False
        elif self._shared:
            self.patch = self.patch.copy()
            self._shared = False
        out = self.patch[:, 0] if rows is None else np.empty((len(pose), k, k), np.float32)
        x, y, yaw = (np.ascontiguousarray(pose[:, column]) for column in range(3))
        z = env.height[sel].copy()
        hm = env.worlds.pool.heightmaps  # type: ignore[attr-defined]
        sample_patch(*hm, world, x, y, yaw, z, *self._geometry, out)
        if rows is not None:
            self.patch[rows, 0] = out
