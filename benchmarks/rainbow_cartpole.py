"""Rainbow DQN (navrl.agents.rainbow) on CartPole-v1: the issue 5 target is a mean return >= 475.

Trains the full Rainbow (C51, dueling, double-Q, 3-step returns, prioritised replay, ε-greedy) with
fixed hyper-parameters, then evaluates the final model greedily for 20 episodes on fresh seeds.
Writes benchmarks/results/rainbow_cartpole.json.

    .venv/bin/python benchmarks/rainbow_cartpole.py [--timesteps 60000] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import time
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from navrl.agents.rainbow import Rainbow

HYPERPARAMS = {
    "learning_rate": 1e-3,
    "buffer_size": 50_000,
    "learning_starts": 1000,
    "batch_size": 64,
    "train_freq": 1,
    "gradient_steps": 1,
    "target_update_interval": 500,
    "exploration_fraction": 0.1,
    "exploration_final_eps": 0.01,
    "gamma": 0.99,
    "n_step": 3,
    "v_min": 0.0,
    "v_max": 100.0,  # CartPole returns are at most sum(0.99 ** k) = 100
    "policy_kwargs": {"net_arch": [128, 128]},
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=60_000)
    parser.add_argument("--n-envs", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "rainbow_cartpole.json")
    args = parser.parse_args()
    th.set_num_threads(1)
    venv = make_vec_env("CartPole-v1", n_envs=args.n_envs, seed=args.seed)
    model = Rainbow("MlpPolicy", venv, seed=args.seed, device="cpu", verbose=0, **HYPERPARAMS)  # type: ignore[arg-type]
    start = time.perf_counter()
    model.learn(args.timesteps)
    train_s = time.perf_counter() - start
    eval_env = make_vec_env("CartPole-v1", n_envs=1, seed=args.seed + 10_000)
    returns, _ = evaluate_policy(model, eval_env, n_eval_episodes=20, deterministic=True, return_episode_rewards=True)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    result = {
        "env_id": "CartPole-v1",
        "algorithm": "rainbow",
        "timesteps": model.num_timesteps,
        "n_envs": args.n_envs,
        "seed": args.seed,
        "hyperparams": HYPERPARAMS,
        "eval_episodes": 20,
        "mean_return": float(np.mean(returns)),
        "std_return": float(np.std(returns)),
        "min_return": float(np.min(returns)),
        "target": 475.0,
        "reached_target": bool(np.mean(returns) >= 475.0),
        "train_s": round(train_s, 1),
        "gradient_steps": model._n_updates,
        "machine": f"{platform.processor() or platform.machine()}, torch threads 1, CPU",
        "git_commit": commit or "unknown",
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps({k: result[k] for k in ("timesteps", "mean_return", "std_return", "train_s")}))


if __name__ == "__main__":
    main()
