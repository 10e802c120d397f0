"""``navrl/UAVGoalNav-v0``: a quadrotor flies to a target past an obstacle, from a depth (+ semantic) camera (seed 001).

Seed 001's Task 1 (§4.2.1, "collision-free target navigation"): the Iris quadrotor, flown by the
geometric controller from velocity commands (:mod:`navrl.robots.quadrotor_drone`), starts at
(0, 0, 1.8) m and must reach a target sphere of radius 0.25 m at (5, 5, 1.8) m past a 1.5 m cube
centred at (2.5, 2.5, 1.8) m, in a sealed 12.5 m square hall (:mod:`navrl.worlds.goal_scenes`: the
scene is 2.5D, so the cube stands on the floor up to its top at 2.55 m; at flight height it is the
seed's cube). Preset ``paper`` is that scene, unrandomized as in the seed; preset ``randomized``
draws obstacle, start and goal per episode (the seed's own suggestion, §5.2.1).

## Action Space
``Box(-1, 1, (3,), float32)``: the controller's command ``(v_x, v_y, w_z)`` in the body frame (FLU),
1.5 m/s and 1 rad/s at full scale, held for ``decimation`` = 4 physics steps of 0.004 s: one env step
is 0.016 s (62.5 Hz, the seed's; it called the rate a design flaw, §5.2.2). The height reference is
1.8 m. Reference smoothing, gains and rate are ``drone.controller``'s (:mod:`navrl.robots.geometric_controller`).

## Observation Space
``Dict`` by ``sensing``:

- ``state`` (all): ``Box(7)`` float32 (named fields; clipped to the bounds):

  | columns | field | content | min | max |
  |---|---|---|---|---|
  | 0-2 | ``body_velocity`` | measured linear velocity in the body frame [m/s] | -5 | 5 |
  | 3-5 | ``goal_body`` | goal position relative to the drone in the body frame [m] (goal z = 1.8 m) | -L | L |
  | 6 | ``heading_error`` | angle from the heading to the goal, positive left [rad] | -pi | pi |

  L = the hall's diagonal (17.7 m);
- ``depth`` (``O1``, ``O1-full``, ``O2``): ``Box(0, 4, (1, 48, 64), float32)``, the level pinhole camera
  of :mod:`navrl.sensors.camera` (47.2 deg, distance to the image plane [m], 4 = no return), rendered
  48 x 64 directly (the seed downsampled 480 x 640);
- ``semantics`` (``O1``, ``O1-full``): ``Box(0, 1, (K, 48, 64), uint8)`` one-hot labels; ``O1`` (filtered)
  K = 4: wall, floor, ceiling, obstacle (the scene's classes); ``O1-full`` K = 41 (NYUDv2).

``O1`` / ``O2`` are the seed's (with / without semantics); ``state`` (no camera) is navrl's, for speed
and baselines. The target sphere has no collision and is not rendered (a 2.5D world has no floating
objects): the agent knows the goal from ``goal_body`` and ``heading_error``, as in the seed.

## Rewards
Eq. 4.1 as terms (``info["reward_terms"]``; per-episode sums ``return_<term>`` in ``final_info``),
d the horizontal distance to the goal (the controller holds 1.8 m within ~1 cm: the 3D distance
differs by < 1 mm). The seed gives no weights; ours keep the ordering success > timeout > crash:

- ``close_to_goal``: w_cgt = 0.004 x (-tanh(d / 0.2)), the final push (about -0.004 per step until
  the last ~0.5 m);
- ``far_to_goal``: w_fgt = 0.004 x (-tanh(d / 8.0)), the long-range pull;
- ``heading``: w_ht = -0.0005 x |heading error| (rad);
- ``reached_goal``: w_rg = 10 x 1 on the step that reaches the goal;
- ``collision``: w_c = 10 x (-1) on the step that collides (or crashes: height out of 0.2-2.9 m);
- ``progress`` (not in eq. 4.1: navrl's labelled shaping variant, off by default): ``progress_reward``
  x (d_prev - d), the metres come closer this step. A potential difference (Ng et al., 1999), so it
  leaves the optimal policy unchanged and pays ``progress_reward`` x (d_start - d_end) per episode.

Per step the dense terms cost at most 0.004 + 0.004 + 0.0005 pi = 0.0096, i.e. at most 9.6 over a
whole 1,000-step episode, less than the collision penalty: staying aloft always beats crashing, and
reaching the goal (+10, minus ~2-4 for a 4-9 m flight) beats every other ending.

## Starting State
``paper``: start ``start`` = (0, 0, yaw 0), goal ``goal`` = (5, 5), the cube (world id 0); nothing
is drawn. ``randomized``: a world id (its obstacle: side 1-2 m, 1 m from the walls) uniform over
``world.world_count``, then a start uniform ``clearance_m`` (0.8 m) inside the hall and from the
obstacle with yaw uniform, and a goal ``goal_distance_m`` (4-9 m) away, 0.8 m from walls and obstacle;
with probability ``between_fraction`` (0.8) the goal is aimed past the obstacle (the start-goal
segment crosses it), else in a uniform direction (``final_info["blocked"]`` says which). The drone
starts level at rest at 1.8 m. ``reset(options={"world": id, "start": (x, y, yaw), "goal": (x, y)})``
fixes any of them; a start whose disc collides, or a goal off the map or within the drone's radius
of the obstacle, is refused naming its row.

## Episode End
Terminated (outcomes, this priority): ``collision`` (the drone's 0.3 m disc touches the obstacle or
a wall at flight height: the seed's contact sensor), ``off_map`` (a crash: the height leaves
0.2-2.9 m or the state is not finite), ``success`` (d <= ``goal_tolerance_m`` = 0.25 m, the target
sphere). Truncated (``timeout``) after ``max_time_s`` = 16 s (1,000 steps at decimation 4) or the
env's ``max_episode_steps`` (registered 1,000), whichever is first.

## Arguments
``gymnasium.make("navrl/UAVGoalNav-v0", preset="randomized", sensing="O2", ...)``: ``preset``
(:data:`PRESETS`: ``paper``, ``randomized``) sets several fields, then ``sensing`` (:data:`SENSING`:
``O1``, ``O1-full``, ``O2``, ``state``), then every field of :class:`UAVGoalNavConfig` as a keyword
(nested configs as dicts) wins; or ``config=`` a whole one. The defaults are ``paper`` and ``O1``.

## Recipe
World :class:`~navrl.worlds.goal_scenes.GoalSceneWorlds`; robot :class:`~navrl.robots.quadrotor_drone.QuadrotorDrone`
(``actions="continuous"``); sensors :class:`BodyVelocitySensor`, :class:`GoalInBodySensor`,
:class:`~navrl.sensors.camera.DepthCamera`, :class:`SceneSemantics`; monitor :class:`HeadingMonitor`;
spawner :class:`~navrl.worlds.goal_scenes.GoalSceneSpawner`. ``final_info`` metrics: ``world_id``,
``blocked``, ``seconds`` and the five ``return_*``. ``planner_info`` keys: ``pose``, ``goal``, ``roll``,
``pitch``, ``new_episode``, ``observation_fields``, ``goal_tolerance_m`` (core); ``vehicle``
(:class:`~navrl.robots.quadrotor_drone.QuadrotorDroneConfig`), ``primitives`` (0, 3); ``bounds_m``;
privileged (a planner that reads them says so): ``obstacle`` (N, 4), ``obstacle_top_m``, ``world``,
``world_id``, ``heights``, ``labels``, ``cell_m``, ``origin``, ``ceiling_m``, ``flight_height_m``, ``radius_m``.

## Version History
- v0: first version.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Monitor, Recipe, RowSel, Sensor
from navrl.core.config import build, check_choice, check_interval, check_nested, check_range, replace
from navrl.core.geometry import bearing_to
from navrl.core.single import SingleEnv
from navrl.core.terms import RewardTerm, TaskState, TerminationTerm, TermReturns, step_limit
from navrl.robots.quadrotor_drone import QuadrotorDrone, QuadrotorDroneConfig
from navrl.sensors.camera import NO_LABEL, CameraConfig, DepthCamera, SemanticClasses, SemanticView
from navrl.tasks import navigation as nav
from navrl.worlds.floorplan import CEILING, DOOR, FLOOR, SEMANTIC_CLASSES, WALL
from navrl.worlds.goal_scenes import (
    OBSTACLE_CLASS,
    GoalSceneConfig,
    GoalSceneSpawner,
    GoalSceneWorlds,
    box_distance,
    segment_crosses_box,
)

OBSERVATIONS = ("O1", "O2", "state")
SENSING = ("O1", "O1-full", "O2", "state")
"""Observation sets by name (module docstring)."""
_SENSING_FIELDS: dict[str, dict[str, str]] = {
    "O1": {"observations": "O1", "semantics": "filtered"},
    "O1-full": {"observations": "O1", "semantics": "full"},
    "O2": {"observations": "O2"},
    "state": {"observations": "state"},
}
PRESETS: dict[str, dict[str, Any]] = {
    "paper": {"world": {"randomized": False}},
    "randomized": {"world": {"randomized": True}},
}
"""Seed 001's scene (§4.2.1) and its randomized version, as field overrides."""
CLASSES = SemanticClasses(len(SEMANTIC_CLASSES), WALL, FLOOR, CEILING, DOOR)
FILTERED_CHANNELS = (WALL, FLOOR, CEILING, OBSTACLE_CLASS)
"""The classes of the filtered semantic channels: what the scene is made of."""
TERMS = ("close_to_goal", "far_to_goal", "heading", "reached_goal", "collision", "progress")
VELOCITY_BOUND_MPS = 5.0
"""Bound of the observed body velocity [m/s] (commands reach 1.5 m/s)."""


def _continuous() -> QuadrotorDroneConfig:
    return QuadrotorDroneConfig(actions="continuous")


@dataclass(frozen=True)
class UAVGoalNavConfig:
    """Everything that defines ``navrl/UAVGoalNav-v0``; defaults are seed 001's Task 1 with O1 (module docstring)."""

    preset: str | None = None
    """The preset the config was resolved from (:data:`PRESETS`), recorded; the env's constructor applies it."""
    observations: str = "O1"
    """'O1' (state, depth, semantics), 'O2' (state, depth) or 'state' (no camera)."""
    semantics: str = "filtered"
    """'filtered' (wall, floor, ceiling, obstacle) or 'full' (41 classes); observed by 'O1' only."""
    world: GoalSceneConfig = field(default_factory=GoalSceneConfig)
    drone: QuadrotorDroneConfig = field(default_factory=_continuous)
    """The controlled quadrotor: actions must be 'continuous' (decimation 4 = 0.016 s steps by default)."""
    camera: CameraConfig = field(default_factory=CameraConfig)
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Start pose x, y [m], yaw [rad] of the unrandomized scene (seed 001: (0, 0); the seed gives no yaw)."""
    goal: tuple[float, float] = (5.0, 5.0)
    """Goal x, y [m] of the unrandomized scene (seed 001: (5, 5)), on the map and clear of the obstacle."""
    goal_tolerance_m: float = 0.25
    """Success radius [m] (seed 001: the target sphere's 0.25 m), in (0, 2]."""
    goal_distance_m: tuple[float, float] = (4.0, 9.0)
    """Randomized goals lie this far from the start [m], beyond goal_tolerance_m and within the hall's side."""
    between_fraction: float = 0.8
    """Share of randomized candidates aimed so that the obstacle lies between start and goal, in [0, 1]."""
    clearance_m: float = 0.8
    """Randomized starts and goals keep this distance to the walls and the obstacle [m], in [radius, 2]."""
    close_std_m: float = 0.2
    """std of R_cgt = -tanh(d / std) [m] (seed 001: 0.2), > 0."""
    far_std_m: float = 8.0
    """std of R_fgt = -tanh(d / std) [m] (seed 001: 8.0), > 0."""
    close_weight: float = 0.004
    """w_cgt, >= 0."""
    far_weight: float = 0.004
    """w_fgt, >= 0."""
    heading_weight: float = 0.0005
    """|w_ht|: the term is -heading_weight x |heading error| (its weight must be negative), >= 0."""
    goal_reward: float = 10.0
    """w_rg: paid on reaching the goal, >= 0."""
    collision_penalty: float = 10.0
    """w_c: subtracted on a collision or crash, >= 0."""
    progress_reward: float = 0.0
    """Shaping, not in seed 001's eq. 4.1: paid per metre of approach to the goal [1/m], >= 0 (0: off)."""
    max_time_s: float = 16.0
    """Episodes are truncated after this simulated time [s] (seed 001: 16), > 0."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if self.preset is not None:
            check_choice(f"{name}.preset", self.preset, PRESETS)
        check_choice(f"{name}.observations", self.observations, OBSERVATIONS)
        check_choice(f"{name}.semantics", self.semantics, ("filtered", "full"))
        check_nested(self)
        if self.drone.actions != "continuous":
            raise ValueError(
                f"{name}.drone.actions must be 'continuous' (Box(-1, 1, (3,))); got {self.drone.actions!r}"
            )
        w, r = self.world, self.drone.radius_m
        check_range(f"{name}.drone.flight_height_m", self.drone.flight_height_m, 0.0, w.ceiling_m, high_open=True)
        check_range(f"{name}.goal_tolerance_m", self.goal_tolerance_m, 0.0, 2.0, low_open=True)
        check_interval(f"{name}.goal_distance_m", self.goal_distance_m, self.goal_tolerance_m, w.hall_size_m)
        if self.goal_distance_m[0] <= self.goal_tolerance_m:
            raise ValueError(f"{name}.goal_distance_m must start beyond goal_tolerance_m; got {self.goal_distance_m!r}")
        check_range(f"{name}.between_fraction", self.between_fraction, 0.0, 1.0)
        check_range(f"{name}.clearance_m", self.clearance_m, r, 2.0)
        for std in ("close_std_m", "far_std_m"):
            check_range(f"{name}.{std}", getattr(self, std), 0.0, 1000.0, low_open=True)
        for weight in ("close_weight", "far_weight", "heading_weight", "goal_reward", "collision_penalty",
                       "progress_reward"):  # fmt: skip
            check_range(f"{name}.{weight}", getattr(self, weight), 0.0)
        check_range(f"{name}.max_time_s", self.max_time_s, 0.0, 1e6, low_open=True)
        x0, y0, x1, y1 = w.bounds_m
        box = w.obstacle(0)
        for fld, n in (("start", 3), ("goal", 2)):
            v = getattr(self, fld)
            if len(v) != n or not all(isinstance(c, int | float) and math.isfinite(c) for c in v):
                raise ValueError(f"{name}.{fld} must be {n} finite numbers; got {v!r}")
            x, y = v[0], v[1]
            if not (x0 + r <= x <= x1 - r and y0 + r <= y <= y1 - r):
                raise ValueError(
                    f"{name}.{fld} must lie on the map [{x0 + r:g}, {x1 - r:g}] x [{y0 + r:g}, {y1 - r:g}] "
                    f"(the hall shrunk by the drone's radius); got {v!r}"
                )
            if (
                box_distance(np.array(x, np.float64), np.array(y, np.float64), box) < r
                and w.obstacle_top_m >= self.drone.flight_height_m
            ):
                raise ValueError(
                    f"{name}.{fld} {v!r} is within the drone's radius {r} m of the obstacle {box.tolist()}"
                )

    @property
    def step_s(self) -> float:
        """Simulated time of one env step [s]."""
        return self.drone.step_duration_s

    @property
    def sensing(self) -> str:
        """The observation set's name (:data:`SENSING`)."""
        if self.observations != "O1":
            return self.observations
        return "O1" if self.semantics == "filtered" else "O1-full"


def goal_nav_config(
    preset: str | None = None,
    sensing: str | None = None,
    config: UAVGoalNavConfig | dict[str, Any] | None = None,
    **fields: Any,
) -> UAVGoalNavConfig:
    """``config`` (or the defaults), then ``preset``'s fields, then ``sensing``'s, then ``fields``."""
    cfg = build(UAVGoalNavConfig, config)
    preset = fields.pop("preset", None) if preset is None else preset
    if preset is not None:
        check_choice("UAVGoalNavConfig.preset", preset, PRESETS)
        cfg = replace(cfg, **PRESETS[preset], preset=preset)
    if sensing is not None:
        check_choice("UAVGoalNavEnv sensing", sensing, SENSING)
        implied = _SENSING_FIELDS[sensing]
        clash = {k: fields[k] for k, v in implied.items() if k in fields and fields[k] != v}
        if clash:
            raise ValueError(f"sensing {sensing!r} contradicts {clash} given with it")
        fields = {**implied, **fields}
    return replace(cfg, **fields) if fields else cfg


# ---------------------------------------------------------------------- parts of this recipe
class BodyVelocitySensor(Sensor):
    """The quadrotor's measured linear velocity in its body frame [m/s], clipped to +-``VELOCITY_BOUND_MPS``."""

    fields = (("body_velocity", 3),)

    def space(self, env: ComposedEnv) -> tuple[list[float], list[float]]:
        return [-VELOCITY_BOUND_MPS] * 3, [VELOCITY_BOUND_MPS] * 3

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        s = env.robot.flight.state  # type: ignore[attr-defined]
        v = np.einsum("nji,nj->ni", s.R[sel], s.v[sel])
        out[:] = np.clip(v, -VELOCITY_BOUND_MPS, VELOCITY_BOUND_MPS)


class GoalInBodySensor(Sensor):
    """The goal (x, y, flight height) relative to the drone in its body frame ``R^T (g - p)`` [m], and the
    heading error: the angle from the heading to the goal [rad] in [-pi, pi), positive left."""

    fields = (("goal_body", 3), ("heading_error", 1))

    def space(self, env: ComposedEnv) -> tuple[list[float], list[float]]:
        x0, y0, x1, y1 = env.worlds.bounds_m
        reach = math.hypot(x1 - x0, y1 - y0)
        return [-reach, -reach, -reach, -math.pi], [reach, reach, reach, math.pi]

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        s = env.robot.flight.state  # type: ignore[attr-defined]
        x0, y0, x1, y1 = env.worlds.bounds_m
        reach = math.hypot(x1 - x0, y1 - y0)
        p, goal = s.p[sel], env.goal[sel]
        rel = np.stack([goal[:, 0] - p[:, 0], goal[:, 1] - p[:, 1], env.robot.config.flight_height_m - p[:, 2]], 1)
        out[:, :3] = np.clip(np.einsum("nji,nj->ni", s.R[sel], rel), -reach, reach)
        pose = env.pose[sel]
        out[:, 3] = bearing_to(pose[:, 0], pose[:, 1], pose[:, 2], goal[:, 0], goal[:, 1])


class SceneSemantics(SemanticView):
    """The camera's labels one-hot: ``"full"`` (41 classes) or ``"filtered"`` (:data:`FILTERED_CHANNELS`:
    wall, floor, ceiling, obstacle, the scene's four classes; the floor plans' filter keeps doors instead)."""

    def __init__(self, camera: DepthCamera, semantics: str) -> None:
        super().__init__(camera, semantics)
        if semantics == "filtered":
            self.channels = np.array(FILTERED_CHANNELS, np.int64)
            self._channel_of = np.full(NO_LABEL + 1, -1, np.int64)
            self._channel_of[self.channels] = np.arange(len(self.channels))


class HeadingMonitor(Monitor):
    """Per step |heading error| (``abs_error``) for the heading term; per episode whether the start-goal
    segment crosses the obstacle (``blocked``)."""

    def __init__(self) -> None:
        self.abs_error = np.zeros(0)
        self.blocked = np.zeros(0, np.bool_)

    def bind(self, env: ComposedEnv) -> None:
        self.abs_error = np.zeros(env.num_envs)
        self.blocked = np.zeros(env.num_envs, np.bool_)

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        box = env.worlds.obstacle(env)[rows]  # type: ignore[attr-defined]
        self.blocked[rows] = segment_crosses_box(env.pose[rows, :2], env.goal[rows], box)

    def update(self, env: ComposedEnv, state: TaskState) -> None:
        p, g = env.pose, env.goal
        self.abs_error = np.abs(bearing_to(p[:, 0], p[:, 1], p[:, 2], g[:, 0], g[:, 1]))


def goal_tanh(state: TaskState, std: float) -> NDArray[np.float64]:
    """Seed 001's R_cgt / R_fgt: ``-tanh(d / std)``."""
    return -np.tanh(state.distance / std)


def heading_error(state: TaskState, monitor: HeadingMonitor) -> NDArray[np.float64]:
    """Seed 001's R_ht: ``|heading error|`` [rad] (weight it negative)."""
    return monitor.abs_error.copy()


def reached(state: TaskState) -> NDArray[np.float64]:
    """Seed 001's R_rg: 1 on the step that ends in ``success``."""
    return state.ended_as("success").astype(np.float64)


def crashed(state: TaskState) -> NDArray[np.float64]:
    """Seed 001's R_c: -1 on the step that ends in ``collision`` or ``off_map`` (a crash)."""
    return -(state.ended_as("collision") | state.ended_as("off_map")).astype(np.float64)


def recipe(c: UAVGoalNavConfig) -> Recipe:
    """The parts of ``navrl/UAVGoalNav-v0``."""
    d = c.drone
    camera = [DepthCamera(c.camera, CLASSES)] if c.observations != "state" else []
    semantics = [SceneSemantics(camera[0], c.semantics)] if c.observations == "O1" else []
    heading = HeadingMonitor()
    tol = {"goal_tolerance": c.goal_tolerance_m}
    return Recipe(
        worlds=GoalSceneWorlds(c.world, flight_height_m=d.flight_height_m, radius_m=d.radius_m),
        robot=QuadrotorDrone(d),
        sensors=[BodyVelocitySensor(), GoalInBodySensor(), *camera, *semantics],
        rewards=[
            RewardTerm("close_to_goal", goal_tanh, c.close_weight, {"std": c.close_std_m}),
            RewardTerm("far_to_goal", goal_tanh, c.far_weight, {"std": c.far_std_m}),
            RewardTerm("heading", heading_error, -c.heading_weight, {"monitor": heading}),
            RewardTerm("reached_goal", reached, c.goal_reward),
            RewardTerm("collision", crashed, c.collision_penalty),
            RewardTerm("progress", nav.approach, c.progress_reward),
        ],
        terminations=[
            TerminationTerm("collision", nav.collided),
            TerminationTerm("off_map", nav.off_map),
            TerminationTerm("success", nav.reached_safely, tol),
        ],
        spawner=GoalSceneSpawner(
            c.world.randomized, c.start, c.goal, c.clearance_m, c.goal_distance_m, c.between_fraction
        ),
        monitors=[heading],
        goal_tolerance_m=c.goal_tolerance_m,
    )


class UAVGoalNavEnv(ComposedEnv):
    """Batched ``navrl/UAVGoalNav-v0`` (see the module docstring, which is its spec)."""

    metric_names = ("world_id", "blocked", "seconds", *TermReturns.names(TERMS))

    def __init__(
        self,
        num_envs: int = 1,
        *,
        preset: str | None = None,
        sensing: str | None = None,
        config: UAVGoalNavConfig | dict[str, Any] | None = None,
        max_episode_steps: int = 1000,
        render_mode: str | None = None,
        **fields: Any,
    ) -> None:
        cfg = goal_nav_config(preset, sensing, config, **fields)
        limit = step_limit(max_episode_steps, cfg.max_time_s, cfg.step_s)
        super().__init__(num_envs, cfg, recipe(cfg), limit, render_mode)
        self.heading: HeadingMonitor = self.recipe.monitors[0]  # type: ignore[assignment]
        self.term_returns = TermReturns(self.num_envs, TERMS)

    @property
    def obstacle(self) -> NDArray[np.float64]:
        """(N, 4) x0, y0, x1, y1 [m] of every row's obstacle."""
        return self.worlds.obstacle(self)  # type: ignore[attr-defined]

    @property
    def returns(self) -> NDArray[np.float64]:
        """(N, T) this episode's sums of the reward terms, in :data:`TERMS` order."""
        return self.term_returns.sums

    def _begin_episodes(self, rows: NDArray[np.int64]) -> None:
        self.term_returns.begin(rows)

    def _end_step(self, state: TaskState, terminated: NDArray[np.bool_]) -> None:
        self.term_returns.add(self.reward_terms)

    def episode_metrics(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        return {
            "world_id": np.array([self.worlds.world_id(self, int(i)) for i in rows], np.int64),
            "blocked": self.heading.blocked[rows].copy(),
            "seconds": self.elapsed[rows] * self.config.step_s,
            **self.term_returns.metrics(rows),
        }

    def _step_info(self, row: int) -> dict[str, Any]:
        return {
            **super()._step_info(row),
            "velocity": self.state.velocity[row].copy(),
            "height": float(self.height[row]),
        }

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        """Top view of the row's hall (+y up, 4 px per cell): floor white, obstacle grey, goal sphere red,
        trail grey, drone black with its heading red, the camera's rays (middle image row) orange."""
        c = self.config.world
        px = 4
        heights = self.worlds.stack.heights[self.world[row]]  # type: ignore[attr-defined]
        grey = np.where(heights >= self.config.drone.flight_height_m, 120, 255).astype(np.uint8)
        img = np.repeat(grey[..., None], 3, axis=-1).repeat(px, 0).repeat(px, 1)
        x0, y0 = c.origin_m
        scale = px / c.cell_m
        h, w = img.shape[:2]

        def dot(x: float, y: float, r_px: int, color: tuple[int, int, int]) -> None:
            iy, ix = int((y - y0) * scale), int((x - x0) * scale)
            img[max(0, iy - r_px) : max(0, iy + r_px + 1), max(0, ix - r_px) : max(0, ix + r_px + 1)] = color

        from navrl.viz.sensing import RAY, draw_segments, sensed

        rays = (sensed(self, row).rays - np.array([x0, y0])) * scale  # camera rays, (K, 2, 2) px as (col, row)
        draw_segments(img, rays[:, 0, ::-1], rays[:, 1, ::-1], RAY)
        gx, gy = self.goal[row]
        dot(float(gx), float(gy), round(self.config.goal_tolerance_m * scale), (220, 40, 40))
        for x, y in self.trail(row):
            dot(float(x), float(y), 0, (150, 150, 150))
        x, y, yaw = self.pose[row]
        for r in np.linspace(0.0, 0.6, 12):
            dot(float(x + r * math.cos(yaw)), float(y + r * math.sin(yaw)), 0, (220, 30, 30))
        dot(float(x), float(y), 2, (0, 0, 0))
        img = img[:h, :w]
        return np.ascontiguousarray(img[::-1])


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(UAVGoalNavEnv(num_envs=1, **kwargs))


__all__ = [
    "PRESETS",
    "SENSING",
    "TERMS",
    "UAVGoalNavConfig",
    "UAVGoalNavEnv",
    "goal_nav_config",
    "make_single",
]
