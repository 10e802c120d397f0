"""TurtleBot unicycle kinematics (seed 002, section 3.1.4, eqs. 3.3-3.7).

The robot is commanded a linear velocity ``v`` [m/s] and an angular velocity ``omega`` [rad/s],
applied for one step of ``step_duration_s`` (the seed's model is kinematic: commands take effect
at once). The heading is updated first and the position moves along the *new* heading::

    theta <- wrap(theta + omega * dt)         (3.3), wrapped to [-pi, pi)
    x     <- x + v * cos(theta) * dt          (3.4)
    y     <- y + v * sin(theta) * dt          (3.5)

Eqs. 3.6-3.7 clip the position to the map shrunk by a padding; :func:`clip_to_bounds` does that
(the env ends the episode as "out of bounds" when the unclipped position left the map).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Robot
from navrl.core.config import check_interval, check_range
from navrl.core.geometry import wrap_angle
from navrl.core.kernels import clip, columns


@dataclass(frozen=True)
class UnicycleConfig:
    """Velocity limits, time step and size of the TurtleBot-like robot (the seed gives no numbers)."""

    step_duration_s: float = 0.2
    """Delta t of one env step [s], in (0, 10]."""
    linear_speed_mps: tuple[float, float] = (0.0, 1.0)
    """(min, max) of the commanded linear velocity v [m/s]; a negative min allows reversing."""
    max_angular_speed_radps: float = 1.0
    """Limit of |omega| [rad/s], in (0, 10]; 1 keeps the action space inside [0, 1] x [-1, 1] as
    Gymnasium's checker recommends (a TurtleBot3 turns at up to 1.8 rad/s)."""
    radius_m: float = 0.2
    """Radius of the robot's disc [m] (collision test and boundary padding), in (0, 2]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.step_duration_s", self.step_duration_s, 0.0, 10.0, low_open=True)
        check_interval(f"{name}.linear_speed_mps", self.linear_speed_mps, -10.0, 10.0)
        if self.linear_speed_mps[1] <= 0:
            raise ValueError(
                f"{name}.linear_speed_mps must allow driving forward (max > 0); got {self.linear_speed_mps!r}"
            )
        check_range(f"{name}.max_angular_speed_radps", self.max_angular_speed_radps, 0.0, 10.0, low_open=True)
        check_range(f"{name}.radius_m", self.radius_m, 0.0, 2.0, low_open=True)


def unicycle_step(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    theta: NDArray[np.float64],
    v: NDArray[np.float64],
    omega: NDArray[np.float64],
    dt: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """One step of eqs. 3.3-3.5 for every robot; returns new (x, y, theta)."""
    theta = wrap_angle(theta + omega * dt)
    return x + v * np.cos(theta) * dt, y + v * np.sin(theta) * dt, theta


def clip_to_bounds(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    bounds: tuple[float, float, float, float],
    padding: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Eqs. 3.6-3.7: positions clipped to the bounds shrunk by ``padding``, and whether each was inside."""
    x0, y0, x1, y1 = bounds
    cx = clip(x, x0 + padding, x1 - padding)
    cy = clip(y, y0 + padding, y1 - padding)
    return cx, cy, (cx == x) & (cy == y)


class UnicycleRobot(Robot):
    """The TurtleBot unicycle as a composed-env robot: actions ``[v, omega]``, the position clipped to
    the world's bounds shrunk by the radius (eqs. 3.6-3.7; off the map when clipping was needed);
    ``env.state.velocity`` holds the last command."""

    def __init__(self, config: UnicycleConfig) -> None:
        self.config = config
        self.radius_m = config.radius_m
        self.action_space = gym.spaces.Box(
            np.array([config.linear_speed_mps[0], -config.max_angular_speed_radps], np.float32),
            np.array([config.linear_speed_mps[1], config.max_angular_speed_radps], np.float32),
            dtype=np.float32,
        )

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        env.state.velocity[rows] = 0.0

    def step(self, env: ComposedEnv, actions: NDArray[np.float32]) -> NDArray[np.bool_]:
        st = env.state
        v = actions[:, 0].astype(np.float64)
        omega = actions[:, 1].astype(np.float64)
        x, y, theta = unicycle_step(st.pose[:, 0], st.pose[:, 1], st.pose[:, 2], v, omega, self.config.step_duration_s)
        x, y, on_map = clip_to_bounds(x, y, env.worlds.bounds_m, self.radius_m)
        st.pose = columns(x, y, theta)
        st.velocity = columns(v, omega)
        return on_map

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``vehicle`` (:class:`UnicycleConfig`); ``velocity`` (N, 2) the last command."""
        return {"vehicle": self.config, "velocity": env.state.velocity}
