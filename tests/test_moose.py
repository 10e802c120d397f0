"""navrl/Moose-v0 (issue 6): conformance, motion model, lidar, reward, terminations, seeding, bad input."""

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from hypothesis import given, settings
from hypothesis import strategies as st
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import navrl
from lockstep import assert_rows_are_singles
from navrl.core.single import SingleEnv
from navrl.envs.moose import SENSING, MooseEnv
from navrl.robots.diff_drive import DiffDriveConfig, drive
from navrl.sensors.lidar3d import Lidar3DConfig, cast_lidar, rotation
from navrl.worlds.generators import PerlinConfig, TerrainConfig, generate_terrain

ID = "navrl/Moose-v0"
SMALL = {"terrain": {"size_m": 60.0}, "goal_distance_m": (10.0, 30.0), "pool": {"size": 2}}
FLAT = {"terrain": {"size_m": 60.0, "perlin": {"amplitude_m": 0.0}}, "goal_distance_m": (10.0, 30.0)}


def flat_env(heights=None, **overrides):
    """One robot on a 60 m flat world (or on ``heights``, 61 x 61 points 1 m apart), start and goal given."""
    options = {**FLAT, "sensing": "zero", **overrides}
    env = MooseEnv(num_envs=1, **options)
    env.reset(seed=0, options={"world": 0, "start": (10.0, 30.0, 0.0), "goal": (40.0, 30.0)})
    if heights is not None:
        env.pool.stack[env.world[0]] = heights
    return env


def place(env, start, goal):
    obs, _ = env.reset(options={"world": 0, "start": start, "goal": goal})
    return obs


def plane(gx=0.0, gy=0.0, n=61):
    """Heights of the plane z = gx * x + gy * y on an n x n grid of 1 m cells."""
    xs = np.arange(n, dtype=np.float32)
    return (gx * xs[None, :] + gy * xs[:, None]).astype(np.float32)


# ---------------------------------------------------------------------------------------- faces


@pytest.mark.parametrize("sensing", SENSING)
def test_gymnasium_and_sb3_check_env(sensing):
    env = gym.make(ID, sensing=sensing, render_mode="rgb_array", **SMALL)
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)
        gym_check_env(env.unwrapped, skip_render_check=False)
    frame_px = env.unwrapped.render()
    assert frame_px.ndim == 3 and frame_px.dtype == np.uint8 and frame_px.std() > 0
    sb3_check_env(gym.make(ID, sensing=sensing, **SMALL), warn=False)
    columns = (6 if sensing.endswith("-body") else 9) + (64 if sensing.startswith("lidar") else 0)
    assert env.observation_space.shape == (columns,)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)


def test_registered_with_the_600_s_time_limit_and_vector_faces():
    spec = gym.spec(ID)
    assert ID in navrl.ENV_IDS and spec.max_episode_steps == 1500 and spec.vector_entry_point is not None
    assert 1500 * DiffDriveConfig().step_duration_s == pytest.approx(600.0)
    env = gym.make_vec(ID, num_envs=3, vectorization_mode="vector_entry_point", **SMALL)
    assert isinstance(env, MooseEnv)
    assert env.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3, 73) and env.observation_space.contains(obs)
    np.testing.assert_array_equal(navrl.make_vec(ID, num_envs=3, **SMALL).reset(seed=0)[0], obs)
    venv = navrl.make_sb3_vec(ID, num_envs=4, max_episode_steps=20, **SMALL)
    venv.seed(3)
    venv.reset()
    for _ in range(20):
        _, _, dones, infos = venv.step(np.ones((4, 2), np.float32))
    assert dones.all() and all(info["TimeLimit.truncated"] or info["outcome"] != "timeout" for info in infos)
    assert all(info["terminal_observation"].shape == (73,) for info in infos)


def test_same_seed_same_rollout_and_pickle_round_trip():
    def rollout(env, actions, clone_at=None):
        out, clone = [env.reset(seed=4)[0]], None
        for t, a in enumerate(actions):
            if t == clone_at:
                clone = pickle.loads(pickle.dumps(env))
            obs, r, term, trunc, _ = env.step(a)
            out.append((obs, r, term, trunc))
            if term or trunc:
                out.append(env.reset()[0])
        return out, clone

    actions = np.random.default_rng(1).uniform(-1, 1, (80, 2)).astype(np.float32)
    first, clone = rollout(gym.make(ID, **SMALL), actions, clone_at=40)
    second, _ = rollout(gym.make(ID, **SMALL), actions)
    for a, b in zip(first, second, strict=True):
        if isinstance(a, tuple):
            np.testing.assert_array_equal(a[0], b[0])
            assert a[1:] == b[1:]
        else:
            np.testing.assert_array_equal(a, b)
    original = gym.make(ID, **SMALL)
    original.reset(seed=4)
    for a in actions[:40]:
        if any(original.step(a)[2:4]):
            original.reset()
    for a in actions[40:]:
        o1, *rest1 = original.step(a)
        o2, *rest2 = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert rest1[:3] == rest2[:3]
        if rest1[1] or rest1[2]:
            np.testing.assert_array_equal(original.reset()[0], clone.reset()[0])


def test_row_i_of_a_batch_is_a_single_env_seeded_s_plus_i():
    n, seed, steps = 3, 21, 90
    options = {**SMALL, "max_episode_steps": 30, "pool": {"size": 2, "refresh_every_steps": 30}}
    batch = MooseEnv(num_envs=n, **options)
    singles = [SingleEnv(MooseEnv(num_envs=1, **options)) for _ in range(n)]
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, n, 2)).astype(np.float32)
    ended = assert_rows_are_singles(batch, singles, actions, seed)
    assert ended >= n * steps // 30


# ---------------------------------------------------------------------------------------- motion model


def test_flat_ground_straight_line_and_turn_in_place():
    v = DiffDriveConfig()
    env = flat_env()
    env.step(np.array([1.0, 1.0], np.float32))
    np.testing.assert_allclose(env.pose[0], [10.0 + v.max_wheel_speed_mps * v.step_duration_s, 30.0, 0.0], atol=1e-9)
    assert env.travelled[0] == pytest.approx(v.max_wheel_speed_mps * v.step_duration_s)
    x_before = env.pose[0, 0]
    env.step(np.array([-0.5, 0.5], np.float32))  # in place, counter-clockwise
    assert env.pose[0, 0] == pytest.approx(x_before) and env.pose[0, 1] == pytest.approx(30.0)
    assert env.pose[0, 2] == pytest.approx(v.max_wheel_speed_mps / v.track_m * v.step_duration_s)
    assert env.roll[0] == env.pitch[0] == 0.0


def _drive_on_plane(slope_deg, command, yaw=0.0, steps=1):
    h = plane(gx=math.tan(math.radians(slope_deg)))
    v = DiffDriveConfig()
    x, y, a = np.array([30.0]), np.array([30.0]), np.array([yaw])
    blocked = np.zeros(1, np.int64)
    for _ in range(steps):
        drive(h[None], 1.0, 0.0, 0.0, np.zeros(1, np.int64), np.ones(1), x, y, a,
              np.array([command], np.float32), np.array([command], np.float32), v.max_wheel_speed_mps, v.track_m,
              math.radians(v.climb_limit_deg), v.step_duration_s, v.substeps, blocked)  # fmt: skip
    return x[0] - 30.0, blocked[0]


def test_slopes_slow_the_robot_and_it_cannot_climb_past_its_limit():
    v = DiffDriveConfig()
    full = v.max_wheel_speed_mps * v.step_duration_s
    dx, blocked = _drive_on_plane(15.0, 1.0)
    assert dx == pytest.approx(full * math.cos(math.radians(15)) * (1 - 15 / 30), rel=1e-6) and blocked == 0
    dx, blocked = _drive_on_plane(29.0, 1.0)
    assert 0 < dx < 0.05 * full
    dx, blocked = _drive_on_plane(35.0, 1.0, steps=20)
    assert dx == 0.0 and blocked == v.substeps  # never gets up (every sub-step of the last action refused)
    dx, _ = _drive_on_plane(35.0, -1.0)  # reversing downhill works
    assert dx == pytest.approx(-full * math.cos(math.radians(35)), rel=1e-6)
    dx, _ = _drive_on_plane(35.0, 1.0, yaw=math.pi)  # facing downhill
    assert dx == pytest.approx(-full * math.cos(math.radians(35)), rel=1e-6)


def test_tips_over_past_the_roll_and_pitch_limits():
    across = flat_env(plane(gy=math.tan(math.radians(40.0))))  # heading +x, ground rises to the left
    place(across, (30.0, 30.0, 0.0), (50.0, 30.0))
    assert across.roll[0] == pytest.approx(math.radians(40.0), abs=1e-6)
    _, r, term, _, info = SingleEnv(across).step(np.zeros(2, np.float32))
    assert term and info["outcome"] == "tip_over" and r == pytest.approx(-0.5)
    gentle = flat_env(plane(gy=math.tan(math.radians(30.0))))
    place(gentle, (30.0, 30.0, 0.0), (50.0, 30.0))
    _, _, term, _, _ = SingleEnv(gentle).step(np.zeros(2, np.float32))
    assert not term and gentle.roll[0] == pytest.approx(math.radians(30.0), abs=1e-6)
    nose_down = flat_env(plane(gx=math.tan(math.radians(42.0))))
    place(nose_down, (30.0, 30.0, math.pi), (10.0, 30.0))  # facing down a 42 deg slope: pitch +42 deg
    assert nose_down.pitch[0] == pytest.approx(math.radians(42.0), abs=1e-6)
    assert SingleEnv(nose_down).step(np.zeros(2, np.float32))[4]["outcome"] == "tip_over"


# ---------------------------------------------------------------------------------------- lidar


def _brute_force_range(terrain, origin, direction, max_range, step=0.002):
    t = np.arange(0.0, max_range + step, step)
    pts = origin[None] + t[:, None] * direction[None]
    x0, x1, y0, y1 = terrain.extent
    inside = (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
    below = pts[:, 2] <= terrain.height(pts[:, 0], pts[:, 1])
    hit = np.flatnonzero(below & inside & (t < max_range))
    leave = np.flatnonzero(~inside)
    if hit.size and (not leave.size or hit[0] < leave[0]):
        return t[hit[0]]
    return -1.0


def test_lidar_matches_a_brute_force_ray_march():
    config = TerrainConfig(
        kind="perlin", size_m=40.0, cell_m=1.0, perlin=PerlinConfig(amplitude_m=6.0, frequency_per_m=0.08)
    )
    terrain = generate_terrain(config, np.random.default_rng(3))
    lidar = Lidar3DConfig(beams_per_layer=12, max_range_m=15.0)
    dirs = lidar.directions()
    rng = np.random.default_rng(0)
    m = 24
    x, y = rng.uniform(5, 35, m), rng.uniform(5, 35, m)
    roll, pitch, yaw = rng.uniform(-0.3, 0.3, m), rng.uniform(-0.3, 0.3, m), rng.uniform(-np.pi, np.pi, m)
    z = terrain.height(x, y) + rng.uniform(-0.5, 1.0, m)
    out = np.empty((m, lidar.beams), np.float32)
    cast_lidar(terrain.heights[None], 1.0, 0.0, 0.0, np.zeros(m, np.int64), np.ones(m), x, y, z, roll, pitch, yaw,
               dirs, lidar.mount_height_m, lidar.max_range_m, lidar.no_hit_value, out)  # fmt: skip
    hits = 0
    for i in range(m):
        r = rotation(roll[i], pitch[i], yaw[i])
        origin = np.array([x[i], y[i], z[i]]) + r @ np.array([0.0, 0.0, lidar.mount_height_m])
        for k in range(lidar.beams):
            ref = _brute_force_range(terrain, origin, r @ dirs[k], lidar.max_range_m)
            if ref < 0:
                assert out[i, k] == lidar.no_hit_value, (i, k)
            else:
                hits += 1
                assert out[i, k] * lidar.max_range_m == pytest.approx(ref, abs=0.003), (i, k)
                assert 0.0 <= out[i, k] < 1.0
    assert hits > m * lidar.beams // 4  # the comparison covered many hits, not just misses


def test_lidar_on_flat_ground_and_no_hit_marker():
    env = flat_env(sensing="lidar", lidar={"elevations_deg": (-30.0, -10.0, 0.0, 10.0), "beams_per_layer": 8})
    obs = place(env, (30.0, 30.0, 0.3), (45.0, 30.0))
    lidar = env.config.lidar
    readings = obs[0, 9:].reshape(4, 8)
    np.testing.assert_allclose(
        readings[0], lidar.mount_height_m / math.sin(math.radians(30)) / lidar.max_range_m, rtol=1e-5
    )
    np.testing.assert_allclose(
        readings[1], lidar.mount_height_m / math.sin(math.radians(10)) / lidar.max_range_m, rtol=1e-5
    )
    assert (readings[2:] == lidar.no_hit_value).all()  # level and upward beams see nothing on flat ground


# ---------------------------------------------------------------------------------------- reward and terminations


def test_reward_is_seed_003_iii_e():
    c = MooseEnv(num_envs=1, **FLAT).config
    env = SingleEnv(flat_env())
    place(env.batched, (10.0, 30.0, 0.0), (20.0, 30.0))
    step = c.vehicle.max_wheel_speed_mps * c.vehicle.step_duration_s
    fwd, back, still = (np.array(a, np.float32) for a in ([1, 1], [-1, -1], [0, 0]))
    _, r, *_, info = env.step(fwd)
    assert r == pytest.approx(c.progress_scale * step / c.vehicle.step_duration_s)  # mu (d_min - d_t) / dt
    assert info["reward_terms"] == {"goal": 0.0, "progress": pytest.approx(r), "penalty": 0.0}
    assert env.step(back)[1] == 0.0  # moving away: d_t > d_min
    assert env.step(fwd)[1] == 0.0  # back to d_min, not below it
    assert env.step(still)[1] == 0.0
    t = 4
    while True:
        _, r, term, _, info = env.step(fwd)
        t += 1
        if term:
            break
    assert info["outcome"] == "success" and info["is_success"]
    assert r == pytest.approx(0.5 + 10.0 / (t * c.vehicle.step_duration_s))  # 0.5 + d_start / T_total


def test_stuck_timeout_and_off_map_pay_the_penalty():
    env = SingleEnv(flat_env())
    still = np.zeros(2, np.float32)
    window = env.batched.config.stuck_window_steps
    assert window == 25
    for t in range(1, window + 1):
        _, r, term, _, info = env.step(still)
        assert term == (t == window)
    assert info["outcome"] == "stuck" and r == pytest.approx(-0.5)
    timed = SingleEnv(MooseEnv(num_envs=1, max_episode_steps=5, stuck="off", sensing="zero", **FLAT))
    place(timed.batched, (10.0, 30.0, 0.0), (40.0, 30.0))
    rewards = [timed.step(still)[1:4] for _ in range(5)]
    assert rewards[-1] == (pytest.approx(-0.5), False, True) and all(r == (0.0, False, False) for r in rewards[:-1])
    edge = SingleEnv(flat_env())
    place(edge.batched, (1.0, 30.0, math.pi), (20.0, 30.0))  # 0.97 m (half diagonal) is the edge
    _, r, term, _, info = edge.step(np.ones(2, np.float32))
    assert term and info["outcome"] == "off_map" and r == pytest.approx(-0.5)


def test_progress_stuck_detector_lets_slow_climbs_go_on():
    crawl = np.full(2, 0.05, np.float32)  # 0.06 m/s: 0.6 m per 10 s
    paper = SingleEnv(flat_env())
    outcomes = [paper.step(crawl) for _ in range(25)]
    assert outcomes[-1][2] and outcomes[-1][4]["outcome"] == "stuck"
    patient = SingleEnv(flat_env(stuck="progress"))
    for _ in range(400):
        _, _, term, _, _ = patient.step(crawl)
        assert not term
    steps = 0
    while True:  # stopping dead: d_min stops shrinking, stuck within 60 s
        _, r, term, _, info = patient.step(np.zeros(2, np.float32))
        steps += 1
        if term or steps > 150:
            break
    assert info["outcome"] == "stuck" and 100 <= steps <= 150 and r == pytest.approx(-0.5)


def test_curriculum_grows_goal_distance_and_steepness_with_success():
    from navrl.planners.greedy import Greedy

    cur = {"enabled": True, "goal_distance_max_m": (6.0, 30.0), "terrain_scale": (0.0, 1.0), "window_episodes": 8}
    env = MooseEnv(num_envs=8, sensing="zero", curriculum=cur, **SMALL)
    obs, _ = env.reset(seed=0)
    assert env.curriculum_stage == 0 and (env.planned_distance <= 6.0).all() and (env.scale == 0.0).all()
    assert (env.roll == 0).all()  # a flat copy of the world
    greedy, stages = Greedy(), []
    for _ in range(400):
        obs, _, _, _, info = env.step(greedy.act(obs, env.planner_info()))
        if "final_info" in info:
            stages += info["final_info"]["curriculum_stage"][info["final_info"]["_outcome"]].tolist()
        if env.curriculum_stage == 1:
            break
    assert env.curriculum_stage == 1 and env.stage_log[0][1] == 1 and set(stages) == {0}
    env.reset_idx(np.ones(8, bool))
    assert (env.scale == 1.0).all() and env.planned_distance.max() > 6.0


# ---------------------------------------------------------------------------------------- bad input


def test_bad_actions_and_config_fail_with_clear_errors():
    env = gym.make(ID, **SMALL)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action \[1\.5, 0\.0\] of row 0 is outside the action space"):
        env.step(np.array([1.5, 0.0], np.float32))
    with pytest.raises(ValueError, match=r"actions must have shape \(1, 2\)"):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(ValueError, match=r"outside the action space"):
        env.step(np.array([np.nan, 0.0], np.float32))
    cases = [
        ({"sensing": "camera"}, r"MooseConfig.sensing must be one of 'lidar', 'zero', 'lidar-body', 'zero-body'"),
        ({"stuck": "never"}, r"MooseConfig.stuck must be one of 'displacement', 'progress', 'off'"),
        ({"vehicle": {"climb_limit_deg": 95.0}}, r"DiffDriveConfig.climb_limit_deg must be in \(0, 90\); got 95.0"),
        ({"vehicle": {"substeps": 0}}, r"DiffDriveConfig.substeps must be in \[1, 100\]; got 0"),
        ({"lidar": {"beams_per_layer": 0}}, r"Lidar3DConfig.beams_per_layer must be an integer in \[1, 1024\]"),
        ({"lidar": {"elevations_deg": (-100.0,)}}, r"Lidar3DConfig.elevations_deg\[0\] must be in \[-90, 90\]"),
        ({"goal_distance_m": (2.0, 30.0)}, r"goal_distance_m must start beyond goal_tolerance_m"),
        ({"progress_scale": -1.0}, r"MooseConfig.progress_scale must be in \[0, 1000\]; got -1.0"),
        ({"curriculum": {"terrain_scale": (1.0,)}}, r"must be tuples of equal length"),
        ({"curriculum": {"terrain_scale": (0.1, 0.2, 0.3, 2.0, 1.0)}}, r"terrain_scale\[3\] must be in \[0, 1\]"),
        ({"wheels": 6}, r"MooseConfig has no field 'wheels'"),
    ]
    for fields, message in cases:
        with pytest.raises(ValueError, match=message):
            MooseEnv(num_envs=1, **fields)
    with pytest.raises(ValueError, match=r"reset option start=\[0.0, 30.0\] of row 0 is not on the map"):
        MooseEnv(num_envs=1, **FLAT).reset(seed=0, options={"start": (0.0, 30.0, 0.0), "goal": (20.0, 30.0)})


# ---------------------------------------------------------------------------------------- baselines


def test_greedy_and_a_star_drive_the_moose_with_wheel_speeds():
    from navrl.planners.astar import AStar
    from navrl.planners.greedy import Greedy

    for policy in (Greedy(), AStar()):
        env = MooseEnv(num_envs=4, sensing="zero", **SMALL)
        env.autoreset = False
        obs, _ = env.reset(seed=2)
        done = np.zeros(4, bool)
        outcomes = {}
        for _ in range(1500):
            actions = policy.act(obs, env.planner_info())
            assert actions.shape == (4, 2) and actions.dtype == np.float32 and np.abs(actions).max() <= 1.0
            obs, _, term, trunc, info = env.step(actions)
            for i in np.flatnonzero((term | trunc) & ~done):
                outcomes[i] = info["final_info"]["outcome"][i]
            done |= term | trunc
            if done.all():
                break
        assert done.all() and list(outcomes.values()).count("success") >= 3, (policy.name, outcomes)


def test_the_shipped_policy_drives_the_moose_from_its_own_sensors():
    from navrl.agents.agent_file import AgentPolicy, shipped_agents

    assert {"moose-ppo", "moose-ppo-no-curriculum", "moose-a2c-paper"} <= set(shipped_agents())
    policy = AgentPolicy("moose-ppo")
    assert policy.name == "agent:moose-ppo" and policy.sensing == "lidar-body" and not policy.privileged
    env = MooseEnv(num_envs=4, sensing=policy.sensing)
    obs, _ = env.reset(seed=0)
    policy.check_env(ID, env.single_observation_space)
    start = env.distance.copy()
    for _ in range(40):
        actions = policy.act(obs, env.planner_info())
        assert actions.shape == (4, 2) and np.all(np.abs(actions) <= 1.0)
        obs, *_ = env.step(np.clip(actions, -1.0, 1.0).astype(np.float32))
    assert np.mean(start - env.distance) > 5.0  # it heads for its goals (40 steps: 16 s, up to 19 m)


@settings(max_examples=200, deadline=None)
@given(
    gx=st.floats(-0.8, 0.8),
    gy=st.floats(-0.8, 0.8),
    x=st.floats(5.0, 55.0),
    y=st.floats(5.0, 55.0),
    height=st.floats(0.1, 5.0),
    azimuth=st.floats(-math.pi, math.pi),
    elevation=st.floats(-1.4, 0.5),
)
def test_a_ray_meets_a_plane_where_geometry_says(gx, gy, x, y, height, azimuth, elevation):
    """On a plane the bilinear surface is the plane itself: the cast matches the line-plane intersection."""
    from navrl.sensors.lidar3d import cast_ray

    h = plane(gx, gy) + 50.0
    pz = gx * x + gy * y + 50.0 + height
    ce = math.cos(elevation)
    d = np.array([ce * math.cos(azimuth), ce * math.sin(azimuth), math.sin(elevation)])
    t = cast_ray(h, 1.0, 0.0, 0.0, 1.0, x, y, pz, *d, 30.0)
    denom = d[2] - gx * d[0] - gy * d[1]  # d/dt of (ray z - plane z); the ray starts above the plane
    expected = height / -denom if denom < -1e-9 else math.inf
    end = np.array([x, y]) + min(expected, 30.0) * d[:2]
    inside = bool(np.all((end > 0.01) & (end < 59.99)))
    outside = bool(np.any((end < -0.01) | (end > 60.01)))
    if expected < 29.99 and inside:
        # heights are float32 (~4e-6 m at 100 m): the error in range grows as the ray grazes the plane
        assert t == pytest.approx(expected, abs=1e-6 + 2e-5 / -denom)
    elif expected > 30.01 or outside:
        assert t == -1.0
    assert t <= 30.0


@pytest.mark.parametrize(("algo", "sensing"), [("a2c", "lidar"), ("ppo", "lidar-body")])
def test_the_presets_train_and_save_an_agent_that_drives(tmp_path, algo, sensing):
    from navrl.agents.agent_file import AgentPolicy
    from navrl.agents.train import resolve_config, train

    overrides = {"timesteps": 640, "num_envs": 8, "eval_test_set": "", "env": SMALL | {"pool": {"size": 2}}}
    if algo == "ppo":
        overrides["hyperparams"] = {"n_steps": 16, "batch_size": 64}
    config = resolve_config(ID, algo, sensing, overrides)
    assert config.env["pool"] == {"size": 2, "refresh_every_steps": 20000 if algo == "ppo" else 1563}
    path = train(config, tmp_path / algo, progress=False)
    policy = AgentPolicy(path)
    env = MooseEnv(num_envs=3, sensing=sensing, **SMALL)
    policy.check_env(ID, env.single_observation_space)
    obs, _ = env.reset(seed=0)
    assert policy.act(obs, env.planner_info()).shape == (3, 2)
