"""Office floor plans (navrl.worlds.floorplan, floorplan_scenes) and their world source (FloorPlanWorlds)."""

from __future__ import annotations

import hashlib
import math
import pickle

import networkx as nx
import numpy as np
import pytest
from scipy import ndimage

from navrl.core.composed import ComposedEnv, Recipe, Spawner
from navrl.sensors.state import PoseSensor
from navrl.viz.floorplan_plot import plot_floorplan
from navrl.worlds.floorplan import (
    CEILING,
    DOOR,
    FILTERED_CLASSES,
    FLOOR,
    HEIGHT_GAP_M,
    OPEN_CAP,
    SEMANTIC_CLASSES,
    WALL,
    FloorPlan,
    class_index,
    clearance_ok,
    free_at_height,
    open_floor_distance,
    reachable_cells,
    stack_plans,
)
from navrl.worlds.floorplan_scenes import FAMILIES, SCENE_NAMES, FloorPlanConfig, generate_floorplan, scene
from navrl.worlds.sources import FloorPlanWorlds
from point_env import PointRobot

FLIGHT, RADIUS = 1.8, 0.3


@pytest.fixture(scope="module")
def plans() -> list[FloorPlan]:
    """Every named scene and 50 generated plans of each family."""
    generated = [generate_floorplan(FloorPlanConfig(family=f), k) for f in FAMILIES for k in range(50)]
    return [scene(n) for n in SCENE_NAMES] + generated


# ----------------------------------------------------------------------------- classes
def test_the_41_classes_are_unlabeled_then_nyudv2_40_and_the_filtered_four_are_among_them():
    assert len(SEMANTIC_CLASSES) == 41 and len(set(SEMANTIC_CLASSES)) == 41
    assert SEMANTIC_CLASSES[0] == "unlabeled" and SEMANTIC_CLASSES[40] == "otherprop"
    assert (WALL, FLOOR, DOOR, CEILING) == (1, 2, 8, 22)  # NYUDv2 40-class ids
    assert [class_index(c) for c in FILTERED_CLASSES] == [WALL, FLOOR, CEILING, DOOR]
    with pytest.raises(ValueError, match=r"unknown semantic class 'sofa bed'; the classes are unlabeled, wall"):
        class_index("sofa bed")


# ----------------------------------------------------------------------------- plan properties
def test_plans_are_sealed_and_labels_agree_with_heights(plans):
    for p in plans:
        h, lab = p.heights, p.labels
        for edge in (h[0], h[-1], h[:, 0], h[:, -1]):
            assert np.all(edge == p.ceiling_m), p.name
        np.testing.assert_array_equal(lab == FLOOR, h == 0, err_msg=p.name)
        assert np.all(lab[h == p.ceiling_m] != FLOOR) and lab.max() < len(SEMANTIC_CLASSES)
        assert np.all((h == 0) | (h >= 0.3)), p.name  # no sliver boxes
        assert not np.any((h >= HEIGHT_GAP_M[0]) & (h < HEIGHT_GAP_M[1])), p.name
        assert p.shape[0] % 8 == 0 and p.shape[1] % 8 == 0  # whole 0.4 m map cells


def test_furniture_stands_below_and_above_flight_height(plans):
    for p in plans:
        if p.name == "room-4-columns":
            continue
        furniture = (p.labels != WALL) & (p.labels != FLOOR) & (p.labels != DOOR)
        assert np.any(furniture & (p.heights < FLIGHT)), p.name
        if p.name in SCENE_NAMES:
            assert np.any((p.heights > FLIGHT) & (p.heights < p.ceiling_m)), p.name
    cols = scene("room-4-columns")
    _, count = ndimage.label(cols.labels == class_index("otherstructure"))
    assert count == 4 and np.all(cols.heights[cols.labels == class_index("otherstructure")] == cols.ceiling_m)


def test_free_space_at_flight_height_is_one_region_and_every_room_joins_it_through_doors(plans):
    for p in plans:
        free = free_at_height(p, FLIGHT)
        _, count = ndimage.label(free)
        assert count == 1, p.name
        g = nx.Graph()
        g.add_nodes_from(range(len(p.rooms)))
        g.add_edges_from(p.door_rooms.tolist())
        assert nx.is_connected(g), p.name
        for x0, y0, x1, y1 in np.round(p.rooms / p.cell_m).astype(int):
            assert free[y0:y1, x0:x1].any(), p.name


def _run_through(free: np.ndarray, iy: int, ix: int, along_x: bool) -> int:
    """Length of the run of free cells through (ix, iy) along x or y."""
    line = free[iy] if along_x else free[:, ix]
    i = ix if along_x else iy
    lo, hi = i, i
    while lo > 0 and line[lo - 1]:
        lo -= 1
    while hi < len(line) - 1 and line[hi + 1]:
        hi += 1
    return hi - lo + 1


def test_every_doorway_is_at_least_0_8_m_wide_and_framed_by_door_cells(plans):
    for p in plans:
        bare = p.heights == 0
        for (x0, y0, x1, y1), (a, b) in zip(np.round(p.doors / p.cell_m).astype(int), p.door_rooms, strict=True):
            along_x = x1 - x0 > y1 - y0
            if min(x1 - x0, y1 - y0) > 2:
                continue  # an opening between two rectangles of one space (an L corridor)
            assert bare[y0:y1, x0:x1].all(), p.name
            for k in range(y0, y1) if along_x else range(x0, x1):
                iy, ix = (k, (x0 + x1) // 2) if along_x else ((y0 + y1) // 2, k)
                run = _run_through(bare, iy, ix, along_x)
                assert run * p.cell_m >= 0.8 - 1e-9, (p.name, a, b, run)
            frame = p.labels[y0:y1, x0 - 1] if along_x else p.labels[y0 - 1, x0:x1]
            assert np.all(frame == DOOR), p.name


def test_a_disc_0_8_m_wide_reaches_every_room(plans):
    """Doorways and corridors are >= 0.8 m where narrowest: the largest region of cells whose centre is
    >= 0.4 m from every obstacle at flight height (up to half a render cell) enters every room."""
    for p in plans:
        free = np.pad(free_at_height(p, FLIGHT), 1)
        wide = ndimage.distance_transform_edt(free)[1:-1, 1:-1] * p.cell_m >= 0.4 - 1e-9
        comp, _ = ndimage.label(wide)
        main = comp == 1 + np.argmax(np.bincount(comp.ravel())[1:])
        for x0, y0, x1, y1 in np.round(p.rooms / p.cell_m).astype(int):
            assert main[y0:y1, x0:x1].any(), p.name


def test_ground_truth_covers_every_room_and_only_free_map_cells(plans):
    for p in plans[:40]:
        truth = reachable_cells(p)
        assert truth.shape == (p.shape[0] // 8, p.shape[1] // 8)
        lower = (p.heights < FLIGHT - 0.2).reshape(truth.shape[0], 8, truth.shape[1], 8).all(axis=(1, 3))
        assert np.all(lower[truth])
        for x0, y0, x1, y1 in p.rooms:
            cells = truth[math.ceil(y0 / 0.4) : math.floor(y1 / 0.4), math.ceil(x0 / 0.4) : math.floor(x1 / 0.4)]
            assert cells.any(), p.name
        np.testing.assert_array_equal(reachable_cells(p, height_tol_m=0.4), truth)  # HEIGHT_GAP_M at work


# ----------------------------------------------------------------------------- determinism
def test_a_world_id_names_one_plan_and_other_ids_or_seeds_others():
    cfg = FloorPlanConfig(family="hall-rooms", seed=3)
    a, b = generate_floorplan(cfg, 7), generate_floorplan(cfg, 7)
    np.testing.assert_array_equal(a.heights, b.heights)
    np.testing.assert_array_equal(a.labels, b.labels)
    np.testing.assert_array_equal(a.rooms, b.rooms)
    for other in (generate_floorplan(cfg, 8), generate_floorplan(FloorPlanConfig(family="hall-rooms", seed=4), 7)):
        assert other.shape != a.shape or not np.array_equal(other.heights, a.heights)


SCENE_SHA256 = {
    "A": "504386226ca12408",
    "A-small": "cadc4bce0ed9484c",
    "B": "8e07ca9cd19c2ee1",
    "C": "5b19a2dfb2ebbd33",
    "C-big": "6df66c86943430f2",
    "D": "c9cfc3bfa8f2ce6d",
    "room-4-columns": "2bd39a10af1a6eae",
}


def _digest(p: FloorPlan) -> str:
    return hashlib.sha256(p.heights.tobytes() + p.labels.tobytes() + str(p.shape).encode()).hexdigest()[:16]


def test_named_scenes_are_the_pinned_ones():
    """The test sets' start poses lie in these scenes: a change to them must be deliberate (update the pins)."""
    got = {n: _digest(scene(n)) for n in SCENE_NAMES}
    assert got == SCENE_SHA256, got
    with pytest.raises(ValueError, match=r"unknown scene 'E'; the scenes are A, A-small, B, C, C-big, D"):
        scene("E")


# ----------------------------------------------------------------------------- ground truth vs brute force
def _random_plan(rng: np.random.Generator, ny: int = 64, nx: int = 80) -> FloorPlan:
    h = np.zeros((ny, nx), np.float32)
    for _ in range(int(rng.integers(4, 12))):
        x0, y0 = int(rng.integers(0, nx - 2)), int(rng.integers(0, ny - 2))
        w, d = int(rng.integers(1, 16)), int(rng.integers(1, 16))
        h[y0 : y0 + d, x0 : x0 + w] = rng.choice([0.5, 1.0, 1.65, 1.9, 2.5, 3.0])
    labels = np.where(h == 0, FLOOR, np.where(h == 3.0, WALL, class_index("cabinet"))).astype(np.uint8)
    return FloorPlan("random", h, labels)


def _clear_reference(p: FloorPlan, px: np.ndarray, py: np.ndarray, r: float, z: float) -> np.ndarray:
    """Brute force: the point (px, py) [cells] is clear unless a cell >= z, or outside, is closer than r [cells]."""
    pad = math.ceil(r) + 12  # the test points lie up to 8 cells outside the plan
    blocked = np.pad(p.heights >= z, pad, constant_values=True)
    by, bx = np.nonzero(blocked)
    by, bx = by - pad, bx - pad
    out = np.empty(len(px), bool)
    for k, (x, y) in enumerate(zip(px, py, strict=True)):
        dx = np.maximum(np.maximum(bx - x, 0.0), x - (bx + 1))
        dy = np.maximum(np.maximum(by - y, 0.0), y - (by + 1))
        out[k] = not np.any(dx * dx + dy * dy < r * r)
    return out


def _reachable_reference(p: FloorPlan, start: tuple[float, float] | None, tol: float) -> np.ndarray:
    ny, nx_ = p.shape
    iy, ix = np.mgrid[0:ny, 0:nx_]
    centres = _clear_reference(p, ix.ravel() + 0.5, iy.ravel() + 0.5, RADIUS / p.cell_m, FLIGHT).reshape(ny, nx_)
    comp, _ = ndimage.label(centres)
    if start is None:
        reach = comp == 1 + np.argmax(np.bincount(comp.ravel())[1:])
    else:
        reach = comp == comp[int(start[1] / p.cell_m), int(start[0] / p.cell_m)]
    k = 8
    free = np.zeros((ny // k, nx_ // k), bool)
    seeds = np.zeros_like(free)
    for my in range(ny // k):
        for mx in range(nx_ // k):
            block = (slice(my * k, (my + 1) * k), slice(mx * k, (mx + 1) * k))
            free[my, mx] = np.all(p.heights[block] < FLIGHT - tol)
            seeds[my, mx] = free[my, mx] and reach[block].any()
    cells, _ = ndimage.label(free)
    return np.isin(cells, [c for c in np.unique(cells[seeds]) if c > 0])


@pytest.mark.parametrize("seed", range(6))
def test_reachable_cells_equal_a_brute_force_reference(seed):
    rng = np.random.default_rng(seed)
    p = _random_plan(rng)
    for tol in (0.0, 0.2):
        np.testing.assert_array_equal(reachable_cells(p, height_tol_m=tol), _reachable_reference(p, None, tol))
    ny, nx_ = p.shape
    iy, ix = np.mgrid[0:ny, 0:nx_]
    clear = _clear_reference(p, ix.ravel() + 0.5, iy.ravel() + 0.5, RADIUS / p.cell_m, FLIGHT).reshape(ny, nx_)
    comp, _ = ndimage.label(clear)
    sy, sx = np.argwhere(comp == 1 + np.argmin(np.bincount(comp.ravel())[1:]))[0]  # start in the smallest region
    start = ((sx + 0.5) * p.cell_m, (sy + 0.5) * p.cell_m)
    np.testing.assert_array_equal(reachable_cells(p, start_xy=start), _reachable_reference(p, start, 0.2))


@pytest.mark.parametrize("seed", range(4))
def test_clearance_matches_a_brute_force_disc_test(seed):
    rng = np.random.default_rng(100 + seed)
    p = _random_plan(rng)
    x, y = rng.uniform(-0.4, 4.4, 400), rng.uniform(-0.4, 3.6, 400)
    for r, z in ((0.3, FLIGHT), (0.12, 0.9)):
        got = clearance_ok(p, x, y, r, z)
        np.testing.assert_array_equal(got, _clear_reference(p, x / p.cell_m, y / p.cell_m, r / p.cell_m, z))
        assert 0 < got.sum() < len(x)


def test_ground_truth_and_clearance_reject_bad_input():
    p = scene("room-4-columns")
    with pytest.raises(ValueError, match=r"cell_m must be a whole number of 0.05 m render cells"):
        reachable_cells(p, cell_m=0.45)
    with pytest.raises(ValueError, match=r"flight_height_m must be in \(0, 3\)"):
        reachable_cells(p, flight_height_m=3.5)
    with pytest.raises(ValueError, match=r"start_xy \(2.2, 2.2\) is not a clear drone position"):
        reachable_cells(p, start_xy=(2.2, 2.2))  # inside a column
    with pytest.raises(ValueError, match=r"radius_m must be in \(0, 10\]"):
        clearance_ok(p, [1.0], [1.0], 0.0, FLIGHT)
    with pytest.raises(ValueError, match=r"labels must be a uint8 array"):
        FloorPlan("bad", p.heights, p.labels.astype(np.int32))
    with pytest.raises(ValueError, match=r"heights must lie in \[0, ceiling_m"):
        FloorPlan("bad", p.heights + 1.0, p.labels)


def test_stack_pads_plans_with_walls():
    a, b = scene("A"), scene("room-4-columns")
    st = stack_plans([a, b])
    assert st.heights.shape == (2, *a.shape) and st.origin_m == (0.0, 0.0) and st.cell_m == 0.05
    ny, nx = b.shape
    np.testing.assert_array_equal(st.heights[1, :ny, :nx], b.heights)
    assert np.all(st.heights[1, ny:] == 3.0) and np.all(st.labels[1, :, nx:] == WALL)


# ----------------------------------------------------------------------------- config
@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"family": "maze"},
            r"FloorPlanConfig.family must be one of 'corridor-rooms', 'hall-rooms', 'mixed'; got 'maze'",
        ),
        ({"rooms": (0, 3)}, r"FloorPlanConfig.rooms must be a pair of integers"),
        ({"rooms": (3, 2)}, r"FloorPlanConfig.rooms must be a pair of integers"),
        ({"room_size_m": (1.0, 3.0)}, r"FloorPlanConfig.room_size_m must be a pair"),
        ({"room_size_m": (3.0, 3.1)}, r"FloorPlanConfig.room_size_m holds no size of whole 0.4 m units"),
        ({"hall_size_m": (50.0, 60.0)}, r"FloorPlanConfig.hall_size_m must be a pair"),
        ({"corridor_width_m": (0.5, 1.0)}, r"FloorPlanConfig.corridor_width_m must be a pair"),
        ({"corridor_width_m": (0.8, 1.0)}, r"FloorPlanConfig.corridor_width_m holds no size"),
        ({"door_width_m": (0.6, 1.0)}, r"FloorPlanConfig.door_width_m must be a pair"),
        ({"door_width_m": (0.8, 2.4)}, r"FloorPlanConfig.door_width_m must leave 0.4 m of wall"),
        ({"furniture_density": 0.9}, r"FloorPlanConfig.furniture_density must be in \[0, 0.5\]; got 0.9"),
        ({"furniture_density": math.nan}, r"FloorPlanConfig.furniture_density must be in"),
        ({"tall_share": 1.5}, r"FloorPlanConfig.tall_share must be in \[0, 1\]; got 1.5"),
        ({"max_size_m": 3.0}, r"FloorPlanConfig.max_size_m must be in \[4, 100\]; got 3.0"),
        ({"max_size_m": 5.0}, r"FloorPlanConfig.max_size_m is smaller than the config's smallest plan; got 5.0"),
        ({"seed": -1}, r"FloorPlanConfig.seed must be an integer >= 0; got -1"),
        ({"family": "hall-rooms", "rooms": (1, 12), "room_size_m": (6.0, 8.0)}, r"FloorPlanConfig.rooms max must fit"),
    ],
)
def test_bad_config_values_raise_naming_the_field(changes, message):
    with pytest.raises(ValueError, match=message):
        FloorPlanConfig(**changes)


def test_generated_plans_fit_their_size_and_hold_the_rooms_asked_for():
    for family in FAMILIES:
        cfg = FloorPlanConfig(family=family, rooms=(3, 4), max_size_m=20.0)
        for k in range(20):
            p = generate_floorplan(cfg, k)
            assert max(p.bounds_m[2], p.bounds_m[3]) <= 20.0 + 1e-9
            assert 3 <= p.room_kinds.count("room") <= 4, (p.name, p.room_kinds)
    with pytest.raises(ValueError, match=r"world_id must be an integer >= 0; got -1"):
        generate_floorplan(FloorPlanConfig(), -1)


def test_the_mixed_family_alternates_the_two_by_world_id():
    mixed = FloorPlanConfig(family="mixed", seed=5)
    for k in range(6):
        own = generate_floorplan(FloorPlanConfig(family=FAMILIES[k % 2], seed=5), k)
        plan = generate_floorplan(mixed, k)
        assert plan.name == own.name and plan.name.startswith(FAMILIES[k % 2])
        np.testing.assert_array_equal(plan.heights, own.heights)
        np.testing.assert_array_equal(plan.labels, own.labels)
    with pytest.raises(ValueError, match="family"):
        FloorPlanConfig(family="maze")


# ----------------------------------------------------------------------------- FloorPlanWorlds
class RoomCentreSpawner(Spawner):
    """Starts every row at the centre of its plan's first room, or at the reset option ``start``."""

    def place(self, env, rows, opts):
        for i in rows.tolist():
            x0, y0, x1, y1 = env.worlds.plan(env, i).rooms[0]
            env.pose[i] = opts["start"][i] if "start" in opts else (0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0)


def _env(worlds: FloorPlanWorlds, n: int) -> ComposedEnv:
    recipe = Recipe(worlds, PointRobot(), [PoseSensor()], [], [], RoomCentreSpawner())
    return ComposedEnv(n, {}, recipe, max_episode_steps=10)


CFG = FloorPlanConfig(family="corridor-rooms", max_size_m=16.0, seed=5)


def test_world_source_honours_the_world_option_and_pads_every_plan_to_the_bounds():
    worlds = FloorPlanWorlds(("A", "D"), CFG, procedural_worlds=3)
    env = _env(worlds, 4)
    env.reset(seed=0, options={"world": [0, 1, 3, 9]})
    assert [worlds.world_id(env, i) for i in range(4)] == [0, 1, 3, 9]
    assert worlds.bounds_m == (0.0, 0.0, 16.0, 16.0) and worlds.stack.heights.shape[1:] == (320, 320)
    for row, plan in (
        (0, scene("A")),
        (1, scene("D")),
        (2, generate_floorplan(CFG, 1)),
        (3, generate_floorplan(CFG, 7)),
    ):
        got = worlds.stack.heights[env.world[row]]
        ny, nx = plan.shape
        np.testing.assert_array_equal(got[:ny, :nx], plan.heights)
        assert np.all(got[ny:] == 3.0) and np.all(got[:, nx:] == 3.0)
        truth = worlds.reachable(row)
        assert truth.shape == (40, 40) and not truth[ny // 8 :].any() and not truth[:, nx // 8 :].any()
        np.testing.assert_array_equal(truth[: ny // 8, : nx // 8], reachable_cells(plan))
        np.testing.assert_array_equal(worlds.plan(env, row).rooms, plan.rooms)
    env.reset(seed=1)
    assert {worlds.world_id(env, i) for i in range(4)} <= set(range(5))
    info = env.planner_info()
    assert info["world_id"].tolist() == [worlds.world_id(env, i) for i in range(4)]
    assert info["heights"].shape[0] == len(worlds.stack.heights) and info["flight_height_m"] == FLIGHT


def test_world_draws_follow_the_per_row_seed_rule():
    worlds = FloorPlanWorlds(("A", "A-small", "B", "C", "D"), CFG, procedural_worlds=20)
    env = _env(worlds, 6)
    env.reset(seed=11)
    ids = [worlds.world_id(env, i) for i in range(6)]
    assert len(set(ids)) > 1
    for i in (0, 4):
        single = FloorPlanWorlds(("A", "A-small", "B", "C", "D"), CFG, procedural_worlds=20)
        one = _env(single, 1)
        one.reset(seed=11 + i)
        assert single.world_id(one, 0) == ids[i]


def test_collides_is_the_disc_test_at_flight_height():
    worlds = FloorPlanWorlds(("A", "room-4-columns"), CFG, procedural_worlds=2)
    env = _env(worlds, 3)
    env.reset(seed=0, options={"world": [0, 1, 2]})
    rng = np.random.default_rng(0)
    for _ in range(5):
        x, y = rng.uniform(-0.5, 16.5, 3), rng.uniform(-0.5, 16.5, 3)
        got = worlds.collides(env, x, y)
        for row in range(3):
            p = worlds.plan(env, row)
            ref = ~_clear_reference(p, x[row : row + 1] / 0.05, y[row : row + 1] / 0.05, RADIUS / 0.05, FLIGHT)
            assert got[row] == ref[0]
    env.reset(options={"world": 1})  # room-4-columns: a 0.6 m column centred at (2.2, 2.2)
    at = np.array([[4.2, 4.2], [2.2, 1.65], [2.2, 1.55]])  # room centre; 0.25 m and 0.35 m from the column
    assert worlds.collides(env, at[:, 0], at[:, 1]).tolist() == [False, True, False]


def test_procedural_slots_are_reused_least_recently_used_first_but_never_under_a_robot():
    worlds = FloorPlanWorlds((), CFG, procedural_worlds=10, pool_size=2)
    env = _env(worlds, 2)
    env.reset(seed=0, options={"world": [0, 1]})
    slot_of_1 = int(env.world[1])
    worlds.acquire(env, np.array([0]), {"world": np.array([2, 0])})  # row 1 still flies in world 1
    assert worlds.world_id(env, 0) == 2 and worlds.world_id(env, 1) == 1 and int(env.world[1]) == slot_of_1
    ny, nx = generate_floorplan(CFG, 1).shape
    np.testing.assert_array_equal(worlds.stack.heights[slot_of_1, :ny, :nx], generate_floorplan(CFG, 1).heights)
    assert len(worlds.stack.heights) == 2
    crowded = _env(FloorPlanWorlds((), CFG, procedural_worlds=10, pool_size=2), 3)
    with pytest.raises(RuntimeError, match=r"pool_size \(2\) is too small"):
        crowded.reset(seed=0, options={"world": [0, 1, 2]})


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"scenes": ("Z",)}, r"unknown scene 'Z'"),
        ({"procedural_worlds": -1}, r"FloorPlanWorlds.procedural_worlds must be an integer >= 0; got -1"),
        ({"procedural_worlds": 3}, r"FloorPlanWorlds.procedural_worlds needs a procedural config"),
        ({"pool_size": 0}, r"FloorPlanWorlds.pool_size must be an integer >= 1; got 0"),
        ({"scenes": ()}, r"FloorPlanWorlds serves no world"),
        ({"flight_height_m": 0.0}, r"FloorPlanWorlds.flight_height_m must be in \(0, 3\); got 0.0"),
        ({"radius_m": -1.0}, r"FloorPlanWorlds.radius_m must be in \(0, 2\]; got -1.0"),
        ({"height_tol_m": 1.5}, r"FloorPlanWorlds.height_tol_m must be in \[0, 1.5\); got 1.5"),
        ({"map_cell_m": 0.45}, r"FloorPlanWorlds.map_cell_m must be a whole number"),
    ],
)
def test_world_source_rejects_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FloorPlanWorlds(**kwargs)


def test_the_world_source_survives_a_pickle_round_trip():
    env = _env(FloorPlanWorlds(("A",), CFG, procedural_worlds=4), 3)
    env.reset(seed=2)
    copy = pickle.loads(pickle.dumps(env))
    x, y = np.array([1.0, 5.0, 7.5]), np.array([6.0, 6.1, 3.0])
    np.testing.assert_array_equal(copy.worlds.collides(copy, x, y), env.worlds.collides(env, x, y))
    np.testing.assert_array_equal(copy.worlds.reachable(2), env.worlds.reachable(2))
    copy.reset(seed=3, options={"world": [1, 2, 3]})  # the copy's worlds follow the copy's rows
    assert [copy.worlds.world_id(copy, i) for i in range(3)] == [1, 2, 3]
    assert copy.worlds.reachable(0).sum() == reachable_cells(generate_floorplan(CFG, 0)).sum()


def test_a_world_id_beyond_the_scenes_needs_a_procedural_config():
    env = _env(FloorPlanWorlds(("A",)), 1)
    with pytest.raises(ValueError, match=r"reset option 'world': id 1 names no world; FloorPlanWorlds serves ids 0..0"):
        env.reset(seed=0, options={"world": 1})


# ----------------------------------------------------------------------------- figure
def test_plot_writes_a_png(tmp_path):
    p = scene("C")
    fig = plot_floorplan(p, reachable=reachable_cells(p), path=tmp_path / "c.png")
    assert (tmp_path / "c.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert fig.axes[0].get_title() == "C"


def test_open_floor_distance_is_the_chebyshev_distance_to_anything_but_floor():
    rng = np.random.default_rng(3)
    for _ in range(10):
        heights = np.where(rng.random((17, 23)) < 0.05, rng.uniform(0.1, 3.0, (17, 23)), 0.0).astype(np.float32)
        got = open_floor_distance(heights)
        ny, nx = heights.shape
        ys, xs = np.nonzero(heights)
        for iy in range(ny):
            for ix in range(nx):
                expect = 0
                if heights[iy, ix] == 0:
                    expect = min(iy + 1, ix + 1, ny - iy, nx - ix)  # outside the grid is not floor
                    if len(ys):
                        expect = min(expect, int(np.maximum(abs(ys - iy), abs(xs - ix)).min()))
                assert got[iy, ix] == expect
    assert open_floor_distance(np.zeros((600, 600), np.float32)).max() == OPEN_CAP
    with pytest.raises(ValueError, match="2D height grid"):
        open_floor_distance(np.zeros(3))
