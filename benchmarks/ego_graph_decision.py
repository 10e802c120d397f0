"""Wall-clock time of one ego-graph decision (seed 000's Baseline-2 needed 130 s at depth 5).

Run: ``.venv/bin/python benchmarks/ego_graph_decision.py [--calls 300] [--episodes 200]
[--out benchmarks/results/ego_graph_decision.json]``

For N = 1 and 64 robots and depth 1 and 5, the planner acts on a ``navrl/RoughTerrain-v0`` batch
that it drives itself (so the poses are the ones it meets in use); each call is timed alone and
the figure is the median over calls of (call time / N), per robot-decision. The target is < 10 ms
per robot-decision at depth 5. With ``--episodes`` > 0 it also records success over that many
test episodes (seed 0) of both depths and of bearing-only, for reference.
"""

from __future__ import annotations

import argparse
import os
import platform
import shlex
import sys
import time

import numpy as np

import navrl
from navrl.core.io import atomic_write_json
from navrl.eval.runner import Policy, run_episodes, summarize
from navrl.planners.bearing import BearingOnly
from navrl.planners.ego_graph import EgoGraph


def decision_times(depth: int, n: int, calls: int, warmup: int = 20) -> dict[str, float]:
    """Per robot-decision seconds: median, 10th and 90th percentile over ``calls`` timed calls."""
    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=n, sensing="zero")
    planner = EgoGraph({"depth": depth})
    obs, _ = env.reset(seed=0)
    per_robot = []
    for k in range(warmup + calls):
        info = env.planner_info()
        t0 = time.perf_counter()
        actions = planner.act(obs, info)
        dt = time.perf_counter() - t0
        if k >= warmup:
            per_robot.append(dt / n)
        obs, *_ = env.step(actions)
    t = np.asarray(per_robot)
    return {
        "median_s": float(np.median(t)),
        "p10_s": float(np.percentile(t, 10)),
        "p90_s": float(np.percentile(t, 90)),
        "calls": calls,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--calls", type=int, default=300, help="timed calls per configuration")
    parser.add_argument("--episodes", type=int, default=200, help="test episodes for the success table; 0 skips")
    parser.add_argument("--out", default="benchmarks/results/ego_graph_decision.json")
    args = parser.parse_args()

    rows = []
    for depth in (1, 5):
        for n in (1, 64):
            r = decision_times(depth, n, args.calls)
            rows.append({"depth": depth, "num_robots": n, "nodes_per_robot": EgoGraph({"depth": depth}).num_nodes, **r})
            print(f"depth {depth}  N = {n:3d}: {r['median_s'] * 1e3:.3f} ms per robot-decision (median)")
    success = []
    if args.episodes > 0:
        policies: list[tuple[str, str, Policy]] = [("bearing-only", "zero", BearingOnly())]
        policies += [(f"ego-graph-d{d}", "zero", EgoGraph({"depth": d})) for d in (1, 5)]
        for name, sensing, policy in policies:
            env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=min(200, args.episodes), sensing=sensing)
            s = summarize(run_episodes(env, policy, args.episodes, seed=0))
            success.append({"policy": name, **s})
            print(f"{name:14s} success {s['success_pct']:.1f} %  tip-over {s['tip_over_pct']:.1f} %")
    result = {
        "benchmark": "ego_graph_decision",
        "command": " ".join(["python", *map(shlex.quote, sys.argv)]),
        "target": "depth 5 < 10 ms per robot-decision (seed 000: 130 s)",
        "machine": {"platform": platform.platform(), "python": platform.python_version(), "cpus": os.cpu_count()},
        "decision_time_per_robot": rows,
        "success_test_seed0": success,
    }
    atomic_write_json(args.out, result)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
