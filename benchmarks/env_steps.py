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

Issue 21: every batched figure is steady-state and reproducible: each configuration draws its actions from its
own generator (seeded by the configuration's name, so the action stream no longer depends on which configurations
ran before it), 64 batches cycled after a warm-up of ``--warmup`` steps; beside each figure are ``reset_rate`` (rows
reset per row-step while timed), ``steps_per_s_forced_resets`` (the same with ``--forced-reset`` (1 %) of rows also
reset every step, through ``reset_idx``) and ``steps_per_cpu_s`` (CPU time: what a busy machine changes least).
``--single`` (on by default) adds ``gymnasium.make`` single envs stepped one by one with random actions, resetting
when an episode ends, beside Gymnasium's ``CartPole-v1`` measured the same way in the same run (issue 21's targets:
>= 30,000 steps/s for RoughTerrain zero / immediate, >= 15,000 for local sensing, Moose and LidarNav), and
``--resets`` the cost of a reset per row (``reset_idx`` of a few rows of a 1,024-row batch) beside a step per row.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
import zlib

import numpy as np

import navrl
from navrl.core.io import atomic_write_json
from navrl.envs.rough_terrain import SENSING

LIDAR_SENSING = ("range-10", "lidar-100", "lidar-100-to-10")


def _commit() -> str:
    """The git commit of the navrl code that ran (``PYTHONPATH`` may point at another checkout), or ``"unknown"``."""
    import subprocess

    try:
        where = os.path.dirname(os.path.abspath(navrl.__file__))
        out = subprocess.run(["git", "-C", where, "describe", "--always", "--dirty"], capture_output=True, text=True)
        return out.stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def _seed_of(name: str) -> int:
    """A fixed action seed per configuration (CRC-32 of its name: stable across runs and Python processes)."""
    return zlib.crc32(name.encode())


def measure(env, n: int, seconds: float, sample, name: str, forced_reset: float = 0.01, warmup: int = 20) -> dict:
    """Steady-state steps/s of a batched env: the median over 5 windows, random actions from a generator seeded by
    ``name`` (``sample(rng)`` gives one batch), the reset rate beside it, then the same with ``forced_reset`` of the
    rows also reset every step (``reset_idx``, charged to the figure)."""
    rng = np.random.default_rng(_seed_of(name))
    batches = [sample(rng) for _ in range(64)]
    env.reset(seed=0)
    for k in range(warmup):  # compile numba kernels, generate worlds, let episodes start ending
        env.step(batches[k % len(batches)])
    out = {}
    for label, fraction in (("", 0.0), ("_forced_resets", forced_reset)) if forced_reset else (("", 0.0),):
        forced = round(fraction * n) if n > 1 else 0
        every = max(1, round(1 / fraction)) if n == 1 and fraction > 0 else 0  # N = 1: a reset every 1 / fraction steps
        mask_rng = np.random.default_rng(_seed_of(name) + 1)
        masks = [np.zeros(n, bool) for _ in range(64)]  # drawn before timing
        for m in masks:
            m[mask_rng.choice(n, max(forced, 1), replace=False)] = True
        rates, cpu_rates, resets, row_steps = [], [], 0, 0
        for _ in range(5):
            steps, t0, c0 = 0, time.perf_counter(), time.process_time()
            while time.perf_counter() - t0 < seconds / 10:
                for a in batches[steps % 64 : steps % 64 + 8]:
                    _, _, term, trunc, _ = env.step(a)
                    resets += int(np.count_nonzero(term | trunc))
                    steps += 1
                    if forced or (every and steps % every == 0):
                        mask = masks[steps % 64]
                        env.reset_idx(mask)
                        resets += int(np.count_nonzero(mask))
            rates.append(steps * n / (time.perf_counter() - t0))
            cpu_rates.append(steps * n / max(time.process_time() - c0, 1e-9))
            row_steps += steps * n
        out[f"steps_per_s{label}"] = round(float(np.median(rates)))
        out[f"steps_per_cpu_s{label}"] = round(float(np.median(cpu_rates)))
        out[f"reset_rate{label}"] = resets / row_steps
    out["action_seed"] = _seed_of(name)
    return out


def _fmt(r: dict, reference: float) -> str:
    return (
        f"{r['steps_per_s']:12,.0f} steps/s ({r['steps_per_s'] / reference:.3f} x ref, resets "
        f"{100 * r['reset_rate']:.2f} % of rows/step; {r['steps_per_cpu_s']:,.0f} per CPU s) | forced "
        f"{100 * r.get('reset_rate_forced_resets', 0):.2f} %: {r.get('steps_per_s_forced_resets', 0):,.0f} steps/s, "
        f"{r.get('steps_per_cpu_s_forced_resets', 0):,.0f} per CPU s"
    )


def single_env_rate(env_id: str, seconds: float, **kwargs) -> dict:
    """Steps/s of one ``gymnasium.make`` env stepped one action at a time (random actions from a seeded action
    space), reset when an episode ends: the median of 3 windows, in wall-clock and CPU time, and the reset rate."""
    import gymnasium as gym

    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(_seed_of(env_id + repr(kwargs)))
    actions = [env.action_space.sample() for _ in range(1000)]
    for a in actions[:20]:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    rates, cpu_rates, resets, total = [], [], 0, 0
    for _ in range(3):
        steps, t0, c0 = 0, time.perf_counter(), time.process_time()
        while time.perf_counter() - t0 < seconds / 3:
            for a in actions[steps % 1000 : steps % 1000 + 100]:
                _, _, term, trunc, _ = env.step(a)
                steps += 1
                if term or trunc:
                    env.reset()
                    resets += 1
        rates.append(steps / (time.perf_counter() - t0))
        cpu_rates.append(steps / max(time.process_time() - c0, 1e-9))
        total += steps
    return {
        "steps_per_s": round(float(np.median(rates))),
        "steps_per_cpu_s": round(float(np.median(cpu_rates))),
        "reset_rate": resets / total,
    }


def reset_cost(env_id: str, rows: int = 3, calls: int = 100, **kwargs) -> dict:
    """Microseconds per row of ``reset_idx`` of ``rows`` random rows of a 1,024-row batch, beside a step per row
    (random actions), both in CPU time."""
    n = 1024
    env = navrl.make_vec(env_id, num_envs=n, **kwargs)
    env.reset(seed=0)
    rng = np.random.default_rng(_seed_of(env_id + "resets"))
    env.single_action_space.seed(0)
    batches = [np.stack([env.single_action_space.sample() for _ in range(n)]) for _ in range(4)]
    for a in batches:
        env.step(a)
    c0 = time.process_time()
    for _ in range(calls):
        mask = np.zeros(n, bool)
        mask[rng.choice(n, rows, replace=False)] = True
        env.reset_idx(mask)
    reset_us = (time.process_time() - c0) / (calls * rows) * 1e6
    c0 = time.process_time()
    for k in range(10):
        env.step(batches[k % 4])
    step_us = (time.process_time() - c0) / (10 * n) * 1e6
    return {"reset_us_per_row": round(reset_us, 2), "step_us_per_row": round(step_us, 2), "ratio": reset_us / step_us}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=2.0, help="timed seconds per configuration")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--out", default="benchmarks/results/env_steps.json")
    parser.add_argument("--forced-reset", type=float, default=0.01, help="fraction of rows reset every step (column)")
    parser.add_argument("--warmup", type=int, default=20, help="steps before timing")
    parser.add_argument("--single", action=argparse.BooleanOptionalAction, default=True, help="single-env figures")
    parser.add_argument("--resets", action=argparse.BooleanOptionalAction, default=True, help="reset cost per row")
    parser.add_argument(
        "--envs",
        nargs="+",
        default=["rough-terrain", "lidar-nav", "indoor-explore", "uav-goal-nav"],
        choices=["rough-terrain", "lidar-nav", "indoor-explore", "uav-goal-nav", "waypoint-explore", "waypoint-nav-3d"],
    )
    args = parser.parse_args()

    from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv

    opts = {"forced_reset": args.forced_reset, "warmup": args.warmup}
    ref = measure(
        CartPoleVectorEnv(num_envs=1024), 1024, args.seconds, lambda r: r.integers(2, size=1024), "cartpole", 0.0
    )
    reference = ref["steps_per_s"]
    print(f"reference CartPoleVectorEnv N=1024: {reference:,.0f} steps/s")
    rows: list[dict] = []
    singles: list[dict] = []
    if args.single:
        single_cases = [("CartPole-v1", {})]
        single_cases += [("navrl/RoughTerrain-v0", {"sensing": m}) for m in SENSING]
        single_cases += [("navrl/Moose-v0", {"sensing": m}) for m in ("lidar", "lidar-body")]
        single_cases += [("navrl/LidarNav-v0", {"sensing": m}) for m in LIDAR_SENSING]
        for env_id, kwargs in single_cases:
            r = {
                "env": env_id,
                **kwargs,
                "num_envs": 1,
                "face": "gymnasium.make",
                **single_env_rate(env_id, args.seconds, **kwargs),
            }
            if env_id == "CartPole-v1":
                cartpole = r["steps_per_s"]
            r["ratio_to_cartpole"] = r["steps_per_s"] / cartpole
            singles.append(r)
            print(f"single {env_id:22s} {kwargs.get('sensing', ''):15s}: {r['steps_per_s']:9,.0f} steps/s "
                  f"({r['ratio_to_cartpole']:.3f} x CartPole-v1; {r['steps_per_cpu_s']:,.0f} per CPU s; "
                  f"resets {100 * r['reset_rate']:.2f} % of steps)")  # fmt: skip
    resets: list[dict] = []
    for env_id, kwargs in (
        [("navrl/LidarNav-v0", {}), ("navrl/RoughTerrain-v0", {}), ("navrl/Moose-v0", {})] if args.resets else []
    ):
        r = {"env": env_id, **kwargs, "num_envs": 1024, **reset_cost(env_id, **kwargs)}
        resets.append(r)
        print(f"reset {env_id:22s}: {r['reset_us_per_row']:8.1f} us per row vs a step {r['step_us_per_row']:.2f} us "
              f"per row ({r['ratio']:.1f} steps)")  # fmt: skip
    for sensing in SENSING if "rough-terrain" in args.envs else ():
        for n in args.sizes:
            env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=n, sensing=sensing)
            r = measure(env, n, args.seconds, lambda g, n=n: g.integers(3, size=n), f"rough-{sensing}-{n}", **opts)
            rows.append({"sensing": sensing, "num_envs": n, **r, "ratio_to_reference": r["steps_per_s"] / reference})
            print(f"{sensing:15s} N={n:5d}: {_fmt(r, reference)}")
    # navrl/LidarNav-v0 (issue 7): 15 obstacles, per lidar set-up; target >= 100,000 steps/s at N = 1,024, 100 beams
    for sensing in LIDAR_SENSING if "lidar-nav" in args.envs else ():
        for n in args.sizes:
            env = navrl.make_vec("navrl/LidarNav-v0", num_envs=n, sensing=sensing)

            def actions(g: np.random.Generator, n: int = n) -> np.ndarray:
                return np.stack([g.uniform(0, 1, n), g.uniform(-1, 1, n)], axis=1).astype(np.float32)

            r = measure(env, n, args.seconds, actions, f"lidar-{sensing}-{n}", **opts)
            rows.append({"env": "navrl/LidarNav-v0", "sensing": sensing, "num_envs": n, **r,
                         "ratio_to_reference": r["steps_per_s"] / reference})  # fmt: skip
            print(f"LidarNav {sensing:15s} N={n:5d}: {_fmt(r, reference)}")
    # navrl/IndoorExplore-v0 (issue 16): A1 + O1, scenes A and D; target >= 20,000 steps/s at N = 1,024
    if "indoor-explore" in args.envs:
        n = 1024
        env = navrl.make_vec("navrl/IndoorExplore-v0", num_envs=n, preset="a1-o1")
        r = measure(env, n, args.seconds, lambda g: g.integers(6, size=n), "indoor-a1-o1", **opts)
        rows.append({"env": "navrl/IndoorExplore-v0", "sensing": "O1", "actions": "A1", "num_envs": n, **r,
                     "ratio_to_reference": r["steps_per_s"] / reference})  # fmt: skip
        print(f"IndoorExplore A1 O1       N={n:5d}: {_fmt(r, reference)}")
    # navrl/UAVGoalNav-v0 (issue 17): quadrotor + controller at decimation 4, preset paper; targets at N = 1,024:
    # >= 300,000 steps/s without the camera (sensing state), >= 15,000 with the 48 x 64 camera
    n = 1024
    for sensing in ("state", "O2", "O1") if "uav-goal-nav" in args.envs else ():
        env = navrl.make_vec("navrl/UAVGoalNav-v0", num_envs=n, sensing=sensing)
        sample = lambda g: g.uniform(-1, 1, size=(1024, 3)).astype(np.float32)  # noqa: E731
        r = measure(env, n, args.seconds, sample, f"uav-{sensing}", **opts)
        rows.append({"env": "navrl/UAVGoalNav-v0", "sensing": sensing, "num_envs": n, **r,
                     "ratio_to_reference": r["steps_per_s"] / reference})  # fmt: skip
        print(f"UAVGoalNav {sensing:15s} N={n:5d}: {_fmt(r, reference)}")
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
                sampler = lambda g: g.uniform(-10, 10, size=(n, 2)).astype(np.float32)  # noqa: E731
            else:
                sampler = lambda g, env=env, walk=walk, dummy=dummy: walk.act(dummy, env.planner_info())  # noqa: E731
            r = measure(env, n, args.seconds, sampler, f"waypoint-explore-{preset}-{policy}", **opts)
            sps = r["steps_per_s"]
            rows.append(
                {
                    "env": "navrl/WaypointExplore-v0",
                    "preset": preset,
                    "actions": policy,
                    "num_envs": n,
                    "waypoints_per_s": sps,
                    **r,
                    "ratio_to_reference": sps / reference,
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
        r = measure(env, n, args.seconds, lambda g, n=n: g.integers(6, size=n), f"waypoint-nav-3d-{family}", **opts)
        sps, per_cpu_s = r["steps_per_s"], r["steps_per_cpu_s"]
        rows.append(
            {
                "env": "navrl/WaypointNav3D-v0",
                "sensing": "depth",
                "world": family,
                "num_envs": n,
                **r,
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
            "navrl_commit": _commit(),
            "reference": {"env": "gymnasium CartPoleVectorEnv", "num_envs": 1024, **ref},
            "settings": {"seconds": args.seconds, "forced_reset": args.forced_reset, "warmup": args.warmup},
            "load_average_1min": os.getloadavg()[0],
            "single_env": singles,
            "reset_cost": resets,
            "results": rows,
        },
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
