"""Every registered env id, in every sensing mode, and the recipe-only test env (``point_env.py``):
Gymnasium and SB3 checks, pickle, determinism, the per-row seed rule, episode info and named observations."""

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import navrl
from lockstep import assert_rows_are_singles, assert_same
from navrl.core.single import SingleEnv
from navrl.envs.registration import sensing_modes
from navrl.envs.rough_terrain import SENSING, RoughTerrainEnv

POINT_ID = "navrl-test/PointNav-v0"
if POINT_ID not in gym.registry:  # the <= 60-line env built from recipe parts only (tests/point_env.py)
    gym.register(POINT_ID, "point_env:make_single", max_episode_steps=200, vector_entry_point="point_env:PointNavEnv")
ALL_IDS = (*navrl.ENV_IDS, POINT_ID)
CASES = [(env_id, sensing) for env_id in ALL_IDS for sensing in sensing_modes(env_id)]
METRE_ACTIONS = {"navrl/WaypointExplore-v0"}
"""Envs whose Box actions are metres (seed 004's waypoint offsets, clipped to +-10 m), not normalized."""
TIME_LIMITS = {
    "navrl/RoughTerrain-v0": 1500,
    "navrl/Moose-v0": 1500,
    "navrl/LidarNav-v0": 600,
    "navrl/IndoorExplore-v0": 2800,
    "navrl/UAVGoalNav-v0": 1000,
    "navrl/WaypointNav3D-v0": 512,
    "navrl/WaypointExplore-v0": 128,
}


def test_every_id_is_registered_with_a_time_limit():
    assert set(navrl.ENV_IDS) == set(TIME_LIMITS)
    for env_id in navrl.ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.max_episode_steps == TIME_LIMITS[env_id]
        assert spec.vector_entry_point is not None


@pytest.mark.parametrize(("env_id", "sensing"), CASES)
def test_gymnasium_check_env(env_id, sensing):
    env = gym.make(env_id, sensing=sensing, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)
        if env_id in METRE_ACTIONS:  # its actions are metres, as seed 004's (an SB3 recommendation, not a rule)
            warnings.filterwarnings("ignore", message=".*symmetric and normalized space", category=UserWarning)
        gym_check_env(env.unwrapped, skip_render_check=False)
    frame = env.unwrapped.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8 and frame.std() > 0


@pytest.mark.parametrize(("env_id", "sensing"), CASES)
def test_sb3_check_env(env_id, sensing):
    sb3_check_env(gym.make(env_id, sensing=sensing), warn=False)


@pytest.mark.parametrize(("env_id", "sensing"), CASES)
def test_same_seed_same_rollout_and_pickle_round_trip(env_id, sensing):
    def rollout(env, steps=120, copy_at=None):
        obs, _ = env.reset(seed=7)
        env.action_space.seed(3)
        actions = [env.action_space.sample() for _ in range(steps)]
        out, clone = [obs], None
        for t, a in enumerate(actions):
            if t == copy_at:
                clone = pickle.loads(pickle.dumps(env))
            obs, r, term, trunc, _ = env.step(a)
            out.append((obs, r, term, trunc))
            if term or trunc:
                obs, _ = env.reset()
                out.append(obs)
        return out, clone, actions

    first, clone, actions = rollout(gym.make(env_id, sensing=sensing), copy_at=60)
    second, _, _ = rollout(gym.make(env_id, sensing=sensing))
    assert len(first) == len(second)
    for a, b in zip(first, second, strict=True):
        if isinstance(a, tuple):
            assert_same(a[0], b[0])
            assert a[1:] == b[1:]
        else:
            assert_same(a, b)
    # The clone taken at step 60 continues exactly as the original did.
    original = gym.make(env_id, sensing=sensing)
    original.reset(seed=7)
    for a in actions[:60]:
        _, _, term, trunc, _ = original.step(a)
        if term or trunc:
            original.reset()
    for a in actions[60:]:
        o1, r1, te1, tr1, _ = original.step(a)
        o2, r2, te2, tr2, _ = clone.step(a)
        assert_same(o1, o2)
        assert (r1, te1, tr1) == (r2, te2, tr2)
        if te1 or tr1:
            assert_same(original.reset()[0], clone.reset()[0])


@pytest.mark.parametrize("sensing", SENSING)
def test_row_i_of_a_batch_is_a_single_env_seeded_s_plus_i(sensing):
    """The per-row seed rule, with short episodes and a refreshing world pool to exercise both."""
    n, seed, steps = 4, 11, 160
    options = dict(sensing=sensing, max_episode_steps=40, pool={"size": 2, "refresh_every_steps": 40})
    batch = RoughTerrainEnv(num_envs=n, **options)
    singles = [SingleEnv(RoughTerrainEnv(num_envs=1, **options)) for _ in range(n)]
    actions = np.random.default_rng(0).integers(3, size=(steps, n))
    ended = assert_rows_are_singles(batch, singles, actions, seed)
    assert ended >= n * steps // 40  # every row timed out or ended at least that often
    assert batch.step_count == steps


def test_vector_face_through_gymnasium_make_vec():
    env = gym.make_vec("navrl/RoughTerrain-v0", num_envs=3, vectorization_mode="vector_entry_point", sensing="zero")
    assert isinstance(env, RoughTerrainEnv)
    assert env.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3, 3) and env.observation_space.contains(obs)
    assert env.action_space == gym.spaces.MultiDiscrete([3, 3, 3])
    ours = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=3, sensing="zero")
    np.testing.assert_array_equal(ours.reset(seed=0)[0], obs)


def test_sb3_face_same_step_autoreset_with_terminal_observation():
    venv = navrl.make_sb3_vec("navrl/RoughTerrain-v0", num_envs=8, sensing="immediate", max_episode_steps=30)
    venv.seed(5)
    obs = venv.reset()
    assert obs.shape == (8, 6)
    seen_done = False
    for _ in range(31):
        obs, rewards, dones, infos = venv.step(np.zeros(8, np.int64))
        assert rewards.dtype == np.float32 and dones.shape == (8,)
        for i in np.flatnonzero(dones):
            seen_done = True
            info = infos[i]
            assert info["terminal_observation"].shape == (6,)
            assert info["episode"]["l"] <= 30
            assert isinstance(info["is_success"], bool)
            assert info["TimeLimit.truncated"] == (info["outcome"] == "timeout")
            # the returned observation already belongs to the next episode
            assert not np.array_equal(obs[i], info["terminal_observation"])
    assert seen_done
    # SB3's seed rule matches navrl's: seed(5) then reset() == batched reset(seed=5)
    venv.seed(5)
    again = venv.reset()
    ref = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=8, sensing="immediate", max_episode_steps=30)
    np.testing.assert_array_equal(again, ref.reset(seed=5)[0])


def _batched(env_id, n, **kwargs):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_every_env_batch_row_i_is_a_single_env_seeded_s_plus_i(env_id):
    """The per-row seed rule for every env, with short episodes so that rows end and restart."""
    n, seed, steps = 3, 5, 90
    batch = _batched(env_id, n, max_episode_steps=30)
    singles = [SingleEnv(_batched(env_id, 1, max_episode_steps=30)) for _ in range(n)]
    batch.single_action_space.seed(0)
    actions = [[batch.single_action_space.sample() for _ in range(n)] for _ in range(steps)]
    assert_rows_are_singles(batch, singles, actions, seed)


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_every_env_declares_its_outcomes_metrics_and_named_observations(env_id):
    """What evaluation reads: ``env.outcomes``, ``final_info``'s fixed keys plus ``metric_names``, and
    ``observation_fields`` naming every observation column exactly once."""
    env = _batched(env_id, 4, max_episode_steps=5)
    assert env.outcomes[-1] == "timeout" and len(set(env.outcomes)) == len(env.outcomes)
    success_is_an_outcome = "coverage" not in env.metric_names
    if success_is_an_outcome:  # an exploration env's success is its coverage at the end, whatever ended it
        assert "success" in env.outcomes
    obs, _ = env.reset(seed=0)
    env.single_action_space.seed(0)
    info = {}
    for _ in range(5):
        obs, _, _, _, info = env.step(np.stack([env.single_action_space.sample() for _ in range(4)]))
    final = info["final_info"]  # every row ends at the time limit (or before)
    fixed = {"is_success", "outcome", "planned_distance_m", "travelled_distance_m", "final_pose"}
    assert fixed | set(env.metric_names) | {"episode_return", "episode_length"} == {k for k in final if k[0] != "_"}
    ended = final.get("_outcome", np.ones(4, bool))  # rows that ended earlier and restarted have no entry
    assert ended.any() and set(final["outcome"][ended]) <= set(env.outcomes)
    assert final["final_pose"].shape == (4, 3)
    if success_is_an_outcome:
        np.testing.assert_array_equal(final["is_success"][ended], final["outcome"][ended] == "success")
    else:
        success = final["coverage"][ended] >= env.config.success_coverage
        np.testing.assert_array_equal(final["is_success"][ended], success)
    covered = {}
    for name, where in env.observation_fields.items():
        part = env.field(obs, name)
        assert part.shape[0] == 4, name
        if where.key is None or where.key == "state":
            for c in range(*where.columns.indices(10_000)):
                covered[c] = covered.get(c, 0) + 1
    state = obs if not isinstance(obs, dict) else obs.get("state", np.zeros((4, 0)))  # all entries keyed: no state
    assert covered == dict.fromkeys(range(state.shape[1]), 1)
    with pytest.raises(KeyError, match="observes no 'nothing'"):
        env.field(obs, "nothing")
