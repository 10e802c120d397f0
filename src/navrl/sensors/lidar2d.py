"""2D lidar on an occupancy grid and its down-sampling by min-pooling (seed 002, 3.1.5-3.1.6, Code A.1).

Beams: ``num_beams`` evenly over 360 deg relative to the heading, beam j at
``theta + 2 pi j / num_beams``; each reports the distance [m] to the first occupied cell within
``max_range_m``, or ``-1`` where nothing is hit (seed 002's convention).

The cast is an exact grid traversal (Amanatides & Woo, 1987) rather than the seed's Bresenham
line: it visits every cell the ray passes through, in order, and the first occupied one gives the
exact entry distance. (Bresenham's cells depict a line but skip cells a ray clips at a corner,
so a beam can pass through the corner of an obstacle.) One numba kernel casts every beam of
every robot; at 0.5 m cells and 5 m range a ray visits at most ~20 cells.

Down-sampling (3.1.6, Code A.1): ``factor = ceil(target_resolution / initial_resolution)`` with
``initial_resolution = 360 / num_beams``, ``sectors = ceil(num_beams / factor)``; sector s is
the minimum over beams ``[s * factor, (s + 1) * factor)``, ``-1`` counting as "no hit" and ranges
clipped to ``max_range``; a sector with no hit below ``max_range`` reports ``-1`` (the seed's
text; its code's ``all(d == inf)`` test can never fire after the clip). A target resolution finer
than the sensor's raises ``ValueError`` (the seed's code lets ``ceil`` round it up to factor 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Sensor
from navrl.core.config import check_range
from navrl.core.kernels import batch_kernel

NO_HIT = -1.0
"""Range reported by a beam or sector that hits nothing within the maximum range."""


@dataclass(frozen=True)
class Lidar2DConfig:
    """Beams, range and optional down-sampling of a planar lidar (Table 4.1)."""

    num_beams: int = 100
    """Beams over 360 deg, in [1, 3600] (seed 002: 10 range sensors or a 100-beam lidar)."""
    max_range_m: float = 5.0
    """Maximum range [m], in (0, 100] (seed 002: 5 m)."""
    downsample_resolution_deg: float | None = None
    """Target angular resolution [deg] of the min-pooled scan, in [360 / num_beams, 360]; None
    keeps the raw beams (seed 002: 100 beams at 3.6 deg pooled to 36 deg, i.e. 10 sectors)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if not isinstance(self.num_beams, int) or isinstance(self.num_beams, bool) or not 1 <= self.num_beams <= 3600:
            raise ValueError(f"{name}.num_beams must be an integer in [1, 3600]; got {self.num_beams!r}")
        check_range(f"{name}.max_range_m", self.max_range_m, 0.0, 100.0, low_open=True)
        if self.downsample_resolution_deg is not None:
            downsample_params(self.num_beams, self.downsample_resolution_deg, field=f"{name}.downsample_resolution_deg")

    @property
    def factor(self) -> int:
        """Beams per sector (1 without down-sampling)."""
        if self.downsample_resolution_deg is None:
            return 1
        return downsample_params(self.num_beams, self.downsample_resolution_deg)[0]

    @property
    def outputs(self) -> int:
        """Values in the (possibly down-sampled) scan."""
        return -(-self.num_beams // self.factor)

    def beam_angles(self) -> NDArray[np.float64]:
        """Angle of every raw beam relative to the heading [rad], in [0, 2 pi)."""
        return 2 * math.pi * np.arange(self.num_beams) / self.num_beams

    def output_angles(self) -> NDArray[np.float64]:
        """Centre angle of every output value (a beam, or a sector's mean beam angle) [rad]."""
        angles = self.beam_angles()
        f = self.factor
        return np.array([angles[s * f : (s + 1) * f].mean() for s in range(self.outputs)])


def downsample_params(
    num_beams: int, target_resolution_deg: float, *, field: str = "target_resolution_deg"
) -> tuple[int, int]:
    """(factor, sectors) of Code A.1's ``compute_lidar_downsample_params``, eqs. 3.12-3.14.

    Raises ``ValueError`` when the target resolution is finer than the sensor's ``360 / num_beams``
    or coarser than a full turn.
    """
    if not isinstance(num_beams, int | np.integer) or num_beams < 1:
        raise ValueError(f"num_beams must be an integer >= 1; got {num_beams!r}")
    initial = 360.0 / num_beams
    ok = isinstance(target_resolution_deg, int | float) and math.isfinite(target_resolution_deg)
    if not ok or not initial * (1 - 1e-9) <= target_resolution_deg <= 360.0:
        raise ValueError(
            f"{field} must be in [{initial:g}, 360] deg (not finer than the sensor's resolution 360 / {num_beams} "
            f"beams); got {target_resolution_deg!r}"
        )
    factor = max(1, math.ceil(target_resolution_deg / initial - 1e-9))
    return factor, -(-num_beams // factor)


def downsample(scan: NDArray[np.floating], target_resolution_deg: float, max_range: float) -> NDArray[np.float32]:
    """Code A.1's ``preprocess_lidar_data_by_resolution`` for one scan or a batch ``(..., num_beams)``."""
    scan = np.asarray(scan, np.float32)
    factor, sectors = downsample_params(scan.shape[-1], target_resolution_deg)
    flat = np.ascontiguousarray(scan.reshape(-1, scan.shape[-1]))
    out = np.empty((flat.shape[0], sectors), np.float32)
    min_pool(flat, factor, float(max_range), out)
    return out.reshape(*scan.shape[:-1], sectors)


@batch_kernel("scan", min_parallel=256)
def min_pool(scan: NDArray[np.float32], factor: int, max_range: float, out: NDArray[np.float32]) -> None:
    """``out[k, s]``: min of ``scan[k, s*factor:(s+1)*factor]`` clipped to ``max_range``, -1 = no hit."""
    beams = scan.shape[1]
    for k in nb.prange(scan.shape[0]):
        for s in range(out.shape[1]):
            best = max_range
            for j in range(s * factor, min((s + 1) * factor, beams)):
                d = scan[k, j]
                if d >= 0.0 and d < best:  # -1 (no hit) never wins the minimum
                    best = d
            out[k, s] = best if best < max_range else NO_HIT


@nb.njit(cache=True, inline="always")
def _traverse(g: NDArray[np.uint8], px: float, py: float, dx: float, dy: float, reach: float) -> float:
    """Amanatides-Woo from (px, py) [cells] along the unit (dx, dy): entry distance [cells] of the first
    occupied cell within ``reach``, or -1. The start cell is not tested."""
    ny, nx = g.shape
    ix, iy = math.floor(px), math.floor(py)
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
        if t > reach or ix < 0 or ix >= nx or iy < 0 or iy >= ny:
            return -1.0  # beyond the range, or off the grid where nothing stands
        if g[iy, ix] != 0:
            return t


@batch_kernel("x", min_parallel=16)
def cast_rays(
    grids: NDArray[np.uint8],
    x0: float,
    y0: float,
    resolution: float,
    world: NDArray[np.int64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    theta: NDArray[np.float64],
    cos_beam: NDArray[np.float64],
    sin_beam: NDArray[np.float64],
    max_range: float,
    out: NDArray[np.float32],
) -> None:
    """Ranges ``out[k, j]`` [m] of beam j of robot k on ``grids[world[k]]``; -1 where nothing is hit.

    Beam j points at ``theta[k] + beam_j`` (its cos/sin relative to the heading are given). Cells
    outside the grid are free; the robot must be on the grid; a robot whose own cell is occupied
    reads 0 on every beam.
    """
    ny, nx = grids.shape[1], grids.shape[2]
    reach = max_range / resolution  # [cells]
    for k in nb.prange(x.shape[0]):
        g = grids[world[k]]
        px = (x[k] - x0) / resolution  # written out: a tuple-returning helper slows the parallel kernel
        py = (y[k] - y0) / resolution
        ct, st = math.cos(theta[k]), math.sin(theta[k])
        ix0, iy0 = math.floor(px), math.floor(py)
        blocked = 0 <= ix0 < nx and 0 <= iy0 < ny and g[iy0, ix0] != 0
        for j in range(cos_beam.shape[0]):
            if blocked:
                out[k, j] = 0.0
                continue
            t = _traverse(g, px, py, ct * cos_beam[j] - st * sin_beam[j], st * cos_beam[j] + ct * sin_beam[j], reach)
            out[k, j] = t * resolution if t >= 0.0 else NO_HIT


class PlanarLidarSensor(Sensor):
    """The 2D lidar as flat columns ``lidar`` (the down-sampled scan when asked) on
    :class:`~navrl.worlds.sources.OccupancyWorlds`; ``ranges`` (N, num_beams) keeps the raw beams.

    Only robots with an obstacle within range are cast (about half of them with 15 obstacles).
    """

    def __init__(self, config: Lidar2DConfig) -> None:
        self.config = config
        self.fields = (("lidar", config.outputs),)
        self._factor = config.factor
        angles = config.beam_angles()
        self._cos_beam, self._sin_beam = np.cos(angles), np.sin(angles)
        self.ranges = np.zeros((0, config.num_beams), np.float32)
        """Raw lidar ranges of every beam [m] (-1: no hit), before any down-sampling."""
        self.scan = np.zeros((0, config.outputs), np.float32)
        """The observed scan (down-sampled when asked)."""
        self._rows = np.zeros(0, np.int64)

    def bind(self, env: ComposedEnv) -> None:
        n, c = env.num_envs, self.config
        self.ranges = np.zeros((n, c.num_beams), np.float32)
        self.scan = np.zeros((n, c.outputs), np.float32)
        self._rows = np.arange(n, dtype=np.int64)

    def space(self, env: ComposedEnv) -> tuple[list[float], list[float]]:
        return [-1.0] * self.config.outputs, [self.config.max_range_m] * self.config.outputs

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        self._sense(env, rows)

    def update(self, env: ComposedEnv) -> None:
        self._sense(env, None)

    def fill(self, env: ComposedEnv, sel: Any, out: NDArray[np.float32]) -> None:
        out[:] = self.scan[sel]

    def _sense(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> None:
        c, worlds = self.config, env.worlds
        sel = self._rows if rows is None else rows
        pose = env.pose[sel]
        ranges = np.empty((len(sel), c.num_beams), np.float32)
        ranges.fill(NO_HIT)
        near = np.flatnonzero(worlds.nearest_obstacle(sel, pose) <= c.max_range_m)  # type: ignore[attr-defined]
        if near.size == len(sel):  # every row (a single robot near an obstacle): no gather, no scatter
            x, y, theta = pose[:, 0].copy(), pose[:, 1].copy(), pose[:, 2].copy()
            beams = self._cos_beam, self._sin_beam, c.max_range_m
            cast_rays(*worlds.occupancy, env.world[sel], x, y, theta, *beams, ranges)  # type: ignore[attr-defined]
        elif near.size:
            x, y, theta = (np.ascontiguousarray(pose[near, j]) for j in range(3))
            out = np.empty((near.size, c.num_beams), np.float32)
            beams = self._cos_beam, self._sin_beam, c.max_range_m
            cast_rays(*worlds.occupancy, env.world[sel[near]], x, y, theta, *beams, out)  # type: ignore[attr-defined]
            ranges[near] = out
        if self._factor > 1:
            scan = np.empty((len(sel), c.outputs), np.float32)
            min_pool(ranges, self._factor, c.max_range_m, scan)
        else:
            scan = ranges
        if rows is None:
            self.ranges, self.scan = ranges, scan
        else:
            self.ranges[rows], self.scan[rows] = ranges, scan

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``lidar_angles`` (n,) direction of every observed value relative to the heading [rad];
        ``lidar_columns`` (first, end) of the lidar in the observation; ``lidar_sector_rad`` the width a
        down-sampled value covers (0 for raw beams); ``max_range_m``."""
        c, columns = self.config, env.observation_fields["lidar"].columns
        return {
            "lidar_angles": c.output_angles(),
            "lidar_columns": (columns.start, columns.stop),
            "lidar_sector_rad": 2 * math.pi * self._factor / c.num_beams if self._factor > 1 else 0.0,
            "max_range_m": c.max_range_m,
        }
