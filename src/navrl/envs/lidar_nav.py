"""``navrl/LidarNav-v0``: map-less navigation of a unicycle robot with a 2D lidar among random obstacles (seed 002).

A TurtleBot-like robot starts at a random obstacle-free pose on a 60 m x 60 m map and must reach
the goal at (0, 0) among random rectangular obstacles, seeing them only through a planar lidar.
The world is a 2D occupancy grid (0.5 m cells, :mod:`navrl.worlds.occupancy`); every episode
draws a new obstacle layout.

## Action Space
``Box([v_min, -omega_max], [v_max, omega_max], (2,), float32)``: linear velocity ``v`` [m/s]
(``vehicle.linear_speed_mps`` = (0, 1)) and angular velocity ``omega`` [rad/s]
(``vehicle.max_angular_speed_radps`` = 1), applied for ``vehicle.step_duration_s`` = 0.2 s
with seed 002's unicycle kinematics (eqs. 3.3-3.5, :mod:`navrl.robots.unicycle`).

## Observation Space
``Box(5 + n)`` float32, seed 002's eq. 3.2 ``[x, y, theta, v, omega, lidar_1..n]``:

| columns | content | min | max |
|---|---|---|---|
| 0, 1 | position x, y [m] | -30 | 30 |
| 2 | heading theta [rad] | -pi | pi |
| 3, 4 | last commanded v [m/s], omega [rad/s] | action low | action high |
| 5 .. 4 + n | lidar ranges [m], -1 where nothing is hit | -1 | 5 |

The lidar is chosen by ``sensing`` (:mod:`navrl.sensors.lidar2d`): ``range-10`` 10 beams
(seed 002's "range sensors"), ``lidar-100`` 100 beams, ``lidar-100-to-10`` 100 beams min-pooled to
36 deg sectors (n = 10), ``custom`` the ``lidar`` config as given. Beam (or sector) j looks at
``theta + 2 pi j / n`` (sectors: their mean beam angle), ``info["lidar_angles"]`` of
:meth:`LidarNavEnv.planner_info`.

## Rewards
Seed 002, section 3.1.2, as terms (``info["reward_terms"]``): ``goal`` +100 on reaching the goal,
``collision`` -100, ``out_of_bounds`` -50 for leaving the map, ``step`` -1 on every step,
``timeout`` -50 on the step that reaches the step limit. Optional dense term ``progress``:
``progress_reward`` (0) per metre of approach to the goal (seed 002's 3.2.4 tried dense rewards).

## Starting State
Each episode draws a world (``world.obstacles`` = 15 rectangles of 1 to 4 m sides, none within
``world.clear_radius_m`` = 2 m of the goal), then a pose uniformly at least ``edge_padding_m``
(3 m) inside the map, at least ``centre_padding_m`` (10 m) from the goal, with the robot's disc
(``vehicle.radius_m`` = 0.2 m) clear of obstacles, heading uniform in [-pi, pi), velocities 0.
``reset(options={"world": id, "start": (x, y, theta)})`` fixes either (rows of a batch: arrays
with one entry per row; ``"goal"`` is accepted when it equals ``goal_xy``); test sets run so.

## Episode End
Terminated on collision (the robot's disc overlaps an occupied cell), leaving the map (the disc
crosses the map boundary; the pose is clipped back as in eqs. 3.6-3.7) or success (distance to
the goal <= ``goal_tolerance_m``, 1 m), in that priority; truncated after ``max_episode_steps``
(600 = 120 s). ``info["outcome"]`` at the end is ``success``, ``collision``, ``out_of_bounds`` or
``timeout``; ``info["is_success"]`` is true on success.

## Arguments
``gymnasium.make("navrl/LidarNav-v0", scenario="lidar-15", ...)``: ``scenario`` is one of seed
002's four (4.1.1): ``no-obstacles`` (10 beams, 0 obstacles), ``range-15`` (10 beams, 15
obstacles), ``lidar-15`` (100 beams, 15 obstacles; the default), ``lidar-15-down-10`` (100 beams
pooled to 10, 15 obstacles). Every field of :class:`LidarNavConfig` is a keyword too (nested
configs as dicts, applied after the scenario), or ``config=`` a whole one.
``navrl.make_vec(id, num_envs=N, ...)`` gives the batched :class:`LidarNavEnv`.

## Recipe
World :class:`~navrl.worlds.sources.OccupancyWorlds`; robot :class:`~navrl.robots.unicycle.UnicycleRobot`;
sensors pose, command, planar lidar; spawner :class:`~navrl.tasks.spawn.FreeStartSpawner`; the
terms below. Named observation fields: ``pose``, ``command``, ``lidar``. ``final_info`` adds the
metric ``world_id``. ``planner_info`` keys: ``pose`` (N, 3) x, y, theta (also observation columns
0-2); ``velocity`` (N, 2) the last command; ``goal`` (N, 2); ``new_episode`` (N,) rows whose
episode began since the last step; ``lidar_angles`` (n,) direction of every observed lidar value
relative to the heading [rad]; ``lidar_columns`` (first, end) of the lidar in the observation;
``lidar_sector_rad`` the width a down-sampled value covers (0 for raw beams); ``max_range_m``;
``vehicle`` (:class:`UnicycleConfig`); ``goal_tolerance_m``; ``bounds_m``. Privileged (a planner
that reads them says so): ``grids`` (N, H, W) and ``resolution_m``.

## Version History
- v0: first version.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Recipe
from navrl.core.config import MAX_REWARD, build, check_choice, check_nested, check_range, replace
from navrl.core.single import SingleEnv
from navrl.core.terms import RewardTerm, TerminationTerm
from navrl.robots.unicycle import UnicycleConfig, UnicycleRobot
from navrl.sensors.lidar2d import Lidar2DConfig, PlanarLidarSensor
from navrl.sensors.state import CommandSensor, PoseSensor
from navrl.tasks import navigation as nav
from navrl.tasks.spawn import FreeStartSpawner
from navrl.worlds.occupancy import OccupancyWorldConfig
from navrl.worlds.sources import OccupancyWorlds

SENSING = ("range-10", "lidar-100", "lidar-100-to-10", "custom")
"""Lidar set-ups by name (``custom``: the ``lidar`` config as given)."""
_SENSING_LIDAR: dict[str, dict[str, Any]] = {
    "range-10": {"num_beams": 10, "downsample_resolution_deg": None},
    "lidar-100": {"num_beams": 100, "downsample_resolution_deg": None},
    "lidar-100-to-10": {"num_beams": 100, "downsample_resolution_deg": 36.0},
}
SCENARIOS: dict[str, dict[str, Any]] = {
    "no-obstacles": {"sensing": "range-10", "world": {"obstacles": 0}},
    "range-15": {"sensing": "range-10", "world": {"obstacles": 15}},
    "lidar-15": {"sensing": "lidar-100", "world": {"obstacles": 15}},
    "lidar-15-down-10": {"sensing": "lidar-100-to-10", "world": {"obstacles": 15}},
}
"""Seed 002's four scenarios (4.1.1) as field overrides."""
STATE_COLUMNS = sum(width for sensor in (PoseSensor, CommandSensor) for _, width in sensor.fields)
"""Observation columns before the lidar: ``pose`` x, y, theta and ``command`` v, omega (5)."""


@dataclass(frozen=True)
class LidarNavConfig:
    """Everything that defines ``navrl/LidarNav-v0``; defaults are seed 002's Table 4.1 (lidar-15)."""

    sensing: str = "lidar-100"
    """'range-10', 'lidar-100', 'lidar-100-to-10' or 'custom' (see the env docstring)."""
    world: OccupancyWorldConfig = field(default_factory=OccupancyWorldConfig)
    """Map bounds, grid resolution, obstacles and world seed."""
    vehicle: UnicycleConfig = field(default_factory=UnicycleConfig)
    """Velocity limits, time step and radius of the robot."""
    lidar: Lidar2DConfig = field(default_factory=Lidar2DConfig)
    """Lidar; ``sensing`` other than 'custom' sets its beams and down-sampling, ``max_range_m`` stays."""
    goal_xy: tuple[float, float] = (0.0, 0.0)
    """Goal position [m] (seed 002: the map centre)."""
    goal_tolerance_m: float = 1.0
    """Success radius around the goal [m] (the seed gives none)."""
    edge_padding_m: float = 3.0
    """Starts keep at least this distance from the map boundary [m] (Table 4.1: 3)."""
    centre_padding_m: float = 10.0
    """Starts keep at least this distance from the goal [m] (Table 4.1: 10)."""
    goal_reward: float = 100.0
    """Paid on reaching the goal (3.1.2)."""
    collision_penalty: float = 100.0
    """Subtracted on a collision (3.1.2)."""
    out_of_bounds_penalty: float = 50.0
    """Subtracted on leaving the map (3.1.2)."""
    step_penalty: float = 1.0
    """Subtracted on every step (3.1.2)."""
    timeout_penalty: float = 50.0
    """Subtracted on the step that reaches the step limit (3.1.2)."""
    progress_reward: float = 0.0
    """Optional dense term: paid per metre the robot comes closer to the goal, taken back when it
    moves away (a potential difference: an episode earns it for its net approach only). 0 keeps seed 002's sparse
    reward of 3.1.2; its section 3.2.4 tried dense rewards too, and navrl's training presets use one."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.sensing", self.sensing, SENSING)
        check_nested(self)
        x0, y0, x1, y1 = self.world.bounds_m
        half = 0.5 * min(x1 - x0, y1 - y0)
        if (
            len(self.goal_xy) != 2
            or not all(isinstance(v, int | float) and math.isfinite(v) for v in self.goal_xy)
            or not (x0 < self.goal_xy[0] < x1 and y0 < self.goal_xy[1] < y1)
        ):
            raise ValueError(
                f"{name}.goal_xy must be a point (x, y) inside the map {self.world.bounds_m}; got {self.goal_xy!r}"
            )
        check_range(f"{name}.goal_tolerance_m", self.goal_tolerance_m, 0.0, half, low_open=True)
        check_range(f"{name}.edge_padding_m", self.edge_padding_m, self.vehicle.radius_m, half, high_open=True)
        check_range(f"{name}.centre_padding_m", self.centre_padding_m, self.goal_tolerance_m, 2 * half, low_open=True)
        e, (gx, gy) = self.edge_padding_m, self.goal_xy
        reach = math.hypot(max(gx - (x0 + e), x1 - e - gx), max(gy - (y0 + e), y1 - e - gy))
        if not self.centre_padding_m < reach:  # no start can be that far from the goal
            raise ValueError(
                f"{name}.centre_padding_m={self.centre_padding_m!r} leaves no start: the farthest point "
                f"edge_padding_m={e!r} inside the map {self.world.bounds_m} is {reach:.3g} m "
                f"from goal_xy {self.goal_xy}"
            )
        rewards = ("goal_reward", "collision_penalty", "out_of_bounds_penalty", "step_penalty", "timeout_penalty")
        for reward in (*rewards, "progress_reward"):
            check_range(f"{name}.{reward}", getattr(self, reward), 0.0, MAX_REWARD)


def resolve(config: LidarNavConfig) -> LidarNavConfig:
    """The config with ``lidar`` set from ``sensing`` (unchanged for 'custom')."""
    if config.sensing == "custom":
        return config
    return dataclasses.replace(config, lidar=dataclasses.replace(config.lidar, **_SENSING_LIDAR[config.sensing]))


def scenario_config(
    scenario: str | None = None, config: LidarNavConfig | dict[str, Any] | None = None, **fields: Any
) -> LidarNavConfig:
    """``config`` (or the defaults), then seed 002's ``scenario``, then ``fields``, resolved."""
    cfg = build(LidarNavConfig, config)
    if scenario is not None:
        check_choice("LidarNavEnv scenario", scenario, SCENARIOS)
        cfg = replace(cfg, **SCENARIOS[scenario])
    if fields:
        cfg = replace(cfg, **fields)
    return resolve(cfg)


def reward_terms(c: LidarNavConfig) -> list[RewardTerm]:
    """Seed 002, section 3.1.2, as terms (plus the optional dense ``progress``)."""
    tol = {"goal_tolerance": c.goal_tolerance_m}
    return [
        RewardTerm("goal", nav.reached_safely, weight=c.goal_reward, params=tol),
        RewardTerm("collision", nav.collided, weight=-c.collision_penalty),
        RewardTerm("out_of_bounds", nav.out_of_bounds, weight=-c.out_of_bounds_penalty),
        RewardTerm("step", nav.every_step, weight=-c.step_penalty),
        RewardTerm("timeout", nav.timed_out, weight=-c.timeout_penalty, params=tol),
        RewardTerm("progress", nav.approach, weight=c.progress_reward),
    ]


def termination_terms(c: LidarNavConfig) -> list[TerminationTerm]:
    """Failures first: a step that collides inside the goal radius is a collision."""
    return [
        TerminationTerm("collision", nav.collided),
        TerminationTerm("out_of_bounds", nav.out_of_bounds),
        TerminationTerm("success", nav.reached_safely, params={"goal_tolerance": c.goal_tolerance_m}),
    ]


def recipe(c: LidarNavConfig) -> Recipe:
    """The parts of ``navrl/LidarNav-v0``."""
    return Recipe(
        worlds=OccupancyWorlds(c.world, keep_clear=c.goal_xy),
        robot=UnicycleRobot(c.vehicle),
        sensors=[PoseSensor(), CommandSensor(), PlanarLidarSensor(c.lidar)],
        rewards=reward_terms(c),
        terminations=termination_terms(c),
        spawner=FreeStartSpawner(c.goal_xy, c.edge_padding_m, c.centre_padding_m, candidates=32, attempts=50),
        goal_tolerance_m=c.goal_tolerance_m,
    )


class LidarNavEnv(ComposedEnv):
    """Batched ``navrl/LidarNav-v0`` (see the module docstring, which is its spec)."""

    metric_names = ("world_id",)

    def __init__(
        self,
        num_envs: int = 1,
        *,
        scenario: str | None = None,
        config: LidarNavConfig | dict[str, Any] | None = None,
        max_episode_steps: int = 600,
        render_mode: str | None = None,
        **fields: Any,
    ) -> None:
        cfg = scenario_config(scenario, config, **fields)
        super().__init__(num_envs, cfg, recipe(cfg), max_episode_steps, render_mode)
        self.goal[:] = cfg.goal_xy
        self.lidar: PlanarLidarSensor = self.sensors[-1]  # type: ignore[assignment]

    @property
    def velocity(self) -> NDArray[np.float64]:
        """Last commanded (v [m/s], omega [rad/s])."""
        return self.state.velocity

    @property
    def grids(self) -> NDArray[np.uint8]:
        """Occupancy grid of every robot's world, ``grids[i, iy, ix]`` (1 = obstacle)."""
        return self.worlds.grids  # type: ignore[attr-defined]

    @property
    def obstacles(self) -> NDArray[np.int64]:
        """Obstacle rectangles of every robot's world in cells: ix0, iy0, ix1, iy1 (end exclusive)."""
        return self.worlds.obstacles  # type: ignore[attr-defined]

    @property
    def world_id(self) -> NDArray[np.int64]:
        return self.worlds.world_ids  # type: ignore[attr-defined]

    @property
    def ranges(self) -> NDArray[np.float32]:
        """Raw lidar ranges of every beam [m] (-1: no hit), before any down-sampling."""
        return self.lidar.ranges

    @property
    def scan(self) -> NDArray[np.float32]:
        """The lidar part of the observation (down-sampled when asked)."""
        return self.lidar.scan

    def episode_metrics(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        return {"world_id": self.world_id[rows].copy()}

    def _step_info(self, row: int) -> dict[str, Any]:
        return {**super()._step_info(row), "velocity": self.velocity[row].copy()}

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        from navrl.viz.occupancy import render_occupancy

        c = self.config
        return render_occupancy(
            self.grids[row],
            c.world.bounds_m,
            pose=self.pose[row],
            goal=self.goal[row],
            goal_tolerance=c.goal_tolerance_m,
            ranges=self.ranges[row],
            beam_angles=c.lidar.beam_angles(),
            max_range=c.lidar.max_range_m,
            trail=self.trail(row),
        )


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(LidarNavEnv(num_envs=1, **kwargs))
