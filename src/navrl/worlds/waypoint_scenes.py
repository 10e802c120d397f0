"""Seed 004's worlds as 2.5D floor plans: the *Viktoria* office room (§3.3) and the toy mazes (§3.5.1, Fig. 3.6).

Both are :class:`~navrl.worlds.floorplan.FloorPlan` s, so navrl's depth camera
(:mod:`navrl.sensors.camera`) renders them and :func:`~navrl.worlds.floorplan.clearance_ok` /
``disc_free`` is their collision test. The mazes live in :mod:`navrl.worlds.waypoint_mazes` and are
re-exported here.

**Office** (:func:`viktoria_office`). The seed flies in AirSim's *Viktoria* scene, a model of the
RISE office at Lindholmen, and gives no plan. Its code (``Environments/airgym/utils.py``, scene
``basic23``) draws valid waypoints on five aisle lines: one sixth on y = 0 with x in [-1, 20.5], the
rest on x in {3.8, 9.4, 15.5, 20.5} with y in [-4, 5] (:data:`OFFICE_AISLES`, inside
:data:`OFFICE_TARGET_BOX`); invalid ones beyond x < -2, x > 22, y < -6, y > 7, so the walls stand
between. navrl's room, in the code's frame (``origin_m`` set so its coordinates hold):

- free interior x in [-1.8, 21.8), y in [-4.8, 5.8) (23.6 m x 10.6 m), walls to the 3 m ceiling
  around it; the plan spans x in [-2.1, 22.4), y in [-5.1, 6.1), 35 x 16 cells of the code's 0.7 m
  map cell, so a voxel map anchored at ``origin_m`` tiles it; every invalid target lies in a wall or
  outside the plan (which counts as wall). At 0.7 x 0.7 x 0.35 m cells the room holds about 4,400
  cells (the seed: "approximately 4000");
- four desk rows (blocks between the cross aisles, centred at x = 0.95, 6.55, 12.45, 17.95), each of
  ten desks: two columns back to back, split by the y = 0 aisle into two desks south and three
  north. A desk is 0.7 m x 1.3 m, top 0.75 m, with a monitor (0.5 m wide, 0.1 m deep, top 1.2 m)
  0.1 m from its back edge and a chair (0.5 m square, top 0.95 m) 0.2 m in front of it: 40
  desks, 40 monitors, 40 chairs, everything 0.2 m or more apart (0.1 m in variants) and 0.6 m or
  more from the aisle lines (0.7 m in variant 0), so waypoints can be drawn on every aisle;
- monitors carry NYUDv2's ``"television"`` class (its class for screens; nothing else in the room
  has it, so issue 19 can search for them by label, where ``"otherprop"`` is a catch-all), desks
  ``"desk"``, chairs ``"chair"``, walls ``"wall"``.

Render cell 0.1 m (the pieces are whole cells; seed 001's plans use 0.05 m, which doubles the
camera's traversal for no change in this room). The drone of this seed changes height (ascend /
descend 0.25 m), so the furniture does **not** keep seed 001's
:data:`~navrl.worlds.floorplan.HEIGHT_GAP_M` rule: tops at 0.75, 0.95 and 1.2 m lie where it flies.

Variant 0 is the fixed layout; variant k > 0 draws from ``default_rng([OFFICE_SEED, k])``: every
desk (with its monitor) moves by up to one cell in x and y, up to three desks are missing with
their monitor and chair, every chair moves to 0.1-0.4 m from its desk and up to 0.3 m sideways, and
one chair in ten is missing. Every piece stays within the bounds above, so the aisles stay free.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from navrl.worlds.floorplan import FLOOR, WALL, FloorPlan, class_index
from navrl.worlds.waypoint_mazes import (
    MAZE_FLIGHT_HEIGHT_M,
    TOY_MAZES,
    TOY_MAZES_TRAIN,
    TOY_MAZES_VAL,
    MazeConfig,
    generate_maze,
    maze_free_cells,
    maze_walls,
    toy_maze,
    toy_maze_code_index,
    toy_maze_start,
    toy_maze_starts,
)

__all__ = [
    "MAZE_FLIGHT_HEIGHT_M",
    "MONITOR_LABEL",
    "OFFICE_AISLES",
    "OFFICE_CEILING_M",
    "OFFICE_CELL_M",
    "OFFICE_INTERIOR",
    "OFFICE_SEED",
    "OFFICE_TARGET_BOX",
    "TOY_MAZES",
    "TOY_MAZES_TRAIN",
    "TOY_MAZES_VAL",
    "MazeConfig",
    "OfficePiece",
    "generate_maze",
    "maze_free_cells",
    "maze_walls",
    "office_pieces",
    "toy_maze",
    "toy_maze_code_index",
    "toy_maze_start",
    "toy_maze_starts",
    "viktoria_office",
]

OFFICE_TARGET_BOX = (-1.0, 21.0, -4.0, 5.0)
"""The code's valid target region (x_min, x_max, y_min, y_max) [m] in the office's frame."""
OFFICE_AISLES: tuple[tuple[float, float, float, float, float], ...] = (
    (-1.0, 0.0, 20.5, 0.0, 1 / 6),
    (3.8, -4.0, 3.8, 5.0, 7 / 30),
    (9.4, -4.0, 9.4, 5.0, 1 / 5),
    (15.5, -4.0, 15.5, 5.0, 1 / 5),
    (20.5, -4.0, 20.5, 5.0, 1 / 5),
)
"""The code's valid-target lines (x0, y0, x1, y1, probability) [m] (``valid_trgt("basic23")``; its
thresholds 1/6, 2/5, 3/5, 4/5 give the x = 3.8 line 7/30)."""
OFFICE_CELL_M = 0.1
"""Render cell of the office [m]."""
OFFICE_CEILING_M = 3.0
"""Ceiling of the office [m] (walls reach it)."""
OFFICE_INTERIOR = (-1.8, -4.8, 21.8, 5.8)
"""Free interior x0, y0, x1, y1 [m] inside the walls."""
OFFICE_SEED = 20200400
"""Seed of the office variants: variant k draws from ``default_rng([OFFICE_SEED, k])``."""
MONITOR_LABEL = "television"
"""Semantic class of the office's monitors (NYUDv2's class for screens)."""

_EXTENT = (-2.1, -5.1, 22.4, 6.1)  # plan x0, y0, x1, y1 [m]: 35 x 16 cells of 0.7 m
_BLOCK_X = (0.95, 6.55, 12.45, 17.95)  # centre line of each desk row [m]
_DESK_Y = ((-3.6, -2.3), (-2.0, -0.7), (0.7, 2.0), (2.3, 3.6), (3.9, 5.2))  # y spans of the 5 desks per column
_DESK_DEPTH, _DESK_INNER = 0.7, 0.15  # [m]; back edges 0.15 m either side of the centre line
_DESK_TOP, _MONITOR_TOP, _CHAIR_TOP = 0.75, 1.2, 0.95  # [m]
_MONITOR_W, _MONITOR_D, _MONITOR_IN = 0.5, 0.1, 0.1  # width, depth, distance from the back edge [m]
_CHAIR, _CHAIR_GAP = 0.5, 0.2  # side, distance from the desk [m]


class OfficePiece(NamedTuple):
    """One piece of office furniture: an axis-aligned box from the floor."""

    label: str
    """Semantic class ("desk", "television" for monitors, "chair")."""
    x0: float
    """Left edge [m]."""
    y0: float
    """Lower edge [m]."""
    x1: float
    """Right edge [m]."""
    y1: float
    """Upper edge [m]."""
    top: float
    """Height of the top [m]."""


def _check_variant(variant: int) -> int:
    if not isinstance(variant, int | np.integer) or isinstance(variant, bool) or variant < 0:
        raise ValueError(f"viktoria_office variant must be an integer >= 0; got {variant!r}")
    return int(variant)


def office_pieces(variant: int = 0) -> list[OfficePiece]:
    """The furniture of office ``variant`` (module docstring), desks first, then monitors, then chairs."""
    variant = _check_variant(variant)
    rng = np.random.default_rng([OFFICE_SEED, variant]) if variant > 0 else None
    n_desks = 2 * len(_BLOCK_X) * len(_DESK_Y)
    missing: set[int] = set()
    if rng is not None:
        missing = {int(k) for k in rng.choice(n_desks, int(rng.integers(0, 4)), replace=False)}
    desks, monitors, chairs = [], [], []
    k = -1
    for cx in _BLOCK_X:
        for side in (-1.0, 1.0):  # west column (chairs west of it), east column
            for y0, y1 in _DESK_Y:
                k += 1
                u = rng.random(5).tolist() if rng is not None else [0.5, 0.5, 0.5, 0.5, 1.0]  # 0.5: no jitter
                if k in missing:
                    continue
                jx, jy = ((round(2 * v) - 1) * OFFICE_CELL_M for v in u[:2])  # -1, 0 or +1 cell
                back = cx + side * _DESK_INNER + jx  # the desk's back edge (towards the centre line)
                front = back + side * _DESK_DEPTH
                dy0, dy1 = y0 + jy, y1 + jy
                desks.append(OfficePiece("desk", min(back, front), dy0, max(back, front), dy1, _DESK_TOP))
                mb = back + side * _MONITOR_IN
                mid = 0.5 * (dy0 + dy1)
                monitors.append(
                    OfficePiece(
                        MONITOR_LABEL, min(mb, mb + side * _MONITOR_D), mid - _MONITOR_W / 2,
                        max(mb, mb + side * _MONITOR_D), mid + _MONITOR_W / 2, _MONITOR_TOP,
                    )
                )  # fmt: skip
                if u[4] < 0.1:
                    continue  # a missing chair
                gap = _CHAIR_GAP if rng is None else (1 + min(int(4 * u[2]), 3)) * OFFICE_CELL_M  # 0.1-0.4 m
                shift = 0.0 if rng is None else (min(int(7 * u[3]), 6) - 3) * OFFICE_CELL_M  # -0.3..0.3 m
                c0 = front + side * gap
                c1 = c0 + side * _CHAIR
                chairs.append(
                    OfficePiece("chair", min(c0, c1), mid + shift - _CHAIR / 2, max(c0, c1), mid + shift + _CHAIR / 2,
                                _CHAIR_TOP)
                )  # fmt: skip
    return desks + monitors + chairs


def _cells(v: float, x0: float) -> int:
    return round((v - x0) / OFFICE_CELL_M)


def viktoria_office(variant: int = 0) -> FloorPlan:
    """The office room after seed 004's *Viktoria* (module docstring): variant 0 fixed, k > 0 perturbed."""
    variant = _check_variant(variant)
    x0, y0, x1, y1 = _EXTENT
    nx, ny = _cells(x1, x0), _cells(y1, y0)
    heights = np.full((ny, nx), OFFICE_CEILING_M, np.float32)
    labels = np.full((ny, nx), WALL, np.uint8)
    ix0, iy0, ix1, iy1 = OFFICE_INTERIOR
    room = (slice(_cells(iy0, y0), _cells(iy1, y0)), slice(_cells(ix0, x0), _cells(ix1, x0)))
    heights[room], labels[room] = 0.0, FLOOR
    for p in office_pieces(variant):
        cell = (slice(_cells(p.y0, y0), _cells(p.y1, y0)), slice(_cells(p.x0, x0), _cells(p.x1, x0)))
        heights[cell], labels[cell] = p.top, class_index(p.label)
    return FloorPlan(
        f"viktoria-{variant}", heights, labels, OFFICE_CELL_M, (x0, y0), OFFICE_CEILING_M,
        rooms=np.array([OFFICE_INTERIOR], np.float64), room_kinds=("room",),
    )  # fmt: skip
