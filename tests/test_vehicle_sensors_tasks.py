"""Unit and property tests of the vehicle, the sensors, the task terms and the world pool."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from navrl.envs.rough_terrain import RoughTerrainEnv
from navrl.robots.grid_yaw import GridYawVehicleConfig, attitude, next_pose
from navrl.sensors.elevation_patch import ElevationPatchConfig, sample_patch
from navrl.sensors.goal import goal_bearing
from navrl.tasks.navigation import ring_crossing, ring_potential
from navrl.tasks.terms import TaskState
from navrl.worlds.generators import TerrainConfig
from navrl.worlds.pool import WorldPool, WorldPoolConfig

CELL = 0.1
N = 401  # 40 m x 40 m


def plane(a: float, b: float, c: float = 0.0) -> np.ndarray:
    """Heights of z = a x + b y + c on the test grid, as a stack of one world."""
    xs = np.arange(N) * CELL
    return (a * xs[None, :] + b * xs[:, None] + c).astype(np.float32)[None]


def attitude_on(stack, x, y, yaw, length=0.5, width=0.4):
    x, y, yaw = (np.atleast_1d(np.asarray(v, np.float64)) for v in (x, y, yaw))
    roll, pitch, z = np.empty(len(x)), np.empty(len(x)), np.empty(len(x))
    attitude(stack, 1 / CELL, 0.0, 0.0, np.zeros(len(x), np.int64), x, y, yaw, length, width, roll, pitch, z)
    return roll, pitch, z


@settings(max_examples=60, deadline=None)
@given(
    a=st.floats(-1.5, 1.5),
    b=st.floats(-1.5, 1.5),
    yaw=st.floats(-math.pi, math.pi),
    x=st.floats(5, 35),
    y=st.floats(5, 35),
)
def test_attitude_on_a_plane_is_exact(a, b, yaw, x, y):
    """On z = a x + b y, the slope along the heading is a cos + b sin; pitch is nose-down positive."""
    roll, pitch, z = attitude_on(plane(a, b), x, y, yaw)
    along = a * math.cos(yaw) + b * math.sin(yaw)  # dz per metre forward
    left = -a * math.sin(yaw) + b * math.cos(yaw)  # dz per metre to the left
    assert pitch[0] == pytest.approx(math.atan(-along), abs=1e-5)
    assert roll[0] == pytest.approx(math.atan(left), abs=1e-5)
    assert z[0] == pytest.approx(a * x + b * y, abs=1e-4)


def test_attitude_uses_the_wheels_not_the_centre():
    """A narrow ridge under the centre leaves the wheels, and so the attitude, unaffected."""
    stack = plane(0.0, 0.0)
    stack[0, :, 198:203] = 5.0  # a 0.4 m wide wall along y at x = 19.8..20.2 m
    roll, pitch, _ = attitude_on(stack, 20.0, 20.0, 0.0, length=1.0)  # wheels at x = 19.5 and 20.5
    assert roll[0] == 0.0 and pitch[0] == 0.0
    roll, pitch, _ = attitude_on(stack, 20.4, 20.0, 0.0, length=1.0)  # front wheels on the wall's flank
    assert abs(pitch[0]) > math.radians(30)


def test_actions_move_and_turn_as_documented():
    cfg = GridYawVehicleConfig(forward_step_m=0.2, turn_step_deg=15.0, turn_advance_m=0.1)
    x, y, yaw = next_pose(cfg, np.zeros(3), np.zeros(3), np.zeros(3), np.array([0, 1, 2]))
    np.testing.assert_allclose(yaw, np.radians([0, -15, 15]))
    np.testing.assert_allclose(x, [0.2, 0.1 * math.cos(math.radians(15)), 0.1 * math.cos(math.radians(15))])
    np.testing.assert_allclose(y, [0.0, -0.1 * math.sin(math.radians(15)), 0.1 * math.sin(math.radians(15))])
    _, _, yaw = next_pose(cfg, np.zeros(1), np.zeros(1), np.array([math.pi - 0.1]), np.array([2]))
    assert -math.pi <= yaw[0] < math.pi  # wrapped


def test_goal_bearing_is_relative_and_left_positive():
    b = goal_bearing(np.zeros(4), np.zeros(4), np.array([0, 0, math.pi / 2, math.pi]), np.array([1, 0, 1, 1]),
                     np.array([0, 1, 0, 0]))  # fmt: skip
    np.testing.assert_allclose(b, [0, math.pi / 2, -math.pi / 2, -math.pi], atol=1e-12)


@pytest.mark.parametrize("interpolation", ["nearest", "bilinear"])
@pytest.mark.parametrize("placement", ["centered", "ahead"])
def test_patch_on_a_plane_matches_the_plane(placement, interpolation):
    a, b = 0.3, -0.2
    stack = plane(a, b)
    cfg = ElevationPatchConfig(placement=placement, interpolation=interpolation)
    u, v = cfg.body_offsets()
    x, y, yaw, z = 20.0, 20.0, 0.7, 1.5
    out = np.empty((1, cfg.cells, cfg.cells), np.float32)
    sample_patch(stack, 1 / CELL, 0.0, 0.0, np.zeros(1, np.int64), np.array([x]), np.array([y]),
                    np.array([yaw]), np.array([z]), u, v, cfg.clip_m, interpolation == "bilinear", out)  # fmt: skip
    px = x + math.cos(yaw) * u[:, None] - math.sin(yaw) * v[None, :]
    py = y + math.sin(yaw) * u[:, None] + math.cos(yaw) * v[None, :]
    expected = a * px + b * py - z
    # bilinear is exact on a plane; nearest is off by at most half a cell in each axis
    tol = 1e-4 if interpolation == "bilinear" else (abs(a) + abs(b)) * CELL / 2 + 1e-4
    np.testing.assert_allclose(out[0], expected, atol=tol)
    if placement == "ahead":  # row index runs forward: the rear row is at the vehicle
        assert u[0] > 0 and u[-1] < cfg.size_m and v[0] > 0 > v[-1]
    else:
        assert u[0] == pytest.approx(-u[-1]) and v[0] == pytest.approx(-v[-1])


def test_patch_is_clipped():
    stack = plane(0.0, 0.0)
    stack[0, 200:, :] = 100.0
    cfg = ElevationPatchConfig(placement="centered", clip_m=2.0)
    u, v = cfg.body_offsets()
    out = np.empty((1, cfg.cells, cfg.cells), np.float32)
    sample_patch(stack, 1 / CELL, 0.0, 0.0, np.zeros(1, np.int64), np.array([20.0]), np.array([20.0]),
                    np.array([0.0]), np.array([0.0]), u, v, 2.0, False, out)  # fmt: skip
    assert out.max() == 2.0 and out.min() == 0.0


def test_ring_reward_is_potential_based_and_favours_inner_rings():
    kw = {"goal_tolerance": 1.0, "spacing": 3.0, "rings": 10, "alpha": 1.2}
    d = np.array([30.5, 20.0, 5.0, 3.5])  # in rings 10, 7, 2 and 1
    phi = ring_potential(d, **kw)
    assert np.all(np.diff(phi) > 0)  # nearer, more
    assert ring_potential(np.array([100.0]), **kw)[0] == 0.0  # outside every ring
    assert ring_potential(np.array([0.0]), **kw)[0] == pytest.approx(sum(1.2**j for j in range(10)))

    def step(d0, d1):
        state = TaskState(np.array([d0]), np.array([d1]), np.zeros(1), np.zeros(1), np.ones(1, bool))
        return ring_crossing(state, **kw)[0]

    assert step(4.5, 3.5) == pytest.approx(1.2**9)  # entering ring 1 (radius 4 m), the innermost
    assert step(31.5, 30.5) == pytest.approx(1.0)  # entering ring 10, the outermost
    assert step(3.5, 4.5) == pytest.approx(-(1.2**9))  # leaving it again costs the same
    assert step(5.0, 5.5) == 0.0  # inside one ring: nothing
    # a loop out and back earns nothing: the sum telescopes
    path = [20.0, 10.0, 25.0, 7.0, 12.0]
    assert sum(step(a, b) for a, b in itertools.pairwise(path)) == pytest.approx(
        ring_potential(np.array([12.0]), **kw)[0] - ring_potential(np.array([20.0]), **kw)[0]
    )


def test_lookahead_predicts_the_next_step():
    """Action k is marked traversable exactly when taking it neither tips the vehicle nor leaves the map."""
    env = RoughTerrainEnv(num_envs=256, sensing="immediate")
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(0)
    failures = 0
    for _ in range(40):
        actions = rng.integers(3, size=256)
        predicted = obs[np.arange(256), 3 + actions]
        obs, _, _, _, info = env.step(actions)
        failed = np.zeros(256, bool)
        if "final_info" in info:
            outcome = info["final_info"]["outcome"]
            failed = (outcome == "tip_over") | (outcome == "off_map")
        np.testing.assert_array_equal(failed, predicted == 0.0)
        failures += failed.sum()
    assert failures > 0


def test_world_pool_schedule_and_memory_bound():
    terrain = TerrainConfig(size_m=20.0, cell_m=0.5)
    pool = WorldPool(terrain, WorldPoolConfig(size=2, refresh_every_steps=100, seed=3), max_episode_steps=100)
    assert pool.stack.shape == (6, 41, 41)
    assert [pool.world_id(0, t) for t in (0, 99, 100, 250)] == [0, 0, 2, 4]
    assert [pool.world_id(1, t) for t in (0, 49, 50, 150)] == [1, 1, 3, 5]  # staggered by R / size
    p0 = pool.acquire_slot(0, 0)
    h0 = pool.stack[p0].copy()
    p1 = pool.acquire_slot(0, 100)  # the next generation goes to the slot's other heightmap
    assert p1 != p0 and np.array_equal(pool.stack[p0], h0) and not np.array_equal(pool.stack[p1], h0)
    assert pool.acquire_slot(0, 200) == p0  # two generations later the first heightmap is reused
    # the same world id always gives the same heights, whichever heightmap holds it
    q = pool.acquire_world(0, in_use=np.array([], np.int64))
    assert np.array_equal(pool.stack[q], h0)
    with pytest.raises(ValueError, match=r"world slot must be in \[0, 2\)"):
        pool.acquire_slot(2, 0)


def test_explicit_world_start_and_goal_options():
    env = RoughTerrainEnv(num_envs=2, sensing="zero", terrain={"size_m": 50.0}, goal_distance_m=(5.0, 10.0))
    env.reset(seed=0, options={"world": 17, "start": [[10.0, 10.0, 0.5], [20.0, 20.0, -1.0]], "goal": (30.0, 30.0)})
    np.testing.assert_array_equal(env.pose, [[10.0, 10.0, 0.5], [20.0, 20.0, -1.0]])
    np.testing.assert_array_equal(env.goal, [[30.0, 30.0], [30.0, 30.0]])
    assert env.pool.world_id_at(int(env.world[0])) == 17 == env.pool.world_id_at(int(env.world[1]))
    np.testing.assert_allclose(env.distance, [math.hypot(20, 20), math.hypot(10, 10)])
