"""``navrl/RoughTerrain-v0``: safe local planning of a ground vehicle on unknown rough terrain (seed 000).

A kinematic ground vehicle drives on a 200 m x 200 m terrain of random Gaussian hills and
valleys from a random start to a random goal; it knows only the angle to the goal relative to its
heading, its roll and pitch, and — depending on ``sensing`` — a one-step look-ahead of which
actions are safe and a 3.2 m x 3.2 m elevation patch around or ahead of it.

## Action Space
``Discrete(3)``: ``0`` forward (``vehicle.forward_step_m`` = 0.2 m), ``1`` turn right, ``2`` turn
left (``vehicle.turn_step_deg`` = 15 deg, then ``vehicle.turn_advance_m`` = 0.1 m along the new
heading). See :mod:`navrl.robots.grid_yaw`.

## Observation Space
Chosen by ``sensing`` (seed 000, "x-range sensing input"); angles in radians:

| sensing | space | content |
|---|---|---|
| ``zero`` | ``Box(3)`` | roll [-pi/2, pi/2], pitch [-pi/2, pi/2], angle to goal [-pi, pi] |
| ``immediate`` | ``Box(6)`` | the above, then traversability of forward, right, left in {0, 1} |
| ``local-centered`` | ``Dict`` | ``state``: the ``Box(6)`` above; ``patch``: ``Box(-4, 4, (1, 32, 32))`` |
| ``local-ahead`` | ``Dict`` | as ``local-centered`` |

The patch holds terrain heights [m] relative to the vehicle on a 3.2 m square, 0.1 m apart,
centred on the vehicle (``local-centered``) or ahead of it (``local-ahead``), read at the nearest
terrain grid point (``patch={"interpolation": "bilinear"}`` for the interpolated surface).

Roll is positive when the left side is up, pitch when the nose is down (FLU body frame). An
action is traversable when the pose it leads to keeps the whole footprint on the map and
``|roll|, |pitch| < max_tilt_deg``. Patch layout: :mod:`navrl.sensors.elevation_patch`.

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
a batch: arrays with one entry per row); this is how test sets are run.

## Episode End
Terminated on success (distance to the goal <= ``goal_tolerance_m``, 1 m), tip-over
(``|roll|`` or ``|pitch|`` >= ``max_tilt_deg``, 60 deg) or leaving the map; truncated after
``max_episode_steps`` (1,500). ``info["outcome"]`` at the end is ``success``, ``tip_over``,
``off_map`` or ``timeout``; ``info["is_success"]`` is true on success.

## Arguments
``gymnasium.make("navrl/RoughTerrain-v0", sensing="local-ahead", terrain={...}, ...)``: every field
of :class:`RoughTerrainConfig` as a keyword (nested configs as dicts), or ``config=`` a whole one.
``navrl.make_vec(id, num_envs=N, ...)`` gives the batched :class:`RoughTerrainEnv`.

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
from navrl.core.config import build, check_choice, check_interval, check_range, replace
from navrl.core.single import SingleEnv
from navrl.robots.grid_yaw import GridYawVehicleConfig, attitude, next_pose
from navrl.sensors.elevation_patch import ElevationPatchConfig, sample_patch
from navrl.sensors.goal import goal_bearing
from navrl.tasks import navigation as nav
from navrl.tasks.terms import RewardTerm, TaskState, TerminationTerm, compute_rewards, compute_terminations
from navrl.worlds.generators import TerrainConfig
from navrl.worlds.pool import WorldPool, WorldPoolConfig

SENSING = ("zero", "immediate", "local-centered", "local-ahead")
OUTCOMES = ("running", "off_map", "tip_over", "success", "timeout")
"""Outcome names by code: termination terms 1..3 in priority order, then the time limit."""
_SPAWN_CANDIDATES = 32
_SPAWN_ATTEMPTS = 50


@dataclass(frozen=True)
class RoughTerrainConfig:
    """Everything that defines ``navrl/RoughTerrain-v0``; defaults are seed 000's set-up."""

    sensing: str = "local-ahead"
    """'zero', 'immediate', 'local-centered' or 'local-ahead' (see the env docstring)."""
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    """World generator (200 m x 200 m Gaussian hills, 0.1 m cells)."""
    pool: WorldPoolConfig = field(default_factory=WorldPoolConfig)
    """How many worlds a batch shares and how often they change."""
    vehicle: GridYawVehicleConfig = field(default_factory=GridYawVehicleConfig)
    """Step sizes and wheel footprint."""
    patch: ElevationPatchConfig = field(default_factory=ElevationPatchConfig)
    """Elevation patch of the local sensing modes (its placement follows ``sensing``)."""
    goal_distance_m: tuple[float, float] = (10.0, 30.0)
    """Range of the start-goal distance [m]."""
    goal_tolerance_m: float = 1.0
    """Success radius epsilon around the goal [m]."""
    edge_margin_m: float = 5.0
    """Starts and goals keep at least this distance from the map edge [m]."""
    max_tilt_deg: float = 60.0
    """Safety limit on |roll| and |pitch| [deg] (seed 000: 60)."""
    start_max_tilt_deg: float = 20.0
    """Starts and goals are drawn where the vehicle tilts less than this [deg]."""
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
        check_choice(f"{name}.sensing", self.sensing, SENSING)
        size = self.terrain.size_m
        check_range(f"{name}.patch.size_m", self.patch.size_m, 0.0, size, low_open=True)
        check_range(f"{name}.edge_margin_m", self.edge_margin_m, self.vehicle.radius_m, 0.5 * size, high_open=True)
        check_range(f"{name}.goal_tolerance_m", self.goal_tolerance_m, 0.0, size, low_open=True)
        check_interval(
            f"{name}.goal_distance_m",
            self.goal_distance_m,
            self.goal_tolerance_m,
            size - 2 * self.edge_margin_m,
        )
        if self.goal_distance_m[0] <= self.goal_tolerance_m:
            raise ValueError(
                f"{name}.goal_distance_m must start beyond goal_tolerance_m ({self.goal_tolerance_m}); "
                f"got {self.goal_distance_m!r}"
            )
        check_range(f"{name}.max_tilt_deg", self.max_tilt_deg, 0.0, 90.0, low_open=True)
        check_range(f"{name}.start_max_tilt_deg", self.start_max_tilt_deg, 0.0, self.max_tilt_deg, low_open=True)
        if not isinstance(self.rings, int) or not 1 <= self.rings <= 1000:
            raise ValueError(f"{name}.rings must be an integer in [1, 1000]; got {self.rings!r}")
        check_range(f"{name}.ring_spacing_m", self.ring_spacing_m, 0.0, size, low_open=True)
        check_range(f"{name}.ring_reward", self.ring_reward, 0.0)
        check_range(f"{name}.ring_alpha", self.ring_alpha, 1.0, 10.0)
        check_range(f"{name}.goal_reward", self.goal_reward, 0.0)
        check_range(f"{name}.tip_over_penalty", self.tip_over_penalty, 0.0)

    @property
    def uses_lookahead(self) -> bool:
        return self.sensing != "zero"

    @property
    def uses_patch(self) -> bool:
        return self.sensing.startswith("local")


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
        RewardTerm("tip_over", _failed, weight=0.0 - c.tip_over_penalty, params={"max_tilt_deg": c.max_tilt_deg}),
    ]


def termination_terms(c: RoughTerrainConfig) -> list[TerminationTerm]:
    """Failures first: a step that tips the vehicle over inside the goal radius is a failure."""
    return [
        TerminationTerm("off_map", nav.off_map),
        TerminationTerm("tip_over", nav.tipped_over, params={"max_tilt_deg": c.max_tilt_deg}),
        TerminationTerm("success", nav.goal_reached, params={"goal_tolerance": c.goal_tolerance_m}),
    ]


def _failed(state: TaskState, max_tilt_deg: float) -> NDArray[np.bool_]:
    return nav.tipped_over(state, max_tilt_deg) | nav.off_map(state)


class RoughTerrainEnv(BatchedEnv):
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
            placement = "centered" if cfg.sensing == "local-centered" else "ahead"
            cfg = dataclasses.replace(cfg, patch=dataclasses.replace(cfg.patch, placement=placement))
        self.config = cfg
        super().__init__(num_envs, _observation_space(cfg), gym.spaces.Discrete(3), max_episode_steps, render_mode)
        self.pool = WorldPool(cfg.terrain, cfg.pool, max_episode_steps)
        self._rewards = reward_terms(cfg)
        self._terminations = termination_terms(cfg)
        self._tilt_limit = math.radians(cfg.max_tilt_deg)
        self._edge = cfg.vehicle.radius_m
        self._patch_u, self._patch_v = cfg.patch.body_offsets()
        n = self.num_envs
        self.pose = np.zeros((n, 3))
        """(x [m], y [m], yaw [rad]) of every vehicle."""
        self.goal = np.zeros((n, 2))
        self.height = np.zeros(n)
        self.roll = np.zeros(n)
        self.pitch = np.zeros(n)
        self.distance = np.zeros(n)
        self.world = np.zeros(n, np.int64)
        """Physical index into ``pool.stack`` of every robot's world."""
        self.outcome = np.zeros(n, np.int8)
        self.planned_distance = np.zeros(n)
        """Straight-line start-goal distance of the current episode [m]."""
        self.travelled = np.zeros(n)
        """Distance driven in the current episode [m]."""
        self.reward_terms: dict[str, NDArray[np.float32]] = {}
        self._cand = np.zeros((n, 3, 6))  # per action: x, y, yaw, roll, pitch, z
        self._cand_ok = np.zeros((n, 3), np.float32)
        self._patch = np.zeros((n, 1, cfg.patch.cells, cfg.patch.cells), np.float32)
        self._patch_shared = False
        self._trail: list[tuple[float, float]] = []

    # ------------------------------------------------------------------ episodes
    def _reset_rows(self, rows: NDArray[np.int64], options: dict[str, Any] | None) -> None:
        """New episodes for ``rows``: a world, then start/goal candidates until one pair is gentle.

        Row i draws, from its own generator only and always in this order: a pool slot, then
        blocks of candidates; the candidates of all rows are checked in one kernel call.
        """
        c = self.config
        opts = _row_options(options or {}, self.num_envs)
        for i in rows:
            slot = int(self.row_rng(int(i)).integers(c.pool.size))
            if "world" in opts:
                self.world[i] = self.pool.acquire_world(int(opts["world"][i]), np.delete(self.world, i))
            else:
                self.world[i] = self.pool.acquire_slot(slot, self.step_count)
        pending = rows
        if "start" in opts and "goal" in opts:  # fully specified: no drawing, no checks
            self.pose[rows], self.goal[rows] = opts["start"][rows], opts["goal"][rows]
            pending = rows[:0]
        lo, hi = c.edge_margin_m, self.pool.size_m - c.edge_margin_m
        (d_lo, d_hi), k = c.goal_distance_m, _SPAWN_CANDIDATES
        for _ in range(_SPAWN_ATTEMPTS):
            if pending.size == 0:
                break
            u = np.stack([self.row_rng(int(i)).random((k, 5)) for i in pending])  # (rows, candidates, 5)
            start = np.stack([lo + (hi - lo) * u[..., 0], lo + (hi - lo) * u[..., 1], np.pi * (2 * u[..., 2] - 1)], -1)
            if "start" in opts:
                start[:] = opts["start"][pending, None]
            d, bearing = d_lo + (d_hi - d_lo) * u[..., 3], np.pi * (2 * u[..., 4] - 1)
            goal = np.stack([start[..., 0] + d * np.cos(bearing), start[..., 1] + d * np.sin(bearing)], -1)
            if "goal" in opts:
                goal[:] = opts["goal"][pending, None]
                bearing = np.arctan2(goal[..., 1] - start[..., 1], goal[..., 0] - start[..., 0])
            world = np.repeat(self.world[pending], k)
            ok = np.all((goal >= lo) & (goal <= hi), axis=-1)
            ok &= self._gentle(world, start.reshape(-1, 3)).reshape(ok.shape)
            ok &= self._gentle(world, np.concatenate([goal, bearing[..., None]], -1).reshape(-1, 3)).reshape(ok.shape)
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
        self.planned_distance[rows] = np.hypot(*(self.goal[rows] - self.pose[rows, :2]).T)
        self._sense(rows)
        if self.render_mode is not None and self.render_row in rows:
            self._trail = [(float(self.pose[self.render_row, 0]), float(self.pose[self.render_row, 1]))]

    def _gentle(self, world: NDArray[np.int64], poses: NDArray[np.float64]) -> NDArray[np.bool_]:
        roll, pitch, _ = self._attitude(world, poses[:, 0], poses[:, 1], poses[:, 2])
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
    def _advance(self, actions: NDArray[np.int64]) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
        distance_prev = self.distance
        xy_prev = self.pose[:, :2]
        if self.config.uses_lookahead:  # the look-ahead already evaluated every action's next pose
            chosen = np.take_along_axis(self._cand, actions[:, None, None], axis=1)[:, 0]
            self.pose = chosen[:, :3].copy()
            self.roll, self.pitch, self.height = chosen[:, 3].copy(), chosen[:, 4].copy(), chosen[:, 5].copy()
        else:
            x, y, yaw = next_pose(self.config.vehicle, self.pose[:, 0], self.pose[:, 1], self.pose[:, 2], actions)
            self.pose = np.stack([x, y, yaw], axis=1)
            self.roll, self.pitch, self.height = self._attitude(self.world, x, y, yaw)
        self.distance = np.hypot(self.goal[:, 0] - self.pose[:, 0], self.goal[:, 1] - self.pose[:, 1])
        self.travelled += np.hypot(self.pose[:, 0] - xy_prev[:, 0], self.pose[:, 1] - xy_prev[:, 1])
        state = TaskState(
            distance_prev,
            self.distance,
            self.roll,
            self.pitch,
            self._on_map(self.pose[:, 0], self.pose[:, 1]),
        )
        reward, self.reward_terms = compute_rewards(self._rewards, state)
        terminated, self.outcome = compute_terminations(self._terminations, state)
        self._sense(None)
        if self.render_mode is not None:
            self._trail.append((float(self.pose[self.render_row, 0]), float(self.pose[self.render_row, 1])))
        return reward, terminated

    def _attitude(
        self,
        world: NDArray[np.int64],
        x: NDArray[np.float64],
        y: NDArray[np.float64],
        yaw: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        roll, pitch, z = np.empty(len(x)), np.empty(len(x)), np.empty(len(x))
        v = self.config.vehicle
        p = self.pool
        attitude(p.stack, p.inv_cell, *p.origin, world, *(np.ascontiguousarray(a) for a in (x, y, yaw)),
                 v.length_m, v.width_m, roll, pitch, z)  # fmt: skip
        return roll, pitch, z

    def _on_map(self, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_]:
        lo, hi = self._edge, self.pool.size_m - self._edge
        return (x >= lo) & (x <= hi) & (y >= lo) & (y <= hi)

    def _sense(self, rows: NDArray[np.int64] | None) -> None:
        """Derived state of ``rows`` (all when None): height, attitude, distance, look-ahead, patch."""
        sel = slice(None) if rows is None else rows
        pose, world = self.pose[sel], self.world[sel]
        if rows is not None:  # a new episode: attitude and distance at the start pose
            roll, pitch, z = self._attitude(world, pose[:, 0], pose[:, 1], pose[:, 2])
            self.roll[rows], self.pitch[rows], self.height[rows] = roll, pitch, z
            self.distance[rows] = np.hypot(self.goal[rows, 0] - pose[:, 0], self.goal[rows, 1] - pose[:, 1])
        if self.config.uses_lookahead:
            m = len(pose)
            actions = np.broadcast_to(np.arange(3), (m, 3))
            x, y, yaw = next_pose(self.config.vehicle, pose[:, :1], pose[:, 1:2], pose[:, 2:3], actions)
            roll, pitch, z = self._attitude(np.repeat(world, 3), x.ravel(), y.ravel(), yaw.ravel())
            cand = np.stack([x.ravel(), y.ravel(), yaw.ravel(), roll, pitch, z], axis=1).reshape(m, 3, 6)
            ok = self._on_map(cand[..., 0], cand[..., 1]) & (np.abs(cand[..., 3]) < self._tilt_limit)
            ok &= np.abs(cand[..., 4]) < self._tilt_limit
            self._cand[sel] = cand
            self._cand_ok[sel] = ok
        if self.config.uses_patch:
            p = self.pool
            k = self.config.patch.cells
            if rows is None:  # a new buffer each step: the last one was handed out as an observation
                self._patch = np.empty_like(self._patch)
                self._patch_shared = False
            elif self._patch_shared:
                self._patch = self._patch.copy()
                self._patch_shared = False
            out = self._patch[:, 0] if rows is None else np.empty((len(pose), k, k), np.float32)
            x, y, yaw = (np.ascontiguousarray(pose[:, column]) for column in range(3))
            bilinear = self.config.patch.interpolation == "bilinear"
            clip = self.config.patch.clip_m
            z = self.height[sel].copy()
            sample_patch(
                p.stack, p.inv_cell, *p.origin, world, x, y, yaw, z, self._patch_u, self._patch_v, clip, bilinear, out
            )
            if rows is not None:
                self._patch[rows, 0] = out

    # ------------------------------------------------------------------ observations and info
    def _observe(self, rows: NDArray[np.int64] | None = None) -> Obs:
        sel = slice(None) if rows is None else rows
        pose, goal = self.pose[sel], self.goal[sel]
        bearing = goal_bearing(pose[:, 0], pose[:, 1], pose[:, 2], goal[:, 0], goal[:, 1])
        columns = [self.roll[sel], self.pitch[sel], bearing]
        state = np.stack(columns, axis=1).astype(np.float32)
        if self.config.uses_lookahead:
            state = np.concatenate([state, self._cand_ok[sel]], axis=1)
        if self.config.uses_patch:
            if rows is not None:
                return {"state": state, "patch": self._patch[rows]}
            self._patch_shared = True  # handed out without a copy (4 MB at N = 1,024): never write it again
            return {"state": state, "patch": self._patch}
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
        }

    def _step_info(self, row: int) -> dict[str, Any]:
        return {
            "pose": self.pose[row].copy(),
            "goal": self.goal[row].copy(),
            "distance_to_goal": float(self.distance[row]),
            "roll": float(self.roll[row]),
            "pitch": float(self.pitch[row]),
            "world_id": self.pool.world_id_at(int(self.world[row])),
            "reward_terms": {k: float(v[row]) for k, v in self.reward_terms.items()},
        }

    def planner_info(self) -> dict[str, Any]:
        """Privileged state for classical planners (arrays over all rows; views, do not modify).

        What a planner may use of it is its own contract, stated in its docstring (seed 000's
        ego-graph reads the terrain only where its expansion reaches; A* reads the whole map).
        Keys: ``pose`` (N, 3) x, y, yaw; ``goal`` (N, 2); ``roll``, ``pitch`` (N,) [rad];
        ``new_episode`` (N,) bool, rows whose episode began since the last step; ``world`` (N,)
        index into ``heights``; ``world_id`` (N,) world ids (stable keys for caching plans);
        ``heights`` (P, H, W) the pool's heightmaps; ``cell_m``; ``origin`` (x0, y0);
        ``map_size_m``; ``edge_m`` (the centre must stay this far inside the map);
        ``vehicle`` (:class:`GridYawVehicleConfig`); ``max_tilt_deg``; ``goal_tolerance_m``.
        """
        p = self.pool
        return {
            "pose": self.pose,
            "goal": self.goal,
            "roll": self.roll,
            "pitch": self.pitch,
            "new_episode": self.elapsed == 0,
            "world": self.world,
            "world_id": p._world_of[self.world],
            "heights": p.stack,
            "cell_m": p.cell_m,
            "origin": p.origin,
            "map_size_m": p.size_m,
            "edge_m": self._edge,
            "vehicle": self.config.vehicle,
            "max_tilt_deg": self.config.max_tilt_deg,
            "goal_tolerance_m": self.config.goal_tolerance_m,
        }

    def terrain_of(self, row: int) -> Any:
        """The :class:`~navrl.worlds.terrain.Terrain` robot ``row`` drives on (privileged)."""
        return self.pool.terrain(int(self.world[row]))

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        from navrl.viz.render import render_navigation

        c = self.config
        return render_navigation(
            self.terrain_of(row),
            pose=self.pose[row],
            goal=self.goal[row],
            trail=np.asarray(self._trail) if row == self.render_row and self._trail else self.pose[row : row + 1, :2],
            ring_radii=c.goal_tolerance_m + c.ring_spacing_m * np.arange(1, c.rings + 1, dtype=np.float64),
            goal_tolerance=c.goal_tolerance_m,
            footprint=(c.vehicle.length_m, c.vehicle.width_m),
        )


def _observation_space(c: RoughTerrainConfig) -> gym.Space[Any]:
    half = np.pi / 2
    low = [-half, -half, -np.pi] + [0.0] * (3 if c.uses_lookahead else 0)
    high = [half, half, np.pi] + [1.0] * (3 if c.uses_lookahead else 0)
    state = gym.spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)
    if not c.uses_patch:
        return state
    k, clip = c.patch.cells, c.patch.clip_m
    patch = gym.spaces.Box(-clip, clip, (1, k, k), np.float32)
    return gym.spaces.Dict({"state": state, "patch": patch})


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
        out[key] = v
    return out


def make_single(**kwargs: Any) -> SingleEnv:
    """Entry point of ``gymnasium.make``: the batched env with one row, as a Gymnasium ``Env``."""
    return SingleEnv(RoughTerrainEnv(num_envs=1, **kwargs))
