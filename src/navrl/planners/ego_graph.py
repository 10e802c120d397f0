"""Ego-graph of candidate paths (seed 000, "Baseline-2"): the immediate- and local-range baseline.

From the current pose the planner expands every sequence of ``depth`` actions with the vehicle's
own motion model, drops the paths that break the safety limits anywhere, scores the rest by seed
000's

    cost(path) = sum over nodes q of  heading(yaw_q) + alpha * |grad T(x_q, y_q)|

and executes only the first action of the cheapest path. Depth 1 is the counterpart of
immediate-range sensing (one-step look-ahead), depth 5 of local-range sensing (3.2 m patch).

The 3^d paths share their prefixes, so the planner works on the tree of
``3 + 9 + ... + 3^d`` distinct nodes (363 at depth 5, against 1,215 path nodes), level by level:
node ``j`` of level ``k`` is reached from node ``j // 3`` of level ``k - 1`` by action ``j % 3``,
so leaf ``j``'s first action is ``j // 3^(d-1)``. The attitude of every node of every robot comes
from one call of the :func:`~navrl.robots.grid_yaw.attitude` kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.config import build, check_choice, check_range
from navrl.planners.reads import Reads
from navrl.robots.grid_yaw import GridYawVehicleConfig, attitude, next_pose, wrap_angle
from navrl.worlds.terrain import heightmap_stack, sample_height_grad

GRADIENTS = ("footprint", "point")
MAX_DEPTH = 8
_INFO_KEYS = ("pose", "goal", "world", "heights", "cell_m", "origin", "map_size_m", "edge_m", "vehicle", "max_tilt_deg")


@dataclass(frozen=True)
class EgoGraphConfig:
    """Depth and cost weights of seed 000's ego-graph (Baseline-2)."""

    depth: int = 5
    """Actions per candidate path [-], integer in [1, 8]; 1 = immediate-range, 5 = local-range
    counterpart (seed 000). The graph has 3^depth paths."""
    alpha: float = 3.0
    """Weight alpha of the terrain term [rad per unit gradient (m/m)], >= 0: with 3 a node on a
    gradient of 1 (45 deg) costs as much as 3 rad of heading error. Chosen by a sweep on training
    episodes (see :class:`EgoGraph`)."""
    gradient: str = "footprint"
    """How |grad T| at a node is measured: "footprint", the gradient of the plane through the four
    wheel contacts, sqrt(tan^2 roll + tan^2 pitch), from the same kernel call as the safety check;
    or "point", the bilinear surface gradient at the node centre (one more kernel call)."""
    goal_weight: float = 0.0
    """Weight of a terminal term, distance from the path's last node to the goal [rad per m],
    >= 0; not in seed 000's formula, so 0 by default (see :class:`EgoGraph`)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if not isinstance(self.depth, int | np.integer) or isinstance(self.depth, bool):
            raise ValueError(f"{name}.depth must be an integer in [1, {MAX_DEPTH}]; got {self.depth!r}")
        check_range(f"{name}.depth", int(self.depth), 1, MAX_DEPTH)
        check_range(f"{name}.alpha", self.alpha, 0.0, 1000.0)
        check_choice(f"{name}.gradient", self.gradient, GRADIENTS)
        check_range(f"{name}.goal_weight", self.goal_weight, 0.0, 1000.0)


@dataclass
class EgoGraphPlan:
    """The evaluated graph of a batch: per robot and path (leaf), ``(N, 3^depth)`` arrays."""

    cost: NDArray[np.float64]
    """Seed 000's path cost (plus ``goal_weight`` times the last node's distance to the goal)."""
    safe_prefix: NDArray[np.int64]
    """How many leading nodes of the path keep the limits (``depth`` = the whole path is safe)."""
    first_tilt: NDArray[np.float64]
    """(N, 3): max(|roll|, |pitch|) [rad] at the node each action leads to (inf if off the map)."""
    actions: NDArray[np.int64]
    """(N,) the chosen first actions."""


class EgoGraph:
    """Seed 000's Baseline-2: the first action of the cheapest safe ``depth``-step path.

    **Knows** (:attr:`reads`), from ``info`` (:meth:`RoughTerrainEnv.planner_info`): its pose ``pose`` and the
    goal ``goal`` (to compute the angle to the goal at nodes it has not visited; the seed's
    vehicle knows that angle at its own pose), its motion model ``vehicle``, the limits
    ``max_tilt_deg``, ``map_size_m`` and ``edge_m``, and the terrain ``heights[world]`` (with
    ``cell_m``, ``origin``) **only where its expanded nodes' wheels touch it**: the four wheel
    contacts of every node (and with ``gradient="point"`` the node centres). The nodes lie within
    ``depth * forward_step_m`` of the vehicle (1 m at depth 5; with the 0.32 m half-diagonal of the
    footprint 1.32 m: inside the 3.2 m elevation patch of local-range sensing, "centered" or
    "ahead"); at depth 1 they are the three next poses that immediate-range sensing checks, and
    the planner also reads their tilt. ``obs`` is not read.

    **Computes**, per robot and for all 3^depth action sequences at once (seed 000, Baseline-2):

    - node poses by :func:`~navrl.robots.grid_yaw.next_pose` and their roll, pitch by the
      :func:`~navrl.robots.grid_yaw.attitude` kernel, exactly as the env will;
    - ``heading(yaw_q) = |wrap(atan2(goal - p_q) - yaw_q)|`` [rad] at every node ``q``;
    - ``|grad T(x_q, y_q)|`` per ``gradient`` (default: the footprint plane's gradient);
    - ``cost(path) = sum_q heading_q + alpha * |grad T|_q`` (+ ``goal_weight`` * distance from the
      last node to the goal, 0 by default);
    - a path is unsafe when any node has ``|roll|`` or ``|pitch|`` >= ``max_tilt_deg`` or its
      centre leaves ``[edge_m, map_size_m - edge_m]^2`` (the env's tip-over and off-map tests).

    It executes the first action of the cheapest safe path (ties: lowest leaf index, i.e.
    forward first). **Fallback** when no path is safe all the way: among the paths with the
    longest safe prefix, the cheapest by its whole cost (so a safe first step is taken whenever one exists); when
    even every first node is unsafe, the action whose first node is least tilted.

    **Defaults** from sweeps on training episodes (``navrl.make_vec("navrl/RoughTerrain-v0",
    num_envs=200, sensing="zero")``, 200 episodes, ``seed=12345``; the test seed 0 was not used),
    success [%] (the rest tip-overs, plus timeouts where alpha is large):

    =====================  ====  ====  ====  ====  ====  ====  ====  ====  ====
    alpha                  0     0.3   1     2     3     4     5     10    20
    depth 5, footprint     84.5  85.5  89.0  95.5  97.0  97.0  97.0  90.5  71.0
    depth 5, point         --    --    89.0  95.0  96.0  97.5  96.0  89.0  74.0
    depth 1, footprint     70.5  72.0  72.0  --    78.0  --    79.5  77.5  69.5
    depth 1, point         --    --    72.0  --    78.5  --    81.0  84.5  91.5
    =====================  ====  ====  ====  ====  ====  ====  ====  ====  ====

    (depth 1, point: alpha 30: 87.0, 40: 89.0, 60: 88.0.) Hence alpha = 3 with the footprint
    gradient (one kernel call); at depth 1 ``gradient="point", alpha=20`` is the stronger
    immediate-range baseline. Large alpha makes the vehicle dither around steep ground until the
    time limit. The terminal term ``goal_weight`` is not in the seed's formula and stays 0: it
    did not help (depth 5, alpha 3: 97.0 / 97.0 / 96.5 at goal_weight 0.1 / 0.5 / 2; depth 1,
    point, alpha 20: 90.0 / 90.5 at 0.1 / 0.5, against 91.5 without).
    """

    name = "ego-graph"
    reads = (
        Reads(
            "navrl/RoughTerrain-v0",
            info=_INFO_KEYS,
            note="heights only at the wheel contacts of its expanded nodes (within depth steps of the vehicle)",
        ),
    )
    privileged = False
    """It reads the terrain only where its nodes' wheels touch it, not the whole map."""

    def __init__(self, config: EgoGraphConfig | dict[str, Any] | None = None) -> None:
        self.config = build(EgoGraphConfig, config)
        d = int(self.config.depth)
        self.depth = d
        self.name = f"ego-graph-d{d}"
        self.num_nodes = (3 ** (d + 1) - 3) // 2
        """Distinct nodes of the tree (3 + 9 + ... + 3^depth)."""
        self._level_actions = [np.tile(np.arange(3, dtype=np.int64), 3**k) for k in range(d)]
        self._level_start = np.cumsum([0] + [3 ** (k + 1) for k in range(d)])

    @property
    def sequences(self) -> NDArray[np.int64]:
        """(3^depth, depth) every action sequence, in leaf order (first action most significant)."""
        leaves = np.arange(3**self.depth)
        return np.stack([(leaves // 3 ** (self.depth - 1 - k)) % 3 for k in range(self.depth)], axis=1)

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        return self.plan(info).actions

    def plan(self, info: Any) -> EgoGraphPlan:
        """Expand and score the graph of every robot in ``info`` (see the class docstring)."""
        _check_info(info, type(self).__name__)
        c = self.config
        vehicle: GridYawVehicleConfig = info["vehicle"]
        pose = np.asarray(info["pose"], np.float64)
        goal = np.asarray(info["goal"], np.float64)
        n = len(pose)
        # poses of every node, level after level: (N, 3^(k+1)) per level, concatenated to (N, M)
        xs, ys, yaws = [], [], []
        x, y, yaw = pose[:, :1], pose[:, 1:2], pose[:, 2:3]
        for k in range(self.depth):
            if k:
                x, y, yaw = np.repeat(x, 3, axis=1), np.repeat(y, 3, axis=1), np.repeat(yaw, 3, axis=1)
            x, y, yaw = next_pose(vehicle, x, y, yaw, self._level_actions[k])
            xs.append(x)
            ys.append(y)
            yaws.append(yaw)
        x_all, y_all, yaw_all = np.concatenate(xs, 1), np.concatenate(ys, 1), np.concatenate(yaws, 1)
        m = x_all.shape[1]
        hm = heightmap_stack(info["heights"], info["cell_m"], info["origin"])
        world = np.ascontiguousarray(np.asarray(info["world"], np.int64))
        roll, pitch, z = np.empty(n * m), np.empty(n * m), np.empty(n * m)
        nodes = x_all.ravel(), y_all.ravel(), yaw_all.ravel()
        attitude(*hm, np.repeat(world, m), *nodes, *vehicle.footprint, roll, pitch, z)
        roll, pitch = roll.reshape(n, m), pitch.reshape(n, m)
        tilt = np.maximum(np.abs(roll), np.abs(pitch))
        lo, hi = float(info["edge_m"]), float(info["map_size_m"]) - float(info["edge_m"])
        on_map = (x_all >= lo) & (x_all <= hi) & (y_all >= lo) & (y_all <= hi)
        safe = on_map & (tilt < math.radians(float(info["max_tilt_deg"])))
        if c.gradient == "footprint":
            grad = np.sqrt(np.tan(roll) ** 2 + np.tan(pitch) ** 2)
        else:
            g = np.empty((n, m, 3))
            sample_height_grad(*hm, world, x_all, y_all, g)
            grad = np.hypot(g[..., 1], g[..., 2])
        gx, gy = goal[:, :1], goal[:, 1:2]
        heading = np.abs(wrap_angle(np.arctan2(gy - y_all, gx - x_all) - yaw_all))
        node_cost = heading + c.alpha * grad  # seed 000, Baseline-2
        # accumulate along the tree: a node's path cost and safe prefix extend its parent's
        cost = np.zeros((n, 1))
        run = np.ones((n, 1), bool)  # every node so far safe
        prefix = np.zeros((n, 1), np.int64)
        for k in range(self.depth):
            level = slice(self._level_start[k], self._level_start[k + 1])
            if k:
                cost, run, prefix = np.repeat(cost, 3, 1), np.repeat(run, 3, 1), np.repeat(prefix, 3, 1)
            cost = cost + node_cost[:, level]
            run = run & safe[:, level]
            prefix = prefix + run
        if c.goal_weight:
            leaves = slice(self._level_start[-2], self._level_start[-1])
            cost = cost + c.goal_weight * np.hypot(gx - x_all[:, leaves], gy - y_all[:, leaves])
        best = np.max(prefix, axis=1, keepdims=True)
        leaf = np.argmin(np.where(prefix == best, cost, np.inf), axis=1)
        actions = leaf // 3 ** (self.depth - 1)
        first_tilt = np.where(on_map[:, :3], tilt[:, :3], np.inf)
        stranded = best[:, 0] == 0
        actions = np.where(stranded, np.argmin(first_tilt, axis=1), actions).astype(np.int64)
        return EgoGraphPlan(cost=cost, safe_prefix=prefix, first_tilt=first_tilt, actions=actions)


def _check_info(info: Any, who: str) -> None:
    if not isinstance(info, dict):
        raise ValueError(f"{who}.act needs the env's planner_info() as info; got {type(info).__name__}")
    missing = [k for k in _INFO_KEYS if k not in info]
    if missing:
        raise ValueError(f"{who}.act needs info keys {missing} (RoughTerrainEnv.planner_info())")
    pose, goal, world = np.shape(info["pose"]), np.shape(info["goal"]), np.shape(info["world"])
    if len(pose) != 2 or pose[1] != 3 or goal != (pose[0], 2) or world != (pose[0],):
        raise ValueError(
            f"{who}.act needs info['pose'] (N, 3), info['goal'] (N, 2), info['world'] (N,); got {pose}, {goal}, {world}"
        )
    heights = info["heights"]
    if not (isinstance(heights, np.ndarray) and heights.ndim == 3 and heights.dtype == np.float32):
        raise ValueError(f"{who}.act needs info['heights'] as a float32 (P, H, W) array")
