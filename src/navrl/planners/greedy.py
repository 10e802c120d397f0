"""Rule-based greedy controller (seed 003, section III-B), for the grid-yaw vehicle and the Moose.

Seed 003's Moose robot turns in place while its heading is more than 1 deg off the goal and
otherwise drives forward; when pitch or roll passes an inclination threshold it "induces rotation
in the direction opposite to the tilt" (recovery manoeuvre); when successive GPS positions show
little displacement over a window it performs a "rotational escape routine" (stuck detection).
:class:`Greedy` implements the three rules for the three actions of seed 000's vehicle and, when
the env says its robot is a differential drive (``info["drive"] == "differential"``,
``navrl/Moose-v0``), for continuous wheel speeds ``[v_left, v_right]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.config import build, check_choice, check_range
from navrl.planners.potential_field import ZERO_RANGE_FIELDS, zero_range_state
from navrl.planners.reads import Reads
from navrl.robots.grid_yaw import FORWARD, LEFT, RIGHT
from navrl.sensors.goal import goal_bearing

RECOVERY_RULES = ("away_from_uphill", "level")


def _check_int(field: str, value: Any, low: int, high: int) -> None:
    if not isinstance(value, int | np.integer) or isinstance(value, bool):
        raise ValueError(f"{field} must be an integer in [{low}, {high}]; got {value!r}")
    check_range(field, int(value), low, high)


@dataclass(frozen=True)
class GreedyConfig:
    """Thresholds of seed 003's greedy controller, for the 15 deg turn steps of the grid-yaw vehicle."""

    heading_threshold_deg: float = 7.5
    """Turn while |angle to goal| exceeds this [deg], in [0, 180); seed 003: 1 deg for a robot that
    turns continuously. Half the vehicle's turn step is the smallest value that does not oscillate:
    with 15 deg steps the heading can only land within +-7.5 deg of the goal direction, so a
    smaller threshold turns left and right forever (e.g. 5 deg off -> turn -> 10 deg off -> ...)."""
    inclination_threshold_deg: float = 50.0
    """Recovery manoeuvre when |roll| or |pitch| exceeds this [deg], in (0, 90] (the env tips over
    at 60 deg); chosen by a sweep on training episodes (see :class:`Greedy`)."""
    stuck_window: int = 24
    """Stuck detection compares the position with the one this many steps earlier [steps], in
    [1, 1000]; 24 turns of 15 deg are a full circle, so circling on the spot is caught too."""
    stuck_distance_m: float = 0.5
    """Stuck when the position moved less than this over ``stuck_window`` steps [m], >= 0
    (driving straight covers 0.2 m per step; alternating left and right turns about nothing)."""
    escape_turn_steps: int = 6
    """Turn actions of the rotational escape [steps], in [0, 100] (6 x 15 deg = 90 deg)."""
    escape_forward_steps: int = 10
    """Forward actions after the escape turn [steps], in [0, 1000]; recovery still overrides them."""
    recovery: str = "away_from_uphill"
    """Which way the recovery manoeuvre turns (see :class:`Greedy`): "away_from_uphill" (seed 003:
    opposite to the tilt) or "level" (the turn that tilts the footprint less on the local plane)."""
    turn_step_deg: float = 15.0
    """Yaw change of one turn action [deg], in (0, 180]; must match the vehicle's
    ``GridYawVehicleConfig.turn_step_deg`` (used by ``recovery="level"``). On a differential drive
    every recovery and escape turn rotates in place by this much per step."""
    drive_heading_threshold_deg: float = 1.0
    """Differential drive: rotate in place while |angle to goal| exceeds this [deg], in [0, 180)
    (seed 003: 0.01745 rad). Turns are proportional (the step's rotation is the error, capped at
    the robot's top yaw rate), so the threshold does not cause oscillation."""
    drive_inclination_threshold_deg: float = 30.0
    """Differential drive: recovery when |roll| or |pitch| exceeds this [deg], in (0, 90]
    (the Moose tips over at 35 deg of roll, 40 deg of pitch and cannot climb 30 deg)."""
    drive_stuck_window: int = 10
    """Differential drive: ``stuck_window`` [steps] in [1, 1000] (10 steps are 4 s on the Moose, well
    inside seed 003's 10 s stuck termination, so the escape starts before the env gives up)."""
    drive_forward: float = 1.0
    """Differential drive: the constant wheel command when driving forward, in (0, 1] (seed 003:
    "proceeds forward with a constant velocity")."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.heading_threshold_deg", self.heading_threshold_deg, 0.0, 180.0, high_open=True)
        check_range(f"{name}.inclination_threshold_deg", self.inclination_threshold_deg, 0.0, 90.0, low_open=True)
        _check_int(f"{name}.stuck_window", self.stuck_window, 1, 1000)
        check_range(f"{name}.stuck_distance_m", self.stuck_distance_m, 0.0, 1000.0)
        _check_int(f"{name}.escape_turn_steps", self.escape_turn_steps, 0, 100)
        _check_int(f"{name}.escape_forward_steps", self.escape_forward_steps, 0, 1000)
        check_choice(f"{name}.recovery", self.recovery, RECOVERY_RULES)
        check_range(f"{name}.turn_step_deg", self.turn_step_deg, 0.0, 180.0, low_open=True)
        check_range(f"{name}.drive_heading_threshold_deg", self.drive_heading_threshold_deg, 0.0, 180.0, high_open=True)
        check_range(
            f"{name}.drive_inclination_threshold_deg", self.drive_inclination_threshold_deg, 0.0, 90.0, low_open=True
        )
        _check_int(f"{name}.drive_stuck_window", self.drive_stuck_window, 1, 1000)
        check_range(f"{name}.drive_forward", self.drive_forward, 0.0, 1.0, low_open=True)


class Greedy:
    """Seed 003's greedy controller (III-B) with recovery and stuck escape, batched over robots.

    **Knows** what seed 003's robot gets from its IMU and GPS (:attr:`reads`): roll, pitch [rad,
    within (-pi/2, pi/2)] and the angle from the heading to the goal [rad, in [-pi, pi)] — the
    observation fields ``roll``, ``pitch``, ``goal_bearing`` (located as
    :func:`~navrl.planners.potential_field.zero_range_state` says) — and its position
    (x, y) [m], columns 0 and 1 of ``info["pose"]`` (the GPS; the yaw column is not read).
    ``info["new_episode"]`` (N,) tells it which rows began a new episode, so their memory is
    cleared. Nothing else (no terrain, no goal position: the angle to it comes from the
    observation, which is what seed 003 derives from GPS and IMU yaw).

    **Rules**, per robot and step, the first that applies wins:

    1. *Escape turn* (seed 003, "rotational escape routine"): while an escape is running, turn
       ``escape_turn_steps`` times in its direction.
    2. *Recovery* (seed 003, "rotation in the direction opposite to the tilt"): when |roll| or
       |pitch| > ``inclination_threshold_deg``, turn away from the uphill side. The terrain
       gradient in the body frame is ``(-tan pitch, tan roll)`` (forward, left), so the rule is:
       turn right when the ground rises to the left (roll > 0), left when it rises to the right
       (roll < 0), toward the goal's side when roll is exactly 0. (Turning away from the uphill
       side and toward the downhill side are the same rule.) ``recovery="level"`` instead takes
       the turn after which the footprint tilts less on the local plane.
    3. *Escape drive*: ``escape_forward_steps`` forward steps after the escape turn (the
       recovery rule still overrides them: stability first, as in seed 003).
    4. *Heading control* (seed 003): turn toward the goal while |angle to goal| >
       ``heading_threshold_deg``, else forward.

    *Stuck detection* (seed 003, "recovery behaviour"): when the GPS position is less than
    ``stuck_distance_m`` from where it was ``stuck_window`` steps earlier (and no escape is
    running), an escape starts, in the recovery rule's direction (left on level ground, where the
    gradient is below 1e-6); the position history starts afresh when the escape is over.

    State: per-row arrays (position history, escape counters), sized on the first call; a call
    with another number of rows starts them afresh, as does :meth:`reset`. Rows are independent:
    acting on N rows gives what N single-row controllers would.

    **Defaults** from sweeps on training episodes (``navrl.make_vec("navrl/RoughTerrain-v0",
    num_envs=200, sensing="zero")``, ``run_episodes(..., seed=12345)``), success [%]:

    - inclination threshold (200 episodes): 10 deg: 9.5, 20: 19.0, 30: 38.5, 40: 51.5, 45: 56.0,
      50: 59.5, 55: 56.5, 60: 57.5 (60 never fires before the tip-over: bearing-only, 57.5). Low
      thresholds fire on much of this terrain (median slope ~29 deg) and make the vehicle circle
      on slopes until the time limit.
    - 1000 episodes: away_from_uphill 45: 60.1, 50: 61.4, 55: 60.7; level 45: 57.7, 50: 61.4,
      55: 63.4; bearing-only 60.1.
    - stuck detection barely matters at 50 deg (window / distance 10 / 0.5 m: 59.5, 24 / 0.5:
      59.5, 24 / 1.0: 59.5, 40 / 1.5: 59.5; none (window 1000): 59.5), but it ends the circling
      that lower thresholds cause (at 30 deg: 34 % timeouts without it, 35 % with a 10-step window,
      25.5 % with 24, which catches a full circle).

    With zero-range sensing the tilt warns too late on these steep hills: the controller is no
    better than bearing-only beyond the sampling noise (~1.5 points at 1000 episodes).

    **Differential drive** (``info["drive"] == "differential"``, ``navrl/Moose-v0``): the same
    rules with the ``drive_*`` thresholds, reading roll, pitch (IMU), pose (GPS and IMU yaw) and
    the goal position from ``info`` (the Moose observation is not laid out as the grid-yaw one),
    and answering ``(N, 2)`` wheel commands: forward is ``[drive_forward, drive_forward]``, a
    turn rotates in place (by the heading error under heading control, capped at the top yaw
    rate; by ``turn_step_deg`` in recovery and escape). Defaults from runs on training episodes
    (``navrl.make_vec("navrl/Moose-v0", num_envs=64, sensing="zero")``, reset seed 5), success
    out of 64: inclination threshold 20 deg: 9, 25: 37 (it turns away from every slope), 30: 55,
    40: 57 (40 hardly fires before the 35 deg roll limit, so the rule would be idle); stuck window
    24 steps: 49, 10 steps: 55 (the escape starts before the env's 10 s stuck rule ends the
    episode). On moose-10x10: 84 %.
    """

    name = "greedy"
    reads = (
        Reads("navrl/RoughTerrain-v0", obs=ZERO_RANGE_FIELDS, info=("pose", "new_episode")),
        Reads("navrl/Moose-v0", info=("drive", "pose", "goal", "roll", "pitch", "vehicle", "new_episode")),
    )
    privileged = False

    def __init__(self, config: GreedyConfig | dict[str, Any] | None = None) -> None:
        self.config = build(GreedyConfig, config)
        c = self.config
        self._heading = math.radians(c.heading_threshold_deg)
        self._incline = math.radians(c.inclination_threshold_deg)
        self._slots = int(c.stuck_window) + 1
        self._turn = math.radians(c.turn_step_deg)
        self._n = -1
        self.reset()

    def reset(self, n: int = 0) -> None:
        """Forget every row's memory (and size it for ``n`` rows)."""
        self._n = n
        self._history = np.zeros((n, self._slots, 2))
        self._count = np.zeros(n, np.int64)
        """Positions recorded since the episode start or the end of the last escape."""
        self._escape_turns = np.zeros(n, np.int64)
        self._escape_forward = np.zeros(n, np.int64)
        self._escape_action = np.full(n, LEFT, np.int64)
        self.escapes = np.zeros(n, np.int64)
        """Escapes started per row since its episode began (diagnostics)."""

    def act(self, obs: Any, info: Any = None) -> NDArray[Any]:
        """Discrete actions (N,) for the grid-yaw vehicle; wheel commands (N, 2) on a differential drive."""
        continuous = isinstance(info, dict) and info.get("drive") == "differential"
        if continuous:
            s = _drive_state(info)
            heading_threshold = math.radians(self.config.drive_heading_threshold_deg)
            incline = math.radians(self.config.drive_inclination_threshold_deg)
        else:
            s = zero_range_state(obs, type(self).__name__, info)
            heading_threshold, incline = self._heading, self._incline
        n = len(s)
        xy, new = _gps(info, n)
        c = self.config
        slots = int(c.drive_stuck_window if continuous else c.stuck_window) + 1
        if n != self._n or slots != self._slots:
            self._slots = slots
            self.reset(n)
        if new.any():
            self._count[new] = 0
            self._escape_turns[new] = 0
            self._escape_forward[new] = 0
            self.escapes[new] = 0
        roll, pitch, bearing = s[:, 0], s[:, 1], s[:, 2]
        rows = np.arange(n)

        # stuck detection on the GPS track (seed 003)
        self._history[rows, self._count % self._slots] = xy
        self._count += 1
        escaping = (self._escape_turns > 0) | (self._escape_forward > 0)
        old = self._history[rows, self._count % self._slots]  # the position stuck_window steps ago
        moved = np.hypot(xy[:, 0] - old[:, 0], xy[:, 1] - old[:, 1])
        stuck = (self._count >= self._slots) & (moved < c.stuck_distance_m) & ~escaping
        away = self._recovery_turn(roll, pitch, bearing)
        if stuck.any():
            self._escape_turns[stuck] = c.escape_turn_steps
            self._escape_forward[stuck] = c.escape_forward_steps
            level = np.hypot(np.tan(roll[stuck]), np.tan(pitch[stuck])) < 1e-6
            self._escape_action[stuck] = np.where(level, LEFT, away[stuck])
            self.escapes[stuck] += 1

        heading = np.where(bearing > heading_threshold, LEFT, np.where(bearing < -heading_threshold, RIGHT, FORWARD))
        tilted = (np.abs(roll) > incline) | (np.abs(pitch) > incline)
        turning = self._escape_turns > 0
        driving = ~turning & (self._escape_forward > 0)
        action = np.where(driving & ~tilted, FORWARD, heading)
        action = np.where(tilted, away, action)
        action = np.where(turning, self._escape_action, action)
        self._escape_turns -= turning
        self._escape_forward -= driving
        self._count[turning | driving] = 0  # the stuck window starts when the escape is over
        if continuous:
            by_heading = ~turning & ~tilted & ~driving
            return self._wheel_commands(action, by_heading, bearing, info)
        return action.astype(np.int64)

    def _wheel_commands(
        self, action: NDArray[np.int64], by_heading: NDArray[np.bool_], bearing: NDArray[np.float64], info: Any
    ) -> NDArray[np.float32]:
        """[v_left, v_right] for the discrete decisions: forward at ``drive_forward``; turns in place,
        by the heading error where heading control chose them (capped at the top yaw rate), else by
        ``turn_step_deg`` per step."""
        v = info["vehicle"]
        per_step = 2.0 * v.max_wheel_speed_mps / v.track_m * v.step_duration_s  # rotation at command 1 [rad]
        angle = np.where(by_heading, np.abs(bearing), self._turn)
        turn = np.minimum(angle / per_step, 1.0)
        sign = np.where(action == LEFT, 1.0, np.where(action == RIGHT, -1.0, 0.0))
        forward = np.where(action == FORWARD, self.config.drive_forward, 0.0)
        return np.stack([forward - sign * turn, forward + sign * turn], axis=1).astype(np.float32)

    def _recovery_turn(
        self, roll: NDArray[np.float64], pitch: NDArray[np.float64], bearing: NDArray[np.float64]
    ) -> NDArray[np.int64]:
        rule = self.config.recovery
        gf, gl = -np.tan(pitch), np.tan(roll)  # terrain gradient along the body's forward and left axes
        toward_goal = np.where(bearing < 0, RIGHT, LEFT)
        if rule == "away_from_uphill":
            return np.where(roll > 0, RIGHT, np.where(roll < 0, LEFT, toward_goal))

        def tilt(dyaw: float) -> NDArray[np.float64]:  # max(|tan pitch|, |tan roll|) after turning by dyaw
            c, s = math.cos(dyaw), math.sin(dyaw)
            return np.maximum(np.abs(gf * c + gl * s), np.abs(gl * c - gf * s))

        left, right = tilt(self._turn), tilt(-self._turn)
        return np.where(left < right, LEFT, np.where(right < left, RIGHT, toward_goal))


def _drive_state(info: dict[str, Any]) -> NDArray[np.float64]:
    """Roll, pitch and angle to goal (N, 3) of a differential-drive env, from its IMU and GPS (planner_info)."""
    try:
        pose = np.asarray(info["pose"], np.float64)
        goal = np.asarray(info["goal"], np.float64)
        roll, pitch = np.asarray(info["roll"], np.float64), np.asarray(info["pitch"], np.float64)
        info["vehicle"].max_wheel_speed_mps  # noqa: B018 (fail early without a vehicle config)
    except (KeyError, AttributeError, TypeError):
        raise ValueError(
            "Greedy.act on a differential drive needs info with 'pose', 'goal', 'roll', 'pitch' and 'vehicle' "
            "(MooseEnv.planner_info())"
        ) from None
    bearing = goal_bearing(pose[:, 0], pose[:, 1], pose[:, 2], goal[:, 0], goal[:, 1])
    return np.stack([roll, pitch, bearing], axis=1)


def _gps(info: Any, n: int) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    if not isinstance(info, dict) or "pose" not in info or "new_episode" not in info:
        raise ValueError("Greedy.act needs info with 'pose' and 'new_episode' (RoughTerrainEnv.planner_info())")
    pose = np.asarray(info["pose"], np.float64)
    new = np.asarray(info["new_episode"], bool)
    if pose.ndim != 2 or pose.shape[0] != n or pose.shape[1] < 2 or new.shape != (n,):
        raise ValueError(
            f"Greedy.act needs info['pose'] (N, >=2) and info['new_episode'] (N,) for N = {n} observations; "
            f"got {pose.shape} and {new.shape}"
        )
    return pose[:, :2], new
