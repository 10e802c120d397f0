"""A* planning time on full RoughTerrain-v0 maps (2001 x 2001 grid points, 0.1 m), and a reference.

Run: ``.venv/bin/python benchmarks/astar_planning.py [--worlds 2] [--pairs 20] [--seed 0]``
(writes ``benchmarks/results/astar_planning.json``; ``--out`` elsewhere).

Per world (``generate_terrain(TerrainConfig(), rng)``, the env's default Gaussian hills):

* ``pairs`` start/goal pairs 10 to 30 m apart on passable cells (like the env's episodes), timed
  three ways: :func:`astar` forward at full resolution (stride 1); the planner's search, which
  starts from the end with the smaller safe region when no safe route joins them (stride 1); and
  the planner's default, that search at stride 2 (1001 x 1001).
* corner to corner (the long diagonal, ~283 m) at stride 1 and 2: the longest search a plan
  can make on these maps (env goals are 10 to 30 m away).
* the case that floods: a goal ~20 m away in a small safe pocket (100 to 5,000 cells) enclosed by
  impassable ground, searched forward (A* closes every cell it reaches safely before it crosses
  the impassable ring) and as the planner searches it (backward, from the pocket).

Reference: scipy's Dijkstra is too slow on 4 M nodes, so the reference is a plain pure-Python A*
with :mod:`heapq` (lazy deletion, the same edge costs and heuristic) on a 400 x 400 crop; both
find the same path costs there, and the speed ratio is reported.
"""

from __future__ import annotations

import argparse
import heapq
import math
import os
import platform
import sys
import time
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

import navrl
from navrl.core.io import atomic_write_json
from navrl.planners.astar import AStarConfig, AStarWorkspace, astar, cost_grid, passable_components
from navrl.worlds import TerrainConfig, generate_terrain

T = TypeVar("T")


def python_astar(cost: NDArray[np.float32], start: tuple[int, int], goal: tuple[int, int], cell_m: float) -> float:
    """Reference A*: heapq with lazy deletion, lists for g and closed; the cost definition of astar()."""
    rows, cols = cost.shape
    c = cost.astype(np.float64).ravel().tolist()
    g = [math.inf] * (rows * cols)
    closed = bytearray(rows * cols)
    gi, gj = goal
    moves = [(di, dj, 0.5 * cell_m * math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj]
    s = start[0] * cols + start[1]
    g[s] = 0.0
    heap = [(cell_m * math.hypot(start[0] - gi, start[1] - gj), s)]
    target = gi * cols + gj
    while heap:
        _, node = heapq.heappop(heap)
        if closed[node]:
            continue
        closed[node] = 1
        if node == target:
            return g[node]
        i, j = divmod(node, cols)
        for di, dj, half in moves:
            ni, nj = i + di, j + dj
            if 0 <= ni < rows and 0 <= nj < cols:
                other = ni * cols + nj
                new = g[node] + half * (c[node] + c[other])
                if new < g[other]:
                    g[other] = new
                    heapq.heappush(heap, (new + cell_m * math.hypot(ni - gi, nj - gj), other))
    return math.inf


def draw_pairs(
    rng: np.random.Generator, passable: NDArray[np.bool_], cell_m: float, count: int, margin_cells: int = 50
) -> list[tuple[NDArray[np.int64], NDArray[np.int64]]]:
    """``count`` (start, goal) cells 10 to 30 m apart, both passable, ``margin_cells`` inside the map."""
    n = passable.shape[0]
    pairs: list[tuple[NDArray[np.int64], NDArray[np.int64]]] = []
    while len(pairs) < count:
        start = rng.integers(margin_cells, n - margin_cells, 2)
        d, a = rng.uniform(10.0, 30.0) / cell_m, rng.uniform(-math.pi, math.pi)
        goal = np.round(start + d * np.array([math.sin(a), math.cos(a)])).astype(np.int64)
        if (goal < margin_cells).any() or (goal >= n - margin_cells).any():
            continue
        if passable[tuple(start)] and passable[tuple(goal)]:
            pairs.append((start, goal))
    return pairs


def timed(fn: Callable[..., T], *args: Any, **kwargs: Any) -> tuple[float, T]:
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return time.perf_counter() - t0, out


def planner_search(
    cost: NDArray[np.float32],
    labels: NDArray[np.int32],
    sizes: NDArray[np.int64],
    start: NDArray[np.int64],
    goal: NDArray[np.int64],
    cell_m: float,
    ws: AStarWorkspace,
) -> tuple[NDArray[np.int64], float]:
    """The search AStar._plan runs: from the end with the smaller safe region if they are apart."""
    ls, lg = labels[tuple(start)], labels[tuple(goal)]

    def cells(label: int) -> int:
        return 0 if label < 0 else int(sizes[label])

    if ls != lg and cells(lg) < cells(ls):
        return astar(cost, goal, start, 1.0, cell_m, workspace=ws)
    return astar(cost, start, goal, 1.0, cell_m, workspace=ws)


def summary(seconds: list[float]) -> dict[str, float]:
    a = np.asarray(seconds)
    return {"median_s": float(np.median(a)), "p90_s": float(np.percentile(a, 90)), "max_s": float(a.max())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--worlds", type=int, default=2)
    parser.add_argument("--pairs", type=int, default=20, help="start/goal pairs per world")
    parser.add_argument("--reference-pairs", type=int, default=8, help="pairs on the 400 x 400 crop")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="benchmarks/results/astar_planning.json")
    args = parser.parse_args()

    config = AStarConfig()
    terrain_config = TerrainConfig()
    cell = terrain_config.cell_m
    rng = np.random.default_rng(args.seed)
    warm = np.ones((8, 8), np.float32)
    astar(warm, np.array([0, 0]), np.array([7, 7]))  # compile (or load the cached kernels)
    passable_components(warm, config.impassable_cost)

    times: dict[str, list[float]] = {"forward_stride1": [], "planner_stride1": [], "planner_stride2": []}
    expanded: dict[str, list[int]] = {k: [] for k in times}
    build, corner, flood = [], [], []
    for w in range(args.worlds):
        heights = generate_terrain(terrain_config, rng).heights
        t_build, full = timed(cost_grid, heights, cell, config)
        t_label, (labels, sizes) = timed(passable_components, full, config.impassable_cost)
        coarse = np.ascontiguousarray(full[::2, ::2])
        labels2, sizes2 = passable_components(coarse, config.impassable_cost)
        build.append({"world": w, "cost_grid_s": t_build, "components_s": t_label})
        ws1, ws2 = AStarWorkspace(full.shape), AStarWorkspace(coarse.shape)
        for start, goal in draw_pairs(rng, full < config.impassable_cost, cell, args.pairs):
            t, _ = timed(astar, full, start, goal, 1.0, cell, workspace=ws1)
            times["forward_stride1"].append(t)
            expanded["forward_stride1"].append(ws1.expanded)
            t, _ = timed(planner_search, full, labels, sizes, start, goal, cell, ws1)
            times["planner_stride1"].append(t)
            expanded["planner_stride1"].append(ws1.expanded)
            s2, g2 = start // 2, goal // 2
            t, _ = timed(planner_search, coarse, labels2, sizes2, s2, g2, 2 * cell, ws2)
            times["planner_stride2"].append(t)
            expanded["planner_stride2"].append(ws2.expanded)
        n = full.shape[0]
        for stride, grid, ws in ((1, full, ws1), (2, coarse, ws2)):
            m = grid.shape[0]
            t, (_, c) = timed(astar, grid, np.array([0, 0]), np.array([m - 1, m - 1]), 1.0, stride * cell, workspace=ws)
            corner.append({"world": w, "stride": stride, "seconds": t, "expanded": ws.expanded, "cost_m": c})
        # the flood: a goal in the smallest safe pocket of 100+ cells near the middle, start in the largest region
        big = int(np.argmax(sizes))
        pockets = np.flatnonzero((sizes >= 100) & (sizes <= 5000))
        mid = labels[n // 2 - 300 : n // 2 + 300, n // 2 - 300 : n // 2 + 300]
        near = [p for p in pockets if (mid == p).any()]
        if near:
            goal = np.argwhere(labels == near[0])[0]
            ring = np.argwhere(labels == big)
            start = ring[np.argmin(np.abs(np.hypot(*(ring - goal).T) - 200.0))]  # ~20 m away
            t_fwd, _ = timed(astar, full, start, goal, 1.0, cell, workspace=ws1)
            e_fwd = ws1.expanded
            t_plan, _ = timed(planner_search, full, labels, sizes, start, goal, cell, ws1)
            flood.append(
                {
                    "world": w,
                    "pocket_cells": int(sizes[near[0]]),
                    "distance_m": float(np.hypot(*(start - goal)) * cell),
                    "forward_s": t_fwd,
                    "forward_expanded": e_fwd,
                    "planner_s": t_plan,
                    "planner_expanded": ws1.expanded,
                }
            )

    # reference on a 400 x 400 crop of the last world
    crop = np.ascontiguousarray(full[800:1200, 800:1200])
    crop_labels, _ = passable_components(crop, config.impassable_cost)
    ref_rows = []
    pairs = [
        (s, g)
        for s, g in draw_pairs(rng, crop < config.impassable_cost, cell, 4 * args.reference_pairs, margin_cells=20)
        if crop_labels[tuple(s)] == crop_labels[tuple(g)]
    ][: args.reference_pairs]
    ws = AStarWorkspace(crop.shape)
    for start, goal in pairs:
        t_numba, (_, c_numba) = timed(astar, crop, start, goal, 1.0, cell, workspace=ws)
        t_py, c_py = timed(python_astar, crop, tuple(start), tuple(goal), cell)
        ref_rows.append(
            {
                "numba_s": t_numba,
                "python_s": t_py,
                "cost_m": c_numba,
                "cost_match": math.isclose(c_numba, c_py, rel_tol=1e-9),
            }
        )
    ratio = sum(r["python_s"] for r in ref_rows) / sum(r["numba_s"] for r in ref_rows)

    result: dict[str, Any] = {
        "benchmark": "astar_planning",
        "command": "python benchmarks/astar_planning.py " + " ".join(sys.argv[1:]),
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform()},
        "navrl_version": navrl.__version__,
        "grid": {"points": terrain_config.grid_points, "cell_m": cell, "worlds": args.worlds},
        "config": {k: getattr(config, k) for k in config.__dataclass_fields__},
        "pairs_10_30m": {
            k: {**summary(v), "median_expanded": float(np.median(expanded[k])), "count": len(v)}
            for k, v in times.items()
        },
        "corner_to_corner": corner,
        "enclosed_goal": flood,
        "build_per_world": build,
        "reference_400x400": {
            "pairs": len(ref_rows),
            "python_heapq_total_s": sum(r["python_s"] for r in ref_rows),
            "numba_total_s": sum(r["numba_s"] for r in ref_rows),
            "speed_ratio": ratio,
            "all_costs_match": all(r["cost_match"] for r in ref_rows),
            "rows": ref_rows,
        },
    }
    atomic_write_json(args.out, result)

    print(f"A* on {terrain_config.grid_points}^2 grids, {args.worlds} worlds x {args.pairs} pairs 10-30 m apart:")
    for k, v in result["pairs_10_30m"].items():
        print(f"  {k:16s} median {v['median_s'] * 1e3:7.1f} ms  max {v['max_s'] * 1e3:7.1f} ms")
    for r in corner:
        print(f"  corner to corner, stride {r['stride']}: {r['seconds']:.3f} s ({r['expanded']:,} cells closed)")
    for r in flood:
        print(
            f"  enclosed goal ({r['pocket_cells']} cells): forward {r['forward_s']:.3f} s, "
            f"planner {r['planner_s'] * 1e3:.1f} ms"
        )
    print(
        f"  cost grid + components per world: "
        f"{np.mean([b['cost_grid_s'] + b['components_s'] for b in build]) * 1e3:.0f} ms"
    )
    ref = result["reference_400x400"]
    print(
        f"  400x400 crop: pure-Python heapq {ref['python_heapq_total_s']:.2f} s"
        f" vs numba {ref['numba_total_s'] * 1e3:.1f} ms over {ref['pairs']} pairs:"
        f" {ratio:.0f}x faster, costs match: {ref['all_costs_match']}"
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
