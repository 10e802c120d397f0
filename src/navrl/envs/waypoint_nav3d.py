"""``navrl/WaypointNav3D-v0``: a drone flies to 2D waypoints from a depth camera and says when it is there (seed 004).

Seed 004's local navigation (§3.3, Table 3.1; constants from the authors' code): a kinematic drone in
a 2.5D indoor world flies to a waypoint given as a horizontal distance and bearing, and must
*terminate* at it, or terminate anywhere when the waypoint is invalid (inside an obstacle, beyond a
wall). A termination draws the next waypoint; a collision ends the episode.

## Action Space
``Discrete(6)`` in the code's order (:mod:`navrl.robots.waypoint_drone`): 0 terminate, 1 forward
0.25 m, 2 rotate 10 deg left, 3 rotate 10 deg right, 4 ascend 0.25 m, 5 descend 0.25 m.

## Observation Space
``Dict``:

- ``depth``: ``Box(0, 1, (1, 64, 64), float32)``: the level pinhole camera of :mod:`navrl.sensors.camera`
  at the drone (90 deg horizontal and vertical FOV, 64 x 64, the code's), distance to the image plane
  capped at ``max_depth_m`` = 10 m and divided by it (1 = no return within 10 m);
- ``goal``: ``Box([0, -1, -1], [1, 1, 1], (3,), float32)``: ``(min(d, 10) / 10, sin theta, cos theta)``,
  d the horizontal distance to the waypoint [m], theta its bearing from the heading (positive left);
- ``rgb`` (only with ``rgb`` set, an :class:`~navrl.sensors.rgb_camera.RGBCameraConfig`): ``Box(0, 255, (3, H,
  W), uint8)``, the RGB camera of :mod:`navrl.sensors.rgb_camera` at the drone (the office's worlds with
  their monitors), for seed 004's object search.

## Rewards
Table 3.1 as terms (``info["reward_terms"]``; per-episode sums ``return_<term>`` in ``final_info``):
``correct_termination`` +5, ``false_termination`` -2, ``collision`` -5, ``progress`` +0.1 / -0.1 for a
translation (forward, ascend, descend) that changes d by more than 0.005 m towards / away (the code's
threshold), ``manoeuvre`` -0.05 for a rotation, ascend or descend. Terminating on an invalid waypoint
is correct wherever the drone is (the code's).

## Starting State
A world id uniform over ``world.worlds`` of ``world.family``: ``office`` (default; seed 004's Viktoria room,
:func:`~navrl.worlds.waypoint_scenes.viktoria_office`, world id k = variant ``world.seed + k``; training
flies variants 0-63, the sets other ones), ``maze`` (:func:`~navrl.worlds.waypoint_scenes.generate_maze`) or
``floorplan`` (seed 001's generated office plans). The start is the centre of a voxel of the world's
largest free region at the family's start height (``start_height_m``: office 1.125 m, under the monitors'
1.2 m tops and over desks and chairs; maze 1.125 m; floorplan 1.625 m), yaw uniform; then the first
waypoint (:mod:`navrl.tasks.waypoints`: invalid with probability ``invalid_prob`` = 0.1, else valid;
validity is decided by the voxel rule there, also for given waypoints).
``reset(options={"world": id, "start": (x, y, yaw), "goal": (x, y)})`` fixes any of them (a start whose body
collides at the start height is refused naming its row; a non-finite goal is refused by the core naming
the option ``goal``).

## Episode End
Terminated (outcomes, this priority): ``collision`` (the body cylinder, radius 0.25 m, half height 0.1 m,
touches an occupied cell, the floor or the ceiling: :mod:`navrl.worlds.flight_worlds`), and with
``waypoints_per_episode`` K > 0 at the K-th termination ``success`` (a correct one) or
``false_termination``; ``off_map`` (never: plans are sealed). Truncated (``timeout``) after 512 steps
(the code's; registered ``max_episode_steps``). K = 0 (default, the seed's) never ends an episode by a
termination; the test sets use K = 1: a case is one waypoint. ``is_success``: outcome ``success``.

## Arguments
``gymnasium.make("navrl/WaypointNav3D-v0", sensing="depth", ...)``: every field of :class:`WaypointNav3DConfig`
as a keyword (nested configs as dicts), or ``config=`` a whole one. ``sensing``: ``"depth"`` (the only
observation set). Bad input raises ``ValueError`` naming the field: ``invalid_prob`` outside [0, 1],
``reach_radius_m`` <= 0, a non-finite waypoint (the reset option ``goal``).

## Recipe
World :class:`~navrl.worlds.flight_worlds.FlightWorlds`; robot :class:`~navrl.robots.waypoint_drone.WaypointDrone`;
sensors :class:`ScaledDepth` (a :class:`~navrl.sensors.camera.DepthCamera`), :class:`WaypointSensor` (and
:class:`~navrl.sensors.rgb_camera.RGBCamera` with ``rgb``); monitor and
spawner :class:`~navrl.tasks.waypoints.WaypointTracker`, :class:`~navrl.tasks.waypoints.WaypointSpawner`.
``final_info`` metrics (:attr:`WaypointNav3DEnv.metric_names`): the counts of
:data:`navrl.tasks.waypoints.METRICS` (``waypoints``, ``valid_waypoints``, ``invalid_waypoints``,
``correct_valid``, ``correct_invalid``, ``false_terminations``, ``collisions``, ``reached_steps``, ``valid``),
``world_id`` and the five ``return_*``; :func:`~navrl.tasks.waypoints.per_100_waypoints` pools them into
seed 004's figures (correct terminations on valid / invalid waypoints [%], false terminations and
collisions per 100 waypoints, steps per reached waypoint). ``planner_info`` keys: ``pose``, ``goal``,
``roll``, ``pitch``, ``new_episode``, ``observation_fields``, ``goal_tolerance_m`` (core; the reach radius);
``vehicle`` (:class:`~navrl.robots.waypoint_drone.WaypointDroneConfig`), ``z``; ``bounds_m``; privileged (a
planner that reads them says so): ``world``, ``world_id``, ``heights``, ``labels``, ``cell_m``, ``origin``,
``ceiling_m``, ``voxels``, ``radius_m``, ``half_height_m``, ``waypoint_valid``.

## Version History
- v0: first version.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Recipe, RowSel, Sensor
from navrl.core.config import build, check_choice, check_nested, check_range, replace
from navrl.core.geometry import bearing_to
from navrl.core.single import SingleEnv
from navrl.core.terms import RewardTerm, TaskState, TerminationTerm, TermReturns
from navrl.robots.waypoint_drone import WaypointDrone, WaypointDroneConfig
from navrl.sensors.camera import CameraConfig, DepthCamera, SemanticClasses
from navrl.sensors.rgb_camera import RGBCamera, RGBCameraConfig, check_rgb_camera
from navrl.tasks import navigation as nav
from navrl.tasks import waypoints as wp
from navrl.worlds.flight_worlds import FlightWorlds
from navrl.worlds.floorplan import CEILING, DOOR, FLOOR, SEMANTIC_CLASSES, WALL, FloorPlan
from navrl.worlds.floorplan_scenes import FloorPlanConfig, generate_floorplan
from navrl.worlds.office_monitors import Monitors, office_monitors
from navrl.worlds.waypoint_scenes import MazeConfig, generate_maze, viktoria_office

SENSING = ("depth",)
FAMILIES = ("floorplan", "office", "maze")
TERMS = ("correct_termination", "false_termination", "collision", "progress", "manoeuvre")
CLASSES = SemanticClasses(len(SEMANTIC_CLASSES), WALL, FLOOR, CEILING, DOOR)
START_HEIGHTS = {"office": 1.1, "maze": 1.0, "floorplan": 1.6}
"""Start height of each world family [m] (``start_height_m`` None)."""
MAX_EPISODE_STEPS = 512
"""The code's episode length."""


def _seed004_camera() -> CameraConfig:
    return CameraConfig(height=64, width=64, hfov_deg=90.0, max_range_m=10.0)


@dataclass(frozen=True)
class WaypointWorldConfig:
    """Which worlds episodes fly in."""

    family: str = "office"
    """'office' (seed 004's Viktoria room, :func:`~navrl.worlds.waypoint_scenes.viktoria_office`: world id k is
    variant ``seed + k``), 'maze' (:func:`~navrl.worlds.waypoint_scenes.generate_maze` of ``MazeConfig(seed=seed)``,
    maze k) or 'floorplan' (seed 001's generated office plans, ``floorplan``)."""
    worlds: int = 64
    """World ids new episodes draw from, [0, worlds); >= 1."""
    floorplan: FloorPlanConfig = field(default_factory=lambda: FloorPlanConfig(family="mixed", max_size_m=20.0))
    """The generated plans of family 'floorplan' (its seed is the world seed)."""
    seed: int = 0
    """World seed of the 'office' (variant = seed + world id; variant 0 is the fixed layout) and 'maze' families,
    >= 0."""
    pool_size: int = 64
    """Worlds held at once, >= 1 (at least the distinct worlds a batch flies in at once)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.family", self.family, FAMILIES)
        check_nested(self)
        for fname in ("worlds", "pool_size", "seed"):
            v = getattr(self, fname)
            if not isinstance(v, int) or isinstance(v, bool) or v < (0 if fname == "seed" else 1):
                raise ValueError(f"{name}.{fname} must be an integer >= {0 if fname == 'seed' else 1}; got {v!r}")


def _plan(family: str, floorplan: FloorPlanConfig, seed: int, world_id: int) -> FloorPlan:
    if family == "floorplan":
        return generate_floorplan(floorplan, world_id)
    if family == "office":
        return viktoria_office(seed + world_id)
    return generate_maze(MazeConfig(seed=seed), world_id)


@dataclass(frozen=True)
class WaypointNav3DConfig:
    """Everything that defines ``navrl/WaypointNav3D-v0``; defaults are seed 004's (module docstring)."""

    world: WaypointWorldConfig = field(default_factory=WaypointWorldConfig)
    drone: WaypointDroneConfig = field(default_factory=WaypointDroneConfig)
    camera: CameraConfig = field(default_factory=_seed004_camera)
    """The depth camera (the code's: 64 x 64, 90 deg, 10 m); depth is observed divided by ``max_range_m``."""
    rgb: RGBCameraConfig | None = None
    """An RGB camera (:class:`~navrl.sensors.rgb_camera.RGBCamera`) observed as Dict entry ``rgb``, ``Box(0, 255,
    (3, H, W), uint8)``, at the drone's pose; the office family's worlds show their monitors
    (:func:`~navrl.worlds.office_monitors.office_monitors` of the variant). None (default): no RGB image."""
    invalid_prob: float = 0.1
    """Share of invalid waypoints drawn, in [0, 1] (seed 004: 10 %)."""
    reach_radius_m: float = 0.5
    """A valid waypoint is reached when d < this [m], in (0, 5] (the code's 0.5)."""
    start_height_m: float | None = None
    """Start height [m], rounded to the nearest voxel level, within the ceiling; None: the family's
    (:data:`START_HEIGHTS`: office 1.1 m -> 1.125 m, under the monitors' 1.2 m tops and over the desks and
    chairs; maze 1.0 m, the code's flight level -> 1.125 m; floorplan 1.6 m -> 1.625 m)."""
    voxel_m: float = 0.25
    """Voxel edge of the validity rule and the privileged planner [m] (one move), in [0.01, 1]."""
    waypoints_per_episode: int = 0
    """K > 0: the K-th termination ends the episode (the test sets: 1); 0: only collisions and the time limit."""
    correct_reward: float = 5.0
    false_penalty: float = 2.0
    collision_penalty: float = 5.0
    progress_reward: float = 0.1
    progress_threshold_m: float = 0.005
    """|delta d| a translation must exceed to count as progress [m] (the code's 0.005), >= 0."""
    manoeuvre_penalty: float = 0.05

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_nested(self)
        check_rgb_camera(f"{name}.rgb", self.rgb)
        check_range(f"{name}.invalid_prob", self.invalid_prob, 0.0, 1.0)
        check_range(f"{name}.reach_radius_m", self.reach_radius_m, 0.0, 5.0, low_open=True)
        check_range(f"{name}.voxel_m", self.voxel_m, 0.01, 1.0)  # 5e-324: an OverflowError
        if self.start_height_m is not None:
            check_range(f"{name}.start_height_m", self.start_height_m, 0.0, 100.0, low_open=True)
        k = self.waypoints_per_episode
        if not isinstance(k, int) or isinstance(k, bool) or k < 0:
            raise ValueError(f"{name}.waypoints_per_episode must be an integer >= 0; got {k!r}")
        for weight in ("correct_reward", "false_penalty", "collision_penalty", "progress_reward",
                       "progress_threshold_m", "manoeuvre_penalty"):  # fmt: skip
            check_range(f"{name}.{weight}", getattr(self, weight), 0.0)

    @property
    def start_z_m(self) -> float:
        """The start height on the voxel levels ((k + 1/2) voxel_m)."""
        v = self.voxel_m
        h = START_HEIGHTS[self.world.family] if self.start_height_m is None else self.start_height_m
        return (max(round(h / v - 0.5), 0) + 0.5) * v

    @property
    def sensing(self) -> str:
        return "depth"


# ---------------------------------------------------------------------- sensors of this recipe
class ScaledDepth(DepthCamera):
    """The depth camera's image divided by its range: ``Box(0, 1, (1, H, W), float32)``.

    After a step it renders only the rows whose pose or height changed (a terminate does not move the
    drone): the same pose in the same world gives the same image, and new episodes render on reset."""

    def update(self, env: ComposedEnv) -> None:
        st = env.state
        moved = (st.pose != self.pose[:, :3]).any(axis=1) | (st.z != self.pose[:, 3])
        self.render(env, np.flatnonzero(moved))

    def space(self, env: ComposedEnv) -> gym.spaces.Box:
        c = self.config
        return gym.spaces.Box(0.0, 1.0, (1, c.height, c.width), np.float32)

    def read(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.float32]:
        d = self.depth if rows is None else self.depth[rows]
        return np.multiply(d[:, None], np.float32(1.0 / self.config.max_range_m), dtype=np.float32)  # one pass


class WaypointSensor(Sensor):
    """Dict entry ``goal``: ``(min(d, cap) / cap, sin theta, cos theta)`` of the waypoint (module docstring)."""

    key = "goal"

    def __init__(self, cap_m: float) -> None:
        self.cap_m = cap_m

    def space(self, env: ComposedEnv) -> gym.spaces.Box:
        return gym.spaces.Box(np.array([0, -1, -1], np.float32), np.ones(3, np.float32), dtype=np.float32)

    def read(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.float32]:
        sel: RowSel = slice(None) if rows is None else rows
        p, g = env.pose[sel], env.goal[sel]
        theta = bearing_to(p[:, 0], p[:, 1], p[:, 2], g[:, 0], g[:, 1])
        d = np.minimum(np.hypot(g[:, 0] - p[:, 0], g[:, 1] - p[:, 1]), self.cap_m) / self.cap_m
        return np.stack([d, np.sin(theta), np.cos(theta)], axis=1).astype(np.float32)


def _office_monitors(seed: int, world_id: int) -> Monitors:
    return office_monitors(seed + world_id)


def _rgb(c: WaypointNav3DConfig) -> list[RGBCamera]:
    """The optional RGB camera (``c.rgb``); the office's worlds show their monitors."""
    if c.rgb is None:
        return []
    return [RGBCamera(c.rgb, partial(_office_monitors, c.world.seed) if c.world.family == "office" else None)]


def recipe(c: WaypointNav3DConfig) -> Recipe:
    """The parts of ``navrl/WaypointNav3D-v0``."""
    w, d = c.world, c.drone
    min_side = w.floorplan.max_cells if w.family == "floorplan" else 0
    worlds = FlightWorlds(
        partial(_plan, w.family, w.floorplan, w.seed), w.worlds, min_shape=(min_side, min_side),
        radius_m=d.radius_m, half_height_m=d.half_height_m, voxel_m=c.voxel_m, pool_size=w.pool_size,
    )  # fmt: skip
    check_range("WaypointNav3DConfig.start_height_m", c.start_z_m, d.half_height_m, worlds.ceiling_m - d.half_height_m,
                low_open=True, high_open=True)  # fmt: skip
    tracker = wp.WaypointTracker(c.invalid_prob, c.reach_radius_m, c.start_z_m, c.waypoints_per_episode)
    robot = WaypointDrone(d, c.start_z_m)
    actions = {"actions": robot}
    return Recipe(
        worlds=worlds,
        robot=robot,
        sensors=[ScaledDepth(c.camera, CLASSES), WaypointSensor(c.camera.max_range_m), *_rgb(c)],
        rewards=[
            RewardTerm("correct_termination", wp.correct_termination, c.correct_reward, {"tracker": tracker}),
            RewardTerm("false_termination", wp.false_termination, -c.false_penalty, {"tracker": tracker}),
            RewardTerm("collision", wp.collision, -c.collision_penalty),
            RewardTerm("progress", wp.progress, c.progress_reward, {**actions, "threshold_m": c.progress_threshold_m}),
            RewardTerm("manoeuvre", wp.manoeuvre, -c.manoeuvre_penalty, actions),
        ],
        terminations=[
            TerminationTerm("collision", nav.collided),
            TerminationTerm("success", wp.terminated_correctly, {"tracker": tracker}),
            TerminationTerm("false_termination", wp.terminated_falsely, {"tracker": tracker}),
            TerminationTerm("off_map", nav.off_map),
        ],
        spawner=wp.WaypointSpawner(tracker),
        monitors=[tracker],
        goal_tolerance_m=c.reach_radius_m,
    )


class WaypointNav3DEnv(ComposedEnv):
    """Batched ``navrl/WaypointNav3D-v0`` (see the module docstring, which is its spec)."""

    metric_names = (*wp.METRICS, "world_id", *TermReturns.names(TERMS))

    def __init__(
        self,
        num_envs: int = 1,
        *,
        sensing: str | None = None,
        config: WaypointNav3DConfig | dict[str, Any] | None = None,
        max_episode_steps: int = MAX_EPISODE_STEPS,
        render_mode: str | None = None,
        **fields: Any,
    ) -> None:
        if sensing is not None:
            check_choice("WaypointNav3DEnv sensing", sensing, SENSING)
        cfg = build(WaypointNav3DConfig, config)
        cfg = replace(cfg, **fields) if fields else cfg
        super().__init__(num_envs, cfg, recipe(cfg), max_episode_steps, render_mode)
        self.tracker: wp.WaypointTracker = self.recipe.monitors[0]  # type: ignore[assignment]
        self.term_returns = TermReturns(self.num_envs, TERMS)

    def _begin_episodes(self, rows: NDArray[np.int64]) -> None:
        self.term_returns.begin(rows)

    def _end_step(self, state: TaskState, terminated: NDArray[np.bool_]) -> None:
        self.term_returns.add(self.reward_terms)
        for i in np.flatnonzero(self.tracker.correct | self.tracker.false).tolist():
            if not terminated[i] and not (state.last_step is not None and state.last_step[i]):
                self.tracker.draw(self, i)  # a termination draws the next waypoint (seed 004)

    def episode_metrics(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        collided = self.outcome[rows] == self.outcome_names.index("collision")
        return {
            **self.tracker.metrics(rows, collided),
            "world_id": np.array([self.worlds.world_id(self, int(i)) for i in rows], np.int64),
            **self.term_returns.metrics(rows),
        }

    def planner_info(self) -> dict[str, Any]:
        return {**super().planner_info(), "waypoint_valid": self.tracker.valid}

    def _step_info(self, row: int) -> dict[str, Any]:
        return {**super()._step_info(row), "height": float(self.height[row]), "valid": bool(self.tracker.valid[row])}

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        """Top view of the row's plan (+y up, 4 px per 0.1 m): white floor, grey by height, the waypoint green
        (valid) or red (invalid), the trail grey, the drone black with its heading red, the camera's rays
        (middle image row) orange."""
        worlds: FlightWorlds = self.worlds  # type: ignore[assignment]
        h = worlds.stack.heights[self.world[row]][::2, ::2]
        grey = (255 - 150 * np.clip(h / worlds.ceiling_m, 0, 1)).astype(np.uint8)
        img = np.repeat(grey[..., None], 3, axis=-1).repeat(4, 0).repeat(4, 1)
        x0, y0 = worlds.origin_m
        scale = 4 / (2 * worlds.cell_m)

        def dot(x: float, y: float, r: int, color: tuple[int, int, int]) -> None:
            iy, ix = int((y - y0) * scale), int((x - x0) * scale)
            img[max(0, iy - r) : max(0, iy + r + 1), max(0, ix - r) : max(0, ix + r + 1)] = color

        from navrl.viz.sensing import RAY, draw_segments, sensed

        rays = (sensed(self, row).rays - np.array([x0, y0])) * scale  # camera rays, (K, 2, 2) px as (col, row)
        draw_segments(img, rays[:, 0, ::-1], rays[:, 1, ::-1], RAY)
        gx, gy = self.goal[row]
        dot(float(gx), float(gy), 3, (40, 180, 40) if self.tracker.valid[row] else (220, 40, 40))
        for x, y in self.trail(row):
            dot(float(x), float(y), 0, (150, 150, 150))
        x, y, yaw = self.pose[row]
        for r in np.linspace(0.0, 0.6, 12):
            dot(float(x + r * math.cos(yaw)), float(y + r * math.sin(yaw)), 0, (220, 30, 30))
        dot(float(x), float(y), 2, (0, 0, 0))
        return np.ascontiguousarray(img[::-1])


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(WaypointNav3DEnv(num_envs=1, **kwargs))


__all__ = ["SENSING", "TERMS", "WaypointNav3DConfig", "WaypointNav3DEnv", "WaypointWorldConfig", "make_single"]
