"""Frontier detection, clustering and BFS (navrl.mapping.frontiers); FrontierExplorer and RandomExplorer."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from scipy import ndimage

from navrl.mapping.frontiers import (
    any_reachable_frontier,
    frontier_cells,
    frontier_clusters,
    nearest_reachable_frontier,
)
from navrl.planners.frontier import (
    FrontierExplorer,
    FrontierExplorerConfig,
    RandomExplorer,
    RandomExplorerConfig,
)
from navrl.robots.kinematic_drone import KinematicDroneConfig, drone_step

CELL = 0.4


def random_grid(rng: np.random.Generator, shape: tuple[int, int], p: tuple[float, ...] = (0.3, 0.4, 0.2, 0.1)):
    return rng.choice(4, size=shape, p=p).astype(np.uint8)


def frontier_reference(grid: np.ndarray, connectivity: int = 4) -> np.ndarray:
    """Traversable (1 or 3) with an unknown neighbour, by padding and shifting (outside is not unknown)."""
    unknown = np.pad(grid == 0, 1, constant_values=False)
    h, w = grid.shape
    offsets = [(0, 1), (0, -1), (1, 0), (-1, 0)]
    if connectivity == 8:
        offsets += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    near = np.zeros(grid.shape, bool)
    for dy, dx in offsets:
        near |= unknown[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]
    return ((grid == 1) | (grid == 3)) & near


# ----------------------------------------------------------------------------- frontier cells and clusters
@pytest.mark.parametrize("connectivity", [4, 8])
def test_frontier_cells_equal_numpy_reference(connectivity):
    rng = np.random.default_rng(1)
    for _ in range(60):
        grid = random_grid(rng, (int(rng.integers(1, 25)), int(rng.integers(1, 25))))
        np.testing.assert_array_equal(frontier_cells(grid, connectivity), frontier_reference(grid, connectivity))
    batch = np.stack([random_grid(rng, (9, 13)) for _ in range(4)])
    np.testing.assert_array_equal(
        frontier_cells(batch, connectivity), np.stack([frontier_reference(g, connectivity) for g in batch])
    )


def test_frontier_cells_hand_made():
    grid = np.array(
        [
            [0, 0, 0, 0],
            [0, 1, 1, 2],
            [2, 3, 1, 1],
            [1, 1, 2, 1],
        ],
        np.uint8,
    )
    four = np.array([[0, 0, 0, 0], [0, 1, 1, 0], [0, 0, 0, 0], [0, 0, 0, 0]], bool)
    eight = four.copy()
    eight[2, 1] = True  # (ix 1, iy 2) touches unknown (0, 1) only diagonally
    np.testing.assert_array_equal(frontier_cells(grid), four)
    np.testing.assert_array_equal(frontier_cells(grid, connectivity=8), eight)


def test_frontier_clusters_equal_scipy_label():
    rng = np.random.default_rng(2)
    structure = np.ones((3, 3), int)
    for _ in range(80):
        grid = random_grid(rng, (int(rng.integers(1, 40)), int(rng.integers(1, 40))))
        labels, count = frontier_clusters(grid)
        ref, ref_count = ndimage.label(frontier_cells(grid), structure=structure)
        assert count == ref_count
        np.testing.assert_array_equal(labels, ref)
        assert labels.dtype == np.int32


def test_frontier_clusters_min_size_drops_small_clusters():
    rng = np.random.default_rng(3)
    for _ in range(40):
        grid = random_grid(rng, (30, 30))
        min_size = int(rng.integers(2, 6))
        labels, count = frontier_clusters(grid, min_size=min_size)
        ref, ref_count = ndimage.label(frontier_cells(grid), structure=np.ones((3, 3), int))
        sizes = np.bincount(ref.ravel(), minlength=ref_count + 1)
        keep = [k for k in range(1, ref_count + 1) if sizes[k] >= min_size]
        expected = np.zeros_like(ref)
        for new, old in enumerate(keep, start=1):
            expected[ref == old] = new
        assert count == len(keep)
        np.testing.assert_array_equal(labels, expected)


# ----------------------------------------------------------------------------- BFS to the nearest frontier
def passable_reference(grid: np.ndarray, radius_cells: float) -> np.ndarray:
    traversable = (grid == 1) | (grid == 3)
    ok = traversable.copy()
    for iy, ix in np.argwhere(grid == 2):
        yy, xx = np.mgrid[0 : grid.shape[0], 0 : grid.shape[1]]
        ok &= (yy - iy) ** 2 + (xx - ix) ** 2 > radius_cells**2
    return ok


def free_cell_graph(grid: np.ndarray, start: tuple[int, int], radius_cells: float) -> nx.Graph:
    """Passable cells (plus the start), 8-connected, a diagonal edge only where both cells beside it pass."""
    ok = passable_reference(grid, radius_cells)
    h, w = grid.shape
    nodes = {(int(ix), int(iy)) for iy, ix in np.argwhere(ok)} | {start}

    def passes(ix, iy):
        return 0 <= ix < w and 0 <= iy < h and ok[iy, ix]

    g = nx.Graph()
    g.add_nodes_from(nodes)
    for ix, iy in nodes:
        for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
            jx, jy = ix + dx, iy + dy
            if (
                (jx, jy) not in nodes
                or not (passes(jx, jy) or (jx, jy) == start)
                or not (passes(ix, iy) or (ix, iy) == start)
            ):
                continue
            if dx and dy and not (passes(ix + dx, iy) and passes(ix, iy + dy)):
                continue
            g.add_edge((ix, iy), (jx, jy))
    return g


@pytest.mark.parametrize("radius_cells", [0.0, 1.0, 1.5])
def test_bfs_path_is_shortest_and_stays_on_passable_cells(radius_cells):
    rng = np.random.default_rng(4)
    found = 0
    for _ in range(60):
        grid = random_grid(rng, (int(rng.integers(4, 30)), int(rng.integers(4, 30))), p=(0.15, 0.6, 0.15, 0.1))
        h, w = grid.shape
        start = (int(rng.integers(w)), int(rng.integers(h)))
        result = nearest_reachable_frontier(grid, start, radius_cells)
        graph = free_cell_graph(grid, start, radius_cells)
        dist = nx.single_source_shortest_path_length(graph, start)
        front = frontier_cells(grid)
        reachable = [d for (ix, iy), d in dist.items() if front[iy, ix]]
        if not reachable:
            assert result is None
            continue
        found += 1
        assert result is not None
        goal, path = result
        assert front[goal[1], goal[0]]
        assert len(path) - 1 == min(reachable) == dist[goal]
        assert tuple(path[0]) == start and tuple(path[-1]) == goal
        ok = passable_reference(grid, radius_cells)
        for (ax, ay), (bx, by) in itertools.pairwise(path):
            assert max(abs(bx - ax), abs(by - ay)) == 1
            assert ok[by, bx], "the path enters an impassable cell"
            if ax != bx and ay != by:
                assert ok[ay, bx] and ok[by, ax], "the path cuts a corner"
        assert all(grid[iy, ix] in (1, 3) for ix, iy in path[1:]), "the path crosses unknown or obstacle cells"
    assert found > 20


def test_bfs_hand_made_corridor():
    # 0 unknown, 1 traversable, 2 obstacle; the nearest frontier is through the gap, not across the wall
    grid = np.array(
        [
            [2, 2, 2, 2, 2, 2],
            [2, 1, 1, 1, 1, 0],
            [2, 1, 2, 2, 2, 2],
            [2, 1, 1, 1, 1, 2],
        ],
        np.uint8,
    )
    goal, path = nearest_reachable_frontier(grid, (4, 3))
    assert goal == (4, 1)
    # no diagonal past the wall cell (2, 2): the only shortest path goes round by (1, 3) and (1, 1)
    assert path.tolist() == [[4, 3], [3, 3], [2, 3], [1, 3], [1, 2], [1, 1], [2, 1], [3, 1], [4, 1]]
    assert nearest_reachable_frontier(grid, (4, 3), ignored=(np.arange(24).reshape(4, 6) == 10)) is None
    assert nearest_reachable_frontier(np.ones((3, 3), np.uint8), (1, 1)) is None  # nothing unknown
    # the start is its own goal when it is a frontier
    goal, path = nearest_reachable_frontier(np.array([[1, 0]], np.uint8), (0, 0))
    assert goal == (0, 0) and path.tolist() == [[0, 0]]


def test_bfs_min_cluster_size_skips_small_clusters():
    grid = np.ones((7, 9), np.uint8)
    grid[3, 1] = 0  # one unknown cell near the start: a cluster of 4 frontier cells
    grid[:, 8] = 0  # the unknown right edge: a cluster of 7 cells
    near, _ = nearest_reachable_frontier(grid, (1, 1))
    assert abs(near[0] - 1) + abs(near[1] - 3) == 1
    far, _ = nearest_reachable_frontier(grid, (1, 1), min_cluster_size=5)
    assert far[0] == 7


def test_any_reachable_frontier_equals_row_by_row_search():
    rng = np.random.default_rng(5)
    grids = np.stack([random_grid(rng, (12, 15), p=(0.1, 0.5, 0.3, 0.1)) for _ in range(40)])
    grids[::3][grids[::3] == 0] = 1  # every third map fully known: no frontier at all
    grids[1::3, 5, :] = 2  # a wall across: the start may be cut off from the unknown
    grids[1::3, 6:, :][grids[1::3, 6:, :] == 0] = 1
    cells = np.stack([rng.integers(0, 15, 40), rng.integers(0, 12, 40)], axis=1)
    for radius in (0.0, 1.0):
        expected = [
            nearest_reachable_frontier(g, tuple(c), radius) is not None for g, c in zip(grids, cells, strict=True)
        ]
        got = any_reachable_frontier(grids, cells, radius)
        np.testing.assert_array_equal(got, expected)
        assert 0 < got.sum() < len(got)
    with pytest.raises(ValueError, match="start_cells must be integers"):
        any_reachable_frontier(grids, cells[:3])


# ----------------------------------------------------------------------------- exploration in a 3-room world
def three_rooms() -> np.ndarray:
    """Obstacle cells (24, 36) of a 14.4 m x 9.6 m plan on the 0.4 m grid: a corridor along the bottom,
    three rooms above it with two-cell doorways, a column in the first room."""
    obs = np.zeros((24, 36), bool)
    obs[0, :] = obs[-1, :] = obs[:, 0] = obs[:, -1] = True
    obs[5, :] = True
    obs[6:, 12] = obs[6:, 24] = True
    for x0 in (5, 17, 29):
        obs[5, x0 : x0 + 2] = False
    obs[14:17, 6:8] = True
    return obs


def reveal(grid: np.ndarray, obstacles: np.ndarray, x: float, y: float, yaw: float, fov: float) -> None:
    """Fake map update: 64 rays over ``fov`` to 2 m, in 0.05 m steps; free cells become 1 up to the first
    obstacle cell, which becomes 2 (obstacles are never cleared)."""
    angles = yaw + np.linspace(-fov / 2, fov / 2, 64)
    t = np.arange(0.0, 2.0, 0.05)
    ix = np.floor((x + np.cos(angles)[:, None] * t) / CELL).astype(int)
    iy = np.floor((y + np.sin(angles)[:, None] * t) / CELL).astype(int)
    h, w = obstacles.shape
    inside = (ix >= 0) & (iy >= 0) & (ix < w) & (iy < h)
    hit = np.zeros(ix.shape, bool)
    hit[inside] = obstacles[iy[inside], ix[inside]]
    hit |= ~inside
    first = np.where(hit.any(axis=1), hit.argmax(axis=1), t.size)
    for r in range(len(angles)):
        f = first[r]
        grid[iy[r, :f], ix[r, :f]] = np.maximum(grid[iy[r, :f], ix[r, :f]], 1)
        if f < t.size and inside[r, f]:
            grid[iy[r, f], ix[r, f]] = 2


STARTS = [(2.0, 1.0, 0.0), (13.0, 1.4, 1.0), (3.0, 5.0, -1.5), (10.2, 7.0, 3.0)]


def explore(starts, fov, actions, steps=1500, config=None, new_at=()):
    obstacles = three_rooms()
    vehicle = KinematicDroneConfig(actions=actions)
    n = len(starts)
    grid = np.zeros((n, *obstacles.shape), np.uint8)
    pose = np.array(starts, float)
    planner = FrontierExplorer(config)
    entered = np.zeros(n, bool)
    done_pose = {}
    for t in range(steps):
        for k in range(n):
            reveal(grid[k], obstacles, *pose[k], fov)
        info = {
            "map_grid": grid,
            "map_cell_m": CELL,
            "map_origin_m": (0.0, 0.0),
            "pose": pose,
            "vehicle": vehicle,
            "new_episode": np.full(n, t == 0 or t in new_at),
        }
        actions_t = planner.act(None, info)
        assert actions_t.shape == (n,) and actions_t.dtype == np.int64
        pose = drone_step(pose, vehicle.primitives[actions_t], vehicle)
        cells = np.floor(pose[:, :2] / CELL).astype(int)
        entered |= obstacles[cells[:, 1], cells[:, 0]]
        for k in np.flatnonzero(planner.done):
            done_pose.setdefault(k, pose[k, :2].copy())
            np.testing.assert_allclose(pose[k, :2], done_pose[k])  # hovering: done rows stay put
        if planner.done.all():
            break
    coverage = np.array([(g[~obstacles] > 0).mean() for g in grid])
    return coverage, entered, planner, t + 1


@pytest.mark.parametrize(("fov_deg", "actions"), [(360.0, "A2"), (60.0, "A2"), (60.0, "A1")])
def test_frontier_explorer_reveals_three_room_plan(fov_deg, actions):
    coverage, entered, planner, steps = explore(STARTS, math.radians(fov_deg), actions)
    assert (coverage > 0.95).all(), coverage
    assert not entered.any(), "a drone entered an obstacle cell"
    assert planner.done.all(), f"not done after {steps} steps"


def test_frontier_explorer_rows_are_independent():
    fov = math.radians(60)
    together, _, _, _ = explore(STARTS[:2], fov, "A2", steps=150)
    alone = [explore([s], fov, "A2", steps=150)[0][0] for s in STARTS[:2]]
    np.testing.assert_array_equal(together, alone)


def test_frontier_explorer_new_episode_clears_done():
    _, _, planner, _ = explore(STARTS[:1], math.radians(360), "A2", steps=1500)
    assert planner.done.all()
    vehicle = KinematicDroneConfig(actions="A2")
    grid = np.zeros((1, 24, 36), np.uint8)
    grid[0, 1, 1:3] = 1  # a fresh map: two traversable cells, both frontiers
    info = {"map_grid": grid, "map_cell_m": CELL, "map_origin_m": (0.0, 0.0), "pose": np.array([[0.6, 0.6, 0.0]])}
    info |= {"vehicle": vehicle, "new_episode": np.array([True])}
    planner.act(None, info)
    assert not planner.done.any() and not planner._ignored.any()


def test_frontier_explorer_replan_always_also_explores():
    coverage, entered, _, _ = explore(STARTS[:2], math.radians(60), "A2", config={"replan": "always"})
    assert (coverage > 0.95).all() and not entered.any()


def test_frontier_explorer_declares_its_reads():
    (reads,) = FrontierExplorer.reads
    assert reads.env_id == "navrl/IndoorExplore-v0" and not reads.obs
    assert set(reads.info) == {"map_grid", "map_cell_m", "map_origin_m", "pose", "vehicle", "new_episode"}
    assert FrontierExplorer.privileged is False and RandomExplorer.privileged is False


# ----------------------------------------------------------------------------- random baseline
def random_info(n: int, actions: str = "A1") -> dict:
    return {"pose": np.zeros((n, 3)), "vehicle": KinematicDroneConfig(actions=actions)}


def test_random_explorer_is_reproducible_and_uniform():
    a = RandomExplorer({"seed": 7})
    b = RandomExplorer(RandomExplorerConfig(seed=7))
    runs_a = np.stack([a.act(None, random_info(5)) for _ in range(2000)])
    runs_b = np.stack([b.act(None, random_info(5)) for _ in range(2000)])
    np.testing.assert_array_equal(runs_a, runs_b)
    assert runs_a.min() == 0 and runs_a.max() == 5
    counts = np.bincount(runs_a.ravel(), minlength=6) / runs_a.size
    assert np.abs(counts - 1 / 6).max() < 0.02
    c = RandomExplorer({"seed": 8})
    assert not np.array_equal(np.stack([c.act(None, random_info(5)) for _ in range(50)]), runs_a[:50])
    np.testing.assert_array_equal(RandomExplorer(seed=7).act(None, random_info(5)), runs_a[0])
    a2 = RandomExplorer({"seed": 3})
    assert set(np.unique(np.stack([a2.act(None, random_info(4, "A2")) for _ in range(300)]))) == {0, 1, 2}


def test_random_explorer_row_i_is_seed_plus_i():
    batch = RandomExplorer({"seed": 10})
    rows = np.stack([batch.act(None, random_info(3)) for _ in range(40)])
    for i in range(3):
        single = RandomExplorer({"seed": 10 + i})
        np.testing.assert_array_equal(rows[:, i], [single.act(None, random_info(1))[0] for _ in range(40)])


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("replan", "sometimes"),
        ("clearance_margin_m", -0.5),
        ("clearance_margin_m", math.nan),
        ("heading_tolerance_steps", 0.0),
        ("lookahead_m", 0.0),
        ("reach_m", -1.0),
        ("replan_distance_m", 11.0),
        ("plan_clearance_cells", 5.0),
        ("wall_offset_cells", 0.6),
        ("frontier_connectivity", 6),
        ("min_cluster_cells", 0),
        ("look_steps", 1.5),
        ("stall_steps", 0),
        ("path_cells", 1),
    ],
)
def test_bad_config_names_the_field(field, value):
    with pytest.raises(ValueError, match=rf"FrontierExplorerConfig\.{field}"):
        FrontierExplorerConfig(**{field: value})


def test_bad_random_config_and_unknown_field():
    with pytest.raises(ValueError, match=r"RandomExplorerConfig\.seed"):
        RandomExplorerConfig(seed=-1)
    with pytest.raises(ValueError, match="no field 'lookahead'"):
        FrontierExplorer({"lookahead": 1.0})


def test_bad_inputs_raise_value_error():
    grid = np.ones((4, 4), np.uint8)
    with pytest.raises(ValueError, match="uint8"):
        frontier_cells(grid.astype(np.int64))
    with pytest.raises(ValueError, match=r"values must be 0\.\.3"):
        frontier_cells(grid * 4)
    with pytest.raises(ValueError, match="connectivity must be 4 or 8"):
        frontier_cells(grid, connectivity=6)
    with pytest.raises(ValueError, match="min_size"):
        frontier_clusters(grid, min_size=0)
    with pytest.raises(ValueError, match="start_cell must lie in the grid"):
        nearest_reachable_frontier(grid, (4, 0))
    with pytest.raises(ValueError, match="radius_cells"):
        nearest_reachable_frontier(grid, (0, 0), -1.0)
    with pytest.raises(ValueError, match="ignored must have the grid's shape"):
        nearest_reachable_frontier(grid, (0, 0), ignored=np.zeros((3, 3), bool))
    with pytest.raises(ValueError, match=r"FrontierExplorer\.act needs the env's planner_info"):
        FrontierExplorer().act(None, {"pose": np.zeros((1, 3))})
    info = {"map_grid": np.zeros((2, 4, 4), np.uint8), "map_cell_m": CELL, "map_origin_m": (0.0, 0.0)}
    info |= {"pose": np.zeros((1, 3)), "vehicle": KinematicDroneConfig(), "new_episode": np.ones(1, bool)}
    with pytest.raises(ValueError, match=r"map_grid'\] uint8 \(N, Hm, Wm\) for N = 1"):
        FrontierExplorer().act(None, info)
    with pytest.raises(ValueError, match=r"RandomExplorer\.act needs"):
        RandomExplorer().act(None, None)
