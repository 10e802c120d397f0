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

## Version History
- v0: first version.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.batched_env import BatchedEnv, Obs
from navrl.core.config import build, check_choice, check_range, replace
from navrl.core.geometry import wrap_angle
from navrl.core.single import SingleEnv
from navrl.robots.unicycle import UnicycleConfig, clip_to_bounds, unicycle_step
from navrl.sensors.lidar2d import NO_HIT, Lidar2DConfig, cast_rays, min_pool
from navrl.tasks.terms import RewardTerm, TerminationTerm, compute_rewards, compute_terminations
from navrl.worlds.occupancy import OccupancyWorldConfig, disc_clearance, obstacle_cells, rasterize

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
OUTCOMES = ("running", "collision", "out_of_bounds", "success", "timeout")
"""Outcome names by code: termination terms 1..3 in priority order, then the time limit."""
STATE_COLUMNS = 5
"""Observation columns before the lidar: x, y, theta, v, omega."""
_SPAWN_CANDIDATES = 32
_SPAWN_ATTEMPTS = 50
_WORLD_IDS = 2**31
"""Training worlds are drawn from ids [0, 2^31) of the config's world seed."""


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
        rewards = ("goal_reward", "collision_penalty", "out_of_bounds_penalty", "step_penalty", "timeout_penalty")
        for reward in (*rewards, "progress_reward"):
            check_range(f"{name}.{reward}", getattr(self, reward), 0.0)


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


# ---------------------------------------------------------------------- task terms (seed 002, 3.1.2)
@dataclass
class LidarNavState:
    """What reward and termination terms see after a step (arrays of shape (N,))."""

    distance_prev: NDArray[np.float64]
    """Distance to the goal before the step [m]."""
    distance: NDArray[np.float64]
    """Distance to the goal [m]."""
    collided: NDArray[np.bool_]
    inside: NDArray[np.bool_]
    """The robot's disc stayed on the map."""
    reached: NDArray[np.bool_]
    """Within the goal tolerance."""
    last_step: NDArray[np.bool_]
    """This step reaches the step limit."""


def _collided(s: LidarNavState) -> NDArray[np.bool_]:
    return s.collided


def _out_of_bounds(s: LidarNavState) -> NDArray[np.bool_]:
    return ~s.inside & ~s.collided


def _success(s: LidarNavState) -> NDArray[np.bool_]:
    return s.reached & s.inside & ~s.collided


def _every_step(s: LidarNavState) -> NDArray[np.float64]:
    return np.ones_like(s.distance)


def _progress(s: LidarNavState) -> NDArray[np.float64]:
    return s.distance_prev - s.distance


def _timed_out(s: LidarNavState) -> NDArray[np.bool_]:
    return s.last_step & ~s.collided & s.inside & ~s.reached


def reward_terms(c: LidarNavConfig) -> list[RewardTerm]:
    return [
        RewardTerm("goal", _success, weight=c.goal_reward),
        RewardTerm("collision", _collided, weight=-c.collision_penalty),
        RewardTerm("out_of_bounds", _out_of_bounds, weight=-c.out_of_bounds_penalty),
        RewardTerm("step", _every_step, weight=-c.step_penalty),
        RewardTerm("timeout", _timed_out, weight=-c.timeout_penalty),
        RewardTerm("progress", _progress, weight=c.progress_reward),
    ]


def termination_terms() -> list[TerminationTerm]:
    """Failures first: a step that collides inside the goal radius is a collision."""
    return [
        TerminationTerm("collision", _collided),
        TerminationTerm("out_of_bounds", _out_of_bounds),
        TerminationTerm("success", _success),
    ]


class LidarNavEnv(BatchedEnv):
    """Batched ``navrl/LidarNav-v0`` (see the module docstring, which is its spec)."""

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
        self.config = cfg
        v, lidar = cfg.vehicle, cfg.lidar
        action_space = gym.spaces.Box(
            np.array([v.linear_speed_mps[0], -v.max_angular_speed_radps], np.float32),
            np.array([v.linear_speed_mps[1], v.max_angular_speed_radps], np.float32),
            dtype=np.float32,
        )
        super().__init__(num_envs, _observation_space(cfg), action_space, max_episode_steps, render_mode)
        self._rewards = reward_terms(cfg)
        self._terminations = termination_terms()
        self._factor = lidar.factor
        angles = lidar.beam_angles()
        self._cos_beam, self._sin_beam = np.cos(angles), np.sin(angles)
        n, (ny, nx), k = self.num_envs, cfg.world.shape, cfg.world.obstacles
        self._rows = np.arange(n, dtype=np.int64)
        self.grids = np.zeros((n, ny, nx), np.uint8)
        """Occupancy grid of every robot's world, ``grids[i, iy, ix]`` (1 = obstacle)."""
        self.obstacles = np.zeros((n, k, 4), np.int64)
        """Obstacle rectangles of every robot's world in cells: ix0, iy0, ix1, iy1 (end exclusive)."""
        self.world_id = np.zeros(n, np.int64)
        self.pose = np.zeros((n, 3))
        """(x [m], y [m], theta [rad]) of every robot."""
        self.velocity = np.zeros((n, 2))
        """Last commanded (v [m/s], omega [rad/s])."""
        self.goal = np.tile(np.asarray(cfg.goal_xy, np.float64), (n, 1))
        self.distance = np.zeros(n)
        self.outcome = np.zeros(n, np.int8)
        self.planned_distance = np.zeros(n)
        """Straight-line start-goal distance of the current episode [m]."""
        self.travelled = np.zeros(n)
        """Distance driven in the current episode [m]."""
        self.ranges = np.zeros((n, lidar.num_beams), np.float32)
        """Raw lidar ranges of every beam [m] (-1: no hit), before any down-sampling."""
        self.scan = np.zeros((n, lidar.outputs), np.float32)
        """The lidar part of the observation (down-sampled when asked)."""
        self.reward_terms: dict[str, NDArray[np.float32]] = {}
        self._trail: list[tuple[float, float]] = []

    # ------------------------------------------------------------------ episodes
    def _reset_rows(self, rows: NDArray[np.int64], options: dict[str, Any] | None) -> None:
        """New episodes for ``rows``: a world id, then blocks of start candidates until one is free.

        Row i draws, from its own generator only and in this order: a world id (unless given),
        then blocks of start candidates (unless given); all rows are checked in one kernel call.
        """
        c, w = self.config, self.config.world
        opts = _row_options(options or {}, self.num_envs)
        if "goal" in opts and not np.allclose(opts["goal"][rows], c.goal_xy):
            raise ValueError(
                f"reset option 'goal' must be the env's goal_xy {c.goal_xy}; got {opts['goal'][rows][0].tolist()}"
            )
        for i in rows.tolist():
            wid = int(opts["world"][i]) if "world" in opts else int(self.row_rng(i).integers(_WORLD_IDS))
            self.world_id[i] = wid
            self.obstacles[i] = obstacle_cells(w, wid, c.goal_xy)
        rasterize(self.grids, rows, self.obstacles[rows])
        if "start" in opts:
            self.pose[rows] = opts["start"][rows]
            self._check_start(rows)
        else:
            self._draw_starts(rows)
        self.velocity[rows] = 0.0
        self.outcome[rows] = 0
        self.travelled[rows] = 0.0
        self.distance[rows] = np.hypot(*(self.goal[rows] - self.pose[rows, :2]).T)
        self.planned_distance[rows] = self.distance[rows]
        self._sense(rows)
        if self.render_mode is not None and self.render_row in rows:
            self._trail = [(float(self.pose[self.render_row, 0]), float(self.pose[self.render_row, 1]))]

    def _draw_starts(self, rows: NDArray[np.int64]) -> None:
        c = self.config
        x0, y0, x1, y1 = c.world.bounds_m
        pad, k = c.edge_padding_m, _SPAWN_CANDIDATES
        pending = rows
        for _ in range(_SPAWN_ATTEMPTS):
            if pending.size == 0:
                return
            u = np.stack([self.row_rng(int(i)).random((k, 3)) for i in pending])  # (rows, candidates, 3)
            x = x0 + pad + (x1 - x0 - 2 * pad) * u[..., 0]
            y = y0 + pad + (y1 - y0 - 2 * pad) * u[..., 1]
            theta = math.pi * (2 * u[..., 2] - 1)
            ok = np.hypot(x - c.goal_xy[0], y - c.goal_xy[1]) >= c.centre_padding_m
            ok &= self._free(np.repeat(pending, k), x.ravel(), y.ravel()).reshape(ok.shape)
            found = ok.any(axis=1)
            first = np.argmax(ok, axis=1)[found]
            picked = pending[found]
            self.pose[picked] = np.stack([x[found, first], y[found, first], theta[found, first]], axis=1)
            pending = pending[~found]
        if pending.size:
            raise RuntimeError(
                f"no free start found in world {int(self.world_id[pending[0]])}: the obstacles leave no room "
                f"{c.centre_padding_m} m from the goal and {c.edge_padding_m} m from the edge"
            )

    def _check_start(self, rows: NDArray[np.int64]) -> None:
        x0, y0, x1, y1 = self.config.world.bounds_m
        r = self.config.vehicle.radius_m
        xy = self.pose[rows, :2]
        bad = ~((xy[:, 0] >= x0 + r) & (xy[:, 0] <= x1 - r) & (xy[:, 1] >= y0 + r) & (xy[:, 1] <= y1 - r))
        bad |= ~self._free(rows, xy[:, 0].copy(), xy[:, 1].copy())
        if bad.any():
            k = int(np.argmax(bad))
            raise ValueError(
                f"reset option start={self.pose[rows[k]].tolist()} of row {rows[k]} is off the map or on an obstacle "
                f"of world {int(self.world_id[rows[k]])}"
            )
        self.pose[rows, 2] = wrap_angle(self.pose[rows, 2])

    def _free(self, world: NDArray[np.int64], x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_]:
        w = self.config.world
        out = np.empty(len(x), np.bool_)
        disc_clearance(self.grids, world, x, y, self.config.vehicle.radius_m, *w.origin, w.resolution_m, out)
        return out

    # ------------------------------------------------------------------ dynamics
    def _advance(self, actions: NDArray[np.float32]) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
        c = self.config
        v = actions[:, 0].astype(np.float64)
        omega = actions[:, 1].astype(np.float64)
        x, y, theta = unicycle_step(
            self.pose[:, 0], self.pose[:, 1], self.pose[:, 2], v, omega, c.vehicle.step_duration_s
        )
        x, y, inside = clip_to_bounds(x, y, c.world.bounds_m, c.vehicle.radius_m)  # eqs. 3.6-3.7
        self.travelled += np.hypot(x - self.pose[:, 0], y - self.pose[:, 1])
        self.pose = np.stack([x, y, theta], axis=1)
        self.velocity = np.stack([v, omega], axis=1)
        distance_prev = self.distance
        self.distance = np.hypot(self.goal[:, 0] - x, self.goal[:, 1] - y)
        state = LidarNavState(
            distance_prev=distance_prev,
            distance=self.distance,
            collided=~self._free(self._rows, x, y),
            inside=inside,
            reached=self.distance <= c.goal_tolerance_m,
            last_step=self.elapsed + 1 >= self.max_episode_steps,
        )
        # compute_* read only ``state.distance`` besides what the terms read; terms.py types them for terrain
        reward, self.reward_terms = compute_rewards(self._rewards, state)  # type: ignore[arg-type]
        terminated, self.outcome = compute_terminations(self._terminations, state)  # type: ignore[arg-type]
        self._sense(None)
        if self.render_mode is not None:
            self._trail.append((float(x[self.render_row]), float(y[self.render_row])))
        return reward, terminated

    def _sense(self, rows: NDArray[np.int64] | None) -> None:
        """Lidar of ``rows`` (all when None): raw ranges, then the observed (pooled) scan."""
        c, w = self.config, self.config.world
        sel = self._rows if rows is None else rows
        pose = self.pose[sel]
        ranges = np.full((len(sel), c.lidar.num_beams), NO_HIT, np.float32)
        # Only robots with an obstacle within range need a cast (about half of them with 15 obstacles).
        near = np.flatnonzero(self._nearest_obstacle(sel, pose) <= c.lidar.max_range_m)
        if near.size:
            x, y, theta = (np.ascontiguousarray(pose[near, j]) for j in range(3))
            out = np.empty((near.size, c.lidar.num_beams), np.float32)
            cast_rays(self.grids, sel[near], x, y, theta, self._cos_beam, self._sin_beam, c.lidar.max_range_m,
                      *w.origin, w.resolution_m, out)  # fmt: skip
            ranges[near] = out
        if self._factor > 1:
            scan = np.empty((len(sel), c.lidar.outputs), np.float32)
            min_pool(ranges, self._factor, c.lidar.max_range_m, scan)
        else:
            scan = ranges
        if rows is None:
            self.ranges, self.scan = ranges, scan
        else:
            self.ranges[rows], self.scan[rows] = ranges, scan

    def _nearest_obstacle(self, rows: NDArray[np.int64], pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """Distance [m] from each robot of ``rows`` to its nearest obstacle rectangle (inf without any)."""
        if self.obstacles.shape[1] == 0:
            return np.full(len(rows), np.inf)
        w = self.config.world
        rect = self.obstacles[rows] * w.resolution_m  # (m, K, 4) in metres from the origin
        px = (pose[:, 0] - w.origin[0])[:, None]
        py = (pose[:, 1] - w.origin[1])[:, None]
        dx = np.maximum(np.maximum(rect[..., 0] - px, 0.0), px - rect[..., 2])
        dy = np.maximum(np.maximum(rect[..., 1] - py, 0.0), py - rect[..., 3])
        return np.sqrt((dx * dx + dy * dy).min(axis=1))

    # ------------------------------------------------------------------ observations and info
    def _observe(self, rows: NDArray[np.int64] | None = None) -> Obs:
        sel = slice(None) if rows is None else rows
        scan = self.scan[sel]
        obs = np.empty((len(scan), STATE_COLUMNS + scan.shape[1]), np.float32)
        obs[:, 0:3] = self.pose[sel]
        obs[:, 3:5] = self.velocity[sel]
        obs[:, STATE_COLUMNS:] = scan
        return obs

    def _episode_info(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        code = self.outcome[rows].copy()
        code[code == 0] = OUTCOMES.index("timeout")
        return {
            "is_success": code == OUTCOMES.index("success"),
            "outcome": np.array(OUTCOMES, dtype="<U13")[code],
            "planned_distance_m": self.planned_distance[rows].copy(),
            "travelled_distance_m": self.travelled[rows].copy(),
            "final_pose": self.pose[rows].copy(),
            "world_id": self.world_id[rows].copy(),
        }

    def _step_info(self, row: int) -> dict[str, Any]:
        return {
            "pose": self.pose[row].copy(),
            "velocity": self.velocity[row].copy(),
            "distance_to_goal": float(self.distance[row]),
            "world_id": int(self.world_id[row]),
            "reward_terms": {k: float(v[row]) for k, v in self.reward_terms.items()},
        }

    def planner_info(self) -> dict[str, Any]:
        """State for classical planners (arrays over all rows; views, do not modify).

        Keys: ``pose`` (N, 3) x, y, theta (also observation columns 0-2); ``velocity`` (N, 2) the
        last command; ``goal`` (N, 2); ``new_episode`` (N,) rows whose episode began since the
        last step; ``lidar_angles`` (n,) direction of every observed lidar value relative to the
        heading [rad]; ``lidar_columns`` (first, end) of the lidar in the observation;
        ``lidar_sector_rad`` the width a down-sampled value covers (0 for raw beams);
        ``max_range_m``; ``vehicle`` (:class:`UnicycleConfig`); ``goal_tolerance_m``;
        ``bounds_m``. Privileged (a planner that reads them says so): ``grids`` (N, H, W) and
        ``resolution_m``.
        """
        c = self.config
        return {
            "pose": self.pose,
            "velocity": self.velocity,
            "goal": self.goal,
            "new_episode": self.elapsed == 0,
            "lidar_angles": c.lidar.output_angles(),
            "lidar_columns": (STATE_COLUMNS, STATE_COLUMNS + c.lidar.outputs),
            "lidar_sector_rad": 2 * math.pi * self._factor / c.lidar.num_beams if self._factor > 1 else 0.0,
            "max_range_m": c.lidar.max_range_m,
            "vehicle": c.vehicle,
            "goal_tolerance_m": c.goal_tolerance_m,
            "bounds_m": c.world.bounds_m,
            "grids": self.grids,
            "resolution_m": c.world.resolution_m,
        }

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        from navrl.viz.occupancy import render_occupancy

        c = self.config
        trail = np.asarray(self._trail) if row == self.render_row and self._trail else self.pose[row : row + 1, :2]
        return render_occupancy(
            self.grids[row],
            c.world.bounds_m,
            pose=self.pose[row],
            goal=self.goal[row],
            goal_tolerance=c.goal_tolerance_m,
            ranges=self.ranges[row],
            beam_angles=c.lidar.beam_angles(),
            max_range=c.lidar.max_range_m,
            trail=trail,
        )


def _observation_space(c: LidarNavConfig) -> gym.spaces.Box:
    x0, y0, x1, y1 = c.world.bounds_m
    v = c.vehicle
    n = c.lidar.outputs
    low = [x0, y0, -math.pi, v.linear_speed_mps[0], -v.max_angular_speed_radps] + [-1.0] * n
    high = [x1, y1, math.pi, v.linear_speed_mps[1], v.max_angular_speed_radps] + [c.lidar.max_range_m] * n
    return gym.spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)


def _row_options(options: dict[str, Any], n: int) -> dict[str, NDArray[Any]]:
    """Per-row arrays of the reset options; a single value applies to every row."""
    shapes = {"world": (), "start": (3,), "goal": (2,)}
    unknown = sorted(set(options) - set(shapes))
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; allowed: {sorted(shapes)}")
    out = {}
    for key, shape in shapes.items():
        if key not in options:
            continue
        v = np.asarray(options[key], np.float64 if key != "world" else np.int64)
        if v.shape == shape:
            v = np.broadcast_to(v, (n, *shape))
        if v.shape != (n, *shape) or not np.all(np.isfinite(v)):
            raise ValueError(f"reset option {key!r} must be finite with shape {shape} or {(n, *shape)}; got {v.shape}")
        if key == "world" and (v < 0).any():
            raise ValueError(f"reset option 'world' must hold ids >= 0; got {v.min()}")
        out[key] = v
    return out


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(LidarNavEnv(num_envs=1, **kwargs))
