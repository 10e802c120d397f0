"""Goal-navigation scenes of seed 001's Task 1 (§4.2.1): a sealed square hall with one box obstacle, 2.5D.

The seed flies from (0, 0, 1.8) m to a target sphere at (5, 5, 1.8) m past a 1.5 m cube centred at
(2.5, 2.5, 1.8) m, i.e. floating from z = 1.05 m to 2.55 m. A navrl world is 2.5D (the floor-plan
contract of :mod:`navrl.worlds.floorplan`: one solid box from the floor up per render cell), so the
cube here stands on the floor and reaches 2.55 m, its top. At the flight height the two are the same
obstacle: the drone's 0.3 m disc at 1.8 m hits both where it hits either, and a level camera at
1.8 m sees the same faces within +-0.75 m of its height (below 1.05 m it sees the box's lower part,
where the seed's camera saw floor behind a floating cube).

Scene (:class:`GoalSceneConfig`): a hall of ``hall_size_m`` (12.5 m) square with its corner at
``origin_m`` (-3.75, -3.75), so the seed's start, goal and cube lie symmetric inside it (3.75 m from
the walls); the render grid is the hall's floor and everything outside it is wall (the camera and
the collision kernel treat cells outside the grid as walls), so the hall is sealed. Cells of
``cell_m`` = 0.1 m: the seed's cube edges (1.75, 3.25) lie on grid lines, and a batch of 1,024 rows
with one slot each holds 1,024 x 125 x 125 x 6 B = 96 MB (heights float32, labels, open-floor
strides), where 0.05 m cells would take 384 MB; obstacles are axis-aligned boxes snapped to the grid,
so the grid represents them exactly.

World ids: ``randomized=False`` (preset ``paper``) serves one world, id 0, the seed's cube. With
``randomized=True`` world id k is a box of side uniform in ``obstacle_side_range_m`` (1-2 m),
centred uniformly where it keeps ``wall_clearance_m`` (1 m) to the walls, drawn from
``default_rng([seed, k])``; a new episode draws its id uniformly from ``[0, world_count)`` with its
row's generator, so every episode flies past a new obstacle and a test set names its obstacles by
id. :func:`propose_start_goal` draws starts and goals around a row's box for :class:`GoalSceneSpawner`
(a spawner here, beside the scene geometry it samples, rather than in ``navrl.tasks``: it knows
nothing but the box and the hall).

Storage: slot 0 holds the paper world for every row; randomized worlds live in one slot per row
(row i's in slot i, re-rasterized when its id changes). Labels: the hall's floor :data:`FLOOR`,
the obstacle :data:`OBSTACLE_CLASS` ("box"), walls :data:`WALL` (seed 001's NYUDv2 classes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Opts, Spawner, WorldSource, rejection_sample
from navrl.core.config import check_interval, check_range
from navrl.core.geometry import wrap_angle
from navrl.worlds.floorplan import FLOOR, FloorPlanStack, class_index, open_floor_distance

OBSTACLE_CLASS = class_index("box")
"""Semantic class of the obstacle (NYUDv2 "box", 29)."""
PAPER_WORLD = 0
"""The one world id of the paper scene."""


@dataclass(frozen=True)
class GoalSceneConfig:
    """The hall, its grid and the obstacle of every goal-navigation world (module docstring)."""

    randomized: bool = False
    """False: the seed's fixed cube (world id 0); True: a random box per world id (module docstring)."""
    hall_size_m: float = 12.5
    """Side of the square hall [m], in [4, 50]; a whole number of cells."""
    origin_m: tuple[float, float] = (-3.75, -3.75)
    """World (x, y) of the hall's lower-left corner [m] (the seed's scene lies symmetric inside), finite."""
    cell_m: float = 0.1
    """Render-grid cell [m], in [0.02, 0.5] (module docstring: why 0.1)."""
    ceiling_m: float = 3.0
    """Ceiling height [m], in (0, 100]."""
    obstacle_xy: tuple[float, float] = (2.5, 2.5)
    """Centre of the fixed obstacle [m] (seed 001: (2.5, 2.5)); the box must lie inside the hall."""
    obstacle_side_m: float = 1.5
    """Side of the fixed obstacle [m] (seed 001: 1.5), in (0, hall_size_m)."""
    obstacle_top_m: float = 2.55
    """Top of every obstacle [m] (seed 001's cube reaches 1.8 + 0.75 = 2.55), in (0, ceiling_m]."""
    obstacle_side_range_m: tuple[float, float] = (1.0, 2.0)
    """Sides of randomized obstacles [m]: uniform in (min, max), 0 < min <= max <= hall_size_m / 2."""
    wall_clearance_m: float = 1.0
    """Randomized obstacles keep this gap to the walls [m] (room to fly around them), in [0, hall_size_m / 4]."""
    seed: int = 0
    """World seed of the randomized obstacles (training 0; the shipped test sets use their own), >= 0."""
    world_count: int = 1_000_000
    """Randomized world ids new episodes draw from: [0, world_count), in [1, 2^31]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if not isinstance(self.randomized, bool):
            raise ValueError(f"{name}.randomized must be a bool; got {self.randomized!r}")
        check_range(f"{name}.hall_size_m", self.hall_size_m, 4.0, 50.0)
        check_range(f"{name}.cell_m", self.cell_m, 0.02, 0.5)
        cells = self.hall_size_m / self.cell_m
        if abs(cells - round(cells)) > 1e-6:
            raise ValueError(f"{name}.hall_size_m must be a whole number of cells of {self.cell_m} m; got {cells:g}")
        for field in ("origin_m", "obstacle_xy"):
            v = getattr(self, field)
            if len(v) != 2 or not all(isinstance(c, int | float) and math.isfinite(c) for c in v):
                raise ValueError(f"{name}.{field} must be a finite (x, y); got {v!r}")
        check_range(f"{name}.ceiling_m", self.ceiling_m, 0.0, 100.0, low_open=True)
        check_range(
            f"{name}.obstacle_side_m", self.obstacle_side_m, 0.0, self.hall_size_m, low_open=True, high_open=True
        )
        check_range(f"{name}.obstacle_top_m", self.obstacle_top_m, 0.0, self.ceiling_m, low_open=True)
        check_interval(f"{name}.obstacle_side_range_m", self.obstacle_side_range_m, 0.0, 0.5 * self.hall_size_m)
        if self.obstacle_side_range_m[0] <= 0:
            raise ValueError(f"{name}.obstacle_side_range_m must start above 0; got {self.obstacle_side_range_m!r}")
        check_range(f"{name}.wall_clearance_m", self.wall_clearance_m, 0.0, 0.25 * self.hall_size_m)
        x0, y0, x1, y1 = self.bounds_m
        half = 0.5 * self.obstacle_side_m
        (cx, cy) = self.obstacle_xy
        if not (x0 <= cx - half and cx + half <= x1 and y0 <= cy - half and cy + half <= y1):
            raise ValueError(
                f"{name}.obstacle_xy must keep the {self.obstacle_side_m} m box inside the hall "
                f"[{x0:g}, {x1:g}] x [{y0:g}, {y1:g}]; got {self.obstacle_xy!r}"
            )
        for field, high in (("seed", 2**63 - 1), ("world_count", 2**31)):
            v = getattr(self, field)
            low = 0 if field == "seed" else 1
            if not isinstance(v, int) or isinstance(v, bool) or not low <= v <= high:
                raise ValueError(f"{name}.{field} must be an integer in [{low}, {high}]; got {v!r}")

    @property
    def cells(self) -> int:
        """Cells along each side of the hall."""
        return round(self.hall_size_m / self.cell_m)

    @property
    def bounds_m(self) -> tuple[float, float, float, float]:
        """(x0, y0, x1, y1) of the hall [m]."""
        x0, y0 = self.origin_m
        return float(x0), float(y0), round(x0 + self.hall_size_m, 9), round(y0 + self.hall_size_m, 9)

    def square(self, cx: float, cy: float, side: float) -> NDArray[np.float64]:
        """The (4,) box x0, y0, x1, y1 [m] of a square of ``side`` (rounded to whole cells, at least one) centred
        near (cx, cy), its corner moved to the nearest grid point: its edges lie on grid lines."""
        (ox, oy), c = self.origin_m, self.cell_m
        k = max(1, round(side / c))
        x0 = ox + round((cx - 0.5 * k * c - ox) / c) * c
        y0 = oy + round((cy - 0.5 * k * c - oy) / c) * c
        return np.array([x0, y0, x0 + k * c, y0 + k * c])

    def obstacle(self, world_id: int) -> NDArray[np.float64]:
        """The (4,) box x0, y0, x1, y1 [m] of world ``world_id``, on the grid (module docstring)."""
        if not self.randomized:
            return self.square(*self.obstacle_xy, self.obstacle_side_m)
        rng = np.random.default_rng([self.seed, int(world_id)])
        lo, hi = self.obstacle_side_range_m
        side = lo + (hi - lo) * rng.random()
        x0, y0, x1, y1 = self.bounds_m
        m = self.wall_clearance_m + 0.5 * side
        cx, cy = x0 + m + (x1 - x0 - 2 * m) * rng.random(), y0 + m + (y1 - y0 - 2 * m) * rng.random()
        return self.square(cx, cy, side)


def box_distance(x: NDArray[np.float64], y: NDArray[np.float64], box: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distance [m] from points (x, y) to boxes ``box`` (..., 4) (broadcast), 0 inside."""
    dx = np.maximum(np.maximum(box[..., 0] - x, 0.0), x - box[..., 2])
    dy = np.maximum(np.maximum(box[..., 1] - y, 0.0), y - box[..., 3])
    return np.hypot(dx, dy)


def segment_crosses_box(
    start: NDArray[np.float64], goal: NDArray[np.float64], box: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Whether the segments ``start`` -> ``goal`` (..., >= 2) meet the boxes (..., 4) (Liang-Barsky clipping)."""
    t0 = np.zeros(np.broadcast_shapes(start.shape[:-1], goal.shape[:-1], box.shape[:-1]))
    t1 = np.ones_like(t0)
    for axis in (0, 1):
        p, d = start[..., axis], goal[..., axis] - start[..., axis]
        lo, hi = box[..., axis], box[..., axis + 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            ta, tb = (lo - p) / d, (hi - p) / d
        parallel = d == 0.0
        inside = (p >= lo) & (p <= hi)
        enter = np.where(parallel, np.where(inside, 0.0, np.inf), np.minimum(ta, tb))
        leave = np.where(parallel, np.where(inside, 1.0, -np.inf), np.maximum(ta, tb))
        t0, t1 = np.maximum(t0, enter), np.minimum(t1, leave)
    return t0 <= t1


def propose_start_goal(
    u: NDArray[np.float64],
    box: NDArray[np.float64],
    bounds_m: tuple[float, float, float, float],
    clearance_m: float,
    goal_distance_m: tuple[float, float],
    between_fraction: float,
    start: NDArray[np.float64] | None = None,
    goal: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.bool_], NDArray[np.float64], NDArray[np.float64]]:
    """(ok, start (R, C, 3), goal (R, C, 2)) of candidates from uniforms ``u`` (R, C, 6) around boxes (R, 4).

    Per candidate: start x, y uniform ``clearance_m`` inside the hall, yaw uniform; with probability
    ``between_fraction`` (``u[:, 0, 3]``, for all candidates of a row) a goal direction aimed at the box
    (within the angle under which its inscribed circle is seen, so the ray meets the box), else uniform;
    a goal distance uniform in ``goal_distance_m``. A candidate is ok when start and goal lie
    ``clearance_m`` inside the hall and ``clearance_m`` from the box, the distance is in range, and an
    aimed one's segment meets the box.
    ``start`` (R, 3) or ``goal`` (R, 2) fix that end for every candidate of a row (then nothing is aimed).
    """
    x0, y0, x1, y1 = bounds_m
    c = clearance_m
    b = box[:, None, :]
    s = np.stack([x0 + c + (x1 - x0 - 2 * c) * u[..., 0], y0 + c + (y1 - y0 - 2 * c) * u[..., 1],
                  np.pi * (2 * u[..., 2] - 1)], axis=-1)  # fmt: skip
    if start is not None:
        s[:] = start[:, None]
    centre = 0.5 * (b[..., :2] + b[..., 2:])
    to_c = centre - s[..., :2]
    dist_c = np.hypot(to_c[..., 0], to_c[..., 1])
    spread = np.arcsin(np.minimum(1.0, 0.5 * (b[..., 2] - b[..., 0]) / np.maximum(dist_c, 1e-9)))
    # one flag per row and attempt (its first candidate's uniform): a flag per candidate would let the
    # rejection loop favour the branch that is accepted more often
    aimed = np.broadcast_to(u[:, :1, 3] < between_fraction, u.shape[:2]) & (start is None) & (goal is None)
    theta = np.where(aimed, np.arctan2(to_c[..., 1], to_c[..., 0]) + (2 * u[..., 5] - 1) * spread,
                     np.pi * (2 * u[..., 5] - 1))  # fmt: skip
    lo, hi = goal_distance_m
    d = lo + (hi - lo) * u[..., 4]
    g = np.stack([s[..., 0] + d * np.cos(theta), s[..., 1] + d * np.sin(theta)], axis=-1)
    if goal is not None:
        g[:] = goal[:, None]
    ok = np.ones(u.shape[:2], np.bool_)
    for px, py in ((s[..., 0], s[..., 1]), (g[..., 0], g[..., 1])):
        ok &= (px >= x0 + c) & (px <= x1 - c) & (py >= y0 + c) & (py <= y1 - c)
        ok &= box_distance(px, py, b) >= c
    span = np.hypot(g[..., 0] - s[..., 0], g[..., 1] - s[..., 1])
    ok &= (span >= lo - 1e-9) & (span <= hi + 1e-9)
    ok &= ~aimed | segment_crosses_box(s, g, b)
    return ok, s, g


class GoalSceneWorlds(WorldSource):
    """The goal-navigation hall and its obstacle per row (module docstring), as the composed env's world source.

    Collision (:meth:`collides`): the drone's disc of ``radius_m`` touches a cell at least
    ``flight_height_m`` tall (the obstacle, when ``obstacle_top_m`` reaches the flight height) or leaves
    the hall. Since the obstacle is a grid-aligned box and the walls are the hall's edges, that is
    ``distance to the box < radius`` or ``distance to an edge < radius``, in closed form: the answer of
    :func:`~navrl.worlds.floorplan.disc_free` on the render grid (a test checks them against each other)
    at a few numpy operations per batch instead of a 7 x 7 cell scan per robot through 1,024 grids
    (0.5 ms per step at N = 1,024, a fifth of the step). ``env.world[i]`` is row i's slot in :attr:`stack`.
    """

    def __init__(self, config: GoalSceneConfig, *, flight_height_m: float = 1.8, radius_m: float = 0.3) -> None:
        name = type(self).__name__
        check_range(f"{name}.flight_height_m", flight_height_m, 0.0, config.ceiling_m, low_open=True, high_open=True)
        check_range(f"{name}.radius_m", radius_m, 0.0, 2.0, low_open=True)
        self.config = config
        self.flight_height_m, self.radius_m = flight_height_m, radius_m
        self.bounds_m = config.bounds_m
        self.world_count = config.world_count if config.randomized else 1
        """Ids new episodes draw from: [0, world_count)."""
        self.shape = (config.cells, config.cells)
        """(H, W) render cells of the hall."""
        self._allocate(1)

    def _allocate(self, slots: int) -> None:
        ny, nx = self.shape
        self._heights = np.zeros((slots, ny, nx), np.float32)
        self._labels = np.full((slots, ny, nx), FLOOR, np.uint8)
        self._open = np.zeros((slots, ny, nx), np.uint8)
        self._ids = np.full(slots, -1, np.int64)
        self.boxes = np.zeros((slots, 4))
        """(P, 4) x0, y0, x1, y1 [m] of every slot's obstacle."""

    def bind(self, env: ComposedEnv) -> None:
        self._allocate(env.num_envs if self.config.randomized else 1)

    def _store(self, slot: int, world_id: int) -> None:
        c = self.config
        box = c.obstacle(world_id)
        x0, y0 = c.origin_m
        ix0, ix1 = (round((v - x0) / c.cell_m) for v in (box[0], box[2]))
        iy0, iy1 = (round((v - y0) / c.cell_m) for v in (box[1], box[3]))
        self._heights[slot] = 0.0
        self._labels[slot] = FLOOR
        self._heights[slot, iy0:iy1, ix0:ix1] = c.obstacle_top_m
        self._labels[slot, iy0:iy1, ix0:ix1] = OBSTACLE_CLASS
        self._open[slot] = open_floor_distance(self._heights[slot])
        self._ids[slot] = world_id
        self.boxes[slot] = box

    # ------------------------------------------------------------------ the WorldSource part
    def acquire(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        """Row i draws an id (always, so the draws do not depend on the options), then takes it or ``opts["world"]``."""
        if "world" in opts:
            bad = opts["world"][rows] >= self.world_count
            if bad.any():
                k = int(np.argmax(bad))
                raise ValueError(
                    f"reset option 'world': id {int(opts['world'][rows[k]])} of row {int(rows[k])} names no world; "
                    f"{type(self).__name__} serves ids 0..{self.world_count - 1}"
                    + ("" if self.config.randomized else " (the paper scene has one world; randomized=True has more)")
                )
        for i in rows.tolist():
            draw = int(env.row_rng(i).integers(self.world_count))
            world_id = int(opts["world"][i]) if "world" in opts else draw
            slot = i if self.config.randomized else 0
            if self._ids[slot] != world_id:
                self._store(slot, world_id)
            env.world[i] = slot

    def world_id(self, env: ComposedEnv, row: int) -> int:
        return int(self._ids[env.world[row]])

    @property
    def stack(self) -> FloorPlanStack:
        """Every slot's hall on the render grid, the first arguments of the floor-plan and camera kernels."""
        c = self.config
        x0, y0 = c.origin_m
        return FloorPlanStack(self._heights, self._labels, float(x0), float(y0), c.cell_m, c.ceiling_m)

    @property
    def open_floor(self) -> NDArray[np.uint8]:
        """(P, H, W) :func:`~navrl.worlds.floorplan.open_floor_distance` of every slot (the camera strides with it)."""
        return self._open

    def free(self, slots: NDArray[np.int64], x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Whether drones at (x, y) on ``slots`` (one per point) are clear at flight height (class docstring)."""
        r = self.radius_m
        x0, y0, x1, y1 = self.bounds_m
        ok = (x - x0 >= r) & (x1 - x >= r) & (y - y0 >= r) & (y1 - y >= r)
        if self.config.obstacle_top_m >= self.flight_height_m:
            ok &= box_distance(x, y, self.boxes[slots]) >= r
        return ok

    def collides(self, env: ComposedEnv, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.bool_]:
        return ~self.free(env.world, x, y)

    def obstacle(self, env: ComposedEnv) -> NDArray[np.float64]:
        """(N, 4) x0, y0, x1, y1 [m] of every row's obstacle."""
        return self.boxes[env.world]

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``bounds_m``; privileged (a planner that reads them says so): ``obstacle`` (N, 4) box x0, y0, x1, y1 [m],
        ``obstacle_top_m``; ``world`` (N,) slot of every row in ``heights`` (P, H, W) [m] and ``labels``;
        ``world_id`` (N,); ``cell_m``; ``origin`` (x0, y0); ``ceiling_m``; ``flight_height_m`` and ``radius_m``
        of the collision test."""
        c = self.config
        return {
            "bounds_m": self.bounds_m,
            "obstacle": self.obstacle(env),
            "obstacle_top_m": c.obstacle_top_m,
            "world": env.world,
            "world_id": self._ids[env.world],
            "heights": self._heights,
            "labels": self._labels,
            "cell_m": c.cell_m,
            "origin": c.origin_m,
            "ceiling_m": c.ceiling_m,
            "flight_height_m": self.flight_height_m,
            "radius_m": self.radius_m,
        }


class GoalSceneSpawner(Spawner):
    """Starts and goals of the scene: ``start`` / ``goal`` in the fixed (paper) scene, drawn around each row's
    obstacle by :func:`propose_start_goal` in a randomized one (6 uniforms per candidate, through
    :func:`~navrl.core.composed.rejection_sample`). The reset options ``start`` and ``goal`` fix either end
    (both: nothing is drawn); a start whose disc collides, or a goal off the map or within the drone's
    radius of a tall obstacle (unreachable), raises ``ValueError`` naming its row.
    """

    draws = 6

    def __init__(
        self,
        randomized: bool,
        start: tuple[float, float, float],
        goal: tuple[float, float],
        clearance_m: float,
        goal_distance_m: tuple[float, float],
        between_fraction: float,
        candidates: int = 32,
        attempts: int = 50,
    ) -> None:
        self.randomized, self.start, self.goal = randomized, start, goal
        self.clearance_m, self.goal_distance_m, self.between_fraction = clearance_m, goal_distance_m, between_fraction
        self.candidates, self.attempts = candidates, attempts

    def place(self, env: ComposedEnv, rows: NDArray[np.int64], opts: Opts) -> None:
        if not self.randomized or ("start" in opts and "goal" in opts):
            env.pose[rows] = opts["start"][rows] if "start" in opts else self.start
            env.goal[rows] = opts["goal"][rows] if "goal" in opts else self.goal
        else:
            rejection_sample(env, rows, self, opts)
        env.pose[rows, 2] = wrap_angle(env.pose[rows, 2])
        env.check_on_map(rows, "start", env.pose[rows, :2])
        env.check_on_map(rows, "goal", env.goal[rows])
        worlds: Any = env.worlds
        xy, box, r = env.pose[rows, :2], worlds.boxes[env.world[rows]], env.robot.radius_m
        bad = ~worlds.free(env.world[rows], xy[:, 0], xy[:, 1])
        if bad.any():
            k = int(np.argmax(bad))
            raise ValueError(
                f"reset option start={env.pose[rows[k]].tolist()} of row {rows[k]} collides: the drone's disc touches "
                f"the obstacle {box[k].tolist()} or a wall at flight height"
            )
        bad = box_distance(env.goal[rows, 0], env.goal[rows, 1], box) < r
        bad &= worlds.config.obstacle_top_m >= worlds.flight_height_m
        if bad.any():
            k = int(np.argmax(bad))
            raise ValueError(
                f"reset option goal={env.goal[rows[k]].tolist()} of row {rows[k]} is within the drone's radius "
                f"{r} m of the obstacle {box[k].tolist()}: unreachable"
            )

    def propose(
        self, env: ComposedEnv, rows: NDArray[np.int64], u: NDArray[np.float64], opts: Opts
    ) -> tuple[NDArray[np.bool_], tuple[NDArray[Any], ...]]:
        box = env.worlds.boxes[env.world[rows]]  # type: ignore[attr-defined]
        start = opts["start"][rows] if "start" in opts else None
        goal = opts["goal"][rows] if "goal" in opts else None
        ok, s, g = propose_start_goal(
            u, box, env.worlds.bounds_m, self.clearance_m, self.goal_distance_m, self.between_fraction, start, goal
        )
        return ok, (s, g)

    def accept(self, env: ComposedEnv, rows: NDArray[np.int64], values: tuple[NDArray[Any], ...]) -> None:
        env.pose[rows], env.goal[rows] = values

    def failure(self, env: ComposedEnv, row: int) -> str:
        return (
            f"no start/goal pair {self.goal_distance_m} m apart with {self.clearance_m} m clearance found "
            f"around the obstacle of world {env.worlds.world_id(env, row)} (row {row})"
        )


__all__ = [
    "OBSTACLE_CLASS",
    "PAPER_WORLD",
    "GoalSceneConfig",
    "GoalSceneSpawner",
    "GoalSceneWorlds",
    "box_distance",
    "propose_start_goal",
    "segment_crosses_box",
]
