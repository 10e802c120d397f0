"""The object detector's speed per stage, before and after issue 19's matching change, side by side in one run.

Run: ``NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/object_search_speed.py [--resolutions 256 1024]
[--every 4]`` (writes ``benchmarks/results/object_search_speed_ab.json``).

Frames: every ``--every``-th stop of the verification flight (``benchmarks/object_search.py``'s route, office
variant 0, its 40 monitors), rendered once per resolution. Per frame, in alternating order, two detectors with
the code's parameters run on the same image: **before** matches with the float64 matrix product and
recomputes the references' squared norms per frame (:func:`before_ratio_matches`, the code before this change);
**after** is :class:`~navrl.sensors.object_detection.ObjectDetector` as shipped (one exact float32 product,
cached reference norms). Their detections must be identical (checked per frame; the run fails otherwise).
Times: CPU time of the one thread doing the work (``time.thread_time``; one OpenCV and one numba thread), the
median per frame per stage (SIFT, mean-shift, matching + RANSAC, unprojection) and the detector's total, and
the ratio after / before of the medians. The machine is shared (a training run at normal priority; this runs
at nice 19), so CPU time, not wall time. The issue's goal: the whole detector <= 15 ms per 256 x 256 frame on
one core.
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
from numpy.typing import NDArray

from navrl.core.io import atomic_write_json
from navrl.sensors.object_detection import STAGES, ObjectDetector
from navrl.sensors.rgb_camera import Appearance, RGBCameraConfig, render_rgb
from navrl.sensors.textures import reference_images
from navrl.worlds.floorplan import open_floor_distance, stack_plans
from navrl.worlds.office_monitors import office_monitors
from navrl.worlds.waypoint_scenes import viktoria_office

sys.path.insert(0, str(Path(__file__).resolve().parent))
from object_search import DEPTH_PX, route

ROOT = Path(__file__).resolve().parents[1]


def before_ratio_matches(
    query: NDArray[np.float32], train: NDArray[np.float32], segments: NDArray[np.int64], ratio: float
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """``ratio_matches`` as it was before this change: float64 product, train norms per call."""
    q = np.asarray(query, np.float64)
    t = np.asarray(train, np.float64)
    if len(q) == 0:
        e = np.zeros(0, np.int64)
        return e, e, e
    d2 = (q * q).sum(1)[:, None] + (t * t).sum(1)[None, :] - 2.0 * (q @ t.T)
    np.maximum(d2, 0.0, out=d2)
    qi, ti, ri = [], [], []
    for r in range(len(segments) - 1):
        block = d2[:, segments[r] : segments[r + 1]]
        two = np.argpartition(block, 1, axis=1)[:, :2]
        pair = np.take_along_axis(block, two, axis=1)
        first = np.argmin(pair, axis=1)
        best = two[np.arange(len(q)), first]
        d1 = np.sqrt(pair[np.arange(len(q)), first].astype(np.float32)).astype(np.float64)
        dn = np.sqrt(pair[np.arange(len(q)), 1 - first].astype(np.float32)).astype(np.float64)
        good = np.flatnonzero(d1 < ratio * dn)
        qi.append(good)
        ti.append(best[good] + segments[r])
        ri.append(np.full(len(good), r, np.int64))
    return np.concatenate(qi), np.concatenate(ti), np.concatenate(ri)


class BeforeDetector(ObjectDetector):
    """The detector with the matching of before this change."""

    def match(self, descriptors: NDArray[np.float32]) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
        return before_ratio_matches(descriptors, self.train, self.segments, self.config.ratio)


def measure(res: int, every: int) -> dict[str, Any]:
    plan = viktoria_office(0)
    st = stack_plans([plan])
    of = open_floor_distance(plan.heights)[None]
    app = Appearance.build(st, [office_monitors(0)])
    cam = RGBCameraConfig(height=res, width=res)
    dcam = RGBCameraConfig(height=DEPTH_PX, width=DEPTH_PX, max_range_m=10.0)
    refs = reference_images()
    dets = {
        "before": BeforeDetector(refs, cam, (DEPTH_PX, DEPTH_PX)),
        "after": ObjectDetector(refs, cam, (DEPTH_PX, DEPTH_PX)),
    }
    world = np.zeros(1, np.int64)
    ms: dict[str, dict[str, list[float]]] = {k: {s: [] for s in (*STAGES, "total")} for k in dets}
    found_frames = 0
    for f, pose in enumerate(route()[::every]):
        rgb = render_rgb(st, app, world, pose[None, :3], pose[3:], cam, open_floor=of).rgb[0]
        depth = np.minimum(render_rgb(st, app, world, pose[None, :3], pose[3:], dcam, open_floor=of).depth[0], 10.0)
        out = {}
        for name in ("before", "after") if f % 2 == 0 else ("after", "before"):
            timings: dict[str, float] = {}
            out[name] = dets[name].detect(rgb, depth, pose, timings, clock=time.thread_time)
            for s in STAGES:
                ms[name][s].append(1e3 * timings[s])
            ms[name]["total"].append(1e3 * sum(timings.values()))
        a, b = out["before"], out["after"]
        same = np.array_equal(a.corners, b.corners) and np.array_equal(a.reference, b.reference)
        if not (same and np.array_equal(a.inliers, b.inliers) and a.clusters == b.clusters):
            raise AssertionError(f"{res}^2 frame {f}: the detections before and after differ")
        found_frames += len(b) > 0
    med = {k: {s: float(np.median(v)) for s, v in m.items()} for k, m in ms.items()}
    ratio = {s: med["after"][s] / med["before"][s] if med["before"][s] > 0 else float("nan") for s in med["after"]}
    return {"resolution": res, "frames": len(ms["after"]["total"]), "frames_with_detections": found_frames,
            "identical_detections": True, "median_ms": med, "ratio_after_over_before": ratio}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--resolutions", type=int, nargs="+", default=[256, 1024])
    ap.add_argument("--every", type=int, default=4, help="every n-th stop of the verification route")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "object_search_speed_ab.json")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    t0 = time.perf_counter()
    runs = [measure(r, args.every) for r in args.resolutions]
    command = "NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/object_search_speed.py" + (
        " " + " ".join(sys.argv[1:]) if sys.argv[1:] else ""
    )
    meta = {"command": command, "seconds": time.perf_counter() - t0, "python": platform.python_version(),
            "opencv": cv2.__version__, "numba_threads": os.environ.get("NUMBA_NUM_THREADS"),
            "cpu_count": os.cpu_count()}  # fmt: skip
    atomic_write_json(args.out, {**meta, "runs": runs})
    for r in runs:
        print(f"{r['resolution']}^2, {r['frames']} frames ({r['frames_with_detections']} with detections), identical:")
        for s in (*STAGES, "total"):
            b, a = r["median_ms"]["before"][s], r["median_ms"]["after"][s]
            print(f"  {s:13s} before {b:8.2f} ms  after {a:8.2f} ms  ratio {r['ratio_after_over_before'][s]:.2f}")


if __name__ == "__main__":
    main()
