"""Rainbow-LSTM (navrl.agents.rainbow_lstm): sequence replay, stored states, resets, targets, save/load, registry."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env

from navrl.agents.agent_file import AgentPolicy, read_meta
from navrl.agents.algorithms import get_algorithm
from navrl.agents.rainbow_lstm import RainbowLSTM
from navrl.agents.replay import PrioritizedNStepReplayBuffer, SequenceReplayBuffer, SequenceSamples
from navrl.agents.run_folder import latest_checkpoint
from navrl.agents.train import TrainConfig, resolve_config, train
from navrl.envs.pomdp import KeepObservationEntries, cartpole_without_velocities

SMALL: dict[str, Any] = {
    "learning_starts": 64,
    "buffer_size": 4000,
    "batch_size": 8,
    "burn_in": 2,
    "sequence_length": 4,
    "lstm_hidden_size": 16,
    "train_freq": 1,
    "gradient_steps": 1,
    "target_update_interval": 100,
    "v_min": 0.0,
    "v_max": 100.0,
    "policy_kwargs": {"net_arch": [16, 16]},
}


def _cartpole(n_envs: int = 4):
    return make_vec_env(cartpole_without_velocities, n_envs=n_envs, seed=0)


def _buffer(rows: int, n_envs: int, seq_len: int, prioritized: bool = True) -> SequenceReplayBuffer:
    space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    return SequenceReplayBuffer(
        rows * n_envs, space, gym.spaces.Discrete(2), n_envs=n_envs, seq_len=seq_len, lstm_hidden_size=2,
        prioritized=prioritized,
    )  # fmt: skip


def _add(buffer: SequenceReplayBuffer, t: int, dones: np.ndarray) -> None:
    n = buffer.n_envs
    buffer.pending_state = (np.full((n, 2), t, np.float32), np.full((n, 2), -t, np.float32))
    obs = np.full((n, 1), t, np.float32)
    buffer.add(obs, obs + 0.5, np.zeros(n), np.full(n, float(t)), dones, [{} for _ in range(n)])


@pytest.mark.parametrize("prioritized", [True, False])
def test_sequences_are_consecutive_steps_of_one_row_and_never_cross_the_write_position(prioritized):
    buffer = _buffer(rows=10, n_envs=3, seq_len=4, prioritized=prioritized)
    with pytest.raises(ValueError, match="no complete sequence"):
        buffer.sample_sequences(4)
    for t in range(23):  # wraps around the 10 rows twice
        _add(buffer, t, np.zeros(3, bool))
    assert buffer.n_sequences == 7
    if prioritized:  # the newest 3 rows start no complete sequence: no mass
        newest = (buffer.pos - 1) % 10
        for age in range(3):
            assert np.all(buffer.tree.get(((newest - age) % 10) * 3 + np.arange(3)) == 0)
    data = buffer.sample_sequences(256)
    obs = data.observations.squeeze(-1).numpy()  # (time, batch): the step counter t
    assert obs.shape == (4, 256)
    assert np.all(np.diff(obs, axis=0) == 1)  # consecutive, no jump over the write position
    assert obs.min() >= 13 and obs.max() <= 22  # only the 10 rows held now
    assert th.equal(data.state[0][:, 0], data.observations[0, :, 0])  # the stored state of the first step
    assert th.all(data.episode_starts == 0)


def test_episode_starts_inside_a_sequence_follow_the_ends():
    buffer = _buffer(rows=8, n_envs=1, seq_len=6, prioritized=False)
    for t in range(8):
        _add(buffer, t, np.array([t == 2]))
    data = buffer.sample_sequences(16)
    for b in range(16):
        first = int(data.observations[0, b, 0])
        ends = [first + i for i in range(6) if first + i == 2]
        expected = np.zeros(6)
        if ends:
            expected[ends[0] - first + 1 :][:1] = 1.0  # the step after t = 2 starts an episode
        assert np.array_equal(data.episode_starts[:, b].numpy(), expected)
        assert np.array_equal(data.ended[:, b].numpy(), (np.arange(first, first + 6) == 2).astype(np.float32))


def test_n_step_targets_inside_a_sequence_stop_at_ends_and_at_the_sequence_end():
    model = RainbowLSTM("MlpPolicy", _cartpole(1), n_step=3, gamma=0.5, **{**SMALL, "burn_in": 1})
    time = 6
    rewards = th.tensor([[9.0], [1.0], [2.0], [4.0], [8.0], [16.0]])
    ended = th.tensor([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    zeros = th.zeros(time, 1)
    data = SequenceSamples(
        observations=zeros,
        actions=zeros.long(),
        rewards=rewards,
        terminated=zeros,
        ended=ended,
        episode_starts=zeros,
        state=(zeros, zeros),
        weights=th.ones(1),
        indices=np.zeros(1),
        rows=np.zeros((time, 1)),
        cols=np.zeros((time, 1)),
    )
    returns, discounts, end = model._nstep_targets(data, burn=1, n=3, learn=5)  # learnt steps are t = 1 .. 5
    # t=1: 1 + .5*2 (ends at t=2); t=2: 2 (ends); t=3: 4 + .5*8 + .25*16; t=4: 8 + .5*16 (sequence end); t=5: 16
    assert th.allclose(returns[:, 0], th.tensor([2.0, 2.0, 12.0, 16.0, 16.0]))
    assert th.allclose(discounts[:, 0], th.tensor([0.25, 0.5, 0.125, 0.25, 0.5]))
    assert end[:, 0].tolist() == [1, 1, 4, 4, 4]  # indices into the learnt steps


def test_collection_zeroes_the_state_of_rows_whose_episode_ended():
    venv = _cartpole(4)
    model = RainbowLSTM("MlpPolicy", venv, **SMALL)
    model.learn(800)
    buffer = model.replay_buffer
    assert isinstance(buffer, SequenceReplayBuffer) and model._n_updates > 0
    rows = buffer.pos
    ended = np.logical_or(buffer.dones[: rows - 1], buffer.timeouts[: rows - 1])
    after_end = buffer.states_h[1:rows][ended]
    assert ended.sum() >= 4 and np.all(after_end == 0)  # the step after an end starts from zeros
    assert np.any(buffer.states_h[1:rows][~ended] != 0)  # elsewhere the state is carried


def test_predict_carries_the_state_and_episode_start_resets_it(tmp_path):
    venv = _cartpole(3)
    model = RainbowLSTM("MlpPolicy", venv, **SMALL)
    model.learn(300)
    obs = venv.reset()
    _, fresh = model.predict(obs, deterministic=True)
    _, carried = model.predict(obs, state=fresh, deterministic=True)
    assert not np.allclose(carried[0], fresh[0])
    _, reset = model.predict(obs, state=carried, episode_start=np.ones(3), deterministic=True)
    assert np.allclose(reset[0], fresh[0])
    path = tmp_path / "model.zip"
    model.save(path)
    loaded = RainbowLSTM.load(path)
    for _ in range(5):  # the same actions and states along a rollout
        a, s = model.predict(obs, state=carried, deterministic=True)
        b, t = loaded.predict(obs, state=carried, deterministic=True)
        assert np.array_equal(a, b) and np.allclose(s[0], t[0])
        obs, _, _, _ = venv.step(a)
        carried = s
    with pytest.raises(ValueError, match="state must be"):
        model.predict(obs, state=(np.zeros((3, 5)), np.zeros((3, 5))))


@pytest.mark.parametrize(
    "switches",
    [{"distributional": False}, {"dueling": False, "double_q": False}, {"prioritized": False, "n_step": 1},
     {"noisy": True, "exploration_initial_eps": 0.0, "exploration_final_eps": 0.0}, {"burn_in": 0}],
)  # fmt: skip
def test_every_component_switch_trains(switches):
    model = RainbowLSTM("MlpPolicy", _cartpole(2), **{**SMALL, **switches})
    model.learn(300)
    assert model._n_updates > 0
    loss = model.logger.name_to_value.get("train/loss")
    assert loss is None or np.isfinite(loss)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"burn_in": -1}, "burn_in"), ({"sequence_length": 0}, "sequence_length"), ({"priority_eta": 2.0}, "priority_eta"),
     ({"lstm_hidden_size": 0}, "lstm_hidden_size"), ({"buffer_size": 8}, "sequence length")],
)  # fmt: skip
def test_bad_arguments_raise_value_errors_that_name_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        RainbowLSTM("MlpPolicy", _cartpole(2), **{**SMALL, **kwargs})


def test_keep_observation_entries_checks_its_input():
    env = cartpole_without_velocities()
    assert env.observation_space.shape == (2,)
    obs, _ = env.reset(seed=0)
    full, _ = gym.make("CartPole-v1").reset(seed=0)
    assert np.array_equal(obs, full[[0, 2]])
    with pytest.raises(ValueError, match="keep"):
        KeepObservationEntries(gym.make("CartPole-v1"), keep=(0, 4))


def test_registered_trained_by_navrl_train_resumed_and_evaluated_with_its_state(tmp_path):
    from navrl.eval.evaluate import evaluate
    from navrl.eval.test_sets import load_test_set

    entry = get_algorithm("rainbow-lstm")
    assert entry.cls is RainbowLSTM and entry.off_policy and entry.recurrent
    overrides = {
        "num_envs": 16,
        "checkpoint_every": 1024,
        "timesteps": 2048,
        "eval_every": 0,
        "eval_test_set": "",
        "env": {"terrain": {"size_m": 60.0}, "pool": {"size": 2, "refresh_every_steps": 0}},
        "hyperparams": {"learning_starts": 256, "buffer_size": 4000, "batch_size": 8, "lstm_hidden_size": 16},
    }
    config = resolve_config("navrl/RoughTerrain-v0", "rainbow-lstm", "immediate", overrides)
    assert config.hyperparams["burn_in"] == 8 and config.hyperparams["v_max"] == 80.0
    train(config, tmp_path / "run", progress=False)
    replay = latest_checkpoint(tmp_path / "run").replay
    assert replay is not None and replay.stat().st_size > 0
    longer = TrainConfig(**{**config.__dict__, "timesteps": 3072})
    final = train(longer, tmp_path / "run", resume=True, progress=False)
    assert read_meta(final)["timesteps"] >= 3072
    agent = AgentPolicy(final)
    assert isinstance(agent.model, RainbowLSTM)
    cases = load_test_set("rough-terrain-100")
    result = evaluate(agent, cases, sensing="immediate", max_episode_steps=30)
    assert len(result.records) == 100
    assert agent._state is not None and agent._state[0].shape == (100, 16)  # one LSTM state per case


def test_bootstrap_values_equal_reading_each_stored_next_observation_after_its_step():
    """The shortcut (step e + 1 of the sequence as e's next observation) matches the definition."""
    model = RainbowLSTM("MlpPolicy", _cartpole(2), **{**SMALL, "burn_in": 2, "sequence_length": 5})
    buffer = model.replay_buffer
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(2, 2)).astype(np.float32)
    for t in range(40):  # episodes end every 7 steps, alternately terminated and truncated
        end = t % 7 == 6
        truncated = end and t % 14 == 13
        nxt = rng.normal(size=(2, 2)).astype(np.float32)
        buffer.pending_state = (rng.normal(size=(2, 16)).astype(np.float32), np.zeros((2, 16), np.float32))
        infos = [{"TimeLimit.truncated": truncated} for _ in range(2)]
        buffer.add(obs, nxt, np.zeros(2), np.ones(2), np.array([end, end]), infos)
        obs = rng.normal(size=(2, 2)).astype(np.float32) if end else nxt
    data = buffer.sample_sequences(64)
    with th.no_grad():
        _, online_next, target_next = model._unroll_sequences(buffer, data)
    burn, time = 2, data.actions.shape[0]
    checked = 0
    for net, values in ((model.q_net, online_next), (model.q_net_target, target_next)):
        for b in range(64):
            state = (data.state[0][b : b + 1], data.state[1][b : b + 1])
            for t in range(time - 1):
                with th.no_grad():
                    obs_t = net.encode(data.observations[t, b : b + 1])
                    state = net.step(obs_t, state, data.episode_starts[t, b : b + 1])
                    if t < burn or data.terminated[t, b] > 0:
                        continue
                    final = buffer.next_observations_at(data.rows[t : t + 1, b], data.cols[t : t + 1, b])
                    expected = net.head(net.lstm(net.encode(final), state)[0])
                assert th.allclose(values[t - burn, b], expected[0], atol=1e-5), (b, t)
                checked += 1
    assert checked > 100 and ((data.ended > 0) & (data.terminated == 0)).any()  # truncations were read too


def test_dict_observations_train_with_the_attention_patch_extractor():
    import navrl
    from navrl.agents.extractors import PatchStateExtractor
    from navrl.agents.replay import DictSequenceReplayBuffer

    venv = navrl.make_sb3_vec(
        "navrl/RoughTerrain-v0", num_envs=8, sensing="local-ahead", terrain={"size_m": 60.0}, pool={"size": 2}
    )
    kwargs = {"layout": "patchify", "channels": [4], "attention": True}
    policy_kwargs = {
        "net_arch": [16],
        "features_extractor_class": PatchStateExtractor,
        "features_extractor_kwargs": kwargs,
    }
    model = RainbowLSTM("MultiInputPolicy", venv, **{**SMALL, "policy_kwargs": policy_kwargs})
    model.learn(640)
    assert isinstance(model.replay_buffer, DictSequenceReplayBuffer) and model._n_updates > 0
    actions, state = model.predict(venv.reset(), deterministic=True)
    assert actions.shape == (8,) and state[0].shape == (8, 16)
    assert model.q_net.features_extractor.last_attention["patch"].shape == (8, 8, 8)


def test_buffers_refuse_optimize_memory_usage() -> None:
    space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    common = {"n_envs": 1, "optimize_memory_usage": True, "handle_timeout_termination": False}
    with pytest.raises(ValueError, match="SequenceReplayBuffer does not support optimize_memory_usage=True"):
        SequenceReplayBuffer(16, space, gym.spaces.Discrete(2), seq_len=4, **common)
    with pytest.raises(ValueError, match="PrioritizedNStepReplayBuffer does not support optimize_memory_usage=True"):
        PrioritizedNStepReplayBuffer(16, space, gym.spaces.Discrete(2), **common)


def test_every_class_a_shipped_agent_names_resolves_to_the_split_modules() -> None:
    """Saved models pickle class paths (SB3's ``data`` member): each navrl path a shipped zip names
    must still import, and the Rainbow classes behind them are the ones the split modules define."""
    import base64
    import io
    import json
    import pickle
    import zipfile

    from navrl.agents import rainbow, rainbow_lstm, rainbow_policies, replay
    from navrl.agents.agent_file import shipped_agents

    named: set[tuple[str, str]] = set()

    class Recorder(pickle.Unpickler):
        def find_class(self, module: str, name: str) -> Any:
            if module.startswith("navrl"):
                named.add((module, name))
            return super().find_class(module, name)

    for path in shipped_agents().values():
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
        for value in data.values():
            if isinstance(value, dict) and ":serialized:" in value:
                Recorder(io.BytesIO(base64.b64decode(value[":serialized:"]))).load()
    # every class a shipped zip names imported above; files saved before the split name the old module
    # paths, which must stay the same classes (the identities below)
    assert ("navrl.agents.rainbow_policies", "RecurrentRainbowPolicy") in named
    assert rainbow_lstm.RecurrentRainbowPolicy is rainbow_policies.RecurrentRainbowPolicy
    assert rainbow_lstm.MultiInputRecurrentRainbowPolicy is rainbow_policies.MultiInputRecurrentRainbowPolicy
    assert rainbow_lstm.SequenceReplayBuffer is replay.SequenceReplayBuffer
    assert rainbow_lstm.DictSequenceReplayBuffer is replay.DictSequenceReplayBuffer
    for name in ("RainbowPolicy", "MultiInputRainbowPolicy"):  # what Rainbow (non-LSTM) checkpoints name
        assert getattr(rainbow, name) is getattr(rainbow_policies, name)
    for name in ("PrioritizedNStepReplayBuffer", "PrioritizedNStepDictReplayBuffer"):
        assert getattr(rainbow, name) is getattr(replay, name)
