"""A kinematic drone with seed 004's six discrete moves (local navigation, §3.3.1 and the authors' code).

Actions, in the code's order (``Discrete(6)``): 0 terminate (no move: the task decides what it
means), 1 forward ``forward_m`` = 0.25 m along the heading, 2 rotate ``turn_deg`` = 10 deg left
(counter-clockwise), 3 rotate 10 deg right, 4 ascend ``climb_m`` = 0.25 m, 5 descend 0.25 m. Moves
are set directly (kinematic: AirSim's move commands, without their dynamics). The body (its radius and
half height) is the world's collision test (:class:`~navrl.worlds.flight_worlds.FlightWorlds`), not
the robot's; ``env.state.z`` holds the height, ``env.state.velocity`` is empty (no command vector).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Robot, inside
from navrl.core.config import check_range
from navrl.core.geometry import wrap_angle

TERMINATE, FORWARD, LEFT, RIGHT, UP, DOWN = range(6)
ACTION_NAMES = ("terminate", "forward", "rotate left", "rotate right", "ascend", "descend")
"""Seed 004's actions in the code's order."""


@dataclass(frozen=True)
class WaypointDroneConfig:
    """Step sizes and body of the six-action drone (seed 004: 0.25 m, 10 deg)."""

    forward_m: float = 0.25
    """A forward step [m], in (0, 5] (seed 004: 0.25)."""
    turn_deg: float = 10.0
    """A rotation [deg], in (0, 180] (seed 004: 10)."""
    climb_m: float = 0.25
    """An ascend or descend step [m], in (0, 5] (seed 004: 0.25)."""
    radius_m: float = 0.25
    """Radius of the body cylinder [m], in (0, 2] (AirSim's quadrotor spans ~0.5 m; the seed gives none)."""
    half_height_m: float = 0.1
    """Half height of the body cylinder [m], in (0, 1]."""
    step_duration_s: float = 0.5
    """Nominal time of one move [s], for time metrics only, in (0, 10] (the seed gives none)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.forward_m", self.forward_m, 0.0, 5.0, low_open=True)
        check_range(f"{name}.turn_deg", self.turn_deg, 0.0, 180.0, low_open=True)
        check_range(f"{name}.climb_m", self.climb_m, 0.0, 5.0, low_open=True)
        check_range(f"{name}.radius_m", self.radius_m, 0.0, 2.0, low_open=True)
        check_range(f"{name}.half_height_m", self.half_height_m, 0.0, 1.0, low_open=True)
        check_range(f"{name}.step_duration_s", self.step_duration_s, 0.0, 10.0, low_open=True)


def move(
    pose: NDArray[np.float64], z: NDArray[np.float64], actions: NDArray[np.int64], config: WaypointDroneConfig
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """New (pose (N, 3) x, y, yaw; z (N,)) after ``actions``; planners call it to predict a move."""
    a = np.asarray(actions, np.int64)
    out = pose.copy()
    fwd = a == FORWARD
    out[fwd, 0] += config.forward_m * np.cos(pose[fwd, 2])
    out[fwd, 1] += config.forward_m * np.sin(pose[fwd, 2])
    turn = math.radians(config.turn_deg)
    rot = (a == LEFT) | (a == RIGHT)
    out[rot, 2] = wrap_angle(pose[rot, 2] + np.where(a[rot] == LEFT, turn, -turn))
    z_new = z + config.climb_m * ((a == UP).astype(np.float64) - (a == DOWN))
    return out, z_new


class WaypointDrone(Robot):
    """The six-action kinematic drone as a composed-env robot; ``last_action`` (N,) is the step's action."""

    def __init__(self, config: WaypointDroneConfig, start_z_m: float) -> None:
        self.config = config
        self.radius_m = config.radius_m
        self.start_z_m = start_z_m
        """Height of every new episode's start [m]."""
        self.action_space = gym.spaces.Discrete(6)
        self.last_action = np.zeros(0, np.int64)

    def bind(self, env: ComposedEnv) -> None:
        self.last_action = np.zeros(env.num_envs, np.int64)

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        env.state.z[rows] = self.start_z_m
        self.last_action[rows] = TERMINATE

    def step(self, env: ComposedEnv, actions: NDArray[np.int64]) -> NDArray[np.bool_]:
        st = env.state
        self.last_action = np.asarray(actions, np.int64).copy()
        st.pose, st.z = move(st.pose, st.z, self.last_action, self.config)
        return inside(env.worlds.bounds_m, 0.0, st.pose[:, 0], st.pose[:, 1])

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``vehicle`` (:class:`WaypointDroneConfig`); ``z`` (N,) the drone's height [m]."""
        return {"vehicle": self.config, "z": env.state.z}
