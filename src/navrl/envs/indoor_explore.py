"""``navrl/IndoorExplore-v0``: a drone at a fixed height explores an office floor plan from a depth camera (seed 001).

The drone flies at ``drone.flight_height_m`` = 1.8 m through a sealed 2.5D office plan
(:mod:`navrl.worlds.floorplan`: walls, doorways, furniture, 41 semantic classes), sees it through a
level 48 x 64 pinhole depth (+ semantic) camera (:mod:`navrl.sensors.camera`, 47.2 deg, 4 m) and
builds its own 0.4 m traversability map from the depth images (:mod:`navrl.mapping.occupancy2d`,
seed 001 §4.2.2). It must map the plan (seed 001 §4.2.2 "Final experiment", §5.2.2).

## Action Space
``Discrete(K)`` motion primitives ``(v_x, v_y, w_z)`` in the body frame (FLU) applied for
``drone.step_duration_s`` = 0.25 s by eq. 4.3 (:mod:`navrl.robots.kinematic_drone`, 1.5 m/s,
1 rad/s: a step moves 0.375 m or turns 0.25 rad). ``drone.actions="A1"`` (K = 6): 0 forward
(1, 0, 0), 1 backward (-1, 0, 0), 2 left (0, 1, 0), 3 right (0, -1, 0), 4 turn left (0, 0, 1),
5 turn right (0, 0, -1); ``"A2"`` (K = 3): 0 forward, 1 turn left, 2 turn right. Each is named by
its vector (the seed's names contradict its FLU vectors). ``dynamics="quadrotor"`` (seed 001 §6.2
item 1) flies the same primitives as velocity commands of the geometric controller on the Iris rigid
body (:mod:`navrl.robots.quadrotor_drone`; gains and reference smoothing in ``controller``), 62
physics steps of 0.004 s per env step (0.248 s); the camera stays level (as on a gimbal), the
collision test stays at the flight height (the controller holds it within ~1 cm), and leaving
0.2-2.9 m height is ``off_map``.

## Observation Space
``Dict`` by ``observations`` (no flat state: the seed's agent sees nothing else):

- ``depth`` (``O1``, ``O2``): ``Box(0, 4, (1, 48, 64), float32)``, distance to the image plane [m],
  4 = no return;
- ``semantics`` (``O2``, ``S``): ``Box(0, 1, (K, 48, 64), uint8)``, one-hot labels, K = 41
  (``semantics="full"``) or 4 (``"filtered"``: wall, floor, ceiling, door; other pixels all-zero);
- ``map`` (all): ``Box(0, 1, (4, C, C), uint8)``, one-hot crop of the drone's own map, channels
  unknown, traversable, obstacle, drone, heading-up; C = ``map.crop_size`` (61);
- ``frontier`` (``frontier_field=True``, navrl's, not the seed's): ``Box(0, 1, (1, C, C), float32)``, the
  path distance from each cell to the nearest frontier of the drone's own map over its traversable cells,
  divided by 64 cells and clipped to 1 (1: unknown, obstacle or no frontier reachable), cropped like the
  map (:mod:`navrl.mapping.frontier_field`). Derived from the map alone: it descends along a shortest
  path to the nearest frontier, which a small CNN cannot compute from the map crop.

``S`` is the small task's (§4.2.2: semantic images and a 41 x 41 crop). ``sensing`` names the
pair: ``O1``, ``O2-full``, ``O2-filtered``, ``S-full``, ``S-filtered``.

## Rewards
Eq. 4.4 as terms (``info["reward_terms"]``; per-episode sums in ``final_info`` as ``return_area``,
``return_complete``, ``return_collision``, ``return_step``). The seed gives no weights; ours are
sized to an episode that maps 300-1,000 cells (ground truth: A 625, B 900, C 548, D 875 cells,
room-4-columns 325) in at most 2,800 steps:

- ``area``: ``area_reward`` w_a = 1 per map cell (0.16 m^2) that became known, R_a = A_{t+1} - A_t
  (known = traversable, hovered or obstacle): a whole scene pays 600-1,000;
- ``complete``: ``complete_reward`` w_ca = 50 once, on the step that completes the map (~5-8 % of a
  scene's area reward: worth finishing, not worth a risky dash);
- ``collision``: ``-collision_penalty`` w_c = 50 on a collision (what the area of ~50 cells pays;
  the episode ends, so it also forfeits the rest of the map);
- ``step``: ``-step_penalty`` w_r = 0.01 every step (28 over 2,800 steps: it only breaks ties in
  favour of fast mapping once the area reward dries up).

## Starting State
A world is drawn uniformly from ``world.scenes`` (ids 0 .. S-1, default A and D, seed 001's training
scenes) and ``world.procedural_worlds`` generated plans (ids S + k: ``generate_floorplan(world.procedural,
k)``); the start is uniform over the world's reachable free space (a ground-truth cell with the
drone's 0.3 m disc clear at flight height), heading uniform (:class:`~navrl.tasks.spawn.ReachableStartSpawner`).
``world.spawn_poses`` K > 0: each world has K fixed poses drawn once from a fixed seed and episodes
start at one of them (the presets: 64 per scene, seed 001's "128 possible initial poses"; small:
20). ``reset(options={"world": id, "start": (x, y, yaw)})`` fixes either (a colliding start is
refused, naming its row); there is no ``goal`` (``env.goal`` holds the start).

## Episode End
Terminated (outcomes, this priority): ``collision`` (the drone's disc touches anything at flight
height), ``complete`` (the map knows ``complete_fraction`` = 95 % of the ground truth), optionally
``no_frontier`` (``stop_when_no_frontier``: no frontier of the drone's own map is reachable, seed
001 §6.2 item 2; one BFS per row and step, :func:`navrl.mapping.frontiers.nearest_reachable_frontier`),
``off_map`` (never inside sealed plans). Truncated (``timeout``) after ``max_time_s`` = 700 s
(2,800 steps; small: 210 s) or the env's ``max_episode_steps`` (registered 2,800), whichever is first.
**Success** (``final_info["is_success"]``) is seed 001's: coverage >= ``success_coverage`` (80 %)
at the end, whatever ended the episode, so success is no outcome and success + collision rates
can exceed 100 % (as in the seed's Fig. 5.8-5.9).

## Arguments
``gymnasium.make("navrl/IndoorExplore-v0", preset="a2-o1", ...)``: ``preset`` sets several fields
at once (:data:`PRESETS`: seed 001's models ``a1-o1``, ``a1-o2-full``, ``a2-o1``, ``a2-o1-rnn``
(the env of ``a2-o1``: the recurrence is the agent's), ``a2-o2-filtered``, and ``small``: room-4-
columns, 20 start poses, 41 x 41 crop, semantics without depth, 210 s, no step penalty); then
``sensing`` (observations and semantics), then every field of :class:`IndoorExploreConfig` as a
keyword (nested configs as dicts), which win; or ``config=`` a whole one (taken as it is).

## Recipe
World :class:`~navrl.worlds.sources.FloorPlanWorlds`; robot :class:`~navrl.robots.kinematic_drone.KinematicDrone`;
sensors :class:`~navrl.sensors.camera.DepthCamera`, :class:`~navrl.sensors.camera.SemanticView`,
:class:`~navrl.sensors.map_view.MapCropSensor`; map :class:`~navrl.mapping.occupancy2d.OccupancyGrid2D`;
terms :mod:`navrl.tasks.exploration`. ``final_info`` metrics (:attr:`IndoorExploreEnv.metric_names`):
``coverage`` (fraction of the ground truth known at the end), ``known_m2``, ``steps``, ``seconds``,
``world_id``, ``scene`` (index into :data:`~navrl.worlds.floorplan_scenes.SCENE_NAMES`, -1 for a
generated plan) and the four ``return_*``. ``planner_info`` keys: ``pose``, ``goal``, ``roll``,
``pitch``, ``new_episode``, ``observation_fields``, ``goal_tolerance_m`` (core); ``vehicle``
(:class:`~navrl.robots.kinematic_drone.KinematicDroneConfig`), ``primitives`` (K, 3); the drone's own
map ``map_grid`` (N, Hm, Wm) uint8, ``map_cell_m``, ``map_origin_m``; ``bounds_m``; privileged (a
planner that reads them says so): ``world``, ``world_id``, ``heights``, ``labels``, ``cell_m``,
``origin``, ``ceiling_m``, ``flight_height_m``, ``radius_m``.

## Version History
- v0: first version.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Monitor, Recipe
from navrl.core.config import build, check_choice, check_nested, check_range, replace
from navrl.core.single import SingleEnv
from navrl.core.terms import RewardTerm, TaskState, TerminationTerm, TermReturns, step_limit
from navrl.mapping.frontier_field import FrontierField
from navrl.mapping.occupancy2d import OBSTACLE, UNKNOWN, OccupancyGrid2D, OccupancyGrid2DConfig
from navrl.robots.geometric_controller import GeometricControllerConfig
from navrl.robots.kinematic_drone import KinematicDrone, KinematicDroneConfig
from navrl.robots.quadrotor_drone import QuadrotorDrone, QuadrotorDroneConfig, decimation_for
from navrl.sensors.camera import CameraConfig, DepthCamera, SemanticClasses, SemanticView
from navrl.sensors.map_view import MapCropSensor
from navrl.tasks import exploration as expl
from navrl.tasks import navigation as nav
from navrl.tasks.spawn import ReachableStartSpawner
from navrl.worlds.floorplan import CEILING, DOOR, FLOOR, SEMANTIC_CLASSES, WALL, map_factor
from navrl.worlds.floorplan_scenes import CEILING_M, CELL_M, SCENE_NAMES, FloorPlanConfig, scene
from navrl.worlds.sources import FloorPlanWorlds

OBSERVATIONS = ("O1", "O2", "S")
DYNAMICS = ("kinematic", "quadrotor")
SENSING = ("O1", "O2-full", "O2-filtered", "S-full", "S-filtered")
"""Observation sets by name: ``observations``, then ``-semantics`` where semantics are observed."""
_SEED_POSES = {"world": {"spawn_poses": 64}}  # seed 001: 128 start poses, 64 in A and 64 in D
PRESETS: dict[str, dict[str, Any]] = {
    "a1-o1": {**_SEED_POSES, "drone": {"actions": "A1"}, "observations": "O1"},
    "a1-o2-full": {**_SEED_POSES, "drone": {"actions": "A1"}, "observations": "O2", "semantics": "full"},
    "a2-o1": {**_SEED_POSES, "drone": {"actions": "A2"}, "observations": "O1"},
    "a2-o1-rnn": {**_SEED_POSES, "drone": {"actions": "A2"}, "observations": "O1"},
    "a2-o2-filtered": {**_SEED_POSES, "drone": {"actions": "A2"}, "observations": "O2", "semantics": "filtered"},
    "small": {"world": {"scenes": ["room-4-columns"], "procedural_worlds": 0, "spawn_poses": 20},
              "drone": {"actions": "A1"}, "observations": "S", "semantics": "full", "map": {"crop_size": 41},
              "max_time_s": 210.0, "step_penalty": 0.0},
}  # fmt: skip
"""Seed 001's set-ups (§4.2.2) as field overrides."""
SPAWN_POSE_SEED = 1001
"""Seed of the fixed start poses (``world.spawn_poses``): world w's are drawn from ``default_rng([1001, w])``."""
CLASSES = SemanticClasses(len(SEMANTIC_CLASSES), WALL, FLOOR, CEILING, DOOR)
TERMS = ("area", "complete", "collision", "step")


@cache
def _scene_shape(name: str) -> tuple[int, int]:
    return scene(name).shape


@dataclass(frozen=True)
class IndoorWorldConfig:
    """Which floor plans episodes fly in, and where they start."""

    scenes: tuple[str, ...] = ("A", "D")
    """Named scenes (world ids 0 .. S-1 in this order), from ``SCENE_NAMES`` (seed 001 trained on A and D)."""
    procedural_worlds: int = 0
    """Generated plans new episodes draw from too (world ids S .. S + n - 1), >= 0."""
    procedural: FloorPlanConfig = field(default_factory=FloorPlanConfig)
    """Family, sizes and seed of the generated plans (used when ``procedural_worlds`` > 0)."""
    spawn_poses: int = 0
    """K > 0: K fixed start poses per world (seed 001); 0: uniform over the reachable free space; in [0, 10000]."""
    pool_size: int = 64
    """Generated plans held at once (:class:`~navrl.worlds.sources.FloorPlanWorlds`), >= 1."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if not isinstance(self.scenes, tuple) or not all(s in SCENE_NAMES for s in self.scenes):
            raise ValueError(f"{name}.scenes must be a tuple of scene names from {SCENE_NAMES}; got {self.scenes!r}")
        check_nested(self)
        for fname, low, high in (("procedural_worlds", 0, 10**9), ("spawn_poses", 0, 10_000), ("pool_size", 1, 10**6)):
            v = getattr(self, fname)
            if not isinstance(v, int) or isinstance(v, bool) or not low <= v <= high:
                raise ValueError(f"{name}.{fname} must be an integer in [{low}, {high}]; got {v!r}")
        if not self.scenes and not self.procedural_worlds:
            raise ValueError(f"{name} serves no world: give scenes or procedural_worlds > 0; got {self!r}")

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) render cells every plan is padded to."""
        shapes = [_scene_shape(s) for s in self.scenes]
        side = self.procedural.max_cells if self.procedural_worlds else 0
        return max([side, *(s[0] for s in shapes)]), max([side, *(s[1] for s in shapes)])


@dataclass(frozen=True)
class IndoorExploreConfig:
    """Everything that defines ``navrl/IndoorExplore-v0``; defaults are seed 001's O1 + A1 (module docstring)."""

    preset: str | None = None
    """The preset the config was resolved from (:data:`PRESETS`), recorded; the env's constructor applies it."""
    observations: str = "O1"
    """'O1' (depth, map), 'O2' (depth, semantics, map) or 'S' (semantics, map: the small task)."""
    semantics: str = "full"
    """'full' (41 one-hot channels) or 'filtered' (wall, floor, ceiling, door); ignored by 'O1'."""
    world: IndoorWorldConfig = field(default_factory=IndoorWorldConfig)
    drone: KinematicDroneConfig = field(default_factory=KinematicDroneConfig)
    dynamics: str = "kinematic"
    """'kinematic' (eq. 4.3, the seed's exploration) or 'quadrotor' (seed 001 §6.2 item 1): the primitives become
    velocity commands of the geometric controller flying the Iris rigid body
    (:class:`~navrl.robots.quadrotor_drone.QuadrotorDrone`), ``floor(drone.step_duration_s / 0.004)`` physics
    substeps per env step (62: 0.248 s); ``drone`` gives the speeds, height and radius."""
    controller: GeometricControllerConfig = field(default_factory=GeometricControllerConfig)
    """Gains and reference smoothing of the ``quadrotor`` dynamics (its speed limits, flight height and
    decimation are set from ``drone``)."""
    camera: CameraConfig = field(default_factory=CameraConfig)
    map: OccupancyGrid2DConfig = field(default_factory=OccupancyGrid2DConfig)
    area_reward: float = 1.0
    """w_a: paid per map cell that became known, >= 0."""
    complete_reward: float = 50.0
    """w_ca: paid once on completing the map, >= 0."""
    collision_penalty: float = 50.0
    """w_c: subtracted on a collision, >= 0."""
    step_penalty: float = 0.01
    """w_r: subtracted every step, >= 0 (0 in the small task, eq. 4.2)."""
    complete_fraction: float = 0.95
    """The map is complete (termination ``complete``) at this coverage of the ground truth, in (0, 1]."""
    success_coverage: float = 0.8
    """An episode succeeds when it ends at this coverage or more (seed 001 §5.2.2: 80 %), in (0, 1]."""
    max_time_s: float = 700.0
    """Episodes are truncated after this simulated time [s] (seed 001: 700; small task 210), > 0."""
    stop_when_no_frontier: bool = False
    """End an episode when no frontier of the drone's own map is reachable (outcome ``no_frontier``)."""
    frontier_field: bool = False
    """Observe also ``frontier``: the path distance to the nearest frontier of the drone's own map, cropped
    like the map (:class:`~navrl.mapping.frontier_field.FrontierField`; not in the seed: navrl's)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if self.preset is not None:
            check_choice(f"{name}.preset", self.preset, PRESETS)
        check_choice(f"{name}.observations", self.observations, OBSERVATIONS)
        check_choice(f"{name}.semantics", self.semantics, ("full", "filtered"))
        check_choice(f"{name}.dynamics", self.dynamics, DYNAMICS)
        check_nested(self)
        fh = self.drone.flight_height_m
        check_range(f"{name}.drone.flight_height_m", fh, 0.0, CEILING_M, low_open=True, high_open=True)
        check_range(f"{name}.map.height_tol_m", self.map.height_tol_m, 0.0, 0.5 * CEILING_M, high_open=True)
        map_factor(CELL_M, self.world.shape, self.map.cell_m, f"{name}.map.cell_m")
        for weight in ("area_reward", "complete_reward", "collision_penalty", "step_penalty"):
            check_range(f"{name}.{weight}", getattr(self, weight), 0.0)
        for fraction in ("complete_fraction", "success_coverage"):
            check_range(f"{name}.{fraction}", getattr(self, fraction), 0.0, 1.0, low_open=True)
        check_range(f"{name}.max_time_s", self.max_time_s, 0.0, 1e6, low_open=True)
        for flag in ("stop_when_no_frontier", "frontier_field"):
            if not isinstance(getattr(self, flag), bool):
                raise ValueError(f"{name}.{flag} must be a bool; got {getattr(self, flag)!r}")

    @property
    def quadrotor(self) -> QuadrotorDroneConfig:
        """The controlled quadrotor of ``dynamics="quadrotor"``: ``drone``'s actions, speeds, height, radius, step."""
        d = self.drone
        controller = replace(
            self.controller, max_speed_mps=d.linear_speed_mps, max_yaw_rate_radps=d.yaw_rate_radps,
            flight_height_m=d.flight_height_m, decimation=decimation_for(d.step_duration_s),
        )  # fmt: skip
        return QuadrotorDroneConfig(actions=d.actions, controller=controller, radius_m=d.radius_m)

    @property
    def step_s(self) -> float:
        """Simulated time of one env step [s]."""
        return self.drone.step_duration_s if self.dynamics == "kinematic" else self.quadrotor.step_duration_s

    @property
    def sensing(self) -> str:
        """The observation set's name (:data:`SENSING`)."""
        return self.observations if self.observations == "O1" else f"{self.observations}-{self.semantics}"


def indoor_config(
    preset: str | None = None,
    sensing: str | None = None,
    config: IndoorExploreConfig | dict[str, Any] | None = None,
    **fields: Any,
) -> IndoorExploreConfig:
    """``config`` (or the defaults), then ``preset``'s fields, then ``sensing``'s, then ``fields``."""
    cfg = build(IndoorExploreConfig, config)
    preset = fields.pop("preset", None) if preset is None else preset
    if preset is not None:
        check_choice("IndoorExploreConfig.preset", preset, PRESETS)
        cfg = replace(cfg, **PRESETS[preset], preset=preset)
    if sensing is not None:
        check_choice("IndoorExploreEnv sensing", sensing, SENSING)
        observations, _, semantics = sensing.partition("-")
        implied = {"observations": observations, **({"semantics": semantics} if semantics else {})}
        clash = {k: fields[k] for k, v in implied.items() if k in fields and fields[k] != v}
        if clash:
            raise ValueError(f"sensing {sensing!r} contradicts {clash} given with it")
        fields = {**implied, **fields}
    return replace(cfg, **fields) if fields else cfg


class UnobservedCamera(DepthCamera):
    """The depth camera of the small task: it renders for the map, its depth is not observed."""

    def __init__(self, config: CameraConfig, classes: SemanticClasses) -> None:
        super().__init__(config, classes)
        self.key = None  # a flat sensor of no columns: updated with the others, observed by none

    def space(self, env: ComposedEnv) -> Any:
        return [], []

    def fill(self, env: ComposedEnv, sel: Any, out: NDArray[np.float32]) -> None:
        pass


class FrontierMonitor(Monitor):
    """Rows whose own map has no reachable frontier left (``exhausted``), for ``stop_when_no_frontier``."""

    def __init__(self, grid: OccupancyGrid2D) -> None:
        self.grid = grid
        self.exhausted = np.zeros(0, np.bool_)

    def bind(self, env: ComposedEnv) -> None:
        self.exhausted = np.zeros(env.num_envs, np.bool_)

    def update(self, env: ComposedEnv, state: TaskState) -> None:
        from navrl.mapping.frontiers import nearest_reachable_frontier

        g, c, (x0, y0) = self.grid.grid, self.grid.config.cell_m, self.grid.origin_m
        for i, (x, y, _) in enumerate(env.pose.tolist()):
            cell = (
                min(max(math.floor((x - x0) / c), 0), g.shape[2] - 1),
                min(max(math.floor((y - y0) / c), 0), g.shape[1] - 1),
            )
            self.exhausted[i] = nearest_reachable_frontier(g[i], cell) is None


def no_frontier_left(state: TaskState, monitor: FrontierMonitor) -> NDArray[np.bool_]:
    """The drone's own map has no reachable frontier (set by :class:`FrontierMonitor`)."""
    return monitor.exhausted.copy()


def recipe(c: IndoorExploreConfig) -> Recipe:
    """The parts of ``navrl/IndoorExplore-v0``."""
    w, d = c.world, c.drone
    worlds = FloorPlanWorlds(
        w.scenes, w.procedural if w.procedural_worlds else None, w.procedural_worlds,
        flight_height_m=d.flight_height_m, radius_m=d.radius_m, height_tol_m=c.map.height_tol_m,
        map_cell_m=c.map.cell_m, pool_size=w.pool_size,
    )  # fmt: skip
    camera = (UnobservedCamera if c.observations == "S" else DepthCamera)(c.camera, CLASSES)
    grid = OccupancyGrid2D(c.map, camera)
    semantics = [SemanticView(camera, c.semantics)] if c.observations != "O1" else []
    terminations = [
        TerminationTerm("collision", nav.collided),
        TerminationTerm("complete", expl.map_complete, {"complete_fraction": c.complete_fraction}),
        TerminationTerm("off_map", nav.off_map),
    ]
    field = [FrontierField(grid)] if c.frontier_field else []
    monitors = []
    if c.stop_when_no_frontier:
        monitors.append(FrontierMonitor(grid))
        terminations.insert(2, TerminationTerm("no_frontier", no_frontier_left, {"monitor": monitors[0]}))
    return Recipe(
        worlds=worlds,
        robot=KinematicDrone(d) if c.dynamics == "kinematic" else QuadrotorDrone(c.quadrotor),
        sensors=[camera, *semantics, MapCropSensor("map"), *(MapCropSensor(f.name) for f in field)],
        rewards=[
            RewardTerm("area", expl.newly_known, c.area_reward, {"cell_area_m2": c.map.cell_m**2}),
            RewardTerm("complete", expl.completed, c.complete_reward),
            RewardTerm("collision", expl.crashed, -c.collision_penalty),
            RewardTerm("step", nav.every_step, -c.step_penalty),
        ],
        terminations=terminations,
        spawner=ReachableStartSpawner(w.spawn_poses, SPAWN_POSE_SEED),
        monitors=monitors,
        maps=[grid, *field],
    )


class IndoorExploreEnv(ComposedEnv):
    """Batched ``navrl/IndoorExplore-v0`` (see the module docstring, which is its spec)."""

    metric_names = ("coverage", "known_m2", "steps", "seconds", "world_id", "scene", *TermReturns.names(TERMS))

    def __init__(
        self,
        num_envs: int = 1,
        *,
        preset: str | None = None,
        sensing: str | None = None,
        config: IndoorExploreConfig | dict[str, Any] | None = None,
        max_episode_steps: int = 2800,
        render_mode: str | None = None,
        **fields: Any,
    ) -> None:
        cfg = indoor_config(preset, sensing, config, **fields)
        limit = step_limit(max_episode_steps, cfg.max_time_s, cfg.step_s)
        super().__init__(num_envs, cfg, recipe(cfg), limit, render_mode)
        self.map: OccupancyGrid2D = self.maps["map"]  # type: ignore[assignment]
        self.term_returns = TermReturns(self.num_envs, TERMS)

    @property
    def coverage(self) -> NDArray[np.float64]:
        """(N,) fraction of every row's ground truth its map knows."""
        return self.map.coverage(self)  # type: ignore[return-value]

    @property
    def returns(self) -> NDArray[np.float64]:
        """(N, T) this episode's sums of the reward terms, in :data:`TERMS` order."""
        return self.term_returns.sums

    def _begin_episodes(self, rows: NDArray[np.int64]) -> None:
        self.term_returns.begin(rows)

    def _end_step(self, state: TaskState, terminated: NDArray[np.bool_]) -> None:
        self.term_returns.add(self.reward_terms)

    def episode_metrics(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        scenes = self.config.world.scenes
        ids = np.array([self.worlds.world_id(self, int(i)) for i in rows], np.int64)
        steps = self.elapsed[rows].copy()
        return {
            "coverage": self.coverage[rows].copy(),
            "known_m2": self.map.known(self)[rows].copy(),
            "steps": steps,
            "seconds": steps * self.config.step_s,
            "world_id": ids,
            "scene": np.array([SCENE_NAMES.index(scenes[w]) if w < len(scenes) else -1 for w in ids], np.int64),
            **self.term_returns.metrics(rows),
        }

    def _episode_info(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        info = super()._episode_info(rows)
        info["is_success"] = info["coverage"] >= self.config.success_coverage  # seed 001: whatever ended it
        return info

    def _step_info(self, row: int) -> dict[str, Any]:
        return {
            **super()._step_info(row),
            "coverage": float(self.coverage[row]),
            "velocity": self.state.velocity[row].copy(),
        }

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        """The row's map (unknown grey, walls of the plan darker, traversable white, obstacles blue), its trail
        and the drone (black, heading red), the depth camera's rays (middle image row) orange, +y up, 6 px per
        map cell."""
        grid, c, px = self.map.grid[row], self.map.config.cell_m, 6
        k = round(c / CELL_M)
        tall = self.worlds.plan(self, row).heights >= self.config.drone.flight_height_m  # type: ignore[attr-defined]
        tall = tall.reshape(grid.shape[0], k, grid.shape[1], k).any(axis=(1, 3))
        grey = np.where(grid == UNKNOWN, np.where(tall, 150, 205), 255).astype(np.uint8)
        rgb = np.repeat(grey[..., None], 3, axis=-1)
        rgb[grid == OBSTACLE] = (40, 80, 200)
        img = rgb.repeat(px, 0).repeat(px, 1)
        scale = px / c
        from navrl.viz.sensing import RAY, draw_segments, sensed

        rays = sensed(self, row).rays * scale  # the depth camera's rays, (K, 2, 2) px as (col, row)
        draw_segments(img, rays[:, 0, ::-1], rays[:, 1, ::-1], RAY)
        for x, y in self.trail(row):
            img[min(int(y * scale), img.shape[0] - 1), min(int(x * scale), img.shape[1] - 1)] = (120, 120, 120)
        x, y, yaw = self.pose[row]
        for r in np.linspace(0.0, 0.6, 12):
            iy, ix = int((y + r * math.sin(yaw)) * scale), int((x + r * math.cos(yaw)) * scale)
            img[max(0, min(iy, img.shape[0] - 1)), max(0, min(ix, img.shape[1] - 1))] = (220, 30, 30)
        iy, ix = int(y * scale), int(x * scale)
        img[max(0, iy - 2) : iy + 3, max(0, ix - 2) : ix + 3] = 0
        return np.ascontiguousarray(img[::-1])


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(IndoorExploreEnv(num_envs=1, **kwargs))


__all__ = [
    "PRESETS",
    "SENSING",
    "IndoorExploreConfig",
    "IndoorExploreEnv",
    "IndoorWorldConfig",
    "indoor_config",
    "make_single",
]
