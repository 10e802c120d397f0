"""Issue 21: the cheap paths of a small batch give the numbers of the general batched path.

A ``gymnasium.make`` env (N = 1, through Gymnasium's wrappers) takes the fast action check for a plain integer
or a float32 array and the general one for anything else (a list, float64); a batch of 4 mixes rows that do
and do not trigger the per-row shortcuts (rows near and far from obstacles, rows that end). Row i of the batch
seeded s must equal the single env seeded s + i step for step, whichever path each took.
"""

import gymnasium as gym
import numpy as np
import pytest

import navrl
from lockstep import assert_same, row
from navrl.core.batched_env import BatchedEnv

N, SEED, STEPS, LIMIT = 4, 21, 36, 12


def _single_action(a: np.ndarray, space: gym.Space, i: int, t: int):
    """The action as a user passes it: a Python int or a float32 array (fast paths), else the general path."""
    if isinstance(space, gym.spaces.Discrete):
        return int(a) if (i + t) % 2 == 0 else np.asarray(a, np.int32)  # a plain int, or a 0-d int32 array (general)
    return a.astype(np.float32) if (i + t) % 2 == 0 else a.astype(np.float64).tolist()


@pytest.mark.parametrize("env_id", navrl.ENV_IDS)
def test_gymnasium_make_single_envs_equal_the_rows_of_a_batch(env_id):
    batch = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", max_episode_steps=LIMIT)
    assert isinstance(batch, BatchedEnv)
    singles = [gym.make(env_id, max_episode_steps=LIMIT) for _ in range(N)]
    for env in singles:  # the env's own limit too (gymnasium.make takes max_episode_steps for its TimeLimit)
        env.unwrapped.batched.max_episode_steps = LIMIT
    space = batch.single_action_space
    space.seed(3)
    actions = [np.stack([space.sample() for _ in range(N)]) for _ in range(STEPS)]
    b_obs, _ = batch.reset(seed=SEED)
    s_obs = [env.reset(seed=SEED + i)[0] for i, env in enumerate(singles)]
    ended = 0
    for t in range(STEPS):
        for i in range(N):
            assert_same(row(b_obs, i), s_obs[i])
        b_obs, b_r, b_term, b_trunc, b_info = batch.step(actions[t])
        for i, env in enumerate(singles):
            obs, r, term, trunc, info = env.step(_single_action(actions[t][i], space, i, t))
            assert isinstance(r, float) and isinstance(term, bool) and isinstance(trunc, bool)
            assert (r, term, trunc) == (b_r[i], b_term[i], b_trunc[i]), (t, i)
            if term or trunc:
                ended += 1
                assert_same(b_info["final_obs"][i], obs)
                assert b_info["final_info"]["outcome"][i] == info["outcome"]
                assert b_info["final_info"]["episode_return"][i] == np.float32(info["episode_return"])
                obs, _ = env.reset()
            s_obs[i] = obs
    assert ended >= N * (STEPS // LIMIT)  # every row ended (at the limit at the latest) and restarted


@pytest.mark.parametrize("env_id", ["navrl/RoughTerrain-v0", "navrl/LidarNav-v0"])
def test_fast_action_check_refuses_what_the_general_one_refuses(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    space = env.action_space
    if isinstance(space, gym.spaces.Discrete):
        for bad in (3, -1, np.int64(7)):
            with pytest.raises(ValueError, match="outside the action space"):
                env.step(bad)
        with pytest.raises(ValueError, match="bools"):
            env.step(True)
    else:
        for bad in (np.array([2.0, 0.0], np.float32), np.array([np.nan, 0.0], np.float32)):
            with pytest.raises(ValueError, match="outside the action space"):
                env.step(bad)
    batch = navrl.make_vec(env_id, num_envs=3)
    batch.reset(seed=0)
    if isinstance(space, gym.spaces.Discrete):
        with pytest.raises(ValueError, match="action 3 of row 1 is outside"):
            batch.step(np.array([0, 3, 1], np.int64))
    else:
        with pytest.raises(ValueError, match="of row 2 is outside"):
            batch.step(np.array([[0.5, 0.0], [0.5, 0.0], [0.5, np.inf]], np.float32))
