"""Seed 004's full system (§3.8, §4.6): precision and recall of found monitors after k waypoints, per planner.

Run: ``OPENBLAS_NUM_THREADS=1 NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/object_search_full.py
[--runs 10] [--res 1024] [--workers 1]`` (writes one JSON per finished (planner, run) under
``results/object-search/full_system_runs/``, then ``results/object-search/full_system.json``, ``full_system.md``
and ``full_system.png``). Resumable: a (planner, run) whose file exists (same resolution, waypoints and seed) is
not run again; ``--report`` only aggregates what has finished.

``navrl/WaypointExplore-v0`` in the office (variant 0, ``preset="office"``: 1.5 m flight height, the naive
navigator, the env's obstacle information) with a global planner: the random walk with sigma = 20 (the code's
full-system value; its generator seeded ``20 + run``) and navrl's frontier planner. navrl ships no learned
global planner for WaypointExplore (no agent file in ``navrl/agents/shipped``), so the seed's third planner
is missing. Run ``r`` is the env reset with seed ``--seed + r`` (its start pose), 128 waypoints (code). After
every waypoint the drone's RGB camera (``--res``, 90 deg) takes one frame at the pose it reached, looking along
its heading; the detector (:mod:`navrl.sensors.object_detection`, code parameters, depth image 256^2) adds its
detections to the run's own target voxel map (``VoxelMapConfig.office()``: threshold 2); the reported objects
after k = 8, 16, 32, 64, 128 waypoints are the target voxels' centres, scored with
:func:`navrl.eval.object_search.score_objects` (the code's precision and recall, and the one-to-one ones). A
run that collides keeps its last figures (the waypoints it flew are recorded). Across runs: mean, standard
deviation, the 95 % t interval of the mean, min and max. One frame per waypoint is navrl's simplification
(the seed's drone also saw the view along its legs). The local navigator is the naive one: the env's
``navigator="policy"`` (a trained ``navrl/WaypointNav3D-v0`` agent such as the shipped
``waypoint-nav3d-ppo-depth``) is declared but not wired in yet (it raises). Seed (random walk): recall ~50 %
at precision ~85 %; issue's goal: the best planner reaches recall >= 80 % at precision >= 90 % by k = 128.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from navrl.core.io import atomic_write_bytes, atomic_write_json, atomic_write_text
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
PLANNERS = {"random-walk": "random walk sigma = 20", "frontier": "frontier planner"}
METRICS = ("precision", "recall", "precision_one_to_one", "recall_one_to_one")
BASE = "OPENBLAS_NUM_THREADS=1 NUMBA_NUM_THREADS=1 nice -n 19 .venv/bin/python benchmarks/object_search_full.py"


def make_planner(name: str, run: int) -> Any:
    if name == "random-walk":
        return RandomWalk(RandomWalkConfig(sigma=20.0, seed=20 + run))
    return FrontierPlanner()


def run_one(planner_name: str, run: int, res: int, seed: int) -> dict[str, Any]:
    """One seeded run of ``KS[-1]`` waypoints: the figures after each k (module docstring)."""
    cv2.setNumThreads(1)
    t0 = time.process_time()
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
    vmap.allocate(1, plan.bounds_m)
    planner = make_planner(planner_name, run)
    env = WaypointExploreEnv(1, preset="office", max_episode_steps=KS[-1] + 1)  # no reset before the last frame
    obs, _ = env.reset(seed=seed + run, options={"world": np.zeros(1, np.int64)})
    vmap.clear(np.arange(1), np.zeros((1, 4)))
    cell = np.array([vcfg.cell_xy_m, vcfg.cell_xy_m, vcfg.cell_z_m])
    figures: dict[str, list[float]] = {m: [] for m in (*METRICS, "reported")}
    last = dict.fromkeys(figures, float("nan"))
    flown, detections = 0, 0
    zero = np.zeros(1, np.int64)
    for k in range(1, KS[-1] + 1):
        if flown == k - 1:  # still flying
            obs, _, _, _, info = env.step(planner.act(obs, env.planner_info()))
            if "final_info" in info and info["final_info"]["_explored_cells"][0]:
                pass  # ended (a collision): its pose is a new episode's now; keeps its last figures
            else:
                flown = k
                pose, z = np.asarray(env.state.pose, np.float64)[0], float(np.asarray(env.state.z)[0])
                p = np.array([pose[0], pose[1], pose[2], z])
                rgb = render_rgb(st, app, zero, p[None, :3], p[3:], cam, open_floor=of).rgb[0]
                depth = render_rgb(st, app, zero, p[None, :3], p[3:], dcam, open_floor=of).depth[0]
                found = det.detect(rgb, np.minimum(depth, 10.0), p)
                if len(found):
                    detections += len(found)
                    vmap.add_detections("target", zero, found.points[None])
        if k in KS:
            if flown == k:
                t = np.argwhere(vmap.has_state("target", 0))
                s = score_objects(vmap.origin_m[0] + (t[:, ::-1] + 0.5) * cell, mons.centres, cell).as_dict()
                last = {m: float(s[m]) for m in figures}
            for m in figures:
                figures[m].append(last[m])
    return {
        "planner": planner_name,
        "run": run,
        "res": res,
        "seed": seed + run,
        "ks": list(KS),
        "waypoints_flown": flown,
        "detections": detections,
        "cpu_seconds": time.process_time() - t0,
        **figures,
    }


def run_path(out: Path, planner: str, run: int) -> Path:
    return out / "full_system_runs" / f"{planner}-{run:02d}.json"


def load_done(path: Path, res: int, seed: int) -> dict[str, Any] | None:
    if not path.exists():
        return None
    r = json.loads(path.read_text())
    return r if r.get("res") == res and r.get("ks") == list(KS) and r.get("seed") == seed + r["run"] else None


def _job(args: tuple[str, int, int, int, str]) -> tuple[str, int, float]:
    planner, run, res, seed, out = args
    r = run_one(planner, run, res, seed)
    atomic_write_json(run_path(Path(out), planner, run), r)
    return planner, run, r["cpu_seconds"]


def summarise(values: np.ndarray) -> dict[str, list[float]]:
    """Per k over runs (axis 0): mean, std, 95 % t interval of the mean (clipped to [0, 1]), min, max (nan-aware;
    n runs with a value)."""
    from scipy.stats import t as student_t

    n = np.sum(np.isfinite(values), axis=0)
    mean = np.nanmean(values, 0)
    std = np.nanstd(values, 0, ddof=1) if values.shape[0] > 1 else np.zeros(values.shape[1])
    half = np.where(n > 1, student_t.ppf(0.975, np.maximum(n - 1, 1)) * std / np.sqrt(np.maximum(n, 1)), np.nan)
    return {
        "n": n.tolist(),
        "mean": mean.tolist(),
        "std": std.tolist(),
        "ci95_low": np.clip(mean - half, 0.0, 1.0).tolist(),
        "ci95_high": np.clip(mean + half, 0.0, 1.0).tolist(),
        "min": np.nanmin(values, 0).tolist(),
        "max": np.nanmax(values, 0).tolist(),
    }


def plot(rows: dict[str, Any], path: Path, title: str) -> None:
    """Recall and precision vs k per planner (mean, 95 % interval shaded, min-max dotted), like Fig. 4.8."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4), dpi=110)
    for ax, metric in zip(fig.subplots(1, 2), ("recall", "precision"), strict=True):
        for (name, r), colour in zip(rows.items(), ("tab:blue", "tab:orange", "tab:green"), strict=False):
            s = r[metric]
            m = 100 * np.asarray(s["mean"])
            ax.plot(KS, m, "o-", color=colour, label=f"{PLANNERS[name]} (n = {max(s['n'])})")
            ax.fill_between(KS, 100 * np.asarray(s["ci95_low"]), 100 * np.asarray(s["ci95_high"]), color=colour,
                            alpha=0.2, lw=0)  # fmt: skip
            ax.plot(KS, 100 * np.asarray(s["min"]), ":", color=colour, lw=1)
            ax.plot(KS, 100 * np.asarray(s["max"]), ":", color=colour, lw=1)
        ax.set_xscale("log", base=2)
        ax.set_xlim(6, 170)
        ax.set_xticks(KS, [str(k) for k in KS])
        ax.minorticks_off()
        ax.set_ylim(0, 105)
        ax.set_xlabel("waypoints k")
        ax.set_ylabel(f"{metric} [%]")
        ax.grid(alpha=0.3)
        ax.set_title(f"{metric} vs k")
    fig.axes[0].axhline(80, color="grey", lw=0.8, ls="--")
    fig.axes[1].axhline(90, color="grey", lw=0.8, ls="--")
    fig.axes[0].legend(loc="upper left", fontsize=8)
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    atomic_write_bytes(path, buf.getvalue())


def report(args: argparse.Namespace, command: str) -> None:
    runs: dict[str, list[dict[str, Any]]] = {}
    for name in args.planners:
        done = [load_done(run_path(args.out, name, r), args.res, args.seed) for r in range(args.runs)]
        runs[name] = [d for d in done if d is not None]
    rows: dict[str, Any] = {}
    for name, rs in runs.items():
        if not rs:
            continue
        rows[name] = {m: summarise(np.array([r[m] for r in rs], np.float64)) for m in (*METRICS, "reported")}
        rows[name]["runs"] = [r["run"] for r in rs]
        rows[name]["waypoints_flown"] = [r["waypoints_flown"] for r in rs]
        rows[name]["cpu_seconds"] = [r["cpu_seconds"] for r in rs]
    atomic_write_json(args.out / "full_system.json", {"command": command, "ks": KS, "res": args.res, "rows": rows})
    title = f"Object search, office variant 0, {args.res}^2 RGB, naive navigator\n{command}"
    if rows:
        plot(rows, args.out / "full_system.png", title)
    lines = [
        f"# Object search, full system: office variant 0, {args.res}^2 RGB, naive navigator",
        "",
        f"Command: `{command}` (resumable; one JSON per run in `full_system_runs/`). Set-up in the script's "
        "docstring. Figures: mean over runs [95 % t interval of the mean, clipped to 0-100] (min-max), in %. "
        "Seed (random walk): recall ~50 % at precision ~85 %. Goal: the best planner reaches recall >= 80 % at "
        "precision >= 90 % by k = 128. Plot: `full_system.png` (recall and precision vs k, like the seed's Fig. 4.8).",
        "",
    ]
    for metric in METRICS:
        lines += [
            f"## {metric.replace('_', ' ')}",
            "",
            "| planner | runs | " + " | ".join(f"k = {k}" for k in KS) + " |",
        ]
        lines.append("|---|---|" + "---|" * len(KS))
        for name, r in rows.items():
            s = r[metric]
            cells = [
                f"{100 * m:.1f} [{100 * lo:.1f}, {100 * hi:.1f}] ({100 * a:.0f}-{100 * b:.0f})"
                for m, lo, hi, a, b in zip(s["mean"], s["ci95_low"], s["ci95_high"], s["min"], s["max"], strict=True)
            ]
            lines.append(f"| {PLANNERS[name]} | {len(r['runs'])} | " + " | ".join(cells) + " |")
        lines.append("")
    lines.append(
        "| planner | runs | reported objects at k = 128 (mean) | waypoints flown (min) | CPU s per run (mean) |"
    )
    lines.append("|---|---|---|---|---|")
    for name, r in rows.items():
        lines.append(
            f"| {PLANNERS[name]} | {len(r['runs'])} | {r['reported']['mean'][-1]:.1f} | {min(r['waypoints_flown'])} "
            f"| {np.mean(r['cpu_seconds']):.0f} |"
        )
    missing = {n: args.runs - len(rs) for n, rs in runs.items() if len(rs) < args.runs}
    lines += ["", f"Runs not finished: {missing or 'none'}.", ""]
    atomic_write_text(args.out / "full_system.md", "\n".join(lines))
    print("\n".join(lines))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--res", type=int, default=1024)
    ap.add_argument("--seed", type=int, default=1000, help="run r resets the env with seed + r")
    ap.add_argument("--planners", nargs="+", choices=list(PLANNERS), default=list(PLANNERS))
    ap.add_argument("--workers", type=int, default=1, help="processes (1: this one)")
    ap.add_argument("--report", action="store_true", help="only aggregate the runs that finished")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "object-search")
    args = ap.parse_args()
    if args.runs < 1 or args.workers < 1 or args.res < 32:
        raise ValueError(
            f"--runs and --workers must be >= 1 and --res >= 32; got {args.runs}, {args.workers}, {args.res}"
        )
    keep = [a for a in sys.argv[1:] if a not in ("--report",)]
    if "--workers" in keep:
        i = keep.index("--workers")
        del keep[i : i + 2]
    command = BASE + (" " + " ".join(keep) if keep else "")
    jobs = [
        (name, r, args.res, args.seed, str(args.out))
        for r in range(args.runs)
        for name in args.planners  # interleaved: a partial set covers every planner alike
        if load_done(run_path(args.out, name, r), args.res, args.seed) is None
    ]
    if not args.report:
        t0 = time.perf_counter()
        done: Iterator[tuple[str, int, float]]
        if args.workers == 1:
            done = map(_job, jobs)
        else:
            pool = ProcessPoolExecutor(args.workers)
            done = pool.map(_job, jobs)
        for name, r, cpu in done:
            print(f"{name} run {r}: {cpu:.0f} CPU s ({time.perf_counter() - t0:.0f} s wall)", flush=True)
            report(args, command)
    report(args, command)


if __name__ == "__main__":
    main()
