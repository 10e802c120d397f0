"""Spawners of the composed env: where new episodes start and where their goals are.

Both draw blocks of candidates through :func:`navrl.core.composed.rejection_sample` (row i from
its own generator only) and honour the reset options ``start`` and ``goal``.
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
