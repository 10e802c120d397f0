"""RandomWalk and FrontierPlanner of navrl/WaypointExplore-v0 (seed 004 §4.5)."""

from __future__ import annotations

import numpy as np
import pytest

from navrl.envs.waypoint_explore import WaypointExploreEnv
from navrl.planners.registry import make_planner
from navrl.planners.waypoint_explorers import FrontierPlanner, RandomWalk, RandomWalkConfig

OBS = {"map": np.zeros((20000, 3, 25, 25), np.uint8)}


@pytest.mark.parametrize("sigma", [0, -1.0, float("nan"), float("inf")])
def test_sigma_must_be_positive(sigma):
    with pytest.raises(ValueError, match="sigma"):
        RandomWalkConfig(sigma=sigma)


def test_sigma_is_a_variance():
    rw = RandomWalk(RandomWalkConfig(sigma=4.0))
    a = rw.act(OBS, {"max_offset_m": 1e3, "waypoint_blocked": lambda o: np.zeros(len(o), bool)})
    assert a.shape == (20000, 2) and a.dtype == np.float32
    assert np.var(a, axis=0) == pytest.approx([4.0, 4.0], rel=0.05)  # std = sqrt(sigma) = 2


def test_resampled_where_blocked_then_stays():
    rw = RandomWalk(RandomWalkConfig(sigma=25.0, max_resamples=200))
    a = rw.act(OBS, {"max_offset_m": 10.0, "waypoint_blocked": lambda o: o[:, 0] > 0})
    assert (a[:, 0] <= 0).all() and np.abs(a).max() <= 10.0 and rw.resampled > 0 and rw.gave_up == 0
    stuck = RandomWalk(RandomWalkConfig(sigma=25.0, max_resamples=3))
    a = stuck.act(OBS, {"max_offset_m": 10.0, "waypoint_blocked": lambda o: np.ones(len(o), bool)})
    assert (a == 0).all() and stuck.gave_up == len(a)


def test_random_walk_never_collides_in_a_maze():
    env = WaypointExploreEnv(8, preset="toys-val", solved_cells=0)
    obs, _ = env.reset(seed=0)
    rw = RandomWalk(RandomWalkConfig(sigma=100.0))
    for _ in range(40):
        obs, r, term, _, _ = env.step(rw.act(obs, env.planner_info()))
        assert not term.any() and (r >= 0).all()


def test_frontier_planner_explores_a_maze_without_collisions():
    env = WaypointExploreEnv(3, preset="toys-val", solved_cells=0)
    obs, _ = env.reset(seed=0, options={"world": np.arange(3)})
    fp, rw = FrontierPlanner(), RandomWalk(RandomWalkConfig(sigma=20.0))
    for _ in range(40):
        a = fp.act(obs, env.planner_info())
        assert np.abs(a).max() <= 10.0 and fp.found.all()
        obs, _, term, _, _ = env.step(a)
        assert not term.any()
    frontier = env.explored.copy()
    env.reset(seed=0, options={"world": np.arange(3)})
    for _ in range(40):
        obs, *_ = env.step(rw.act(obs, env.planner_info()))
    assert frontier.mean() > env.explored.mean()


def test_frontier_planner_stays_when_nothing_is_left():
    env = WaypointExploreEnv(1, solved_cells=0)
    obs, _ = env.reset(seed=0, options={"world": 0, "start": (30.5, 30.5, 0.0)})
    info = env.planner_info()
    info["voxel_map_cells"] = np.full_like(info["voxel_map_cells"], 0x0101)  # everything seen and visited
    fp = FrontierPlanner()
    assert (fp.act(obs, info) == 0).all() and not fp.found.any()


def test_registry_specs():
    rw, _ = make_planner("random-walk:50")
    assert isinstance(rw, RandomWalk) and rw.config.sigma == 50 and rw.privileged
    fp, _ = make_planner("waypoint-frontier")
    assert isinstance(fp, FrontierPlanner) and not fp.privileged
    with pytest.raises(ValueError, match="planner_info"):
        fp.act(obs_missing := {"map": np.zeros((1, 3, 25, 25))}, {})  # noqa: F841
