"""Spawners of the composed env: where new episodes start and where their goals are.

Each draws blocks of candidates through :func:`navrl.core.composed.rejection_sample` (row i from
its own generator only) and honours the reset option ``start``; the navigation spawners honour
``goal`` too, the exploration one (:class:`ReachableStartSpawner`, seed 001) has no goal.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Opts, Spawner, inside, rejection_sample
from navrl.core.config import check_interval, check_range
from navrl.core.geometry import heading_to, wrap_angle


def check_start_goal_config(
    name: str, size_m: float, radius_m: float, edge_margin_m: float, goal_tolerance_m: float,
    goal_distance_m: tuple[float, float], max_goal_distance_m: float,
) -> None:  # fmt: skip
    """Validate the fields of a config that a :class:`StartGoalSpawner` uses (errors name ``name.field``)."""
    check_range(f"{name}.edge_margin_m", edge_margin_m, radius_m, 0.5 * size_m, high_open=True)
    check_range(f"{name}.goal_tolerance_m", goal_tolerance_m, 0.0, size_m, low_open=True)
    check_interval(f"{name}.goal_distance_m", goal_distance_m, goal_tolerance_m, max_goal_distance_m)
    if goal_distance_m[0] <= goal_tolerance_m:
        raise ValueError(
            f"{name}.goal_distance_m must start beyond goal_tolerance_m ({goal_tolerance_m}); got {goal_distance_m!r}"
        )


class StartGoalSpawner(Spawner):
    """A start (x, y, yaw) ``edge_margin_m`` inside the map and a goal at a distance in ``goal_distance_m``
    in a uniform direction, both where the robot tilts less than ``max_tilt_deg`` (seeds 000 and 003).

    Each candidate takes 5 uniforms: start x, y, yaw, goal distance, goal direction. Given both
    ``start`` and ``goal`` nothing is drawn or checked but that both are on the map. The robot must
    offer ``tilt_ok(env, rows, poses, max_tilt_deg)``.
    """

    draws = 5

    def __init__(
        self,
        edge_margin_m: float,
        goal_distance_m: tuple[float, float],
        max_tilt_deg: float,
        candidates: int = 32,
        attempts: int = 50,
    ) -> None:
        self.edge_margin_m = edge_margin_m
        self.goal_distance_m = goal_distance_m
        """The range goals are drawn from [m] (a curriculum changes it between resets)."""
        self.max_tilt_deg = max_tilt_deg
        self.candidates, self.attempts = candidates, attempts

    def place(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        if "start" in opts and "goal" in opts:  # fully specified: no drawing, no checks
            env.pose[rows], env.goal[rows] = opts["start"][rows], opts["goal"][rows]
        else:
            rejection_sample(env, rows, self, opts)
        env.check_on_map(rows, "start", env.pose[rows, :2])
        env.check_on_map(rows, "goal", env.goal[rows])

    def propose(
        self, env: ComposedEnv, rows: NDArray[np.int64], u: NDArray[np.float64], opts: Opts
    ) -> tuple[NDArray[np.bool_], tuple[NDArray[Any], ...]]:
        x0, y0, x1, y1 = env.worlds.bounds_m
        m = self.edge_margin_m
        lx, hx, ly, hy = x0 + m, x1 - m, y0 + m, y1 - m
        start = np.stack([lx + (hx - lx) * u[..., 0], ly + (hy - ly) * u[..., 1], np.pi * (2 * u[..., 2] - 1)], -1)
        if "start" in opts:
            start[:] = opts["start"][rows, None]
        (d_lo, d_hi) = self.goal_distance_m
        d, bearing = d_lo + (d_hi - d_lo) * u[..., 3], np.pi * (2 * u[..., 4] - 1)
        goal = np.stack([start[..., 0] + d * np.cos(bearing), start[..., 1] + d * np.sin(bearing)], -1)
        if "goal" in opts:
            goal[:] = opts["goal"][rows, None]
            bearing = heading_to(start[..., 0], start[..., 1], goal[..., 0], goal[..., 1])
        per_pose = np.repeat(rows, self.candidates)
        ok = (goal[..., 0] >= lx) & (goal[..., 0] <= hx) & (goal[..., 1] >= ly) & (goal[..., 1] <= hy)
        robot: Any = env.robot
        ok &= robot.tilt_ok(env, per_pose, start.reshape(-1, 3), self.max_tilt_deg).reshape(ok.shape)
        at_goal = np.concatenate([goal, bearing[..., None]], -1).reshape(-1, 3)
        ok &= robot.tilt_ok(env, per_pose, at_goal, self.max_tilt_deg).reshape(ok.shape)
        return ok, (start, goal)

    def accept(self, env: ComposedEnv, rows: NDArray[np.int64], values: tuple[NDArray[Any], ...]) -> None:
        env.pose[rows], env.goal[rows] = values

    def failure(self, env: ComposedEnv, row: int) -> str:
        return (
            f"no start/goal pair with tilt below start_max_tilt_deg={self.max_tilt_deg} found on world "
            f"{env.worlds.world_id(env, row)}; the terrain is too rough for this config"
        )


class FreeStartSpawner(Spawner):
    """A fixed goal and a start ``edge_padding_m`` inside the map, ``centre_padding_m`` from the goal,
    with the robot's disc clear of obstacles, heading uniform (seed 002). The world source must
    offer ``free(grid_rows, x, y, radius)``; ``goal`` options must equal the fixed goal.
    """

    draws = 3

    def __init__(
        self,
        goal_xy: tuple[float, float],
        edge_padding_m: float,
        centre_padding_m: float,
        candidates: int = 32,
        attempts: int = 50,
    ) -> None:
        self.goal_xy = goal_xy
        self.edge_padding_m, self.centre_padding_m = edge_padding_m, centre_padding_m
        self.candidates, self.attempts = candidates, attempts

    def check_options(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        if "goal" in opts and not np.allclose(opts["goal"][rows], self.goal_xy):
            raise ValueError(
                f"reset option 'goal' must be the env's goal_xy {self.goal_xy}; got {opts['goal'][rows][0].tolist()}"
            )

    def place(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        env.goal[rows] = self.goal_xy
        if "start" not in opts:
            rejection_sample(env, rows, self, opts)
            return
        env.pose[rows] = opts["start"][rows]
        xy = env.pose[rows, :2]
        worlds: Any = env.worlds
        bad = ~inside(worlds.bounds_m, env.robot.radius_m, xy[:, 0], xy[:, 1])
        bad |= ~worlds.free(rows, xy[:, 0].copy(), xy[:, 1].copy(), env.robot.radius_m)
        if bad.any():
            k = int(np.argmax(bad))
            raise ValueError(
                f"reset option start={env.pose[rows[k]].tolist()} of row {rows[k]} is off the map or on an obstacle "
                f"of world {worlds.world_id(env, int(rows[k]))}"
            )
        env.pose[rows, 2] = wrap_angle(env.pose[rows, 2])

    def propose(
        self, env: ComposedEnv, rows: NDArray[np.int64], u: NDArray[np.float64], opts: Opts
    ) -> tuple[NDArray[np.bool_], tuple[NDArray[Any], ...]]:
        x0, y0, x1, y1 = env.worlds.bounds_m
        pad = self.edge_padding_m
        x = x0 + pad + (x1 - x0 - 2 * pad) * u[..., 0]
        y = y0 + pad + (y1 - y0 - 2 * pad) * u[..., 1]
        theta = math.pi * (2 * u[..., 2] - 1)
        ok = np.hypot(x - self.goal_xy[0], y - self.goal_xy[1]) >= self.centre_padding_m
        worlds: Any = env.worlds
        ok &= worlds.free(np.repeat(rows, self.candidates), x.ravel(), y.ravel(), env.robot.radius_m).reshape(ok.shape)
        return ok, (np.stack([x, y, theta], axis=-1),)

    def accept(self, env: ComposedEnv, rows: NDArray[np.int64], values: tuple[NDArray[Any], ...]) -> None:
        env.pose[rows] = values[0]

    def failure(self, env: ComposedEnv, row: int) -> str:
        return (
            f"no free start found in world {env.worlds.world_id(env, row)}: the obstacles leave no room "
            f"{self.centre_padding_m} m from the goal and {self.edge_padding_m} m from the edge"
        )


class ReachableStartSpawner(Spawner):
    """A start uniform over the reachable free space of the row's world, heading uniform, and no goal (seed 001).

    Reachable free space: the ground-truth cells of the world (``worlds.reachable(row)``, bool on its
    ``map_cell_m`` grid of ``bounds_m``) where the drone's disc is clear at flight height
    (``worlds.free(slots, x, y)``). Each candidate takes 4 uniforms: a ground-truth cell (every cell
    is equally likely: cells have one area), x and y inside it, the heading; a candidate whose disc
    collides is rejected, so accepted starts are uniform over that space. The goal is the start's
    (x, y): an exploration episode has none and nothing reads it.

    ``fixed_poses`` K > 0: seed 001's training pose sets ("128 possible initial poses, half in Scene A,
    half in Scene D"): every world has K poses, drawn once by the same rule from
    ``default_rng([pose_seed, world_id])`` (whatever the rows or the batch), and a new episode takes
    one of them uniformly (its first uniform picks it). The reset option ``start`` places a row
    exactly, refused when the disc collides or leaves the map; ``goal`` is refused.
    """

    draws = 4

    def __init__(self, fixed_poses: int = 0, pose_seed: int = 1, candidates: int = 32, attempts: int = 50) -> None:
        self.fixed_poses, self.pose_seed = fixed_poses, pose_seed
        self.candidates, self.attempts = candidates, attempts
        self._fixed: dict[int, NDArray[np.float64]] = {}
        """World id -> its (K, 3) fixed poses, drawn on first use."""

    def check_options(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        if "goal" in opts:
            raise ValueError("reset option 'goal': an exploration episode has no goal (options: 'world', 'start')")

    def place(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        if "start" not in opts:
            rejection_sample(env, rows, self, opts)
        else:
            env.pose[rows] = opts["start"][rows]
            xy = env.pose[rows, :2]
            worlds: Any = env.worlds
            bad = ~inside(worlds.bounds_m, env.robot.radius_m, xy[:, 0], xy[:, 1])
            bad |= ~worlds.free(env.world[rows], xy[:, 0].copy(), xy[:, 1].copy())
            if bad.any():
                k = int(np.argmax(bad))
                world = worlds.world_id(env, int(rows[k]))
                raise ValueError(
                    f"reset option start={env.pose[rows[k]].tolist()} of row {rows[k]} collides (the drone's disc "
                    f"touches something at flight height or leaves the map) in world {world}"
                )
            env.pose[rows, 2] = wrap_angle(env.pose[rows, 2])
        env.goal[rows] = env.pose[rows, :2]

    def _candidates(
        self, env: ComposedEnv, row: int, u: NDArray[np.float64]
    ) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
        """(ok, poses) of candidates (M,) drawn from uniforms ``u`` (M, 4) on row ``row``'s world."""
        worlds: Any = env.worlds
        truth = worlds.reachable(row)
        cells = np.flatnonzero(truth)
        if cells.size == 0:
            raise RuntimeError(f"world {worlds.world_id(env, row)} of row {row} has no reachable cell to start in")
        iy, ix = np.divmod(cells[np.minimum((u[:, 0] * cells.size).astype(np.int64), cells.size - 1)], truth.shape[1])
        c, (x0, y0) = worlds.map_cell_m, worlds.bounds_m[:2]
        poses = np.stack([x0 + (ix + u[:, 1]) * c, y0 + (iy + u[:, 2]) * c, math.pi * (2 * u[:, 3] - 1)], axis=-1)
        slots = np.full(len(u), env.world[row], np.int64)
        return worlds.free(slots, poses[:, 0], poses[:, 1]), poses

    def fixed(self, env: ComposedEnv, row: int) -> NDArray[np.float64]:
        """The (K, 3) fixed poses of row ``row``'s world (``fixed_poses`` K > 0)."""
        wid = int(env.worlds.world_id(env, row))
        if wid not in self._fixed:
            rng, found = np.random.default_rng([self.pose_seed, wid]), []
            for _ in range(self.attempts * max(1, self.fixed_poses)):
                ok, poses = self._candidates(env, row, rng.random((self.candidates, self.draws)))
                found.append(poses[ok])
                if sum(len(p) for p in found) >= self.fixed_poses:
                    break
            else:
                raise RuntimeError(self.failure(env, row))
            self._fixed[wid] = np.concatenate(found)[: self.fixed_poses]
        return self._fixed[wid]

    def propose(
        self, env: ComposedEnv, rows: NDArray[np.int64], u: NDArray[np.float64], opts: Opts
    ) -> tuple[NDArray[np.bool_], tuple[NDArray[Any], ...]]:
        ok = np.zeros(u.shape[:2], np.bool_)
        poses = np.zeros((*u.shape[:2], 3))
        for k, row in enumerate(rows.tolist()):
            if self.fixed_poses:
                pool = self.fixed(env, row)
                poses[k] = pool[np.minimum((u[k, :, 0] * len(pool)).astype(np.int64), len(pool) - 1)]
                ok[k] = True
            else:
                ok[k], poses[k] = self._candidates(env, row, u[k])
        return ok, (poses,)

    def accept(self, env: ComposedEnv, rows: NDArray[np.int64], values: tuple[NDArray[Any], ...]) -> None:
        env.pose[rows] = values[0]

    def failure(self, env: ComposedEnv, row: int) -> str:
        return (
            f"no start with the drone's disc clear found in world {env.worlds.world_id(env, row)} after "
            f"{self.attempts} x {self.candidates} candidates: its reachable cells leave almost no room"
        )
