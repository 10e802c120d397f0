"""Baselines of navrl/WaypointNav3D-v0 (issue 18): the privileged 3D A* and the depth-only reactive navigator."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import pytest

import navrl
from navrl.core.composed import ObsField
from navrl.envs.waypoint_nav3d import WaypointNav3DEnv
from navrl.eval.test_sets import load_test_set
from navrl.planners.registry import make_planner
from navrl.planners.waypoint_baselines import (
    ReactiveNavigator,
    ReactiveNavigatorConfig,
    WaypointAStar,
    astar3d,
    clearance_cost,
)
from navrl.tasks.waypoints import METRICS, per_100_waypoints

TERMINATE, FORWARD, LEFT, RIGHT, UP, DOWN = range(6)
FIELDS = {"depth": ObsField("depth", slice(None)), "goal": ObsField("goal", slice(None))}


def info(new: Any) -> dict[str, Any]:
    return {"new_episode": np.asarray(new, bool), "observation_fields": FIELDS}


def run(policy: Any, cases: int) -> tuple[dict[str, float], list[str]]:
    """The policy on the first ``cases`` cases of waypoint-nav-3d-val: pooled figures and outcomes."""
    ts = load_test_set("waypoint-nav-3d-val")
    env: Any = navrl.make_vec(ts.env_id, num_envs=cases, **ts.env_options)
    env.autoreset = False
    options = {k: v[:cases] for k, v in ts.options().items()}
    obs, _ = env.reset(seed=ts.seed, options=options)
    active = np.ones(cases, bool)
    metrics: list[dict[str, float]] = []
    outcomes: list[str] = []
    while active.any():
        obs, _, term, trunc, step_info = env.step(policy.act(obs, env.planner_info()))
        for i in np.flatnonzero((term | trunc) & active):
            metrics.append({k: float(step_info["final_info"][k][i]) for k in METRICS})
            outcomes.append(str(step_info["final_info"]["outcome"][i]))
        active &= ~(term | trunc)
    return per_100_waypoints(metrics), outcomes


def test_astar3d_goes_round_a_wall_and_finds_no_path_through_a_closed_one() -> None:
    free = np.ones((1, 7, 7), np.bool_)
    free[0, 3, :6] = False  # a wall with a gap at x = 6
    cost = clearance_cost(free, 0.0)
    goal = np.zeros_like(free)
    goal[0, 6, 0] = True
    path = astar3d(free, cost, 0, goal, 0.5, 6.5, 0.0)  # from (0, 0) to (0, 6)
    cells = [(int(k) // 7, int(k) % 7) for k in path]
    assert cells[0] == (0, 0) and cells[-1] == (6, 0)
    assert all(free[0, y, x] for y, x in cells) and (3, 6) in cells
    steps = [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(cells)]
    assert max(steps) <= math.sqrt(2) + 1e-9
    # the shortest way without cutting the gap's corners: octile (0, 0) -> (6, 2), up through the gap, -> (0, 6)
    assert sum(steps) == pytest.approx(2 * (2 * math.sqrt(2) + 4) + 2, abs=1e-9)
    free[0, 3, 6] = False
    assert len(astar3d(free, cost, 0, goal, 0.5, 6.5, 0.0)) == 0


def test_astar3d_climbs_over_a_low_wall() -> None:
    free = np.ones((3, 1, 5), np.bool_)
    free[:2, 0, 2] = False  # blocked on the two lower levels only
    goal = np.zeros_like(free)
    goal[0, 0, 4] = True
    path = astar3d(free, clearance_cost(free, 0.0), 0, goal, 4.5, 0.5, 0.0)
    levels = [int(k) // 5 for k in path]
    assert max(levels) == 2 and levels[0] == 0 and levels[-1] == 0


def test_the_planners_are_registered_with_what_they_know() -> None:
    astar, sensing = make_planner("waypoint-a-star")
    assert isinstance(astar, WaypointAStar) and astar.privileged and sensing == "depth"
    reactive, _ = make_planner("waypoint-reactive")
    assert isinstance(reactive, ReactiveNavigator) and not reactive.privileged
    assert set(reactive.reads[0].obs) == {"depth", "goal"} and reactive.reads[0].info == ("new_episode",)
    assert "voxels" in astar.reads[0].info and "waypoint_valid" not in astar.reads[0].info


def test_astar_terminates_at_once_on_an_invalid_waypoint_and_reaches_a_valid_one() -> None:
    env = WaypointNav3DEnv(2, waypoints_per_episode=1)
    env.autoreset = False
    env.reset(seed=0, options={"world": 0, "start": (3.8, 0.0, 0.0), "goal": np.array([[3.8, 9.0], [15.5, 3.0]])})
    assert list(env.tracker.valid) == [False, True]
    policy = WaypointAStar()
    actions = policy.act(None, env.planner_info())
    assert actions[0] == TERMINATE and actions[1] != TERMINATE
    for _ in range(300):
        _, _, term, _, step_info = env.step(actions)
        if term[1]:
            break
        actions = policy.act(None, env.planner_info())
    assert step_info["final_info"]["outcome"][1] == "success"
    assert math.hypot(*(env.goal[1] - env.pose[1, :2])) < 0.5


def test_astar_is_the_upper_bound_on_validation_cases() -> None:
    figures, outcomes = run(WaypointAStar(), 30)
    assert figures["correct_valid_pct"] == 100.0 and figures["correct_invalid_pct"] == 100.0
    assert figures["collisions_per_100"] == 0.0 and outcomes.count("success") == 30


def test_reactive_rules_on_made_up_observations() -> None:
    nav = ReactiveNavigator()
    open_view = np.ones((4, 1, 64, 64), np.float32)
    goal = np.array([[0.03, 0.0, 1.0], [0.5, 0.0, 1.0], [0.5, math.sin(0.5), math.cos(0.5)], [0.5, -0.5, 0.87]])
    actions = nav.act({"depth": open_view, "goal": goal.astype(np.float32)}, info(np.ones(4)))
    assert list(actions) == [TERMINATE, FORWARD, LEFT, RIGHT]  # 0.3 m away; ahead; left; right
    wall = open_view.copy()
    wall[1, 0] = 0.05  # a wall 0.5 m ahead at every height: blocked, nothing to climb over
    wall[2, 0, 40:] = 0.05  # a desk 0.5 m ahead below the camera only: climb
    goal[2] = goal[1]
    actions = nav.act({"depth": wall, "goal": goal.astype(np.float32)}, info(np.ones(4)))
    assert actions[1] == LEFT and actions[2] == UP
    patient = ReactiveNavigator(ReactiveNavigatorConfig(patience=5))
    still = {"depth": open_view[:1], "goal": np.array([[0.5, 1.0, 0.0]], np.float32)}  # turning in place
    seen = [int(patient.act(still, info([k == 0]))[0]) for k in range(6)]
    assert seen[:4] == [LEFT] * 4 and TERMINATE in seen[4:]


def test_reactive_baseline_on_validation_cases() -> None:
    figures, outcomes = run(ReactiveNavigator(), 30)
    assert figures["correct_valid_pct"] >= 75.0 and figures["collisions_per_100"] <= 10.0
    assert outcomes.count("success") >= 22
