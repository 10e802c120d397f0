"""A* (seed 003): optimal against an independent Dijkstra, valid paths, and the planner on RoughTerrain-v0."""

import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

import navrl
from navrl.eval import run_episodes, summarize
from navrl.planners.astar import AStar, AStarConfig, AStarWorkspace, astar, cost_grid, passable_components

IMPASSABLE = 1.0e6
CELL_M = 0.1


def random_grid(rng, shape=(40, 40), blocked=0.25):
    cost = rng.uniform(1.0, 4.0, shape).astype(np.float32)
    cost[rng.random(shape) < blocked] = IMPASSABLE
    return cost


def dijkstra_costs(cost, start, cell_m=CELL_M):
    """Least path costs from ``start`` to every cell by scipy, on a graph built here edge by edge."""
    rows, cols = cost.shape
    index = np.arange(rows * cols).reshape(rows, cols)
    src, dst, weight = [], [], []
    for di, dj in [(0, 1), (1, 0), (1, 1), (1, -1)]:  # each undirected edge once
        j0, j1 = max(0, -dj), cols - max(0, dj)  # columns j whose neighbour j + dj exists
        a = index[0 : rows - di, j0:j1]
        b = index[di:rows, j0 + dj : j1 + dj]
        length = cell_m * math.hypot(di, dj)
        w = length * 0.5 * (cost.ravel()[a.ravel()].astype(np.float64) + cost.ravel()[b.ravel()])
        src += [a.ravel()]
        dst += [b.ravel()]
        weight += [w]
    graph = coo_matrix((np.concatenate(weight), (np.concatenate(src), np.concatenate(dst))), shape=(cost.size,) * 2)
    return dijkstra(graph.tocsr(), directed=False, indices=start[0] * cols + start[1]).reshape(rows, cols)


def path_cost(cost, path, cell_m=CELL_M):
    steps = np.diff(path, axis=0)
    lengths = cell_m * np.hypot(steps[:, 0], steps[:, 1])
    c = cost[path[:, 0], path[:, 1]].astype(np.float64)
    return float(np.sum(lengths * 0.5 * (c[:-1] + c[1:])))


def check_path(path, start, goal):
    assert path.dtype == np.int64 and path.ndim == 2 and path.shape[1] == 2
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    steps = np.abs(np.diff(path, axis=0))
    assert steps.max() <= 1 and (steps.sum(axis=1) > 0).all(), "path must move to an 8-neighbour each step"


def test_astar_cost_equals_dijkstra_and_weighted_astar_is_bounded():
    rng = np.random.default_rng(0)
    ws = AStarWorkspace((40, 40))  # one workspace for every search: reuse must not leak state
    for _ in range(25):
        cost = random_grid(rng)
        start, goal = rng.integers(0, 40, 2), rng.integers(0, 40, 2)
        optimum = dijkstra_costs(cost, start)[goal[0], goal[1]]
        path, c = astar(cost, start, goal, 1.0, CELL_M, workspace=ws)
        check_path(path, start, goal)
        assert c == pytest.approx(optimum, rel=1e-6)
        assert path_cost(cost, path) == pytest.approx(c, rel=1e-9)
        for weight in (1.5, 3.0):
            path_w, c_w = astar(cost, start, goal, weight, CELL_M, workspace=ws)
            check_path(path_w, start, goal)
            assert optimum * (1 - 1e-9) <= c_w <= weight * optimum * (1 + 1e-9)
        # steps cost the same both ways: the planner's backward search relies on it
        _, c_back = astar(cost, goal, start, 1.0, CELL_M)
        assert c_back == pytest.approx(c, rel=1e-9)


def test_path_avoids_impassable_cells_when_a_safe_route_exists():
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(40):
        cost = random_grid(rng, blocked=0.3)
        labels, _ = passable_components(cost, IMPASSABLE)
        start, goal = rng.integers(0, 40, 2), rng.integers(0, 40, 2)
        if labels[tuple(start)] < 0 or labels[tuple(start)] != labels[tuple(goal)]:
            continue
        path, _ = astar(cost, start, goal, 1.0, CELL_M)
        check_path(path, start, goal)
        assert (cost[path[:, 0], path[:, 1]] < IMPASSABLE).all()
        checked += 1
    assert checked >= 10
    # a wall with one gap far off the straight line: the path goes through the gap
    wall = np.ones((30, 30), np.float32)
    wall[:, 15] = IMPASSABLE
    wall[27, 15] = 1.0
    path, c = astar(wall, np.array([5, 2]), np.array([5, 28]), 1.0, CELL_M)
    check_path(path, (5, 2), (5, 28))
    assert (wall[path[:, 0], path[:, 1]] < IMPASSABLE).all() and (27, 15) in map(tuple, path)
    assert c < IMPASSABLE * CELL_M
    # no safe route: a path through the wall is still returned, crossing it once
    wall[27, 15] = IMPASSABLE
    path, c = astar(wall, np.array([5, 2]), np.array([5, 28]), 1.0, CELL_M)
    check_path(path, (5, 2), (5, 28))
    assert (wall[path[:, 0], path[:, 1]] >= IMPASSABLE).sum() == 1 and math.isfinite(c)


def test_infinite_cost_cells_are_never_entered():
    cost = np.ones((10, 10), np.float32)
    cost[:, 5] = np.inf
    path, c = astar(cost, np.array([0, 0]), np.array([0, 9]), 1.0, 1.0)
    assert path.shape == (0, 2) and c == math.inf


def test_cost_grid_from_slopes():
    x = np.arange(50) * CELL_M
    plane = np.broadcast_to(x * math.tan(math.radians(20.0)), (50, 50))
    config = AStarConfig(roughness_weight=2.0, max_slope_deg=35.0)
    cost = cost_grid(plane, CELL_M, config)
    assert cost.dtype == np.float32
    np.testing.assert_allclose(cost, 1 + 2.0 * math.tan(math.radians(20.0)), rtol=1e-5)
    steep = cost_grid(np.broadcast_to(x * math.tan(math.radians(40.0)), (50, 50)), CELL_M, config)
    assert (steep == config.impassable_cost).all()
    assert (cost_grid(np.zeros((5, 5)), CELL_M, config) == 1.0).all()


class CountingAStar(AStar):
    """AStar that also counts the episodes it saw start."""

    starts = 0

    def act(self, obs, info=None):
        self.starts += int(np.count_nonzero(info["new_episode"]))
        return super().act(obs, info)


def test_astar_drives_rough_terrain_and_reuses_plans():
    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=8, sensing="zero")
    policy = CountingAStar()
    records = run_episodes(env, policy, 16, seed=0)
    summary = summarize(records)
    # 100 % here (bearing-only driving: 50 % on these episodes); 99 % over 512 episodes
    assert summary["success_pct"] >= 80.0
    assert policy.cost_grids_built == len(set(env.pool._world_of[env.pool._world_of >= 0].tolist())) <= 4
    # one plan per episode plus a few re-plans after straying, not one per step
    assert policy.starts <= policy.plans <= 2 * policy.starts
    assert policy.plans < sum(r.steps for r in records) / 20


def test_act_needs_planner_info():
    with pytest.raises(ValueError, match="planner_info"):
        AStar().act(np.zeros((1, 3), np.float32), None)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("roughness_weight", -1.0),
        ("max_slope_deg", 0.0),
        ("max_slope_deg", 91.0),
        ("impassable_cost", 0.5),
        ("heuristic_weight", -0.1),
        ("grid_stride", 0),
        ("grid_stride", 1.5),
        ("lookahead_m", 0.0),
        ("replan_distance_m", -1.0),
        ("heading_tolerance_deg", 0.0),
    ],
)
def test_bad_config_names_the_field(field, value):
    with pytest.raises(ValueError, match=rf"AStarConfig\.{field} must be"):
        AStarConfig(**{field: value})


def test_bad_search_input_is_rejected():
    cost = np.ones((5, 5), np.float32)
    with pytest.raises(ValueError, match="goal_ij"):
        astar(cost, np.array([0, 0]), np.array([5, 0]))
    cost[2, 2] = np.nan
    with pytest.raises(ValueError, match="cost factors must be >= 0"):
        astar(cost, np.array([0, 0]), np.array([1, 1]))
    cost[2, 2] = 1.0
    with pytest.raises(ValueError, match="workspace"):
        astar(cost, np.array([0, 0]), np.array([1, 1]), workspace=AStarWorkspace((4, 4)))
