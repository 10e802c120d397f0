"""Tune the DWA's objective once, on training worlds (world seed 0), never on the test set.

Run: ``nice -n 5 .venv/bin/python benchmarks/dwa_tuning.py [--episodes 50] [--out benchmarks/results/dwa_tuning.json]``

A grid over the clearance term (weight and cap), the speed weight and the prediction horizon,
heading weight fixed at 1 (only ratios matter), on the ``lidar-15`` scenario of
``navrl/LidarNav-v0`` with its default world seed 0 (training worlds; the ``lidar-nav-100`` test
set has world seed 1,000,002). Ranked by success, then by fewer collisions, then by fewer steps.
The winner becomes :class:`navrl.planners.dwa.DWAConfig`'s defaults.
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time

import numpy as np

import navrl
from navrl.core.io import atomic_write_json
from navrl.eval.runner import run_episodes
from navrl.planners.dwa import DWA, DWAConfig

GRID = {
    "clearance_weight": [0.2, 0.5, 1.0],
    "clearance_cap_m": [0.5, 1.0, 2.0],
    "velocity_weight": [0.3, 1.0],
    "predict_time_s": [1.5, 3.0],
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--scenario", default="lidar-15")
    parser.add_argument("--out", default="benchmarks/results/dwa_tuning.json")
    args = parser.parse_args()
    env = navrl.make_vec("navrl/LidarNav-v0", num_envs=args.episodes, scenario=args.scenario)
    assert env.config.world.seed == 0, "tuning runs on training worlds only"
    rows = []
    for values in itertools.product(*GRID.values()):
        params = dict(zip(GRID, values, strict=True))
        t0 = time.perf_counter()
        records = run_episodes(env, DWA(DWAConfig(**params)), args.episodes, seed=0)
        outcomes = [r.outcome for r in records]
        row = {
            **params,
            "success_pct": 100.0 * outcomes.count("success") / len(records),
            "collision_pct": 100.0 * outcomes.count("collision") / len(records),
            "timeout_pct": 100.0 * outcomes.count("timeout") / len(records),
            "mean_steps": float(np.mean([r.steps for r in records])),
        }
        rows.append(row)
        print(f"{params} -> success {row['success_pct']:.0f} %, collision {row['collision_pct']:.0f} %, "
              f"timeout {row['timeout_pct']:.0f} % ({time.perf_counter() - t0:.1f} s)", flush=True)  # fmt: skip
    rows.sort(key=lambda r: (-r["success_pct"], r["collision_pct"], r["mean_steps"]))
    print("best:", rows[0])
    atomic_write_json(
        args.out,
        {
            "benchmark": "dwa_tuning",
            "command": "python benchmarks/dwa_tuning.py " + " ".join(sys.argv[1:]),
            "scenario": args.scenario,
            "episodes": args.episodes,
            "world_seed": 0,
            "grid": GRID,
            "best": rows[0],
            "results": rows,
        },
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
