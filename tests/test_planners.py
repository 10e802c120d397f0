"""Planners: PotentialField (seed 000 Baseline-1), EgoGraph (Baseline-2), Greedy (seed 003 III-B)."""

import math

import numpy as np
import pytest

import navrl
from navrl.eval.runner import run_episodes, summarize
from navrl.planners.bearing import BearingOnly
from navrl.planners.ego_graph import EgoGraph, EgoGraphConfig
from navrl.planners.greedy import Greedy, GreedyConfig
from navrl.planners.potential_field import PotentialField, PotentialFieldConfig, gradient_from_attitude
from navrl.robots.grid_yaw import FORWARD, LEFT, RIGHT, GridYawVehicleConfig, attitude

CELL = 0.1
SIDE = 401  # 40 m x 40 m test worlds


def world(heights=None):
    """A stack of one test world: flat unless ``heights`` (SIDE x SIDE) is given."""
    h = np.zeros((SIDE, SIDE), np.float32) if heights is None else heights.astype(np.float32)
    return h[None].copy()


def plane(a, b):
    xs = np.arange(SIDE) * CELL
    return a * xs[None, :] + b * xs[:, None]


def info_on(stack, pose, goal, max_tilt_deg=60.0, new_episode=None):
    """What RoughTerrainEnv.planner_info() gives, for robots on test world 0."""
    pose = np.atleast_2d(np.asarray(pose, np.float64))
    goal = np.atleast_2d(np.asarray(goal, np.float64))
    n = len(pose)
    vehicle = GridYawVehicleConfig()
    return {
        "pose": pose,
        "goal": np.broadcast_to(goal, (n, 2)).copy(),
        "roll": np.zeros(n),
        "pitch": np.zeros(n),
        "new_episode": np.zeros(n, bool) if new_episode is None else np.asarray(new_episode, bool),
        "world": np.zeros(n, np.int64),
        "world_id": np.zeros(n, np.int64),
        "heights": stack,
        "cell_m": CELL,
        "origin": (0.0, 0.0),
        "map_size_m": (SIDE - 1) * CELL,
        "edge_m": vehicle.radius_m,
        "vehicle": vehicle,
        "max_tilt_deg": max_tilt_deg,
        "goal_tolerance_m": 1.0,
    }


def obs_of(roll, pitch, bearing):
    """(N, 3) zero-range observations; scalars broadcast."""
    columns = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, np.float32)) for v in (roll, pitch, bearing)))
    return np.stack(columns, axis=1)


def tilt_on(stack, x, y, yaw):
    x, y, yaw = (np.atleast_1d(np.asarray(v, np.float64)) for v in (x, y, yaw))
    roll, pitch, z = np.empty(len(x)), np.empty(len(x)), np.empty(len(x))
    v = GridYawVehicleConfig()
    attitude(stack, 1 / CELL, 0.0, 0.0, np.zeros(len(x), np.int64), x, y, yaw, v.length_m, v.width_m, roll, pitch, z)
    return roll, pitch


# ---------------------------------------------------------------------------- PotentialField
def test_potential_field_with_alpha_zero_is_bearing_only():
    rng = np.random.default_rng(1)
    bearing = rng.uniform(-np.pi, np.pi, 2000)
    bearing = bearing[np.abs(np.abs(bearing) - math.radians(7.5)) > 1e-4]  # off the tie at half a turn step
    obs = obs_of(rng.uniform(-1, 1, len(bearing)), rng.uniform(-1, 1, len(bearing)), bearing)
    actions = PotentialField({"alpha": 0.0}).act(obs)
    assert actions.dtype == np.int64 and actions.shape == (len(bearing),)
    np.testing.assert_array_equal(actions, BearingOnly().act(obs))
    assert PotentialField().act(obs_of(0, 0, [0.5, -0.5, 0.0])).tolist() == [LEFT, RIGHT, FORWARD]


def test_potential_field_evaluates_the_seed_formula():
    roll, pitch, bearing = 0.3, -0.2, 0.4
    alpha = 0.7
    pf = PotentialField({"alpha": alpha})
    u = pf.potential(obs_of(roll, pitch, bearing))[0]
    g = math.sqrt(math.tan(roll) ** 2 + math.tan(pitch) ** 2)
    for a, dyaw in ((FORWARD, 0.0), (RIGHT, -math.radians(15)), (LEFT, math.radians(15))):
        h = bearing - dyaw
        assert u[a] == pytest.approx(h**2 + alpha * g * math.cos(4 * h), rel=1e-6)


def test_potential_field_turns_off_the_goal_line_on_steep_ground():
    # goal dead ahead: forward costs alpha*g, a 15 deg turn 0.0685 + alpha*g*cos(60 deg)
    steep, level = math.radians(40), 0.0
    pf = PotentialField({"alpha": 1.0})
    assert pf.act(obs_of(level, level, 0.0))[0] == FORWARD
    assert pf.act(obs_of(steep, steep, 0.0))[0] in (LEFT, RIGHT)


def test_gradient_from_attitude_is_the_plane_gradient_at_any_heading():
    a, b = 0.6, -0.35
    stack = world(plane(a, b))
    yaw = np.linspace(-np.pi, np.pi, 25)
    roll, pitch = tilt_on(stack, np.full(25, 20.0), np.full(25, 20.0), yaw)
    np.testing.assert_allclose(gradient_from_attitude(roll, pitch), math.hypot(a, b), rtol=1e-4)


def test_potential_field_accepts_dict_observations_and_rejects_bad_ones():
    state = obs_of([0.1, 0.2], [0.0, -0.1], [0.3, -0.3])
    full = np.concatenate([state, np.ones((2, 3), np.float32)], axis=1)  # immediate-range columns
    pf = PotentialField()
    expected = pf.act(state)
    np.testing.assert_array_equal(pf.act({"state": full, "patch": np.zeros((2, 1, 32, 32))}), expected)
    np.testing.assert_array_equal(pf.act(full), expected)
    with pytest.raises(ValueError, match=r"PotentialField\.act needs observations of shape"):
        pf.act(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="non-finite"):
        pf.act(obs_of(np.nan, 0, 0))


# ---------------------------------------------------------------------------- EgoGraph
def test_ego_graph_enumerates_every_action_sequence():
    eg = EgoGraph({"depth": 5})
    seq = eg.sequences
    assert seq.shape == (243, 5) and len({tuple(r) for r in seq}) == 243
    np.testing.assert_array_equal(seq[:, 0], np.arange(243) // 81)
    assert eg.num_nodes == 3 + 9 + 27 + 81 + 243
    assert eg.name == "ego-graph-d5" and EgoGraph({"depth": 1}).name == "ego-graph-d1"


@pytest.mark.parametrize("depth", [1, 3, 5])
def test_ego_graph_on_flat_ground_drives_at_the_goal_and_turns_toward_it(depth):
    eg = EgoGraph({"depth": depth})
    stack = world()
    pose = [20.0, 20.0, 0.0]
    ahead, behind = [30.0, 20.0], [10.0, 20.01]
    left, right = [20.0, 30.0], [20.0, 10.0]
    actions = [int(eg.act(None, info_on(stack, pose, g))[0]) for g in (ahead, behind, left, right)]
    assert actions[0] == FORWARD
    assert actions[1] in (LEFT, RIGHT)
    assert actions[2:] == [LEFT, RIGHT]
    assert (eg.plan(info_on(stack, pose, ahead)).safe_prefix == depth).all()  # flat: every path safe


def test_ego_graph_avoids_a_cliff_it_can_see():
    x0 = 20.0
    xs = np.arange(SIDE) * CELL
    stack = world(np.broadcast_to(3.0 * np.clip(xs - x0, 0, None), (SIDE, SIDE)))  # 72 deg wall from x0 on
    pose = [x0 - 0.1, 20.0, 0.0]
    goal = [35.0, 20.0]
    _, pitch = tilt_on(stack, x0 + 0.1, 20.0, 0.0)  # where forward would lead
    assert abs(pitch[0]) >= math.radians(60)
    for depth in (1, 5):
        plan = EgoGraph({"depth": depth}).plan(info_on(stack, pose, goal))
        assert plan.actions[0] != FORWARD
        assert plan.safe_prefix[0].max() >= 1
    assert BearingOnly().act(obs_of(0, 0, 0.0))[0] == FORWARD  # which is where bearing-only goes


def test_ego_graph_fallback_takes_the_least_tilted_first_step():
    stack = world(plane(0.5, 0.0))
    pose = [20.0, 20.0, math.radians(10)]
    goal = [20.0, 10.0]  # to the right: the cost alone would turn right
    info = info_on(stack, pose, goal, max_tilt_deg=1.0)  # every node breaks the limit
    plan = EgoGraph({"depth": 3}).plan(info)
    assert (plan.safe_prefix == 0).all()
    assert int(np.argmin(plan.first_tilt[0])) == LEFT
    assert plan.actions[0] == LEFT
    assert EgoGraph({"depth": 3}).act(None, info_on(stack, pose, goal))[0] == RIGHT  # with the real limit


def test_ego_graph_never_takes_an_unsafe_first_step_when_a_safe_one_exists():
    """Checked against the env's own look-ahead (immediate sensing: traversability of each action)."""
    for depth in (1, 5):
        env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=64, sensing="immediate")
        eg = EgoGraph({"depth": depth})
        obs, _ = env.reset(seed=3)
        checked = 0
        for _ in range(80):
            actions = eg.act(obs, env.planner_info())
            ok = obs[:, 3:6] > 0.5
            some = ok.any(axis=1)
            assert ok[np.arange(64), actions][some].all()
            checked += int(some.sum())
            obs, *_ = env.step(actions)
        assert checked > 64 * 70


def test_ego_graph_batch_equals_rows_alone():
    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=16, sensing="zero")
    env.reset(seed=5)
    for _ in range(5):
        env.step(np.zeros(16, np.int64))
    info = env.planner_info()
    for config in ({"depth": 5}, {"depth": 2, "gradient": "point", "goal_weight": 0.5}):
        eg = EgoGraph(config)
        batch = eg.plan(info)
        for i in range(16):
            row = {k: (v[i : i + 1] if k in ("pose", "goal", "world", "new_episode", "roll", "pitch") else v)
                   for k, v in info.items()}  # fmt: skip
            alone = eg.plan(row)
            assert alone.actions[0] == batch.actions[i]
            np.testing.assert_array_equal(alone.cost[0], batch.cost[i])


def test_ego_graph_config_and_input_errors():
    for bad, match in (
        ({"depth": 0}, r"EgoGraphConfig.depth must be in \[1, 8\]"),
        ({"depth": 9}, r"EgoGraphConfig.depth must be in \[1, 8\]"),
        ({"depth": 2.5}, "EgoGraphConfig.depth must be an integer"),
        ({"depth": True}, "EgoGraphConfig.depth must be an integer"),
        ({"alpha": -1.0}, "EgoGraphConfig.alpha must be in"),
        ({"gradient": "slope"}, "EgoGraphConfig.gradient must be one of"),
        ({"goal_weight": float("nan")}, "EgoGraphConfig.goal_weight must be in"),
        ({"deepth": 5}, "EgoGraphConfig has no field 'deepth'"),
    ):
        with pytest.raises(ValueError, match=match):
            EgoGraph(bad)
    assert EgoGraphConfig().depth == 5
    eg = EgoGraph()
    with pytest.raises(ValueError, match="planner_info"):
        eg.act(np.zeros((1, 3)), None)
    info = info_on(world(), [20.0, 20.0, 0.0], [30.0, 20.0])
    with pytest.raises(ValueError, match="needs info keys"):
        eg.act(None, {k: v for k, v in info.items() if k != "heights"})
    with pytest.raises(ValueError, match=r"info\['goal'\] \(N, 2\)"):
        eg.act(None, {**info, "goal": np.zeros((2, 2))})


# ---------------------------------------------------------------------------- Greedy
def gps(xy, new=False):
    xy = np.atleast_2d(np.asarray(xy, np.float64))
    return {"pose": np.concatenate([xy, np.zeros((len(xy), 1))], axis=1), "new_episode": np.full(len(xy), new)}


def test_greedy_heading_control_uses_half_a_turn_step():
    g = Greedy()
    obs = obs_of(0, 0, np.radians([10.0, -10.0, 5.0, -5.0]))
    xy = np.arange(8.0).reshape(4, 2)
    assert g.act(obs, gps(xy, True)).tolist() == [LEFT, RIGHT, FORWARD, FORWARD]
    assert Greedy({"heading_threshold_deg": 1.0}).act(obs, gps(xy, True)).tolist() == [LEFT, RIGHT, LEFT, RIGHT]


def test_greedy_recovery_turns_away_from_the_uphill_side():
    g = Greedy()  # inclination threshold 50 deg
    steep, mild = math.radians(55), math.radians(40)
    roll = [steep, -steep, 0.0, 0.0, mild, mild]
    pitch = [0.0, 0.0, steep, -steep, 0.0, mild]
    bearing = [0.0, 0.0, -0.3, 0.3, 0.0, 0.5]
    actions = g.act(obs_of(roll, pitch, bearing), gps(np.zeros((6, 2)), True))
    # left side up -> right; right side up -> left; pure pitch -> the goal's side; below threshold -> heading
    assert actions.tolist() == [RIGHT, LEFT, RIGHT, LEFT, FORWARD, LEFT]
    level = Greedy({"recovery": "level"})
    # ground rising 30 deg left of the heading (gradient 2 in body axes: pitch 60 deg nose up): turning
    # right puts the slope at 45 deg, where the footprint tilts least; left would face it more
    gf, gl = 2 * math.cos(math.radians(30)), 2 * math.sin(math.radians(30))
    obs = obs_of(math.atan(gl), -math.atan(gf), 0.0)
    assert level.act(obs, gps([0.0, 0.0], True))[0] == RIGHT


def test_greedy_escapes_when_stuck_and_forgets_on_a_new_episode():
    c = GreedyConfig(stuck_window=6, stuck_distance_m=0.5, escape_turn_steps=3, escape_forward_steps=4)
    g = Greedy(c)
    obs = obs_of(0, 0, -0.5)  # goal to the right: heading control says RIGHT
    actions = [int(g.act(obs, gps([5.0, 5.0], new=(k == 0)))[0]) for k in range(20)]
    # 6 steps to fill the window, then the escape: 3 turns (left on level ground), 4 forward
    assert actions[:6] == [RIGHT] * 6
    assert actions[6:9] == [LEFT] * 3
    assert actions[9:13] == [FORWARD] * 4
    # the window starts afresh after the escape: 6 more steps, then a second escape
    assert actions[13:19] == [RIGHT] * 6
    assert actions[19] == LEFT
    assert g.escapes[0] == 2
    g2 = Greedy(c)
    for k in range(8):  # into the escape turn
        g2.act(obs, gps([5.0, 5.0], new=(k == 0)))
    assert g2.act(obs, gps([5.0, 5.0], new=True))[0] == RIGHT and g2.escapes[0] == 0
    moving = Greedy(c)
    for k in range(40):  # 0.2 m per step: never stuck
        assert moving.act(obs_of(0, 0, 0.0), gps([0.2 * k, 0.0], new=(k == 0)))[0] == FORWARD
    assert moving.escapes[0] == 0


def test_greedy_batch_equals_rows_alone():
    rng = np.random.default_rng(7)
    n, steps = 5, 60
    c = {"stuck_window": 5, "escape_turn_steps": 2, "escape_forward_steps": 3}
    roll = rng.normal(0, 0.6, (steps, n))
    pitch = rng.normal(0, 0.6, (steps, n))
    bearing = rng.uniform(-np.pi, np.pi, (steps, n))
    xy = np.cumsum(rng.normal(0, 0.05, (steps, n, 2)), axis=0)
    new = rng.random((steps, n)) < 0.05
    new[0] = True
    batch, alone = Greedy(c), [Greedy(c) for _ in range(n)]
    for t in range(steps):
        info = {"pose": np.concatenate([xy[t], np.zeros((n, 1))], 1), "new_episode": new[t]}
        a = batch.act(obs_of(roll[t], pitch[t], bearing[t]), info)
        for i in range(n):
            row = {"pose": info["pose"][i : i + 1], "new_episode": new[t, i : i + 1]}
            assert alone[i].act(obs_of(roll[t, i], pitch[t, i], bearing[t, i]), row)[0] == a[i]
    assert batch.escapes.sum() > 0  # the sequences did exercise the escape


def test_greedy_config_and_input_errors():
    for bad, match in (
        ({"heading_threshold_deg": -1.0}, "GreedyConfig.heading_threshold_deg must be in"),
        ({"inclination_threshold_deg": 0.0}, "GreedyConfig.inclination_threshold_deg must be in"),
        ({"stuck_window": 0}, "GreedyConfig.stuck_window must be in"),
        ({"stuck_window": 2.0}, "GreedyConfig.stuck_window must be an integer"),
        ({"stuck_distance_m": -0.1}, "GreedyConfig.stuck_distance_m must be in"),
        ({"escape_turn_steps": -1}, "GreedyConfig.escape_turn_steps must be in"),
        ({"escape_forward_steps": 1001}, "GreedyConfig.escape_forward_steps must be in"),
        ({"recovery": "up"}, "GreedyConfig.recovery must be one of"),
        ({"turn_step_deg": 0.0}, "GreedyConfig.turn_step_deg must be in"),
    ):
        with pytest.raises(ValueError, match=match):
            Greedy(bad)
    for bad, match in (({"alpha": -0.1}, "PotentialFieldConfig.alpha must be in"),
                       ({"turn_step_deg": 200.0}, "PotentialFieldConfig.turn_step_deg must be in")):  # fmt: skip
        with pytest.raises(ValueError, match=match):
            PotentialField(bad)
    assert PotentialFieldConfig().alpha == 0.1 and GreedyConfig().inclination_threshold_deg == 50.0
    with pytest.raises(ValueError, match=r"Greedy\.act needs info"):
        Greedy().act(obs_of(0, 0, 0), None)
    with pytest.raises(ValueError, match="for N = 2 observations"):
        Greedy().act(obs_of([0, 0], 0, 0), gps([0.0, 0.0]))


# ---------------------------------------------------------------------------- through the runner
def _success(policy, sensing):
    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=50, sensing=sensing)
    return summarize(run_episodes(env, policy, 50, seed=0))


def test_planners_through_the_runner():
    """50 test episodes (seed 0). Measured when written: bearing-only 62 %, potential field 64 %,
    greedy 56 %, ego-graph depth 1 80 %, depth 5 94 % (200 episodes: 58.5 / 58.5 / 53.5 / 76 / 95)."""
    bearing = _success(BearingOnly(), "zero")
    pf = _success(PotentialField(), "zero")
    greedy = _success(Greedy(), "zero")
    d1 = _success(EgoGraph({"depth": 1}), "immediate")
    d5 = _success(EgoGraph({"depth": 5}), "local-ahead")
    # zero-range planners: about bearing-only (the tilt under the wheels warns too late)
    assert abs(pf["success_pct"] - bearing["success_pct"]) <= 12
    assert abs(greedy["success_pct"] - bearing["success_pct"]) <= 16
    assert greedy["timeout_pct"] <= 6 and greedy["off_map_pct"] == 0
    # seeing further helps: depth 5 > depth 1 > bearing-only, by clear margins
    assert d1["success_pct"] >= bearing["success_pct"] + 8
    assert d5["success_pct"] >= d1["success_pct"] + 6
    assert d5["success_pct"] >= 85 and d5["tip_over_pct"] <= 12
    for s in (pf, greedy, d1, d5):
        assert s["episodes"] == 50
