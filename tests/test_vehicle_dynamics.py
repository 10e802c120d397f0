"""The dynamic vehicles of navrl/RoughTerrain-v0 (issue 20): MuJoCo reference, slip model, friction config.

MuJoCo comes with the dev extra (``navrl[physics]``); these tests fail, not skip, without it."""

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from lockstep import assert_rows_are_singles
from navrl.core.single import SingleEnv
from navrl.envs.rough_terrain import RoughTerrainConfig, RoughTerrainEnv
from navrl.robots.dynamics_check import START, Engines, displacement_case, plane, run_both, sliding_onset_deg
from navrl.robots.grid_yaw import GridYawVehicleConfig
from navrl.robots.physics import VehiclePhysicsConfig

SMALL = {"terrain": {"size_m": 40.0}, "pool": {"size": 2}}
"""A 40 m map keeps world generation out of the test time."""


@pytest.fixture(scope="module")
def engines():
    return Engines(GridYawVehicleConfig(), VehiclePhysicsConfig())


def test_mujoco_vehicle_settles_on_flat_ground_without_drift(engines):
    eng = engines.mujoco
    hm, world = plane(0.0), np.zeros(1, np.int64)
    eng.place(np.array([0]), hm, world, np.array([[*START, 0.3]]), np.array([0.5]))
    pose0, roll0, pitch0, z0 = eng.read()
    assert abs(z0[0]) < 0.01 and abs(roll0[0]) < 1e-3 and abs(pitch0[0]) < 1e-3
    for _ in range(6):  # 3 s braked
        eng.advance(hm, world, np.zeros((1, 2)))
    pose, _, _, z = eng.read()
    np.testing.assert_allclose(pose, pose0, atol=1e-3)
    assert abs(z[0] - z0[0]) < 1e-3 and np.abs(eng.velocity()).max() < 1e-3


@pytest.mark.parametrize("mu", [0.2, 0.5])
def test_braked_vehicle_slides_above_atan_mu_never_up_and_holds_below(engines, mu):
    onset = math.degrees(math.atan(mu))
    for slope, sliding in ((onset + 5.0, True), (onset - 5.0, False)):
        ds, dm = run_both(engines, plane(slope), 0.0, mu, np.zeros(2), 3)
        for name, d in (("slip", ds), ("mujoco", dm)):
            downhill = -d[:, 0]  # the plane rises along +x: height gained is tan(slope) * dx
            if sliding:
                assert downhill.sum() > 0.05, (name, slope, d)
                assert (downhill > -1e-4).all(), (name, slope, d)  # never gains height
            else:
                assert np.abs(d[:, :2]).sum() < 0.01, (name, slope, d)


def test_slip_matches_mujoco_on_a_small_grid(engines):
    """Forward actions over slopes, headings and mu: displacement within 20 %; sliding onset within 3 deg.
    (The full grid, turns included, is benchmarks/vehicle_dynamics.py.)"""
    for slope in (0.0, 10.0):
        for heading in (0.0, 90.0, 180.0):
            for mu in (0.5, 1.0):
                r = displacement_case(engines, slope, heading, mu, action=0, actions=3)
                assert r["rel_error"] < 0.2, r
    for mu in (0.5,):
        kw = {"low": 15.0, "high": 35.0, "tol_deg": 1.0}
        gap = sliding_onset_deg(engines, "slip", 0.0, mu, **kw) - sliding_onset_deg(engines, "mujoco", 0.0, mu, **kw)
        assert abs(gap) <= 3.0


def test_slip_on_flat_ground_with_high_mu_reduces_to_the_kinematic_model(engines):
    from navrl.robots.grid_yaw import next_pose

    slip, veh = engines.slip, engines.vehicle
    hm, world, mu = plane(0.0), np.zeros(1, np.int64), np.array([1.0])
    pose, vel = np.array([[*START, 0.0]]), np.zeros((1, 3))
    for a in np.random.default_rng(0).integers(3, size=40):
        x, y, yaw = next_pose(veh, pose[:, 0], pose[:, 1], pose[:, 2], np.array([a]))
        slip.advance(hm, world, pose, vel, slip.commands[[a]], mu)
        assert math.hypot(pose[0, 0] - x[0], pose[0, 1] - y[0]) < 0.03  # the wheels drive an arc
        assert abs(math.degrees(math.remainder(pose[0, 2] - yaw[0], 2 * math.pi))) < 1.5
        pose[:] = np.stack([x, y, yaw], axis=1)  # compare every step from the kinematic pose
    # forward after forward: exactly the kinematic step
    for _ in range(2):
        before = pose.copy()
        slip.advance(hm, world, pose, vel, slip.commands[[0]], mu)
    assert abs(math.hypot(*(pose[0, :2] - before[0, :2])) - veh.forward_step_m) < 1e-3


@pytest.mark.parametrize(("dynamics", "sensing"), [("slip", "local-ahead+odom"), ("mujoco", "immediate")])
def test_env_checks_and_determinism(dynamics, sensing):
    env = gym.make("navrl/RoughTerrain-v0", dynamics=dynamics, sensing=sensing, max_episode_steps=40, **SMALL)
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)
        gym_check_env(env.unwrapped)
    sb3_check_env(env, warn=False)

    def rollout(e, steps=50):
        obs, _ = e.reset(seed=3)
        out, actions = [obs], np.random.default_rng(1).integers(3, size=steps)
        for a in actions:
            obs, r, term, trunc, _ = e.step(int(a))
            out.append((obs, r, term, trunc))
            if term or trunc:
                out.append(e.reset()[0])
        return out

    a, b = rollout(env), rollout(pickle.loads(pickle.dumps(env)))
    for x, y in zip(a, b, strict=True):
        ox, oy = (x[0], y[0]) if isinstance(x, tuple) else (x, y)
        for k in sorted(ox) if isinstance(ox, dict) else [None]:
            np.testing.assert_array_equal(ox if k is None else ox[k], oy if k is None else oy[k])
        if isinstance(x, tuple):
            assert x[1:] == y[1:]


@pytest.mark.parametrize("dynamics", ["slip", "mujoco"])
def test_row_i_of_a_batch_is_a_single_env_seeded_s_plus_i(dynamics):
    n, seed, steps = 3, 11, 45
    options = dict(dynamics=dynamics, sensing="zero", max_episode_steps=20, **SMALL)
    batch = RoughTerrainEnv(num_envs=n, **options, physics={"threads": 2})
    singles = [SingleEnv(RoughTerrainEnv(num_envs=1, **options)) for _ in range(n)]
    actions = np.random.default_rng(0).integers(3, size=(steps, n))
    batch.reset(seed=seed)
    mus = batch.planner_info()["friction"].copy()
    assert 0.1 <= mus.min() and mus.max() <= 1.0 and len(set(mus.tolist())) == n  # drawn per row
    assert_rows_are_singles(batch, singles, actions, seed)


def test_odometry_suffix_observes_the_last_motion_in_the_previous_body_frame():
    env = RoughTerrainEnv(num_envs=2, sensing="zero+odom", **SMALL)
    assert env.single_observation_space.shape == (9,)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(env.field(obs, "odometry"), 0.0)
    np.testing.assert_array_equal(env.field(obs, "previous_action"), 0.0)
    obs, *_ = env.step(np.array([0, 1]))
    d = math.radians(15.0)
    expected = [[0.2, 0.0, 0.0], [0.1 * math.cos(d), -0.1 * math.sin(d), -d]]
    np.testing.assert_allclose(env.field(obs, "odometry"), expected, atol=1e-6)
    np.testing.assert_array_equal(env.field(obs, "previous_action"), [[1, 0, 0], [0, 1, 0]])
    slip = RoughTerrainEnv(num_envs=1, sensing="immediate+odom", dynamics="slip", physics={"friction": 1.0}, **SMALL)
    obs, _ = slip.reset(seed=0)
    for _ in range(3):
        before = slip.pose.copy()
        obs, *_ = slip.step(np.array([0]))
    assert slip.field(obs, "odometry")[0, 0] == pytest.approx(np.hypot(*(slip.pose[0, :2] - before[0, :2])), abs=1e-5)


def test_friction_levels_fix_mu():
    env = RoughTerrainEnv(num_envs=2, dynamics="slip", physics={"friction": "low"}, **SMALL)
    env.reset(seed=0)
    np.testing.assert_array_equal(env.planner_info()["friction"], [0.2, 0.2])


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"physics": {"friction": 0.0}}, "VehiclePhysicsConfig.friction"),
        ({"physics": {"friction": 2.5}}, "VehiclePhysicsConfig.friction"),
        ({"physics": {"friction": "slippery"}}, "VehiclePhysicsConfig.friction"),
        ({"physics": {"friction_range": (0.8, 0.2)}}, "VehiclePhysicsConfig.friction_range"),
        ({"physics": {"friction_range": (0.0, 0.5)}}, "VehiclePhysicsConfig.friction_range"),
        ({"physics": {"friction_range": (0.5, 2.5)}}, "VehiclePhysicsConfig.friction_range"),
        ({"physics": {"mass_kg": 0.0}}, "VehiclePhysicsConfig.mass_kg"),
        ({"physics": {"mass_kg": -17.0}}, "VehiclePhysicsConfig.mass_kg"),
        ({"dynamics": "mujoco", "physics": {"hfield_crop_m": 0.5}}, "RoughTerrainConfig.physics.hfield_crop_m"),
        ({"dynamics": "gazebo"}, "RoughTerrainConfig.dynamics"),
        ({"sensing": "zero+imu"}, "RoughTerrainConfig.sensing"),
    ],
)
def test_bad_physics_config_names_the_field(overrides, field):
    from navrl.core.config import build

    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        build(RoughTerrainConfig, overrides)


def test_mujoco_hfield_crop_follows_the_vehicle_without_a_jump(engines):
    """Driving uphill past a quarter of the 12 m crop moves the crop; pose and height stay continuous."""
    eng = engines.mujoco
    slope = 10.0
    hm, world = plane(slope), np.zeros(1, np.int64)
    eng.place(np.array([0]), hm, world, np.array([[*START, 0.0]]), np.array([1.0]))
    crop0 = eng.crop.copy()
    prev = eng.read()[0]
    for _ in range(20):  # 4 m uphill
        eng.advance(hm, world, engines.slip.commands[[0]])
        pose, _, _, z = eng.read()
        step = pose[0, :2] - prev[0, :2]
        assert 0.15 < step[0] < 0.22 and abs(step[1]) < 0.01
        assert z[0] == pytest.approx(math.tan(math.radians(slope)) * (pose[0, 0] - START[0]), abs=0.02)
        prev = pose
    assert eng.crop[0, 0] > crop0[0, 0]  # the crop moved along +x
