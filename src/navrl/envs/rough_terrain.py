"""``navrl/RoughTerrain-v0``: safe local planning of a ground vehicle on unknown rough terrain (seed 000).

A kinematic ground vehicle drives on a 200 m x 200 m terrain of random Gaussian hills and
valleys from a random start to a random goal; it knows only the angle to the goal relative to its
heading, its roll and pitch, and — depending on ``sensing`` — a one-step look-ahead of which
actions are safe and a 3.2 m x 3.2 m elevation patch around or ahead of it.

## Action Space
``Discrete(3)``: ``0`` forward (``vehicle.forward_step_m`` = 0.2 m), ``1`` turn right, ``2`` turn
left (``vehicle.turn_step_deg`` = 15 deg, then ``vehicle.turn_advance_m`` = 0.1 m along the new
heading). See :mod:`navrl.robots.grid_yaw`.

## Dynamics
``dynamics`` decides what an action does (seed 000, "dynamic validation"):

- kinematic (default): exactly the step above; attitude from the terrain under the wheels.
- slip: the action's wheel speeds for one period ``vehicle.step_duration_s`` (0.5 s), the motion
  limited by Coulomb traction (:mod:`navrl.robots.slip`: numba, batched; for training).
- mujoco: a 17 kg four-wheel skid-steer vehicle in MuJoCo on the terrain as an hfield, a 12 m
  crop around the vehicle that follows it (:mod:`navrl.robots.mujoco_vehicle`, needs
  ``navrl[physics]``; the reference, for evaluation: about 50 MuJoCo steps per env step).

In both dynamic modes the vehicle keeps its velocity between steps, slides down slopes steeper
than atan(mu), drifts on side slopes, turns less on low mu (see the modules); their mass,
wheels, friction and MuJoCo settings are ``physics`` (:class:`~navrl.robots.physics.VehiclePhysicsConfig`).
The friction coefficient mu of the wheel-ground contact is per episode: ``physics.friction =
"train"`` draws it from U(``physics.friction_range``) = U(0.1, 1.0); the evaluation levels
``"high"`` (1.0), ``"medium"`` (0.5), ``"low"`` (0.2), or a number in (0, 2], fix it.

## Observation Space
Chosen by ``sensing`` (seed 000, "x-range sensing input"); angles in radians:

| sensing | space | content |
|---|---|---|
| ``zero`` | ``Box(3)`` | roll [-pi/2, pi/2], pitch [-pi/2, pi/2], angle to goal [-pi, pi] |
| ``immediate`` | ``Box(6)`` | the above, then traversability of forward, right, left in {0, 1} |
| ``local-centered`` | ``Dict`` | ``state``: the ``Box(6)`` above; ``patch``: ``Box(-4, 4, (1, 32, 32))`` |
| ``local-ahead`` | ``Dict`` | as ``local-centered`` |

Any mode with the suffix ``+odom`` (``zero+odom``, ``local-ahead+odom``, ...; seed 000's extended
architecture) appends 6 columns to the flat part (``state``): ``odometry``, the previous step's
(dx, dy) [m] in the previous body frame (clipped to +-2 m) and dpsi [-pi, pi], and
``previous_action``, the previous action one-hot in {0, 1} (zeros on an episode's first step):
:class:`~navrl.sensors.state.OdometrySensor`.

The patch holds terrain heights [m] relative to the vehicle on a 3.2 m square, 0.1 m apart,
centred on the vehicle (``local-centered``) or ahead of it (``local-ahead``), read at the nearest
terrain grid point (``patch={"interpolation": "bilinear"}`` for the interpolated surface).

Roll is positive when the left side is up, pitch when the nose is down (FLU body frame); under
``mujoco`` they are the chassis' attitude. An action is traversable when the pose it leads to
*kinematically* keeps the whole footprint on the map and ``|roll|, |pitch| < max_tilt_deg`` (in
the dynamic modes too: the look-ahead does not know the friction). Patch layout: :mod:`navrl.sensors.elevation_patch`.

## Rewards
Seed 000's ring reward as terms (``info["reward_terms"]``): ``rings`` (10) concentric rings of
``ring_spacing_m`` (3 m) around the goal; crossing ring k inward pays
``ring_reward * ring_alpha**(rings - k)`` (1.0 * 1.2**(10 - k)), outward the negative; reaching the
goal pays ``goal_reward`` (50); ``tip_over_penalty`` (0, as in the seed) is subtracted on a
tip-over or leaving the map; every other step pays 0. See :mod:`navrl.tasks.navigation`.

## Starting State
Each episode draws a world from the pool, a start (x, y, yaw) at least ``edge_margin_m`` (5 m)
inside the map where the vehicle's tilt is below ``start_max_tilt_deg`` (20 deg), and a goal at a
distance in ``goal_distance_m`` (10 to 30 m) in a random direction, on ground as gentle.
``reset(options={"world": id, "start": (x, y, yaw), "goal": (x, y)})`` fixes any of them (rows of
a batch: arrays with one entry per row); this is how test sets are run. In the dynamic modes the
row then draws its friction (``physics.friction = "train"``) and starts at rest; ``mujoco`` drops
the vehicle at its start and lets it settle ``physics.settle_s`` (0.5 s) with braked wheels.

## Episode End
Terminated on success (distance to the goal <= ``goal_tolerance_m``, 1 m), tip-over
(``|roll|`` or ``|pitch|`` >= ``max_tilt_deg``, 60 deg) or leaving the map; truncated after
``max_episode_steps`` (1,500). ``info["outcome"]`` at the end is ``success``, ``tip_over``,
``off_map`` or ``timeout``; ``info["is_success"]`` is true on success.

## Arguments
``gymnasium.make("navrl/RoughTerrain-v0", sensing="local-ahead", terrain={...}, ...)``: every field
of :class:`RoughTerrainConfig` as a keyword (nested configs as dicts), or ``config=`` a whole one.
``navrl.make_vec(id, num_envs=N, ...)`` gives the batched :class:`RoughTerrainEnv`. E.g.
``dynamics="mujoco", physics={"friction": "low"}``; ``ValueError`` names the field for a mu outside
(0, 2], an inverted ``friction_range``, an unknown friction level, a non-positive ``mass_kg``, or
an ``hfield_crop_m`` under twice the vehicle's diagonal.

## Recipe
World :class:`~navrl.worlds.sources.TerrainWorlds`; robot :class:`~navrl.robots.grid_yaw.GridYawRobot`,
:class:`~navrl.robots.slip.SlipRobot` or :class:`~navrl.robots.mujoco_vehicle.MujocoRobot` (with the
look-ahead unless ``zero``); sensors attitude (roll, pitch), goal bearing, traversability,
odometry, elevation patch; spawner :class:`~navrl.tasks.spawn.StartGoalSpawner`; the terms below.
Named observation fields (``env.observation_fields``): ``roll``, ``pitch``, ``goal_bearing``,
``traversable``, ``odometry``, ``previous_action``, ``patch``. ``planner_info`` keys:
:meth:`navrl.core.composed.ComposedEnv.planner_info`,
:meth:`~navrl.worlds.sources.TerrainWorlds.planner_info`, ``vehicle``, ``edge_m``, ``max_tilt_deg``;
``friction`` (N,) every row's mu in the dynamic modes.

## Version History
- v0: first version; ``dynamics`` (``slip``, ``mujoco``), ``physics`` and the ``+odom`` sensing
  suffix added later (issue 20), the defaults unchanged.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Recipe, Sensor
from navrl.core.config import MAX_REWARD, build, check_choice, check_int, check_nested, check_range, replace
from navrl.core.single import SingleEnv
from navrl.core.terms import RewardTerm, TerminationTerm
from navrl.robots.grid_yaw import GridYawRobot, GridYawVehicleConfig
from navrl.robots.physics import VehiclePhysicsConfig
from navrl.robots.slip import SlipRobot
from navrl.sensors.elevation_patch import ElevationPatchConfig, ElevationPatchSensor
from navrl.sensors.state import AttitudeSensor, GoalBearingSensor, OdometrySensor, TraversabilitySensor
from navrl.tasks import navigation as nav
from navrl.tasks.spawn import StartGoalSpawner, check_start_goal_config
from navrl.worlds.generators import TerrainConfig
from navrl.worlds.pool import WorldPoolConfig
from navrl.worlds.sources import TerrainWorlds
from navrl.worlds.terrain import Terrain

SENSING = ("zero", "immediate", "local-centered", "local-ahead")
DYNAMICS = ("kinematic", "slip", "mujoco")
ODOM_SUFFIX = "+odom"
"""Appended to a sensing mode (``local-ahead+odom``): seed 000's extended architecture's inputs."""


@dataclass(frozen=True)
class RoughTerrainConfig:
    """Everything that defines ``navrl/RoughTerrain-v0``; defaults are seed 000's set-up."""

    sensing: str = "local-ahead"
    """'zero', 'immediate', 'local-centered' or 'local-ahead', each optionally with '+odom' (env docstring)."""
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    """World generator (200 m x 200 m Gaussian hills, 0.1 m cells)."""
    pool: WorldPoolConfig = field(default_factory=WorldPoolConfig)
    """How many worlds a batch shares and how often they change."""
    vehicle: GridYawVehicleConfig = field(default_factory=GridYawVehicleConfig)
    """Step sizes and wheel footprint."""
    patch: ElevationPatchConfig = field(default_factory=ElevationPatchConfig)
    """Elevation patch of the local sensing modes (its placement follows ``sensing``)."""
    dynamics: str = "kinematic"
    """'kinematic' (seed 000's grid-yaw steps), 'slip' (traction-limited, numba) or 'mujoco' (MuJoCo)."""
    physics: VehiclePhysicsConfig = field(default_factory=VehiclePhysicsConfig)
    """Mass, friction and simulation settings of the 'slip' and 'mujoco' dynamics."""
    goal_distance_m: tuple[float, float] = (10.0, 30.0)
    """Range of the start-goal distance [m]."""
    goal_tolerance_m: float = 1.0
    """Success radius epsilon around the goal [m]."""
    edge_margin_m: float = 5.0
    """Starts and goals keep at least this distance from the map edge [m]."""
    max_tilt_deg: float = 60.0
    """Safety limit on |roll| and |pitch| [deg] (seed 000: 60)."""
    start_max_tilt_deg: float = 20.0
    """Starts and goals are drawn where the vehicle tilts less than this [deg], in [1, max_tilt_deg]."""
    rings: int = 10
    """Number of reward rings around the goal."""
    ring_spacing_m: float = 3.0
    """Radial distance between rings [m]."""
    ring_reward: float = 1.0
    """R_ring: reward for entering the outermost ring."""
    ring_alpha: float = 1.2
    """Each ring inward is worth ring_alpha times the one outside it (>= 1)."""
    goal_reward: float = 50.0
    """R_goal: reward for reaching the goal."""
    tip_over_penalty: float = 0.0
    """Subtracted on tip-over or leaving the map (0 in seed 000)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.sensing", self.sensing, (*SENSING, *(m + ODOM_SUFFIX for m in SENSING)))
        check_choice(f"{name}.dynamics", self.dynamics, DYNAMICS)
        check_nested(self)
        size = self.terrain.size_m
        crop = self.physics.hfield_crop_m
        if self.dynamics == "mujoco" and not 4.0 * self.vehicle.radius_m <= crop <= size:
            raise ValueError(
                f"{name}.physics.hfield_crop_m must be in [{4.0 * self.vehicle.radius_m:g}, {size:g}] "
                f"(twice the vehicle's diagonal up to the map size); got {crop!r}"
            )
        check_range(f"{name}.patch.size_m", self.patch.size_m, 0.0, size, low_open=True)
        check_start_goal_config(name, size, self.vehicle.radius_m, self.edge_margin_m, self.goal_tolerance_m,
                                self.goal_distance_m, size - 2 * self.edge_margin_m)  # fmt: skip
        check_range(f"{name}.max_tilt_deg", self.max_tilt_deg, 0.0, 90.0, low_open=True)
        # at least 1 deg: below it only flat ground would do, and none is left after the hills (5e-324 failed at reset)
        check_range(f"{name}.start_max_tilt_deg", self.start_max_tilt_deg, 1.0, max(1.0, self.max_tilt_deg))
        check_int(f"{name}.rings", self.rings, 1, 1000)
        check_range(f"{name}.ring_spacing_m", self.ring_spacing_m, 0.0, size, low_open=True)
        check_range(f"{name}.ring_reward", self.ring_reward, 0.0, MAX_REWARD)
        check_range(f"{name}.ring_alpha", self.ring_alpha, 1.0, 10.0)
        check_range(f"{name}.goal_reward", self.goal_reward, 0.0, MAX_REWARD)
        check_range(f"{name}.tip_over_penalty", self.tip_over_penalty, 0.0, MAX_REWARD)
        inner = math.log10(max(self.ring_reward, 1e-300)) + (self.rings - 1) * math.log10(self.ring_alpha)
        if inner > math.log10(MAX_REWARD):  # the innermost ring pays ring_reward * ring_alpha**(rings - 1)
            raise ValueError(
                f"{name}.rings={self.rings!r} with ring_alpha={self.ring_alpha!r} and ring_reward={self.ring_reward!r} "
                f"makes the innermost ring worth about 1e{inner:.0f}; at most {MAX_REWARD:g} "
                "(fewer rings or a ring_alpha nearer 1)"
            )

    @property
    def base_sensing(self) -> str:
        """``sensing`` without its ``+odom`` suffix."""
        return self.sensing.removesuffix(ODOM_SUFFIX)

    @property
    def uses_odometry(self) -> bool:
        return self.sensing.endswith(ODOM_SUFFIX)

    @property
    def uses_lookahead(self) -> bool:
        return self.base_sensing != "zero"

    @property
    def uses_patch(self) -> bool:
        return self.base_sensing.startswith("local")


def reward_terms(c: RoughTerrainConfig) -> list[RewardTerm]:
    """Seed 000's reward as terms."""
    rings = {
        "goal_tolerance": c.goal_tolerance_m,
        "spacing": c.ring_spacing_m,
        "rings": c.rings,
        "alpha": c.ring_alpha,
    }
    return [
        RewardTerm("rings", nav.ring_crossing, weight=c.ring_reward, params=rings),
        RewardTerm("goal", nav.goal_reached, weight=c.goal_reward, params={"goal_tolerance": c.goal_tolerance_m}),
        RewardTerm(
            "tip_over", nav.tipped_or_off_map, weight=0.0 - c.tip_over_penalty, params={"max_tilt_deg": c.max_tilt_deg}
        ),
    ]


def termination_terms(c: RoughTerrainConfig) -> list[TerminationTerm]:
    """Failures first: a step that tips the vehicle over inside the goal radius is a failure."""
    return [
        TerminationTerm("off_map", nav.off_map),
        TerminationTerm("tip_over", nav.tipped_over, params={"max_tilt_deg": c.max_tilt_deg}),
        TerminationTerm("success", nav.goal_reached, params={"goal_tolerance": c.goal_tolerance_m}),
    ]


def recipe(c: RoughTerrainConfig, max_episode_steps: int) -> Recipe:
    """The parts of ``navrl/RoughTerrain-v0`` (``c.patch.placement`` already follows ``c.sensing``)."""
    sensors: list[Sensor] = [AttitudeSensor(), GoalBearingSensor()]
    if c.uses_lookahead:
        sensors.append(TraversabilitySensor())
    if c.uses_odometry:
        sensors.append(OdometrySensor())
    if c.uses_patch:
        sensors.append(ElevationPatchSensor(c.patch))
    return Recipe(
        worlds=TerrainWorlds(c.terrain, c.pool, max_episode_steps),
        robot=make_robot(c),
        sensors=sensors,
        rewards=reward_terms(c),
        terminations=termination_terms(c),
        spawner=StartGoalSpawner(c.edge_margin_m, c.goal_distance_m, c.start_max_tilt_deg, candidates=32, attempts=50),
        goal_tolerance_m=c.goal_tolerance_m,
    )


def make_robot(c: RoughTerrainConfig) -> GridYawRobot:
    """The grid-yaw vehicle of ``c.dynamics`` (MuJoCo is imported only for 'mujoco')."""
    tilt = c.max_tilt_deg if c.uses_lookahead else None
    if c.dynamics == "slip":
        return SlipRobot(c.vehicle, c.physics, lookahead_tilt_deg=tilt)
    if c.dynamics == "mujoco":
        from navrl.robots.mujoco_vehicle import MujocoRobot

        return MujocoRobot(c.vehicle, c.physics, lookahead_tilt_deg=tilt)
    return GridYawRobot(c.vehicle, lookahead_tilt_deg=tilt)


class RoughTerrainEnv(ComposedEnv):
    """Batched ``navrl/RoughTerrain-v0`` (see the module docstring, which is its spec)."""

    def __init__(
        self,
        num_envs: int = 1,
        *,
        config: RoughTerrainConfig | dict[str, Any] | None = None,
        max_episode_steps: int = 1500,
        render_mode: str | None = None,
        **fields: Any,
    ) -> None:
        cfg = build(RoughTerrainConfig, config)
        if fields:
            cfg = replace(cfg, **fields)
        if cfg.uses_patch:
            placement = "centered" if cfg.base_sensing == "local-centered" else "ahead"
            cfg = dataclasses.replace(cfg, patch=dataclasses.replace(cfg.patch, placement=placement))
        super().__init__(num_envs, cfg, recipe(cfg, max_episode_steps), max_episode_steps, render_mode)
        assert isinstance(self.worlds, TerrainWorlds)
        self.pool = self.worlds.pool
        """The world pool the batch shares."""

    def planner_info(self) -> dict[str, Any]:
        """Privileged state for classical planners (module docstring, ``## Recipe``); seed 000's
        ego-graph reads the terrain only where its expansion reaches; A* reads the whole map."""
        return {**super().planner_info(), "max_tilt_deg": self.config.max_tilt_deg}

    def terrain_of(self, row: int) -> Terrain:
        """The :class:`~navrl.worlds.terrain.Terrain` robot ``row`` drives on (privileged)."""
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
            ring_radii=c.goal_tolerance_m + c.ring_spacing_m * np.arange(1, c.rings + 1, dtype=np.float64),
            goal_tolerance=c.goal_tolerance_m,
            footprint=(c.vehicle.length_m, c.vehicle.width_m),
            sensed=sensed(self, row),
        )


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(RoughTerrainEnv(num_envs=1, **kwargs))
