"""Potential field with bearing-only navigation (seed 000, "Baseline-1"): the zero-range baseline.

Seed 000 scores a heading by

    U(x, y, yaw) = heading(yaw)^2 + alpha * |grad T(x, y)| * cos(4 * (theta_G - yaw))

(attraction to the goal plus repulsion from high gradients) and compares it with the DRL agent
that has zero-range sensing (IMU only: roll, pitch, angle to goal). :class:`PotentialField`
evaluates ``U`` at the yaw each of the three actions leads to and takes the smallest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.config import build, check_range
from navrl.planners.reads import Reads, fields_of, observed
from navrl.robots.grid_yaw import wrap_angle

ZERO_RANGE_FIELDS = ("roll", "pitch", "goal_bearing")
"""The observation fields zero-range sensing gives: roll, pitch, angle to goal [rad]."""


def zero_range_state(obs: Any, who: str, info: Any = None) -> NDArray[np.float64]:
    """Fields roll, pitch, angle to goal [rad] of ``obs`` as ``(N, 3)`` columns, read by name.

    The layout comes from ``info["observation_fields"]`` (:func:`~navrl.planners.reads.fields_of`);
    without it, RoughTerrain's (columns 0, 1, 2 of a ``(N, >=3)`` array or of a Dict's "state").
    Raises ``ValueError`` naming ``who`` when the observation has another shape or holds non-finite values.
    """
    fields = fields_of(info)
    key = fields["roll"].key if "roll" in fields else None
    part = np.asarray(obs[key or "state"] if isinstance(obs, dict) else obs)
    if part.ndim == 1:  # one robot
        obs, part = ({**obs, key or "state": part[None]} if isinstance(obs, dict) else part[None]), part[None]
    if part.ndim != 2 or part.shape[1] < 3:
        raise ValueError(
            f"{who}.act needs observations of shape (N, >=3) (roll, pitch, angle to goal first); "
            f"got shape {part.shape}"
        )
    columns = [np.asarray(observed(obs, fields, name, who), np.float64) for name in ZERO_RANGE_FIELDS]
    s = np.concatenate(columns, axis=1)
    if not np.all(np.isfinite(s)):
        raise ValueError(f"{who}.act got non-finite roll / pitch / angle to goal")
    return s


def gradient_from_attitude(roll: NDArray[np.float64], pitch: NDArray[np.float64]) -> NDArray[np.float64]:
    """|grad T| [m/m] of the plane under the wheels, from the vehicle's roll and pitch [rad].

    On a plane ``z = g . (x, y)`` the vehicle pitches by ``atan(-g . forward)`` and rolls by
    ``atan(g . left)`` (see :mod:`navrl.robots.grid_yaw`); forward and left are orthonormal, so
    ``|g| = sqrt(tan^2 roll + tan^2 pitch)`` whatever the heading. On curved ground it is the
    gradient of the least-squares plane through the four wheel contacts.
    """
    return np.sqrt(np.tan(roll) ** 2 + np.tan(pitch) ** 2)


@dataclass(frozen=True)
class PotentialFieldConfig:
    """Weights of seed 000's potential field (Baseline-1)."""

    alpha: float = 0.1
    """Weight alpha of the terrain term [rad^2 per unit gradient (m/m)], >= 0; 0 is bearing-only.
    Default chosen by a sweep on training episodes (see :class:`PotentialField`)."""
    turn_step_deg: float = 15.0
    """Yaw change of one turn action [deg], in (0, 180]; must match the vehicle's
    ``GridYawVehicleConfig.turn_step_deg`` (the planner's model of its own actions)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.alpha", self.alpha, 0.0, 1000.0)
        check_range(f"{name}.turn_step_deg", self.turn_step_deg, 0.0, 180.0, low_open=True)


class PotentialField:
    """Seed 000's Baseline-1: take the action whose resulting yaw minimises the potential ``U``.

    **Knows** exactly what zero-range sensing gives: the observation fields ``roll`` and
    ``pitch`` [rad, within (-pi/2, pi/2)] and ``goal_bearing``, the angle from the heading to the
    goal [rad, in [-pi, pi)] (:attr:`reads`), located by ``info["observation_fields"]`` (without
    env info: RoughTerrain's columns 0, 1, 2 of a ``Box`` ``(N, >=3)`` or of a Dict's ``"state"``).
    It reads nothing else from ``info`` (no pose, no map, no goal position).

    **Computes** (seed 000, Baseline-1 formula), for each action ``a`` with yaw change
    ``dyaw_a`` (0, -turn step, +turn step for forward, right, left):

    - ``heading_a = wrap(bearing - dyaw_a)`` in [-pi, pi): the angle to the goal after the
      action's yaw change, i.e. ``theta_G - yaw_a`` with ``theta_G`` the world direction of the
      goal seen from the current position (the vehicle knows only that angle, so the few
      centimetres a turn also advances are ignored);
    - ``|grad T|`` at the vehicle = ``sqrt(tan^2 roll + tan^2 pitch)``, the gradient of the plane
      under the wheels (:func:`gradient_from_attitude`): zero-range sensing has no other
      terrain information, and it is the same whatever the action, so the terrain term only
      reshapes the heading preference by ``cos(4 * heading_a)`` — on steep ground headings about
      45 deg off the goal become cheaper, which is where the footprint tilts least on a plane;
    - ``U_a = heading_a^2 + alpha * |grad T| * cos(4 * heading_a)`` with headings in radians;
      ties go to the lowest action index (forward first).

    With ``alpha = 0`` it is bearing-only driving with a threshold of half a turn step
    (:class:`~navrl.planners.bearing.BearingOnly`).

    **Default alpha** (0.1) from a sweep on training episodes (``navrl.make_vec(
    "navrl/RoughTerrain-v0", num_envs=200, sensing="zero")``, ``run_episodes(..., seed=12345)``;
    the test seed 0 was not used), success [%]:

    ===========  ====  ====  ====  ====  ====  ====  ====  ====  ====  ====
    alpha        0     0.05  0.1   0.2   0.3   0.5   0.75  1     2     5
    200 ep.      57.5  57.5  64.0  65.0  63.0  61.0  56.5  51.0  49.0  49.0
    1000 ep.     60.1  --    62.0  61.1  59.7  --    --    --    --    --
    ===========  ====  ====  ====  ====  ====  ====  ====  ====  ====  ====

    (1000 episodes also: 0.15: 60.1, 0.25: 59.2, 0.4: 59.4.) A small alpha helps by a few
    points at most (about the sampling noise, ~1.5 points at 1000 episodes); from alpha ~0.75 on
    it hurts. The gradient under the wheels says nothing about where the ground ahead gets steeper.
    """

    name = "potential-field"
    reads = (Reads("navrl/RoughTerrain-v0", obs=ZERO_RANGE_FIELDS),)
    privileged = False

    def __init__(self, config: PotentialFieldConfig | dict[str, Any] | None = None) -> None:
        self.config = build(PotentialFieldConfig, config)
        d = math.radians(self.config.turn_step_deg)
        self._dyaw = np.array([0.0, -d, d])  # forward, right, left (navrl.robots.grid_yaw)

    def potential(self, obs: Any, info: Any = None) -> NDArray[np.float64]:
        """``U`` of each action, ``(N, 3)`` (columns forward, right, left); ``info`` only locates the fields."""
        s = zero_range_state(obs, type(self).__name__, info)
        heading = wrap_angle(s[:, 2:3] - self._dyaw)
        grad = gradient_from_attitude(s[:, 0:1], s[:, 1:2])
        return heading**2 + self.config.alpha * grad * np.cos(4.0 * heading)

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        return np.argmin(self.potential(obs, info), axis=1).astype(np.int64)
