"""navrl/LidarNav-v0 (seed 002): API conformance, kinematics, rewards, lidar against shapely, down-sampling, seeding."""

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
import shapely
from gymnasium.utils.env_checker import check_env as gym_check_env
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import navrl
from lockstep import assert_rows_are_singles
from navrl.core.single import SingleEnv
from navrl.envs.lidar_nav import SCENARIOS, LidarNavEnv
from navrl.robots.unicycle import clip_to_bounds, unicycle_step
from navrl.sensors.lidar2d import Lidar2DConfig, cast_rays, downsample, downsample_params
from navrl.worlds.occupancy import OccupancyWorldConfig, obstacle_cells, rasterize, rects_m

ENV_ID = "navrl/LidarNav-v0"


# ---------------------------------------------------------------------- API conformance
@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_gymnasium_check_env_and_render(scenario):
    env = gym.make(ENV_ID, scenario=scenario, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)
        gym_check_env(env.unwrapped, skip_render_check=False)
    env.reset(seed=1)
    frame = env.unwrapped.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    red = (frame[..., 0] > 200) & (frame[..., 1] < 60)
    assert red.sum() > 50  # the beams are drawn


def test_scenarios_set_beams_and_obstacles():
    expected = {"no-obstacles": (10, 0), "range-15": (10, 15), "lidar-15": (10 * 10, 15), "lidar-15-down-10": (10, 15)}
    for scenario, (columns, obstacles) in expected.items():
        env = LidarNavEnv(scenario=scenario)
        assert env.single_observation_space.shape == (5 + columns,)
        assert env.config.world.obstacles == obstacles
        obs, _ = env.reset(seed=0)
        assert obs.shape == (1, 5 + columns)
        assert int(env.grids.sum() > 0) == int(obstacles > 0)
    assert LidarNavEnv(scenario="lidar-15-down-10").config.lidar.num_beams == 100


def test_sb3_check_env():
    sb3_check_env(gym.make(ENV_ID, scenario="range-15"), warn=False)


def _rollout(env, actions, copy_at=None):
    obs, _ = env.reset(seed=7)
    out, clone = [obs], None
    for t, a in enumerate(actions):
        if t == copy_at:
            clone = pickle.loads(pickle.dumps(env))
        obs, r, term, trunc, _ = env.step(a)
        out.append((obs, r, term, trunc))
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs)
    return out, clone


def test_same_seed_same_rollout_and_pickle_round_trip():
    space = gym.make(ENV_ID).action_space
    space.seed(3)
    actions = [space.sample() for _ in range(150)]
    kwargs = {"max_episode_steps": 40}
    first, clone = _rollout(gym.make(ENV_ID, **kwargs), actions, copy_at=60)
    second, _ = _rollout(gym.make(ENV_ID, **kwargs), actions)
    assert len(first) == len(second) > len(actions)  # some episodes ended
    for a, b in zip(first, second, strict=True):
        if isinstance(a, tuple):
            np.testing.assert_array_equal(a[0], b[0])
            assert a[1:] == b[1:]
        else:
            np.testing.assert_array_equal(a, b)
    original = gym.make(ENV_ID, **kwargs)
    original.reset(seed=7)
    for a in actions[:60]:
        _, _, term, trunc, _ = original.step(a)
        if term or trunc:
            original.reset()
    for a in actions[60:]:
        o1, r1, te1, tr1, _ = original.step(a)
        o2, r2, te2, tr2, _ = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert (r1, te1, tr1) == (r2, te2, tr2)
        if te1 or tr1:
            np.testing.assert_array_equal(original.reset()[0], clone.reset()[0])


def test_row_i_of_a_batch_is_a_single_env_seeded_s_plus_i():
    n, seed, steps = 4, 11, 120
    options = {"scenario": "range-15", "max_episode_steps": 25}
    batch = LidarNavEnv(num_envs=n, **options)
    singles = [SingleEnv(LidarNavEnv(num_envs=1, **options)) for _ in range(n)]
    rng = np.random.default_rng(0)
    actions = np.stack([rng.uniform(0, 1, (steps, n)), rng.uniform(-1, 1, (steps, n))], -1).astype(np.float32)
    ended = assert_rows_are_singles(batch, singles, actions, seed)
    assert ended >= n * (steps // 25)


def test_vector_and_sb3_faces():
    env = navrl.make_vec(ENV_ID, num_envs=3, scenario="lidar-15-down-10")
    assert isinstance(env, LidarNavEnv)
    assert env.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3, 15) and env.observation_space.contains(obs)
    venv = navrl.make_sb3_vec(ENV_ID, num_envs=8, scenario="range-15", max_episode_steps=20)
    venv.seed(5)
    venv.reset()
    seen = 0
    for _ in range(21):
        obs, rewards, dones, infos = venv.step(np.tile(np.array([[1.0, 0.3]], np.float32), (8, 1)))
        assert rewards.dtype == np.float32 and obs.shape == (8, 15)
        for i in np.flatnonzero(dones):
            seen += 1
            assert infos[i]["terminal_observation"].shape == (15,)
            assert infos[i]["outcome"] in ("success", "collision", "out_of_bounds", "timeout")
            assert infos[i]["TimeLimit.truncated"] == (infos[i]["outcome"] == "timeout")
    assert seen >= 8


# ---------------------------------------------------------------------- kinematics (eqs. 3.3-3.7)
def test_unicycle_turns_first_then_moves_along_the_new_heading():
    x, y, theta = unicycle_step(
        np.array([1.0]), np.array([2.0]), np.array([0.5]), np.array([0.8]), np.array([-1.0]), 0.25
    )
    th = 0.5 - 0.25
    assert theta[0] == pytest.approx(th)
    assert x[0] == pytest.approx(1.0 + 0.8 * math.cos(th) * 0.25)
    assert y[0] == pytest.approx(2.0 + 0.8 * math.sin(th) * 0.25)
    _, _, wrapped = unicycle_step(
        np.zeros(2), np.zeros(2), np.array([3.1, -3.1]), np.zeros(2), np.array([1.0, -1.0]), 0.1
    )
    np.testing.assert_allclose(wrapped, [3.2 - 2 * math.pi, -3.2 + 2 * math.pi])
    assert np.all((wrapped >= -math.pi) & (wrapped < math.pi))
    cx, cy, inside = clip_to_bounds(np.array([29.9, 0.0]), np.array([0.0, -31.0]), (-30, -30, 30, 30), 0.2)
    np.testing.assert_allclose(cx, [29.8, 0.0])
    np.testing.assert_allclose(cy, [0.0, -29.8])
    assert not inside.any()


def test_env_step_follows_the_kinematics_and_reports_the_command():
    env = LidarNavEnv(scenario="no-obstacles", vehicle={"step_duration_s": 0.5})
    env.reset(seed=0, options={"start": (-15.0, 5.0, 1.0)})
    obs, *_ = env.step(np.array([[0.6, 0.4]], np.float32))
    th = 1.0 + 0.4 * 0.5
    np.testing.assert_allclose(obs[0, :5], [-15 + 0.6 * math.cos(th) * 0.5, 5 + 0.6 * math.sin(th) * 0.5, th, 0.6, 0.4],
                               rtol=1e-6)  # fmt: skip


# ---------------------------------------------------------------------- rewards and episode ends (3.1.2)
def _run(env, start, action, steps):
    env.reset(seed=0, options={"start": start, "world": 3})
    total = []
    for _ in range(steps):
        _obs, r, term, trunc, info = env.step(np.array([action], np.float32))
        total.append(float(r[0]))
        if term[0] or trunc[0]:
            return total, term[0], trunc[0], info["final_info"]
    raise AssertionError("episode did not end")


def test_reward_on_success_out_of_bounds_and_timeout():
    env = LidarNavEnv(scenario="no-obstacles")
    rewards, term, _, final = _run(env, (1.5, 0.0, math.pi), (1.0, 0.0), 5)
    assert rewards == [-1.0, -1.0, 99.0] and term and final["outcome"][0] == "success" and final["is_success"][0]
    rewards, term, _, final = _run(env, (29.5, 0.0, 0.0), (1.0, 0.0), 5)
    assert rewards == [-1.0, -51.0] and term and final["outcome"][0] == "out_of_bounds"
    assert final["final_pose"][0, 0] == pytest.approx(29.8)  # clipped back onto the map (eq. 3.6)
    env = LidarNavEnv(scenario="no-obstacles", max_episode_steps=3)
    rewards, term, trunc, final = _run(env, (15.0, 0.0, 0.0), (0.0, 0.0), 5)
    assert rewards == [-1.0, -1.0, -51.0] and trunc and not term and final["outcome"][0] == "timeout"
    assert final["episode_return"][0] == pytest.approx(-53.0)


def test_reward_on_collision_and_its_terms():
    env = LidarNavEnv(scenario="lidar-15")
    env.reset(seed=0, options={"world": 3})
    for ix0, iy0, _, iy1 in env.obstacles[0]:
        x, y = ix0 * 0.5 - 30 - 0.5, (iy0 + iy1) * 0.25 - 30
        if env.worlds.free(np.array([0]), np.array([x]), np.array([y]), env.robot.radius_m)[0] and math.hypot(x, y) > 3:
            break
    env.reset(seed=0, options={"world": 3, "start": (x, y, 0.0)})
    _, r, term, _, info = env.step(np.array([[1.0, 0.0]], np.float32))  # 0.3 m from the face: clear
    assert r[0] == -1.0 and not term[0]
    _, r, term, _, info = env.step(np.array([[1.0, 0.0]], np.float32))  # 0.1 m: the 0.2 m disc touches
    assert r[0] == -101.0 and term[0] and info["final_info"]["outcome"][0] == "collision"
    assert env.reward_terms["collision"][0] == -100.0 and env.reward_terms["step"][0] == -1.0


def test_starts_keep_the_paddings_and_worlds_are_fixed_by_id():
    env = LidarNavEnv(num_envs=256)
    env.reset(seed=4)
    xy = env.pose[:, :2]
    assert np.all(np.abs(xy) <= 27.0) and np.all(np.hypot(*xy.T) >= 10.0)
    assert env.worlds.free(np.arange(256), xy[:, 0].copy(), xy[:, 1].copy(), env.robot.radius_m).all()
    assert len(set(env.world_id.tolist())) == 256
    world = OccupancyWorldConfig()
    a, b = obstacle_cells(world, 12, (0.0, 0.0)), obstacle_cells(world, 12, (0.0, 0.0))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, obstacle_cells(world, 13, (0.0, 0.0)))
    rects = rects_m(world, a)
    dx = np.maximum(np.maximum(rects[:, 0], 0), -rects[:, 2])
    dy = np.maximum(np.maximum(rects[:, 1], 0), -rects[:, 3])
    assert np.all(np.hypot(dx, dy) >= world.clear_radius_m)  # every world leaves the goal free
    sides = rects[:, 2:] - rects[:, :2]
    assert np.all((sides >= 1.0) & (sides <= 4.0))


# ---------------------------------------------------------------------- lidar against exact geometry
WORLD = OccupancyWorldConfig()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    world_id=st.integers(0, 10_000),
    which=st.integers(0, 14),
    offset=st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
    theta=st.floats(-math.pi, math.pi, exclude_max=True),
    beams=st.sampled_from([10, 100, 37]),
)
def test_lidar_matches_exact_ray_rectangle_intersection(world_id, which, offset, theta, beams):
    cells = obstacle_cells(WORLD, world_id, (0.0, 0.0))
    rects = rects_m(WORLD, cells)
    x = float(np.clip(0.5 * (rects[which, 0] + rects[which, 2]) + offset[0], -29.9, 29.9))
    y = float(np.clip(0.5 * (rects[which, 1] + rects[which, 3]) + offset[1], -29.9, 29.9))
    for v in (x, y):  # a ray along a cell boundary grazes rectangles: a tie of zero measure
        assume(abs(v / 0.5 - round(v / 0.5)) > 1e-6)
    union = shapely.union_all([shapely.box(*r) for r in rects])
    assume(not union.contains(shapely.Point(x, y)))
    grids = np.zeros((1, *WORLD.shape), np.uint8)
    rasterize(grids, np.array([0]), cells[None])
    lidar = Lidar2DConfig(num_beams=beams)
    angles = lidar.beam_angles()
    out = np.empty((1, beams), np.float32)
    cast_rays(grids, -30.0, -30.0, 0.5, np.array([0]), np.array([x]), np.array([y]), np.array([theta]),
              np.cos(angles), np.sin(angles), 5.0, out)  # fmt: skip
    origin = shapely.Point(x, y)
    for j, alpha in enumerate(angles):
        end = (x + 5.0 * math.cos(theta + alpha), y + 5.0 * math.sin(theta + alpha))
        hit = union.intersection(shapely.LineString([(x, y), end]))
        expected = -1.0 if hit.is_empty else origin.distance(hit)
        assume(abs(expected - 5.0) > 1e-6)  # exactly at the range limit
        assert (out[0, j] == -1.0) == (expected == -1.0), (j, out[0, j], expected)
        # Obstacles lie on cell boundaries, so the traversal is exact (the issue asks for half a cell).
        assert abs(out[0, j] - expected) < 1e-4, (j, out[0, j], expected)
        assert out[0, j] <= 5.0


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), steps=st.integers(1, 30))
def test_observed_ranges_stay_within_the_lidar_limits(seed, steps):
    env = LidarNavEnv(num_envs=4)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        a = np.stack([rng.uniform(0, 1, 4), rng.uniform(-1, 1, 4)], 1).astype(np.float32)
        obs, *_ = env.step(a)
    lidar = obs[:, 5:]
    assert np.all((lidar == -1.0) | ((lidar >= 0.0) & (lidar <= 5.0)))
    assert env.observation_space.contains(obs)


# ---------------------------------------------------------------------- down-sampling (3.1.6, Code A.1)
def test_downsample_params_follow_code_a1():
    assert downsample_params(100, 36.0) == (10, 10)
    assert downsample_params(100, 3.6) == (1, 100)
    assert downsample_params(100, 50.0) == (14, 8)  # ceil(50 / 3.6) = 14, ceil(100 / 14) = 8
    assert downsample_params(10, 360.0) == (10, 1)
    with pytest.raises(ValueError, match=r"not finer than the sensor's resolution 360 / 100"):
        downsample_params(100, 1.0)
    with pytest.raises(ValueError, match="must be in"):
        downsample_params(100, float("nan"))
    with pytest.raises(ValueError, match="downsample_resolution_deg"):
        Lidar2DConfig(num_beams=10, downsample_resolution_deg=10.0)


def test_downsample_min_pools_with_minus_one_as_no_hit():
    scan = np.array([-1, 3.0, 2.5, -1, -1, -1, 4.0, 7.0, -1, 0.4, 6.0, 5.0], np.float32)  # 12 beams, 30 deg
    out = downsample(scan, 90.0, max_range=5.0)  # factor 3: 4 sectors
    np.testing.assert_array_equal(out, np.float32([2.5, -1.0, 4.0, 0.4]))
    out = downsample(scan, 150.0, max_range=5.0)  # factor 5: sectors of 5, 5 and 2 beams
    np.testing.assert_array_equal(out, np.float32([2.5, 0.4, -1.0]))  # last sector: 6 and 5 reach max range -> no hit
    batch = downsample(np.stack([scan, np.full(12, -1, np.float32)]), 90.0, 5.0)
    np.testing.assert_array_equal(batch[1], [-1, -1, -1, -1])


def test_env_downsampled_scan_is_the_pooled_raw_scan():
    env = LidarNavEnv(num_envs=64, scenario="lidar-15-down-10")
    obs, _ = env.reset(seed=2)
    for _ in range(5):
        obs, *_ = env.step(np.tile(np.array([[0.5, 0.2]], np.float32), (64, 1)))
    np.testing.assert_array_equal(obs[:, 5:], downsample(env.ranges, 36.0, 5.0))
    assert (obs[:, 5:] > 0).any()  # some robots see obstacles
    np.testing.assert_allclose(env.planner_info()["lidar_angles"], np.radians(16.2 + 36 * np.arange(10)))


# ---------------------------------------------------------------------- bad input
def test_bad_configuration_and_input_fail_with_the_field_named():
    with pytest.raises(ValueError, match="scenario must be one of"):
        LidarNavEnv(scenario="lidar-9")
    with pytest.raises(ValueError, match=r"LidarNavConfig\.sensing must be one of"):
        LidarNavEnv(sensing="sonar")
    with pytest.raises(ValueError, match=r"OccupancyWorldConfig.obstacles must be an integer in \[0, 200\]; got -1"):
        LidarNavEnv(world={"obstacles": -1})
    with pytest.raises(ValueError, match=r"UnicycleConfig\.radius_m"):
        LidarNavEnv(vehicle={"radius_m": 0.0})
    with pytest.raises(ValueError, match=r"Lidar2DConfig\.num_beams"):
        LidarNavEnv(sensing="custom", lidar={"num_beams": 0})
    with pytest.raises(ValueError, match="whole number"):
        OccupancyWorldConfig(resolution_m=0.7)
    with pytest.raises(ValueError, match="has no field 'beams'"):
        LidarNavEnv(lidar={"beams": 3})
    env = LidarNavEnv(num_envs=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must have shape \(2, 2\)"):
        env.step(np.zeros(2, np.float32))
    with pytest.raises(ValueError, match="outside the action space"):
        env.step(np.array([[2.0, 0.0], [0.0, 0.0]], np.float32))
    with pytest.raises(ValueError, match="is off the map or on an obstacle"):
        env.reset(options={"start": (40.0, 0.0, 0.0)})
    with pytest.raises(ValueError, match="goal_xy"):
        env.reset(options={"goal": (5.0, 5.0)})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"obstacles": 3})
    custom = LidarNavEnv(sensing="custom", lidar={"num_beams": 24, "downsample_resolution_deg": 45.0})
    assert custom.single_observation_space.shape == (5 + 8,)


# ---------------------------------------------------------------------- DWA baseline and the test set
def test_dwa_reads_no_map_keeps_its_window_and_reaches_the_goal():
    from navrl.eval.runner import run_episodes
    from navrl.planners.dwa import DWA
    from navrl.planners.registry import make_planner

    planner, sensing = make_planner("dwa")
    assert isinstance(planner, DWA) and sensing == "lidar-100"
    env = LidarNavEnv(num_envs=16, scenario="lidar-15")
    obs, _ = env.reset(seed=5)
    for _ in range(30):
        info = {k: v for k, v in env.planner_info().items() if k not in ("grids", "resolution_m")}  # no map
        before = env.velocity.copy()
        actions = planner.act(obs, info)
        assert env.single_action_space.contains(actions[0])
        assert np.all(np.abs(actions[:, 0] - before[:, 0]) <= 1.0 * 0.2 + 1e-6)  # v window: accel * dt
        obs, *_ = env.step(actions)
    records = run_episodes(LidarNavEnv(num_envs=20, scenario="lidar-15"), DWA(), 20, seed=1)
    outcomes = [r.outcome for r in records]
    assert outcomes.count("success") >= 15 and outcomes.count("collision") <= 1, outcomes
    records = run_episodes(LidarNavEnv(num_envs=8, scenario="no-obstacles"), DWA(), 8, seed=1)
    assert all(r.outcome == "success" for r in records)


def test_dwa_rejects_observations_without_the_env_info():
    from navrl.planners.dwa import DWA, DWAConfig

    with pytest.raises(ValueError, match="planner_info"):
        DWA().act(np.zeros((1, 15), np.float32))
    with pytest.raises(ValueError, match=r"DWAConfig\.v_samples must be an integer"):
        DWAConfig(v_samples=0)


def test_lidar_nav_100_is_regenerated_byte_for_byte_and_runs_in_evaluate():
    import dataclasses

    from navrl.eval.evaluate import evaluate
    from navrl.eval.test_sets import generate_test_set, load_test_set, shipped_path
    from navrl.planners.dwa import DWA

    ts = generate_test_set("lidar-nav-100")
    assert ts.to_json() == shipped_path("lidar-nav-100").read_text()
    shipped = load_test_set("lidar-nav-100")
    starts = np.array([c.start for c in shipped.cases])
    assert len(shipped.cases) == 100 and shipped.worlds == list(range(10))
    assert np.all(np.abs(starts[:, :2]) <= 27.0) and np.all(np.hypot(*starts[:, :2].T) >= 10.0)
    assert all(c.goal == (0.0, 0.0) for c in shipped.cases)
    few = dataclasses.replace(shipped, cases=shipped.cases[:6])
    ev = evaluate(DWA(), few, sensing="range-10", overrides={"scenario": "no-obstacles"})
    assert [r.outcome for r in ev.records] == ["success"] * 6
    assert all(r.travelled_distance_m >= r.planned_distance_m - 1.0 for r in ev.records)  # 1 m goal radius
    assert all(r.time_s == pytest.approx(0.2 * r.steps) for r in ev.records)
    from navrl.eval.tables import SEED002

    row = SEED002.rows([ev], ENV_ID)[0]
    assert row["scenario"] == "no-obstacles" and row["method"] == "DWA" and row["cases"] == 6
    assert row["success_pct"] == 100.0 and row["collision_pct"] == row["timeout_pct"] == 0.0
    assert row["out_of_bounds_pct"] == 0.0 and "stuck_pct" not in row  # a stuck robot counts as a timeout
    assert row["path_length_m"] == pytest.approx(np.mean([r.travelled_distance_m for r in ev.records]))
    assert row["success_ci95"][1] == 100.0 and 50 < row["success_ci95"][0] < 65  # Wilson: 6 of 6


def test_optional_progress_term_pays_the_approach():
    env = LidarNavEnv(scenario="no-obstacles", progress_reward=2.0)
    env.reset(seed=0, options={"start": (5.0, 0.0, math.pi)})
    _, r, *_ = env.step(np.array([[1.0, 0.0]], np.float32))  # 0.2 m closer
    assert r[0] == pytest.approx(-1.0 + 2.0 * 0.2, abs=1e-5)
    assert env.reward_terms["progress"][0] == pytest.approx(0.4, abs=1e-5)
    assert LidarNavEnv().config.progress_reward == 0.0  # seed 002's sparse reward by default


def test_goal_frame_features_and_a_tiny_sac_run():
    import torch
    from stable_baselines3 import SAC

    from navrl.agents.lidar_features import GoalFrameFeatures

    env = LidarNavEnv(scenario="range-15")
    features = GoalFrameFeatures(env.single_observation_space)
    obs = np.zeros((1, 15), np.float32)
    obs[0, :5] = [3.0, 4.0, 0.5, 0.7, -0.2]
    obs[0, 5:] = -1.0
    obs[0, 6] = 2.5
    out = features(torch.as_tensor(obs))[0].numpy()
    bearing = math.atan2(-4.0, -3.0) - 0.5
    np.testing.assert_allclose(out[:7], [5 / 30, math.cos(bearing), math.sin(bearing), math.cos(0.5), math.sin(0.5),
                                         0.7, -0.2], rtol=1e-5)  # fmt: skip
    assert out[7] == 1.0 and out[8] == pytest.approx(0.5)  # no hit -> max range; 2.5 m of 5 m
    venv = navrl.make_sb3_vec(ENV_ID, num_envs=4, scenario="range-15")
    model = SAC("MlpPolicy", venv, learning_starts=16, batch_size=16, device="cpu", seed=0,
                policy_kwargs={"net_arch": [16], "features_extractor_class": GoalFrameFeatures})  # fmt: skip
    model.learn(64)
    assert model.num_timesteps >= 64


def test_shipped_lidar_nav_agents_load_and_act():
    from navrl.agents.agent_file import AgentPolicy, shipped_agents

    names = [name for name in shipped_agents() if name.startswith("lidar-nav-")]  # lidar-nav-ALGO-SCENARIO
    scenarios = {n.split("-", 3)[3] for n in names}
    assert scenarios == set(SCENARIOS), names
    for name in names:
        policy = AgentPolicy(name)
        scenario = name.split("-", 3)[3]
        env = LidarNavEnv(num_envs=3, scenario=scenario)
        policy.check_env(ENV_ID, env.single_observation_space)
        obs, _ = env.reset(seed=0)
        actions = policy.act(obs, env.planner_info())
        assert env.action_space.contains(np.asarray(actions, np.float32))


@pytest.mark.parametrize("scenario", ["lidar-15", "lidar-15-down-10"])
def test_committed_lidar_nav_table_regenerates(scenario):
    """The committed rows of the 15-obstacle lidar scenarios are what their agents and DWA give now."""
    import json
    from pathlib import Path

    from navrl.agents.agent_file import AgentPolicy
    from navrl.envs.lidar_nav import SCENARIOS
    from navrl.eval.evaluate import evaluate
    from navrl.eval.tables import SEED002
    from navrl.eval.test_sets import load_test_set
    from navrl.planners.dwa import DWA

    committed = json.loads((Path(__file__).parents[1] / "results" / "lidar-nav-100" / "results.json").read_text())
    assert committed["command"].startswith("navrl eval --test-set lidar-nav-100 --scenario no-obstacles")
    rows = [r for r in committed["seed002"] if r["scenario"] == scenario]
    assert {r["method"] for r in rows} == {"SAC", "PPO", "DWA"}
    test_set = load_test_set("lidar-nav-100")
    evaluations = []
    for row in rows:
        policy = AgentPolicy(row["agent"]) if row["agent"] else DWA()
        ev = evaluate(policy, test_set, sensing=SCENARIOS[scenario]["sensing"], overrides={"scenario": scenario})
        evaluations.append(ev)
    for row, fresh in zip(rows, SEED002.rows(evaluations, ENV_ID), strict=True):
        for key in ("success_pct", "collision_pct", "out_of_bounds_pct", "timeout_pct", "success_ci95", "paired"):
            assert fresh[key] == row[key], (row["method"], key)
        # Counts are exact; the continuous agents' paths differ in the last float bits across CPUs (torch's
        # kernels: 4e-9 relative on an AMD EPYC against the machine that wrote the table), so means get 1e-6.
        assert fresh["path_length_m"] == pytest.approx(row["path_length_m"], rel=1e-6), row["method"]
        assert fresh["time_to_goal_s"] == pytest.approx(row["time_to_goal_s"], rel=1e-6), row["method"]
