"""A* on a terrain cost grid, and a planner that follows its path (seed 003, section III-C).

Seed 003 plans with A* on the terrain discretised into a grid whose cells carry a traversal cost
from local elevation gradients; steep cells get a prohibitively high cost; each cell has 8
neighbours, diagonal steps cost sqrt(2) times an axial one; ``f(n) = g(n) + h(n)`` with
``h(n) = lambda * Euclidean distance to the goal``. Here:

* :func:`cost_grid`: cost factor per cell ``1 + beta * |grad T|`` (``|grad T|`` from
  :func:`numpy.gradient`, i.e. the tangent of the slope), ``impassable_cost`` where the slope
  exceeds ``max_slope_deg``.
* :func:`astar`: the search, a numba kernel with a binary heap on preallocated arrays.
  The cost of a step is its length [m] times the mean cost factor of the two cells it joins
  (half the step lies in each cell), so a step costs at least its length and ``lambda = 1``
  makes the Euclidean heuristic admissible and consistent: the path is optimal.
* :class:`AStar`: the policy. It plans on the whole map (privileged) and follows the path with
  the vehicle's three discrete actions (pure pursuit), or with wheel speeds ``[v_left, v_right]``
  on a differential drive (``info["drive"] == "differential"``, ``navrl/Moose-v0``), where it
  uses :data:`DRIVE_CONFIG` unless given another.

One module above ~500 lines on purpose: the cost grid, the numba search and the path follower
share the grid geometry and are one idea (seed 003's A* baseline); split, each would import the
others' private helpers.
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import ArrayLike, NDArray

from navrl.core.config import check_range
from navrl.planners.reads import Reads
from navrl.robots.grid_yaw import FORWARD, LEFT, RIGHT, wrap_angle

_SQRT2 = math.sqrt(2.0)
_CACHE_WORLDS = 16  # worlds' cost grids kept (LRU): 8 MB each (2001 x 2001 map, stride 2), 32 MB at stride 1
_FINGERPRINT_STEP = 97  # heightmap probe spacing [cells] that tells worlds with equal ids apart


@dataclass(frozen=True)
class AStarConfig:
    """Cost model, search and path following of :class:`AStar` (defaults measured on RoughTerrain-v0)."""

    roughness_weight: float = 1.0
    """beta [-]: a cell's cost factor is ``1 + beta * |grad T|`` (|grad T| = tan(slope)), in [0, 1000]."""
    max_slope_deg: float = 35.0
    """Cells steeper than this are impassable [deg], in (0, 90]. The vehicle tips over at 60 deg of
    roll or pitch. Its tilt is the ground's slope over its 0.5 m x 0.4 m footprint, not that of the
    one 0.1 m cell under its centre, and it strays up to ``replan_distance_m`` from the path and
    cuts corners by up to ``lookahead_m``: 25 deg of margin covers steeper ground next to the path.
    On RoughTerrain-v0 limits from 30 to 55 deg gave the same success (98.8 to 99.6 %, 512
    episodes); nearly all tip-overs happen on paths that must cross impassable cells because no
    safe route exists. Flatter limits make that case more common (30 deg: twice the re-plans)."""
    impassable_cost: float = 1.0e6
    """Cost factor of an impassable cell [-], in [1, 1e12]: finite, so the planner still returns
    a path (the least bad one) when no safe route exists."""
    heuristic_weight: float = 1.0
    """lambda [-]: ``h = lambda * Euclidean distance``, in [0, 100]; 1 is admissible (every step costs
    at least its length), so the path is optimal; > 1 expands fewer cells for a path at most
    lambda times the optimum."""
    grid_stride: int = 2
    """Plan on every k-th grid point [cells], in [1, 16]: a k^2 times smaller grid whose cost
    factors are those of the points kept. 2 (0.2 m, one forward step) on RoughTerrain-v0: the same
    success as 1 (99.4 vs 99.2 %, 512 episodes; 97.5 vs 96.9 % with 0.4 to 1 m boulders) with
    a third to a quarter of the planning time and a quarter of the memory (see benchmarks/astar_planning.py)."""
    lookahead_m: float = 1.0
    """Pure pursuit: the vehicle steers to the path point this far ahead along the path [m],
    in (0, 100]. It must exceed the turning circle (15 deg and 0.1 m per turn: ~0.4 m radius)."""
    replan_distance_m: float = 1.0
    """Re-plan when the vehicle is farther than this from its path [m], in (0, 100]."""
    heading_tolerance_deg: float = 7.5
    """Drive forward when the waypoint lies within this angle of the heading, else turn [deg],
    in (0, 180]; half the 15 deg turn step, so a turn never overshoots the tolerance band."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.roughness_weight", self.roughness_weight, 0.0, 1000.0)
        check_range(f"{name}.max_slope_deg", self.max_slope_deg, 0.0, 90.0, low_open=True)
        check_range(f"{name}.impassable_cost", self.impassable_cost, 1.0, 1.0e12)
        check_range(f"{name}.heuristic_weight", self.heuristic_weight, 0.0, 100.0)
        if not isinstance(self.grid_stride, int | np.integer) or isinstance(self.grid_stride, bool):
            raise ValueError(f"{name}.grid_stride must be an integer in [1, 16]; got {self.grid_stride!r}")
        check_range(f"{name}.grid_stride", int(self.grid_stride), 1, 16)
        check_range(f"{name}.lookahead_m", self.lookahead_m, 0.0, 100.0, low_open=True)
        check_range(f"{name}.replan_distance_m", self.replan_distance_m, 0.0, 100.0, low_open=True)
        check_range(f"{name}.heading_tolerance_deg", self.heading_tolerance_deg, 0.0, 180.0, low_open=True)


DRIVE_CONFIG = AStarConfig(
    max_slope_deg=20.0,
    grid_stride=1,
    lookahead_m=3.0,
    replan_distance_m=2.0,
    heading_tolerance_deg=45.0,
)
"""A* on ``navrl/Moose-v0`` (1 m cells, a 1.6 m x 1.1 m robot that cannot climb 30 deg and tips over
at 35 deg of roll): every grid point, impassable beyond 20 deg (the robot's tilt is the slope over
its footprint, and it cuts corners), pursuit 3 m ahead, re-planning 2 m off the path; it rotates in
place while the pursuit point is more than 45 deg off its heading, else drives at full speed and
steers (see :meth:`AStar.act`)."""


def cost_grid(heights: ArrayLike, cell_m: float, config: AStarConfig | None = None) -> NDArray[np.float32]:
    """Cost factor [-] of every grid point of ``heights`` (H, W) [m] with spacing ``cell_m`` [m].

    ``1 + roughness_weight * |grad T|`` from central differences (:func:`numpy.gradient`),
    ``impassable_cost`` where the slope exceeds ``max_slope_deg``. Every factor is >= 1.
    """
    config = config or AStarConfig()
    h = np.asarray(heights, np.float32)
    if h.ndim != 2 or min(h.shape) < 2:
        raise ValueError(f"cost_grid: heights must be a 2D array of at least 2 x 2; got shape {h.shape}")
    check_range("cost_grid: cell_m", cell_m, 0.0, low_open=True)
    gy, gx = np.gradient(h, np.float32(cell_m))
    grad = np.hypot(gx, gy)
    cost = 1.0 + np.float32(config.roughness_weight) * grad
    cost[grad > np.float32(math.tan(math.radians(config.max_slope_deg)))] = config.impassable_cost
    return cost.astype(np.float32, copy=False)


# ---------------------------------------------------------------------------------------- search
class AStarWorkspace:
    """Search arrays for one grid shape, allocated once and reused by every search on that shape.

    A node's entries are valid only while ``stamp[node] == run``: a new search bumps ``run``
    instead of clearing ~100 MB (2001 x 2001 grid), so its set-up cost does not grow with the map.
    """

    def __init__(self, shape: tuple[int, int]) -> None:
        n = int(shape[0]) * int(shape[1])
        self.shape = (int(shape[0]), int(shape[1]))
        self.g = np.empty(n, np.float64)  # cost from the start [m]
        self.parent = np.empty(n, np.int32)
        self.slot = np.empty(n, np.int32)  # position in the heap; -1 once closed
        self.stamp = np.zeros(n, np.int32)
        self.heap_node = np.empty(n, np.int32)
        self.heap_f = np.empty(n, np.float64)
        self.heap_g = np.empty(n, np.float64)
        self.run = 0
        self.expanded = 0
        """Nodes closed by the last search."""

    def next_run(self) -> int:
        if self.run >= np.iinfo(np.int32).max - 1:
            self.stamp[:] = 0
            self.run = 0
        self.run += 1
        return self.run


# The open set is a binary min-heap of nodes on three parallel arrays (node, f, g) plus, per node,
# its heap position (``slot``), so a node found cheaper moves up in place (decrease-key) and the
# heap never holds more than one entry per node. Order: smaller f first, on equal f the larger g
# (the deeper node, nearer the goal: on flat ground this keeps A* from widening over the ties).
# Sifts move the hole, not the entry, and write the entry once where it lands.
@nb.njit(cache=True, inline="always")
def _sift_up(
    pos: int,
    node: int,
    f: float,
    g: float,
    heap_node: NDArray[np.int32],
    heap_f: NDArray[np.float64],
    heap_g: NDArray[np.float64],
    slot: NDArray[np.int32],
) -> None:
    """Place (node, f, g) at the hole ``pos`` or above it."""
    while pos > 0:
        up = (pos - 1) >> 1
        fu = heap_f[up]
        if fu < f or (fu == f and heap_g[up] >= g):
            break
        moved = heap_node[up]
        heap_node[pos] = moved
        heap_f[pos] = fu
        heap_g[pos] = heap_g[up]
        slot[moved] = pos
        pos = up
    heap_node[pos] = node
    heap_f[pos] = f
    heap_g[pos] = g
    slot[node] = pos


@nb.njit(cache=True, inline="always")
def _sift_down(
    pos: int,
    size: int,
    node: int,
    f: float,
    g: float,
    heap_node: NDArray[np.int32],
    heap_f: NDArray[np.float64],
    heap_g: NDArray[np.float64],
    slot: NDArray[np.int32],
) -> None:
    """Place (node, f, g) at the hole ``pos`` or below it, in a heap of ``size`` entries."""
    while True:
        child = 2 * pos + 1
        if child >= size:
            break
        fc = heap_f[child]
        gc = heap_g[child]
        right = child + 1
        if right < size:
            fr = heap_f[right]
            if fr < fc or (fr == fc and heap_g[right] > gc):
                child = right
                fc = fr
                gc = heap_g[right]
        if f < fc or (f == fc and g >= gc):
            break
        moved = heap_node[child]
        heap_node[pos] = moved
        heap_f[pos] = fc
        heap_g[pos] = gc
        slot[moved] = pos
        pos = child
    heap_node[pos] = node
    heap_f[pos] = f
    heap_g[pos] = g
    slot[node] = pos


@nb.njit(cache=True)
def _search(
    cost: NDArray[np.float32],
    start: int,
    goal: int,
    heuristic_weight: float,
    cell_m: float,
    run: int,
    g: NDArray[np.float64],
    parent: NDArray[np.int32],
    slot: NDArray[np.int32],
    stamp: NDArray[np.int32],
    heap_node: NDArray[np.int32],
    heap_f: NDArray[np.float64],
    heap_g: NDArray[np.float64],
) -> tuple[float, int]:
    """A* from node ``start`` to ``goal`` (flat indices into ``cost``); returns (cost [m], nodes closed).

    The cost is ``inf`` when the goal cannot be reached (only through cells of infinite cost).
    """
    rows, cols = cost.shape
    flat = cost.ravel()
    gi, gj = goal // cols, goal % cols
    di = np.array([0, 0, 1, -1, 1, 1, -1, -1])
    dj = np.array([1, -1, 0, 0, 1, -1, 1, -1])
    step = np.array([1.0, 1.0, 1.0, 1.0, _SQRT2, _SQRT2, _SQRT2, _SQRT2]) * (0.5 * cell_m)
    hw = heuristic_weight * cell_m

    stamp[start] = run
    g[start] = 0.0
    parent[start] = -1
    si, sj = start // cols, start % cols
    _sift_up(0, start, hw * math.sqrt((si - gi) ** 2 + (sj - gj) ** 2), 0.0, heap_node, heap_f, heap_g, slot)
    size = 1
    closed = 0
    while size > 0:
        node = heap_node[0]
        size -= 1
        if size > 0:  # the last entry fills the hole at the root
            last = heap_node[size]
            _sift_down(0, size, last, heap_f[size], heap_g[size], heap_node, heap_f, heap_g, slot)
        slot[node] = -1
        closed += 1
        if node == goal:
            return g[node], closed
        i, j = node // cols, node % cols
        c_here = np.float64(flat[node])  # sum in float64: float32 would round each step's cost
        g_here = g[node]
        for k in range(8):
            ni = i + di[k]
            nj = j + dj[k]
            if ni < 0 or ni >= rows or nj < 0 or nj >= cols:
                continue
            nb_node = ni * cols + nj
            c_there = np.float64(flat[nb_node])
            if c_there == np.inf:
                continue
            seen = stamp[nb_node] == run
            if seen and slot[nb_node] < 0:
                continue  # closed: with a consistent heuristic its g is final
            g_new = g_here + step[k] * (c_here + c_there)
            if seen and g_new >= g[nb_node]:
                continue
            g[nb_node] = g_new
            parent[nb_node] = node
            f_new = g_new + hw * math.sqrt((ni - gi) ** 2 + (nj - gj) ** 2)
            if seen:  # decrease key: the entry moves up from where it is
                pos = slot[nb_node]
            else:
                stamp[nb_node] = run
                pos = size
                size += 1
            _sift_up(pos, nb_node, f_new, g_new, heap_node, heap_f, heap_g, slot)
    return np.inf, closed


@nb.njit(cache=True)
def _trace(parent: NDArray[np.int32], goal: int, cols: int) -> NDArray[np.int64]:
    """(K, 2) (row, col) of the path from the start to ``goal`` by following parents."""
    count = 1
    node = goal
    while parent[node] >= 0:
        node = parent[node]
        count += 1
    path = np.empty((count, 2), np.int64)
    node = goal
    for k in range(count - 1, -1, -1):
        path[k, 0] = node // cols
        path[k, 1] = node % cols
        node = parent[node]
    return path


def astar(
    cost: NDArray[np.float32],
    start_ij: ArrayLike,
    goal_ij: ArrayLike,
    heuristic_weight: float = 1.0,
    cell_m: float = 1.0,
    *,
    workspace: AStarWorkspace | None = None,
    check_cost: bool = True,
) -> tuple[NDArray[np.int64], float]:
    """Least-cost 8-connected path on ``cost`` (H, W) from ``start_ij`` to ``goal_ij`` (row, col).

    A step between neighbouring cells a, b costs ``length * (cost[a] + cost[b]) / 2`` with
    ``length`` = ``cell_m`` axially and ``sqrt(2) * cell_m`` diagonally; cells of infinite cost
    are never entered. Cost factors must be >= 1 for the heuristic ``heuristic_weight * cell_m *
    Euclidean cells`` to be admissible at weight 1 (then the path is optimal; at weight w > 1 its
    cost is at most w times the optimum). Returns the path, (K, 2) int64 (row, col) from start to
    goal inclusive, and its cost [m], or an empty (0, 2) path and ``inf`` if the goal is
    unreachable. ``workspace`` (for this grid shape) avoids allocating the search arrays anew;
    ``check_cost=False`` skips the scan for negative or NaN factors (grids from :func:`cost_grid`).
    """
    cost = np.ascontiguousarray(cost, np.float32)
    if cost.ndim != 2 or cost.size == 0:
        raise ValueError(f"astar: cost must be a non-empty 2D array; got shape {cost.shape}")
    if cost.size >= np.iinfo(np.int32).max:
        raise ValueError(f"astar: cost grid of {cost.size} cells is too large (max 2**31 - 1)")
    check_range("astar: heuristic_weight", heuristic_weight, 0.0)
    check_range("astar: cell_m", cell_m, 0.0, low_open=True)
    if check_cost and not cost.min() >= 0.0:  # NaN fails too
        raise ValueError(f"astar: cost factors must be >= 0 (and not NaN); got minimum {cost.min()!r}")
    cols = cost.shape[1]
    s, t = _cell(start_ij, cost.shape, "start_ij"), _cell(goal_ij, cost.shape, "goal_ij")
    if workspace is None:
        workspace = AStarWorkspace(cost.shape)
    elif workspace.shape != cost.shape:
        raise ValueError(f"astar: workspace is for shape {workspace.shape}; cost has shape {cost.shape}")
    w = workspace
    total, w.expanded = _search(
        cost,
        s[0] * cols + s[1],
        t[0] * cols + t[1],
        float(heuristic_weight),
        float(cell_m),
        w.next_run(),
        w.g,
        w.parent,
        w.slot,
        w.stamp,
        w.heap_node,
        w.heap_f,
        w.heap_g,
    )
    if not math.isfinite(total):
        return np.zeros((0, 2), np.int64), math.inf
    return _trace(w.parent, t[0] * cols + t[1], cols), float(total)


def _cell(ij: ArrayLike, shape: tuple[int, int], what: str) -> tuple[int, int]:
    v = np.asarray(ij)
    if v.shape != (2,) or not np.issubdtype(v.dtype, np.integer) or not (0 <= v[0] < shape[0] and 0 <= v[1] < shape[1]):
        raise ValueError(f"astar: {what} must be integer (row, col) inside the grid {shape}; got {ij!r}")
    return int(v[0]), int(v[1])


@nb.njit(cache=True)
def _label(passable: NDArray[np.bool_], labels: NDArray[np.int32], queue: NDArray[np.int32]) -> int:
    """8-connected components of ``passable`` into ``labels`` (-1 elsewhere), breadth first; returns the count."""
    rows, cols = passable.shape
    count = 0
    for seed in range(rows * cols):
        if labels.flat[seed] != -2:
            continue
        labels.flat[seed] = count
        head, tail = 0, 1
        queue[0] = seed
        while head < tail:
            node = queue[head]
            head += 1
            i, j = node // cols, node % cols
            for ni in range(max(i - 1, 0), min(i + 2, rows)):
                for nj in range(max(j - 1, 0), min(j + 2, cols)):
                    other = ni * cols + nj
                    if labels.flat[other] == -2:
                        labels.flat[other] = count
                        queue[tail] = other
                        tail += 1
        count += 1
    return count


def _wheel_commands(error: NDArray[np.float64], tolerance: float, vehicle: Any) -> NDArray[np.float32]:
    """[v_left, v_right] that turn a differential drive by ``error`` [rad] towards its pursuit point.

    Beyond ``tolerance`` it rotates in place by the error (capped at the top yaw rate); within it,
    it drives at full speed and steers half the error away per step (no overshoot). Commands are
    scaled so that neither exceeds 1.
    """
    per_step = 2.0 * vehicle.max_wheel_speed_mps / vehicle.track_m * vehicle.step_duration_s
    in_place = np.abs(error) > tolerance
    turn = np.clip(np.where(in_place, error, 0.5 * error) / per_step, -1.0, 1.0)
    forward = np.where(in_place, 0.0, 1.0)
    left, right = forward - turn, forward + turn
    peak = np.maximum(1.0, np.maximum(np.abs(left), np.abs(right)))
    return np.stack([left / peak, right / peak], axis=1).astype(np.float32)


def passable_components(
    cost: NDArray[np.float32], impassable_cost: float
) -> tuple[NDArray[np.int32], NDArray[np.int64]]:
    """8-connected regions of cells cheaper than ``impassable_cost``: (labels (H, W), cells per label).

    Impassable cells get label -1. Two cells with the same label are joined by a safe route.
    """
    passable = np.asarray(cost) < impassable_cost
    labels = np.where(passable, np.int32(-2), np.int32(-1))
    count = _label(passable, labels, np.empty(labels.size, np.int32))
    return labels, np.bincount(labels[labels >= 0], minlength=count).astype(np.int64)


@dataclass(frozen=True)
class _World:
    """What the planner derives once per world: the strided cost grid and its safe regions."""

    cost: NDArray[np.float32]
    labels: NDArray[np.int32]
    sizes: NDArray[np.int64]

    def region_cells(self, ij: NDArray[np.int64]) -> int:
        """Cells of the safe region around ``ij``; 0 for an impassable cell."""
        label = self.labels[ij[0], ij[1]]
        return 0 if label < 0 else int(self.sizes[label])


# ---------------------------------------------------------------------------------------- planner
_GRID_KEYS = ("pose", "goal", "new_episode", "heights", "world", "world_id", "cell_m", "origin")
"""``planner_info`` keys A* reads on every robot: the whole terrain grid of the robot's world among them."""


class AStar:
    """Seed 003's A* baseline: plan a least-cost path on the full terrain map, then follow it.

    Knows (:attr:`reads`): **the whole map**. A* is the one baseline that sees the full terrain grid
    (privileged: ``info["heights"]`` of the robot's world), besides the pose and the goal. It
    reads only ``info`` from :meth:`RoughTerrainEnv.planner_info` and ignores ``obs``.

    Per row it keeps a plan (waypoints [m]). It plans when the row starts a new episode, when it
    has no plan, or when the vehicle is farther than ``replan_distance_m`` from its path. Cost
    grids are computed once per world (cached by world id and a fingerprint of the heights) and
    search arrays once per grid shape. Following is pure pursuit with the vehicle's own actions,
    vectorised over rows: aim at the path point ``lookahead_m`` ahead of the nearest one, turn
    (``1`` right, ``2`` left) while the bearing to it exceeds ``heading_tolerance_deg``, else
    drive forward. Planning loops over the rows that need it, in Python.

    On a differential drive (``info["drive"] == "differential"``) it uses ``drive_config``
    (:data:`DRIVE_CONFIG` by default), plans on ``heights * info["height_scale"]`` and answers
    ``(N, 2)`` wheel commands (:func:`_wheel_commands`); a planner switching between robot kinds
    forgets its cost grids and plans.

    Counters: ``plans`` (searches run), ``cost_grids_built``, ``planning_time_s`` (total search
    wall clock) and ``expanded`` (nodes closed, summed).
    """

    name = "a-star"
    reads = (
        Reads("navrl/RoughTerrain-v0", info=_GRID_KEYS),
        Reads("navrl/Moose-v0", info=(*_GRID_KEYS, "drive", "height_scale", "vehicle")),
    )
    privileged = True
    """Sees the whole map: reports mark its results "(full map)"."""

    def __init__(self, config: AStarConfig | None = None, drive_config: AStarConfig | None = None) -> None:
        for what, value in (("config", config), ("drive_config", drive_config)):
            if value is not None and not isinstance(value, AStarConfig):
                raise ValueError(f"AStar {what} must be an AStarConfig or None; got {value!r}")
        self.grid_config = config or AStarConfig()
        """Config for the discrete grid-yaw vehicle."""
        self.drive_config = drive_config or DRIVE_CONFIG
        """Config for a differential drive (``info["drive"] == "differential"``)."""
        self.config = self.grid_config
        """The config in use (the one of the last call's robot)."""
        self._worlds: OrderedDict[tuple[int, tuple[int, ...], int], _World] = OrderedDict()
        self._workspaces: dict[tuple[int, int], AStarWorkspace] = {}
        self._paths: list[NDArray[np.float64] | None] = []
        self._xy = np.zeros((0, 0, 2))  # (N, K_max, 2) waypoints [m], padded with the last one
        self._arc = np.zeros((0, 0))  # (N, K_max) distance along the path [m], padded with inf
        self._length = np.zeros(0, np.int64)
        self._progress = np.zeros(0, np.int64)  # index of the path point nearest the vehicle so far
        self._spacing = 0.1  # distance between neighbouring grid points of the plans [m]
        self.plans = 0
        self.cost_grids_built = 0
        self.planning_time_s = 0.0
        self.expanded = 0

    # ------------------------------------------------------------------ policy
    def act(self, obs: Any, info: Any = None) -> NDArray[Any]:
        """Discrete actions (N,) for the grid-yaw vehicle; wheel commands (N, 2) on a differential drive."""
        if not isinstance(info, dict) or "heights" not in info:
            raise ValueError("AStar.act needs info=env.planner_info() (pose, goal, heights, ...); got none")
        continuous = info.get("drive") == "differential"
        config = self.drive_config if continuous else self.grid_config
        if config is not self.config:  # cost grids and plans depend on the config
            self.config = config
            self._worlds.clear()
            self._paths = []
        pose = np.asarray(info["pose"], np.float64)
        goal = np.asarray(info["goal"], np.float64)
        n = len(pose)
        self._spacing = float(info["cell_m"]) * self.config.grid_stride
        if len(self._paths) != n:
            self._paths = [None] * n
            self._layout(np.arange(n))
        new = np.asarray(info["new_episode"], bool)
        need = new | np.array([p is None for p in self._paths])
        dist, target = self._follow(pose)
        need |= dist > self.config.replan_distance_m
        rows = np.flatnonzero(need)
        if rows.size:
            for i in rows:
                self._paths[i] = self._plan(info, int(i), pose[i], goal[i])
            self._layout(rows)
            dist, target = self._follow(pose)
        bearing = np.arctan2(target[:, 1] - pose[:, 1], target[:, 0] - pose[:, 0])
        error = wrap_angle(bearing - pose[:, 2])
        tol = math.radians(self.config.heading_tolerance_deg)
        if continuous:
            return _wheel_commands(error, tol, info["vehicle"])
        return np.where(error > tol, LEFT, np.where(error < -tol, RIGHT, FORWARD)).astype(np.int64)

    # ------------------------------------------------------------------ planning
    def world_for(self, info: dict[str, Any], row: int) -> _World:
        """Cost grid and safe regions of row ``row``'s world, computed on first use and cached."""
        heights = info["heights"][int(info["world"][row])]
        if "height_scale" in info and float(info["height_scale"][row]) != 1.0:  # a curriculum's gentler world
            heights = heights * np.float32(info["height_scale"][row])
        # world ids repeat across envs with other pool seeds or terrain configs: add a fingerprint
        probe = heights[::_FINGERPRINT_STEP, ::_FINGERPRINT_STEP]
        key = (int(info["world_id"][row]), heights.shape, hash(probe.tobytes()))
        world = self._worlds.get(key)
        if world is None:
            k = self.config.grid_stride
            cost = np.ascontiguousarray(cost_grid(heights, float(info["cell_m"]), self.config)[::k, ::k])
            world = _World(cost, *passable_components(cost, self.config.impassable_cost))
            self._worlds[key] = world
            self.cost_grids_built += 1
            while len(self._worlds) > _CACHE_WORLDS:
                self._worlds.popitem(last=False)
        else:
            self._worlds.move_to_end(key)
        return world

    def _plan(
        self, info: dict[str, Any], row: int, pose: NDArray[np.float64], goal: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        world = self.world_for(info, row)
        cost = world.cost
        spacing = float(info["cell_m"]) * self.config.grid_stride
        ox, oy = (float(v) for v in info["origin"])
        rows, cols = cost.shape

        def to_cell(x: float, y: float) -> NDArray[np.int64]:
            i = min(max(round((y - oy) / spacing), 0), rows - 1)
            j = min(max(round((x - ox) / spacing), 0), cols - 1)
            return np.array([i, j], np.int64)

        ws = self._workspaces.get(cost.shape)
        if ws is None:
            ws = self._workspaces[cost.shape] = AStarWorkspace(cost.shape)
        start, end = to_cell(pose[0], pose[1]), to_cell(goal[0], goal[1])
        # Without a safe route, A* must close every cell it can reach safely before it pays for
        # an impassable one: from a goal enclosed by steep ground it would flood the whole map
        # (~3 s at 2001 x 2001). Steps cost the same both ways, so search from the end whose safe
        # region is smaller and reverse the path: same cost, the flood stays in that region.
        backward = world.labels[start[0], start[1]] != world.labels[end[0], end[1]] and world.region_cells(
            end
        ) < world.region_cells(start)
        t0 = time.perf_counter()
        if backward:
            path, _ = astar(cost, end, start, self.config.heuristic_weight, spacing, workspace=ws, check_cost=False)
            path = path[::-1]
        else:
            path, _ = astar(cost, start, end, self.config.heuristic_weight, spacing, workspace=ws, check_cost=False)
        self.planning_time_s += time.perf_counter() - t0
        self.plans += 1
        self.expanded += ws.expanded
        xy = np.empty((len(path) + 1, 2))
        xy[:-1, 0] = ox + path[:, 1] * spacing
        xy[:-1, 1] = oy + path[:, 0] * spacing
        xy[-1] = goal  # end exactly on the goal, not on its grid point
        return xy

    # ------------------------------------------------------------------ following
    def _layout(self, replanned: NDArray[np.int64]) -> None:
        """Write the ``replanned`` rows' paths into the padded arrays of vectorised following.

        The arrays grow (and every row is rewritten) only when a path is longer than all before.
        """
        n = len(self._paths)
        lengths = np.array([0 if p is None else len(p) for p in self._paths], np.int64)
        k = int(lengths.max(initial=1))
        if self._arc.shape[0] != n or k > self._arc.shape[1]:
            self._xy = np.zeros((n, k, 2))
            self._arc = np.full((n, k), np.inf)
            self._progress = np.zeros(n, np.int64)
            replanned = np.arange(n)
        for i in replanned:
            p = self._paths[i]
            self._arc[i] = np.inf
            if p is None:
                continue
            self._xy[i, : len(p)] = p
            self._xy[i, len(p) :] = p[-1]
            self._arc[i, 0] = 0.0
            self._arc[i, 1 : len(p)] = np.cumsum(np.hypot(*np.diff(p, axis=0).T))
        self._progress[replanned] = 0
        self._length = lengths

    def _follow(self, pose: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Distance of every vehicle to its path [m] (inf without one) and its pursuit target (N, 2)."""
        n, k = self._arc.shape
        c = self.config
        if k == 0 or n == 0:
            return np.full(n, np.inf), pose[:, :2].copy()
        # path points lie one grid step apart (diagonals further), so this window holds the
        # lookahead point and lets the nearest point run ahead of a vehicle that cut a corner
        window = min(k, max(8, math.ceil(3.0 * (c.lookahead_m + c.replan_distance_m) / self._spacing)))
        rows = np.arange(n)[:, None]
        idx = np.minimum(self._progress[:, None] + np.arange(window), k - 1)
        pts = self._xy[rows, idx]
        d = np.hypot(pts[..., 0] - pose[:, None, 0], pts[..., 1] - pose[:, None, 1])
        d[~np.isfinite(self._arc[rows, idx])] = np.inf
        nearest = np.argmin(d, axis=1)
        dist = d[np.arange(n), nearest]
        self._progress = np.where(np.isfinite(dist), idx[np.arange(n), nearest], self._progress)
        # pursuit target: the first point at least lookahead_m along the path past the nearest one
        idx = np.minimum(self._progress[:, None] + np.arange(window), k - 1)
        arc = self._arc[rows, idx]
        ahead = np.isfinite(arc) & (arc >= self._arc[np.arange(n), self._progress][:, None] + c.lookahead_m)
        last = np.minimum(self._length - 1, idx[:, -1]).clip(0)
        target_idx = np.where(ahead.any(axis=1), idx[np.arange(n), np.argmax(ahead, axis=1)], last)
        target = self._xy[np.arange(n), target_idx]
        return dist, target
