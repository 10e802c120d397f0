"""Seed 004's worlds (issue 18): the Viktoria office and the toy mazes as floor plans."""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest
from numpy.typing import NDArray

from navrl.sensors.camera import CameraConfig, render_columns
from navrl.worlds.floorplan import (
    CEILING,
    FLOOR,
    WALL,
    FloorPlan,
    class_index,
    clearance_ok,
    open_floor_distance,
    reachable_cells,
    stack_plans,
)
from navrl.worlds.waypoint_scenes import (
    MAZE_FLIGHT_HEIGHT_M,
    MONITOR_LABEL,
    OFFICE_AISLES,
    OFFICE_INTERIOR,
    OFFICE_TARGET_BOX,
    TOY_MAZES,
    TOY_MAZES_TRAIN,
    TOY_MAZES_VAL,
    MazeConfig,
    generate_maze,
    maze_free_cells,
    maze_walls,
    office_pieces,
    toy_maze,
    toy_maze_start,
    toy_maze_starts,
    viktoria_office,
)


def components(mask: NDArray[np.bool_]) -> int:
    """Number of 4-connected components of ``mask`` (a plain BFS, independent of the library's)."""
    seen = np.zeros(mask.shape, bool)
    count = 0
    for start in zip(*np.nonzero(mask), strict=True):
        if seen[start]:
            continue
        count += 1
        seen[start] = True
        queue = deque([start])
        while queue:
            y, x = queue.popleft()
            for yy, xx in ((y + 1, x), (y - 1, x), (y, x + 1), (y, x - 1)):
                if 0 <= yy < mask.shape[0] and 0 <= xx < mask.shape[1] and mask[yy, xx] and not seen[yy, xx]:
                    seen[yy, xx] = True
                    queue.append((yy, xx))
    return count


def same(a: FloorPlan, b: FloorPlan) -> bool:
    return (
        a.name == b.name
        and np.array_equal(a.heights, b.heights)
        and np.array_equal(a.labels, b.labels)
        and a.origin_m == b.origin_m
        and a.cell_m == b.cell_m
    )


def render(
    plan: FloorPlan, x: float, y: float, yaw: float, z: float, max_range: float = 10.0
) -> tuple[NDArray[np.float32], NDArray[np.uint8]]:
    """The depth and label images (64 x 64, 90 deg: the code's camera) at one pose."""
    cam = CameraConfig(height=64, width=64, hfov_deg=90.0, max_range_m=max_range)
    st = stack_plans([plan])
    depth = np.zeros((1, 64, 64), np.float32)
    label = np.zeros((1, 64, 64), np.uint8)
    render_columns(
        *st, open_floor_distance(plan.heights)[None], np.zeros(1, np.int64), np.array([[x, y, yaw]]), np.array([z]),
        np.zeros(1, np.int64), cam.column_tangents(), cam.row_tangents(), max_range, max_range, FLOOR, CEILING, WALL,
        depth, label,
    )  # fmt: skip
    return depth[0], label[0]


# ----------------------------------------------------------------------------- office
def test_office_frame_and_target_region() -> None:
    plan = viktoria_office()
    x0, y0, x1, y1 = plan.bounds_m
    bx0, bx1, by0, by1 = OFFICE_TARGET_BOX
    ix0, iy0, ix1, iy1 = OFFICE_INTERIOR
    assert x0 < ix0 < bx0 < bx1 < ix1 < x1 and y0 < iy0 < by0 < by1 < iy1 < y1
    assert plan.ceiling_m == 3.0
    # the code's walls: every invalid target (x < -2, x > 22, y < -6, y > 7) is inside a wall or off the plan
    for px, py in ((-2.0, 0.0), (22.0, 0.0), (10.0, -6.0), (10.0, 7.0), (-2.05, -5.05)):
        assert not clearance_ok(plan, [px], [py], 0.01, 0.1)[0]
    # the code's valid targets: its five aisle lines are clear at every flight height for a 0.3 m drone,
    # in every variant, and reachable from each other
    for variant in (0, 1, 2, 7):
        p = viktoria_office(variant)
        pts = np.concatenate([np.linspace((xa, ya), (xb, yb), 60) for xa, ya, xb, yb, _ in OFFICE_AISLES])
        assert ((pts[:, 0] >= bx0) & (pts[:, 0] <= bx1) & (pts[:, 1] >= by0) & (pts[:, 1] <= by1)).all()
        for z in (0.3, 1.0, 2.5):
            assert clearance_ok(p, pts[:, 0], pts[:, 1], 0.3, z).all(), (variant, z)
        reach = reachable_cells(p, 0.1, 0.5, 0.3, start_xy=(-1.0, 0.0), height_tol_m=0.2)
        ix = np.floor((pts[:, 0] - p.origin_m[0]) / 0.1).astype(int)
        iy = np.floor((pts[:, 1] - p.origin_m[1]) / 0.1).astype(int)
        assert reach[iy, ix].all(), variant
    assert math.isclose(sum(a[4] for a in OFFICE_AISLES), 1.0)
    # the code's 0.7 m map cells tile the plan from its origin: about 4,400 cells of 0.7 x 0.7 x 0.35 m inside
    free = reachable_cells(plan, 0.7, 1.5, 0.3, height_tol_m=0.2)
    assert free.shape == (16, 35)
    ix0, iy0, ix1, iy1 = OFFICE_INTERIOR
    assert 4000 < (ix1 - ix0) * (iy1 - iy0) / 0.49 * plan.ceiling_m / 0.35 < 4500


def test_office_counts_desks_monitors_chairs() -> None:
    plan = viktoria_office()
    for label, top in (("desk", 0.75), (MONITOR_LABEL, 1.2), ("chair", 0.95)):
        mask = plan.labels == class_index(label)
        assert components(mask) == 40, label
        assert np.allclose(plan.heights[mask], top), label
    assert set(np.unique(plan.labels).tolist()) == {
        WALL,
        FLOOR,
        *(class_index(n) for n in ("desk", "chair", MONITOR_LABEL)),
    }
    # every monitor stands on a desk: its cells are surrounded by desk cells on the sides along the desk
    mon = plan.labels == class_index(MONITOR_LABEL)
    assert (plan.labels[np.roll(mon, 1, axis=1) & ~mon] == class_index("desk")).all()
    # walls reach the ceiling, the room is bare floor elsewhere, furniture lies in the flight band (no HEIGHT_GAP rule)
    assert np.all(plan.heights[plan.labels == WALL] == plan.ceiling_m)
    assert np.all(plan.heights[plan.labels == FLOOR] == 0.0)


def test_office_pieces_on_the_render_grid() -> None:
    x0, y0 = viktoria_office().origin_m
    for variant in (0, 1, 4):
        for p in office_pieces(variant):
            for v, o in ((p.x0, x0), (p.x1, x0), (p.y0, y0), (p.y1, y0)):
                assert abs((v - o) / 0.1 - round((v - o) / 0.1)) < 1e-6, p
            assert p.x1 > p.x0 and p.y1 > p.y0


def test_office_variants_reproducible_and_different() -> None:
    assert same(viktoria_office(0), viktoria_office(0))
    assert same(viktoria_office(3), viktoria_office(3))
    assert not np.array_equal(viktoria_office(0).heights, viktoria_office(3).heights)
    for variant in range(1, 6):
        plan = viktoria_office(variant)
        pieces = office_pieces(variant)
        n_desks = sum(p.label == "desk" for p in pieces)
        assert 37 <= n_desks <= 40
        assert sum(p.label == MONITOR_LABEL for p in pieces) == n_desks
        assert sum(p.label == "chair" for p in pieces) <= n_desks
        assert components(plan.labels == class_index(MONITOR_LABEL)) == n_desks
        assert components(plan.labels == class_index("desk")) == n_desks  # desks stay apart
    with pytest.raises(ValueError, match="variant"):
        viktoria_office(-1)


def test_office_camera_sees_the_east_wall() -> None:
    plan = viktoria_office()
    # at (20.5, 0) looking +x along nothing but floor: the east wall's face at x = 21.8 is 1.3 m ahead
    depth, label = render(plan, 20.5, 0.0, 0.0, 1.5)
    assert np.allclose(depth[28:36, 28:36], 1.3, atol=1e-4)
    assert (label == WALL).all()  # 1.3 m away, even the corner pixels (45 deg up / down) end on the wall
    # looking -x from (3.8, 1.35) at 1.0 m: the nearest desk row's chair (east side of block 1) is in view
    depth, label = render(plan, 3.8, 1.35, math.pi, 0.9)
    assert (label[32:40, 28:36] == class_index("chair")).any()
    east_chair_face = 0.95 + 0.15 + 0.7 + 0.2 + 0.5  # block centre + back gap + desk + chair gap + chair
    assert np.isclose(depth[33, 31], 3.8 - east_chair_face, atol=1e-4)


# ----------------------------------------------------------------------------- toy mazes
def test_toy_layouts_named_and_reproducible() -> None:
    assert TOY_MAZES_TRAIN + TOY_MAZES_VAL == TOY_MAZES
    assert len(TOY_MAZES_TRAIN) == 6 and len(TOY_MAZES_VAL) == 3
    assert same(toy_maze("cross"), toy_maze("cross"))
    with pytest.raises(ValueError, match="unknown toy maze"):
        toy_maze("labyrinth")


@pytest.mark.parametrize("name", TOY_MAZES)
def test_toy_maze_grid_connected_and_free(name: str) -> None:
    plan = toy_maze(name)
    walls = maze_walls(plan)
    assert walls.shape == (61, 61)
    assert walls[:2].all() and walls[-2:].all() and walls[:, :2].all() and walls[:, -2:].all()  # the code's border
    # walls on the 1 m grid: every render cell of a maze cell agrees
    k = round(1.0 / plan.cell_m)
    fine = (plan.heights > 0).reshape(61, k, 61, k)
    assert (fine.all(axis=(1, 3)) == fine.any(axis=(1, 3))).all()
    assert np.all(plan.heights[plan.heights > 0] == plan.ceiling_m)  # floor to ceiling
    # connected at flight height: every free maze cell reachable from every code start (one region)
    free = ~walls
    assert components(free) == 1
    starts = toy_maze_starts(name)
    for x, y in starts:
        assert clearance_ok(plan, [x], [y], 0.3, MAZE_FLIGHT_HEIGHT_M)[0]
        assert maze_free_cells(plan, start_xy=(x, y)) == int(free.sum())
    assert maze_free_cells(plan) == int(free.sum())
    assert 3000 < int(free.sum()) <= 57 * 57  # the code's "solved at 3,000 seen cells" is reachable
    x, y = toy_maze_start(name, np.random.default_rng(0))
    assert clearance_ok(plan, [x], [y], 0.3, MAZE_FLIGHT_HEIGHT_M)[0]


def test_toy_maze_code_walls() -> None:
    w = maze_walls(toy_maze("serpentine-x"))
    assert w[12, :51].all() and not w[12, 51:59].any() and w[24, 10:].all() and not w[24, 2:10].any()
    assert np.array_equal(maze_walls(toy_maze("serpentine-y")), w.T)
    assert int(maze_walls(toy_maze("open")).sum()) == 61 * 61 - 57 * 57
    assert maze_free_cells(toy_maze("open")) == 3249


def test_maze_camera_sees_known_wall_floor_ceiling() -> None:
    plan = toy_maze("open")
    # from (50.5, 30.5) at the flight level looking +x: the border's face at x = 59 is 8.5 m ahead; the rows
    # within 1 m of eye level there (|t| 8.5 < 1: rows 29-34) see it in every column, the others the ceiling / floor
    depth, label = render(plan, 50.5, 30.5, 0.0, MAZE_FLIGHT_HEIGHT_M)
    assert np.allclose(depth[29:35], 8.5, atol=1e-4) and (label[29:35] == WALL).all()
    assert (label[:28] == CEILING).all() and (label[36:] == FLOOR).all()
    # the top row sees the ceiling (2 m) and the bottom row the floor, 1 m above / below
    t = (32 - 0.5) / 32.0  # tangent of row 0 (90 deg FOV: f = 32 px)
    assert (label[0] == CEILING).all() and (label[-1] == FLOOR).all()
    assert np.isclose(depth[0, 31], 1.0 / t, atol=1e-4) and np.isclose(depth[-1, 31], 1.0 / t, atol=1e-4)
    # beyond range: along the 57 m diagonal nothing is within 10 m at eye level
    depth, label = render(toy_maze("open"), 10.5, 10.5, math.pi / 4, MAZE_FLIGHT_HEIGHT_M)
    assert depth[31, 31] == 10.0


# ----------------------------------------------------------------------------- generator
def test_generated_mazes_reproducible_connected_on_grid() -> None:
    cfg = MazeConfig()
    for world_id in range(8):
        plan = generate_maze(cfg, world_id)
        assert same(plan, generate_maze(cfg, world_id))
        walls = maze_walls(plan)
        assert walls.shape == (61, 61)
        assert components(~walls) == 1
        k = round(cfg.cell_m / plan.cell_m)
        fine = (plan.heights > 0).reshape(61, k, 61, k)
        assert (fine.all(axis=(1, 3)) == fine.any(axis=(1, 3))).all()
        inner = walls[2:-2, 2:-2]
        off_lattice = np.ones(57, bool)
        off_lattice[[6 * j - 2 for j in range(1, 10)]] = False  # inner coordinates 2..58; lines at 6, 12, ...
        assert not (inner[off_lattice][:, off_lattice]).any()  # walls only on lattice lines
        assert inner.any()  # some wall inside
        assert maze_free_cells(plan) == int((~walls).sum())
    assert not same(generate_maze(cfg, 0), generate_maze(cfg, 1))
    assert not np.array_equal(generate_maze(MazeConfig(seed=1), 0).heights, generate_maze(cfg, 0).heights)
    assert generate_maze(MazeConfig(walls=(0, 0)), 3).heights.sum() == toy_maze("open").heights.sum()


def test_maze_render_cell_and_ceiling() -> None:
    cfg = MazeConfig(render_cell_m=0.25, ceiling_m=3.0)
    plan = generate_maze(cfg, 2)
    assert plan.cell_m == 0.25 and plan.shape == (244, 244) and plan.ceiling_m == 3.0
    assert np.array_equal(maze_walls(plan), maze_walls(generate_maze(MazeConfig(), 2)))
    assert toy_maze("cross", cfg).shape == (244, 244)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"cell_m": 0.0}, "cell_m"),
        ({"render_cell_m": 0.3}, "render_cell_m"),
        ({"render_cell_m": 2.0}, "render_cell_m"),
        ({"ceiling_m": 0.5}, "ceiling_m"),
        ({"lattice_m": 7.5}, "lattice_m"),
        ({"lattice_m": 2.0}, "lattice_m"),
        ({"size_m": 62.0}, "size_m"),
        ({"walls": (3, 2)}, "walls"),
        ({"walls": (1.0, 2)}, "walls"),
        ({"wall_length_m": (3.0, 12.0)}, "wall_length_m"),
        ({"attach_prob": 1.5}, "attach_prob"),
        ({"seed": -1}, "seed"),
    ],
)
def test_maze_config_bad_input(kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=f"MazeConfig.{field}"):
        MazeConfig(**kwargs)


def test_generate_maze_bad_world_id() -> None:
    with pytest.raises(ValueError, match="world_id"):
        generate_maze(MazeConfig(), -1)
