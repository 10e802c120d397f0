"""Rainbow DQN (navrl.agents.rainbow): the maths by hand, every component switch trains, save/load, registry."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env

from navrl.agents.agent_file import AgentPolicy, read_meta
from navrl.agents.algorithms import get_algorithm
from navrl.agents.rainbow import Rainbow
from navrl.agents.replay import PrioritizedNStepReplayBuffer, SumTree, project_distribution
from navrl.agents.run_folder import latest_checkpoint
from navrl.agents.train import TrainConfig, resolve_config, train
from navrl.eval.training import training_evaluator

CARTPOLE: dict[str, Any] = {
    "learning_starts": 64,
    "buffer_size": 2000,
    "batch_size": 32,
    "train_freq": 1,
    "gradient_steps": 1,
    "target_update_interval": 100,
    "v_min": 0.0,
    "v_max": 100.0,
    "policy_kwargs": {"net_arch": [32, 32]},
}


def _cartpole(n_envs: int = 4):
    return make_vec_env("CartPole-v1", n_envs=n_envs, seed=0)


def test_c51_projection_matches_a_hand_computed_example():
    support = th.linspace(0.0, 4.0, 5)  # atoms 0, 1, 2, 3, 4 (delta_z = 1)
    probs = th.tensor([[0.2] * 5, [0.2] * 5, [0.2] * 5, [0.5, 0.0, 0.0, 0.0, 0.5]])
    rewards = th.tensor([[0.3], [2.5], [-3.0], [1.0]])
    discounts = th.tensor([[1.0], [0.0], [0.0], [0.5]])
    target = project_distribution(probs, rewards, discounts, support)
    # row 0: atoms move to 0.3, 1.3, 2.3, 3.3 and 4.3 (clipped to 4): each splits 0.7 / 0.3 between neighbours
    # row 1: done, all mass at 2.5: half on 2, half on 3; row 2: done at -3, clipped to atom 0
    # row 3: 1 + 0.5 * {0, 4} = {1, 3} land exactly on atoms 1 and 3
    expected = th.tensor(
        [
            [0.14, 0.20, 0.20, 0.20, 0.26],
            [0.0, 0.0, 0.5, 0.5, 0.0],
            [1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.5, 0.0, 0.5, 0.0],
        ]
    )
    assert th.allclose(target, expected, atol=1e-6)
    assert th.allclose(target.sum(1), th.ones(4))


def test_sum_tree_samples_in_proportion_to_priority():
    tree = SumTree(5)  # not a power of two: padded leaves must never be drawn
    tree.set(np.arange(5), np.array([1.0, 2.0, 3.0, 4.0, 0.0]))
    assert tree.total == pytest.approx(10.0)
    rng = np.random.default_rng(0)
    draws = np.concatenate([tree.sample(100, rng) for _ in range(1000)])
    freq = np.bincount(draws, minlength=8) / draws.size
    assert np.allclose(freq[:4], [0.1, 0.2, 0.3, 0.4], atol=0.01)
    assert freq[4:].sum() == 0.0
    tree.set(np.array([3]), np.array([0.0]))  # updates reach the root
    assert tree.total == pytest.approx(6.0)
    with pytest.raises(ValueError, match="priorities must be finite and >= 0"):
        tree.set(np.array([0]), np.array([-1.0]))


def test_n_step_returns_stop_at_terminations_truncations_and_the_write_position():
    box = spaces.Box(-np.inf, np.inf, (1,), np.float32)
    buffer = PrioritizedNStepReplayBuffer(8, box, spaces.Discrete(2), n_envs=1, n_steps=3, gamma=0.5, prioritized=False)
    for t in range(5):  # the episode terminates at t = 2
        obs, nxt = np.array([[t]], np.float32), np.array([[t + 1]], np.float32)
        buffer.add(obs, nxt, np.array([[0]]), np.array([1.0]), np.array([t == 2]), [{}])
    obs, next_obs, _, returns, dones, discounts = buffer._nstep(np.array([0, 1, 3]), np.zeros(3, int), None)
    assert obs.ravel().tolist() == [0, 1, 3]
    assert returns.ravel().tolist() == pytest.approx([1.75, 1.5, 1.5])  # 1 + 0.5 + 0.25; cut after 2 steps
    assert discounts.ravel().tolist() == pytest.approx([0.125, 0.25, 0.25])
    assert dones.ravel().tolist() == [1.0, 1.0, 0.0]  # row 3 ends at the newest data: bootstrap, no termination
    assert next_obs.ravel().tolist() == [3, 3, 5]


ABLATIONS: dict[str, dict[str, Any]] = {
    "full": {},
    "no-distributional": {"distributional": False},
    "no-dueling": {"dueling": False},
    "no-double": {"double_q": False},
    "one-step": {"n_step": 1},
    "uniform-replay": {"prioritized": False},
    "noisy": {"noisy": True, "exploration_initial_eps": 0.0, "exploration_final_eps": 0.0},
}


@pytest.mark.parametrize("switches", ABLATIONS.values(), ids=ABLATIONS.keys())
def test_every_component_switch_trains_on_cartpole(switches):
    model = Rainbow("MlpPolicy", _cartpole(), seed=0, device="cpu", **CARTPOLE, **switches)
    before = [p.detach().clone() for p in model.q_net.parameters()]
    model.learn(400)
    assert model.num_timesteps >= 400 and model._n_updates > 0
    assert any(not th.equal(a, b) for a, b in zip(before, model.q_net.parameters(), strict=True))
    loss = model.logger.name_to_value.get("train/loss")
    assert loss is None or np.isfinite(loss)
    if switches.get("prioritized", True):
        priorities = model.replay_buffer.tree.get(np.arange(model.replay_buffer.pos * 4))  # type: ignore[union-attr]
        assert np.unique(priorities).size > 1  # losses replaced the initial max priorities


def test_many_env_rows_train():
    model = Rainbow("MlpPolicy", _cartpole(64), seed=0, device="cpu", **{**CARTPOLE, "learning_starts": 256})
    model.learn(64 * 20)
    assert model._n_updates == 20 - 256 // 64  # one gradient step per vectorised step after learning_starts


def test_save_load_round_trip_gives_identical_predictions(tmp_path):
    venv = _cartpole()
    obs = np.random.default_rng(0).normal(size=(64, 4)).astype(np.float32)
    for noisy in (False, True):
        model = Rainbow("MlpPolicy", venv, seed=0, device="cpu", **CARTPOLE, noisy=noisy)
        model.learn(200)
        model.save(tmp_path / "rainbow.zip")
        loaded = Rainbow.load(tmp_path / "rainbow.zip", device="cpu")
        assert loaded.noisy == model.noisy and loaded.n_step == 3 and loaded.q_net.n_atoms == 51
        a, _ = model.predict(obs, deterministic=True)
        b, _ = loaded.predict(obs, deterministic=True)
        assert np.array_equal(a, b)
        with th.no_grad():
            assert th.allclose(model.q_net.q_values(th.as_tensor(obs)), loaded.q_net.q_values(th.as_tensor(obs)))


def test_exploration_is_per_row_and_deterministic_predictions_are_greedy():
    model = Rainbow("MlpPolicy", _cartpole(), seed=0, device="cpu", **CARTPOLE)
    obs = np.zeros((2000, 4), np.float32)
    greedy, _ = model.predict(obs, deterministic=True)
    assert np.unique(greedy).size == 1
    model.exploration_rate = 0.5
    explored, _ = model.predict(obs, deterministic=False)
    assert 0.15 < np.mean(explored != greedy) < 0.35  # half the rows random, half of those differ


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n_atoms": 1}, "n_atoms must be >= 2"),
        ({"v_min": 1.0, "v_max": 1.0}, "v_min must be < v_max"),
        ({"n_step": 0}, "n_step must be >= 1"),
        ({"beta_initial": 2.0}, "beta_initial must be in"),
        ({"exploration_final_eps": -0.1}, "exploration_final_eps must be in"),
        ({"policy_kwargs": {"noisy": True}}, "not in policy_kwargs"),
    ],
)
def test_bad_arguments_raise_value_errors_that_name_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Rainbow("MlpPolicy", _cartpole(1), device="cpu", **kwargs)


def test_registered_and_trained_by_navrl_train_with_its_replay_buffer(tmp_path):
    entry = get_algorithm("rainbow")
    assert entry.cls is Rainbow and entry.off_policy and entry.discrete_only
    overrides = {
        "num_envs": 16,
        "checkpoint_every": 1024,
        "timesteps": 2048,
        "env": {"terrain": {"size_m": 60.0}, "pool": {"size": 2, "refresh_every_steps": 0}},
        "hyperparams": {"learning_starts": 256, "buffer_size": 4000, "batch_size": 32, "gradient_steps": 1},
    }
    config = resolve_config("navrl/RoughTerrain-v0", "rainbow", "zero", overrides)
    assert config.hyperparams["n_step"] == 3 and config.hyperparams["v_max"] == 80.0
    final = train(config, tmp_path / "run", progress=False, evaluator=training_evaluator(config))
    replay = latest_checkpoint(tmp_path / "run").replay
    assert replay is not None and replay.stat().st_size > 0
    longer = TrainConfig(**{**config.__dict__, "timesteps": 3072})
    final = train(longer, tmp_path / "run", resume=True, progress=False, evaluator=training_evaluator(longer))
    assert read_meta(final)["timesteps"] >= 3072
    agent = AgentPolicy(final)  # navrl's agent files load it through the registry
    assert isinstance(agent.model, Rainbow)
    assert agent.act(np.zeros((5, 3), np.float32)).shape == (5,)


def test_dict_observations_train_through_patch_state_extractor():
    import navrl
    from navrl.agents.extractors import PatchStateExtractor
    from navrl.agents.replay import PrioritizedNStepDictReplayBuffer

    venv = navrl.make_sb3_vec(
        "navrl/RoughTerrain-v0", num_envs=8, sensing="local-ahead", terrain={"size_m": 60.0}, pool={"size": 2}
    )
    policy_kwargs = {"net_arch": [32], "features_extractor_class": PatchStateExtractor}
    model = Rainbow(
        "MultiInputPolicy", venv, learning_starts=64, buffer_size=2000, batch_size=32, policy_kwargs=policy_kwargs
    )
    model.learn(512)
    assert isinstance(model.replay_buffer, PrioritizedNStepDictReplayBuffer)
    assert isinstance(model.q_net.features_extractor, PatchStateExtractor) and model._n_updates > 0
    actions, _ = model.predict(venv.reset(), deterministic=True)
    assert actions.shape == (8,)
