"""PPO on navrl/RoughTerrain-v0 two ways, same number of steps: SB3 defaults vs navrl's pipeline.

Run: ``.venv/bin/python benchmarks/train_speed.py [--timesteps 300000] [--sensing local-ahead]`` (about 7 minutes)

- reference: SB3's PPO with its defaults (``MultiInputPolicy``/``MlpPolicy``, n_steps 2048,
  batch 64, 10 epochs) on a ``DummyVecEnv`` of 8 single navrl envs (``gymnasium.make``);
- navrl: ``navrl train``'s preset on the env's batched SB3 face (same construction as
  ``navrl train``, without its checkpoints and evaluations).

Both are timed from building the env to the end of ``learn`` (world generation included), after
a warm-up that neither side is charged for, then evaluated alike.

Reports steps/s of each, their ratio (issue 4's goal: >= 20) and the success each reached on
``rough-terrain-100`` (speed must not be bought by learning less). Writes
``benchmarks/results/train_speed.json``.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time

import numpy as np

import navrl
from navrl.core.io import atomic_write_json


def _success(model, sensing: str) -> float:
    from navrl.agents.agent_file import AgentPolicy
    from navrl.eval.evaluate import evaluate
    from navrl.eval.test_sets import load_test_set

    policy = AgentPolicy.from_model(model, {"name": "ppo", "sensing": sensing, "algo": "ppo"})
    result = evaluate(policy, load_test_set("rough-terrain-100"), sensing=sensing)
    return float(np.mean([r.success for r in result.records]))


def _warm_up(sensing: str) -> None:
    """Pay the one-time costs of a process before either side is timed: loading the numba kernels
    from their cache and torch's lazy import of its compiler stack on the first optimizer (~2 s).
    Otherwise whichever side runs first pays them."""
    import torch

    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=2, sensing=sensing)
    env.reset(seed=0)
    env.step(np.zeros(2, np.int64))
    torch.optim.Adam([torch.zeros(1, requires_grad=True)])


def reference(timesteps: int, sensing: str, seed: int) -> dict:
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    torch.set_num_threads(2)
    t0 = time.perf_counter()
    venv = VecMonitor(DummyVecEnv([lambda: gym.make("navrl/RoughTerrain-v0", sensing=sensing) for _ in range(8)]))
    policy = "MultiInputPolicy" if sensing.startswith("local") else "MlpPolicy"
    model = PPO(policy, venv, seed=seed, device="cpu", verbose=0)
    model.learn(total_timesteps=timesteps)
    wall = time.perf_counter() - t0
    return {"steps": model.num_timesteps, "wall_s": wall, "steps_per_s": model.num_timesteps / wall,
            "success": _success(model, sensing)}  # fmt: skip


def pipeline(timesteps: int, sensing: str, seed: int) -> dict:
    import torch

    from navrl.agents.train import build_model, make_env, resolve_config

    config = resolve_config("navrl/RoughTerrain-v0", "ppo", sensing, {"timesteps": timesteps, "seed": seed})
    torch.set_num_threads(config.torch_threads)
    t0 = time.perf_counter()
    model = build_model(config, make_env(config, seed))
    model.learn(total_timesteps=timesteps)
    wall = time.perf_counter() - t0
    config_used = {**config.hyperparams, "num_envs": config.num_envs, "torch_threads": config.torch_threads}
    return {"steps": model.num_timesteps, "wall_s": wall, "steps_per_s": model.num_timesteps / wall,
            "success": _success(model, sensing), "config": config_used}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=300_000)
    parser.add_argument("--sensing", default="local-ahead")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="benchmarks/results/train_speed.json")
    args = parser.parse_args()
    _warm_up(args.sensing)
    ours = pipeline(args.timesteps, args.sensing, args.seed)
    print(f"navrl pipeline: {ours['steps_per_s']:,.0f} steps/s, success {ours['success']:.2f}", flush=True)
    ref = reference(args.timesteps, args.sensing, args.seed)
    print(f"SB3 defaults:   {ref['steps_per_s']:,.0f} steps/s, success {ref['success']:.2f}", flush=True)
    ratio = ours["steps_per_s"] / ref["steps_per_s"]
    print(f"ratio {ratio:.1f}x")
    atomic_write_json(args.out, {
        "benchmark": "train_speed",
        "command": "python benchmarks/train_speed.py " + " ".join(sys.argv[1:]),
        "machine": {"python": platform.python_version(), "platform": platform.platform()},
        "navrl_version": navrl.__version__,
        "sensing": args.sensing,
        "timesteps": args.timesteps,
        "sb3_defaults_dummyvecenv": ref,
        "navrl_pipeline": ours,
        "speed_ratio": ratio,
        "success_no_lower": ours["success"] >= ref["success"],
    })  # fmt: skip
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
