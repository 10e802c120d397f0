"""Explored cells after k waypoints on navrl/WaypointExplore-v0 (seed 004 Fig. 4.5b / 4.7b as numbers).

Random walks (sigma in {2, 5, 10, 20, 50, 100}: the variance of each offset component) and the frontier
planner, with the naive navigator, on the three validation toy mazes (``runs`` seeded starts each) and
in the office (variant 0, ``office_runs`` seeded starts); explored cells = voxels seen (mean +- std over
the runs) after k = 8, 16, 32, 64, 128 waypoints. An episode that ended early (collision) keeps its
last count. ``solved_cells=0``: no episode ends at 3,000 cells.

    NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/waypoint_explore_table.py
writes results/waypoint-explore/table.md and table.json.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from navrl.envs.waypoint_explore import WaypointExploreEnv
from navrl.planners.waypoint_explorers import FrontierPlanner, RandomWalk, RandomWalkConfig

KS = (8, 16, 32, 64, 128)
SIGMAS = (2, 5, 10, 20, 50, 100)
COMMAND = "NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/waypoint_explore_table.py"
SEED_SAYS = {
    "toys": "seed (Fig. 4.5b): its agent 'a little over 1,000 cells, about a third of a map', faster early; "
    "random walks end higher and improve with sigma",
    "office": "seed (Fig. 4.7b): the room holds ~4,000 cells, the random walk leaves about a quarter unseen "
    "(~3,000 seen), the agent clearly less",
}


def run(preset: str, planner, rows: int, seed: int) -> tuple[np.ndarray, int]:
    """(rows, len(KS)) explored cells after each k, and the number of collisions."""
    env = WaypointExploreEnv(rows, preset=preset, solved_cells=0)
    worlds = np.arange(rows) % env.config.world.count
    obs, _ = env.reset(seed=seed, options={"world": worlds})
    cur = env.explored.copy()
    done = np.zeros(rows, bool)
    out = np.zeros((rows, len(KS)), np.int64)
    collisions = 0
    for k in range(1, KS[-1] + 1):
        obs, _, _, _, info = env.step(planner.act(obs, env.planner_info()))
        live = ~done
        cur[live] = env.explored[live]
        if "final_info" in info:
            fi = info["final_info"]
            ended = fi["_explored_cells"] & live
            cur[ended] = fi["explored_cells"][ended]
            collisions += int((fi["outcome"][ended] == "collision").sum())
            done |= ended
        if k in KS:
            out[:, KS.index(k)] = cur
    return out, collisions


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=10, help="seeded starts per validation maze")
    ap.add_argument("--office-runs", type=int, default=10)
    ap.add_argument("--out", type=Path, default=Path("results/waypoint-explore"))
    args = ap.parse_args()
    methods = [(f"random walk sigma={s}", lambda s=s: RandomWalk(RandomWalkConfig(sigma=s, seed=s))) for s in SIGMAS]
    methods.append(("frontier planner", FrontierPlanner))
    results: dict = {"command": COMMAND, "ks": KS, "seed_says": SEED_SAYS, "rows": {}}
    t0 = time.time()
    for world, preset, rows in (("toys", "toys-val", 3 * args.runs), ("office", "office", args.office_runs)):
        for name, make in methods:
            cells, col = run(preset, make(), rows, seed=1000)
            results["rows"][f"{world}/{name}"] = {
                "mean": cells.mean(0).round(1).tolist(),
                "std": cells.std(0).round(1).tolist(),
                "runs": rows,
                "collisions": col,
            }
            print(world, name, cells.mean(0).round(0), f"({time.time() - t0:.0f} s)", flush=True)
    results["seconds"] = round(time.time() - t0, 1)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table.json").write_text(json.dumps(results, indent=1))
    lines = [
        "# navrl/WaypointExplore-v0: explored cells after k waypoints (naive navigator)",
        "",
        f"Command: `{COMMAND}` ({results['seconds']} s). Mean +- std over runs; cells = voxels seen.",
        "",
    ]
    for world, title in (
        ("toys", f"Validation toy mazes (3 layouts x {args.runs} starts)"),
        ("office", f"Office, variant 0 ({args.office_runs} starts)"),
    ):
        lines += [
            f"## {title}",
            "",
            "| planner | " + " | ".join(f"k = {k}" for k in KS) + " | collisions |",
            "|---|" + "---|" * (len(KS) + 1),
        ]
        for name, _ in methods:
            r = results["rows"][f"{world}/{name}"]
            cells = " | ".join(f"{m:.0f} +- {s:.0f}" for m, s in zip(r["mean"], r["std"], strict=True))
            lines.append(f"| {name} | {cells} | {r['collisions']} |")
        lines += ["| learned planner | (added after training) |", "", SEED_SAYS[world], ""]
    (args.out / "table.md").write_text("\n".join(lines))


if __name__ == "__main__":
    main()
