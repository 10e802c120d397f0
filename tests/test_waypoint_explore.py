"""navrl/WaypointExplore-v0 (seed 004 §3.5): spaces, the naive navigator, the reward, the map along a leg."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from navrl.envs.waypoint_explore import WaypointExploreEnv, make_single
from navrl.tasks.waypoint_exploration import STEP_M, length_shaping

OPEN = 0  # "open", the first training layout: no walls inside the two border rings (cells 0, 1, 59, 60)


def _env(n: int = 1, **kw):
    env = WaypointExploreEnv(n, solved_cells=0, **kw)
    return env


def test_gymnasium_check_env():
    check_env(make_single(preset="toys-val"))


def test_spaces_maze_and_office():
    env = _env(2)
    obs, _ = env.reset(seed=0)
    assert obs["map"].shape == (2, 3, 25, 25) and obs["map"].dtype == np.uint8
    assert env.single_action_space.shape == (2,) and env.single_action_space.high.tolist() == [10.0, 10.0]
    office = _env(1, preset="office")
    obs, _ = office.reset(seed=0)
    assert obs["map"].shape == (1, 9, 33, 33)
    assert obs["map"].max() <= 1 and (obs["map"].reshape(1, 3, 3, 33, 33).sum(axis=1) <= 1).all()  # one-hot


def test_leg_in_the_open_flies_floor_of_length_over_step():
    env = _env()
    env.reset(seed=0, options={"world": OPEN, "start": (30.5, 30.5, 0.0)})
    _, _r, term, _, _ = env.step(np.array([3.05, 0.0], np.float32))
    assert env.robot.leg_steps[0] == 30 and not term[0]  # floor(3.05 / 0.1): the remainder is not flown
    assert env.pose[0, 0] == pytest.approx(30.5 + 30 * STEP_M) and env.pose[0, 2] == pytest.approx(0.0)
    env.step(np.array([0.0, -2.0], np.float32))
    assert env.pose[0, 2] == pytest.approx(-math.pi / 2)  # the drone faces along its leg


def test_blocked_leg_stops_before_the_wall_and_ends_with_minus_ten():
    env = _env()
    env.reset(seed=0, options={"world": OPEN, "start": (55.5, 30.5, 0.0)})
    _, r, term, _, info = env.step(np.array([10.0, 0.0], np.float32))
    # the wall cells start at x = 59: step 35 (x = 59.0) is blocked, the drone stays at step 34
    assert env.robot.leg_steps[0] == 34 and env.robot.leg_hit[0]
    assert term[0] and r[0] == pytest.approx(-10.0) and info["final_info"]["outcome"][0] == "collision"
    assert info["final_info"]["final_pose"][0, 0] == pytest.approx(58.9)


def test_reward_is_new_cells_over_vision_cells_over_steps():
    env = _env()
    env.reset(seed=0, options={"world": OPEN, "start": (20.5, 30.5, 0.0)})
    before = int(env.explored[0])
    _, r, _, _, _ = env.step(np.array([5.0, 0.0], np.float32))
    new = int(env.explored[0]) - before
    assert new > 0
    assert r[0] == pytest.approx(new / (math.pi * 64.0) / 50, rel=1e-5)
    code = _env(reward="seed-code")
    code.reset(seed=0, options={"world": OPEN, "start": (20.5, 30.5, 0.0)})
    _, rc, _, _, _ = code.step(np.array([5.0, 0.0], np.float32))
    assert rc[0] == pytest.approx(25.0 * r[0] * 5.0**0.25, rel=1e-5)


def test_length_shaping():
    assert length_shaping(np.array([5, 10, 160])).tolist() == pytest.approx([0.0625, 1.0, 2.0])


def test_no_step_pays_nothing_and_seen_never_drops():
    env = _env(4)
    env.reset(seed=3)
    _, r, _, _, _ = env.step(np.zeros((4, 2), np.float32))
    assert (r == 0).all() and (env.robot.leg_steps == 0).all()
    rng = np.random.default_rng(0)
    seen = env.explored.copy()
    for _ in range(10):
        _, _, term, trunc, _ = env.step(rng.uniform(-2, 2, (4, 2)).astype(np.float32))
        live = ~(term | trunc)
        assert (env.explored[live] >= seen[live]).all()
        seen = env.explored.copy()


def test_obstacles_near_and_all():
    near, full = _env(obstacles="near"), _env(obstacles="all")
    for e in (near, full):
        e.reset(seed=0, options={"world": OPEN, "start": (45.5, 30.5, 0.0)})
    occ = lambda e: int(e.map.has_state("occupied", 0).sum())  # noqa: E731
    assert occ(near) == 0 < occ(full)  # open: no wall within 9.4 m of (45.5, 30.5); 'all' knows the border rings
    near.step(np.array([10.0, 0.0], np.float32))
    assert occ(near) > 0  # the border walls near the leg (to x = 55.5) are given


def test_determinism_and_seed_rule():
    a, b = _env(3), _env(1)
    oa, _ = a.reset(seed=7)
    ob, _ = b.reset(seed=8)
    np.testing.assert_array_equal(oa["map"][1], ob["map"][0])
    act = np.full((3, 2), 4.0, np.float32)
    oa, ra, *_ = a.step(act)
    ob, rb, *_ = b.step(act[:1])
    np.testing.assert_array_equal(oa["map"][1], ob["map"][0])
    assert ra[1] == rb[0]


def test_success_at_solved_cells():
    env = WaypointExploreEnv(1, solved_cells=60)
    env.reset(seed=0, options={"world": OPEN, "start": (20.5, 30.5, 0.0)})
    _, _, term, _, info = env.step(np.array([10.0, 0.0], np.float32))
    assert term[0] and info["final_info"]["is_success"][0]


@pytest.mark.parametrize(
    ("fields", "match"),
    [
        ({"max_offset_m": 0.0}, "max_offset_m"),
        ({"reward": "area"}, "reward"),
        ({"navigator": "magic"}, "navigator"),
        ({"navigator": "policy"}, "navigator='policy'"),
        ({"flight_height_m": 2.5}, "flight_height_m"),
        ({"radius_m": -0.1}, "radius_m"),
        ({"world": {"generated_mazes": -1}}, "generated_mazes"),
        ({"world": {"toy_mazes": ("nope",)}}, "toy_mazes"),
    ],
)
def test_bad_config_names_the_field(fields, match):
    with pytest.raises(ValueError, match=match):
        WaypointExploreEnv(1, **fields)


def test_bad_actions_and_starts():
    env = _env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([11.0, 0.0], np.float32))
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 0.0], np.float32))
    with pytest.raises(ValueError, match="collides"):
        env.reset(options={"world": OPEN, "start": (0.5, 30.5, 0.0)})
    with pytest.raises(ValueError, match="world"):
        env.reset(options={"world": 99})


def test_office_and_generated_run():
    for kw in ({"preset": "office"}, {"world": {"toy_mazes": (), "generated_mazes": 3}}):
        env = _env(3, **kw)
        env.reset(seed=0)
        for _ in range(3):
            env.step(np.full((3, 2), 1.0, np.float32))
        assert env.explored.max() > 0


def _reference_update(m, env):
    """The map along a leg the slow way (the env's first form): the true obstacles near the leg from a numpy
    distance test, then one :meth:`VoxelMap3D.integrate` per 0.1 m navigation step."""
    nav = env.robot
    start, u, steps = nav.leg_start, nav.leg_dir, nav.leg_steps
    moved = np.flatnonzero(steps > 0)
    if m.obstacles == "near" and moved.size:
        m._include(env, env.world[moved], m.origin_m[moved[0]])
        ends = start + (steps * STEP_M)[:, None] * u
        pts = []
        for i in moved.tolist():
            w = int(env.world[i])
            p = m._truth[m._first[w] : m._first[w] + m._length[w]]
            d = ends[i] - start[i]
            t = np.clip(((p[:, :2] - start[i]) @ d) / max(d @ d, 1e-300), 0.0, 1.0) if d @ d > 0 else 0.0
            e = p - np.column_stack([start[i] + np.outer(t, d) if d @ d > 0 else np.tile(start[i], (len(p), 1)),
                                     np.full(len(p), env.worlds.flight_z_m)])  # fmt: skip
            pts.append(p[(e**2).sum(1) <= m.reach_m**2])
        arr = np.full((len(moved), max(len(q) for q in pts), 3), np.nan)
        for k, q in enumerate(pts):
            arr[k, : len(q)] = q
        for _ in range(m.config.threshold_obstacle):
            m.add_detections("obstacle", moved, arr)
    pose = m._env_pose(env).copy()
    for j in range(1, int(steps.max(initial=0)) + 1):
        rows = np.flatnonzero(steps >= j)
        pose[rows, :2] = start[rows] + (j * STEP_M) * u[rows]
        m.integrate(rows, pose)


@pytest.mark.parametrize("preset", ["toys-val", "office"])
def test_one_kernel_per_leg_equals_one_update_per_step(preset):
    """The map after every waypoint equals the per-step reference (bit for bit), random legs, some collide."""
    fast, slow = _env(4, preset=preset), _env(4, preset=preset)
    slow.map.update = lambda env, m=slow.map: _reference_update(m, env)
    for e in (fast, slow):
        e.reset(seed=5)
    rng = np.random.default_rng(1)
    for _ in range(6):
        a = rng.uniform(-4.0, 4.0, (4, 2)).astype(np.float32)
        fast.step(a)
        slow.step(a)
        np.testing.assert_array_equal(fast.map.cells, slow.map.cells)
        np.testing.assert_array_equal(fast.map.counts, slow.map.counts)
        np.testing.assert_array_equal(fast.pose, slow.pose)


def test_sensing_is_the_crop():
    env = WaypointExploreEnv(1, sensing="crop")
    assert env.config.sensing == "crop" and "map" in env.single_observation_space.spaces
    with pytest.raises(ValueError, match="sensing"):
        WaypointExploreEnv(1, sensing="depth")
