"""Drive a navrl env with an exported agent and onnxruntime only (no torch, no Stable-Baselines3).

    navrl export --agent rainbow-lstm-zero --onnx agent.onnx
    python examples/onnx_drive.py agent.onnx --episodes 3

The model's ``navrl`` metadata names its env, sensing and inputs; an LSTM agent's state
(``lstm_h``, ``lstm_c``, ...) goes in with each observation and comes back out for the next step.
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import numpy as np
import onnxruntime as ort

import navrl  # noqa: F401  (registers the navrl/... env ids)

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("model", help="an ONNX file written by navrl export --onnx")
parser.add_argument("--episodes", type=int, default=3)
parser.add_argument("--seed", type=int, default=0)
args = parser.parse_args()

session = ort.InferenceSession(args.model, providers=["CPUExecutionProvider"])
meta = json.loads(session.get_modelmeta().custom_metadata_map["navrl"])
env = gym.make(meta["env_id"], sensing=meta["sensing"], **meta["env"])


def zero_state() -> dict[str, np.ndarray]:
    return {k: np.zeros([1 if d == "batch" else d for d in shape], np.float32) for k, shape in meta["state"].items()}


for episode in range(args.episodes):
    obs, info = env.reset(seed=args.seed + episode)
    state, done, total, steps = zero_state(), False, 0.0, 0
    while not done:
        if isinstance(obs, dict):  # a Dict observation: one input per key, obs.<key>
            feed = {f"obs.{k}": v[None] for k, v in obs.items()}
        else:
            feed = {"obs": obs[None]}
        if state:  # recurrent: the state in, and episode_start (0: the state was zeroed at reset)
            feed |= state | {"episode_start": np.zeros(1, np.float32)}
        out = dict(zip(meta["outputs"], session.run(None, feed), strict=True))
        state = {k: out[f"{k}_out"] for k in state}
        obs, reward, terminated, truncated, info = env.step(out["action"][0])
        total, steps, done = total + float(reward), steps + 1, terminated or truncated
    print(f"episode {episode}: {info.get('outcome', '?')} after {steps} steps, return {total:.2f}")
