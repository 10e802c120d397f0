"""``navrl/Moose-v0``: a skid-steer robot crosses unknown Perlin terrain to a goal (seed 003).

Seed 003 drives a six-wheeled Clearpath Moose across single-octave Perlin-noise terrain (200 x 200
cells) from a random start to a random goal with continuous wheel-speed commands, seeing GPS,
IMU, a sparse 4-layer 3D lidar and the goal position, and rewards it by progress (III-E).

## Action Space
``Box(-1, 1, (2,), float32)``: ``[v_left, v_right]``, the normalised speeds of the left and right
wheel groups (seed 003, III-D-a), scaled by ``vehicle.max_wheel_speed_mps`` (1.2 m/s). An action
outside ``[-1, 1]^2`` raises ``ValueError``. Motion model: :mod:`navrl.robots.diff_drive`
(kinematic differential drive; the robot slows linearly on inclines towards
``vehicle.climb_limit_deg`` (30 deg) and cannot drive up steeper ones; it tips over at
``|roll| >= vehicle.max_roll_deg`` (35 deg) or ``|pitch| >= vehicle.max_pitch_deg`` (40 deg)).
One step is ``vehicle.step_duration_s`` = 0.4 s.

## Observation Space
``Box(float32)`` chosen by ``sensing``: a state block in the world or the body frame, then (for
the ``lidar`` modes) ``lidar.beams`` readings (4 layers x 16 beams, layer-major) in ``[0, 1)``
for hits (range / 30 m) and ``lidar.no_hit_value`` (1.0) for no hit, cast exactly against the
terrain (:mod:`navrl.sensors.lidar3d`). Angles in radians.

| sensing | space | content |
|---|---|---|
| ``lidar`` | ``Box(73)`` | GPS x, y, z; IMU roll, pitch, yaw; goal x, y, z (seed 003 III-D-b); lidar |
| ``zero`` | ``Box(9)`` | the world-frame state alone (what seed 003's Greedy knows) |
| ``lidar-body`` | ``Box(70)`` | roll, pitch; cos, sin of the angle to the goal; distance; climb; lidar |
| ``zero-body`` | ``Box(6)`` | the body-frame state alone |

World frame: x, y [m] in [0, map size], z and goal z [m] in [-1000, 1000], roll and pitch in
[-pi/2, pi/2], yaw in [-pi, pi]. Body frame: distance is min(distance, 100 m) / 100 m in [0, 1];
climb is (goal z - z) / max(distance, 1 m) clipped to [-1, 1]. It holds the same information as
the world frame minus the absolute position (a learning aid, measured in issue 6).

## Rewards
Seed 003 III-E, per step, the first case that applies (``info["reward_terms"]``):
``goal``: ``goal_reward_base + d_start / T_total`` (0.5 + start distance [m] / elapsed time [s])
when the distance to the goal ``d_t <= goal_tolerance_m``; ``penalty``: ``-failure_penalty``
(-0.5) when the robot is stuck too long, times out, tips over or leaves the map; ``progress``:
``progress_scale * (d_min - d_t) / dt`` (mu = 0.01, dt = 0.4 s) when ``d_t`` is below the
smallest distance ``d_min`` reached so far in the episode (then ``d_min = d_t``); else 0. The
failure case is placed before progress so that a step that tips the robot over is never paid.
Optional, off by default (issue 6 options): ``shaping_weight * (d_{t-1} - d_t)`` is added every
step (``shaping``: goal-aligned, paid back when moving away).

## Starting State
Each episode draws a world from the pool (``pool.size`` Perlin worlds), a start (x, y, yaw) at
least ``edge_margin_m`` (5 m) inside the map where the robot stands nearly level (roll and pitch
below ``start_max_tilt_deg`` = 10 deg: seed 003 flattens the ground around the spawn, navrl picks
level ground instead of editing a world that other robots share), and a goal at a distance in
``goal_distance_m`` (30 to 190 m, seed 003's Table I range) on equally level ground.
``reset(options={"world": id, "start": (x, y, yaw), "goal": (x, y)})`` fixes any of them.
With ``curriculum.enabled`` the goal distance and a height scale of the world (its ``tan`` of
every slope) grow in stages as the batch's success rate passes ``curriculum.promote_success``.

## Episode End
Terminated on success (``d_t <= goal_tolerance_m``, 2 m), tip-over, leaving the map (the
footprint's half diagonal from the edge) or stuck. ``stuck="displacement"`` (seed 003, the
default): the robot moved less than ``stuck_distance_m`` (1 m) in the last ``stuck_window_s``
(10 s). ``stuck="progress"``: ``d_min`` did not shrink by ``stuck_progress_m`` (1 m) in the last
``stuck_progress_window_s`` (60 s) (slow climbs go on). ``stuck="off"``: never. Truncated at
600 s (``max_episode_steps`` = 1,500 steps of 0.4 s), which pays the failure penalty.
``info["outcome"]``: ``success``, ``tip_over``, ``off_map``, ``stuck`` or ``timeout``.

## Arguments
``gymnasium.make("navrl/Moose-v0", sensing="lidar", terrain={...}, ...)``: every
field of :class:`MooseConfig` as a keyword (nested configs as dicts), or ``config=`` a whole one.
``navrl.make_vec(id, num_envs=N, ...)`` gives the batched :class:`MooseEnv` (row i seeded s + i,
as every navrl env; with the curriculum on, the stage is shared by the batch).

Terrain defaults: 200 m x 200 m in 1 m cells (seed 003's 200 x 200 cells), one Perlin octave of
10 m amplitude and 0.04 cycles/m (hills about 25 m across; median slope 18 deg, 90th percentile
26 deg, ~3 % of the ground steeper than the 30 deg climb limit): seed 003's Greedy reaches about
80 % of its goals on it, as in the paper. ``terrain.perlin.amplitude_m`` and ``frequency_per_m``
are the difficulty knobs (seed 003: "scale and frequency").

## Recipe
World :class:`~navrl.worlds.sources.TerrainWorlds` (its ``scale`` set by the curriculum); robot
:class:`~navrl.robots.diff_drive.DiffDriveRobot`; sensors position, attitude (with yaw) and goal
position (world frame) or attitude and goal-in-body (body frame), then the heightmap lidar;
monitors :class:`~navrl.tasks.monitors.BestDistance` (d_min) and
:class:`~navrl.tasks.monitors.StuckDetector`; spawner :class:`~navrl.tasks.spawn.StartGoalSpawner`.
Named observation fields: ``position``, ``roll``, ``pitch``, ``yaw``, ``goal_position`` (world)
or ``roll``, ``pitch``, ``goal_direction``, ``goal_distance``, ``goal_climb`` (body); ``lidar``.
``final_info`` adds the metric ``curriculum_stage``. ``planner_info`` keys as
:class:`~navrl.envs.rough_terrain.RoughTerrainEnv`'s with ``vehicle`` a ``DiffDriveConfig``, plus
``drive = "differential"``, ``dt`` [s], ``max_tilt_deg`` (the smaller tip-over limit) and
``height_scale`` (N,) (the heights a robot drives on are ``heights * height_scale``).

## Version History
- v0: first version (issue 6).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Recipe, Sensor
from navrl.core.config import build, check_choice, check_nested, check_range, replace
from navrl.core.single import SingleEnv
from navrl.core.terms import RewardTerm, TaskState, TerminationTerm
from navrl.robots.diff_drive import DiffDriveConfig, DiffDriveRobot
from navrl.sensors.lidar3d import HeightmapLidarSensor, Lidar3DConfig
from navrl.sensors.state import AttitudeSensor, GoalInBodySensor, GoalPositionSensor, PositionSensor
from navrl.tasks import navigation as nav
from navrl.tasks.curriculum import Curriculum, CurriculumConfig
from navrl.tasks.monitors import STUCK_MODES, BestDistance, StuckDetector
from navrl.tasks.spawn import StartGoalSpawner, check_start_goal_config
from navrl.worlds.generators import PerlinConfig, TerrainConfig
from navrl.worlds.pool import WorldPoolConfig
from navrl.worlds.sources import TerrainWorlds
from navrl.worlds.terrain import Terrain

__all__ = ["SENSING", "STUCK_MODES", "CurriculumConfig", "MooseConfig", "MooseEnv", "make_single", "moose_terrain"]

SENSING = ("lidar", "zero", "lidar-body", "zero-body")
_DISTANCE_NORM_M = 100.0
_Z_BOUND_M = 1000.0  # heights are clipped to +-this in observations (terrains stay far inside)


def moose_terrain() -> TerrainConfig:
    """Seed 003's map: 200 x 200 cells of 1 m, one octave of Perlin noise."""
    return TerrainConfig(
        kind="perlin", size_m=200.0, cell_m=1.0, perlin=PerlinConfig(amplitude_m=10.0, frequency_per_m=0.04, octaves=1)
    )


_MAX_WINDOW_STEPS = 100_000
"""Steps a stuck-detection window may span (3,600 s at the shortest 0.001 s step would be 3.6 M)."""


@dataclass(frozen=True)
class MooseConfig:
    """Everything that defines ``navrl/Moose-v0``; defaults are seed 003's set-up (module docstring)."""

    sensing: str = "lidar"
    """'lidar' (GPS, IMU, goal and the 3D lidar: seed 003 III-D-b), 'zero' (no lidar), or
    'lidar-body' / 'zero-body' (the goal relative to the robot instead of absolute coordinates)."""
    terrain: TerrainConfig = field(default_factory=moose_terrain)
    """World generator (200 m x 200 m single-octave Perlin, 1 m cells)."""
    pool: WorldPoolConfig = field(default_factory=WorldPoolConfig)
    """How many worlds a batch shares and how often they change."""
    vehicle: DiffDriveConfig = field(default_factory=DiffDriveConfig)
    """Speed, geometry and slope limits of the skid-steer robot."""
    lidar: Lidar3DConfig = field(default_factory=Lidar3DConfig)
    """Beam pattern of the sparse 3D lidar."""
    goal_distance_m: tuple[float, float] = (30.0, 190.0)
    """Range of the start-goal distance [m] (seed 003, Table I: 30 to 190 m)."""
    goal_tolerance_m: float = 2.0
    """Success radius d_g around the goal [m]."""
    edge_margin_m: float = 5.0
    """Starts and goals keep at least this distance from the map edge [m]."""
    start_max_tilt_deg: float = 10.0
    """Starts and goals are drawn where the robot's roll and pitch are below this [deg], in [1, 90]."""
    goal_reward_base: float = 0.5
    """The 0.5 of the goal reward 0.5 + d_start / T_total (seed 003 III-E), >= 0."""
    progress_scale: float = 0.01
    """mu of the progress reward mu * (d_min - d_t) / dt (seed 003 III-E), >= 0."""
    failure_penalty: float = 0.5
    """Paid (negated) when stuck, on timeout, on a tip-over or off the map (seed 003: 0.5), >= 0."""
    shaping_weight: float = 0.0
    """Optional shaping w * (d_{t-1} - d_t) [1/m] added every step, >= 0; 0 = seed 003's reward."""
    stuck: str = "displacement"
    """Stuck detector: 'displacement' (seed 003), 'progress' (issue 6) or 'off'."""
    stuck_window_s: float = 10.0
    """'displacement': the window [s] over which the robot must move stuck_distance_m."""
    stuck_distance_m: float = 1.0
    """'displacement': the least displacement over stuck_window_s [m]."""
    stuck_progress_window_s: float = 60.0
    """'progress': the window [s] within which d_min must shrink by stuck_progress_m."""
    stuck_progress_m: float = 1.0
    """'progress': the least reduction of d_min over stuck_progress_window_s [m]."""
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    """Optional curriculum of goal distance and terrain steepness."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.sensing", self.sensing, SENSING)
        check_choice(f"{name}.stuck", self.stuck, STUCK_MODES)
        check_nested(self)
        size = self.terrain.size_m
        check_start_goal_config(name, size, self.vehicle.radius_m, self.edge_margin_m, self.goal_tolerance_m,
                                self.goal_distance_m, size)  # fmt: skip
        check_range(f"{name}.start_max_tilt_deg", self.start_max_tilt_deg, 1.0, 90.0)  # 5e-324 failed at reset
        for f in ("goal_reward_base", "progress_scale", "failure_penalty", "shaping_weight"):
            check_range(f"{name}.{f}", getattr(self, f), 0.0, 1000.0)
        dt = self.vehicle.step_duration_s
        check_range(f"{name}.stuck_window_s", self.stuck_window_s, dt, 3600.0)
        check_range(f"{name}.stuck_distance_m", self.stuck_distance_m, 0.0, 1000.0, low_open=True)
        check_range(f"{name}.stuck_progress_window_s", self.stuck_progress_window_s, dt, 3600.0)
        check_range(f"{name}.stuck_progress_m", self.stuck_progress_m, 0.0, 1000.0, low_open=True)
        for f in ("stuck_window_s", "stuck_progress_window_s"):  # a ring buffer of that many steps per robot
            steps = getattr(self, f) / dt
            if not steps <= _MAX_WINDOW_STEPS:
                raise ValueError(
                    f"{name}.{f}={getattr(self, f)!r} is {steps:.3g} steps of vehicle.step_duration_s={dt!r}; "
                    f"at most {_MAX_WINDOW_STEPS}"
                )
        for k, d in enumerate(self.curriculum.goal_distance_max_m):
            if d <= self.goal_tolerance_m:
                raise ValueError(
                    f"{name}.curriculum.goal_distance_max_m[{k}] must exceed goal_tolerance_m "
                    f"({self.goal_tolerance_m}); got {d!r}"
                )

    @property
    def uses_lidar(self) -> bool:
        return self.sensing.startswith("lidar")

    @property
    def frame(self) -> str:
        """'world' or 'body': the frame of the state block."""
        return "body" if self.sensing.endswith("-body") else "world"

    @property
    def stuck_window_steps(self) -> int:
        return max(1, round(self.stuck_window_s / self.vehicle.step_duration_s))

    @property
    def stuck_progress_steps(self) -> int:
        return max(1, round(self.stuck_progress_window_s / self.vehicle.step_duration_s))


def reward_terms(c: MooseConfig) -> list[RewardTerm]:
    """Seed 003 III-E as terms: the first case that applies (failure before progress); optional shaping."""
    dt = c.vehicle.step_duration_s
    terms = [
        RewardTerm("goal", nav.goal_time_bonus, params={"base": c.goal_reward_base, "dt": dt}),
        RewardTerm("progress", nav.record_progress, params={"scale": c.progress_scale, "dt": dt}),
        RewardTerm("penalty", nav.failure_penalty, params={"penalty": c.failure_penalty}),
    ]
    if c.shaping_weight > 0:
        terms.append(RewardTerm("shaping", nav.approach, weight=c.shaping_weight))
    return terms


def termination_terms(c: MooseConfig) -> list[TerminationTerm]:
    """Failures first (a failure beats success in the same step), then success, then stuck."""
    v = c.vehicle
    return [
        TerminationTerm("off_map", nav.off_map),
        TerminationTerm(
            "tip_over", nav.tilted_over, {"max_roll_deg": v.max_roll_deg, "max_pitch_deg": v.max_pitch_deg}
        ),
        TerminationTerm("success", nav.goal_reached, params={"goal_tolerance": c.goal_tolerance_m}),
        TerminationTerm("stuck", nav.stuck),
    ]


def recipe(c: MooseConfig, max_episode_steps: int) -> Recipe:
    """The parts of ``navrl/Moose-v0``."""
    sensors: list[Sensor]
    if c.frame == "world":
        sensors = [PositionSensor(_Z_BOUND_M), AttitudeSensor(yaw=True), GoalPositionSensor(_Z_BOUND_M)]
    else:
        sensors = [AttitudeSensor(), GoalInBodySensor(_DISTANCE_NORM_M)]
    if c.uses_lidar:
        sensors.append(HeightmapLidarSensor(c.lidar))
    stuck = StuckDetector(c.stuck, c.stuck_window_steps, c.stuck_distance_m, c.stuck_progress_steps, c.stuck_progress_m)
    return Recipe(
        worlds=TerrainWorlds(c.terrain, c.pool, max_episode_steps),
        robot=DiffDriveRobot(c.vehicle),
        sensors=sensors,
        rewards=reward_terms(c),
        terminations=termination_terms(c),
        spawner=StartGoalSpawner(c.edge_margin_m, c.goal_distance_m, c.start_max_tilt_deg, candidates=64, attempts=60),
        monitors=[BestDistance(), stuck],
        goal_tolerance_m=c.goal_tolerance_m,
    )


class MooseEnv(ComposedEnv):
    """Batched ``navrl/Moose-v0`` (see the module docstring, which is its spec)."""

    metric_names = ("curriculum_stage",)

    def __init__(
        self,
        num_envs: int = 1,
        *,
        config: MooseConfig | dict[str, Any] | None = None,
        max_episode_steps: int = 1500,
        render_mode: str | None = None,
        **fields: Any,
    ) -> None:
        cfg = build(MooseConfig, config)
        if fields:
            cfg = replace(cfg, **fields)
        parts = recipe(cfg, max_episode_steps)
        self.curriculum = Curriculum(cfg.curriculum)
        super().__init__(num_envs, cfg, parts, max_episode_steps, render_mode)
        assert isinstance(self.worlds, TerrainWorlds)
        self.pool = self.worlds.pool
        """The world pool the batch shares."""
        self.episode_stage = np.zeros(self.num_envs, np.int64)
        """Curriculum stage each robot's episode was drawn at."""

    # ------------------------------------------------------------------ curriculum
    @property
    def scale(self) -> NDArray[np.float64]:
        """Height scale of every robot's world (1 unless a curriculum stage is gentler)."""
        return self.worlds.scale  # type: ignore[attr-defined]

    @property
    def curriculum_stage(self) -> int:
        """Current curriculum stage (the last one, i.e. the full task, when the curriculum is off)."""
        return self.curriculum.stage

    @property
    def stage_log(self) -> list[tuple[int, int]]:
        """(batch step, new stage) of every promotion."""
        return self.curriculum.log

    def set_curriculum_stage(self, stage: int) -> None:
        """Jump to ``stage`` (for resuming a run); applies to episodes that start from now on."""
        self.curriculum.set_stage(stage)

    def _begin_episodes(self, rows: NDArray[np.int64]) -> None:
        c = self.config
        distance, scale = self.curriculum.goal_distance_and_scale(c.goal_distance_m, c.goal_tolerance_m)
        self.recipe.spawner.goal_distance_m = distance  # type: ignore[attr-defined]
        self.scale[rows] = scale
        self.episode_stage[rows] = self.curriculum.stage

    def _end_step(self, state: TaskState, terminated: NDArray[np.bool_]) -> None:
        if self.config.curriculum.enabled:
            assert state.last_step is not None
            timeout = ~terminated & state.last_step
            self.curriculum.update(self.step_count, terminated | timeout, state.ended_as("success"), self.episode_stage)

    # ------------------------------------------------------------------ info and rendering
    def episode_metrics(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        return {"curriculum_stage": self.episode_stage[rows].copy()}

    def _step_info(self, row: int) -> dict[str, Any]:
        return {**super()._step_info(row), "curriculum_stage": int(self.episode_stage[row])}

    def planner_info(self) -> dict[str, Any]:
        """Privileged state for classical planners (module docstring, ``## Recipe``)."""
        return {**super().planner_info(), "height_scale": self.scale}

    def terrain_of(self, row: int) -> Terrain:
        """The :class:`~navrl.worlds.terrain.Terrain` robot ``row`` drives on (privileged, unscaled)."""
        return self.pool.terrain(int(self.world[row]))

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        from navrl.viz.render import render_navigation
        from navrl.viz.sensing import sensed

        c = self.config
        return render_navigation(
            self.terrain_of(row),
            pose=self.pose[row],
            goal=self.goal[row],
            trail=self.trail(row),
            ring_radii=np.array([c.goal_tolerance_m]),
            goal_tolerance=c.goal_tolerance_m,
            footprint=(c.vehicle.length_m, c.vehicle.width_m),
            sensed=sensed(self, row),
        )


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(MooseEnv(num_envs=1, **kwargs))
