"""Seed 004's verification flight (§3.7, §4.4) and the object search's speed per stage, at 256^2 and 1024^2.

Run: ``NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/object_search.py``
(writes ``results/object-search/verification.json`` and ``verification.md``, and
``benchmarks/results/object_search_speed.json``; ``--resolutions 256`` for one size).

**Route** (fixed, every monitor in view): the drone flies the office's aisle lines x = -1.2, 3.8, 9.4, 15.5,
20.5 m (:data:`ROUTE_X`) from y = -4 to 5 m in 0.5 m steps at 1.3 m, and at each stop looks across the aisle
at the monitors facing it (yaw 0 and / or pi): 152 frames, each monitor seen head-on-ish from 1.8-2.5 m and
obliquely from the stops around. Office variant 0, its 40 monitors (``office_monitors(0, seed=0)``: three
screens), the RGB camera at 90 deg (``RGBCameraConfig``), the depth image 256 x 256 (the unprojection's).

**Per frame**: render the RGB image and the depth image; :class:`~navrl.sensors.object_detection.ObjectDetector`
with the code's parameters; every detection is one *target* detection in the voxel map
(``VoxelMapConfig.office()``: 0.7 x 0.7 x 0.35 m voxels, threshold 2, code). **Table**: the reported objects
(the centres of the target voxels at the end of the flight) scored with
:func:`navrl.eval.object_search.score_objects` against the screens' centres: the code's precision and recall
(within one voxel per axis), one-to-one precision and recall (Hungarian), detections per found object,
localisation error; and the same for the raw detections (every detection a report). Seed: 72 % precision
at 100 % recall (1024^2). The box refit (``DetectorConfig.refine``) is navrl's; ``--no-refine`` runs the
code's boxes.

**Speed**: the median per frame [ms] of render (RGB), SIFT, mean-shift (bandwidth estimate included),
matching + RANSAC (+ the box checks), unprojection, in CPU time of the one thread doing the work (one OpenCV
thread, one numba thread): the machine is shared (a training run at normal priority and other jobs; this
runs at nice 19), so wall-clock times would measure the sharing; CPU time still pays for a shared cache.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from navrl.core.io import atomic_write_json, atomic_write_text
from navrl.eval.object_search import score_objects
from navrl.mapping.voxel3d import VoxelMap3D, VoxelMapConfig
from navrl.sensors.object_detection import STAGES, DetectorConfig, ObjectDetector
from navrl.sensors.rgb_camera import Appearance, RGBCameraConfig, render_rgb
from navrl.sensors.textures import reference_images
from navrl.worlds.floorplan import open_floor_distance, stack_plans
from navrl.worlds.office_monitors import office_monitors
from navrl.worlds.waypoint_scenes import viktoria_office

ROUTE_X = ((-1.2, (0.0,)), (3.8, (0.0, np.pi)), (9.4, (0.0, np.pi)), (15.5, (0.0, np.pi)), (20.5, (np.pi,)))
"""Aisle lines x [m] and the yaws looked along at each stop."""
ROUTE_Y = np.arange(-4.0, 5.0 + 1e-9, 0.5)
HEIGHT_M = 1.3
DEPTH_PX = 256
ROOT = Path(__file__).resolve().parents[1]


def route() -> np.ndarray:
    """(F, 4) x, y, yaw, z of every frame of the flight."""
    return np.array([(x, y, yaw, HEIGHT_M) for x, yaws in ROUTE_X for y in ROUTE_Y for yaw in yaws], np.float64)


def fly(res: int, refine: bool) -> dict[str, Any]:
    plan = viktoria_office(0)
    st = stack_plans([plan])
    of = open_floor_distance(plan.heights)[None]
    mons = office_monitors(0)
    app = Appearance.build(st, [mons])
    cam = RGBCameraConfig(height=res, width=res)
    dcam = RGBCameraConfig(height=DEPTH_PX, width=DEPTH_PX, max_range_m=10.0)
    det = ObjectDetector(reference_images(), cam, (DEPTH_PX, DEPTH_PX), DetectorConfig(refine=refine))
    vcfg = VoxelMapConfig.office(camera_forward_m=0.0)
    vmap = VoxelMap3D(vcfg)
    vmap.allocate(1, plan.bounds_m)
    poses = route()
    vmap.clear(np.zeros(1, np.int64), poses[:1])
    world = np.zeros(1, np.int64)
    stage_ms: dict[str, list[float]] = {s: [] for s in ("render", *STAGES)}
    raw: list[np.ndarray] = []
    for pose in poses:
        t0 = time.thread_time()
        rgb = render_rgb(st, app, world, pose[None, :3], pose[3:], cam, open_floor=of).rgb[0]
        stage_ms["render"].append(1e3 * (time.thread_time() - t0))
        depth = render_rgb(st, app, world, pose[None, :3], pose[3:], dcam, open_floor=of).depth[0]
        depth = np.minimum(depth, dcam.max_range_m)
        timings: dict[str, float] = {}
        found = det.detect(rgb, depth, pose, timings, clock=time.thread_time)
        for s in STAGES:
            stage_ms[s].append(1e3 * timings[s])
        if len(found):
            raw.append(found.points)
            vmap.add_detections("target", np.zeros(1, np.int64), found.points[None])
    targets = np.argwhere(vmap.has_state("target", 0))  # (K, 3) iz, iy, ix
    cell = np.array([vcfg.cell_xy_m, vcfg.cell_xy_m, vcfg.cell_z_m])
    reported = vmap.origin_m[0] + (targets[:, ::-1] + 0.5) * cell
    raw_pts = np.concatenate(raw) if raw else np.zeros((0, 3))
    return {
        "resolution": res,
        "frames": len(poses),
        "objects": len(mons),
        "refine": refine,
        "voxel_map": score_objects(reported, mons.centres, cell).as_dict(),
        "raw_detections": score_objects(raw_pts, mons.centres, cell).as_dict(),
        "frames_with_detections": int(sum(1 for _ in raw)),
        "speed_ms_median": {k: float(np.median(v)) for k, v in stage_ms.items()},
        "speed_ms_mean": {k: float(np.mean(v)) for k, v in stage_ms.items()},
        "detector_ms_median": float(np.median(np.sum([stage_ms[s] for s in STAGES], axis=0))),
    }


def pct(v: float) -> str:
    return "-" if v != v else f"{100 * v:.1f} %"


def markdown(runs: list[dict[str, Any]], command: str, seconds: float) -> str:
    lines = [
        "# Object search: seed 004's verification flight (office variant 0, 40 monitors)",
        "",
        f"Command: `{command}` ({seconds:.0f} s). Route, pipeline and metrics: `benchmarks/object_search.py`'s "
        "docstring. Seed (§4.4, 1024^2): 72 % precision at 100 % recall.",
        "",
        "| resolution | reports | precision | recall | precision 1:1 | recall 1:1 | detections / object "
        "| localisation error [m] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        for name, key in (("target voxels", "voxel_map"), ("raw detections", "raw_detections")):
            s = r[key]
            loc = "-" if s["localisation_m"] != s["localisation_m"] else f"{s['localisation_m']:.3f}"
            dpo = (
                "-" if s["detections_per_object"] != s["detections_per_object"] else f"{s['detections_per_object']:.2f}"
            )
            lines.append(
                f"| {r['resolution']}^2, {name} | {s['reported']} | {pct(s['precision'])} | {pct(s['recall'])} | "
                f"{pct(s['precision_one_to_one'])} | {pct(s['recall_one_to_one'])} | {dpo} | {loc} |"
            )
    lines += ["", "## Speed per stage (median CPU ms per frame, one thread)", ""]
    lines += ["| resolution | render | SIFT | mean-shift | matching + RANSAC | unprojection | detector total |"]
    lines += ["|---|---|---|---|---|---|---|"]
    for r in runs:
        m = r["speed_ms_median"]
        lines.append(
            f"| {r['resolution']}^2 | {m['render']:.1f} | {m['sift']:.1f} | {m['mean_shift']:.2f} | "
            f"{m['matching']:.2f} | {m['unprojection']:.3f} | {r['detector_ms_median']:.1f} |"
        )
    lines += [
        "",
        "At 256^2 a monitor 2-2.5 m away spans about 45 x 38 px: too few SIFT keypoints on it for more than 10 good "
        "matches. The target voxels' localisation error is mostly the voxel grid's (0.7 x 0.7 x 0.35 m); a voxel "
        "within one voxel of two monitors (back-to-back screens are 0.7 m apart) counts for both in detections / "
        "object. The machine is shared (this at nice 19): CPU times, see the script.",
        "",
    ]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--resolutions", type=int, nargs="+", default=[256, 1024])
    ap.add_argument("--no-refine", action="store_true", help="the code's boxes (no least-squares refit)")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "object-search")
    ap.add_argument("--speed-out", type=Path, default=ROOT / "benchmarks" / "results" / "object_search_speed.json")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    t0 = time.perf_counter()
    runs = [fly(res, not args.no_refine) for res in args.resolutions]
    seconds = time.perf_counter() - t0
    command = "NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/object_search.py" + (
        " " + " ".join(sys.argv[1:]) if sys.argv[1:] else ""
    )
    meta = {"command": command, "seconds": seconds, "python": platform.python_version(), "opencv": cv2.__version__,
            "numba_threads": os.environ.get("NUMBA_NUM_THREADS"), "cpu_count": os.cpu_count()}  # fmt: skip
    atomic_write_json(args.out / "verification.json", {**meta, "runs": runs})
    atomic_write_text(args.out / "verification.md", markdown(runs, command, seconds))
    keys = {"median_ms": "speed_ms_median", "mean_ms": "speed_ms_mean", "detector_median_ms": "detector_ms_median"}
    speed = {r["resolution"]: {**{k: r[v] for k, v in keys.items()}, "frames": r["frames"]} for r in runs}
    atomic_write_json(args.speed_out, {**meta, "stages": speed})
    print(markdown(runs, command, seconds))


if __name__ == "__main__":
    main()
