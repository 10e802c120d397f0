"""Waypoints for seed 004's local navigation: the valid / invalid draw, the terminate bookkeeping, the terms.

**Validity.** A waypoint is a 2D point (x, y) (seed 004 §3.3: its z is arbitrary). Its start's
component is the 6-connected set of voxels where the drone's body fits that holds the start
(:class:`~navrl.worlds.flight_worlds.VoxelGrid`); the *reachable columns* are the voxel columns with a
voxel of that component at some height. A waypoint is **valid** when some reachable column centre lies
closer than ``reach_radius_m`` to it horizontally (the drone can get there and terminate), else
**invalid** (inside an obstacle, beyond a wall, in a pocket the drone cannot enter). The same rule
classifies waypoints given as the reset option ``goal`` (test-set cases).

**Draw** (:class:`WaypointTracker`, 4 uniforms of the row's generator per waypoint): with probability
``invalid_prob`` an invalid one, else a valid one; valid: a reachable column uniformly, the point uniform
in its square (at most v / sqrt 2 = 0.18 m from its centre); invalid: uniformly a column of the grid (the
plan and the margin band beyond its walls) with no reachable column centre within ``reach_radius_m + v``
of its centre, the point uniform in its square. Both therefore satisfy the rule above. Starts (2
uniforms: a voxel, a yaw): the centre of a voxel of the grid's largest component at the start height,
yaw uniform in [-pi, pi).

**Terminate** (action 0): *correct* on a valid waypoint when the horizontal distance is below
``reach_radius_m`` (0.5 m, the code's), and on an invalid one wherever the drone is (the code's);
else *false*. Then the next waypoint is drawn (the env does it after the step), unless the episode
ends there (``waypoints_per_episode`` K > 0: the K-th termination ends it, with outcome ``success``
or ``false_termination``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Monitor, Opts, Spawner
from navrl.core.terms import TaskState
from navrl.robots.waypoint_drone import DOWN, FORWARD, LEFT, RIGHT, TERMINATE, UP
from navrl.worlds.flight_worlds import FlightWorlds, VoxelGrid

COUNTERS = ("valid_done", "invalid_done", "correct_valid", "correct_invalid", "false_terminations", "reached_steps")


class _Columns:
    """Reachable and invalid columns of one component of one voxel grid."""

    def __init__(self, grid: VoxelGrid, comp: int, reach_radius_m: float) -> None:
        reach: NDArray[np.bool_] = np.asarray((grid.labels == comp).any(axis=0) & (comp > 0), np.bool_)
        self.reach: NDArray[np.bool_] = reach
        self.valid = np.argwhere(reach)  # (k, 2) iy, ix
        k = math.ceil((reach_radius_m + grid.voxel_m) / grid.voxel_m)
        limit = (reach_radius_m + grid.voxel_m) / grid.voxel_m
        near = np.zeros_like(reach)
        ny, nx = reach.shape[-2], reach.shape[-1]
        for dy in range(-k, k + 1):
            for dx in range(-k, k + 1):
                if dx * dx + dy * dy <= limit * limit:
                    near[max(dy, 0) : ny + min(dy, 0), max(dx, 0) : nx + min(dx, 0)] |= reach[
                        max(-dy, 0) : ny + min(-dy, 0), max(-dx, 0) : nx + min(-dx, 0)
                    ]
        self.invalid = np.argwhere(~near)

    def is_valid(self, grid: VoxelGrid, gx: float, gy: float, reach_radius_m: float) -> bool:
        v = grid.voxel_m
        fx, fy = (gx - grid.origin_m[0]) / v - 0.5, (gy - grid.origin_m[1]) / v - 0.5
        k = math.ceil(reach_radius_m / v) + 1
        ny, nx = self.reach.shape[-2], self.reach.shape[-1]
        for iy in range(max(math.floor(fy) - k, 0), min(math.floor(fy) + k + 2, ny)):
            for ix in range(max(math.floor(fx) - k, 0), min(math.floor(fx) + k + 2, nx)):
                if self.reach[iy, ix] and math.hypot(ix - fx, iy - fy) * v < reach_radius_m:
                    return True
        return False


class WaypointTracker(Monitor):
    """Per row: the waypoint's validity and component, what this step's terminate meant, the episode's counts."""

    def __init__(
        self, invalid_prob: float, reach_radius_m: float, start_z_m: float, waypoints_per_episode: int
    ) -> None:
        self.invalid_prob, self.reach_radius_m = invalid_prob, reach_radius_m
        self.start_z_m, self.waypoints_per_episode = start_z_m, waypoints_per_episode
        self._columns: dict[tuple[int, int, int], _Columns] = {}
        self._starts: dict[tuple[int, int], NDArray[np.int64]] = {}
        self.valid: NDArray[np.bool_] = np.zeros(0, np.bool_)
        """Per row: the waypoint is valid (the rule of the module docstring)."""
        self.open: NDArray[np.bool_] = np.zeros(0, np.bool_)
        """Per row: the waypoint has not been terminated yet."""
        self.comp: NDArray[np.int64] = np.zeros(0, np.int64)
        """Per row: the voxel component of the start (0: none)."""
        self.wp_steps: NDArray[np.int64] = np.zeros(0, np.int64)
        self.terminations: NDArray[np.int64] = np.zeros(0, np.int64)
        self.correct: NDArray[np.bool_] = np.zeros(0, np.bool_)
        """This step's terminate was correct."""
        self.false: NDArray[np.bool_] = np.zeros(0, np.bool_)
        self.ends: NDArray[np.bool_] = np.zeros(0, np.bool_)
        """This step's terminate ends the episode (the K-th)."""
        self.counts: dict[str, NDArray[np.int64]] = {}

    def bind(self, env: ComposedEnv) -> None:
        n = env.num_envs
        self.valid, self.open = np.zeros(n, np.bool_), np.zeros(n, np.bool_)
        self.comp, self.wp_steps, self.terminations = (
            np.zeros(n, np.int64),
            np.zeros(n, np.int64),
            np.zeros(n, np.int64),
        )
        self.correct, self.false, self.ends = np.zeros(n, np.bool_), np.zeros(n, np.bool_), np.zeros(n, np.bool_)
        self.counts = {c: np.zeros(n, np.int64) for c in COUNTERS}

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        for c in self.counts.values():
            c[rows] = 0
        self.terminations[rows] = 0
        self.correct[rows] = self.false[rows] = self.ends[rows] = False

    # ------------------------------------------------------------------ drawing
    def _grid(self, env: ComposedEnv, row: int) -> tuple[FlightWorlds, VoxelGrid, int]:
        worlds: FlightWorlds = env.worlds  # type: ignore[assignment]
        slot = int(env.world[row])
        return worlds, worlds.voxels(slot), slot

    def columns(self, env: ComposedEnv, row: int) -> _Columns:
        worlds, grid, slot = self._grid(env, row)
        key = (slot, worlds.world_id(env, row), int(self.comp[row]))
        if key not in self._columns:
            if len(self._columns) > 256:
                self._columns.clear()
            self._columns[key] = _Columns(grid, key[2], self.reach_radius_m)
        return self._columns[key]

    def start_cells(self, env: ComposedEnv, row: int) -> NDArray[np.int64]:
        """(k, 2) iy, ix of the start-height voxels of the largest component of the row's world."""
        worlds, grid, slot = self._grid(env, row)
        key = (slot, worlds.world_id(env, row))
        if key not in self._starts:
            iz = grid.index(0.0, 0.0, self.start_z_m)[0]
            sizes = np.bincount(grid.labels.ravel())[1:]
            main = 1 + int(np.argmax(sizes)) if sizes.size else -1
            self._starts[key] = np.argwhere(grid.labels[iz] == main)
        return self._starts[key]

    def set_component(self, env: ComposedEnv, row: int) -> None:
        """The component of the row's start: its voxel's, else a free neighbour's at its height, else 0."""
        _, grid, _ = self._grid(env, row)
        x, y, _ = env.pose[row]
        iz, iy, ix = grid.index(float(x), float(y), float(env.state.z[row]))
        comp = 0
        for dy, dx in ((0, 0), (0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)):
            jy, jx = iy + dy, ix + dx
            if 0 <= jy < grid.labels.shape[1] and 0 <= jx < grid.labels.shape[2] and grid.labels[iz, jy, jx] > 0:
                comp = int(grid.labels[iz, jy, jx])
                break
        self.comp[row] = comp

    def draw(self, env: ComposedEnv, row: int, given: NDArray[np.float64] | None = None) -> None:
        """A new waypoint for ``row`` (4 uniforms drawn always), or ``given``, classified by the rule."""
        u = env.row_rng(row).random(4)
        _, grid, _ = self._grid(env, row)
        cols = self.columns(env, row)
        if given is not None:
            goal = np.asarray(given, np.float64)
        else:
            pick = cols.invalid if u[0] < self.invalid_prob or not len(cols.valid) else cols.valid
            iy, ix = pick[min(int(u[1] * len(pick)), len(pick) - 1)]
            cx, cy, _ = grid.centre(0, iy, ix)
            goal = np.array([cx + (u[2] - 0.5) * grid.voxel_m, cy + (u[3] - 0.5) * grid.voxel_m])
        env.goal[row] = goal
        self.valid[row] = cols.is_valid(grid, float(goal[0]), float(goal[1]), self.reach_radius_m)
        self.open[row] = True
        self.wp_steps[row] = 0
        p = env.pose[row]
        env.distance[row] = math.hypot(goal[0] - p[0], goal[1] - p[1])

    # ------------------------------------------------------------------ the step
    def update(self, env: ComposedEnv, state: TaskState) -> None:
        a = env.robot.last_action  # type: ignore[attr-defined]
        self.wp_steps += 1
        term = a == TERMINATE
        self.correct = term & (~self.valid | (state.distance < self.reach_radius_m))
        self.false = term & ~self.correct
        self.terminations += term
        self.ends = term & (self.waypoints_per_episode > 0) & (self.terminations >= self.waypoints_per_episode)
        c = self.counts
        c["valid_done"] += term & self.valid
        c["invalid_done"] += term & ~self.valid
        c["correct_valid"] += self.correct & self.valid
        c["correct_invalid"] += self.correct & ~self.valid
        c["false_terminations"] += self.false
        c["reached_steps"] += np.where(self.correct & self.valid, self.wp_steps, 0)
        self.open &= ~term

    def metrics(self, rows: NDArray[np.int64], collided: NDArray[np.bool_]) -> dict[str, NDArray[Any]]:
        """Per-episode counts of ``rows``: every waypoint met, the open one at the end included."""
        c = {k: v[rows].copy() for k, v in self.counts.items()}
        open_, valid = self.open[rows], self.valid[rows]
        return {
            "waypoints": c["valid_done"] + c["invalid_done"] + open_,
            "valid_waypoints": c["valid_done"] + (open_ & valid),
            "invalid_waypoints": c["invalid_done"] + (open_ & ~valid),
            "correct_valid": c["correct_valid"],
            "correct_invalid": c["correct_invalid"],
            "false_terminations": c["false_terminations"],
            "collisions": collided.astype(np.int64),
            "reached_steps": c["reached_steps"],
            "valid": valid.copy(),
        }


METRICS = ("waypoints", "valid_waypoints", "invalid_waypoints", "correct_valid", "correct_invalid",
           "false_terminations", "collisions", "reached_steps", "valid")  # fmt: skip
"""The per-episode counts :meth:`WaypointTracker.metrics` gives (``final_info`` and the eval records)."""


class WaypointSpawner(Spawner):
    """Starts (or the ``start`` option) and first waypoints (or the ``goal`` option) of new episodes."""

    def __init__(self, tracker: WaypointTracker) -> None:
        self.tracker = tracker

    def check_options(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        if "start" in opts:
            env.check_on_map(rows, "start", opts["start"][rows, :2])

    def place(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        t = self.tracker
        for i in rows.tolist():
            u = env.row_rng(i).random(2)
            if "start" in opts:
                env.pose[i] = opts["start"][i]
            else:
                _, grid, _ = t._grid(env, i)
                cells = t.start_cells(env, i)
                if not len(cells):
                    raise RuntimeError(f"world {env.worlds.world_id(env, i)} has no free voxel at the start height")
                iy, ix = cells[min(int(u[0] * len(cells)), len(cells) - 1)]
                cx, cy, _ = grid.centre(0, iy, ix)
                env.pose[i] = (cx, cy, (u[1] - 0.5) * 2.0 * math.pi)
        env.state.z[rows] = t.start_z_m
        if "start" in opts:
            worlds: FlightWorlds = env.worlds  # type: ignore[assignment]
            p = env.pose[rows]
            bad = ~worlds.free(env.world[rows], p[:, 0], p[:, 1], env.state.z[rows])
            if bad.any():
                k = int(np.argmax(bad))
                raise ValueError(
                    f"reset option start={p[k].tolist()} of row {rows[k]} collides at the start height {t.start_z_m} m"
                )
        for i in rows.tolist():
            t.set_component(env, i)
            t.draw(env, i, opts["goal"][i] if "goal" in opts else None)


# ---------------------------------------------------------------------- reward terms (seed 004, Table 3.1)
def correct_termination(state: TaskState, tracker: WaypointTracker) -> NDArray[np.float64]:
    """1 on a correct terminate."""
    return tracker.correct.astype(np.float64)


def false_termination(state: TaskState, tracker: WaypointTracker) -> NDArray[np.float64]:
    """1 on a false terminate."""
    return tracker.false.astype(np.float64)


def collision(state: TaskState) -> NDArray[np.float64]:
    """1 on the step that ends in ``collision``."""
    return state.ended_as("collision").astype(np.float64)


def progress(state: TaskState, actions: Any, threshold_m: float) -> NDArray[np.float64]:
    """+1 / -1 for a translation (forward, ascend, descend) that brings the drone more than ``threshold_m``
    closer to / farther from the waypoint horizontally (the code's 0.005 m), else 0."""
    a = actions.last_action
    moved = (a == FORWARD) | (a == UP) | (a == DOWN)
    delta = state.distance_prev - state.distance
    return np.where(moved & (delta > threshold_m), 1.0, np.where(moved & (delta < -threshold_m), -1.0, 0.0))


def manoeuvre(state: TaskState, actions: Any) -> NDArray[np.float64]:
    """1 for a rotation, ascend or descend (weighted -0.05 in Table 3.1)."""
    a = actions.last_action
    return ((a == LEFT) | (a == RIGHT) | (a == UP) | (a == DOWN)).astype(np.float64)


def terminated_correctly(state: TaskState, tracker: WaypointTracker) -> NDArray[np.bool_]:
    """The episode's last termination (K-th of ``waypoints_per_episode``) was correct."""
    return tracker.ends & tracker.correct


def terminated_falsely(state: TaskState, tracker: WaypointTracker) -> NDArray[np.bool_]:
    """The episode's last termination was false."""
    return tracker.ends & tracker.false


def per_100_waypoints(metrics: Sequence[Mapping[str, float]]) -> dict[str, float]:
    """Seed 004's figures pooled over episodes (their :data:`METRICS`): correct terminations on valid and on
    invalid waypoints [% of each], false terminations and collisions per 100 waypoints, steps per reached
    (correctly terminated valid) waypoint."""
    total = {k: float(sum(m[k] for m in metrics)) for k in METRICS if k != "valid"}

    def ratio(a: float, b: float, scale: float = 100.0) -> float:
        return scale * a / b if b else float("nan")

    return {
        "waypoints": total["waypoints"],
        "correct_valid_pct": ratio(total["correct_valid"], total["valid_waypoints"]),
        "correct_invalid_pct": ratio(total["correct_invalid"], total["invalid_waypoints"]),
        "false_terminations_per_100": ratio(total["false_terminations"], total["waypoints"]),
        "collisions_per_100": ratio(total["collisions"], total["waypoints"]),
        "steps_per_reached": ratio(total["reached_steps"], total["correct_valid"], 1.0),
    }
