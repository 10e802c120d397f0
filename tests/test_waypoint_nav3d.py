"""navrl/WaypointNav3D-v0 (issue 18, seed 004 local navigation): moves, collisions, rewards, waypoints, sets."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import navrl
from navrl.envs.waypoint_nav3d import WaypointNav3DEnv
from navrl.eval.test_sets import DEFINITIONS, generate_test_set, load_test_set, shipped_path
from navrl.tasks.waypoints import METRICS, per_100_waypoints
from navrl.worlds.flight_worlds import body_free
from navrl.worlds.waypoint_scenes import viktoria_office

ENV_ID = "navrl/WaypointNav3D-v0"
TERMINATE, FORWARD, LEFT, RIGHT, UP, DOWN = range(6)
AISLE = (3.8, 0.0)  # a cross aisle of the office (x = 3.8) at its centre line (y = 0): free at every height
SETS = ("waypoint-nav-3d-200", "waypoint-nav-3d-1000", "waypoint-nav-3d-val")


def make(n: int = 1, **kwargs: Any) -> WaypointNav3DEnv:
    return WaypointNav3DEnv(n, **kwargs)


def placed(goal: tuple[float, float], yaw: float = math.pi / 2, **kwargs: Any) -> WaypointNav3DEnv:
    env = make(**kwargs)
    env.reset(seed=0, options={"world": 0, "start": (*AISLE, yaw), "goal": goal})
    return env


def step(env: WaypointNav3DEnv, action: int) -> tuple[Any, float, bool, bool, dict[str, Any]]:
    obs, r, term, trunc, info = env.step(np.array([action]))
    return obs, float(r[0]), bool(term[0]), bool(trunc[0]), info


def test_spaces_are_the_seeds() -> None:
    env = gym.make(ENV_ID)
    assert env.action_space == gym.spaces.Discrete(6)
    space = env.observation_space
    assert isinstance(space, gym.spaces.Dict) and set(space.spaces) == {"depth", "goal"}
    depth, goal = space["depth"], space["goal"]
    assert depth.shape == (1, 64, 64) and depth.low.min() == 0 and depth.high.max() == 1
    np.testing.assert_array_equal(goal.low, [0, -1, -1])
    np.testing.assert_array_equal(goal.high, [1, 1, 1])
    assert gym.spec(ENV_ID).max_episode_steps == 512


def test_the_six_moves_in_the_codes_order() -> None:
    env = placed((3.8, 4.0), yaw=0.3)
    z0 = env.height[0]
    assert z0 == pytest.approx(1.125)
    moves = {
        TERMINATE: (0.0, 0.0, 0.0, 0.0),
        FORWARD: (0.25 * math.cos(0.3), 0.25 * math.sin(0.3), 0.0, 0.0),
        LEFT: (0.0, 0.0, math.radians(10), 0.0),
        RIGHT: (0.0, 0.0, -math.radians(10), 0.0),
        UP: (0.0, 0.0, 0.0, 0.25),
        DOWN: (0.0, 0.0, 0.0, -0.25),
    }
    for action, (dx, dy, dyaw, dz) in moves.items():
        env = placed((30.0, 30.0), yaw=0.3)  # an invalid waypoint far away: terminating is correct, nothing ends
        x, y, yaw = env.pose[0].copy()
        step(env, action)
        np.testing.assert_allclose(env.pose[0], (x + dx, y + dy, yaw + dyaw), atol=1e-12)
        assert env.height[0] == pytest.approx(z0 + dz)


def test_flying_into_a_wall_the_floor_or_the_ceiling_collides_and_ends_the_episode() -> None:
    env = placed((3.8, 4.0))  # facing +y along the aisle: the wall's face is at y = 5.8
    k, term = 0, False
    while not term and k < 40:
        _, r, term, _, info = step(env, FORWARD)
        k += 1
    y = AISLE[1] + 0.25 * k
    assert term and info["final_info"]["outcome"][0] == "collision" and k == 23  # 5.5 + 0.25 m clears 5.8
    assert 5.8 - 0.25 < y < 5.8 + 0.25
    assert r == pytest.approx(-5.0 + 0.0, abs=0.11)  # the collision, and the forward move's progress term
    assert info["final_info"]["collisions"][0] == 1
    for action, safe in (
        (DOWN, 4),
        (UP, 7),
    ):  # 1.125 m: bottom at 0.025 m after 4 descents, top 2.975 m after 7 ascents
        env = placed((3.8, 4.0))
        for _ in range(safe):
            assert not step(env, action)[2]
        _, r, term, _, info = step(env, action)
        assert term and info["final_info"]["outcome"][0] == "collision" and r == pytest.approx(-5.05)


def test_reward_terms_by_hand() -> None:
    env = placed((3.8, 4.0))  # the waypoint straight ahead, valid
    assert env.tracker.valid[0]
    _, r, *_ = step(env, FORWARD)
    assert r == pytest.approx(0.1)  # towards it
    for action, expected in ((LEFT, -0.05), (RIGHT, -0.05), (UP, -0.05), (DOWN, -0.05)):
        _, r, *_ = step(env, action)
        assert r == pytest.approx(expected) and env.reward_terms["progress"][0] == 0.0
    env = placed((3.8, -4.0))  # behind it
    _, r, *_ = step(env, FORWARD)
    assert r == pytest.approx(-0.1)
    env = placed((3.8, 4.0))
    _, r, term, *_ = step(env, TERMINATE)  # 4 m away from a valid waypoint: false
    assert r == pytest.approx(-2.0) and not term
    assert not np.allclose(env.goal[0], (3.8, 4.0))  # the next waypoint is drawn, the episode goes on
    env = placed((3.8, 0.3))  # 0.3 m from a valid one: correct
    _, r, *_ = step(env, TERMINATE)
    assert r == pytest.approx(5.0)
    env = placed((3.8, 9.0))  # beyond the wall: invalid, so terminating anywhere is correct
    assert not env.tracker.valid[0]
    _, r, *_ = step(env, TERMINATE)
    assert r == pytest.approx(5.0)


def test_one_waypoint_per_episode_ends_it_with_the_terminations_outcome() -> None:
    for goal, outcome, correct in (((3.8, 0.3), "success", "correct_valid"), ((3.8, 4.0), "false_termination", ""),
                                   ((3.8, 9.0), "success", "correct_invalid")):  # fmt: skip
        env = placed(goal, waypoints_per_episode=1)
        _, _, term, _, info = step(env, TERMINATE)
        final = info["final_info"]
        assert term and final["outcome"][0] == outcome and final["is_success"][0] == (outcome == "success")
        assert final["waypoints"][0] == 1 and (not correct or final[correct][0] == 1)
        assert set(METRICS) <= set(final)


def test_episode_counts_and_per_100_waypoints() -> None:
    env = placed((3.8, 0.3))
    step(env, TERMINATE)  # correct on the valid one, then a drawn one
    env.goal[0] = (3.8, 9.0)  # make the drawn one invalid and refresh its class
    env.tracker.valid[0] = False
    step(env, TERMINATE)
    env.goal[0] = (3.8, 4.0)
    env.tracker.valid[0] = True
    step(env, TERMINATE)  # false
    for _ in range(30):
        _, _, term, _, info = step(env, FORWARD)
        if term:
            break
    m = {k: float(v[0]) for k, v in info["final_info"].items() if k in METRICS}
    assert m["waypoints"] == 4 and m["correct_valid"] == 1 and m["correct_invalid"] == 1
    assert m["false_terminations"] == 1 and m["collisions"] == 1
    pooled = per_100_waypoints([m, {**m, "collisions": 0.0}])
    assert pooled["collisions_per_100"] == pytest.approx(100 * 1 / 8)
    assert pooled["false_terminations_per_100"] == pytest.approx(25.0)
    assert pooled["correct_invalid_pct"] == pytest.approx(100.0)
    assert pooled["steps_per_reached"] == pytest.approx(1.0)


def test_observations_are_the_scaled_depth_and_the_waypoint_distance_and_bearing() -> None:
    env = placed((4.8, 1.0), yaw=math.pi / 2)
    obs, *_ = step(env, LEFT)
    depth, goal = obs["depth"][0, 0], obs["goal"][0]
    assert 0.0 <= depth.min() and depth.max() <= 1.0
    np.testing.assert_allclose(depth, env.sensors[0].depth[0] / 10.0, rtol=1e-6)
    d, theta = math.hypot(1.0, 1.0), math.radians(-45 - 10)
    np.testing.assert_allclose(goal, (d / 10, math.sin(theta), math.cos(theta)), atol=1e-6)
    env = placed((3.8, 5.0))  # facing the wall 5.8 m ahead along the aisle: the centre pixels read 0.58
    assert env.sensors[0].depth[0, 28:36, 30:34] == pytest.approx(0.58 * 10, abs=0.06)
    env = placed((3.8, -40.0))
    assert env._observe()["goal"][0, 0] == 1.0  # capped at 10 m


def test_waypoints_are_valid_reachable_ones_or_invalid_at_the_set_share() -> None:
    env = make(256, invalid_prob=0.1)
    env.reset(seed=4)
    valid = []
    for _ in range(8):
        for i in range(env.num_envs):
            env.tracker.draw(env, i)
        valid.append(env.tracker.valid.copy())
    share = 1 - np.mean(valid)
    assert 0.075 < share < 0.125  # 2,048 draws at 10 %: about +-1.3 points std
    grid = env.worlds.voxels(int(env.world[0]))  # type: ignore[attr-defined]
    comp = grid.labels == env.tracker.comp[0]
    cx, cy, _ = grid.centre(*np.nonzero(comp))
    for valid_goal in (True, False):
        env.tracker.draw(env, 0)
        while env.tracker.valid[0] != valid_goal:
            env.tracker.draw(env, 0)
        gap = np.hypot(cx - env.goal[0, 0], cy - env.goal[0, 1]).min()
        assert (gap < 0.18) if valid_goal else (gap > 0.57)
    for prob, expected in ((0.0, True), (1.0, False)):
        env = make(64, invalid_prob=prob)
        env.reset(seed=1)
        assert (env.tracker.valid == expected).all()


def test_body_free_is_the_cylinder_against_every_cell() -> None:
    plan = viktoria_office(3)
    env = make()
    env.reset(seed=0)
    stack = env.worlds.stack  # type: ignore[attr-defined]
    slot = int(env.world[0])
    assert env.worlds.world_id(env, 0) in range(64)
    heights = stack.heights[slot]
    rng = np.random.default_rng(0)
    x = rng.uniform(-2.5, 22.8, 400)
    y = rng.uniform(-5.5, 6.5, 400)
    z = rng.uniform(-0.1, 3.1, 400)
    out = np.empty(400, np.bool_)
    body_free(*stack, np.full(400, slot, np.int64), x, y, z, 0.25, 0.1, out)
    c, (x0, y0) = stack.cell_m, plan.origin_m
    iy, ix = np.mgrid[0 : heights.shape[0], 0 : heights.shape[1]]
    for k in range(400):  # reference: every cell's square against the disc, the floor and the ceiling
        dx = np.maximum(np.maximum(x0 + ix * c - x[k], 0), x[k] - (x0 + (ix + 1) * c))
        dy = np.maximum(np.maximum(y0 + iy * c - y[k], 0), y[k] - (y0 + (iy + 1) * c))
        touch = (dx * dx + dy * dy < 0.25**2) & (heights >= z[k] - 0.1)
        inside = x0 + 0.25 <= x[k] <= x0 + heights.shape[1] * c - 0.25 and y0 + 0.25 <= y[k]
        inside &= y[k] <= y0 + heights.shape[0] * c - 0.25
        expected = not touch.any() and inside and z[k] - 0.1 > 0 and z[k] + 0.1 < 3.0
        assert out[k] == expected, (x[k], y[k], z[k])


def test_bad_input_names_the_field() -> None:
    for value in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match=r"invalid_prob must be in \[0, 1\]"):
            make(invalid_prob=value)
    for value in (0.0, -1.0):
        with pytest.raises(ValueError, match=r"reach_radius_m must be in \(0, 5\]"):
            make(reach_radius_m=value)
    env = make()
    for goal in ((float("nan"), 0.0), (0.0, float("inf"))):
        with pytest.raises(ValueError, match=r"reset option 'goal' must be finite"):
            env.reset(seed=0, options={"goal": goal})
    with pytest.raises(ValueError, match=r"WaypointWorldConfig.family must be one of"):
        make(world={"family": "moon"})
    with pytest.raises(ValueError, match=r"start=.* of row 0 collides"):
        env.reset(seed=0, options={"world": 0, "start": (-1.83, 0.0, 0.0)})  # in the west wall
    with pytest.raises(ValueError, match=r"waypoints_per_episode must be an integer >= 0"):
        make(waypoints_per_episode=-1)


@pytest.mark.parametrize("family", ["maze", "floorplan"])
def test_the_other_world_families_fly(family: str) -> None:
    env = make(4, world={"family": family, "worlds": 2})
    env.reset(seed=0)
    assert not env.worlds.collides(env, env.pose[:, 0], env.pose[:, 1]).any()
    for _ in range(5):
        env.step(np.full(4, LEFT))
    assert (env.elapsed == 5).all()


@pytest.mark.parametrize("name", SETS)
def test_the_sets_regenerate_byte_for_byte_and_replay(name: str) -> None:
    assert generate_test_set(name).to_json() == shipped_path(name).read_text()
    ts, d = load_test_set(name), DEFINITIONS[name]
    size = {"waypoint-nav-3d-200": 200, "waypoint-nav-3d-1000": 1000, "waypoint-nav-3d-val": 100}[name]
    assert ts.purpose == ("validation" if name.endswith("val") else "test") and ts.env_id == ENV_ID
    assert len(ts.cases) == d.worlds * d.cases_per_world == size
    env: Any = navrl.make_vec(ENV_ID, num_envs=len(ts.cases), **ts.env_options)
    env.reset(seed=0, options=ts.options())
    np.testing.assert_allclose(env.pose, [c.start for c in ts.cases], atol=1e-9)
    invalid = int((~env.tracker.valid).sum())  # the 200 set's case seed is chosen for exactly 10 % invalid
    assert invalid == 20 if size == 200 else 0.05 * size <= invalid <= 0.15 * size
    assert not env.worlds.collides(env, env.pose[:, 0], env.pose[:, 1]).any()
    seeds = {DEFINITIONS[s].world_seed for s in SETS}
    assert len(seeds) == 3 and 0 not in seeds  # training flies variants 0-63 (world seed 0)


def test_rows_that_did_not_move_keep_their_image_and_it_is_the_rendered_one() -> None:
    env = make(8)
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    camera = env.sensors[0]
    for _ in range(6):
        env.step(rng.choice([TERMINATE, TERMINATE, FORWARD, LEFT, UP], size=8))
        kept = camera.depth.copy()
        camera.render(env, np.arange(8))  # every row afresh
        np.testing.assert_array_equal(camera.depth, kept)
