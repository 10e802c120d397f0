"""Steps per second of the routes to many navrl robots at once (issue 22): Gymnasium's ``SyncVectorEnv``
(``gymnasium.make_vec(id, n, vectorization_mode="sync")``: n single-robot envs stepped in a Python loop),
SB3's ``DummyVecEnv`` of n ``gymnasium.make`` envs (what RL Zoo's ``make_vec_env`` builds), and navrl's batched
env (``navrl.make_vec(id, n)`` = ``gymnasium.make_vec(id, n, vectorization_mode="vector_entry_point")``: all n
robots in one array step), random actions, every figure also as a ratio to the batched env at the same n.

Run: ``.venv/bin/python benchmarks/vector_routes.py [--seconds 2] [--out benchmarks/results/vector_routes.json]``
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from typing import Any

import gymnasium as gym
import numpy as np

import navrl
from navrl.core.io import atomic_write_json

CASES = (("navrl/RoughTerrain-v0", "local-ahead"), ("navrl/LidarNav-v0", "lidar-100"))
OPTIONS: dict[str, Any] = {"pool": {"size": 1}}  # one world per env: the routes differ in stepping, not worlds


def _rate(step: Any, sample: Any, n: int, seconds: float) -> float:
    for _ in range(3):  # compile numba kernels
        step(sample())
    actions = [sample() for _ in range(8)]
    rates = []
    for _ in range(3):
        steps, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds / 3:
            for a in actions:
                step(a)
            steps += len(actions)
        rates.append(steps * n / (time.perf_counter() - t0))
    return float(np.median(rates))


def measure(env_id: str, sensing: str, n: int, seconds: float) -> dict[str, float]:
    from stable_baselines3.common.vec_env import DummyVecEnv

    options = {**(OPTIONS if "RoughTerrain" in env_id else {}), "sensing": sensing}
    out = {}
    batched = navrl.make_vec(env_id, num_envs=n, **options)
    batched.reset(seed=0)
    out["navrl.make_vec (batched)"] = _rate(batched.step, lambda: batched.action_space.sample(), n, seconds)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", **options)
    sync.reset(seed=0)
    out["gymnasium SyncVectorEnv"] = _rate(sync.step, lambda: sync.action_space.sample(), n, seconds)
    dummy = DummyVecEnv([lambda: gym.make(env_id, **options) for _ in range(n)])
    dummy.seed(0)
    dummy.reset()
    space = dummy.action_space

    def dummy_step(actions: Any) -> Any:
        return dummy.step(actions)

    out["SB3 DummyVecEnv (RL Zoo)"] = _rate(
        dummy_step, lambda: np.stack([space.sample() for _ in range(n)]), n, seconds
    )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=2.0, help="timed seconds per route")
    parser.add_argument("--sizes", type=int, nargs="+", default=[8, 64])
    parser.add_argument("--out", default="benchmarks/results/vector_routes.json")
    args = parser.parse_args()
    rows = []
    for env_id, sensing in CASES:
        for n in args.sizes:
            rates = measure(env_id, sensing, n, args.seconds)
            base = rates["navrl.make_vec (batched)"]
            for route, rate in rates.items():
                rows.append(
                    {
                        "env": env_id,
                        "sensing": sensing,
                        "n": n,
                        "route": route,
                        "steps_per_s": rate,
                        "ratio_to_batched": rate / base,
                    }
                )
                print(f"{env_id:24s} {sensing:12s} n={n:4d}  {route:26s} {rate:12,.0f} steps/s  {rate / base:7.3f}x")
    record = {
        "command": "python benchmarks/vector_routes.py "
        + " ".join(f"--sizes {' '.join(map(str, args.sizes))}".split()),
        "machine": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "load_average": os.getloadavg(),
        "rows": rows,
    }
    atomic_write_json(args.out, record)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
