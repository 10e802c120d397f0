"""Rainbow-LSTM against feed-forward Rainbow on CartPole-v1 with the velocities hidden.

Both agents see only cart position and pole angle (``navrl.envs.pomdp.cartpole_without_velocities``)
and train for the same number of steps with the same Rainbow settings; the recurrent one learns on
sequences with a burn-in (navrl.agents.rainbow_lstm). Each final model is evaluated greedily for 20
episodes on fresh seeds. The issue 5 claim: the LSTM variant solves it (mean return >= 475 of the
500 maximum here) and the feed-forward one does not. Writes benchmarks/results/rainbow_lstm_cartpole.json.

    .venv/bin/python benchmarks/rainbow_lstm_cartpole.py [--timesteps 150000] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from navrl.agents.rainbow import Rainbow
from navrl.agents.rainbow_lstm import RainbowLSTM
from navrl.core.io import atomic_write_text
from navrl.envs.pomdp import cartpole_without_velocities

SHARED = {
    "learning_rate": 1e-3,
    "buffer_size": 100_000,
    "learning_starts": 2000,
    "train_freq": 1,
    "gradient_steps": 1,
    "target_update_interval": 1000,
    "exploration_fraction": 0.1,
    "exploration_final_eps": 0.01,
    "gamma": 0.99,
    "n_step": 3,
    "v_min": 0.0,
    "v_max": 100.0,  # CartPole returns are at most sum(0.99 ** k) = 100
}
AGENTS: dict[str, tuple[Any, dict[str, Any]]] = {
    # 16 sequences x 16 learnt steps = 256 learnt steps per gradient step
    "rainbow-lstm": (
        RainbowLSTM,
        {"batch_size": 16, "burn_in": 8, "sequence_length": 16, "policy_kwargs": {"net_arch": [64, 64]}},
    ),
    # the feed-forward agent gets the same learnt steps per gradient step and a wider net
    "rainbow": (Rainbow, {"batch_size": 256, "policy_kwargs": {"net_arch": [128, 128]}}),
}
SOLVED = 475.0  # CartPole-v1's own threshold


def run(name: str, timesteps: int, n_envs: int, seed: int) -> dict[str, Any]:
    cls, extra = AGENTS[name]
    venv = make_vec_env(cartpole_without_velocities, n_envs=n_envs, seed=seed)
    model = cls("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, **SHARED, **extra)
    start = time.perf_counter()
    model.learn(timesteps)
    train_s = time.perf_counter() - start
    eval_env = make_vec_env(cartpole_without_velocities, n_envs=1, seed=seed + 10_000)
    returns, _ = evaluate_policy(model, eval_env, n_eval_episodes=20, deterministic=True, return_episode_rewards=True)
    return {
        "hyperparams": {**SHARED, **extra},
        "timesteps": model.num_timesteps,
        "mean_return": float(np.mean(returns)),
        "std_return": float(np.std(returns)),
        "min_return": float(np.min(returns)),
        "solved": bool(np.mean(returns) >= SOLVED),
        "train_s": round(train_s, 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=150_000)
    parser.add_argument("--n-envs", type=int, default=8)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "rainbow_lstm_cartpole.json")
    args = parser.parse_args()
    th.set_num_threads(1)
    results = {name: run(name, args.timesteps, args.n_envs, args.seed) for name in AGENTS}
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    out = {
        "env": "CartPole-v1 observing (cart position, pole angle) only",
        "n_envs": args.n_envs,
        "seed": args.seed,
        "eval_episodes": 20,
        "solved_at": SOLVED,
        "agents": results,
        "machine": f"{platform.processor() or platform.machine()}, torch threads 1, CPU",
        "git_commit": commit or "unknown",
        "command": "python benchmarks/rainbow_lstm_cartpole.py",
    }
    atomic_write_text(args.out, json.dumps(out, indent=2) + "\n")
    print(json.dumps({k: {m: v[m] for m in ("mean_return", "train_s")} for k, v in results.items()}))


if __name__ == "__main__":
    main()
