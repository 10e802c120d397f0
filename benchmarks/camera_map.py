"""Depth camera, traversability-map update and map crop per second at N = 1,024 on a 20 m x 20 m office plan.

Run: ``.venv/bin/python benchmarks/camera_map.py [--num-envs 1024] [--seconds 3]``
(writes ``benchmarks/results/camera_map.json``; ``--out`` elsewhere).

The plan: 0.05 m render cells, 3 m ceiling, a 4 x 4 grid of 5 m rooms (0.1 m walls, a 1 m
doorway in each inner wall) with ~12 pieces of furniture each, 0.4 to 2.2 m high (a synthetic
stand-in built here, so the figures do not depend on the floor-plan generator). Robots at random
free poses, 1.8 m up; every timed call renders / updates / crops all N robots, and robots move
between calls (0.2 m and 0.3 rad at random), so the map keeps growing as it does in an episode.
Issue 16's goals at N = 1,024: camera >= 40 k images/s, map update >= 50 k robot-updates/s.
``camera_every_cell`` is the reference for the camera: the same kernel without the world's
``open_floor`` (no strides over bare floor), timed in the same run; ``stride_speedup`` their ratio.

Timings: the median of ``trials`` windows per kernel, all kernels in one run (the machine is
shared: compare ratios more than figures), per wall second (``*_per_s``) and per CPU second of
all threads together (``*_per_cpu_s``: what one core delivers, less sensitive to other jobs);
``numba_threads`` says how many threads numba used (set ``NUMBA_NUM_THREADS``).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import numba
import numpy as np

import navrl
from navrl.core.io import atomic_write_json
from navrl.core.parts import RobotState
from navrl.mapping import OccupancyGrid2D, OccupancyGrid2DConfig
from navrl.sensors.camera import CameraConfig, DepthCamera, PlanStack, SemanticClasses, SemanticView
from navrl.worlds.floorplan import open_floor_distance

CELL, CEILING, SIZE = 0.05, 3.0, 20.0
CLASSES = SemanticClasses(num_classes=41, wall=1, floor=2, ceiling=22, door=8)


def office_plan(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(heights, labels) of a 20 m x 20 m plan: 4 x 4 rooms with doorways and furniture."""
    n = round(SIZE / CELL)
    h = np.zeros((n, n), np.float32)
    lab = np.full((n, n), CLASSES.floor, np.uint8)
    room = n // 4
    for k in range(5):  # walls every 5 m, 0.1 m thick
        a = min(k * room, n - 2)
        h[a : a + 2, :], lab[a : a + 2, :] = CEILING, CLASSES.wall
        h[:, a : a + 2], lab[:, a : a + 2] = CEILING, CLASSES.wall
    for k in range(1, 4):  # a 1 m doorway in every inner wall segment
        for r in range(4):
            door = r * room + room // 2 - 10
            h[k * room : k * room + 2, door : door + 20] = 0.0
            lab[k * room : k * room + 2, door : door + 20] = CLASSES.floor
            h[door : door + 20, k * room : k * room + 2] = 0.0
            lab[door : door + 20, k * room : k * room + 2] = CLASSES.floor
    for ry in range(4):
        for rx in range(4):
            for _ in range(12):
                w, d = rng.integers(6, 30, size=2)
                x = rx * room + rng.integers(4, room - w - 4)
                y = ry * room + rng.integers(4, room - d - 4)
                h[y : y + d, x : x + w] = rng.uniform(0.4, 2.2)
                lab[y : y + d, x : x + w] = rng.integers(3, 41)
    return h, lab


def free_poses(rng: np.random.Generator, h: np.ndarray, n: int) -> np.ndarray:
    poses = np.empty((n, 3))
    k = 0
    while k < n:
        x, y = rng.uniform(0.3, SIZE - 0.3, size=2)
        if h[int(y / CELL), int(x / CELL)] < 1.5:
            poses[k] = x, y, rng.uniform(-math.pi, math.pi)
            k += 1
    return poses


def rate(fn: Callable[[], None], move: Callable[[], None], n: int, seconds: float, trials: int) -> tuple[float, float]:
    """Median robot-calls of ``fn`` per wall second and per CPU second (all threads) over ``trials`` windows;
    ``move`` runs between calls, untimed."""
    fn()  # compile
    wall, cpu = [], []
    for _ in range(trials):
        spent, spent_cpu, calls = 0.0, 0.0, 0
        while spent < seconds / trials:
            move()
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            spent += time.perf_counter() - t0
            spent_cpu += time.process_time() - c0
            calls += 1
        wall.append(calls * n / spent)
        cpu.append(calls * n / spent_cpu)
    return float(np.median(wall)), float(np.median(cpu))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--seconds", type=float, default=3.0, help="timed seconds per kernel")
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--out", default="benchmarks/results/camera_map.json")
    args = parser.parse_args()
    n, rng = args.num_envs, np.random.default_rng(0)
    h, lab = office_plan(rng)
    state = RobotState.zeros(n)
    state.pose[:] = free_poses(rng, h, n)
    state.z[:] = 1.8
    stack = PlanStack(h[None], lab[None], 0.0, 0.0, CELL, CEILING)
    worlds = SimpleNamespace(stack=stack, bounds_m=(0, 0, SIZE, SIZE), open_floor=open_floor_distance(h)[None])
    every_cell = SimpleNamespace(stack=stack, bounds_m=worlds.bounds_m)  # no open_floor: the camera visits every cell
    env: Any = SimpleNamespace(num_envs=n, state=state, world=np.zeros(n, np.int64), worlds=worlds)

    def visit_every_cell(camera: DepthCamera) -> None:
        env.worlds = every_cell
        camera.update(env)
        env.worlds = worlds

    results = []
    for hfov in (CameraConfig().hfov_deg, 90.0):
        camera = DepthCamera(CameraConfig(hfov_deg=hfov), CLASSES)
        grid = OccupancyGrid2D(OccupancyGrid2DConfig(), camera)
        full, filtered = SemanticView(camera, "full"), SemanticView(camera, "filtered")
        env.maps = {"map": grid}
        for part in (camera, grid):
            part.bind(env)
        camera.reset(env, np.arange(n))
        grid.reset(env, np.arange(n))
        start = state.pose.copy()

        def move(camera: DepthCamera = camera) -> None:
            step = rng.uniform(0.0, 0.2, n)
            yaw = state.pose[:, 2] + rng.uniform(-0.3, 0.3, n)
            x = state.pose[:, 0] + step * np.cos(yaw)
            y = state.pose[:, 1] + step * np.sin(yaw)
            ix, iy = np.clip(x / CELL, 0, h.shape[1] - 1).astype(int), np.clip(y / CELL, 0, h.shape[0] - 1).astype(int)
            ok = (x > 0.3) & (x < SIZE - 0.3) & (y > 0.3) & (y < SIZE - 0.3) & (h[iy, ix] < 1.5)
            state.pose[ok] = np.stack([x, y, yaw], axis=1)[ok]
            state.pose[~ok, 2] = yaw[~ok] + math.pi
            camera.update(env)  # a new view for the map to integrate

        kernels = {
            "camera_images_per_s": lambda camera=camera: camera.update(env),
            "camera_every_cell_images_per_s": lambda camera=camera: visit_every_cell(camera),
            "map_updates_per_s": lambda grid=grid: grid.update(env),
            "crops_per_s": lambda grid=grid: grid.crop(env, None),
            "semantics_filtered_per_s": lambda v=filtered: v.read(env, None),
            "semantics_full_per_s": lambda v=full: v.read(env, None),
        }
        row: dict[str, float | int | str] = {"hfov_deg": round(hfov, 2), "num_envs": n}
        for name, fn in kernels.items():
            state.pose[:] = start
            wall, cpu = rate(fn, move, n, args.seconds, args.trials)
            row[name], row[name.replace("_per_s", "_per_cpu_s")] = round(wall), round(cpu)
        row["stride_speedup"] = round(row["camera_images_per_s"] / row["camera_every_cell_images_per_s"], 2)
        row["valid_pixel_fraction"] = round(float(camera.valid.mean()), 3)
        row["mean_known_m2"] = round(float(grid.known(env).mean()), 1)
        results.append(row)
        print(", ".join(f"{k} {v:,}" if isinstance(v, int) else f"{k} {v}" for k, v in row.items()))
    atomic_write_json(
        args.out,
        {
            "benchmark": "camera_map",
            "command": "python benchmarks/camera_map.py " + " ".join(sys.argv[1:]),
            "machine": {
                "cpus": os.cpu_count(),
                "numba_threads": numba.get_num_threads(),
                "python": platform.python_version(),
                "platform": platform.platform(),
                "load_average_1min": round(os.getloadavg()[0], 2),
            },
            "navrl_version": navrl.__version__,
            "goals_at_1024": {"camera_images_per_s": 40_000, "map_updates_per_s": 50_000},
            "image": [CameraConfig().height, CameraConfig().width],
            "map_cell_m": OccupancyGrid2DConfig().cell_m,
            "crop_size": OccupancyGrid2DConfig().crop_size,
            "results": results,
        },
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
