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

## Version History
- v0: first version (issue 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.batched_env import BatchedEnv, Obs
from navrl.core.config import build, check_choice, check_interval, check_range, replace
from navrl.core.single import SingleEnv
from navrl.envs.rough_terrain import _row_options
from navrl.robots.diff_drive import DiffDriveConfig, drive, scaled_attitude
from navrl.sensors.goal import goal_bearing
from navrl.sensors.lidar3d import Lidar3DConfig, cast_lidar
from navrl.worlds.generators import PerlinConfig, TerrainConfig
from navrl.worlds.pool import WorldPool, WorldPoolConfig

SENSING = ("lidar", "zero", "lidar-body", "zero-body")
STUCK_MODES = ("displacement", "progress", "off")
OUTCOMES = ("running", "off_map", "tip_over", "success", "stuck", "timeout")
"""Outcome names by code, in priority order (a failure beats success in the same step)."""
_SPAWN_CANDIDATES = 64
_SPAWN_ATTEMPTS = 60
_DISTANCE_NORM_M = 100.0
_Z_BOUND_M = 1000.0  # heights are clipped to +-this in observations (terrains stay far inside)


def moose_terrain() -> TerrainConfig:
    """Seed 003's map: 200 x 200 cells of 1 m, one octave of Perlin noise."""
    return TerrainConfig(
        kind="perlin", size_m=200.0, cell_m=1.0, perlin=PerlinConfig(amplitude_m=10.0, frequency_per_m=0.04, octaves=1)
    )


@dataclass(frozen=True)
class CurriculumConfig:
    """Stages of growing goal distance and terrain steepness, advanced by the batch's success rate."""

    enabled: bool = False
    """Off by default (seed 003 trained without one; it proposed it)."""
    goal_distance_max_m: tuple[float, ...] = (10.0, 20.0, 40.0, 80.0, 190.0)
    """Largest goal distance of each stage [m]; the smallest is min(goal_distance_m min, half of it)."""
    terrain_scale: tuple[float, ...] = (0.25, 0.5, 0.75, 1.0, 1.0)
    """Height scale of the worlds in each stage [-], in [0, 1] (scales tan of every slope)."""
    promote_success: float = 0.7
    """Advance when the success rate over the last ``window_episodes`` of a stage reaches this, in (0, 1]."""
    window_episodes: int = 200
    """Episodes of the current stage the success rate is measured over, in [1, 100000]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if not isinstance(self.enabled, bool):
            raise ValueError(f"{name}.enabled must be true or false; got {self.enabled!r}")
        d, s = self.goal_distance_max_m, self.terrain_scale
        if not isinstance(d, tuple | list) or not isinstance(s, tuple | list) or not 1 <= len(d) == len(s) <= 64:
            raise ValueError(
                f"{name}.goal_distance_max_m and terrain_scale must be tuples of equal length in [1, 64]; "
                f"got {d!r}, {s!r}"
            )
        for k, v in enumerate(d):
            check_range(f"{name}.goal_distance_max_m[{k}]", v, 0.0, 2000.0, low_open=True)
        for k, v in enumerate(s):
            check_range(f"{name}.terrain_scale[{k}]", v, 0.0, 1.0)
        check_range(f"{name}.promote_success", self.promote_success, 0.0, 1.0, low_open=True)
        w = self.window_episodes
        if not isinstance(w, int | np.integer) or isinstance(w, bool) or not 1 <= w <= 100_000:
            raise ValueError(f"{name}.window_episodes must be an integer in [1, 100000]; got {w!r}")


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
    """Starts and goals are drawn where the robot's roll and pitch are below this [deg]."""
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
        for sub, cls in (
            ("terrain", TerrainConfig),
            ("pool", WorldPoolConfig),
            ("vehicle", DiffDriveConfig),
            ("lidar", Lidar3DConfig),
            ("curriculum", CurriculumConfig),
        ):
            if not isinstance(getattr(self, sub), cls):
                raise ValueError(f"{name}.{sub} must be a {cls.__name__}; got {getattr(self, sub)!r}")
        size = self.terrain.size_m
        check_range(f"{name}.edge_margin_m", self.edge_margin_m, self.vehicle.radius_m, 0.5 * size, high_open=True)
        check_range(f"{name}.goal_tolerance_m", self.goal_tolerance_m, 0.0, size, low_open=True)
        check_interval(f"{name}.goal_distance_m", self.goal_distance_m, self.goal_tolerance_m, size)
        if self.goal_distance_m[0] <= self.goal_tolerance_m:
            raise ValueError(
                f"{name}.goal_distance_m must start beyond goal_tolerance_m ({self.goal_tolerance_m}); "
                f"got {self.goal_distance_m!r}"
            )
        check_range(f"{name}.start_max_tilt_deg", self.start_max_tilt_deg, 0.0, 90.0, low_open=True)
        for f in ("goal_reward_base", "progress_scale", "failure_penalty", "shaping_weight"):
            check_range(f"{name}.{f}", getattr(self, f), 0.0, 1000.0)
        dt = self.vehicle.step_duration_s
        check_range(f"{name}.stuck_window_s", self.stuck_window_s, dt, 3600.0)
        check_range(f"{name}.stuck_distance_m", self.stuck_distance_m, 0.0, 1000.0, low_open=True)
        check_range(f"{name}.stuck_progress_window_s", self.stuck_progress_window_s, dt, 3600.0)
        check_range(f"{name}.stuck_progress_m", self.stuck_progress_m, 0.0, 1000.0, low_open=True)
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


class MooseEnv(BatchedEnv):
    """Batched ``navrl/Moose-v0`` (see the module docstring, which is its spec)."""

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
        self.config = cfg
        action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        super().__init__(num_envs, _observation_space(cfg), action_space, max_episode_steps, render_mode)
        self.pool = WorldPool(cfg.terrain, cfg.pool, max_episode_steps)
        v = cfg.vehicle
        self._dt = v.step_duration_s
        self._edge = v.radius_m
        self._directions = cfg.lidar.directions()
        n = self.num_envs
        self.pose = np.zeros((n, 3))
        """(x [m], y [m], yaw [rad]) of every robot."""
        self.goal = np.zeros((n, 2))
        self.goal_z = np.zeros(n)
        self.height = np.zeros(n)
        self.roll = np.zeros(n)
        self.pitch = np.zeros(n)
        self.distance = np.zeros(n)
        self.d_min = np.zeros(n)
        """Smallest distance to the goal so far in the episode [m] (seed 003's d_min)."""
        self.scale = np.ones(n)
        """Height scale of every robot's world (1 unless a curriculum stage is gentler)."""
        self.world = np.zeros(n, np.int64)
        self.outcome = np.zeros(n, np.int8)
        self.planned_distance = np.zeros(n)
        self.travelled = np.zeros(n)
        self.blocked = np.zeros(n, np.int64)
        """Sub-steps of the last action refused because the incline ahead was too steep."""
        self.episode_stage = np.zeros(n, np.int64)
        """Curriculum stage each robot's episode was drawn at."""
        self.reward_terms: dict[str, NDArray[np.float32]] = {}
        self._lidar = np.zeros((n, cfg.lidar.beams), np.float32)
        w = cfg.stuck_window_steps
        self._track = np.zeros((n, w + 1, 2))  # ring buffer of the last w + 1 positions
        self._progress_ref = np.zeros(n)
        self._progress_t = np.zeros(n, np.int64)
        self.curriculum_stage = 0 if cfg.curriculum.enabled else len(cfg.curriculum.goal_distance_max_m) - 1
        """Current curriculum stage (the last one, i.e. the full task, when the curriculum is off)."""
        self._stage_results: list[bool] = []
        self.stage_log: list[tuple[int, int]] = []
        """(batch step, new stage) of every promotion."""
        self._trail: list[tuple[float, float]] = []

    # ------------------------------------------------------------------ episodes
    def _stage_params(self) -> tuple[tuple[float, float], float]:
        c = self.config
        if not c.curriculum.enabled:
            return c.goal_distance_m, 1.0
        k = self.curriculum_stage
        hi = min(c.curriculum.goal_distance_max_m[k], c.goal_distance_m[1])
        lo = min(c.goal_distance_m[0], 0.5 * hi)
        return (max(lo, 1.01 * c.goal_tolerance_m), hi), float(c.curriculum.terrain_scale[k])

    def _reset_rows(self, rows: NDArray[np.int64], options: dict[str, Any] | None) -> None:
        """New episodes for ``rows``: a world, then start/goal candidates until one pair is level.

        Row i draws, from its own generator only and always in this order: a pool slot, then
        blocks of candidates (as ``navrl/RoughTerrain-v0``).
        """
        c = self.config
        opts = _row_options(options or {}, self.num_envs)
        (d_lo, d_hi), scale = self._stage_params()
        self.scale[rows] = scale
        self.episode_stage[rows] = self.curriculum_stage
        for i in rows:
            slot = int(self.row_rng(int(i)).integers(c.pool.size))
            if "world" in opts:
                self.world[i] = self.pool.acquire_world(int(opts["world"][i]), np.delete(self.world, i))
            else:
                self.world[i] = self.pool.acquire_slot(slot, self.step_count)
        pending = rows
        if "start" in opts and "goal" in opts:
            self.pose[rows], self.goal[rows] = opts["start"][rows], opts["goal"][rows]
            pending = rows[:0]
        lo, hi = c.edge_margin_m, self.pool.size_m - c.edge_margin_m
        k = _SPAWN_CANDIDATES
        for _ in range(_SPAWN_ATTEMPTS):
            if pending.size == 0:
                break
            u = np.stack([self.row_rng(int(i)).random((k, 5)) for i in pending])
            start = np.stack([lo + (hi - lo) * u[..., 0], lo + (hi - lo) * u[..., 1], np.pi * (2 * u[..., 2] - 1)], -1)
            if "start" in opts:
                start[:] = opts["start"][pending, None]
            d, bearing = d_lo + (d_hi - d_lo) * u[..., 3], np.pi * (2 * u[..., 4] - 1)
            goal = np.stack([start[..., 0] + d * np.cos(bearing), start[..., 1] + d * np.sin(bearing)], -1)
            if "goal" in opts:
                goal[:] = opts["goal"][pending, None]
                bearing = np.arctan2(goal[..., 1] - start[..., 1], goal[..., 0] - start[..., 0])
            world = np.repeat(self.world[pending], k)
            sc = np.repeat(self.scale[pending], k)
            ok = np.all((goal >= lo) & (goal <= hi), axis=-1)
            ok &= self._level(world, sc, start.reshape(-1, 3)).reshape(ok.shape)
            ok &= self._level(world, sc, np.concatenate([goal, bearing[..., None]], -1).reshape(-1, 3)).reshape(
                ok.shape
            )
            found = ok.any(axis=1)
            first = np.argmax(ok, axis=1)[found]
            self.pose[pending[found]] = start[found, first]
            self.goal[pending[found]] = goal[found, first]
            pending = pending[~found]
        if pending.size:
            raise RuntimeError(
                f"no start/goal pair with tilt below start_max_tilt_deg={c.start_max_tilt_deg} found on world "
                f"{self.pool.world_id_at(int(self.world[pending[0]]))}; the terrain is too rough for this config"
            )
        self._check_on_map(rows)
        self.outcome[rows] = 0
        self.travelled[rows] = 0.0
        self.blocked[rows] = 0
        pose = self.pose[rows]
        self.roll[rows], self.pitch[rows], self.height[rows] = self._attitude(
            self.world[rows], self.scale[rows], pose[:, 0], pose[:, 1], pose[:, 2]
        )
        goal = self.goal[rows]
        self.goal_z[rows] = self._attitude(self.world[rows], self.scale[rows], goal[:, 0], goal[:, 1], pose[:, 2])[2]
        self.distance[rows] = np.hypot(self.goal[rows, 0] - pose[:, 0], self.goal[rows, 1] - pose[:, 1])
        self.d_min[rows] = self.distance[rows]
        self.planned_distance[rows] = self.distance[rows]
        self._track[rows] = pose[:, None, :2]
        self._progress_ref[rows] = self.distance[rows]
        self._progress_t[rows] = 0
        if c.uses_lidar:
            self._lidar[rows] = self._cast(rows)
        if self.render_mode is not None and self.render_row in rows:
            self._trail = [(float(self.pose[self.render_row, 0]), float(self.pose[self.render_row, 1]))]

    def _level(
        self, world: NDArray[np.int64], scale: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> NDArray[np.bool_]:
        roll, pitch, _ = self._attitude(world, scale, poses[:, 0], poses[:, 1], poses[:, 2])
        limit = math.radians(self.config.start_max_tilt_deg)
        return (np.abs(roll) < limit) & (np.abs(pitch) < limit)

    def _check_on_map(self, rows: NDArray[np.int64]) -> None:
        lo, hi = self._edge, self.pool.size_m - self._edge
        for name, xy in (("start", self.pose[rows, :2]), ("goal", self.goal[rows])):
            bad = ~np.all((xy >= lo) & (xy <= hi), axis=1)
            if bad.any():
                k = int(np.argmax(bad))
                raise ValueError(
                    f"reset option {name}={xy[k].tolist()} of row {rows[k]} is not on the map [{lo:g}, {hi:g}]^2"
                )

    # ------------------------------------------------------------------ dynamics
    def _advance(self, actions: NDArray[np.float32]) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
        c, v, p = self.config, self.config.vehicle, self.pool
        xy_prev = self.pose[:, :2].copy()
        d_prev = self.distance
        x, y, yaw = (np.ascontiguousarray(self.pose[:, k]) for k in range(3))
        left = np.ascontiguousarray(actions[:, 0])
        right = np.ascontiguousarray(actions[:, 1])
        drive(p.stack, p.inv_cell, *p.origin, self.world, self.scale, x, y, yaw, left, right,
              v.max_wheel_speed_mps, v.track_m, math.radians(v.climb_limit_deg), self._dt, int(v.substeps),
              self.blocked)  # fmt: skip
        self.pose = np.stack([x, y, yaw], axis=1)
        self.roll, self.pitch, self.height = self._attitude(self.world, self.scale, x, y, yaw)
        self.distance = np.hypot(self.goal[:, 0] - x, self.goal[:, 1] - y)
        self.travelled += np.hypot(x - xy_prev[:, 0], y - xy_prev[:, 1])
        t = self.elapsed + 1  # steps taken in the episode, this one included

        # terminations, failures first
        lo, hi = self._edge, self.pool.size_m - self._edge
        on_map = (x >= lo) & (x <= hi) & (y >= lo) & (y <= hi)
        tipped = (np.abs(self.roll) >= math.radians(v.max_roll_deg)) | (
            np.abs(self.pitch) >= math.radians(v.max_pitch_deg)
        )
        success = self.distance <= c.goal_tolerance_m
        stuck = self._stuck(t)
        outcome = np.zeros(self.num_envs, np.int8)
        for code, fired in ((4, stuck), (3, success), (2, tipped), (1, ~on_map)):  # earlier codes win
            outcome[fired] = code
        terminated = outcome > 0
        timeout = ~terminated & (t >= self.max_episode_steps)
        self.outcome = outcome

        # seed 003 III-E, the first case that applies (failure before progress)
        goal_r = np.where(success & (outcome == 3), c.goal_reward_base + self.planned_distance / (t * self._dt), 0.0)
        failed = ((outcome > 0) & (outcome != 3)) | timeout
        penalty = np.where(failed, -c.failure_penalty, 0.0)
        improved = self.distance < self.d_min
        progress = np.where(
            improved & ~failed & (outcome != 3), c.progress_scale * (self.d_min - self.distance) / self._dt, 0.0
        )
        self.d_min = np.minimum(self.d_min, self.distance)
        terms = {"goal": goal_r, "progress": progress, "penalty": penalty}
        if c.shaping_weight > 0:
            terms["shaping"] = c.shaping_weight * (d_prev - self.distance)
        self.reward_terms = {k: val.astype(np.float32) for k, val in terms.items()}
        reward = np.zeros(self.num_envs, np.float32)
        for val in self.reward_terms.values():
            reward += val

        if c.curriculum.enabled:
            self._update_curriculum(terminated | timeout, outcome == 3)
        if c.uses_lidar:
            self._lidar = self._cast(None)
        if self.render_mode is not None:
            self._trail.append((float(self.pose[self.render_row, 0]), float(self.pose[self.render_row, 1])))
        return reward, terminated

    def _stuck(self, t: NDArray[np.int64]) -> NDArray[np.bool_]:
        c = self.config
        if c.stuck == "off":
            return np.zeros(self.num_envs, bool)
        if c.stuck == "displacement":
            w = c.stuck_window_steps
            slots = w + 1
            rows = np.arange(self.num_envs)
            self._track[rows, t % slots] = self.pose[:, :2]
            old = self._track[rows, (t - w) % slots]  # the position w steps ago (the start early on)
            moved = np.hypot(self.pose[:, 0] - old[:, 0], self.pose[:, 1] - old[:, 1])
            return (t >= w) & (moved < c.stuck_distance_m)
        better = self.distance <= self._progress_ref - c.stuck_progress_m
        self._progress_ref = np.where(better, self.distance, self._progress_ref)
        self._progress_t = np.where(better, t, self._progress_t)
        return t - self._progress_t >= c.stuck_progress_steps

    def _update_curriculum(self, done: NDArray[np.bool_], success: NDArray[np.bool_]) -> None:
        cur = self.config.curriculum
        last = len(cur.goal_distance_max_m) - 1
        if self.curriculum_stage >= last:
            return
        mine = done & (self.episode_stage == self.curriculum_stage)
        self._stage_results.extend(success[mine].tolist())
        if len(self._stage_results) > cur.window_episodes:
            del self._stage_results[: len(self._stage_results) - cur.window_episodes]
        if len(self._stage_results) >= cur.window_episodes and np.mean(self._stage_results) >= cur.promote_success:
            self.curriculum_stage += 1
            self._stage_results = []
            self.stage_log.append((self.step_count, self.curriculum_stage))

    def set_curriculum_stage(self, stage: int) -> None:
        """Jump to ``stage`` (for resuming a run); applies to episodes that start from now on."""
        last = len(self.config.curriculum.goal_distance_max_m) - 1
        if not isinstance(stage, int | np.integer) or not 0 <= stage <= last:
            raise ValueError(f"curriculum stage must be an integer in [0, {last}]; got {stage!r}")
        self.curriculum_stage = int(stage)
        self._stage_results = []

    def _attitude(
        self,
        world: NDArray[np.int64],
        scale: NDArray[np.float64],
        x: NDArray[np.float64],
        y: NDArray[np.float64],
        yaw: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        p = self.pool
        return scaled_attitude(p.stack, p.inv_cell, p.origin, world, scale, x, y, yaw, self.config.vehicle)

    def _cast(self, rows: NDArray[np.int64] | None) -> NDArray[np.float32]:
        sel = slice(None) if rows is None else rows
        lid, p = self.config.lidar, self.pool
        pose = self.pose[sel]
        out = np.empty((len(pose), lid.beams), np.float32)
        cast_lidar(p.stack, p.inv_cell, *p.origin, np.ascontiguousarray(self.world[sel]),
                   np.ascontiguousarray(self.scale[sel]), *(np.ascontiguousarray(pose[:, k]) for k in range(2)),
                   np.ascontiguousarray(self.height[sel]), np.ascontiguousarray(self.roll[sel]),
                   np.ascontiguousarray(self.pitch[sel]), np.ascontiguousarray(pose[:, 2]), self._directions,
                   lid.mount_height_m, lid.max_range_m, lid.no_hit_value, out)  # fmt: skip
        return out

    # ------------------------------------------------------------------ observations and info
    def _observe(self, rows: NDArray[np.int64] | None = None) -> Obs:
        sel = slice(None) if rows is None else rows
        pose, goal = self.pose[sel], self.goal[sel]
        if self.config.frame == "world":
            z, gz = (np.clip(v[sel], -_Z_BOUND_M, _Z_BOUND_M) for v in (self.height, self.goal_z))
            cols = [pose[:, 0], pose[:, 1], z, self.roll[sel], self.pitch[sel], pose[:, 2], goal[:, 0], goal[:, 1], gz]
        else:
            bearing = goal_bearing(pose[:, 0], pose[:, 1], pose[:, 2], goal[:, 0], goal[:, 1])
            d = self.distance[sel]
            dz = np.clip((self.goal_z[sel] - self.height[sel]) / np.maximum(d, 1.0), -1.0, 1.0)
            cols = [self.roll[sel], self.pitch[sel], np.cos(bearing), np.sin(bearing),
                    np.minimum(d, _DISTANCE_NORM_M) / _DISTANCE_NORM_M, dz]  # fmt: skip
        state = np.stack(cols, axis=1).astype(np.float32)
        if self.config.uses_lidar:
            state = np.concatenate([state, self._lidar[sel]], axis=1)
        return state

    def _episode_info(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        code = self.outcome[rows].copy()
        code[code == 0] = OUTCOMES.index("timeout")
        return {
            "is_success": code == OUTCOMES.index("success"),
            "outcome": np.array(OUTCOMES, dtype="<U8")[code],
            "planned_distance_m": self.planned_distance[rows].copy(),
            "travelled_distance_m": self.travelled[rows].copy(),
            "final_pose": self.pose[rows].copy(),
            "curriculum_stage": self.episode_stage[rows].copy(),
        }

    def _step_info(self, row: int) -> dict[str, Any]:
        return {
            "pose": self.pose[row].copy(),
            "goal": self.goal[row].copy(),
            "distance_to_goal": float(self.distance[row]),
            "roll": float(self.roll[row]),
            "pitch": float(self.pitch[row]),
            "world_id": self.pool.world_id_at(int(self.world[row])),
            "curriculum_stage": int(self.episode_stage[row]),
            "reward_terms": {k: float(v[row]) for k, v in self.reward_terms.items()},
        }

    def planner_info(self) -> dict[str, Any]:
        """Privileged state for classical planners (arrays over all rows; views, do not modify).

        Keys as :meth:`RoughTerrainEnv.planner_info` (``pose``, ``goal``, ``roll``, ``pitch``,
        ``new_episode``, ``world``, ``world_id``, ``heights``, ``cell_m``, ``origin``,
        ``map_size_m``, ``edge_m``, ``vehicle``, ``goal_tolerance_m``) with ``vehicle`` a
        :class:`DiffDriveConfig`, plus ``drive = "differential"`` (the action is ``[v_left,
        v_right]``), ``max_tilt_deg`` (the smaller tip-over limit), ``height_scale`` (N,) (the
        heights a robot drives on are ``heights * height_scale``) and ``dt`` [s].
        """
        p, v = self.pool, self.config.vehicle
        return {
            "pose": self.pose,
            "goal": self.goal,
            "roll": self.roll,
            "pitch": self.pitch,
            "new_episode": self.elapsed == 0,
            "world": self.world,
            "world_id": p._world_of[self.world],
            "heights": p.stack,
            "height_scale": self.scale,
            "cell_m": p.cell_m,
            "origin": p.origin,
            "map_size_m": p.size_m,
            "edge_m": self._edge,
            "vehicle": v,
            "drive": "differential",
            "dt": self._dt,
            "max_tilt_deg": min(v.max_roll_deg, v.max_pitch_deg),
            "goal_tolerance_m": self.config.goal_tolerance_m,
        }

    def terrain_of(self, row: int) -> Any:
        """The :class:`~navrl.worlds.terrain.Terrain` robot ``row`` drives on (privileged, unscaled)."""
        return self.pool.terrain(int(self.world[row]))

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        from navrl.viz.render import render_navigation

        c = self.config
        return render_navigation(
            self.terrain_of(row),
            pose=self.pose[row],
            goal=self.goal[row],
            trail=np.asarray(self._trail) if row == self.render_row and self._trail else self.pose[row : row + 1, :2],
            ring_radii=np.array([c.goal_tolerance_m]),
            goal_tolerance=c.goal_tolerance_m,
            footprint=(c.vehicle.length_m, c.vehicle.width_m),
        )


def _observation_space(c: MooseConfig) -> gym.spaces.Box:
    half, zmax = np.pi / 2, _Z_BOUND_M
    size = c.terrain.size_m
    if c.frame == "world":
        low = [0.0, 0.0, -zmax, -half, -half, -np.pi, 0.0, 0.0, -zmax]
        high = [size, size, zmax, half, half, np.pi, size, size, zmax]
    else:
        low = [-half, -half, -1.0, -1.0, 0.0, -1.0]
        high = [half, half, 1.0, 1.0, 1.0, 1.0]
    if c.uses_lidar:
        lo, hi = min(0.0, c.lidar.no_hit_value), max(1.0, c.lidar.no_hit_value)
        low += [lo] * c.lidar.beams
        high += [hi] * c.lidar.beams
    return gym.spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(MooseEnv(num_envs=1, **kwargs))
