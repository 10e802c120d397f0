"""What the dynamic grid-yaw vehicles share (seed 000, "dynamic validation"): the physical vehicle,
the friction of its wheels, and the wheel-speed commands of the three discrete actions.

The vehicle is a Clearpath Jackal-sized four-wheel skid-steer UGV: ``mass_kg`` (17 kg; Clearpath
publishes about 17 kg, 0.51 x 0.43 m, 2.0 m/s) with its wheel contacts on navrl's 0.5 m x 0.4 m
footprint (:class:`~navrl.robots.grid_yaw.GridYawVehicleConfig`), wheels of ``wheel_radius_m``.

Actions as wheel speeds: action ``a`` of the kinematic model changes the yaw by ``dyaw[a]`` and
advances ``advance[a]`` in one action period ``T`` (``GridYawVehicleConfig.step_duration_s``,
0.5 s). A dynamic vehicle is given, for the whole period, the body speed ``v = advance / T`` and
yaw rate ``w = dyaw / T`` as skid-steer wheel surface speeds ``v -+ w * effective_track_m / 2``
(left, right), clipped to ``max_speed_mps``. A skid-steer vehicle turns by dragging its wheels
sideways, so it needs a wider *effective* track than its wheel track to reach a yaw rate;
``effective_track_m`` (1.02 m = W (1 + (L / W)^2), the skid-steer rule for Coulomb wheels on an
L x W footprint) makes a turn of the slip model on flat high-friction ground the kinematic 15 deg.
MuJoCo's vehicle turns 13 to 14 deg per turn action with it at mu <= 0.5 but only 10.6 to 11.5 deg
at mu = 1: its wheels chatter and lose contact while skidding on high friction (at every time step
tried, 2.5 to 10 ms), which the slip model does not reproduce (``benchmarks/vehicle_dynamics.py``).

Friction: ``friction = "train"`` draws the wheel-ground Coulomb coefficient mu of every episode
from U(``friction_range``) (0.1 to 1.0), drawn from the row's own generator after its spawn; a
level name (``high`` 1.0, ``medium`` 0.5, ``low`` 0.2: :data:`FRICTION_LEVELS`) or a number in
(0, 2] fixes it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_choice, check_interval, check_range

FRICTION_LEVELS: dict[str, float] = {"high": 1.0, "medium": 0.5, "low": 0.2}
"""Named evaluation levels of the wheel-ground friction coefficient mu (seed 000, Table II)."""
MAX_MU = 2.0
"""Largest friction coefficient accepted [-]."""
GRAVITY = 9.81
"""[m/s^2]"""
CHASSIS_FRACTION = 15.0 / 17.0
"""Share of the mass in the chassis; the rest is split over the four wheels."""
CHASSIS_SIZE_M = (0.5, 0.4, 0.12)
"""Chassis box (length, width, height) [m] whose inertia both dynamic models use."""


@dataclass(frozen=True)
class VehiclePhysicsConfig:
    """The physical vehicle and its friction, used when ``dynamics`` is ``slip`` or ``mujoco``."""

    mass_kg: float = 17.0
    """Total mass [kg] (Clearpath Jackal: about 17 kg), > 0."""
    max_speed_mps: float = 2.0
    """Largest wheel surface speed [m/s] (Jackal: 2.0 m/s), > 0."""
    wheel_radius_m: float = 0.1
    """Wheel radius [m] (Jackal: 0.098 m), in (0, 1]."""
    effective_track_m: float = 1.02
    """Track [m] that turns a yaw-rate command into wheel speeds: W (1 + (L / W)^2) for L x W = 0.5 x 0.4 m."""
    friction: str | float = "train"
    """'train' (U(friction_range) per episode), 'high' (1.0), 'medium' (0.5), 'low' (0.2), or mu in (0, 2]."""
    friction_range: tuple[float, float] = (0.1, 1.0)
    """Range of the per-episode mu when friction == 'train'; 0 < min <= max <= 2."""
    slip_substeps: int = 10
    """Integration steps per action of the slip model [-], in [1, 1000]."""
    timestep_s: float = 0.01
    """MuJoCo time step [s], in (0, 0.05]."""
    settle_s: float = 0.5
    """MuJoCo: the vehicle is dropped at its start and settles this long, wheels braked [s], >= 0."""
    hfield_crop_m: float = 12.0
    """MuJoCo: side of the square of terrain around the vehicle given to MuJoCo as its hfield [m]."""
    hfield_height_span_m: float = 40.0
    """MuJoCo: height range the hfield can represent [m] (heights above it clip), > 0."""
    threads: int = 1
    """MuJoCo: threads of ``mujoco.rollout`` stepping the rows [-], in [1, 256]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.mass_kg", self.mass_kg, 0.0, 1e4, low_open=True)
        check_range(f"{name}.max_speed_mps", self.max_speed_mps, 0.0, 100.0, low_open=True)
        check_range(f"{name}.wheel_radius_m", self.wheel_radius_m, 0.0, 1.0, low_open=True)
        check_range(f"{name}.effective_track_m", self.effective_track_m, 0.0, 20.0, low_open=True)
        if isinstance(self.friction, str):
            check_choice(f"{name}.friction", self.friction, ("train", *FRICTION_LEVELS))
        else:
            check_range(f"{name}.friction", self.friction, 0.0, MAX_MU, low_open=True)
        check_interval(f"{name}.friction_range", self.friction_range, 0.0, MAX_MU)
        check_range(f"{name}.friction_range min", self.friction_range[0], 0.0, MAX_MU, low_open=True)
        _check_int(f"{name}.slip_substeps", self.slip_substeps, 1, 1000)
        check_range(f"{name}.timestep_s", self.timestep_s, 0.0, 0.05, low_open=True)
        check_range(f"{name}.settle_s", self.settle_s, 0.0, 10.0)
        check_range(f"{name}.hfield_crop_m", self.hfield_crop_m, 0.0, 2000.0, low_open=True)
        check_range(f"{name}.hfield_height_span_m", self.hfield_height_span_m, 0.0, 1e4, low_open=True)
        _check_int(f"{name}.threads", self.threads, 1, 256)

    def draw_mu(self, rng: np.random.Generator) -> float:
        """The friction coefficient of a new episode (draws from ``rng`` only when friction == 'train')."""
        if self.friction == "train":
            low, high = self.friction_range
            return float(rng.uniform(low, high))
        if isinstance(self.friction, str):
            return FRICTION_LEVELS[self.friction]
        return float(self.friction)

    def inertia(self, length_m: float, width_m: float) -> tuple[float, float]:
        """(mass [kg], yaw inertia [kg m^2]) of the chassis box plus four point wheels at the contacts."""
        m = self.mass_kg
        lx, ly, _ = CHASSIS_SIZE_M
        chassis = CHASSIS_FRACTION * m * (lx * lx + ly * ly) / 12.0
        wheels = (1.0 - CHASSIS_FRACTION) * m * ((0.5 * length_m) ** 2 + (0.5 * width_m) ** 2)
        return m, chassis + wheels


def _check_int(field: str, value: Any, low: int, high: int) -> None:
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or not low <= value <= high:
        raise ValueError(f"{field} must be an integer in [{low}, {high}]; got {value!r}")


def wheel_commands(
    physics: VehiclePhysicsConfig, dyaw: NDArray[np.float64], advance: NDArray[np.float64], period_s: float
) -> NDArray[np.float64]:
    """(actions, 2) left and right wheel surface speeds [m/s] of the actions (see the module docstring)."""
    v = advance / period_s
    w = dyaw / period_s
    half = 0.5 * physics.effective_track_m
    table = np.stack([v - w * half, v + w * half], axis=1)
    return np.clip(table, -physics.max_speed_mps, physics.max_speed_mps)


def euler_from_quat(q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(roll, pitch, yaw) [rad] of unit quaternions (..., 4) (w, x, y, z), body to world Rz(yaw) Ry(pitch) Rx(roll).

    With FLU axes, pitch about +y is positive nose down and roll about +x positive left side up: navrl's
    convention (:class:`~navrl.core.parts.RobotState`).
    """
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def quat_from_euler(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """The unit quaternion (w, x, y, z) of Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )
