"""Env steps per second with random actions, per sensing input, at N = 1, 64 and 1,024.

Run: ``.venv/bin/python benchmarks/env_steps.py [--seconds 2] [--out benchmarks/results/env_steps.json]``

The reference, measured in the same run on the same machine, is Gymnasium's numpy-batched
``CartPoleVectorEnv`` at N = 1,024; every figure is also given as a ratio to it (machines here
are noisy, ratios less so). Issue 2's targets at N = 1,024: >= 1,000,000 steps/s for zero-range,
>= 200,000 steps/s for local-range. Issue 7's target for ``navrl/LidarNav-v0`` (15 obstacles,
100 beams): >= 100,000 steps/s at N = 1,024 (``--envs lidar-nav`` runs only it). Issue 16's target for
``navrl/IndoorExplore-v0`` (A1 actions, O1: depth camera + map crop): >= 20,000 steps/s at N = 1,024
(``--envs indoor-explore``; always at N = 1,024, random actions, so rows collide and restart often).
Issue 17's targets for ``navrl/UAVGoalNav-v0`` (quadrotor + controller, 4 physics substeps a step) at
N = 1,024: >= 300,000 steps/s without the camera (``sensing="state"``), >= 15,000 with it
(``--envs uav-goal-nav``: sensing state, O2, O1, preset paper, uniform random commands).
Issue 18's target for ``navrl/WaypointNav3D-v0`` (64 x 64 depth to 10 m, six discrete moves): >= 15,000
steps/s at N = 1,024 (``--envs waypoint-nav-3d``: the office (default) and maze families, uniform random
actions, so rows collide, terminate and draw new waypoints often; each row also gives steps per CPU second
over 20 steps, which a busy machine changes less than the wall clock, and the load average).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np

import navrl
from navrl.core.io import atomic_write_json
from navrl.envs.rough_terrain import SENSING

LIDAR_SENSING = ("range-10", "lidar-100", "lidar-100-to-10")


def steps_per_second(env, n: int, seconds: float, action_sampler, trials: int = 5) -> float:
    """Median over ``trials`` timed windows of ``seconds / trials`` each (the machine is noisy)."""
    env.reset(seed=0)
    for _ in range(5):  # compile numba kernels, generate worlds
        env.step(action_sampler())
    batches = [action_sampler() for _ in range(8)]
    rates = []
    for _ in range(trials):
        steps, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds / trials:
            for a in batches:
                env.step(a)
            steps += len(batches)
        rates.append(steps * n / (time.perf_counter() - t0))
    return float(np.median(rates))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=2.0, help="timed seconds per configuration")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--out", default="benchmarks/results/env_steps.json")
    parser.add_argument(
        "--envs",
        nargs="+",
        default=["rough-terrain", "lidar-nav", "indoor-explore", "uav-goal-nav"],
        choices=["rough-terrain", "lidar-nav", "indoor-explore", "uav-goal-nav", "waypoint-explore", "waypoint-nav-3d"],
    )
    args = parser.parse_args()

    from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv

    rng = np.random.default_rng(0)
    ref_env = CartPoleVectorEnv(num_envs=1024)
    reference = steps_per_second(ref_env, 1024, args.seconds, lambda: rng.integers(2, size=1024))
    print(f"reference CartPoleVectorEnv N=1024: {reference:,.0f} steps/s")
    rows = []
    for sensing in SENSING if "rough-terrain" in args.envs else ():
        for n in args.sizes:
            env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=n, sensing=sensing)
            sps = steps_per_second(env, n, args.seconds, lambda n=n: rng.integers(3, size=n))
            rows.append(
                {
                    "sensing": sensing,
                    "num_envs": n,
                    "steps_per_s": round(sps),
                    "ratio_to_reference": sps / reference,
                }
            )
            print(f"{sensing:15s} N={n:5d}: {sps:12,.0f} steps/s  ({sps / reference:.3f} x reference)")
    # navrl/LidarNav-v0 (issue 7): 15 obstacles, per lidar set-up; target >= 100,000 steps/s at N = 1,024, 100 beams
    for sensing in LIDAR_SENSING if "lidar-nav" in args.envs else ():
        for n in args.sizes:
            env = navrl.make_vec("navrl/LidarNav-v0", num_envs=n, sensing=sensing)

            def actions(n: int = n) -> np.ndarray:
                return np.stack([rng.uniform(0, 1, n), rng.uniform(-1, 1, n)], axis=1).astype(np.float32)

            sps = steps_per_second(env, n, args.seconds, actions)
            rows.append(
                {
                    "env": "navrl/LidarNav-v0",
                    "sensing": sensing,
                    "num_envs": n,
                    "steps_per_s": round(sps),
                    "ratio_to_reference": sps / reference,
                }
            )
            print(f"LidarNav {sensing:15s} N={n:5d}: {sps:12,.0f} steps/s  ({sps / reference:.3f} x reference)")
    # navrl/IndoorExplore-v0 (issue 16): A1 + O1, scenes A and D; target >= 20,000 steps/s at N = 1,024
    if "indoor-explore" in args.envs:
        n = 1024
        env = navrl.make_vec("navrl/IndoorExplore-v0", num_envs=n, preset="a1-o1")
        sps = steps_per_second(env, n, args.seconds, lambda: rng.integers(6, size=n))
        rows.append(
            {
                "env": "navrl/IndoorExplore-v0",
                "sensing": "O1",
                "actions": "A1",
                "num_envs": n,
                "steps_per_s": round(sps),
                "ratio_to_reference": sps / reference,
            }
        )
        print(f"IndoorExplore A1 O1       N={n:5d}: {sps:12,.0f} steps/s  ({sps / reference:.3f} x reference)")
    # navrl/UAVGoalNav-v0 (issue 17): quadrotor + controller at decimation 4, preset paper; targets at N = 1,024:
    # >= 300,000 steps/s without the camera (sensing state), >= 15,000 with the 48 x 64 camera
    n = 1024
    for sensing in ("state", "O2", "O1") if "uav-goal-nav" in args.envs else ():
        env = navrl.make_vec("navrl/UAVGoalNav-v0", num_envs=n, sensing=sensing)
        sps = steps_per_second(env, n, args.seconds, lambda: rng.uniform(-1, 1, size=(1024, 3)).astype(np.float32))
        rows.append(
            {
                "env": "navrl/UAVGoalNav-v0",
                "sensing": sensing,
                "num_envs": n,
                "steps_per_s": round(sps),
                "ratio_to_reference": sps / reference,
            }
        )
        print(f"UAVGoalNav {sensing:15s} N={n:5d}: {sps:12,.0f} steps/s  ({sps / reference:.3f} x reference)")
    # navrl/WaypointExplore-v0 (issue 18): naive navigator, validation toy mazes and the office; one step is one
    # waypoint; target >= 2,000 waypoints/s at N = 256. Uniform offsets in the box (collisions reset rows) and
    # sigma-20 random-walk offsets (drawn before timing, as all batches here: the few that collide reset rows)
    if "waypoint-explore" in args.envs:
        from navrl.envs.waypoint_explore import WaypointExploreEnv  # not registered yet: built directly
        from navrl.planners.waypoint_explorers import RandomWalk, RandomWalkConfig

        n = 256
        for preset, policy in (
            ("toys-val", "uniform"),
            ("toys-val", "random-walk:20"),
            ("office", "uniform"),
            ("office", "random-walk:20"),
        ):
            env = WaypointExploreEnv(n, preset=preset, solved_cells=0)
            walk, dummy = RandomWalk(RandomWalkConfig(sigma=20.0)), {"map": np.zeros((n, 1))}
            if policy == "uniform":
                sampler = lambda: rng.uniform(-10, 10, size=(n, 2)).astype(np.float32)  # noqa: E731
            else:
                sampler = lambda env=env, walk=walk, dummy=dummy: walk.act(dummy, env.planner_info())  # noqa: E731
            cpu0 = time.process_time()
            sps = steps_per_second(env, n, args.seconds, sampler)
            cpu = time.process_time() - cpu0
            rows.append(
                {
                    "env": "navrl/WaypointExplore-v0",
                    "preset": preset,
                    "actions": policy,
                    "num_envs": n,
                    "waypoints_per_s": round(sps),
                    "steps_per_s": round(sps),
                    "ratio_to_reference": sps / reference,
                    "cpu_s_of_run": round(cpu, 2),
                    "numba_threads": int(os.environ.get("NUMBA_NUM_THREADS", os.cpu_count() or 1)),
                    "load_average_1min": os.getloadavg()[0],
                }
            )
            ratio = sps / reference
            print(f"WaypointExplore {preset:8s} {policy:15s} N={n:5d}: {sps:10,.0f} waypoints/s ({ratio:.4f} x ref)")
    # navrl/WaypointNav3D-v0 (issue 18): 64 x 64 depth to 10 m; target >= 15,000 steps/s at N = 1,024
    for family in ("office", "maze") if "waypoint-nav-3d" in args.envs else ():
        n = 1024
        env = navrl.make_vec("navrl/WaypointNav3D-v0", num_envs=n, world={"family": family})
        sps = steps_per_second(env, n, args.seconds, lambda n=n: rng.integers(6, size=n))
        batches = [rng.integers(6, size=n) for _ in range(20)]
        cpu0 = time.process_time()
        for a in batches:  # CPU seconds per step: what a busy machine changes least (with one numba thread)
            env.step(a)
        per_cpu_s = len(batches) * n / (time.process_time() - cpu0)
        rows.append(
            {
                "env": "navrl/WaypointNav3D-v0",
                "sensing": "depth",
                "world": family,
                "num_envs": n,
                "steps_per_s": round(sps),
                "steps_per_cpu_s": round(per_cpu_s),
                "ratio_to_reference": sps / reference,
                "numba_threads": int(os.environ.get("NUMBA_NUM_THREADS", os.cpu_count() or 1)),
                "load_average_1min": os.getloadavg()[0],
            }
        )
        print(f"WaypointNav3D {family:10s} N={n:5d}: {sps:12,.0f} steps/s  ({sps / reference:.3f} x reference), "
              f"{per_cpu_s:,.0f} steps per CPU second")  # fmt: skip
    atomic_write_json(
        args.out,
        {
            "benchmark": "env_steps",
            "command": "python benchmarks/env_steps.py " + " ".join(sys.argv[1:]),
            "machine": {
                "cpus": os.cpu_count(),
                "python": platform.python_version(),
                "platform": platform.platform(),
            },
            "navrl_version": navrl.__version__,
            "reference": {
                "env": "gymnasium CartPoleVectorEnv",
                "num_envs": 1024,
                "steps_per_s": round(reference),
            },
            "results": rows,
        },
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
