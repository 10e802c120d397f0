"""RandomWalk and FrontierPlanner of navrl/WaypointExplore-v0 (seed 004 §4.5)."""

from __future__ import annotations

import numpy as np
import pytest

from navrl.envs.waypoint_explore import WaypointExploreEnv
from navrl.planners.registry import make_planner
from navrl.planners.waypoint_explorers import FrontierPlanner, FrontierPlannerConfig, RandomWalk, RandomWalkConfig

OBS = {"map": np.zeros((20000, 3, 25, 25), np.uint8)}


@pytest.mark.parametrize("sigma", [0, -1.0, float("nan"), float("inf")])
def test_sigma_must_be_positive(sigma):
    with pytest.raises(ValueError, match="sigma"):
        RandomWalkConfig(sigma=sigma)


@pytest.mark.parametrize(
    ("field", "value"), [("min_cluster", 0), ("view_distance_m", -1.0), ("max_tries", 0), ("margin_m", 3.0)]
)
def test_frontier_config_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        FrontierPlannerConfig(**{field: value})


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
    env = WaypointExploreEnv(4, preset="toys-val", solved_cells=0)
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


def test_frontier_planner_turns_round_at_a_wall_and_explores_below_the_flight_layer():
    """Office: a start facing the south wall sees nothing; the planner still finds a goal, and after a few
    waypoints the drone has seen voxels below the flight layer (the floor, the furniture tops)."""
    env = WaypointExploreEnv(1, preset="office")
    obs, _ = env.reset(seed=0, options={"start": (18.9, -4.2, -1.6)})
    assert env.explored[0] == 0
    fp = FrontierPlanner()
    for _ in range(12):
        obs, _, term, _, _ = env.step(fp.act(obs, env.planner_info()))
        assert fp.found[0] and not term[0]
    flight = int(np.floor((env.height[0] - env.map.origin_m[0, 2]) / env.map.config.cell_z_m))
    seen = env.map.has_state("visible", 0)
    assert seen[:flight].sum() > 100 and seen.sum() > 300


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
