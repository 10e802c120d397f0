"""The frontier-distance field (navrl.mapping.frontier_field) and IndoorExplore's ``frontier`` entry."""

import numpy as np
import pytest

import navrl
from navrl.mapping.frontier_field import FrontierField
from navrl.mapping.frontiers import frontier_distances, is_traversable, nearest_reachable_frontier
from test_frontier import random_grid


def test_the_field_at_every_traversable_cell_is_the_nearest_frontier_searchs_path_length():
    rng = np.random.default_rng(0)
    grids = np.stack([random_grid(rng, (14, 17), p=(0.15, 0.55, 0.2, 0.1)) for _ in range(12)])
    out = np.full(grids.shape, 99, np.int32)
    frontier_distances(grids, np.arange(12), out)
    checked = 0
    for g, d in zip(grids, out, strict=True):
        for iy, ix in np.ndindex(g.shape):
            if not is_traversable(g[iy, ix]):
                assert d[iy, ix] == -1, (iy, ix)
                continue
            found = nearest_reachable_frontier(g, (ix, iy))
            assert d[iy, ix] == (-1 if found is None else len(found[1]) - 1), (iy, ix)
            checked += 1
    assert checked > 1000


def test_rows_not_asked_for_are_left_alone():
    rng = np.random.default_rng(1)
    grids = np.stack([random_grid(rng, (6, 6)) for _ in range(3)])
    out = np.full(grids.shape, 7, np.int32)
    frontier_distances(grids, np.array([1]), out)
    assert np.all(out[0] == 7) and np.all(out[2] == 7) and np.any(out[1] != 7)


def bilinear_crop(dist, pose, origin, size=61, cell=0.4, scale=64.0):
    """numpy reference: heading-up sample points one cell apart, bilinear between cell centres, 1 off the map."""
    value = np.where(dist < 0, 1.0, np.minimum(dist / scale, 1.0))
    value = np.pad(value, 2, constant_values=1.0)  # off the map reads 1
    half = size // 2
    ahead, left = np.meshgrid(half - np.arange(size), half - np.arange(size), indexing="ij")
    c, s = np.cos(pose[2]), np.sin(pose[2])
    u = (pose[0] - origin[0]) / cell - 0.5 + ahead * c - left * s
    v = (pose[1] - origin[1]) / cell - 0.5 + ahead * s + left * c
    u, v = np.clip(u, -2, value.shape[1] - 4), np.clip(v, -2, value.shape[0] - 4)  # far outside: all 1
    mx, my = np.floor(u).astype(int), np.floor(v).astype(int)
    fx, fy = u - mx, v - my
    at = lambda x, y: value[y + 2, x + 2]  # noqa: E731
    top = (1 - fx) * at(mx, my) + fx * at(mx + 1, my)
    bottom = (1 - fx) * at(mx, my + 1) + fx * at(mx + 1, my + 1)
    return (1 - fy) * top + fy * bottom


def test_the_observed_crop_falls_toward_the_frontier_and_reads_one_off_the_map():
    env = navrl.make_vec("navrl/IndoorExplore-v0", num_envs=4, preset="a2-o1", frontier_field=True)
    obs, _ = env.reset(seed=0)
    assert env.observation_space["frontier"].shape[1:] == (1, 61, 61) and obs["frontier"].dtype == np.float32
    field = env.maps["frontier"]
    grid = env.maps["map"].grid
    for i in range(4):
        crop = obs["frontier"][i, 0]
        assert crop.min() < 0.2 and crop.max() == 1.0  # frontiers in view (mixed with their unknown neighbours)
        cell = np.floor((env.pose[i, :2] - np.asarray(env.maps["map"].origin_m)) / 0.4).astype(int)
        d = field.distance[i, cell[1], cell[0]]
        found = nearest_reachable_frontier(grid[i], (cell[0], cell[1]))
        assert found is not None and d == len(found[1]) - 1
        np.testing.assert_allclose(
            crop, bilinear_crop(field.distance[i], env.pose[i], env.maps["map"].origin_m), atol=1e-5
        )
    info = env.planner_info()
    assert info["frontier_distance"] is field.distance


def test_a_bad_scale_and_flag_are_refused_naming_them():
    with pytest.raises(ValueError, match=r"FrontierField.scale_cells must be a number > 0; got 0"):
        FrontierField(None, scale_cells=0)  # type: ignore[arg-type]
    with pytest.raises(
        ValueError, match=r"IndoorExploreConfig.frontier_field must be a bool \(true or false\); got 'yes'"
    ):
        navrl.make_vec("navrl/IndoorExplore-v0", num_envs=1, frontier_field="yes")


def test_an_agent_that_observes_the_field_is_evaluated_with_it(tmp_path):
    """``frontier_field`` is adopted from the agent (like its preset): a test set need not name it."""
    import dataclasses

    from navrl.agents.agent_file import AgentPolicy
    from navrl.cli import main
    from navrl.eval.evaluate import evaluate
    from navrl.eval.test_sets import load_test_set

    out = tmp_path / "run"
    args = ["train", "--env", "navrl/IndoorExplore-v0", "--algo", "ppo", "--sensing", "O1", "--timesteps", "64",
            "--no-progress", "--set", "num_envs=4", "--set", "hyperparams.n_steps=16", "--set",
            "hyperparams.batch_size=32", "--set", "eval_test_set=''", "--set",
            "env={preset: a2-o1, frontier_field: true}", "--out", str(out)]  # fmt: skip
    assert main(args) == 0
    test_set = load_test_set("indoor-explore-268")
    small = dataclasses.replace(test_set, cases=test_set.cases[:3])
    result = evaluate(AgentPolicy(out / "final_model.zip"), small, max_episode_steps=20)
    assert len(result.records) == 3 and all(r.steps <= 20 for r in result.records)
