"""The grid-yaw vehicle of seed 000: pose (x, y, yaw), three discrete actions, attitude from terrain.

Actions (seed 000, "problem formulation"): ``0`` forward, ``1`` turn right, ``2`` turn left.
Forward moves ``forward_step_m`` along the heading; a turn changes the yaw by
``turn_step_deg`` (right = clockwise, negative) and then moves ``turn_advance_m`` along the new
heading (0 turns in place). The vehicle is kinematic: it goes where the action says, and the
terrain decides its attitude.

Attitude comes from the four wheel contact points at body coordinates (±length/2, ±width/2),
not from the centre point alone: with ``z_fl, z_fr, z_rl, z_rr`` the terrain heights under them,

    pitch = atan2(mean(z_rear) - mean(z_front), length)    # positive nose down (FLU, about +y)
    roll  = atan2(mean(z_left) - mean(z_right), width)     # positive left side up (about +x)
    z     = mean of the four heights

which is the least-squares plane through the four contacts.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import gymnasium as gym
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Robot, inside
from navrl.core.config import check_range
from navrl.core.geometry import wrap_angle
from navrl.core.kernels import batch_kernel, columns
from navrl.worlds.terrain import bilinear_at

FORWARD, RIGHT, LEFT = 0, 1, 2
ACTION_NAMES = ("forward", "right", "left")


class Footprint(NamedTuple):
    """Wheel-contact rectangle of a vehicle, in the order :func:`attitude` takes it (``*footprint``)."""

    length: float
    """Front-to-rear contact distance [m]."""
    width: float
    """Left-to-right contact distance [m]."""


@dataclass(frozen=True)
class GridYawVehicleConfig:
    """Step sizes and footprint of the grid-yaw vehicle (defaults: a Clearpath Jackal-sized UGV)."""

    forward_step_m: float = 0.2
    """Distance of one forward action [m]."""
    turn_step_deg: float = 15.0
    """Yaw change of one turn action [deg]."""
    turn_advance_m: float = 0.1
    """Distance moved along the new heading by a turn action [m]; 0 turns in place."""
    length_m: float = 0.5
    """Distance between front and rear wheel contacts [m]."""
    width_m: float = 0.4
    """Distance between left and right wheel contacts [m]."""
    step_duration_s: float = 0.5
    """Simulated time of one action [s] (0.4 m/s forward); used to report time and speed only."""

    def __post_init__(self) -> None:
        check_range("GridYawVehicleConfig.forward_step_m", self.forward_step_m, 0.0, 10.0, low_open=True)
        check_range("GridYawVehicleConfig.turn_step_deg", self.turn_step_deg, 0.0, 180.0, low_open=True)
        check_range("GridYawVehicleConfig.turn_advance_m", self.turn_advance_m, 0.0, 10.0)
        check_range("GridYawVehicleConfig.length_m", self.length_m, 0.0, 20.0, low_open=True)
        check_range("GridYawVehicleConfig.width_m", self.width_m, 0.0, 20.0, low_open=True)
        check_range("GridYawVehicleConfig.step_duration_s", self.step_duration_s, 0.0, 60.0, low_open=True)

    @property
    def radius_m(self) -> float:
        """Half diagonal of the footprint: the vehicle is on the map while its centre is this far inside."""
        return 0.5 * math.hypot(self.length_m, self.width_m)

    @property
    def footprint(self) -> Footprint:
        return Footprint(float(self.length_m), float(self.width_m))

    def action_table(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(yaw change [rad], advance [m]) for actions forward, right, left (read-only, built once)."""
        return _action_table(self.turn_step_deg, self.forward_step_m, self.turn_advance_m)


@functools.lru_cache(maxsize=64)
def _action_table(
    turn_step_deg: float, forward_step_m: float, turn_advance_m: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    d = math.radians(turn_step_deg)
    dyaw, advance = np.array([0.0, -d, d]), np.array([forward_step_m, turn_advance_m, turn_advance_m])
    dyaw.flags.writeable = advance.flags.writeable = False
    return dyaw, advance


def next_pose(
    config: GridYawVehicleConfig,
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    yaw: NDArray[np.float64],
    action: NDArray[np.int64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Pose after ``action``; all arrays broadcast together."""
    dyaw, advance = config.action_table()
    new_yaw = wrap_angle(yaw + dyaw[action])
    step = advance[action]
    return x + step * np.cos(new_yaw), y + step * np.sin(new_yaw), new_yaw


@batch_kernel(rows_arg="x")
def attitude(
    stack: NDArray[np.float32],
    inv_cell: float,
    ox: float,
    oy: float,
    world: NDArray[np.int64],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    yaw: NDArray[np.float64],
    length: float,
    width: float,
    roll: NDArray[np.float64],
    pitch: NDArray[np.float64],
    z: NDArray[np.float64],
) -> None:
    """Roll, pitch [rad] and height [m] of vehicles at poses (x, y, yaw) on worlds ``world``."""
    hl = 0.5 * length
    hw = 0.5 * width
    for m in nb.prange(x.shape[0]):
        h = stack[world[m]]
        c = math.cos(yaw[m])
        s = math.sin(yaw[m])
        # contacts: front-left, front-right, rear-left, rear-right
        zfl = bilinear_at(h, inv_cell, ox, oy, x[m] + c * hl - s * hw, y[m] + s * hl + c * hw)
        zfr = bilinear_at(h, inv_cell, ox, oy, x[m] + c * hl + s * hw, y[m] + s * hl - c * hw)
        zrl = bilinear_at(h, inv_cell, ox, oy, x[m] - c * hl - s * hw, y[m] - s * hl + c * hw)
        zrr = bilinear_at(h, inv_cell, ox, oy, x[m] - c * hl + s * hw, y[m] - s * hl - c * hw)
        pitch[m] = math.atan2(0.5 * (zrl + zrr - zfl - zfr), length)
        roll[m] = math.atan2(0.5 * (zfl + zrl - zfr - zrr), width)
        z[m] = 0.25 * (zfl + zfr + zrl + zrr)


_ACTIONS = np.arange(3)
_ACTIONS.flags.writeable = False
"""Forward, right, left: every action, for the look-ahead."""


class GridYawRobot(Robot):
    """The grid-yaw vehicle as a composed-env robot on :class:`~navrl.worlds.sources.TerrainWorlds`.

    With ``lookahead_tilt_deg`` it also predicts, after every reset and step, the pose and
    attitude each action would lead to (seed 000's one-step look-ahead) and whether that pose is
    traversable (footprint on the map, ``|roll|, |pitch| < lookahead_tilt_deg``); the next step
    then takes the predicted pose of the chosen action, the same numbers a fresh step computes.
    """

    def __init__(self, config: GridYawVehicleConfig, lookahead_tilt_deg: float | None = None) -> None:
        self.config = config
        self.radius_m = config.radius_m
        self.action_space = gym.spaces.Discrete(3)
        self.lookahead = lookahead_tilt_deg is not None
        self._footprint = tuple(config.footprint)
        self._tilt_limit = math.radians(lookahead_tilt_deg or 0.0)
        self.candidates = np.zeros((0, 3, 6))  # per action: x, y, yaw, roll, pitch, z
        self.traversable = np.zeros((0, 3), np.float32)
        """Whether forward, right, left lead to a traversable pose (1) or not (0), per robot."""
        self.last_action = np.zeros(0, np.int64)
        """The action of every row's last step (read by the odometry sensor)."""

    def bind(self, env: ComposedEnv) -> None:
        self.candidates = np.zeros((env.num_envs, 3, 6))
        self.traversable = np.zeros((env.num_envs, 3), np.float32)
        self.last_action = np.zeros(env.num_envs, np.int64)
        self._rows = np.arange(env.num_envs)
        self._per_pose = np.repeat(self._rows, 3)  # the row of each of the 3 predicted poses of every row

    def attitude(
        self, env: ComposedEnv, rows: Any, x: NDArray[np.float64], y: NDArray[np.float64], yaw: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(roll, pitch, z) of robots on the worlds of ``rows`` (one row per pose) at (x, y, yaw)."""
        roll, pitch, z = np.empty(len(x)), np.empty(len(x)), np.empty(len(x))
        pose = (np.ascontiguousarray(a) for a in (x, y, yaw))
        hm = env.worlds.pool.heightmaps  # type: ignore[attr-defined]
        attitude(*hm, env.world[rows], *pose, *self._footprint, roll, pitch, z)
        return roll, pitch, z

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        pose, st = env.state.pose[rows], env.state
        st.roll[rows], st.pitch[rows], st.z[rows] = self.attitude(env, rows, pose[:, 0], pose[:, 1], pose[:, 2])
        if self.lookahead:
            self._predict(env, rows)

    def step(self, env: ComposedEnv, actions: NDArray[np.int64]) -> NDArray[np.bool_]:
        self.last_action[:] = actions
        st = env.state
        if self.lookahead:  # the look-ahead already evaluated every action's next pose
            chosen = self.candidates[self._rows, actions]
            st.pose = chosen[:, :3].copy()
            st.roll, st.pitch, st.z = chosen[:, 3].copy(), chosen[:, 4].copy(), chosen[:, 5].copy()
        else:
            x, y, yaw = next_pose(self.config, st.pose[:, 0], st.pose[:, 1], st.pose[:, 2], actions)
            st.pose = columns(x, y, yaw)
            st.roll, st.pitch, st.z = self.attitude(env, slice(None), x, y, yaw)
        return self._after_step(env)

    def _after_step(self, env: ComposedEnv) -> NDArray[np.bool_]:
        """Whether each row is on the map after its step; refreshes the look-ahead from the new poses."""
        st = env.state
        on_map = inside(env.worlds.bounds_m, self.radius_m, st.pose[:, 0], st.pose[:, 1])
        if self.lookahead:
            self._predict(env, None)
        return on_map

    def _predict(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> None:
        sel = slice(None) if rows is None else rows
        pose = env.state.pose[sel]
        m = len(pose)
        x, y, yaw = next_pose(self.config, pose[:, :1], pose[:, 1:2], pose[:, 2:3], _ACTIONS)  # (m, 3) each
        x, y, yaw = x.ravel(), y.ravel(), yaw.ravel()
        per_pose = self._per_pose if rows is None else np.repeat(rows, 3)
        roll, pitch, z = self.attitude(env, per_pose, x, y, yaw)
        cand = columns(x, y, yaw, roll, pitch, z).reshape(m, 3, 6)
        ok = inside(env.worlds.bounds_m, self.radius_m, x, y)
        ok &= np.abs(roll) < self._tilt_limit
        ok &= np.abs(pitch) < self._tilt_limit
        self.candidates[sel] = cand
        self.traversable[sel] = ok.reshape(m, 3)

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``vehicle`` (:class:`GridYawVehicleConfig`); ``edge_m`` (the centre must stay this far inside the map)."""
        return {"vehicle": self.config, "edge_m": self.radius_m}
