"""PPO on navrl/RoughTerrain-v0 two ways, same number of steps: SB3 defaults vs navrl's pipeline.

Run: ``.venv/bin/python benchmarks/train_speed.py [--timesteps 200000] [--sensing local-ahead]``

- reference: SB3's PPO with its defaults (``MultiInputPolicy``/``MlpPolicy``, n_steps 2048,
  batch 64, 10 epochs) on a ``DummyVecEnv`` of 8 single navrl envs (``gymnasium.make``);
- navrl: ``navrl train``'s preset on the env's batched SB3 face.

Reports steps/s of each, their ratio (issue 4's goal: >= 20) and the success each reached on
``rough-terrain-100`` (speed must not be bought by learning less). Writes
``benchmarks/results/train_speed.json``.
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import navrl
from navrl.core.io import atomic_write_json


def _success(model, sensing: str) -> float:
    from navrl.eval.evaluate import evaluate
    from navrl.eval.test_sets import load_test_set

    class _Policy:
        name = "ppo"

        def act(self, obs, info=None):
            return model.predict(obs, deterministic=True)[0]

    result = evaluate(_Policy(), load_test_set("rough-terrain-100"), sensing=sensing)
    return float(np.mean([r.success for r in result.records]))


def reference(timesteps: int, sensing: str, seed: int) -> dict:
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    torch.set_num_threads(2)
    venv = VecMonitor(DummyVecEnv([lambda: gym.make("navrl/RoughTerrain-v0", sensing=sensing) for _ in range(8)]))
    policy = "MultiInputPolicy" if sensing.startswith("local") else "MlpPolicy"
    model = PPO(policy, venv, seed=seed, device="cpu", verbose=0)
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps)
    wall = time.perf_counter() - t0
    return {"steps": model.num_timesteps, "wall_s": wall, "steps_per_s": model.num_timesteps / wall,
            "success": _success(model, sensing)}  # fmt: skip


def pipeline(timesteps: int, sensing: str, seed: int) -> dict:
    from navrl.agents.agent_file import load_model
    from navrl.agents.train import resolve_config, train

    config = resolve_config("navrl/RoughTerrain-v0", "ppo", sensing, {"timesteps": timesteps, "seed": seed})
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        final = train(config, Path(tmp) / "run", progress=False)
        wall = time.perf_counter() - t0
        model, meta = load_model(final)
        steps = meta["timesteps"]
        config_used = {**config.hyperparams, "num_envs": config.num_envs}
        return {"steps": steps, "wall_s": wall, "steps_per_s": steps / wall, "success": _success(model, sensing),
                "config": config_used}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=200_000)
    parser.add_argument("--sensing", default="local-ahead")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="benchmarks/results/train_speed.json")
    args = parser.parse_args()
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
