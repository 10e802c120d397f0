"""Seed 004's toy mazes (§3.5.1, Fig. 3.6) as 2.5D floor plans: the code's nine layouts and a seeded generator.

The code (``Environments/Exploration/training_maps.py``) builds each toy map from obstacle points on
the integer coordinates 0..60 of x and y (61 points: its "60 m x 60 m") and three z levels, floor
(z = 0), one flight level (z = 1, where the drone flies) and ceiling (z = 2), with 1 m cells; the
outer two rings of points are walls, and straight wall lines (1 cell thick, floor to ceiling) divide
the rest. An episode is solved at 3,000 seen cells. navrl's plan of such a maze, with maze cell
``c = cell_m`` (1 m):

- maze cell (i, j) covers [i c, (i + 1) c) x [j c, (j + 1) c) (``origin_m`` (0, 0)) and is the code's
  point (i, j); a plan is 61 x 61 maze cells (``size_m / cell_m + 1``: the code's 0..60), walls on
  that grid, rasterised onto render cells of ``render_cell_m`` (0.5 m) that tile a maze cell, so
  the camera and the collision disc see exactly the maze's walls;
- walls (``"wall"``) reach the ceiling ``ceiling_m`` (2 m); the floor is z = 0. The flight level
  is :data:`MAZE_FLIGHT_HEIGHT_M` (1 m, the code's z = 1), halfway, so a voxel layer of one maze
  cell centred there (z in [0.5, 1.5)) is the code's one flight level with floor and ceiling
  beyond it;
- a code start point (x, y) is the centre (x + 0.5, y + 0.5) of its cell (:func:`toy_maze_start`).

Toy layouts (:data:`TOY_MAZES`, names ours, in the code's order; walls as the code's point ranges,
ends included; in brackets the free cells at flight level, :func:`maze_free_cells`):

1. ``open`` (3,249): no walls;
2. ``serpentine-x`` (3,053): y = 12, 36 for x <= 50; y = 24, 48 for x >= 10;
3. ``three-rooms`` (3,129): y = 45 for x in 15..45; x = 15, 45 for y in 15..45; x = 30 for y <= 30;
4. ``two-halls`` (3,127): y = 45 for x <= 25 and x >= 35; y = 25 for x in 15..45; x = 30 for y <= 25;
   x = 25, 35 for y in 35..45;
5. ``double-t`` (3,151): y = 20, 40 for x in 15..45; x = 30 for y <= 20 and y >= 40;
6. ``windmill`` (3,124): y = 20, 40 for x in 10..20 and 40..50; y = 30 for x in 20..40; the same
   with x and y swapped;
7. ``serpentine-y`` (3,053): layout 2 with x and y swapped;
8. ``cross`` (3,176): y = 30 for x in 12..48 and x = 30 for y in 12..48;
9. ``broken-cross`` (3,172): y = 30 and x = 30, each over 0..10, 20..40 and 50..60.

:data:`TOY_MAZES_TRAIN` are the code's training maps 1-6, :data:`TOY_MAZES_VAL` its validation maps 7-9.

Generator (:func:`generate_maze`, :class:`MazeConfig`): open maze rooms like those, not a perfect
labyrinth. Walls are segments on a lattice of pitch ``lattice_m`` (6 m: lines x, y = 6, 12, ..., 54
on the default grid, the code's walls lie on multiples of 5 or 6), so parallel walls and wall ends
leave corridors of ``lattice_m - cell_m`` (5 m) or more and the border corridor 4 m. Each draw
takes an orientation, a line, a length in lattice steps from ``wall_length_m`` and, with
``attach_prob``, an end on the border (else anywhere on the line); a draw that adds no wall cell or
cuts the free cells into two parts is rejected. ``walls`` draws are kept (or 20 x that many tried),
all from ``default_rng([config.seed, world_id])``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_interval, check_range
from navrl.worlds.floorplan import FLOOR, WALL, FloorPlan, reachable_cells

MAZE_FLIGHT_HEIGHT_M = 1.0
"""The mazes' one flight level [m] (the code's z = 1 with 1 m cells)."""
CODE_SIZE = 60
"""The code's maze coordinates run 0..60 in x and y (61 cells of 1 m)."""
_BORDER = 2  # the code's border: two rings of cells


@dataclass(frozen=True)
class MazeConfig:
    """Grid, walls and heights of toy mazes (module docstring); toy layouts use only the grid and heights."""

    size_m: float = 60.0
    """Coordinate range of the maze [m] (the code's 0..60): a plan is ``size_m / cell_m + 1`` maze cells a side;
    a whole number of ``lattice_m``, in [10, 300]."""
    cell_m: float = 1.0
    """Maze cell [m] (the code's 1 m): walls are whole cells, in (0, 5]."""
    render_cell_m: float = 0.5
    """Floor-plan cell [m]; a whole fraction of ``cell_m`` (1, 2, ... render cells per maze cell), in [0.05, cell_m]."""
    ceiling_m: float = 2.0
    """Ceiling [m], above the flight level :data:`MAZE_FLIGHT_HEIGHT_M` (1 m), in (1, 10]."""
    lattice_m: float = 6.0
    """Pitch of the lines walls lie on [m], a whole number of at least 3 ``cell_m`` (narrowest corridor:
    ``lattice_m - cell_m``)."""
    walls: tuple[int, int] = (5, 9)
    """(min, max) wall segments per generated maze, in [0, 60]."""
    wall_length_m: tuple[float, float] = (12.0, 36.0)
    """(min, max) length of a wall segment [m], rounded to whole lattice steps; in [lattice_m, size_m]."""
    attach_prob: float = 0.6
    """Probability that a segment starts at the border (the code's walls mostly do), in [0, 1]."""
    seed: int = 0
    """World seed: maze k is drawn from ``default_rng([seed, k])``."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.cell_m", self.cell_m, 0.0, 5.0, low_open=True)
        check_range(f"{name}.render_cell_m", self.render_cell_m, 0.05, self.cell_m)
        if not _whole(self.cell_m, self.render_cell_m):
            raise ValueError(
                f"{name}.render_cell_m must divide cell_m = {self.cell_m} into whole cells; got {self.render_cell_m!r}"
            )
        check_range(f"{name}.ceiling_m", self.ceiling_m, MAZE_FLIGHT_HEIGHT_M, 10.0, low_open=True)
        check_range(f"{name}.lattice_m", self.lattice_m, 3 * self.cell_m, 100.0)
        if not _whole(self.lattice_m, self.cell_m):
            raise ValueError(
                f"{name}.lattice_m must be a whole number of cell_m = {self.cell_m}; got {self.lattice_m!r}"
            )
        check_range(f"{name}.size_m", self.size_m, 10.0, 300.0)
        if not _whole(self.size_m, self.lattice_m) or self.size_m < 2 * self.lattice_m:
            raise ValueError(
                f"{name}.size_m must be a whole number (>= 2) of lattice_m = {self.lattice_m}; got {self.size_m!r}"
            )
        w = self.walls
        if not (
            isinstance(w, tuple | list) and len(w) == 2 and all(type(v) is int for v in w) and 0 <= w[0] <= w[1] <= 60
        ):
            raise ValueError(f"{name}.walls must be a pair of integers 0 <= min <= max <= 60; got {w!r}")
        check_interval(f"{name}.wall_length_m", self.wall_length_m, self.lattice_m, self.size_m)
        check_range(f"{name}.attach_prob", self.attach_prob, 0.0, 1.0)
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"{name}.seed must be an integer >= 0; got {self.seed!r}")

    @property
    def cells(self) -> int:
        """Maze cells per side (``size_m / cell_m + 1``)."""
        return round(self.size_m / self.cell_m) + 1

    @property
    def lattice_cells(self) -> int:
        """Maze cells per lattice step."""
        return round(self.lattice_m / self.cell_m)


def _whole(a: float, b: float) -> bool:
    k = round(a / b)
    return k >= 1 and abs(k * b - a) <= 1e-9 * max(1.0, a)


# ----------------------------------------------------------------------------- the code's layouts
# name -> code index, wall segments (axis "x": a line y = line over x in lo..hi; "y": x = line over y), starts
_Seg = tuple[str, int, int, int]
_LAYOUTS: dict[str, tuple[int, tuple[_Seg, ...], tuple[tuple[int, int], ...]]] = {
    "open": (1, (), ()),
    "serpentine-x": (2, (("x", 12, 0, 50), ("x", 36, 0, 50), ("x", 24, 10, 60), ("x", 48, 10, 60)),
                     ((6, 6), (54, 54))),
    "three-rooms": (3, (("x", 45, 15, 45), ("y", 15, 15, 45), ("y", 45, 15, 45), ("y", 30, 0, 30)),
                    ((7, 7), (52, 52), (7, 52), (52, 7), (30, 37), (15, 7), (45, 7), (30, 52))),
    "two-halls": (4, (("x", 45, 0, 25), ("x", 45, 35, 60), ("x", 25, 15, 45), ("y", 30, 0, 25), ("y", 25, 35, 45),
                      ("y", 35, 35, 45)), ((7, 7), (52, 52), (7, 52), (52, 7), (20, 30), (40, 30))),
    "double-t": (5, (("x", 20, 15, 45), ("x", 40, 15, 45), ("y", 30, 0, 20), ("y", 30, 40, 60)),
                 ((7, 7), (52, 52), (7, 52), (52, 7), (7, 30), (52, 30), (30, 30))),
    "windmill": (6, (("x", 20, 10, 20), ("x", 40, 10, 20), ("x", 30, 20, 40), ("x", 20, 40, 50), ("x", 40, 40, 50),
                     ("y", 20, 10, 20), ("y", 40, 10, 20), ("y", 30, 20, 40), ("y", 20, 40, 50), ("y", 40, 40, 50)),
                 ((7, 7), (52, 52), (7, 52), (52, 7), (7, 30), (52, 30), (30, 7), (30, 52))),
    "serpentine-y": (7, (("y", 12, 0, 50), ("y", 36, 0, 50), ("y", 24, 10, 60), ("y", 48, 10, 60)),
                     ((6, 6), (54, 54))),
    "cross": (8, (("x", 30, 12, 48), ("y", 30, 12, 48)), ((15, 15), (45, 45), (15, 45), (45, 15))),
    "broken-cross": (9, (("x", 30, 0, 10), ("x", 30, 20, 40), ("x", 30, 50, 60), ("y", 30, 0, 10), ("y", 30, 20, 40),
                         ("y", 30, 50, 60)), ((15, 15), (45, 45), (15, 45), (45, 15))),
}  # fmt: skip
TOY_MAZES: tuple[str, ...] = tuple(_LAYOUTS)
"""The code's nine toy layouts, in its order (module docstring table)."""
TOY_MAZES_TRAIN: tuple[str, ...] = TOY_MAZES[:6]
"""The code's six training layouts (maps 1-6)."""
TOY_MAZES_VAL: tuple[str, ...] = TOY_MAZES[6:]
"""The code's three validation layouts (maps 7-9)."""


def _border_grid(n: int) -> NDArray[np.bool_]:
    walls = np.zeros((n, n), np.bool_)
    walls[:_BORDER, :] = walls[-_BORDER:, :] = True
    walls[:, :_BORDER] = walls[:, -_BORDER:] = True
    return walls


def _to_plan(name: str, walls: NDArray[np.bool_], config: MazeConfig) -> FloorPlan:
    """Rasterise a maze-cell wall grid ``walls[j, i]`` onto ``config.render_cell_m`` cells."""
    k = round(config.cell_m / config.render_cell_m)
    fine = np.kron(walls, np.ones((k, k), np.bool_))
    heights = np.where(fine, np.float32(config.ceiling_m), np.float32(0.0)).astype(np.float32)
    labels = np.where(fine, WALL, FLOOR).astype(np.uint8)
    n = walls.shape[0] * config.cell_m
    inner = (_BORDER * config.cell_m, _BORDER * config.cell_m, n - _BORDER * config.cell_m, n - _BORDER * config.cell_m)
    return FloorPlan(
        name, heights, labels, config.render_cell_m, (0.0, 0.0), config.ceiling_m,
        rooms=np.array([inner], np.float64), room_kinds=("room",),
    )  # fmt: skip


def _layout(name: str) -> tuple[int, tuple[_Seg, ...], tuple[tuple[int, int], ...]]:
    if name not in _LAYOUTS:
        raise ValueError(f"unknown toy maze {name!r}; the toy mazes are {', '.join(TOY_MAZES)}")
    return _LAYOUTS[name]


def toy_maze(name: str, config: MazeConfig | None = None) -> FloorPlan:
    """The code's toy layout ``name`` (one of :data:`TOY_MAZES`) on ``config``'s cells and ceiling (its
    ``size_m`` and wall fields do not apply: the layouts are the code's 61 x 61 cells)."""
    config = MazeConfig() if config is None else config
    _, segments, _ = _layout(name)
    walls = _border_grid(CODE_SIZE + 1)
    for axis, line, lo, hi in segments:
        if axis == "x":
            walls[line, lo : hi + 1] = True
        else:
            walls[lo : hi + 1, line] = True
    return _to_plan(name, walls, config)


def toy_maze_code_index(name: str) -> int:
    """The code's map index (1-9) of toy maze ``name``."""
    return _layout(name)[0]


def toy_maze_starts(name: str, cell_m: float = 1.0) -> NDArray[np.float64]:
    """(K, 2) the code's start points (x, y) [m] of toy maze ``name``, as cell centres; empty for ``open``,
    where the code draws the start uniformly (:func:`toy_maze_start`)."""
    _, _, starts = _layout(name)
    return (np.array(starts, np.float64).reshape(-1, 2) + 0.5) * cell_m


def toy_maze_start(name: str, rng: np.random.Generator, cell_m: float = 1.0) -> tuple[float, float]:
    """A start (x, y) [m] for toy maze ``name`` as the code draws it: one of :func:`toy_maze_starts`, or on
    ``open`` uniform over [5, 55]^2 (shifted by half a cell, as the start points are)."""
    starts = toy_maze_starts(name, cell_m)
    if len(starts) == 0:
        x, y = (rng.uniform(5.0, 55.0, 2) + 0.5) * cell_m
        return float(x), float(y)
    x, y = starts[int(rng.integers(len(starts)))]
    return float(x), float(y)


# ----------------------------------------------------------------------------- the generator
@nb.njit(cache=True)
def _connected(walls: NDArray[np.bool_]) -> bool:
    """Whether the free cells of ``walls`` form one 4-connected region (a flood fill from the first one)."""
    ny, nx = walls.shape
    seen = np.zeros((ny, nx), np.bool_)
    queue = np.empty(ny * nx, np.int64)
    total = 0
    start = -1
    for iy in range(ny):
        for ix in range(nx):
            if not walls[iy, ix]:
                total += 1
                if start < 0:
                    start = iy * nx + ix
    if total == 0:
        return True
    seen[start // nx, start % nx] = True
    queue[0] = start
    head, tail = 0, 1
    while head < tail:
        cy, cx = queue[head] // nx, queue[head] % nx
        head += 1
        for k in range(4):
            yy = cy + (1 if k == 0 else -1 if k == 1 else 0)
            xx = cx + (1 if k == 2 else -1 if k == 3 else 0)
            if 0 <= yy < ny and 0 <= xx < nx and not walls[yy, xx] and not seen[yy, xx]:
                seen[yy, xx] = True
                queue[tail] = yy * nx + xx
                tail += 1
    return tail == total


def generate_maze(config: MazeConfig, world_id: int) -> FloorPlan:
    """Maze ``world_id`` of ``config`` (module docstring), drawn from ``default_rng([config.seed, world_id])`` only."""
    if not isinstance(world_id, int | np.integer) or isinstance(world_id, bool) or world_id < 0:
        raise ValueError(f"world_id must be an integer >= 0; got {world_id!r}")
    rng = np.random.default_rng([config.seed, int(world_id)])
    n, p = config.cells, config.lattice_cells
    steps = (n - 1) // p  # lattice steps per side; lines 1 .. steps - 1 are inside
    len_lo = max(1, math.ceil(config.wall_length_m[0] / config.lattice_m - 1e-9))
    len_hi = min(steps, max(len_lo, math.floor(config.wall_length_m[1] / config.lattice_m + 1e-9)))
    walls = _border_grid(n)
    target = int(rng.integers(config.walls[0], config.walls[1] + 1))
    kept = 0
    for u in rng.random((20 * max(target, 1), 5)).tolist():
        if kept >= target:
            break
        along_x = u[0] < 0.5
        line = p * (1 + min(int(u[1] * (steps - 1)), steps - 2))
        length = len_lo + min(int(u[2] * (len_hi - len_lo + 1)), len_hi - len_lo)
        if u[3] < config.attach_prob:
            a = 0 if u[4] < 0.5 else steps - length
        else:
            a = min(int(u[4] * (steps - length + 1)), steps - length)
        lo, hi = a * p, (a + length) * p
        cells = (line, slice(lo, hi + 1)) if along_x else (slice(lo, hi + 1), line)
        if walls[cells].all():
            continue
        trial = walls.copy()
        trial[cells] = True
        if not _connected(trial):
            continue
        walls = trial
        kept += 1
    return _to_plan(f"maze-{config.seed}-{int(world_id)}", walls, config)


# ----------------------------------------------------------------------------- ground truth
def maze_walls(plan: FloorPlan, cell_m: float = 1.0) -> NDArray[np.bool_]:
    """(n, n) maze cells ``[j, i]`` that hold a wall (any render cell of the maze cell above the floor)."""
    k = round(cell_m / plan.cell_m)
    ny, nx = plan.shape
    if k < 1 or abs(k * plan.cell_m - cell_m) > 1e-9 or ny % k or nx % k:
        raise ValueError(
            f"maze_walls cell_m must be a whole number of the plan's {plan.cell_m} m cells; got {cell_m!r}"
        )
    tall = plan.heights > 0.0
    out = np.zeros((ny // k, nx // k), np.bool_)
    np.any(tall.reshape(ny // k, k, nx // k, k), axis=(1, 3), out=out)
    return out


def maze_free_cells(
    plan: FloorPlan,
    cell_m: float = 1.0,
    flight_height_m: float = MAZE_FLIGHT_HEIGHT_M,
    radius_m: float = 0.3,
    start_xy: tuple[float, float] | None = None,
) -> int:
    """The ground-truth explorable cells of a maze at its flight level: the maze cells of ``cell_m`` in
    :func:`~navrl.worlds.floorplan.reachable_cells` (free cells joined to where a drone of ``radius_m``
    can fly from ``start_xy``, None: the largest such region), the number "solved at 3,000 seen cells"
    is read against (3,249 on ``open``)."""
    return int(reachable_cells(plan, cell_m, flight_height_m, radius_m, start_xy).sum())
