"""The office floor plans: seed 001's named scenes (Appendix B) and a seeded generator of the two families.

Layouts lie on a grid of 0.4 m *units*, the cells of the seed's map (§3.3.2: doorways and corridors
at least two map cells wide, clearly visible on the map). A room is a rectangle of wall lines; the
wall of line k is 0.1 m thick at [0.4 k + 0.15, 0.4 k + 0.25) m, inside map cell k, so a wall fills
one map cell and a doorway (a gap of d >= 2 whole units, 0.8 m or more) leaves d map cells free. A
room between lines i0 < i1 is ``0.4 (i1 - i0) - 0.1`` m wide inside; a 3-unit corridor is 1.1 m wide.
Everything outside the rooms is wall (sealed plans); the 0.1 m of wall beside a doorway is its
frame, labelled door.

Named scenes (sizes ours: the seed crops Isaac Sim's office and gives no dimensions):

============== ===================================================== ======================
name           layout                                                extent (x by y)
============== ===================================================== ======================
A              1.1 m corridor (14.4 m), two rooms 7.2 x 4.8 m above   14.8 m x 11.2 m
               it, one 8 x 4.8 m below
A-small        the corridor (10.4 m) with two rooms                  10.8 m x 11.2 m
B              hall 10.4 x 12 m with two columns, two 4.4 m rooms     15.2 m x 12.4 m
               on its right side
C              L: corridors along the bottom (12 m), right side       12.4 m x 12.4 m
               (12 m) and top (7.2 m); three rooms inside the L
C-big          C plus a 4 x 5.6 m room right of the right corridor   16.4 m x 12.4 m
D              hall 12.8 x 9.6 m, two 4.4-4.8 x 4 m rooms above it   13.2 m x 14.0 m
room-4-columns one 7.9 m room with four 0.6 m columns (§4.2.2)        8.4 m x 8.4 m
============== ===================================================== ======================

Furniture (all scenes but room-4-columns, all generated plans), drawn from a fixed seed per scene:
low pieces (desks with chairs, tables with chairs, sofas, cabinets, counters, boxes, lamps, props;
tops 0.3-1.35 m) anywhere; tall ones (shelves, bookshelves, cabinets, whiteboards; 2.2-2.4 m) flush
against walls, at most 0.6 m deep; hall columns 1.5 m or more from the walls; nothing within 1 m
of a doorway; pieces 0.1 m apart. So rooms stay connected at flight height through passages of
0.8 m or more, and no top lies in :data:`~navrl.worlds.floorplan.HEIGHT_GAP_M`.

Generator: :func:`generate_floorplan` ``(config, world_id)`` draws only from
``numpy.random.default_rng([config.seed, world_id])``. ``corridor-rooms`` (like A and C): a
straight corridor with rooms on both sides or (four rooms or more, half the time) an L of two
corridors with four strips of rooms; ``hall-rooms`` (like B and D): a hall with rooms along one to
four sides and, half the time, columns. Rooms open onto their corridor or hall; neighbours get a
door between them 30 % of the time; ``mixed`` alternates the two by world id. A layout larger
than ``max_size_m`` is redrawn (20 tries, then the config's smallest layout).

(A little over ~500 lines: layouts, furniture and the scene table are one recipe for making plans and
share their private helpers; the world model and its ground truth live in :mod:`navrl.worlds.floorplan`.)
"""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_choice, check_interval, check_range
from navrl.worlds.floorplan import DOOR, FLOOR, WALL, FloorPlan, class_index

CELL_M = 0.05
"""Render grid of every navrl plan [m]."""
UNIT = 8
"""Render cells per layout unit (0.4 m, one map cell)."""
UNIT_M = UNIT * CELL_M
CEILING_M = 3.0
_WALL_LO, _WALL_HI = 3, 5  # the wall of line k: render cells [8 k + 3, 8 k + 5)
_JAMB = 2  # door-frame cells on each side of a doorway
_DOOR_ZONE = 20  # no furniture within 1 m of a doorway (render cells), ...
_DOOR_SIDE = 6  # ... nor within 0.3 m beside it
_GAP = 2  # cells between furniture pieces (0.1 m)
_LAYOUT_TRIES = 20
FAMILIES = ("corridor-rooms", "hall-rooms")
MIXED = "mixed"
"""The family that alternates the two: plan k is ``FAMILIES[k % 2]``'s."""

# kind, label, top (lo, hi) [m], long side (lo, hi) [m], short side (lo, hi) [m], weight
_LOW = (
    ("desk", "desk", (0.72, 0.76), (1.2, 1.6), (0.6, 0.8), 4.0),
    ("table", "table", (0.72, 0.76), (1.2, 2.4), (0.8, 1.2), 2.0),
    ("free", "chair", (0.8, 1.0), (0.45, 0.55), (0.45, 0.55), 1.0),
    ("wall", "sofa", (0.8, 0.9), (1.6, 2.2), (0.8, 0.9), 1.0),
    ("wall", "cabinet", (0.7, 1.1), (0.8, 1.2), (0.4, 0.6), 2.0),
    ("wall", "counter", (0.9, 0.95), (1.5, 3.0), (0.6, 0.65), 0.5),
    ("free", "box", (0.3, 0.6), (0.3, 0.6), (0.3, 0.6), 1.0),
    ("free", "otherfurniture", (0.4, 1.2), (0.5, 1.2), (0.4, 0.8), 1.0),
    ("free", "otherprop", (0.3, 1.3), (0.3, 0.5), (0.3, 0.5), 1.0),
    ("free", "lamp", (1.2, 1.35), (0.3, 0.4), (0.3, 0.4), 0.5),
)
_TALL = (
    ("wall", "shelves", (2.2, 2.4), (0.8, 1.6), (0.3, 0.45), 2.0),
    ("wall", "bookshelf", (2.2, 2.4), (0.8, 1.2), (0.3, 0.4), 2.0),
    ("wall", "cabinet", (2.2, 2.3), (0.8, 1.2), (0.5, 0.6), 1.0),
    ("wall", "whiteboard", (2.2, 2.3), (1.2, 2.0), (0.05, 0.1), 1.0),
)
_LOW_CUM = tuple(itertools.accumulate(s[5] / sum(t[5] for t in _LOW) for s in _LOW))
_TALL_CUM = tuple(itertools.accumulate(s[5] / sum(t[5] for t in _TALL) for s in _TALL))
_CHAIR = _LOW[2]


def _units(lo_m: float, hi_m: float, offset_m: float = 0.0) -> tuple[int, int]:
    """Whole units u with lo <= 0.4 u - offset <= hi."""
    return math.ceil((lo_m + offset_m) / UNIT_M - 1e-9), math.floor((hi_m + offset_m) / UNIT_M + 1e-9)


@dataclass(frozen=True)
class FloorPlanConfig:
    """Family, sizes, doors and furniture of procedurally generated office floor plans (module docstring)."""

    family: str = "corridor-rooms"
    """"corridor-rooms" (a corridor or an L of two, rooms along them, like scenes A and C) or "hall-rooms"
    (a hall with rooms along its sides, like B and D), or "mixed": even world ids the first, odd ids the second."""
    rooms: tuple[int, int] = (2, 5)
    """(min, max) rooms per plan, not counting corridors and the hall; in [1, 12]."""
    room_size_m: tuple[float, float] = (2.8, 6.0)
    """(min, max) side of a room between wall centres [m], rounded in to whole 0.4 m units; in [2.4, 12]."""
    hall_size_m: tuple[float, float] = (8.0, 14.0)
    """(min, max) side of the hall between wall centres [m] (hall-rooms); in [4, 40]."""
    corridor_width_m: tuple[float, float] = (1.1, 1.5)
    """(min, max) free width of a corridor [m]; widths are 0.4 k - 0.1 m (1.1, 1.5, 1.9, ...); in [0.8, 4]."""
    door_width_m: tuple[float, float] = (0.8, 1.2)
    """(min, max) width of a doorway [m], whole 0.4 m units (0.8, 1.2, ...); in [0.8, 4] (seed: >= 2 map cells)."""
    furniture_density: float = 0.15
    """Share of each room's and hall's floor covered by furniture, in [0, 0.5] (corridors stay empty)."""
    tall_share: float = 0.3
    """Share of furniture draws that are tall (2.2-2.4 m, above flight height), in [0, 1]."""
    max_size_m: float = 24.0
    """Every plan fits a square of this side [m], in [4, 100] (the world source pads plans to it)."""
    seed: int = 0
    """World seed: plan k is drawn from ``default_rng([seed, k])``."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.family", self.family, (*FAMILIES, MIXED))
        r = self.rooms
        if not (
            isinstance(r, tuple | list) and len(r) == 2 and all(type(v) is int for v in r) and 1 <= r[0] <= r[1] <= 12
        ):
            raise ValueError(f"{name}.rooms must be a pair of integers 1 <= min <= max <= 12; got {r!r}")
        for fname, lo, hi, offset in (
            ("room_size_m", 2.4, 12.0, 0.0),
            ("hall_size_m", 4.0, 40.0, 0.0),
            ("corridor_width_m", 0.8, 4.0, 0.1),
            ("door_width_m", 0.8, 4.0, 0.0),
        ):
            value = getattr(self, fname)
            check_interval(f"{name}.{fname}", value, lo, hi)
            u = _units(value[0], value[1], offset)
            if u[0] > u[1]:
                raise ValueError(f"{name}.{fname} holds no size of whole 0.4 m units; got {value!r}")
        if self.room_units[0] < self.door_units[1] + 2:
            raise ValueError(
                f"{name}.door_width_m must leave 0.4 m of wall each side in the smallest room "
                f"(room_size_m {self.room_size_m!r}); got {self.door_width_m!r}"
            )
        check_range(f"{name}.furniture_density", self.furniture_density, 0.0, 0.5)
        check_range(f"{name}.tall_share", self.tall_share, 0.0, 1.0)
        check_range(f"{name}.max_size_m", self.max_size_m, 4.0, 100.0)
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"{name}.seed must be an integer >= 0; got {self.seed!r}")
        if self.family == "hall-rooms" and r[1] > 4 * (self.hall_units[0] // self.room_units[0]):
            raise ValueError(
                f"{name}.rooms max must fit around the smallest hall ({4 * (self.hall_units[0] // self.room_units[0])} "
                f"rooms of room_size_m {self.room_size_m!r} around hall_size_m {self.hall_size_m!r}); got {r!r}"
            )
        if not _fits(_layout(self, _Draw(None)), self.max_size_m):
            raise ValueError(f"{name}.max_size_m is smaller than the config's smallest plan; got {self.max_size_m!r}")

    @property
    def room_units(self) -> tuple[int, int]:
        return _units(*self.room_size_m)

    @property
    def hall_units(self) -> tuple[int, int]:
        return _units(*self.hall_size_m)

    @property
    def corridor_units(self) -> tuple[int, int]:
        return _units(*self.corridor_width_m, 0.1)

    @property
    def door_units(self) -> tuple[int, int]:
        return _units(*self.door_width_m)

    @property
    def max_cells(self) -> int:
        """Side of the square every plan fits [render cells], a whole number of units."""
        return UNIT * math.floor(self.max_size_m / UNIT_M + 1e-9)


class _Draw:
    """The layout's random draws, or their smallest values (``rng`` None: the config's smallest plan)."""

    def __init__(self, rng: np.random.Generator | None) -> None:
        self.rng = rng

    def ints(self, lo_hi: tuple[int, int], n: int) -> NDArray[np.int64]:
        if self.rng is None:
            return np.full(n, lo_hi[0], np.int64)
        return self.rng.integers(lo_hi[0], lo_hi[1] + 1, n)

    def int(self, lo: int, hi: int) -> int:
        return lo if self.rng is None else int(self.rng.integers(lo, hi + 1))

    def chance(self, p: float) -> bool:
        return self.rng is not None and bool(self.rng.random() < p)


@dataclass
class _Layout:
    rooms: list[tuple[int, int, int, int]]  # wall lines i0, j0, i1, j1 [units]
    kinds: list[str]
    doors: list[tuple[int, int, int, int]]  # room a, room b, start [units along the shared wall], width [units]
    columns: bool = False


def _pad(w: NDArray[np.int64], total: int) -> NDArray[np.int64]:
    """Widen ``w`` round-robin until it sums to ``total``."""
    deficit = total - int(w.sum())
    if len(w) and deficit > 0:
        np.add.at(w, np.arange(deficit) % len(w), 1)
    return w


def _strip(lay: _Layout, widths: NDArray[np.int64], start: int, lo: int, hi: int, along_x: bool, hub: int) -> None:
    """Rooms side by side from ``start`` (units) with the given ``widths``, spanning lo..hi across, each
    with a door to room ``hub`` (drawn later); consecutive rooms are neighbours."""
    pos = start
    for w in widths.tolist():
        lay.rooms.append((pos, lo, pos + w, hi) if along_x else (lo, pos, hi, pos + w))
        lay.kinds.append("room")
        lay.doors.append((len(lay.rooms) - 1, hub, -1, -1))
        pos += w


def _layout(cfg: FloorPlanConfig, d: _Draw) -> _Layout:
    n = d.int(*cfg.rooms)
    ru = cfg.room_units
    cw = d.int(*cfg.corridor_units)
    lay = _Layout([], [], [])
    if cfg.family == "hall-rooms":
        return _hall_layout(cfg, d, n, lay)
    if n >= 4 and d.chance(0.5):  # L: corridor H along x, V up from its right end; strips b, t, l, r
        counts = 1 + (np.bincount(d.rng.integers(0, 4, n - 4), minlength=4) if d.rng is not None else np.zeros(4))
        nb_, nt, nl, nr = (int(c) for c in counts)
        wb, wt, hl, hr = (d.ints(ru, c) for c in (nb_, nt, nl, nr))
        db, dt, dl, dr = d.ints(ru, 4).tolist()
        lh = max(int(wb.sum()), int(wt.sum()) + cw)
        _pad(wb, lh), _pad(wt, lh - cw)
        dl = min(dl, lh - cw)
        lv = max(int(hr.sum()), cw + dt + int(hl.sum()))
        _pad(hr, lv), _pad(hl, lv - cw - dt)
        lay.rooms += [(0, db, lh, db + cw), (lh - cw, db, lh, db + lv)]
        lay.kinds += ["corridor", "corridor"]
        _strip(lay, wb, 0, 0, db, True, 0)
        _strip(lay, wt, 0, db + cw, db + cw + dt, True, 0)
        _strip(lay, hl, db + cw + dt, lh - cw - dl, lh - cw, False, 1)
        _strip(lay, hr, db, lh, lh + dr, False, 1)
    else:  # straight corridor, rooms below and above
        n_top = (n + d.int(0, 1)) // 2
        wt, wb = d.ints(ru, n_top), d.ints(ru, n - n_top)
        dt, db = d.ints(ru, 2).tolist()
        db = db if len(wb) else 0
        length = max(int(wt.sum()), int(wb.sum()))
        _pad(wt, length), _pad(wb, length)
        lay.rooms.append((0, db, length, db + cw))
        lay.kinds.append("corridor")
        _strip(lay, wb, 0, 0, db, True, 0)
        _strip(lay, wt, 0, db + cw, db + cw + dt, True, 0)
    _neighbour_doors(lay, d, cfg.door_units[0])
    return lay


def _hall_layout(cfg: FloorPlanConfig, d: _Draw, n: int, lay: _Layout) -> _Layout:
    ru = cfg.room_units
    hw, hh = d.ints(cfg.hall_units, 2).tolist()
    lay.rooms.append((0, 0, hw, hh))
    lay.kinds.append("hall")
    lay.columns = d.chance(0.5)
    order = d.rng.permutation(4).tolist() if d.rng is not None else [0, 1, 2, 3]
    length = [hw, hh, hw, hh]  # sides: 0 bottom, 1 right, 2 top, 3 left
    cap = [length[s] // ru[0] for s in range(4)]
    sides = order[: d.int(1, 2)]
    for s in order[len(sides) :]:
        if sum(cap[t] for t in sides) >= n:
            break
        sides.append(s)
    per_side = dict.fromkeys(sides, 0)
    for _ in range(n):
        open_sides = [s for s in sides if per_side[s] < cap[s]]
        if not open_sides:
            break
        per_side[open_sides[d.int(0, len(open_sides) - 1)]] += 1
    for s, count in per_side.items():
        if count == 0:
            continue
        w = d.ints(ru, count)
        while w.sum() > length[s]:
            w[int(np.argmax(w))] -= 1
        offset = d.int(0, length[s] - int(w.sum()))
        depth = d.int(*ru)
        lo, hi = ((-depth, 0), (hw, hw + depth), (hh, hh + depth), (-depth, 0))[s]
        _strip(lay, w, offset, lo, hi, s in (0, 2), 0)
    _neighbour_doors(lay, d, cfg.door_units[0])
    i0 = min(r[0] for r in lay.rooms)
    j0 = min(r[1] for r in lay.rooms)
    lay.rooms = [(a - i0, b - j0, c - i0, e - j0) for a, b, c, e in lay.rooms]
    return lay


def _neighbour_doors(lay: _Layout, d: _Draw, door_min: int) -> None:
    """A door between neighbouring rooms (a shared wall with room for a doorway), 30 % of the time."""
    rooms = lay.rooms
    for a in range(len(rooms)):
        for b in range(a + 1, len(rooms)):
            span = _shared_wall(rooms[a], rooms[b])[1]
            if lay.kinds[a] == lay.kinds[b] == "room" and span >= door_min + 2 and d.chance(0.3):
                lay.doors.append((a, b, -1, -1))


def _shared_wall(a: tuple[int, ...], b: tuple[int, ...]) -> tuple[tuple[int, int, bool] | None, int]:
    """((wall line, span start, along x), span length) of the wall two rooms share, or (None, 0)."""
    for along_x, (lo, hi, lo2, hi2) in ((True, (1, 3, 0, 2)), (False, (0, 2, 1, 3))):
        if a[hi] == b[lo] or a[lo] == b[hi]:
            line = a[hi] if a[hi] == b[lo] else a[lo]
            s0, s1 = max(a[lo2], b[lo2]), min(a[hi2], b[hi2])
            if s1 > s0:
                return (line, s0, along_x), s1 - s0
    return None, 0


def _fits(lay: _Layout, max_size_m: float) -> bool:
    side = math.floor(max_size_m / UNIT_M + 1e-9)
    return max(r[2] for r in lay.rooms) + 1 <= side and max(r[3] for r in lay.rooms) + 1 <= side


# ----------------------------------------------------------------------------- rasterising
def _interior(r: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
    """Free render cells ix0, iy0, ix1, iy1 (end exclusive) inside the walls of room ``r``."""
    return UNIT * r[0] + _WALL_HI, UNIT * r[1] + _WALL_HI, UNIT * r[2] + _WALL_LO, UNIT * r[3] + _WALL_LO


def _build(name: str, lay: _Layout, rng: np.random.Generator, door_units: tuple[int, int], density: float,
           tall_share: float, columns: tuple[tuple[float, float, float], ...] | None = None) -> FloorPlan:  # fmt: skip
    """Rasterise ``lay``, draw its door positions and furniture from ``rng``: the :class:`FloorPlan`."""
    nx = UNIT * (max(r[2] for r in lay.rooms) + 1)
    ny = UNIT * (max(r[3] for r in lay.rooms) + 1)
    heights = np.full((ny, nx), CEILING_M, np.float32)
    labels = np.full((ny, nx), WALL, np.uint8)
    for r in lay.rooms:
        ix0, iy0, ix1, iy1 = _interior(r)
        heights[iy0:iy1, ix0:ix1] = 0.0
        labels[iy0:iy1, ix0:ix1] = FLOOR
    doors, links = [], []
    keep_out = np.zeros((ny, nx), np.bool_)
    for a, b, start, width in lay.doors:
        wall, span = _shared_wall(lay.rooms[a], lay.rooms[b])
        assert wall is not None, (name, a, b)
        line, s0, along_x = wall
        if width < 0:
            width = int(rng.integers(door_units[0], min(door_units[1], span - 2) + 1))
            start = int(rng.integers(s0 + 1, s0 + span - width + 1))
        assert s0 + 1 <= start and start + width <= s0 + span, (name, a, b, start, width)
        g0, g1, w0, w1 = UNIT * start, UNIT * (start + width), UNIT * line + _WALL_LO, UNIT * line + _WALL_HI
        gap = (slice(w0, w1), slice(g0, g1)) if along_x else (slice(g0, g1), slice(w0, w1))
        jambs = [(slice(w0, w1), slice(g0 - _JAMB, g0)), (slice(w0, w1), slice(g1, g1 + _JAMB))]
        for jamb in jambs if along_x else [(j[1], j[0]) for j in jambs]:
            labels[jamb] = np.where(heights[jamb] > 0, DOOR, labels[jamb])
        heights[gap], labels[gap] = 0.0, FLOOR
        zone = (slice(max(w0 - _DOOR_ZONE, 0), w1 + _DOOR_ZONE), slice(max(g0 - _DOOR_SIDE, 0), g1 + _DOOR_SIDE))
        keep_out[zone if along_x else (zone[1], zone[0])] = True
        rect = (g0, w0, g1, w1) if along_x else (w0, g0, w1, g1)
        doors.append(rect)
        links.append((a, b))
    for a in range(len(lay.rooms)):  # rectangles of one space (an L corridor) that overlap: an opening
        for b in range(a + 1, len(lay.rooms)):
            ia, ib = _interior(lay.rooms[a]), _interior(lay.rooms[b])
            o = (max(ia[0], ib[0]), max(ia[1], ib[1]), min(ia[2], ib[2]), min(ia[3], ib[3]))
            if o[2] > o[0] and o[3] > o[1]:
                doors.append(o)
                links.append((a, b))
    occ = np.zeros((ny, nx), np.bool_)
    for k, (r, kind) in enumerate(zip(lay.rooms, lay.kinds, strict=True)):
        box = _interior(r)
        if columns is not None and k == 0:  # a named scene's columns stand in its first room
            _columns(heights, labels, occ, keep_out, box, rng, columns)
        elif columns is None and kind == "hall" and lay.columns:
            _columns(heights, labels, occ, keep_out, box, rng, None)
        if kind != "corridor":
            _furnish(heights, labels, occ, keep_out, box, rng, density, tall_share)
    return FloorPlan(
        name, heights, labels, CELL_M, (0.0, 0.0), CEILING_M,
        rooms=np.array([_interior(r) for r in lay.rooms], np.float64) * CELL_M, room_kinds=tuple(lay.kinds),
        doors=np.array(doors, np.float64).reshape(-1, 4) * CELL_M, door_rooms=np.array(links, np.int64).reshape(-1, 2),
    )  # fmt: skip


# ----------------------------------------------------------------------------- furniture
Rect = tuple[int, int, int, int]
"""Render cells ix0, iy0, ix1, iy1 (end exclusive)."""


def _stamp(h: NDArray[np.float32], lab: NDArray[np.uint8], occ: NDArray[np.bool_], keep_out: NDArray[np.bool_],
           rect: Rect, top: float, label: str, gap: int = _GAP) -> bool:  # fmt: skip
    """Place a box on ``rect`` unless it meets a door zone or comes within ``gap`` cells of another piece."""
    x0, y0, x1, y1 = rect
    if keep_out[y0:y1, x0:x1].any() or occ[max(y0 - gap, 0) : y1 + gap, max(x0 - gap, 0) : x1 + gap].any():
        return False
    h[y0:y1, x0:x1] = top
    lab[y0:y1, x0:x1] = class_index(label)
    occ[y0:y1, x0:x1] = True
    return True


def _against(box: Rect, side: int, s: int, length: int, depth: int, off: int = 0) -> Rect:
    """A ``length`` x ``depth`` rectangle from ``s`` along wall ``side`` of ``box`` (0 bottom, 1 top, 2 left,
    3 right), ``off`` cells in from the wall."""
    ax, ay, bx, by = box
    if side == 0:
        return s, ay + off, s + length, ay + off + depth
    if side == 1:
        return s, by - off - depth, s + length, by - off
    if side == 2:
        return ax + off, s, ax + off + depth, s + length
    return bx - off - depth, s, bx - off, s + length


def _span(u: float, lo_hi: tuple[float, float]) -> int:
    """A length drawn uniformly from ``lo_hi`` [m] by ``u`` in [0, 1), in whole cells (at least one)."""
    return max(1, round((lo_hi[0] + u * (lo_hi[1] - lo_hi[0])) / CELL_M))


def _furnish(h: NDArray[np.float32], lab: NDArray[np.uint8], occ: NDArray[np.bool_], keep_out: NDArray[np.bool_],
             box: Rect, rng: np.random.Generator, density: float, tall_share: float) -> None:  # fmt: skip
    """Draw pieces into the room interior ``box`` until they cover ``density`` of it (or 80 draws); each
    draw takes 9 uniforms: tall or not, which piece, its sides, top, wall or orientation, position, chair."""
    ax, ay, bx, by = box
    target = density * (bx - ax) * (by - ay)
    covered = 0

    def chair(rect: Rect, u: float) -> None:
        nonlocal covered
        x0, y0, x1, y1 = rect
        inside = x0 >= ax and y0 >= ay and x1 <= bx and y1 <= by
        top = _CHAIR[2][0] + u * (_CHAIR[2][1] - _CHAIR[2][0])
        if inside and _stamp(h, lab, occ, keep_out, rect, top, "chair", gap=1):
            covered += (x1 - x0) * (y1 - y0)

    for u in rng.random((80, 9)).tolist():  # Python floats: numpy scalars make this loop 3x slower
        if covered >= target:
            return
        tall = u[0] < tall_share
        table, cum = (_TALL, _TALL_CUM) if tall else (_LOW, _LOW_CUM)
        kind, label, top_m, long_m, short_m, _weight = table[min(bisect.bisect(cum, u[1]), len(table) - 1)]
        w, dpt, top = _span(u[2], long_m), _span(u[3], short_m), top_m[0] + u[4] * (top_m[1] - top_m[0])
        c = _span(u[8], _CHAIR[3])
        if kind in ("wall", "desk"):  # flush against one of the four walls, long side along it
            side = int(4 * u[5])
            lo, hi, across = (ax, bx, by - ay) if side < 2 else (ay, by, bx - ax)
            if hi - lo <= w or across <= 2 * dpt:
                continue
            s = lo + int(u[6] * (hi - w + 1 - lo))
            if not _stamp(h, lab, occ, keep_out, _against(box, side, s, w, dpt), top, label):
                continue
            covered += w * dpt
            if kind == "desk":  # a chair in front of it
                chair(_against(box, side, s + (w - c) // 2, c, c, off=dpt + 2), u[7])
        else:  # free-standing, 0.1 m or more from the walls, either orientation
            if u[5] < 0.5:
                w, dpt = dpt, w
            if bx - ax - 4 <= w or by - ay - 4 <= dpt:
                continue
            x0, y0 = ax + 2 + int(u[6] * (bx - ax - 3 - w)), ay + 2 + int(u[7] * (by - ay - 3 - dpt))
            if not _stamp(h, lab, occ, keep_out, (x0, y0, x0 + w, y0 + dpt), top, label):
                continue
            covered += w * dpt
            if kind == "table":  # chairs along both long sides, one per 0.7 m
                rect = (x0, y0, x0 + w, y0 + dpt)
                long_x = w >= dpt
                n = max(1, (w if long_x else dpt) // 14)
                pitch = (w if long_x else dpt) // n
                for k in range(n):
                    s = (x0 if long_x else y0) + k * pitch + (pitch - c) // 2
                    for side in (0, 1) if long_x else (2, 3):  # just outside the table's long sides
                        chair(_against(rect, side, s, c, c, off=-c - 2), u[4])


def _columns(h: NDArray[np.float32], lab: NDArray[np.uint8], occ: NDArray[np.bool_], keep_out: NDArray[np.bool_],
             box: Rect, rng: np.random.Generator,
             given: tuple[tuple[float, float, float], ...] | None) -> None:  # fmt: skip
    """Full-height columns in a hall: ``given`` (x, y, side) [m], or 2 or 4 drawn at about a third of the
    way in, kept 1.5 m from the walls (columns are "otherstructure")."""
    ax, ay, bx, by = box
    if given is None:
        fy = (0.5,) if rng.random() < 0.5 else (1 / 3, 2 / 3)
        jitter = rng.uniform(-0.3, 0.3, (2, 2 * len(fy)))
        at = [(f, g) for f in (1 / 3, 2 / 3) for g in fy]
        given = tuple(
            ((ax + f * (bx - ax)) * CELL_M + jx, (ay + g * (by - ay)) * CELL_M + jy, side)
            for (f, g), jx, jy, side in zip(at, jitter[0], jitter[1], rng.uniform(0.4, 0.6, len(at)), strict=True)
        )
    margin = 30  # 1.5 m
    for x, y, side in given:
        s = round(side / CELL_M)
        x0, y0 = round(x / CELL_M - s / 2), round(y / CELL_M - s / 2)
        if x0 - margin >= ax and y0 - margin >= ay and x0 + s + margin <= bx and y0 + s + margin <= by:
            _stamp(h, lab, occ, keep_out, (x0, y0, x0 + s, y0 + s), CEILING_M, "otherstructure", gap=18)


# ----------------------------------------------------------------------------- the API
def generate_floorplan(config: FloorPlanConfig, world_id: int) -> FloorPlan:
    """Plan ``world_id`` of ``config``, drawn from ``default_rng([config.seed, world_id])`` only."""
    if not isinstance(world_id, int | np.integer) or isinstance(world_id, bool) or world_id < 0:
        raise ValueError(f"world_id must be an integer >= 0; got {world_id!r}")
    if config.family == MIXED:
        config = replace(config, family=FAMILIES[int(world_id) % 2])
    rng = np.random.default_rng([config.seed, int(world_id)])
    draw = _Draw(rng)
    for _ in range(_LAYOUT_TRIES):
        lay = _layout(config, draw)
        if _fits(lay, config.max_size_m):
            break
    else:
        lay = _layout(config, _Draw(None))
    name = f"{config.family}-{config.seed}-{int(world_id)}"
    return _build(name, lay, rng, config.door_units, config.furniture_density, config.tall_share)


# name: rooms (wall lines i0, j0, i1, j1 in 0.4 m units), kinds, doors (room, room, start, width in units),
# columns (x, y, side [m]) or None, furniture density, furniture seed
_R, _C, _H = "room", "corridor", "hall"
_SCENES: dict[str, tuple] = {
    "A": ([(0, 12, 36, 15), (0, 15, 18, 27), (18, 15, 36, 27), (8, 0, 28, 12)], [_C, _R, _R, _R],
          [(1, 0, 7, 2), (2, 0, 28, 2), (3, 0, 16, 3)], None, 0.15, 1),
    "A-small": ([(0, 12, 26, 15), (0, 15, 18, 27), (8, 0, 26, 12)], [_C, _R, _R],
                [(1, 0, 7, 2), (2, 0, 16, 3)], None, 0.15, 2),
    "B": ([(0, 0, 26, 30), (26, 0, 37, 11), (26, 19, 37, 30)], [_H, _R, _R],
          [(1, 0, 4, 3), (2, 0, 23, 2)], ((3.6, 6.2, 0.5), (7.2, 6.2, 0.5)), 0.12, 3),
    "C": ([(0, 0, 30, 3), (27, 0, 30, 30), (12, 27, 30, 30), (0, 3, 13, 14), (13, 3, 27, 14), (12, 14, 27, 27)],
          [_C, _C, _C, _R, _R, _R], [(3, 0, 5, 2), (4, 1, 7, 2), (5, 2, 18, 2), (3, 4, 8, 2)], None, 0.15, 4),
    "C-big": ([(0, 0, 30, 3), (27, 0, 30, 30), (12, 27, 30, 30), (0, 3, 13, 14), (13, 3, 27, 14), (12, 14, 27, 27),
               (30, 8, 40, 22)], [_C, _C, _C, _R, _R, _R, _R],
              [(3, 0, 5, 2), (4, 1, 7, 2), (5, 2, 18, 2), (3, 4, 8, 2), (6, 1, 14, 3)], None, 0.15, 5),
    "D": ([(0, 0, 32, 24), (0, 24, 11, 34), (20, 24, 32, 34)], [_H, _R, _R],
          [(1, 0, 4, 3), (2, 0, 25, 3)], (), 0.12, 6),
    "room-4-columns": ([(0, 0, 20, 20)], [_R], [], ((2.2, 2.2, 0.6), (6.2, 2.2, 0.6), (2.2, 6.2, 0.6), (6.2, 6.2, 0.6)),
                       0.0, 7),
}  # fmt: skip
SCENE_NAMES: tuple[str, ...] = tuple(_SCENES)
"""The named scenes (module docstring table)."""


def scene(name: str) -> FloorPlan:
    """The named scene ``name`` (one of :data:`SCENE_NAMES`), built the same way every time."""
    if name not in _SCENES:
        raise ValueError(f"unknown scene {name!r}; the scenes are {', '.join(SCENE_NAMES)}")
    rooms, kinds, doors, columns, density, seed = _SCENES[name]
    lay = _Layout(list(rooms), list(kinds), list(doors))
    rng = np.random.default_rng([20250001, seed])
    return _build(name, lay, rng, (2, 3), density, 0.3, columns)
