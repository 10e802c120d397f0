"""A sparse multi-layer 3D lidar cast against a heightmap (seed 003: the Moose's 4-layer lidar).

Beams: ``layers`` elevation angles (``elevations_deg``, positive up) times ``beams_per_layer``
azimuths spread evenly over ``fov_deg`` centred on the body's forward axis (counter-clockwise
from the first, which is at ``-fov/2``; for 360 deg the first points backwards). Directions are
in the body frame (FLU) and rotate with the robot's full attitude: world = Rz(yaw) Ry(pitch)
Rx(roll) body, with pitch positive nose down and roll positive left side up
(:mod:`navrl.robots.grid_yaw`). The sensor sits ``mount_height_m`` above the wheel-contact
plane, along the body's z axis.

Each ray is cast *exactly* against the bilinear terrain surface: it is walked cell by cell with
a 2D DDA over the grid, and inside each cell the surface height along the ray is a quadratic in
the ray parameter, so the first crossing is a quadratic root (no step size, no missed ridges).
A beam that reaches ``max_range_m`` or leaves the map without hitting reads ``no_hit_value``;
hits read ``range / max_range_m`` in [0, 1). Heights are multiplied by a per-robot ``scale``
(see :mod:`navrl.robots.diff_drive`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Sensor
from navrl.core.config import check_range
from navrl.core.geometry import rotation_matrix
from navrl.core.kernels import batch_kernel


@dataclass(frozen=True)
class Lidar3DConfig:
    """Beam pattern and range of the sparse lidar (defaults: 4 layers x 16 beams, 30 m)."""

    elevations_deg: tuple[float, ...] = (-20.0, -10.0, -4.0, 2.0)
    """Elevation of each layer [deg] (positive up), each in [-90, 90]; 1 to 64 layers (seed 003: 4)."""
    beams_per_layer: int = 16
    """Beams per layer, in [1, 1024]."""
    fov_deg: float = 360.0
    """Horizontal field of view [deg], in (0, 360], centred on the forward axis."""
    max_range_m: float = 30.0
    """Maximum range [m], in (0, 1000]."""
    mount_height_m: float = 1.0
    """Height of the sensor above the wheel-contact plane [m], in [0, 10]."""
    no_hit_value: float = 1.0
    """Reading of a beam that hits nothing within range [-], in [-10, 10]; hits read range / max in [0, 1)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        e = self.elevations_deg
        if not isinstance(e, tuple | list) or not 1 <= len(e) <= 64:
            raise ValueError(f"{name}.elevations_deg must be a tuple of 1 to 64 angles [deg]; got {e!r}")
        for k, v in enumerate(e):
            check_range(f"{name}.elevations_deg[{k}]", v, -90.0, 90.0)
        b = self.beams_per_layer
        if not isinstance(b, int | np.integer) or isinstance(b, bool) or not 1 <= b <= 1024:
            raise ValueError(f"{name}.beams_per_layer must be an integer in [1, 1024]; got {b!r}")
        check_range(f"{name}.fov_deg", self.fov_deg, 0.0, 360.0, low_open=True)
        check_range(f"{name}.max_range_m", self.max_range_m, 0.0, 1000.0, low_open=True)
        check_range(f"{name}.mount_height_m", self.mount_height_m, 0.0, 10.0)
        check_range(f"{name}.no_hit_value", self.no_hit_value, -10.0, 10.0)

    @property
    def beams(self) -> int:
        return len(self.elevations_deg) * int(self.beams_per_layer)

    def directions(self) -> NDArray[np.float64]:
        """(beams, 3) unit beam directions in the body frame, layer-major (layer 0's beams first)."""
        b = int(self.beams_per_layer)
        fov = math.radians(self.fov_deg)
        step = fov / b if self.fov_deg >= 360.0 else (fov / (b - 1) if b > 1 else 0.0)
        az = -0.5 * fov + step * np.arange(b) if b > 1 or self.fov_deg >= 360.0 else np.zeros(1)
        el = np.radians(np.asarray(self.elevations_deg, np.float64))
        ce, se = np.cos(el)[:, None], np.sin(el)[:, None]
        d = np.stack(np.broadcast_arrays(ce * np.cos(az), ce * np.sin(az), se), axis=-1)
        return np.ascontiguousarray(d.reshape(-1, 3))


@nb.njit(cache=True, inline="always")
def _first_root(f0: float, fm: float, f1: float, length: float) -> float:
    """Smallest tau in [0, length] where the quadratic through (0, f0), (L/2, fm), (L, f1) is <= 0; -1 if none.

    Needs f0 > 0.
    """
    # f(tau) = a + b tau + c tau^2
    a = f0
    c = 2.0 * (f1 - 2.0 * fm + f0) / (length * length)
    b = (f1 - f0) / length - c * length
    if abs(c) * length < 1e-12 * (abs(b) + 1e-300):
        if b >= 0.0:
            return -1.0
        tau = -a / b
        return tau if tau <= length else -1.0
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return -1.0
    sq = math.sqrt(disc)
    # numerically stable roots
    q = -0.5 * (b + sq) if b >= 0.0 else -0.5 * (b - sq)
    r1 = q / c
    r2 = a / q if q != 0.0 else r1
    lo = min(r1, r2)
    hi = max(r1, r2)
    if 0.0 <= lo <= length:
        return lo
    if 0.0 <= hi <= length and lo < 0.0:
        return hi  # c < 0: the roots straddle 0 and the later one is the crossing
    return -1.0


@nb.njit(cache=True)
def cast_ray(
    h: NDArray[np.float32],
    inv_cell: float,
    ox: float,
    oy: float,
    scale: float,
    px: float,
    py: float,
    pz: float,
    dx: float,
    dy: float,
    dz: float,
    max_range: float,
) -> float:
    """Distance along the unit ray (d) from p to the first crossing of the scaled bilinear surface; -1 if none."""
    ny, nx = h.shape
    u0 = (px - ox) * inv_cell
    v0 = (py - oy) * inv_cell
    if not (0.0 <= u0 <= nx - 1.0 and 0.0 <= v0 <= ny - 1.0):
        return -1.0
    du = dx * inv_cell
    dv = dy * inv_cell
    ix = min(int(u0), nx - 2)
    iy = min(int(v0), ny - 2)
    step_x = 1 if du > 0.0 else -1
    step_y = 1 if dv > 0.0 else -1
    inf = math.inf
    if du > 0.0:
        t_max_x = (ix + 1 - u0) / du
        t_dx = 1.0 / du
    elif du < 0.0:
        t_max_x = (ix - u0) / du
        t_dx = -1.0 / du
    else:
        t_max_x = inf
        t_dx = inf
    if dv > 0.0:
        t_max_y = (iy + 1 - v0) / dv
        t_dy = 1.0 / dv
    elif dv < 0.0:
        t_max_y = (iy - v0) / dv
        t_dy = -1.0 / dv
    else:
        t_max_y = inf
        t_dy = inf
    t0 = 0.0
    while True:
        t1 = min(t_max_x, t_max_y, max_range)
        h00 = h[iy, ix]
        h01 = h[iy, ix + 1]
        h10 = h[iy + 1, ix]
        h11 = h[iy + 1, ix + 1]
        # the bilinear cell lies below its highest corner: a segment above that cannot cross it
        if min(pz + t0 * dz, pz + t1 * dz) <= scale * max(max(h00, h01), max(h10, h11)):
            f0 = 0.0
            fm = 0.0
            f1 = 0.0
            for k in range(3):
                t = t0 if k == 0 else (0.5 * (t0 + t1) if k == 1 else t1)
                fx = u0 + t * du - ix
                fy = v0 + t * dv - iy
                surface = (h00 * (1.0 - fx) + h01 * fx) * (1.0 - fy) + (h10 * (1.0 - fx) + h11 * fx) * fy
                f = pz + t * dz - scale * surface
                if k == 0:
                    f0 = f
                elif k == 1:
                    fm = f
                else:
                    f1 = f
            if f0 <= 0.0:
                return t0
            if t1 > t0:
                tau = _first_root(f0, fm, f1, t1 - t0)
                if tau >= 0.0:
                    return t0 + tau
        if t1 >= max_range:
            return -1.0
        if t_max_x < t_max_y:
            ix += step_x
            t0 = t_max_x
            t_max_x += t_dx
        else:
            iy += step_y
            t0 = t_max_y
            t_max_y += t_dy
        if ix < 0 or ix > nx - 2 or iy < 0 or iy > ny - 2:
            return -1.0


class LidarBeams(NamedTuple):
    """Beam pattern and range, in the order :func:`cast_lidar` takes them (``*beams``)."""

    directions: NDArray[np.float64]
    """(beams, 3) unit directions in the body frame."""
    mount_height: float
    """Height of the sensor above the wheel-contact plane [m]."""
    max_range: float
    """Maximum range [m]."""
    no_hit_value: float
    """Reading of a beam that hits nothing within range."""


@batch_kernel(rows_arg="x")
def cast_lidar(
    stack: NDArray[np.float32],
    inv_cell: float,
    ox: float,
    oy: float,
    world: NDArray[np.int64],
    scale: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    z: NDArray[np.float64],
    roll: NDArray[np.float64],
    pitch: NDArray[np.float64],
    yaw: NDArray[np.float64],
    directions: NDArray[np.float64],
    mount_height: float,
    max_range: float,
    no_hit_value: float,
    out: NDArray[np.float32],
) -> None:
    """``out[m, k]``: reading of beam k of robot m (module docstring) at pose (x, y, z, roll, pitch, yaw)."""
    beams = directions.shape[0]
    for m in nb.prange(x.shape[0]):
        h = stack[world[m]]
        cr, sr = math.cos(roll[m]), math.sin(roll[m])
        cp, sp = math.cos(pitch[m]), math.sin(pitch[m])
        cy, sy = math.cos(yaw[m]), math.sin(yaw[m])
        # R = Rz(yaw) Ry(pitch) Rx(roll)
        r00, r01, r02 = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
        r10, r11, r12 = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
        r20, r21, r22 = -sp, cp * sr, cp * cr
        px = x[m] + r02 * mount_height
        py = y[m] + r12 * mount_height
        pz = z[m] + r22 * mount_height
        for k in range(beams):
            bx, by, bz = directions[k, 0], directions[k, 1], directions[k, 2]
            dx = r00 * bx + r01 * by + r02 * bz
            dy = r10 * bx + r11 * by + r12 * bz
            dz = r20 * bx + r21 * by + r22 * bz
            t = cast_ray(h, inv_cell, ox, oy, scale[m], px, py, pz, dx, dy, dz, max_range)
            out[m, k] = no_hit_value if t < 0.0 else t / max_range


def rotation(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """Body-to-world rotation matrix Rz(yaw) Ry(pitch) Rx(roll) (for references and tests)."""
    return rotation_matrix(roll, pitch, yaw)


class HeightmapLidarSensor(Sensor):
    """The sparse 3D lidar as flat columns ``lidar`` (``beams`` readings, layer-major) on
    :class:`~navrl.worlds.sources.TerrainWorlds`, cast at the robot's full pose after every reset and step."""

    def __init__(self, config: Lidar3DConfig) -> None:
        self.config = config
        self.fields = (("lidar", config.beams),)
        self._beams = LidarBeams(
            config.directions(), float(config.mount_height_m), float(config.max_range_m), float(config.no_hit_value)
        )
        self.readings = np.zeros((0, config.beams), np.float32)

    def bind(self, env: ComposedEnv) -> None:
        self.readings = np.zeros((env.num_envs, self.config.beams), np.float32)

    def space(self, env: ComposedEnv) -> tuple[list[float], list[float]]:
        c = self.config
        return [min(0.0, c.no_hit_value)] * c.beams, [max(1.0, c.no_hit_value)] * c.beams

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        self.readings[rows] = self._cast(env, rows)

    def update(self, env: ComposedEnv) -> None:
        self.readings = self._cast(env, None)

    def fill(self, env: ComposedEnv, sel: Any, out: NDArray[np.float32]) -> None:
        out[:] = self.readings[sel]

    def _cast(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.float32]:
        sel = slice(None) if rows is None else rows
        c, worlds = self.config, env.worlds
        p = worlds.pool  # type: ignore[attr-defined]
        pose = env.pose[sel]
        out = np.empty((len(pose), c.beams), np.float32)
        columns = (pose[:, 0], pose[:, 1], env.height[sel], env.roll[sel], env.pitch[sel], pose[:, 2])
        cast_lidar(*p.heightmaps, np.ascontiguousarray(env.world[sel]), np.ascontiguousarray(worlds.scale[sel]),  # type: ignore[attr-defined]
                   *(np.ascontiguousarray(a) for a in columns), *self._beams, out)  # fmt: skip
        return out
