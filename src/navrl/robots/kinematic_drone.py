"""A drone flying at a fixed height with motion primitives set directly (seed 001, §4.2.2, eq. 4.3).

Seed 001 bypassed its low-level controller for the exploration task and moved the drone by::

    p(t+1)   = p(t) + dt * M_lv * R_z(psi(t)) [v_x, v_y, 0]^T
    psi(t+1) = psi(t) + dt * M_av * w_z                            (4.3)

with ``z = H = 1.8 m`` held, ``M_lv = 1.5 m/s``, ``M_av = 1 rad/s`` and ``dt = 0.25 s`` (the set-up
that converged; ``dt = 0.1 s`` was the run that did not). Actions are discrete motion primitives,
each a vector ``(v_x, v_y, w_z)`` in the body frame (FLU: x forward, y left, z up, yaw
counter-clockwise):

- ``A1`` (Discrete(6), the seed's indices and vectors): 0 forward (1, 0, 0), 1 backward (-1, 0, 0),
  2 left (0, 1, 0), 3 right (0, -1, 0), 4 turn left (0, 0, 1), 5 turn right (0, 0, -1). The seed
  calls 2 "right" and 4 "turn right", which contradicts its own FLU vectors: navrl keeps the vectors
  and names them by what they do.
- ``A2`` (Discrete(3)): 0 forward, 1 turn left, 2 turn right.

The seed's ``M_lv`` and ``M_av`` are its velocity limits (section 3.4.2); a forward step is
``dt * M_lv`` = 0.375 m, a turn ``dt * M_av`` = 0.25 rad (14.3 deg) at the defaults.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Robot, inside
from navrl.core.config import check_choice, check_range
from navrl.core.geometry import wrap_angle

PRIMITIVES: dict[str, tuple[tuple[str, tuple[float, float, float]], ...]] = {
    "A1": (
        ("forward", (1.0, 0.0, 0.0)),
        ("backward", (-1.0, 0.0, 0.0)),
        ("left", (0.0, 1.0, 0.0)),
        ("right", (0.0, -1.0, 0.0)),
        ("turn left", (0.0, 0.0, 1.0)),
        ("turn right", (0.0, 0.0, -1.0)),
    ),
    "A2": (
        ("forward", (1.0, 0.0, 0.0)),
        ("turn left", (0.0, 0.0, 1.0)),
        ("turn right", (0.0, 0.0, -1.0)),
    ),
}
"""Each action space's primitives in action order: (name, (v_x, v_y, w_z)) in the body frame (FLU)."""


@dataclass(frozen=True)
class KinematicDroneConfig:
    """Speeds, time step, height, size and action set of the fixed-height drone (seed 001 eq. 4.3)."""

    actions: str = "A1"
    """'A1' (six primitives) or 'A2' (forward and two turns), module docstring."""
    step_duration_s: float = 0.25
    """dt of one env step [s], in (0, 10] (seed 001: 0.25 converged, 0.1 did not)."""
    linear_speed_mps: float = 1.5
    """M_lv: speed of a translation primitive [m/s], in (0, 20]."""
    yaw_rate_radps: float = 1.0
    """M_av: yaw rate of a turn primitive [rad/s], in (0, 10]."""
    flight_height_m: float = 1.8
    """H: the fixed flight height [m], in (0, 100] (the env checks it against its ceiling)."""
    radius_m: float = 0.3
    """Radius of the drone's disc at flight height [m] (collision test), in (0, 2]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.actions", self.actions, PRIMITIVES)
        check_range(f"{name}.step_duration_s", self.step_duration_s, 0.0, 10.0, low_open=True)
        check_range(f"{name}.linear_speed_mps", self.linear_speed_mps, 0.0, 20.0, low_open=True)
        check_range(f"{name}.yaw_rate_radps", self.yaw_rate_radps, 0.0, 10.0, low_open=True)
        check_range(f"{name}.flight_height_m", self.flight_height_m, 0.0, 100.0, low_open=True)
        check_range(f"{name}.radius_m", self.radius_m, 0.0, 2.0, low_open=True)

    @property
    def action_names(self) -> tuple[str, ...]:
        return tuple(name for name, _ in PRIMITIVES[self.actions])

    @property
    def primitives(self) -> NDArray[np.float64]:
        """(K, 3) the ``(v_x, v_y, w_z)`` of each action."""
        return np.array([v for _, v in PRIMITIVES[self.actions]], np.float64)


def drone_step(
    pose: NDArray[np.float64], commands: NDArray[np.float64], config: KinematicDroneConfig
) -> NDArray[np.float64]:
    """Eq. 4.3 for poses (..., 3) = (x, y, yaw) and commands (..., 3) = (v_x, v_y, w_z): the new poses.

    The translation uses the heading before the step (``R_z(psi(t))``); the yaw is wrapped to [-pi, pi).
    Planners call this with the env's own primitives to predict a move.
    """
    yaw = pose[..., 2]
    c, s = np.cos(yaw), np.sin(yaw)
    step = config.step_duration_s * config.linear_speed_mps
    out = np.empty(np.broadcast_shapes(pose.shape, commands.shape))
    out[..., 0] = pose[..., 0] + step * (c * commands[..., 0] - s * commands[..., 1])
    out[..., 1] = pose[..., 1] + step * (s * commands[..., 0] + c * commands[..., 1])
    out[..., 2] = wrap_angle(yaw + config.step_duration_s * config.yaw_rate_radps * commands[..., 2])
    return out


class KinematicDrone(Robot):
    """The fixed-height drone of eq. 4.3 as a composed-env robot: ``Discrete(K)`` primitive actions,
    ``env.state.z`` held at the flight height, ``env.state.velocity`` the last ``(v_x, v_y, w_z)``.
    Leaving the world's bounds (shrunk by the radius) is "off the map"; walls are the world's
    collision test, not the robot's."""

    def __init__(self, config: KinematicDroneConfig) -> None:
        self.config = config
        self.radius_m = config.radius_m
        self.primitives = config.primitives
        self.action_space = gym.spaces.Discrete(len(self.primitives))

    def bind(self, env: ComposedEnv) -> None:
        env.state.velocity = np.zeros((env.num_envs, 3))

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        env.state.z[rows] = self.config.flight_height_m
        env.state.velocity[rows] = 0.0

    def step(self, env: ComposedEnv, actions: NDArray[np.int64]) -> NDArray[np.bool_]:
        st = env.state
        commands = self.primitives[np.asarray(actions, np.int64)]
        st.pose = drone_step(st.pose, commands, self.config)
        st.velocity = commands
        return inside(env.worlds.bounds_m, self.radius_m, st.pose[:, 0], st.pose[:, 1])

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``vehicle`` (:class:`KinematicDroneConfig`); ``primitives`` (K, 3) each action's ``(v_x, v_y, w_z)``."""
        return {"vehicle": self.config, "primitives": self.primitives}
