"""ONNX export (navrl.agents.onnx_export): onnxruntime decides as torch does, on observations from the env.

Every algorithm kind is covered: shipped PPO (Dict observation: patch + state), SAC (continuous
actions) and Rainbow-LSTM (Dict, attention, LSTM state), and freshly built DQN, Rainbow and
RecurrentPPO (untrained weights: parity does not need a good policy). Feed-forward agents get 1,000
observations of the env in one batch (actions equal, values within 1e-5); recurrent ones carry
their state over 200 steps of 5 robots, torch's and onnxruntime's each their own, with
``episode_start`` where the env began a new episode (actions equal, states within 1e-5).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch as th

import navrl
from navrl.agents.agent_file import load_model, resolve_agent
from navrl.agents.onnx_export import export_onnx, onnx_meta, zero_state
from navrl.agents.train import build_model, make_env, resolve_config
from navrl.cli import main

ort = pytest.importorskip("onnxruntime")
pytest.importorskip("onnx")

TOL = {"rtol": 1e-5, "atol": 1e-5}


@pytest.fixture(autouse=True)
def _one_thread() -> Any:
    """Torch on one thread (as navrl trains): small batches on several threads of a busy machine crawl."""
    threads = th.get_num_threads()
    th.set_num_threads(1)
    yield
    th.set_num_threads(threads)


def _session(path: Path) -> Any:
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    return ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])


def _observations(meta: dict[str, Any], n: int = 1000, rows: int = 50) -> Any:
    """``n`` observations of the agent's env: ``rows`` robots under random actions, stacked."""
    env = navrl.make_vec(meta["env_id"], num_envs=rows, sensing=meta["sensing"], **meta.get("env", {}))
    env.action_space.seed(0)
    obs, _ = env.reset(seed=3)
    batches = [obs]
    while len(batches) * rows < n:
        obs, *_ = env.step(env.action_space.sample())
        batches.append(obs)
    if isinstance(obs, dict):
        return {k: np.concatenate([b[k] for b in batches])[:n] for k in obs}
    return np.concatenate(batches)[:n]


def _feed(meta: dict[str, Any], obs: Any) -> dict[str, np.ndarray]:
    if isinstance(obs, dict):
        return {name: obs[name.removeprefix("obs.")] for name in meta["inputs"] if name.startswith("obs.")}
    return {"obs": obs}


def _fresh(algo: str, sensing: str) -> tuple[Any, dict[str, Any]]:
    """An untrained ``algo`` agent on RoughTerrain (its preset, two robots, a small replay buffer)."""
    extra: dict[str, Any] = {"buffer_size": 1000} if algo in ("dqn", "rainbow") else {"n_steps": 8, "batch_size": 16}
    config = resolve_config(
        "navrl/RoughTerrain-v0", algo, sensing, {"num_envs": 2, "hyperparams": extra, "env": {"pool": {"size": 1}}}
    )
    model = build_model(config, make_env(config, seed=0))
    return model, {"algo": algo, "env_id": config.env_id, "sensing": sensing, "env": config.env, "name": algo}


def _shipped(name: str) -> tuple[Any, dict[str, Any]]:
    return load_model(resolve_agent(name))


@pytest.mark.parametrize(
    ("source", "algo"),
    [("ppo-local-ahead", "ppo"), ("lidar-nav-sac-lidar-15", "sac"), ("immediate", "dqn"), ("local-ahead", "rainbow")],
)
def test_feed_forward_agents_decide_as_torch_on_1000_observations(tmp_path: Path, source: str, algo: str) -> None:
    model, meta = _shipped(source) if algo in ("ppo", "sac") else _fresh(algo, source)
    path = export_onnx(model, meta, tmp_path / "agent.onnx")
    info = onnx_meta(path)
    assert info["algo"] == algo and info["env_id"] == meta["env_id"] and info["state"] == {}
    obs = _observations(meta)
    session = _session(path)
    out = dict(zip(info["outputs"], session.run(None, _feed(info, obs)), strict=True))
    actions, _ = model.predict(obs, deterministic=True)
    assert out["action"].shape == np.asarray(actions).shape and len(out["action"]) == 1000
    if algo == "sac":
        np.testing.assert_allclose(out["action"], actions, **TOL)
    else:
        np.testing.assert_array_equal(out["action"], actions)
    tensor, _ = model.policy.obs_to_tensor(obs)
    with th.no_grad():
        if algo == "ppo":
            values = model.policy.predict_values(tensor).flatten()
            key = "value"
        elif algo == "sac":
            values = th.cat(model.policy.critic(tensor, model.policy.actor(tensor, deterministic=True)), dim=1)
            key = "q_values"
        elif algo == "dqn":
            values, key = model.policy.q_net(tensor), "q_values"
        else:
            values, key = model.policy.q_net.q_values(tensor), "q_values"
    np.testing.assert_allclose(out[key], values.numpy(), **TOL)
    assert np.ptp(out[key]) > 0  # the values do depend on the observation


def _torch_recurrent_step(model: Any, algo: str, obs: Any, state: Any, starts: np.ndarray) -> tuple[Any, Any]:
    """(actions, state) of one torch step; recurrent-ppo's state is its (actor, critic) RNNStates."""
    if algo == "rainbow-lstm":
        return model.predict(obs, state=state, episode_start=starts, deterministic=True)
    from sb3_contrib.common.recurrent.type_aliases import RNNStates

    tensor, _ = model.policy.obs_to_tensor(obs)
    if state is None:
        shape = (model.policy.lstm_actor.num_layers, len(starts), model.policy.lstm_actor.hidden_size)
        state = RNNStates((th.zeros(shape), th.zeros(shape)), (th.zeros(shape), th.zeros(shape)))
    with th.no_grad():
        actions, _values, _, state = model.policy(tensor, state, th.as_tensor(starts, dtype=th.float32), True)
    return actions.numpy(), state


@pytest.mark.parametrize(("source", "algo"), [("rainbow-lstm-local-ahead", "rainbow-lstm"), ("zero", "recurrent-ppo")])
def test_recurrent_agents_carry_their_state_over_200_steps(tmp_path: Path, source: str, algo: str) -> None:
    model, meta = _shipped(source) if algo == "rainbow-lstm" else _fresh(algo, source)
    path = export_onnx(model, meta, tmp_path / "agent.onnx")
    info = onnx_meta(path)
    session = _session(path)
    rows = 5
    env = navrl.make_vec(meta["env_id"], num_envs=rows, sensing=meta["sensing"], **meta.get("env", {}))
    obs, _ = env.reset(seed=11)
    starts = np.ones(rows, np.float32)
    onnx_state, torch_state = zero_state(info, rows), None
    for _ in range(200):
        feed = {**_feed(info, obs), **onnx_state, "episode_start": starts}
        out = dict(zip(info["outputs"], session.run(None, feed), strict=True))
        actions, torch_state = _torch_recurrent_step(model, algo, obs, torch_state, starts)
        np.testing.assert_array_equal(out["action"], actions)
        onnx_state = {name: out[f"{name}_out"] for name in info["state"]}
        ours = [torch_state[0], torch_state[1]] if algo == "rainbow-lstm" else [*torch_state.pi, *torch_state.vf]
        for name, theirs in zip(info["state"], ours, strict=True):
            np.testing.assert_allclose(onnx_state[name], np.asarray(theirs), **TOL)
        obs, _, terminated, truncated, _ = env.step(actions)
        starts = (terminated | truncated).astype(np.float32)
    assert np.abs(onnx_state["lstm_h"]).max() > 1e-3  # the state did move


def test_cli_exports_a_shipped_agent_and_refuses_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "models" / "ppo-zero.onnx"
    assert main(["export", "--agent", "ppo-zero", "--onnx", str(out)]) == 0
    assert onnx_meta(out)["sensing"] == "zero"
    assert main(["export", "--onnx"]) == 2
    assert "a run folder or --agent" in capsys.readouterr().err
    assert main(["export", "--agent", "ppo-zero"]) == 2
    assert main(["export", str(tmp_path), "--onnx"]) == 2  # no best_model.zip there
    assert "has no best_model.zip" in capsys.readouterr().err
    run = tmp_path / "run"  # a run folder's best_model.zip is an agent file like a shipped one
    run.mkdir()
    (run / "final_model.zip").write_bytes(resolve_agent("ppo-zero").read_bytes())
    assert main(["export", str(run), "--model", "final", "--onnx"]) == 0
    assert onnx_meta(run / "final_model.onnx")["algo"] == "ppo"
    (tmp_path / "junk.onnx").write_bytes(b"not a model")
    with pytest.raises(ValueError, match="not an ONNX model"):
        onnx_meta(tmp_path / "junk.onnx")


def test_the_onnx_example_drives_the_env_as_the_torch_agent_does(tmp_path: Path) -> None:
    """examples/onnx_drive.py, run as a user runs it, without torch: the episode the agent drives in torch."""
    import subprocess
    import sys

    model = tmp_path / "agent.onnx"
    assert main(["export", "--agent", "rainbow-lstm-zero", "--onnx", str(model)]) == 0
    script = Path(__file__).parents[1] / "examples" / "onnx_drive.py"
    probe = (
        "import runpy, sys; sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__'); "
        "assert 'torch' not in sys.modules, 'the example imported torch'"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe, str(script), str(model), "--episodes", "1", "--seed", "4"],
        capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    import gymnasium as gym

    from navrl.agents.agent_file import AgentPolicy

    policy = AgentPolicy("rainbow-lstm-zero")
    env = gym.make("navrl/RoughTerrain-v0", sensing="zero", **policy.env_options)  # as the example makes it
    obs, info = env.reset(seed=4)
    steps, terminated, truncated = 0, False, False
    while not (terminated or truncated):
        action = policy.act(obs[None], {"new_episode": np.array([steps == 0])})[0]
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
    assert f"episode 0: {info['outcome']} after {steps} steps" in done.stdout
