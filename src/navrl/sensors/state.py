"""Proprioceptive and goal sensors of the composed env: columns of the flat ``state`` observation.

Each declares its named columns (``fields``), their bounds (``space``) and fills its rows; the
values are cast to float32 when written. Angles in radians, lengths in metres.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, RowSel, Sensor
from navrl.core.kernels import clip
from navrl.sensors.goal import goal_bearing

Bounds = tuple[list[float], list[float]]


class AttitudeSensor(Sensor):
    """IMU: roll, pitch (and yaw with ``yaw=True``), bounds [-pi/2, pi/2] (yaw [-pi, pi])."""

    def __init__(self, yaw: bool = False) -> None:
        self.yaw = yaw
        self.fields = (("roll", 1), ("pitch", 1), *((("yaw", 1),) if yaw else ()))

    def space(self, env: ComposedEnv) -> Bounds:
        half = np.pi / 2
        return [-half, -half] + [-np.pi] * self.yaw, [half, half] + [np.pi] * self.yaw

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        out[:, 0] = env.roll[sel]
        out[:, 1] = env.pitch[sel]
        if self.yaw:
            out[:, 2] = env.pose[sel, 2]


class GoalBearingSensor(Sensor):
    """The angle from the heading to the goal in [-pi, pi), positive to the left (seed 000's only goal input)."""

    fields = (("goal_bearing", 1),)

    def space(self, env: ComposedEnv) -> Bounds:
        return [-np.pi], [np.pi]

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        pose, goal = env.pose[sel], env.goal[sel]
        out[:, 0] = goal_bearing(pose[:, 0], pose[:, 1], pose[:, 2], goal[:, 0], goal[:, 1])


class TraversabilitySensor(Sensor):
    """Seed 000's one-step look-ahead: whether forward, right, left lead to a traversable pose, in {0, 1}.

    Reads the predictions of a robot built with a look-ahead
    (:class:`~navrl.robots.grid_yaw.GridYawRobot` with ``lookahead_tilt_deg``).
    """

    fields = (("traversable", 3),)

    def bind(self, env: ComposedEnv) -> None:
        if not getattr(env.robot, "lookahead", False):
            raise ValueError("TraversabilitySensor needs a robot built with a look-ahead (lookahead_tilt_deg)")

    def space(self, env: ComposedEnv) -> Bounds:
        return [0.0] * 3, [1.0] * 3

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        out[:] = env.robot.traversable[sel]  # type: ignore[attr-defined]


class PoseSensor(Sensor):
    """Planar pose x, y [m] and heading [rad] in the world frame (seed 002), bounded by the map."""

    fields = (("pose", 3),)

    def space(self, env: ComposedEnv) -> Bounds:
        x0, y0, x1, y1 = env.worlds.bounds_m
        return [x0, y0, -math.pi], [x1, y1, math.pi]

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        out[:] = env.pose[sel]


class CommandSensor(Sensor):
    """The last command (odometry of a velocity-commanded robot), bounded by the action space and 0
    (the command before the first step: a speed range of (0.5, 1) m/s still starts at rest)."""

    fields = (("command", 2),)

    def space(self, env: ComposedEnv) -> Bounds:
        a: Any = env.robot.action_space
        return [min(float(v), 0.0) for v in a.low], [max(float(v), 0.0) for v in a.high]

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        out[:] = env.state.velocity[sel]


class _MapPointSensor(Sensor):
    """A point x, y in the map and its height z, clipped to +-``z_bound_m`` [m]."""

    def __init__(self, z_bound_m: float) -> None:
        self.z_bound_m = z_bound_m

    def space(self, env: ComposedEnv) -> Bounds:
        x0, y0, x1, y1 = env.worlds.bounds_m
        return [x0, y0, -self.z_bound_m], [x1, y1, self.z_bound_m]

    def point(self, env: ComposedEnv, sel: RowSel) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(x, y) (m, 2) and z (m,) of the rows ``sel``."""
        raise NotImplementedError

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        xy, z = self.point(env, sel)
        out[:, 0] = xy[:, 0]
        out[:, 1] = xy[:, 1]
        out[:, 2] = clip(z, -self.z_bound_m, self.z_bound_m)


class PositionSensor(_MapPointSensor):
    """GPS: the robot's x, y, z (seed 003 III-D-b)."""

    fields = (("position", 3),)

    def point(self, env: ComposedEnv, sel: RowSel) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return env.pose[sel], env.height[sel]


class _GoalHeight(Sensor):
    """Keeps ``goal_z``: the ground height under each goal (the robot's contact plane there, at its start heading)."""

    goal_z: NDArray[np.float64]

    def bind(self, env: ComposedEnv) -> None:
        self.goal_z = np.zeros(env.num_envs)

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        goal, pose = env.goal[rows], env.pose[rows]
        self.goal_z[rows] = env.robot.attitude(env, rows, goal[:, 0], goal[:, 1], pose[:, 2])[2]


class GoalPositionSensor(_MapPointSensor, _GoalHeight):
    """The goal's x, y, z in the world frame (seed 003 III-D-b)."""

    fields = (("goal_position", 3),)

    def point(self, env: ComposedEnv, sel: RowSel) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return env.goal[sel], self.goal_z[sel]


class GoalInBodySensor(_GoalHeight):
    """The goal relative to the robot: cos, sin of its bearing; min(distance, ``distance_norm_m``) /
    ``distance_norm_m`` in [0, 1]; climb (goal z - z) / max(distance, 1 m) clipped to [-1, 1]."""

    fields = (("goal_direction", 2), ("goal_distance", 1), ("goal_climb", 1))

    def __init__(self, distance_norm_m: float) -> None:
        self.distance_norm_m = distance_norm_m

    def space(self, env: ComposedEnv) -> Bounds:
        return [-1.0, -1.0, 0.0, -1.0], [1.0, 1.0, 1.0, 1.0]

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        pose, goal = env.pose[sel], env.goal[sel]
        bearing = goal_bearing(pose[:, 0], pose[:, 1], pose[:, 2], goal[:, 0], goal[:, 1])
        d = env.distance[sel]
        out[:, 0] = np.cos(bearing)
        out[:, 1] = np.sin(bearing)
        out[:, 2] = np.minimum(d, self.distance_norm_m) / self.distance_norm_m
        out[:, 3] = clip((self.goal_z[sel] - env.height[sel]) / np.maximum(d, 1.0), -1.0, 1.0)


ODOMETRY_BOUND_M = 2.0
"""Odometry displacements are clipped to +-this [m] (a grid-yaw action moves at most 0.2 m; sliding more)."""


class OdometrySensor(Sensor):
    """The extended architecture's input (seed 000, "architecture extension"): the motion since the last step.

    ``odometry``: the previous step's (dx, dy) [m] in the previous body frame (x forward, y left),
    clipped to +-``ODOMETRY_BOUND_M``, and dpsi [rad] wrapped to [-pi, pi]; ``previous_action``: the
    previous action one-hot (all zeros on an episode's first step). Seed 000 does not say how it
    encodes "the geometric transformation between timesteps"; this is the planar rigid transform
    (the 3D one's z, roll and pitch changes are already in the height and attitude inputs).
    Reads the robot's ``last_action`` (:class:`~navrl.robots.grid_yaw.GridYawRobot`).
    """

    fields = (("odometry", 3), ("previous_action", 3))

    def __init__(self, actions: int = 3) -> None:
        self.actions = actions
        self.prev_pose = np.zeros((0, 3))
        self.odometry = np.zeros((0, 3))
        self.previous_action = np.zeros((0, actions), np.float32)

    def bind(self, env: ComposedEnv) -> None:
        if not hasattr(env.robot, "last_action"):
            raise ValueError("OdometrySensor needs a robot that records its last_action (GridYawRobot)")
        self.prev_pose = np.zeros((env.num_envs, 3))
        self.odometry = np.zeros((env.num_envs, 3))
        self.previous_action = np.zeros((env.num_envs, self.actions), np.float32)

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        self.prev_pose[rows] = env.pose[rows]
        self.odometry[rows] = 0.0
        self.previous_action[rows] = 0.0

    def update(self, env: ComposedEnv) -> None:
        pose, prev = env.pose, self.prev_pose
        dx, dy = pose[:, 0] - prev[:, 0], pose[:, 1] - prev[:, 1]
        c, s = np.cos(prev[:, 2]), np.sin(prev[:, 2])
        b = ODOMETRY_BOUND_M
        self.odometry[:, 0] = np.clip(c * dx + s * dy, -b, b)
        self.odometry[:, 1] = np.clip(-s * dx + c * dy, -b, b)
        self.odometry[:, 2] = np.arctan2(np.sin(pose[:, 2] - prev[:, 2]), np.cos(pose[:, 2] - prev[:, 2]))
        self.previous_action[:] = 0.0
        self.previous_action[np.arange(env.num_envs), env.robot.last_action] = 1.0  # type: ignore[attr-defined]
        self.prev_pose[:] = pose

    def space(self, env: ComposedEnv) -> Bounds:
        b = ODOMETRY_BOUND_M
        return [-b, -b, -math.pi] + [0.0] * self.actions, [b, b, math.pi] + [1.0] * self.actions

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        out[:, :3] = self.odometry[sel]
        out[:, 3:] = self.previous_action[sel]
