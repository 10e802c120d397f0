"""Train SAC or PPO on a ``navrl/LidarNav-v0`` scenario within a wall-clock budget (issue 7).

Run::

    nice -n 5 .venv/bin/python -m navrl.agents.lidar_nav_train --algo sac --scenario lidar-15 \\
        --minutes 10 --out runs/lidar-nav/sac-lidar-15

Hyper-parameters come from ``presets/lidar_nav.yaml`` (the same file ``navrl train`` reads) and
the model is built as ``navrl train`` builds it; what this adds is a wall-clock budget and the
scenario by name. The run folder gets ``progress.csv`` (steps, seconds, rolling success and return of the
last 100 training episodes), ``config.json`` and ``final_model.zip``, an agent file that
``AgentPolicy`` / ``agent:PATH`` loads.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import Any

import numpy as np

from navrl.agents.agent_file import save_agent
from navrl.agents.train import build_model, git_commit, make_env, resolve_config
from navrl.core.io import atomic_write_json
from navrl.envs.lidar_nav import SCENARIOS

ENV_ID = "navrl/LidarNav-v0"


def train(algo: str, scenario: str, minutes: float, out: Path, seed: int = 0, max_timesteps: int = 10_000_000) -> Path:
    """Train until ``minutes`` of wall clock or ``max_timesteps`` have passed; returns the agent file."""
    import torch

    if scenario not in SCENARIOS:
        raise ValueError(f"scenario must be one of {', '.join(SCENARIOS)}; got {scenario!r}")
    sensing = SCENARIOS[scenario]["sensing"]
    config = resolve_config(ENV_ID, algo, sensing, {"env": {"scenario": scenario}, "seed": seed})
    torch.set_num_threads(config.torch_threads)
    hyper: dict[str, Any] = dict(config.hyperparams)
    venv = make_env(config, seed)
    model = build_model(config, venv)  # as navrl train builds it (extractor names resolved there)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(out / "config.json", {"scenario": scenario, "minutes": minutes, "config": dict(config.__dict__)})
    chunk = 16_384 if algo == "sac" else 8 * config.num_envs * int(hyper.get("n_steps", 64))
    t0 = time.perf_counter()
    with (out / "progress.csv").open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["timesteps", "elapsed_s", "success_rate", "episode_return", "episode_length"])
        while time.perf_counter() - t0 < 60 * minutes and model.num_timesteps < max_timesteps:
            model.learn(chunk, reset_num_timesteps=False)
            success = float(np.mean(model.ep_success_buffer)) if len(model.ep_success_buffer) else float("nan")
            ret = float(np.mean([e["r"] for e in model.ep_info_buffer])) if model.ep_info_buffer else float("nan")
            length = float(np.mean([e["l"] for e in model.ep_info_buffer])) if model.ep_info_buffer else float("nan")
            elapsed = time.perf_counter() - t0
            writer.writerow([model.num_timesteps, round(elapsed, 1), success, ret, length])
            f.flush()
            print(f"{algo} {scenario} {model.num_timesteps:>9,d} steps {elapsed:6.0f} s  success {success:.2f}  "
                  f"return {ret:7.1f}  length {length:5.0f}", flush=True)  # fmt: skip
    meta = {
        "name": f"{algo}-{scenario}",
        "env_id": ENV_ID,
        "sensing": sensing,
        "algo": algo,
        "observation_space": str(venv.observation_space),
        "env": config.env,
        "timesteps": int(model.num_timesteps),
        "train_seconds": round(time.perf_counter() - t0, 1),
        "git_commit": git_commit(),
    }
    return save_agent(model, out / "final_model.zip", meta)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", choices=["sac", "ppo"], required=True)
    parser.add_argument("--scenario", choices=list(SCENARIOS), required=True)
    parser.add_argument("--minutes", type=float, default=10.0, help="wall-clock budget (issue 7: at most 20)")
    parser.add_argument("--max-timesteps", type=int, default=10_000_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    path = train(args.algo, args.scenario, args.minutes, args.out, args.seed, args.max_timesteps)
    print(f"agent: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
