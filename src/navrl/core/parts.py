"""The parts a composed env is made of (:mod:`navrl.core.composed`): their base classes and the robot state.

Each base class is the contract between the core loop and one layer above it: a
:class:`WorldSource` (``navrl.worlds``), a :class:`Robot` (``navrl.robots``), a :class:`Sensor`
(``navrl.sensors``), a :class:`Map` (``navrl.mapping``), a :class:`Monitor` and a
:class:`Spawner` (``navrl.tasks``). Every hook has
a do-nothing default, so a part overrides only what it uses; ``bind(env)`` is where a part
allocates its per-row buffers, once the batch size is known. Parts are plain picklable objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import gymnasium as gym
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.batched_env import Obs
from navrl.core.terms import TaskState

if TYPE_CHECKING:
    from navrl.core.composed import ComposedEnv

RowSel = NDArray[np.int64] | slice
"""Rows of the batch: an index array, or ``slice(None)`` for all of them."""
Opts = dict[str, NDArray[Any]]
"""Validated per-row reset options (:func:`navrl.core.composed.row_options`)."""


@dataclass
class RobotState:
    """Batched robot state, first axis the robot: a full 3D position and attitude, and the last command.

    ``pose`` holds (x [m], y [m], yaw [rad]) — what planar robots and planners use — and ``z``,
    ``roll``, ``pitch`` complete it to 6 DoF (roll positive left side up, pitch positive nose
    down, FLU body frame). Robots replace or write these arrays; observations copy them.
    """

    pose: NDArray[np.float64]
    z: NDArray[np.float64]
    roll: NDArray[np.float64]
    pitch: NDArray[np.float64]
    velocity: NDArray[np.float64]
    """The last command, (N, k) (k = 0 for robots without one)."""

    @classmethod
    def zeros(cls, n: int, command_dims: int = 0) -> RobotState:
        return cls(np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((n, command_dims)))

    @property
    def position(self) -> NDArray[np.float64]:
        """(N, 3) x, y, z [m] in the world frame."""
        return np.stack([self.pose[:, 0], self.pose[:, 1], self.z], axis=1)

    @property
    def attitude(self) -> NDArray[np.float64]:
        """(N, 3) roll, pitch, yaw [rad] (body to world: Rz(yaw) Ry(pitch) Rx(roll))."""
        return np.stack([self.roll, self.pitch, self.pose[:, 2]], axis=1)


class Part:
    """Base of every part: hooks that do nothing until a part overrides them."""

    def bind(self, env: ComposedEnv) -> None:
        """Allocate per-row buffers (``env.num_envs`` rows)."""

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        """New episodes began for ``rows`` (their poses, goals and derived state are set)."""

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """This part's keys of :meth:`ComposedEnv.planner_info` (document them in the docstring)."""
        return {}


class WorldSource(Part):
    """Where robots drive: draws each row's world (``env.world``) and answers queries about it."""

    bounds_m: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    """(x_min, y_min, x_max, y_max) of every world [m]."""

    def acquire(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        """Give ``rows`` their worlds, drawing only from ``env.row_rng(i)`` for row i."""
        raise NotImplementedError

    def world_id(self, env: ComposedEnv, row: int) -> int:
        raise NotImplementedError

    def collides(self, env: ComposedEnv, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_] | None:
        """Whether the robots of every row at (x, y) touch an obstacle; None for worlds without any."""
        return None


class Robot(Part):
    """A batched motion model: it writes ``env.state``."""

    config: Any
    radius_m: float
    """The robot is on the map while its centre is this far inside the bounds [m]."""
    action_space: gym.Space[Any]

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        """Derive the state of ``rows`` (attitude, height, command) at their new start poses."""

    def step(self, env: ComposedEnv, actions: NDArray[Any]) -> NDArray[np.bool_]:
        """Advance every row by one action; return whether each is still on the map."""
        raise NotImplementedError

    def attitude(
        self, env: ComposedEnv, rows: RowSel, x: NDArray[np.float64], y: NDArray[np.float64], yaw: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(roll, pitch, z) the robot would have at (x, y, yaw) on the worlds of ``rows`` (one row per pose)."""
        raise NotImplementedError(f"{type(self).__name__} has no attitude model")

    def tilt_ok(
        self, env: ComposedEnv, rows: RowSel, poses: NDArray[np.float64], max_tilt_deg: float
    ) -> NDArray[np.bool_]:
        """Whether the robot tilts less than ``max_tilt_deg`` at ``poses`` (x, y, yaw) on the worlds of ``rows``."""
        roll, pitch, _ = self.attitude(env, rows, poses[:, 0], poses[:, 1], poses[:, 2])
        limit = math.radians(max_tilt_deg)
        return (np.abs(roll) < limit) & (np.abs(pitch) < limit)


class Sensor(Part):
    """One observation entry: named columns of the flat ``state`` vector (``key = None``) or a Dict entry.

    A flat sensor declares ``fields`` (name, width) and their bounds, and fills its columns; a
    keyed sensor declares its whole space and returns its entry.
    """

    key: str | None = None
    fields: tuple[tuple[str, int], ...] = ()

    def space(self, env: ComposedEnv) -> Any:
        """(low, high) lists per column of a flat sensor; the ``gym.Space`` of a keyed one."""
        raise NotImplementedError

    def update(self, env: ComposedEnv) -> None:
        """Sense after a step (all rows)."""

    def fill(self, env: ComposedEnv, sel: RowSel, out: NDArray[np.float32]) -> None:
        """Write the rows ``sel`` of a flat sensor into ``out``, a view of its own columns."""
        raise NotImplementedError

    def read(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[Any]:
        """A keyed sensor's entry for ``rows`` (all when None), in an array the env never writes again."""
        raise NotImplementedError


class Map(Part):
    """What the robots have seen so far, one map per row, accumulated from the sensors.

    The core resets a row's map with its episode (after the sensors, so the map starts from the
    first view) and updates every map after the sensors on each step, before the task terms: a
    reward term reads the newly known area from :class:`~navrl.core.terms.TaskState` (``known``,
    ``known_prev``; ``coverage`` when the world gives a ground truth). A keyed sensor observes
    the map through :meth:`crop`. Maps are what a robot could know, never privileged.
    """

    name: str = "map"
    """The map's name in the recipe (``env.maps[name]``)."""

    def update(self, env: ComposedEnv) -> None:
        """Integrate the sensors' latest readings (all rows)."""
        raise NotImplementedError

    def known(self, env: ComposedEnv) -> NDArray[np.float64]:
        """(N,) known (observed) area or volume of every row's map, in the map's unit (m^2 or m^3)."""
        raise NotImplementedError

    def coverage(self, env: ComposedEnv) -> NDArray[np.float64] | None:
        """(N,) fraction in [0, 1] of the row's world's ground truth known; None when the world has none."""
        return None

    def crop(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[Any]:
        """The map around each robot of ``rows`` (all when None) as an observation entry."""
        raise NotImplementedError(f"{type(self).__name__} has no crop")

    def crop_space(self, env: ComposedEnv) -> gym.Space[Any]:
        """The ``gym.Space`` of one row of :meth:`crop` (called while the env builds its observation space)."""
        raise NotImplementedError(f"{type(self).__name__} has no crop")


class Monitor(Part):
    """A per-episode tracker that adds to the task state before the terminations (e.g. stuck)."""

    def update(self, env: ComposedEnv, state: TaskState) -> None:
        """Look at the step's task state (and write its fields) before the terminations."""


class Spawner:
    """Places new episodes: the start poses and goals of ``rows``, honouring the reset options.

    A spawner that draws candidates implements :class:`Proposal`'s hooks and calls
    :func:`navrl.core.composed.rejection_sample`.
    """

    draws: int = 0
    """Uniform numbers per candidate."""
    candidates: int = 32
    """Candidates per row and attempt."""
    attempts: int = 50

    def check_options(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        """Reject options this env cannot honour, before anything is drawn."""

    def place(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        raise NotImplementedError

    def propose(
        self, env: ComposedEnv, rows: NDArray[np.int64], u: NDArray[np.float64], opts: Opts
    ) -> tuple[NDArray[np.bool_], tuple[NDArray[Any], ...]]:
        """(ok (rows, candidates), values each (rows, candidates, ...)) from the uniforms ``u``."""
        raise NotImplementedError

    def accept(self, env: ComposedEnv, rows: NDArray[np.int64], values: tuple[NDArray[Any], ...]) -> None:
        """Keep ``values`` (the first good candidate of each row) for ``rows``."""
        raise NotImplementedError

    def failure(self, env: ComposedEnv, row: int) -> str:
        """The error message when ``row`` found no good candidate."""
        return f"no spawn found for row {row}"


class ObsField(NamedTuple):
    """Where a named observation entry lives: Dict ``key`` (None for a flat Box) and ``columns``."""

    key: str | None
    columns: slice


def field_of(obs: Obs, where: ObsField) -> NDArray[Any]:
    """The entry ``where`` of a batched (or single) observation."""
    part = np.asarray(obs if where.key is None else obs[where.key])
    return part if where.columns == slice(None) else part[..., where.columns]


def inside(
    bounds: tuple[float, float, float, float], margin: float, x: NDArray[np.float64], y: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Whether points (x, y) lie at least ``margin`` inside ``bounds``."""
    x0, y0, x1, y1 = bounds
    if type(x) is type(y) is np.ndarray and x.dtype == y.dtype == np.float64 and x.ndim == 1 and x.shape == y.shape:
        out = np.empty(x.shape, np.bool_)  # one compiled call instead of seven on a batch of points
        _inside(x0 + margin, x1 - margin, y0 + margin, y1 - margin, x, y, out)
        return out
    return (x >= x0 + margin) & (x <= x1 - margin) & (y >= y0 + margin) & (y <= y1 - margin)


@nb.njit(cache=True)
def _inside(
    x_lo: float, x_hi: float, y_lo: float, y_hi: float, x: NDArray[Any], y: NDArray[Any], out: NDArray[np.bool_]
) -> None:
    for i in range(x.shape[0]):
        out[i] = x[i] >= x_lo and x[i] <= x_hi and y[i] >= y_lo and y[i] <= y_hi
