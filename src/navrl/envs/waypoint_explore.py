"""``navrl/WaypointExplore-v0``: a global planner picks waypoints a navigator flies, to map a world (seed 004 §3.5).

Seed 004 splits UAV exploration in two: a global planner reads (a crop of) the drone's 3D voxel map
and gives the next waypoint as an offset (dx, dy); a local navigator flies there while the map is
updated. This env is the global planner's: one step is one waypoint. Worlds are seed 004's toy mazes
(Fig. 3.6: the code's nine 61 x 61 m layouts with 1 m cells, training layouts 1-6 and validation
layouts 7-9, plus seeded generated mazes) or its *Viktoria* office room
(:mod:`navrl.worlds.waypoint_scenes`); the map is :class:`~navrl.mapping.voxel3d.VoxelMap3D` with the
code's settings (mazes: 1 m voxels, one flight layer, 8 m vision; office: 0.7 x 0.7 x 0.35 m, 3 m,
detection thresholds 2), with exact visibility (view pyramid, range, occlusion by occupied voxels).

## Action Space
``Box(-max_offset_m, max_offset_m, (2,), float32)``: the waypoint offset (dx, dy) [m] in the world
frame from the drone's position. The seed's is unbounded; here it is a box of ``max_offset_m`` = 10 m
(actions outside it raise ``ValueError``; SB3 agents clip to it, the planners do too).

## Observation Space
``Dict(map=Box(0, 1, (3 * L, C, C), uint8))``: the one-hot crop of the drone's own voxel map around its
voxel, north up (row 0 is +y), channels visible (seen), visited, occupied for each of L layers (0 the
lowest); a voxel in none of them (unknown) is all-zero. Mazes: L = 1 (the flight layer), C = 25 (the
code's 24 x 24 x 1, made odd so the drone sits in the middle); office: L = 3, C = 33 (code: 32 x 32 x 3).
``sensing="crop"`` names it (the only observation; any other value raises ``ValueError``).
With ``rgb`` set (an :class:`~navrl.sensors.rgb_camera.RGBCameraConfig`) the Dict also holds ``rgb``:
``Box(0, 255, (3, H, W), uint8)``, the drone's RGB camera where the leg ended, along its heading (the office's
monitors shown; seed 004's object search reads it).

## Navigator
``navigator="naive"`` (the seed code's): a straight line in 0.1 m steps, ``floor(|d| / 0.1)`` of them;
the first step whose position the drone's disc (``radius_m``: mazes 0, a point as in the code; office
0.25 m) cannot occupy at flight height is not taken, the drone stops before it and the waypoint is a
collision. The drone faces along the leg. The map is updated at every navigation step
(:class:`~navrl.tasks.waypoint_exploration.WaypointVoxelMap`): the drone's voxel is visited, then the
view is integrated. Obstacles enter the map from the ground truth (the seed's toy maps: "obstacle
information about the immediate surrounding of the UAV, as it moved around, was provided directly"):
``obstacles="near"`` gives the true occupied voxels within the vision range (+ a voxel diagonal) of each
leg before it is flown, ``"all"`` every one at reset (the code's ``reset``). The seed's office runs
detected obstacles from depth (§3.6); with the naive navigator that would cost a depth image per 0.1 m
and is not done here. ``navigator="policy"`` (a trained ``navrl/WaypointNav3D-v0`` agent, at most
``policy_max_steps`` = 100 actions per waypoint, code) is declared but needs an agent: until one is given
(``policy_agent``) it raises ``ValueError``.

## Rewards
Terms (``info["reward_terms"]``, per-episode sums ``return_explore`` / ``return_collision`` in
``final_info``): ``explore`` = newly seen voxels / vision-volume cells / navigation steps (§3.5.1; the
vision-volume cells are the code's ``pi (vision_range / cell)^2``: 201 in the mazes, 57.7 in the
office); a leg of no step pays 0. ``reward="seed-code"`` multiplies it by 25 and by the code's length
shaping (s / 10)^4 for s < 10 navigation steps, (s / 10)^(1/4) above. ``collision``: -10 (replacing
``explore``) when the leg stopped before a collision.

## Starting State
A world drawn uniformly from ``world`` (ids: toy layouts, then generated mazes; or office variants); a
toy layout starts at one of the code's start points (``open``: uniform over [5, 55]^2), other worlds
uniformly where a disc of ``world.start_clearance_m`` is clear; heading uniform; height
``flight_height_m`` (mazes 1 m, the code's flight level; office 1.5 m, above the furniture).
``reset(options={"world": id, "start": (x, y, yaw)})`` fixes either (a colliding start is refused).

## Episode End
Terminated: ``collision`` (the leg stopped before a collision), ``success`` (``solved_cells`` voxels
seen: the code's 3,000 in the mazes; 0 disables it, the office default). Truncated after
``max_episode_steps`` = 128 waypoints (code).

## Arguments
``gymnasium.make("navrl/WaypointExplore-v0", preset="toys-val", ...)``: ``sensing`` (``"crop"``, the only
one), ``preset`` (:data:`PRESETS`:
``toys`` (training layouts), ``toys-val``, ``generated`` (1,000 generated mazes), ``office``,
``office-variants``), then every field of :class:`WaypointExploreConfig` as a keyword (nested configs as
dicts), or ``config=`` a whole one.

## Recipe
World :class:`~navrl.tasks.waypoint_exploration.WaypointWorlds`; robot
:class:`~navrl.tasks.waypoint_exploration.NaiveNavigator`; sensor
:class:`~navrl.sensors.map_view.MapCropSensor`; map
:class:`~navrl.tasks.waypoint_exploration.WaypointVoxelMap` (``voxel_map``); monitor
:class:`~navrl.tasks.waypoint_exploration.LegMonitor`; terms :mod:`navrl.tasks.waypoint_exploration`.
``final_info`` metrics (:attr:`WaypointExploreEnv.metric_names`): ``explored_cells`` (voxels seen),
``waypoints``, ``nav_steps`` (navigation steps flown), ``world_id``, ``return_explore``,
``return_collision``. ``planner_info`` keys: ``pose``, ``goal``, ``roll``, ``pitch``, ``new_episode``,
``observation_fields``, ``goal_tolerance_m`` (core); ``max_offset_m``, ``flight_z_m``, ``radius_m``; the
drone's own map ``voxel_map_cells`` (N, Z, Y, X) detection counters, ``voxel_map_thresholds``,
``voxel_map_origin_m``, ``voxel_map_cell_m``; ``bounds_m``; privileged (a planner that reads them says
so): ``waypoint_blocked(offsets) -> (N,)`` (the navigator would stop before the waypoint), ``world``,
``blocked``, ``cell_m``, ``origin``.

## Version History
- v0: first version.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Recipe
from navrl.core.config import build, check_choice, check_nested, check_range, replace
from navrl.core.single import SingleEnv
from navrl.core.terms import RewardTerm, TaskState, TerminationTerm, TermReturns
from navrl.mapping.voxel3d import VoxelMapConfig
from navrl.sensors.map_view import MapCropSensor
from navrl.sensors.rgb_camera import RGBCamera, RGBCameraConfig, check_rgb_camera
from navrl.tasks import waypoint_exploration as wx
from navrl.worlds.office_monitors import Monitors, office_monitors
from navrl.worlds.waypoint_scenes import MAZE_FLIGHT_HEIGHT_M, TOY_MAZES_VAL

NAVIGATORS = ("naive", "policy")
SENSING = ("crop",)
"""Observation modes: ``"crop"``, the map crop (the only one; accepted so ``make_vec(..., sensing=...)`` works
as for the other envs)."""
TERMS = ("explore", "collision")
CROP_STATES = ("visible", "visited", "occupied")
PRESETS: dict[str, dict[str, Any]] = {
    "toys": {},
    "toys-val": {"world": {"toy_mazes": TOY_MAZES_VAL}},
    "generated": {"world": {"toy_mazes": (), "generated_mazes": 1000}},
    "office": {"world": {"family": "office"}},
    "office-variants": {"world": {"family": "office", "office_variants": tuple(range(1, 21))}},
}
"""Set-ups as field overrides: the code's training layouts, its validation layouts, generated mazes, the office."""
DEFAULTS = {  # per world family: flight height [m], disc radius [m], solved at [cells]
    "maze": (MAZE_FLIGHT_HEIGHT_M, 0.0, 3000),
    "office": (1.5, 0.25, 0),
}


def maze_map() -> VoxelMapConfig:
    """The code's maze map as navrl holds it: 1 m voxels, the one flight layer z in [0.5, 1.5) (the code's
    2D vision cone at its flight level), 8 m, thresholds 1, 25 x 25 x 1 crop, 92 x 92 m (61 m and the border)."""
    return VoxelMapConfig.maze(z_range_m=(0.5, 1.5), extent_xy_m=(92.0, 92.0), crop_states=CROP_STATES)


@dataclass(frozen=True)
class WaypointExploreConfig:
    """Everything that defines ``navrl/WaypointExplore-v0`` (module docstring); defaults: the code's toy maps."""

    preset: str | None = None
    """The preset the config was resolved from (:data:`PRESETS`), recorded."""
    world: wx.WaypointWorldConfig = field(default_factory=wx.WaypointWorldConfig)
    map: VoxelMapConfig | None = None
    """The voxel map; None: :func:`maze_map` for mazes, ``VoxelMapConfig.office`` (crop visible, visited,
    occupied) for the office."""
    navigator: str = "naive"
    """'naive' (straight line in 0.1 m steps) or 'policy' (a trained WaypointNav3D-v0 agent: needs policy_agent)."""
    policy_agent: str | None = None
    """The agent file of the 'policy' navigator."""
    policy_max_steps: int = 100
    """Actions of the 'policy' navigator per waypoint at most (code: 100), in [1, 10000]."""
    max_offset_m: float = 10.0
    """Bound of each waypoint offset component [m], in (0, 50]."""
    reward: str = "paper"
    """'paper' (§3.5.1) or 'seed-code' (x 25 and the code's length shaping)."""
    collision_penalty: float = 10.0
    """Subtracted on a collision (seed: -10), >= 0."""
    obstacles: str = "near"
    """'near' (true occupied voxels near each leg) or 'all' (every one at reset, the code's reset)."""
    flight_height_m: float | None = None
    """Flight height [m]; None: mazes 1.0, office 1.5. Inside (0, ceiling)."""
    radius_m: float | None = None
    """Radius of the drone's disc in the collision test [m], in [0, 1]; None: mazes 0 (code), office 0.25."""
    half_height_m: float = 0.1
    """Boxes reaching above flight height minus this block the drone [m], in [0, 1]."""
    solved_cells: int | None = None
    """Episodes succeed and end at this many seen voxels, >= 0 (0: never); None: mazes 3,000 (code), office 0."""
    rgb: RGBCameraConfig | None = None
    """An RGB camera (:class:`~navrl.sensors.rgb_camera.RGBCamera`) observed as Dict entry ``rgb``, ``Box(0, 255,
    (3, H, W), uint8)``, at the pose each waypoint leg ends, along the heading; the office's variants show their
    monitors (:func:`~navrl.worlds.office_monitors.office_monitors`). None (default): no RGB image."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if self.preset is not None:
            check_choice(f"{name}.preset", self.preset, PRESETS)
        check_nested(self)
        check_rgb_camera(f"{name}.rgb", self.rgb)
        if self.map is not None and not isinstance(self.map, VoxelMapConfig):
            raise ValueError(f"{name}.map must be a VoxelMapConfig or None; got {self.map!r}")
        check_choice(f"{name}.navigator", self.navigator, NAVIGATORS)
        check_choice(f"{name}.reward", self.reward, wx.REWARDS)
        check_choice(f"{name}.obstacles", self.obstacles, ("near", "all"))
        p = self.policy_max_steps
        if not isinstance(p, int) or isinstance(p, bool) or not 1 <= p <= 10_000:
            raise ValueError(f"{name}.policy_max_steps must be an integer in [1, 10000]; got {p!r}")
        check_range(f"{name}.max_offset_m", self.max_offset_m, 0.0, 50.0, low_open=True)
        check_range(f"{name}.collision_penalty", self.collision_penalty, 0.0)
        check_range(f"{name}.half_height_m", self.half_height_m, 0.0, 1.0)
        ceiling = 2.0 if self.world.family == "maze" else 3.0
        check_range(f"{name}.flight_height_m", self.flight_z_m, 0.0, ceiling, low_open=True, high_open=True)
        check_range(f"{name}.radius_m", self.body_radius_m, 0.0, 1.0)
        s = self.solved
        if not isinstance(s, int) or isinstance(s, bool) or s < 0:
            raise ValueError(f"{name}.solved_cells must be an integer >= 0 or None; got {self.solved_cells!r}")
        vm = self.voxel_map
        if not vm.z_range_m[0] <= self.flight_z_m < vm.z_range_m[1]:
            raise ValueError(f"{name}.flight_height_m {self.flight_z_m} must lie in map.z_range_m {vm.z_range_m}")

    @property
    def flight_z_m(self) -> float:
        return DEFAULTS[self.world.family][0] if self.flight_height_m is None else self.flight_height_m

    @property
    def body_radius_m(self) -> float:
        return DEFAULTS[self.world.family][1] if self.radius_m is None else self.radius_m

    @property
    def solved(self) -> int:
        return DEFAULTS[self.world.family][2] if self.solved_cells is None else self.solved_cells

    @property
    def sensing(self) -> str:
        """The observation mode (:data:`SENSING`): always ``"crop"``."""
        return "crop"

    @property
    def voxel_map(self) -> VoxelMapConfig:
        """The map in use (``map`` or the family's default)."""
        if self.map is not None:
            return self.map
        return maze_map() if self.world.family == "maze" else VoxelMapConfig.office(crop_states=CROP_STATES)

    @property
    def vision_cells(self) -> float:
        """The reward's vision-volume cells: the code's ``pi (vision_range / cell_xy)^2``."""
        vm = self.voxel_map
        return math.pi * (vm.vision_range_m / vm.cell_xy_m) ** 2


def explore_config(
    preset: str | None = None, config: WaypointExploreConfig | dict[str, Any] | None = None, **fields: Any
) -> WaypointExploreConfig:
    """``config`` (or the defaults), then ``preset``'s fields, then ``fields``."""
    cfg = build(WaypointExploreConfig, config)
    preset = fields.pop("preset", None) if preset is None else preset
    if preset is not None:
        check_choice("WaypointExploreConfig.preset", preset, PRESETS)
        cfg = replace(cfg, **PRESETS[preset], preset=preset)
    return replace(cfg, **fields) if fields else cfg


def _office_monitors(variants: tuple[int, ...], world_id: int) -> Monitors:
    return office_monitors(variants[world_id])


def _rgb(c: WaypointExploreConfig) -> list[RGBCamera]:
    """The optional RGB camera (``c.rgb``); the office's variants show their monitors."""
    if c.rgb is None:
        return []
    office = c.world.family == "office"
    return [RGBCamera(c.rgb, partial(_office_monitors, c.world.office_variants) if office else None)]


def recipe(c: WaypointExploreConfig) -> Recipe:
    """The parts of ``navrl/WaypointExplore-v0``."""
    if c.navigator == "policy":
        raise ValueError(
            "WaypointExploreConfig.navigator='policy' needs a trained navrl/WaypointNav3D-v0 agent "
            f"(policy_agent); none is wired in yet (policy_agent={c.policy_agent!r}): use navigator='naive'"
        )
    vm = c.voxel_map
    worlds = wx.WaypointWorlds(c.world, c.flight_z_m, c.body_radius_m, c.half_height_m)
    voxel_m3 = vm.voxel_m3
    return Recipe(
        worlds=worlds,
        robot=wx.NaiveNavigator(c.max_offset_m, c.flight_z_m, c.body_radius_m),
        sensors=[MapCropSensor("voxel_map", key="map"), *_rgb(c)],
        rewards=[
            RewardTerm(
                "explore",
                wx.exploration_reward,
                1.0,
                {"vision_cells": c.vision_cells, "voxel_m3": voxel_m3, "shaping": c.reward},
            ),
            RewardTerm("collision", wx.leg_collided, -c.collision_penalty),
        ],
        terminations=[
            TerminationTerm("collision", wx.leg_collided),
            TerminationTerm("success", wx.explored_enough, {"cells": c.solved, "voxel_m3": voxel_m3}),
        ],
        spawner=wx.WaypointSpawner(c.world),
        monitors=[wx.LegMonitor()],
        maps=[wx.WaypointVoxelMap(vm, c.obstacles)],
    )


class WaypointExploreEnv(ComposedEnv):
    """Batched ``navrl/WaypointExplore-v0`` (see the module docstring, which is its spec)."""

    metric_names = ("explored_cells", "waypoints", "nav_steps", "world_id", *TermReturns.names(TERMS))

    def __init__(
        self,
        num_envs: int = 1,
        *,
        sensing: str | None = None,
        preset: str | None = None,
        config: WaypointExploreConfig | dict[str, Any] | None = None,
        max_episode_steps: int = 128,
        render_mode: str | None = None,
        **fields: Any,
    ) -> None:
        if sensing is not None:
            check_choice("WaypointExploreEnv sensing", sensing, SENSING)
        cfg = explore_config(preset, config, **fields)
        super().__init__(num_envs, cfg, recipe(cfg), max_episode_steps, render_mode)
        self.map: wx.WaypointVoxelMap = self.maps["voxel_map"]  # type: ignore[assignment]
        self.term_returns = TermReturns(self.num_envs, TERMS)
        self.nav_steps = np.zeros(self.num_envs, np.int64)
        """Navigation steps flown in the current episode."""

    @property
    def explored(self) -> NDArray[np.int64]:
        """(N,) voxels seen so far in every row's episode."""
        return self.map.seen

    def _begin_episodes(self, rows: NDArray[np.int64]) -> None:
        self.term_returns.begin(rows)
        self.nav_steps[rows] = 0

    def _end_step(self, state: TaskState, terminated: NDArray[np.bool_]) -> None:
        self.term_returns.add(self.reward_terms)
        self.nav_steps += self.robot.leg_steps  # type: ignore[attr-defined]

    def episode_metrics(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        return {
            "explored_cells": self.map.seen[rows].copy(),
            "waypoints": self.elapsed[rows].copy(),
            "nav_steps": self.nav_steps[rows].copy(),
            "world_id": self.world[rows].copy(),
            **self.term_returns.metrics(rows),
        }

    def _step_info(self, row: int) -> dict[str, Any]:
        return {**super()._step_info(row), "explored_cells": int(self.map.seen[row])}

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        """The flight layer of the row's map (unknown dark blue, seen light blue, visited green, occupied red,
        as the seed's Fig. 4.6), the waypoints flown (white), the crop the policy observes (orange square)
        and the drone (black), +y up, 4 px per voxel."""
        from navrl.viz.sensing import RAY, draw_segments

        vm, px = self.map.config, 4
        iz = int((self.height[row] - self.map.origin_m[row, 2]) // vm.cell_z_m)
        img = np.zeros((*self.map.cells.shape[2:], 3), np.uint8)
        img[:] = (25, 25, 112)
        img[self.map.has_state("visible", row)[iz]] = (176, 196, 222)
        img[self.map.has_state("visited", row)[iz]] = (50, 205, 50)
        img[self.map.has_state("occupied", row)[iz]] = (220, 30, 30)
        img = img.repeat(px, 0).repeat(px, 1)
        scale = px / vm.cell_xy_m
        path = (self.trail(row)[:, ::-1] - self.map.origin_m[row, 1::-1]) * scale  # (row, col) px
        draw_segments(img, path[:-1], path[1:], (255, 255, 255))
        iy, ix = ((self.pose[row, 1::-1] - self.map.origin_m[row, 1::-1]) * scale).astype(int)
        half = 0.5 * vm.crop_xy * px
        corners = np.array(
            [[iy - half, ix - half], [iy - half, ix + half], [iy + half, ix + half], [iy + half, ix - half]]
        )
        draw_segments(img, corners, np.roll(corners, -1, axis=0), RAY)
        img[max(0, iy - 2) : iy + 3, max(0, ix - 2) : ix + 3] = 0
        return np.ascontiguousarray(img[::-1])


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(WaypointExploreEnv(num_envs=1, **kwargs))


__all__ = [
    "PRESETS",
    "SENSING",
    "WaypointExploreConfig",
    "WaypointExploreEnv",
    "explore_config",
    "make_single",
    "maze_map",
]
