"""The composed env: the one loop every navrl environment runs; an env module only declares its parts.

An env module is a recipe (STYLE.md, after Isaac Lab's manager-based env and MiniGrid's
``core/`` vs ``envs/`` split): it names a **world source** (the worlds robots point into), a
**robot** (batched state and ``step``), a list of **sensors** (each declares its observation
entries and fills its rows), **maps** (what the sensors saw, accumulated per row), **task terms**
(rewards, and terminations that name the outcome they cause), **monitors** (per-episode trackers
such as a stuck detector), a **spawner** (what a new episode draws) and a renderer.
:class:`ComposedEnv` owns everything they share:

- ``reset``: the per-row reset options (``world``, ``start``, ``goal``) validated once, the world
  draw, the spawner (whose rejection loop is :func:`rejection_sample`), derived state, sensors;
- ``step``: robot step -> distance and path length -> sensors -> maps ->
  :class:`~navrl.core.terms.TaskState` -> monitors -> terminations (outcome codes) -> rewards
  -> the render trail;
- episode info: ``final_info`` holds ``is_success``, ``outcome``, ``planned_distance_m``,
  ``travelled_distance_m``, ``final_pose`` and the env's :attr:`ComposedEnv.metric_names`;
  :attr:`ComposedEnv.outcomes` are the termination terms' names plus ``"timeout"``;
- privileged :meth:`ComposedEnv.planner_info` (core keys plus the world's, robot's, sensors');
- named observations: :attr:`ComposedEnv.observation_fields` maps a name to its Dict key and
  columns, so consumers read ``field(obs, "goal_bearing")`` instead of a column number.

The core knows the parts only through their base classes (:mod:`navrl.core.parts`); it never
imports a world, robot or sensor (they live in the layers above).

Randomness: row i draws, from its own generator only and in this order, its world (the world
source), then blocks of spawn candidates (the spawner), then whatever its robot draws for the
episode in ``place`` (a dynamic vehicle's friction); nothing else draws, so the per-row seed
rule of :class:`~navrl.core.batched_env.BatchedEnv` holds for every recipe.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.batched_env import BatchedEnv, Obs
from navrl.core.parts import (
    Map,
    Monitor,
    ObsField,
    Opts,
    Part,
    Robot,
    RobotState,
    RowSel,
    Sensor,
    Spawner,
    WorldSource,
    field_of,
    inside,
)
from navrl.core.terms import RewardTerm, TaskState, TerminationTerm, compute_rewards, compute_terminations

__all__ = [
    "RESET_OPTIONS",
    "STATE_KEY",
    "ComposedEnv",
    "Map",
    "Monitor",
    "ObsField",
    "Opts",
    "Part",
    "Recipe",
    "Robot",
    "RobotState",
    "RowSel",
    "Sensor",
    "Spawner",
    "WorldSource",
    "field_of",
    "inside",
    "rejection_sample",
    "row_options",
]

RESET_OPTIONS: dict[str, tuple[int, ...]] = {"world": (), "start": (3,), "goal": (2,)}
"""Per-row reset options and the shape of one row's value: world id, start (x, y, yaw), goal (x, y)."""
STATE_KEY = "state"
"""Dict key of the flat observation part when some sensor has an entry of its own (absent when no sensor
fills a flat column: a recipe of keyed sensors only observes their entries alone)."""


def rejection_sample(env: ComposedEnv, rows: NDArray[np.int64], p: Spawner, opts: Opts) -> None:
    """The spawn loop of every env: blocks of candidates per row until each row has one that is ok.

    Row i draws ``(candidates, draws)`` uniforms per attempt from its own generator only; the
    candidates of all pending rows are checked in one call; the first good one is kept.
    """
    pending = rows
    for _ in range(p.attempts):
        if pending.size == 0:
            return
        u = np.stack([env.row_rng(int(i)).random((p.candidates, p.draws)) for i in pending])
        ok, values = p.propose(env, pending, u, opts)
        found = ok.any(axis=1)
        first = np.argmax(ok, axis=1)[found]
        p.accept(env, pending[found], tuple(v[found, first] for v in values))
        pending = pending[~found]
    if pending.size:
        raise SpawnError(f"{type(env.config).__name__}: {p.failure(env, int(pending[0]))}")


class SpawnError(ValueError, RuntimeError):
    """No start (or goal) the config allows was found in a world: the config asks for what its worlds
    cannot give (ground gentler than the terrain has, room the obstacles leave none of). A ``ValueError``
    naming the config and its fields (a ``RuntimeError`` too, as it was before issue 23)."""


@dataclass
class Recipe:
    """The parts of an env, as its module declares them."""

    worlds: WorldSource
    robot: Robot
    sensors: Sequence[Sensor]
    rewards: Sequence[RewardTerm]
    terminations: Sequence[TerminationTerm]
    spawner: Spawner
    monitors: Sequence[Monitor] = field(default_factory=tuple)
    maps: Sequence[Map] = field(default_factory=tuple)
    """Maps updated from the sensors every step; the first one feeds ``known`` / ``coverage`` of the task state."""
    goal_tolerance_m: float = 1.0
    """Success radius, for planners (the termination terms hold their own)."""


# ---------------------------------------------------------------------- the env
class ComposedEnv(BatchedEnv):
    """A :class:`BatchedEnv` whose mechanics are the parts of a :class:`Recipe` (module docstring)."""

    metric_names: tuple[str, ...] = ()
    """Env-specific per-episode values added to ``final_info`` (:meth:`episode_metrics`)."""

    def __init__(
        self,
        num_envs: int,
        config: Any,
        recipe: Recipe,
        max_episode_steps: int,
        render_mode: str | None = None,
    ) -> None:
        _check_recipe(recipe)
        self.config = config
        self.recipe = recipe
        self.worlds, self.robot, self.sensors = recipe.worlds, recipe.robot, list(recipe.sensors)
        self.maps: dict[str, Map] = {m.name: m for m in recipe.maps}
        """The recipe's maps by name."""
        self._rewards, self._terminations = list(recipe.rewards), list(recipe.terminations)
        self.outcome_names = ("running", *(t.name for t in self._terminations), "timeout")
        """Outcome names by code: termination terms 1..K in priority order, then the time limit."""
        self._outcome_array = np.array(self.outcome_names, dtype=f"<U{max(map(len, self.outcome_names))}")
        self._flat = [s for s in self.sensors if s.key is None]
        self._keyed = [s for s in self.sensors if s.key is not None]
        space, self.observation_fields = self._observation_layout()
        super().__init__(num_envs, space, recipe.robot.action_space, max_episode_steps, render_mode)
        n = self.num_envs
        self.state = RobotState.zeros(n, _command_dims(recipe.robot.action_space))
        self.goal = np.zeros((n, 2))
        self.distance = np.zeros(n)
        """Distance to the goal [m]."""
        self.world = np.zeros(n, np.int64)
        """Index of every robot's world in the world source's storage."""
        self.outcome = np.zeros(n, np.int8)
        self.planned_distance = np.zeros(n)
        """Straight-line start-goal distance of the current episode [m]."""
        self.travelled = np.zeros(n)
        """Distance driven in the current episode [m]."""
        self.reward_terms: dict[str, NDArray[np.float32]] = {}
        self.trail_rows: tuple[int, ...] = ()
        """Rows whose path is kept for rendering besides ``render_row`` (videos of several rows of one batch)."""
        self._trails: dict[int, list[tuple[float, float]]] = {}
        for part in (self.worlds, self.robot, *self.sensors, *self.maps.values(), *recipe.monitors):
            part.bind(self)

    # ------------------------------------------------------------------ state views
    @property
    def pose(self) -> NDArray[np.float64]:
        """(x [m], y [m], yaw [rad]) of every robot."""
        return self.state.pose

    @property
    def roll(self) -> NDArray[np.float64]:
        return self.state.roll

    @property
    def pitch(self) -> NDArray[np.float64]:
        return self.state.pitch

    @property
    def height(self) -> NDArray[np.float64]:
        """Height z [m] of every robot."""
        return self.state.z

    @property
    def outcomes(self) -> tuple[str, ...]:
        """Every outcome an episode can end with: the termination terms' names, then "timeout"."""
        return self.outcome_names[1:]

    # ------------------------------------------------------------------ episodes
    def _reset_rows(self, rows: NDArray[np.int64], options: dict[str, Any] | None) -> None:
        opts = row_options(options or {}, self.num_envs)
        self.recipe.spawner.check_options(self, rows, opts)
        self._begin_episodes(rows)
        self.worlds.acquire(self, rows, opts)
        self.recipe.spawner.place(self, rows, opts)
        self.outcome[rows] = 0
        self.travelled[rows] = 0.0
        self.robot.place(self, rows)
        pose = self.state.pose[rows]
        self.distance[rows] = np.hypot(self.goal[rows, 0] - pose[:, 0], self.goal[rows, 1] - pose[:, 1])
        self.planned_distance[rows] = self.distance[rows]
        for m in self.recipe.monitors:
            m.reset(self, rows)
        for s in self.sensors:
            s.reset(self, rows)
        for mp in self.maps.values():
            mp.reset(self, rows)
        if self.render_mode is not None:
            for r in self._tracked():
                if r in rows:
                    self._trails[r] = [(float(self.pose[r, 0]), float(self.pose[r, 1]))]

    def _begin_episodes(self, rows: NDArray[np.int64]) -> None:
        """Hook before the world draw of new episodes (a curriculum sets its stage here)."""

    def check_on_map(self, rows: NDArray[np.int64], name: str, xy: NDArray[np.float64]) -> None:
        """Raise ``ValueError`` naming the reset option when a row's point is off the map."""
        x0, y0, x1, y1 = self.worlds.bounds_m
        r = self.robot.radius_m
        bad = ~inside(self.worlds.bounds_m, r, xy[:, 0], xy[:, 1])
        if bad.any():
            k = int(np.argmax(bad))
            box = (
                f"[{x0 + r:g}, {x1 - r:g}]^2"
                if (x0, x1) == (y0, y1)
                else f"[{x0 + r:g}, {x1 - r:g}] x [{y0 + r:g}, {y1 - r:g}]"
            )
            raise ValueError(f"reset option {name}={xy[k].tolist()} of row {rows[k]} is not on the map {box}")

    # ------------------------------------------------------------------ the loop
    def _advance(self, actions: NDArray[Any]) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
        distance_prev = self.distance
        xy_prev = self.state.pose[:, :2].copy()
        on_map = self.robot.step(self, actions)
        pose = self.state.pose
        self.distance = np.empty(self.num_envs)  # a new array: the task state keeps the previous one
        _progress(pose, xy_prev, self.goal, self.travelled, self.distance)
        for s in self.sensors:
            s.update(self)
        main_map = next(iter(self.maps.values()), None)
        known_prev = None if main_map is None else main_map.known(self).copy()
        for mp in self.maps.values():
            mp.update(self)
        elapsed = self.elapsed + 1
        state = TaskState(
            distance_prev,
            self.distance,
            self.state.roll,
            self.state.pitch,
            on_map,
            collided=self.worlds.collides(self, pose[:, 0], pose[:, 1]),
            elapsed=elapsed,
            last_step=elapsed >= self.max_episode_steps,
            planned_distance=self.planned_distance,
            known_prev=known_prev,
            known=None if main_map is None else main_map.known(self),
            coverage=None if main_map is None else main_map.coverage(self),
            outcome_names=self.outcome_names,
        )
        for m in self.recipe.monitors:
            m.update(self, state)
        terminated, self.outcome = compute_terminations(self._terminations, state)
        state.outcome = self.outcome
        reward, self.reward_terms = compute_rewards(self._rewards, state)
        self._end_step(state, terminated)
        if self.render_mode is not None:
            for r in self._tracked():
                self._trails.setdefault(r, []).append((float(pose[r, 0]), float(pose[r, 1])))
        return reward, terminated

    def _end_step(self, state: TaskState, terminated: NDArray[np.bool_]) -> None:
        """Hook after the rewards (a curriculum counts finished episodes here)."""

    # ------------------------------------------------------------------ observations and info
    def _observation_layout(self) -> tuple[gym.Space[Any], dict[str, ObsField]]:
        lows: list[float] = []
        highs: list[float] = []
        fields: dict[str, ObsField] = {}
        self._columns: list[slice] = []
        key = STATE_KEY if self._keyed else None
        for s in self._flat:
            low, high = s.space(self)
            start = len(lows)
            for name, width in s.fields:
                fields[name] = ObsField(key, slice(start, start + width))
                start += width
            if start != len(lows) + len(low) or len(low) != len(high):
                raise ValueError(f"{type(s).__name__} declares {start - len(lows)} columns but bounds for {len(low)}")
            self._columns.append(slice(len(lows), start))
            lows += low
            highs += high
        box = gym.spaces.Box(np.array(lows, np.float32), np.array(highs, np.float32), dtype=np.float32)
        self._width = len(lows)
        if not self._keyed:
            return box, fields
        entries: dict[str, gym.Space[Any]] = {STATE_KEY: box} if self._width else {}  # no empty flat part
        for s in self._keyed:
            entries[str(s.key)] = s.space(self)
            fields[str(s.key)] = ObsField(s.key, slice(None))
        return gym.spaces.Dict(entries), fields

    def _observe(self, rows: NDArray[np.int64] | None = None) -> Obs:
        sel: RowSel = slice(None) if rows is None else rows
        m = self.num_envs if rows is None else len(rows)
        flat = np.empty((m, self._width), np.float32)
        for s, columns in zip(self._flat, self._columns, strict=True):
            s.fill(self, sel, flat[:, columns])
        if not self._keyed:
            return flat
        keyed = {str(s.key): s.read(self, rows) for s in self._keyed}
        return {STATE_KEY: flat, **keyed} if self._width else keyed

    def field(self, obs: Obs, name: str) -> NDArray[Any]:
        """The observation entry ``name`` (see :attr:`observation_fields`) of ``obs``."""
        if name not in self.observation_fields:
            raise KeyError(f"{type(self).__name__} observes no {name!r}; it has {sorted(self.observation_fields)}")
        return field_of(obs, self.observation_fields[name])

    def episode_metrics(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        """Per-row values named by :attr:`metric_names` for episodes of ``rows`` that just ended."""
        return {}

    def _episode_info(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        code = self.outcome[rows].copy()
        code[code == 0] = len(self.outcome_names) - 1  # "timeout"
        success = self.outcome_names.index("success") if "success" in self.outcome_names else -1
        info = {
            "is_success": code == success,
            "outcome": self._outcome_array[code],
            "planned_distance_m": self.planned_distance[rows].copy(),
            "travelled_distance_m": self.travelled[rows].copy(),
            "final_pose": self.pose[rows].copy(),
        }
        metrics = self.episode_metrics(rows)
        if set(metrics) != set(self.metric_names):
            raise RuntimeError(
                f"{type(self).__name__}.episode_metrics gave {sorted(metrics)}; declared {self.metric_names}"
            )
        info.update(metrics)
        return info

    def _step_info(self, row: int) -> dict[str, Any]:
        return {
            "pose": self.pose[row].copy(),
            "goal": self.goal[row].copy(),
            "distance_to_goal": float(self.distance[row]),
            "roll": float(self.roll[row]),
            "pitch": float(self.pitch[row]),
            "world_id": self.worlds.world_id(self, row),
            "reward_terms": {k: float(v[row]) for k, v in self.reward_terms.items()},
        }

    def planner_info(self) -> dict[str, Any]:
        """Privileged state for classical planners (arrays over all rows; views, do not modify).

        Core keys: ``pose`` (N, 3) x, y, yaw; ``goal`` (N, 2); ``roll``, ``pitch`` (N,) [rad];
        ``new_episode`` (N,) rows whose episode began since the last step; ``goal_tolerance_m``;
        ``observation_fields`` (name -> :class:`ObsField`: where each named entry of the observation is).
        The world, robot and sensors add theirs (each env's docstring lists them); what a planner
        may use of it is its own contract, stated in its docstring.
        """
        info: dict[str, Any] = {
            "pose": self.pose,
            "goal": self.goal,
            "roll": self.roll,
            "pitch": self.pitch,
            "new_episode": self.elapsed == 0,
            "observation_fields": self.observation_fields,
        }
        info.update(self.worlds.planner_info(self))
        info.update(self.robot.planner_info(self))
        for part in (*self.sensors, *self.maps.values()):
            info.update(part.planner_info(self))
        info["goal_tolerance_m"] = self.recipe.goal_tolerance_m
        return info

    def _tracked(self) -> set[int]:
        return {int(self.render_row), *(int(r) for r in self.trail_rows)}

    def trail(self, row: int) -> NDArray[np.float64]:
        """The path of ``row`` in this episode for rendering (``render_row``'s and ``trail_rows``' only;
        else its position)."""
        if row in self._tracked() and self._trails.get(row):
            return np.asarray(self._trails[row])
        return self.pose[row : row + 1, :2]


def _check_recipe(r: Recipe) -> None:
    """Fail early, naming the part, when a recipe is not made of parts (config validation of the core)."""
    single: tuple[tuple[str, object, type], ...] = (
        ("worlds", r.worlds, WorldSource),
        ("robot", r.robot, Robot),
        ("spawner", r.spawner, Spawner),
    )
    for name, part, base in single:
        if not isinstance(part, base):
            raise TypeError(f"Recipe.{name} must be a {base.__name__}; got {part!r}")
    many: tuple[tuple[str, Sequence[object], type], ...] = (
        ("sensors", r.sensors, Sensor),
        ("monitors", r.monitors, Monitor),
        ("maps", r.maps, Map),
    )
    for name, parts, base in many:
        bad = [p for p in parts if not isinstance(p, base)]
        if bad:
            raise TypeError(f"Recipe.{name} must hold {base.__name__}s; got {bad[0]!r}")
    map_names = [m.name for m in r.maps]
    if len(set(map_names)) != len(map_names):
        raise ValueError(f"Recipe.maps need distinct names; got {map_names}")
    if not r.sensors:
        raise ValueError("Recipe.sensors is empty: an env must observe something")
    names = [t.name for t in r.terminations]
    if len(set(names)) != len(names) or {"running", "timeout"} & set(names):
        raise ValueError(
            f"Recipe.terminations need distinct outcome names other than 'running' and 'timeout'; got {names}"
        )
    fields = [f for s in r.sensors for f, _ in s.fields] + [str(s.key) for s in r.sensors if s.key is not None]
    if len(set(fields)) != len(fields):
        raise ValueError(f"Recipe.sensors declare an observation field twice: {fields}")


def row_options(options: dict[str, Any], n: int) -> dict[str, NDArray[Any]]:
    """Per-row arrays of the reset options (:data:`RESET_OPTIONS`); a single value applies to every row."""
    unknown = sorted(set(options) - set(RESET_OPTIONS))
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; allowed: {sorted(RESET_OPTIONS)}")
    out = {}
    for key, shape in RESET_OPTIONS.items():
        if key not in options:
            continue
        v = np.asarray(options[key], np.float64 if key != "world" else np.int64)
        if v.shape == shape:
            v = np.broadcast_to(v, (n, *shape))
        if v.shape != (n, *shape) or not np.all(np.isfinite(v)):
            raise ValueError(f"reset option {key!r} must be finite with shape {shape} or {(n, *shape)}; got {v.shape}")
        if key == "world" and (v < 0).any():
            raise ValueError(f"reset option 'world': a world id must be an integer >= 0; got {int(v.min())}")
        out[key] = v
    return out


@nb.njit(cache=True)
def _progress(
    pose: NDArray[np.float64],
    xy_prev: NDArray[np.float64],
    goal: NDArray[np.float64],
    travelled: NDArray[np.float64],
    distance: NDArray[np.float64],
) -> None:
    """Distance to the goal after a step and the distance driven in it, added to ``travelled`` [m]
    (libm's hypot, as numpy's: the same numbers as ``np.hypot``)."""
    for i in range(pose.shape[0]):
        distance[i] = math.hypot(goal[i, 0] - pose[i, 0], goal[i, 1] - pose[i, 1])
        travelled[i] += math.hypot(pose[i, 0] - xy_prev[i, 0], pose[i, 1] - xy_prev[i, 1])


def _command_dims(space: gym.Space[Any]) -> int:
    return int(space.shape[0]) if isinstance(space, gym.spaces.Box) and len(space.shape) == 1 else 0
