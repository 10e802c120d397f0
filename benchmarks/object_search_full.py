"""Seed 004's full system (§3.8, §4.6): precision and recall of found monitors after k waypoints, per planner.

Run: ``NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/object_search_full.py [--runs 10] [--res 1024]``
(writes ``results/object-search/full_system.json`` and ``full_system.md``).

``navrl/WaypointExplore-v0`` in the office (variant 0, ``preset="office"``: the voxel map's obstacle detection
from depth, the naive navigator, 1.5 m flight height) with a global planner (random walk sigma = 20, the code's
full-system value, and navrl's frontier planner), ``runs`` seeded starts each, 128 waypoints. After every
waypoint the drone's RGB camera (``--res``, 90 deg) takes one frame at the pose it reached, looking along its
heading; the detector (:mod:`navrl.sensors.object_detection`, code parameters) adds its detections to the
run's own target voxel map (``VoxelMapConfig.office()``: threshold 2); the reported objects after k = 8, 16,
32, 64, 128 waypoints are the target voxels' centres, scored with
:func:`navrl.eval.object_search.score_objects` (the code's precision and recall; mean +- std over runs). A
run that collides keeps its last figures. One frame per waypoint is navrl's simplification (the seed's drone
also saw the view along its legs); the local navigator is the naive one, not a trained policy. Seed (random
walk): recall ~50 % at precision ~85 %.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from navrl.core.io import atomic_write_json, atomic_write_text
from navrl.envs.waypoint_explore import WaypointExploreEnv
from navrl.eval.object_search import score_objects
from navrl.mapping.voxel3d import VoxelMap3D, VoxelMapConfig
from navrl.planners.waypoint_explorers import FrontierPlanner, RandomWalk, RandomWalkConfig
from navrl.sensors.object_detection import ObjectDetector
from navrl.sensors.rgb_camera import Appearance, RGBCameraConfig, render_rgb
from navrl.sensors.textures import reference_images
from navrl.worlds.floorplan import open_floor_distance, stack_plans
from navrl.worlds.office_monitors import office_monitors
from navrl.worlds.waypoint_scenes import viktoria_office

KS = (8, 16, 32, 64, 128)
ROOT = Path(__file__).resolve().parents[1]


def run(planner: Any, rows: int, res: int, seed: int) -> dict[str, np.ndarray]:
    plan = viktoria_office(0)
    st = stack_plans([plan])
    of = open_floor_distance(plan.heights)[None]
    mons = office_monitors(0)
    app = Appearance.build(st, [mons])
    cam = RGBCameraConfig(height=res, width=res)
    dcam = RGBCameraConfig(height=256, width=256, max_range_m=10.0)
    det = ObjectDetector(reference_images(), cam, (256, 256))
    vcfg = VoxelMapConfig.office(camera_forward_m=0.0)
    vmap = VoxelMap3D(vcfg)
    vmap.allocate(rows, plan.bounds_m)
    env = WaypointExploreEnv(rows, preset="office", max_episode_steps=KS[-1] + 1)  # no reset before the last frame
    obs, _ = env.reset(seed=seed, options={"world": np.zeros(rows, np.int64)})
    vmap.clear(np.arange(rows), np.zeros((rows, 4)))
    cell = np.array([vcfg.cell_xy_m, vcfg.cell_xy_m, vcfg.cell_z_m])
    out = {m: np.full((rows, len(KS)), np.nan) for m in ("precision", "recall")}
    last = {m: np.full(rows, np.nan) for m in out}
    done = np.zeros(rows, bool)
    zero = np.zeros(1, np.int64)
    for k in range(1, KS[-1] + 1):
        obs, _, _, _, info = env.step(planner.act(obs, env.planner_info()))
        if "final_info" in info:
            done |= info["final_info"]["_explored_cells"]  # ended: its pose is a new episode's now
        pose, z = np.asarray(env.state.pose, np.float64), np.asarray(env.state.z, np.float64)
        for i in np.flatnonzero(~done):
            p = np.array([pose[i, 0], pose[i, 1], pose[i, 2], z[i]])
            rgb = render_rgb(st, app, zero, p[None, :3], p[3:], cam, open_floor=of).rgb[0]
            depth = np.minimum(render_rgb(st, app, zero, p[None, :3], p[3:], dcam, open_floor=of).depth[0], 10.0)
            found = det.detect(rgb, depth, p)
            if len(found):
                vmap.add_detections("target", np.array([i]), found.points[None])
        if k in KS:
            for i in np.flatnonzero(~done):
                t = np.argwhere(vmap.has_state("target", i))
                s = score_objects(vmap.origin_m[i] + (t[:, ::-1] + 0.5) * cell, mons.centres, cell)
                last["precision"][i], last["recall"][i] = s.precision, s.recall
            for m in out:
                out[m][:, KS.index(k)] = last[m]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--res", type=int, default=1024)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "object-search")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    t0 = time.perf_counter()
    planners = {
        "random walk sigma=20": lambda: RandomWalk(RandomWalkConfig(sigma=20.0, seed=20)),
        "frontier planner": FrontierPlanner,
    }
    rows: dict[str, Any] = {}
    for name, make in planners.items():
        r = run(make(), args.runs, args.res, seed=1000)
        rows[name] = {m: {"mean": np.nanmean(v, 0).tolist(), "std": np.nanstd(v, 0).tolist()} for m, v in r.items()}
        print(name, rows[name], f"({time.perf_counter() - t0:.0f} s)", flush=True)
    seconds = time.perf_counter() - t0
    cmd = "NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/object_search_full.py" + (
        " " + " ".join(sys.argv[1:]) if sys.argv[1:] else ""
    )
    atomic_write_json(args.out / "full_system.json", {"command": cmd, "seconds": seconds, "ks": KS, "rows": rows})
    lines = [
        f"# Object search, full system: office variant 0, {args.runs} runs, {args.res}^2 RGB, naive navigator",
        "",
        f"Command: `{cmd}` ({seconds:.0f} s). Precision / recall (the code's, mean +- std over runs) after k "
        "waypoints; set-up in the script's docstring. Seed (random walk): recall ~50 % at precision ~85 %.",
        "",
        "| planner | " + " | ".join(f"k = {k}" for k in KS) + " |",
        "|---|" + "---|" * len(KS),
    ]
    for name, r in rows.items():
        cells = [
            f"{100 * p:.0f} +- {100 * ps:.0f} / {100 * q:.0f} +- {100 * qs:.0f} %"
            for p, ps, q, qs in zip(
                r["precision"]["mean"], r["precision"]["std"], r["recall"]["mean"], r["recall"]["std"], strict=True
            )
        ]
        lines.append(f"| {name} (precision / recall) | " + " | ".join(cells) + " |")
    lines += ["", "A precision over no report counts as missing in the mean (nan).", ""]
    atomic_write_text(args.out / "full_system.md", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
