"""A quadrotor flown by the geometric controller as a composed-env robot (seed 001 §3.4; §6.2 item 1).

:class:`QuadrotorDrone` wraps :class:`~navrl.robots.geometric_controller.ControlledMultirotor`: each
env step turns the action into the controller's velocity command ``(v_x, v_y, w_z)`` in [-1, 1]^3
(body frame, FLU) and runs ``decimation`` physics substeps of 0.004 s of controller + rigid-body
dynamics for every robot in one numba call. Actions are either the discrete motion primitives of
:mod:`navrl.robots.kinematic_drone` (``actions="A1"`` or ``"A2"``: each index is its primitive's
vector, so a policy trained on the kinematic drone issues the same commands) or ``"continuous"``:
``Box(-1, 1, (3,))`` clipped into the box.

State written per step: ``pose`` (x, y, yaw), ``z``, ``roll``, ``pitch`` from the rigid body;
``velocity`` the last command ``(v_x, v_y, w_z)``; :attr:`QuadrotorDrone.body_velocity` the measured
body-frame velocity. The robot is off the map when its centre leaves the world's bounds shrunk
by its radius, or when it leaves ``[min_height_m, max_height_m]`` (a crash) or its state stops being
finite. Walls are the world's collision test at the world's flight height: the controller holds
the reference height within about a centimetre (benchmarks/controller_validation.py), so the
fixed-height test stands for the body's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Robot, inside
from navrl.core.config import check_choice, check_nested, check_range
from navrl.robots.geometric_controller import ControlledMultirotor, GeometricControllerConfig
from navrl.robots.kinematic_drone import PRIMITIVES
from navrl.robots.multirotor import MultirotorConfig

ACTIONS = (*PRIMITIVES, "continuous")
"""Action sets: the kinematic drone's primitive sets, or the controller's command box."""


@dataclass(frozen=True)
class QuadrotorDroneConfig:
    """Actions, vehicle, controller and safety limits of the controlled quadrotor (module docstring)."""

    actions: str = "A1"
    """'A1', 'A2' (discrete primitives, :data:`navrl.robots.kinematic_drone.PRIMITIVES`) or 'continuous'."""
    model: MultirotorConfig = field(default_factory=MultirotorConfig)
    """The rigid body (PX4 Iris by default) and its physics step (0.004 s)."""
    controller: GeometricControllerConfig = field(default_factory=GeometricControllerConfig)
    """Gains, reference smoothing, velocity limits, flight height and decimation (substeps per env step)."""
    radius_m: float = 0.3
    """Radius of the drone's disc at flight height [m] (the world's collision test), in (0, 2]."""
    min_height_m: float = 0.2
    """Below this height [m] the drone has crashed (off the map), in [0, max_height_m)."""
    max_height_m: float = 2.9
    """Above this height [m] the drone has crashed (off the map), in (min_height_m, 1000]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.actions", self.actions, ACTIONS)
        check_nested(self)
        check_range(f"{name}.radius_m", self.radius_m, 0.0, 2.0, low_open=True)
        check_range(f"{name}.max_height_m", self.max_height_m, 0.0, 1000.0, low_open=True)
        check_range(f"{name}.min_height_m", self.min_height_m, 0.0, self.max_height_m, high_open=True)
        h = self.controller.flight_height_m
        if not self.min_height_m < h < self.max_height_m:
            raise ValueError(
                f"{name}.controller.flight_height_m must lie in (min_height_m, max_height_m) = "
                f"({self.min_height_m}, {self.max_height_m}); got {h}"
            )

    @property
    def step_duration_s(self) -> float:
        """One env step [s]: decimation x the physics step."""
        return self.controller.decimation * self.model.dt_s

    @property
    def linear_speed_mps(self) -> float:
        """Speed of a full command [m/s] (the controller's M_lv)."""
        return self.controller.max_speed_mps

    @property
    def yaw_rate_radps(self) -> float:
        """Yaw rate of a full command [rad/s] (the controller's M_av)."""
        return self.controller.max_yaw_rate_radps

    @property
    def flight_height_m(self) -> float:
        return self.controller.flight_height_m

    @property
    def primitives(self) -> NDArray[np.float64]:
        """(K, 3) the command of each discrete action (empty (0, 3) for 'continuous')."""
        return np.array([v for _, v in PRIMITIVES.get(self.actions, ())], np.float64).reshape(-1, 3)

    @property
    def action_names(self) -> tuple[str, ...]:
        return tuple(name for name, _ in PRIMITIVES.get(self.actions, ()))


def decimation_for(step_duration_s: float, dt_s: float = MultirotorConfig().dt_s) -> int:
    """Physics substeps closest to an env step of ``step_duration_s`` (0.25 s at 0.004 s: 62, i.e. 0.248 s)."""
    check_range("step_duration_s", step_duration_s, 0.0, 100.0, low_open=True)
    return max(1, math.floor(step_duration_s / dt_s + 1e-9))


class QuadrotorDrone(Robot):
    """The controlled quadrotor as a composed-env robot (module docstring)."""

    def __init__(self, config: QuadrotorDroneConfig) -> None:
        self.config = config
        self.radius_m = config.radius_m
        self.primitives = config.primitives
        if config.actions == "continuous":
            self.action_space: gym.Space[Any] = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        else:
            self.action_space = gym.spaces.Discrete(len(self.primitives))
        self.flight = ControlledMultirotor(1, config.model, config.controller)

    def bind(self, env: ComposedEnv) -> None:
        c = self.config
        self.flight = ControlledMultirotor(env.num_envs, c.model, c.controller)
        env.state.velocity = np.zeros((env.num_envs, 3))

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        st = env.state
        self.flight.reset(rows, st.pose[rows])
        st.z[rows] = self.config.flight_height_m
        st.roll[rows] = st.pitch[rows] = 0.0
        st.velocity[rows] = 0.0

    def commands(self, actions: NDArray[Any]) -> NDArray[np.float64]:
        """(N, 3) the controller commands of ``actions`` (primitive vectors, or the box clipped)."""
        if self.config.actions == "continuous":
            return np.clip(np.asarray(actions, np.float64).reshape(-1, 3), -1.0, 1.0)
        return self.primitives[np.asarray(actions, np.int64)]

    def step(self, env: ComposedEnv, actions: NDArray[Any]) -> NDArray[np.bool_]:
        st, c = env.state, self.config
        commands = self.commands(actions)
        st.pose = self.flight.step(commands)
        st.z = self.flight.z
        st.roll, st.pitch = self.flight.roll_pitch
        st.velocity = commands
        finite = np.isfinite(st.pose).all(axis=1) & np.isfinite(st.z)
        st.pose[~finite], st.z[~finite] = 0.0, c.flight_height_m  # a crash; the observations stay finite
        aloft = finite & (st.z > c.min_height_m) & (st.z < c.max_height_m)
        return aloft & inside(env.worlds.bounds_m, self.radius_m, st.pose[:, 0], st.pose[:, 1])

    @property
    def body_velocity(self) -> NDArray[np.float64]:
        """(N, 3) measured velocity in the body frame [m/s]."""
        return self.flight.body_velocity

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``vehicle`` (:class:`QuadrotorDroneConfig`: ``step_duration_s``, ``linear_speed_mps``, ``yaw_rate_radps``,
        ``radius_m`` as a planner needs them); ``primitives`` (K, 3) each discrete action's command."""
        return {"vehicle": self.config, "primitives": self.primitives}
