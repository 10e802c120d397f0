"""A differential-drive (skid-steer) robot on terrain: seed 003's six-wheeled Moose.

Actions are normalised wheel-group speeds ``a = [v_left, v_right] in [-1, 1]^2`` (seed 003,
III-D-a), scaled by ``max_wheel_speed_mps``. The motion model is kinematic, integrated in
``substeps`` equal sub-steps of ``h = step_duration_s / substeps`` seconds:

    v     = max_wheel_speed_mps * (v_left + v_right) / 2        # commanded speed along the heading [m/s]
    omega = max_wheel_speed_mps * (v_right - v_left) / track_m  # yaw rate [rad/s], counter-clockwise

Each sub-step turns by ``omega * h`` and moves along the mid-step heading. The terrain decides how
far: with ``theta`` the incline of the straight move (``atan`` of the height change of the centre
over the horizontal distance ``|v| h``; positive uphill, whatever the driving direction),

    theta >= climb_limit_deg:   no translation (the wheels spin; the robot may still turn in place)
    0 <= theta < climb_limit:   horizontal step = |v| h * cos(theta) * (1 - theta / climb_limit)
    theta < 0 (downhill):       horizontal step = |v| h * cos(theta)

so the robot slows linearly to a stop as the slope ahead approaches its limit and cannot climb
past it; it never slides (a conservative simplification: on too steep ground it stays put). Its
attitude is the wheel-contact plane of :func:`navrl.robots.grid_yaw.attitude` over the
``length_m x width_m`` footprint (roll positive left side up, pitch positive nose down); it tips
over when ``|roll| >= max_roll_deg`` or ``|pitch| >= max_pitch_deg`` (the env ends the episode).

Every height is multiplied by a per-robot ``scale`` (1 on the real map; a curriculum uses
gentler copies of the same worlds), which scales ``tan`` of every slope by the same factor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import gymnasium as gym
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Robot, inside
from navrl.core.config import check_range
from navrl.core.geometry import wrap_angle_scalar
from navrl.core.kernels import batch_kernel, columns
from navrl.robots.grid_yaw import attitude
from navrl.worlds.terrain import HeightmapStack, bilinear_at

_MIN_SIZE_M = 0.01
"""Smallest track, length and width [m]."""
_MIN_STEP_S = 0.001
"""Shortest control period [s]."""


class DriveLimits(NamedTuple):
    """Speed, geometry and integration of the motion model, in the order :func:`drive` takes them (``*limits``)."""

    max_speed: float
    """Wheel speed at ``|a| = 1`` [m/s]."""
    track: float
    """Distance between the wheel groups [m]."""
    climb_limit: float
    """Steepest incline it can drive up [rad]."""
    dt: float
    """Duration of one action [s]."""
    substeps: int
    """Integration sub-steps per action."""


@dataclass(frozen=True)
class DiffDriveConfig:
    """Geometry, speed and limits of the skid-steer robot (defaults: a Clearpath Moose-sized UGV)."""

    max_wheel_speed_mps: float = 1.2
    """Wheel speed at ``|a| = 1`` [m/s], in (0, 20]; the robot's top speed on level ground."""
    track_m: float = 1.1
    """Distance between the left and right wheel groups [m], in [0.01, 20]."""
    length_m: float = 1.6
    """Front-to-rear wheel contact distance (attitude footprint) [m], in [0.01, 20]."""
    width_m: float = 1.1
    """Left-to-right wheel contact distance (attitude footprint) [m], in [0.01, 20]."""
    climb_limit_deg: float = 30.0
    """Steepest incline it can drive up [deg], in (0, 90); it slows linearly towards it."""
    max_roll_deg: float = 35.0
    """It tips over at this |roll| [deg], in (0, 90]."""
    max_pitch_deg: float = 40.0
    """It tips over at this |pitch| [deg], in (0, 90]."""
    step_duration_s: float = 0.4
    """Simulated time of one action (control period) [s], in [0.001, 10]; 600 s are 1,500 steps."""
    substeps: int = 2
    """Integration sub-steps per action, in [1, 100]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.max_wheel_speed_mps", self.max_wheel_speed_mps, 0.0, 20.0, low_open=True)
        for f in ("track_m", "length_m", "width_m"):  # 5e-324 m: an infinite yaw rate (NaN poses)
            check_range(f"{name}.{f}", getattr(self, f), _MIN_SIZE_M, 20.0)
        check_range(f"{name}.climb_limit_deg", self.climb_limit_deg, 0.0, 90.0, low_open=True, high_open=True)
        check_range(f"{name}.max_roll_deg", self.max_roll_deg, 0.0, 90.0, low_open=True)
        check_range(f"{name}.max_pitch_deg", self.max_pitch_deg, 0.0, 90.0, low_open=True)
        check_range(f"{name}.step_duration_s", self.step_duration_s, _MIN_STEP_S, 10.0)
        if not isinstance(self.substeps, int | np.integer) or isinstance(self.substeps, bool):
            raise ValueError(f"{name}.substeps must be an integer in [1, 100]; got {self.substeps!r}")
        check_range(f"{name}.substeps", int(self.substeps), 1, 100)

    @property
    def radius_m(self) -> float:
        """Half diagonal of the footprint: the robot is on the map while its centre is this far inside."""
        return 0.5 * math.hypot(self.length_m, self.width_m)

    @property
    def limits(self) -> DriveLimits:
        """The motion model's parameters, as :func:`drive` takes them."""
        return DriveLimits(
            float(self.max_wheel_speed_mps), float(self.track_m), math.radians(self.climb_limit_deg),
            float(self.step_duration_s), int(self.substeps),
        )  # fmt: skip


@batch_kernel(rows_arg="x")
def drive(
    stack: NDArray[np.float32],
    inv_cell: float,
    ox: float,
    oy: float,
    world: NDArray[np.int64],
    scale: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    yaw: NDArray[np.float64],
    left: NDArray[np.float32],
    right: NDArray[np.float32],
    max_speed: float,
    track: float,
    climb_limit: float,
    dt: float,
    substeps: int,
    blocked: NDArray[np.int64],
) -> None:
    """Advance every robot one action in place (module docstring); ``blocked`` counts sub-steps
    whose move was refused because the incline ahead was at or beyond ``climb_limit`` [rad]."""
    h = dt / substeps
    for m in nb.prange(x.shape[0]):
        hm = stack[world[m]]
        s = scale[m]
        v = max_speed * 0.5 * (float(left[m]) + float(right[m]))
        w = max_speed * (float(right[m]) - float(left[m])) / track
        px, py, pyaw = x[m], y[m], yaw[m]
        count = 0
        for _ in range(substeps):
            mid = pyaw + 0.5 * w * h
            ds = abs(v) * h
            if ds > 0.0:
                dx = v * h * math.cos(mid)
                dy = v * h * math.sin(mid)
                z0 = s * bilinear_at(hm, inv_cell, ox, oy, px, py)
                z1 = s * bilinear_at(hm, inv_cell, ox, oy, px + dx, py + dy)
                theta = math.atan((z1 - z0) / ds)
                if theta >= climb_limit:
                    count += 1
                else:
                    factor = math.cos(theta)
                    if theta > 0.0:
                        factor *= 1.0 - theta / climb_limit
                    px += factor * dx
                    py += factor * dy
            pyaw += w * h
        x[m] = px
        y[m] = py
        yaw[m] = wrap_angle_scalar(pyaw)
        blocked[m] = count


def scaled_attitude(
    hm: HeightmapStack,
    world: NDArray[np.int64],
    scale: NDArray[np.float64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    yaw: NDArray[np.float64],
    config: DiffDriveConfig,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(roll, pitch [rad], height [m]) of robots at (x, y, yaw) on worlds whose heights are scaled.

    The wheel-contact plane of :func:`navrl.robots.grid_yaw.attitude` is linear in the heights, so
    on heights scaled by ``s`` its ``tan(roll)``, ``tan(pitch)`` and height scale by ``s``.
    """
    n = len(x)
    roll, pitch, z = np.empty(n), np.empty(n), np.empty(n)
    pose = (np.ascontiguousarray(a, np.float64) for a in (x, y, yaw))
    attitude(*hm, world, *pose, float(config.length_m), float(config.width_m), roll, pitch, z)
    if not np.all(scale == 1.0):
        roll = np.arctan(scale * np.tan(roll))
        pitch = np.arctan(scale * np.tan(pitch))
        z = scale * z
    return roll, pitch, z


class DiffDriveRobot(Robot):
    """The skid-steer robot as a composed-env robot on :class:`~navrl.worlds.sources.TerrainWorlds`
    (heights scaled by the world source's per-robot ``scale``); ``blocked`` (N,) counts the
    sub-steps of the last action refused by the climb limit."""

    def __init__(self, config: DiffDriveConfig) -> None:
        self.config = config
        self.radius_m = config.radius_m
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.blocked = np.zeros(0, np.int64)
        self._limits = config.limits

    def bind(self, env: ComposedEnv) -> None:
        self.blocked = np.zeros(env.num_envs, np.int64)

    def attitude(
        self, env: ComposedEnv, rows: Any, x: NDArray[np.float64], y: NDArray[np.float64], yaw: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(roll, pitch, z) of robots on the (scaled) worlds of ``rows`` (one row per pose) at (x, y, yaw)."""
        worlds: Any = env.worlds
        world, scale = env.world[rows], worlds.scale[rows]
        return scaled_attitude(worlds.pool.heightmaps, world, scale, x, y, yaw, self.config)

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        self.blocked[rows] = 0
        pose, st = env.state.pose[rows], env.state
        st.roll[rows], st.pitch[rows], st.z[rows] = self.attitude(env, rows, pose[:, 0], pose[:, 1], pose[:, 2])

    def step(self, env: ComposedEnv, actions: NDArray[np.float32]) -> NDArray[np.bool_]:
        st, worlds = env.state, env.worlds
        x, y, yaw = (np.ascontiguousarray(st.pose[:, k]) for k in range(3))
        left = np.ascontiguousarray(actions[:, 0])
        right = np.ascontiguousarray(actions[:, 1])
        hm, scale = worlds.pool.heightmaps, worlds.scale  # type: ignore[attr-defined]
        drive(*hm, env.world, scale, x, y, yaw, left, right, *self._limits, self.blocked)
        st.pose = columns(x, y, yaw)
        st.roll, st.pitch, st.z = self.attitude(env, slice(None), x, y, yaw)
        return inside(worlds.bounds_m, self.radius_m, x, y)

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``vehicle`` (:class:`DiffDriveConfig`), ``edge_m``, ``drive = "differential"`` (the action is
        ``[v_left, v_right]``), ``dt`` [s], ``max_tilt_deg`` (the smaller tip-over limit)."""
        v = self.config
        return {
            "edge_m": self.radius_m,
            "vehicle": v,
            "drive": "differential",
            "dt": v.step_duration_s,
            "max_tilt_deg": min(v.max_roll_deg, v.max_pitch_deg),
        }
