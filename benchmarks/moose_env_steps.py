"""``navrl/Moose-v0`` env steps per second with random wheel commands, per sensing input and batch size.

Run: ``.venv/bin/python benchmarks/moose_env_steps.py [--seconds 2] [--out benchmarks/results/moose_env_steps.json]``

Every step moves every robot (two terrain-following sub-steps), recomputes its wheel-contact
attitude and, for the ``lidar`` modes, casts its 64 lidar beams exactly against the heightmap.
The reference, measured in the same run, is Gymnasium's numpy-batched ``CartPoleVectorEnv`` at
N = 1,024 (the machines here are noisy: compare ratios).
"""

from __future__ import annotations

import argparse
import os
import platform

import numpy as np

import navrl
from env_steps import steps_per_second  # same timing as the other envs (this folder is on sys.path)
from navrl.core.io import atomic_write_json


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=2.0, help="timed seconds per configuration")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--out", default="benchmarks/results/moose_env_steps.json")
    args = parser.parse_args()

    from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv

    rng = np.random.default_rng(0)
    cartpole = CartPoleVectorEnv(num_envs=1024)
    reference = steps_per_second(cartpole, 1024, args.seconds, lambda: rng.integers(2, size=1024))
    rows = []
    for sensing in ("zero", "lidar-body"):
        for n in args.sizes:
            env = navrl.make_vec("navrl/Moose-v0", num_envs=n, sensing=sensing)
            rate = steps_per_second(env, n, args.seconds, lambda n=n: rng.uniform(-1, 1, (n, 2)).astype(np.float32))
            rows.append({"sensing": sensing, "num_envs": n, "steps_per_s": rate, "ratio": rate / reference})
            print(f"{sensing:>10s}  N = {n:5d}: {rate:12,.0f} steps/s  ({rate / reference:.3f} of the reference)")
    atomic_write_json(
        args.out,
        {
            "benchmark": "moose_env_steps",
            "reference": {"name": "gymnasium CartPoleVectorEnv, N = 1024", "steps_per_s": reference},
            "rows": rows,
            "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
            "navrl_version": navrl.__version__,
        },
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
