"""Voxel-map updates per second (visibility + obstacle integration) at N = 1,024, office and maze settings.

Run: ``.venv/bin/python benchmarks/voxel_map.py [--num-envs 1024] [--seconds 3]``
(writes ``benchmarks/results/voxel_map.json``; ``--out`` elsewhere).

Worlds (synthetic stand-ins built here, so the figures do not depend on the world generators):

- ``office``: one 22.8 m x 10 m room (x in [-1.4, 21.4], y in [-4.6, 5.4]), 3 m ceiling, 4 rows of 10
  desks (0.75 m) with a monitor each (to 1.2 m) and chairs, on 0.05 m render cells; a 64 x 64, 90 deg
  depth camera capped at 10 m (WaypointNav3D-v0's) renders every robot between updates (untimed), and the
  map (:meth:`VoxelMapConfig.office`, ``camera_forward_m = 0``: navrl's camera renders at the robot's
  pose) integrates its 8 x 8 obstacle samples and its view. Robots fly at 1-2 m.
- ``maze``: a 60 m x 60 m maze (depth-first, 3 m corridors, 1 m walls) on 1 m voxels with floor and
  ceiling layers, given to the map as obstacle detections at each reset (the seed code's toy mazes
  know their walls); no camera. Robots fly at 0.5 m.

Robots start at random free poses and move between updates (0.25 m ahead or a 10 deg turn, as the
local navigator's actions); every ``--episode-updates`` updates their maps are cleared (untimed), so the
figures cover whole short episodes, from the first, most expensive views on. References in the same
run: ``naive`` is the tests' reference algorithm (per voxel in Python, each segment sampled at 1/20
voxel; visibility only, the bulk of the work) on ``--naive-robots`` robots over the first quarter of an
episode; ``occupancy2d`` (office only) is navrl's 2D map of seed 001
updating from a 48 x 64 image of the same robots. ``speedup_vs_naive`` and ``ratio_to_occupancy2d``
compare them with the voxel update.

Timings: the median of ``trials`` windows per kernel, per wall second (``*_per_s``) and per CPU second
(``*_per_cpu_s``); the machine is shared with a training run at normal priority while this runs at
nice 19, so the figures are lower bounds: compare the ratios more than the figures.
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
from navrl.mapping.voxel3d import VoxelMap3D, VoxelMapConfig
from navrl.sensors.camera import CameraConfig, DepthCamera, PlanStack, SemanticClasses

CLASSES = SemanticClasses(num_classes=41, wall=1, floor=2, ceiling=22, door=8)
RENDER_CELL, CEILING = 0.05, 3.0
OFFICE = (-1.4, -4.6, 21.4, 5.4)
GOAL = 30_000


def office_plan() -> tuple[np.ndarray, np.ndarray]:
    """(heights, labels) of the office room on 0.05 m cells."""
    nx, ny = round((OFFICE[2] - OFFICE[0]) / RENDER_CELL), round((OFFICE[3] - OFFICE[1]) / RENDER_CELL)
    h = np.zeros((ny, nx), np.float32)
    lab = np.full((ny, nx), CLASSES.floor, np.uint8)
    for s in (np.s_[:2, :], np.s_[-2:, :], np.s_[:, :2], np.s_[:, -2:]):
        h[s], lab[s] = CEILING, CLASSES.wall

    def box(x0: float, y0: float, x1: float, y1: float, top: float, label: int) -> None:
        ix0, iy0 = round((x0 - OFFICE[0]) / RENDER_CELL), round((y0 - OFFICE[1]) / RENDER_CELL)
        ix1, iy1 = round((x1 - OFFICE[0]) / RENDER_CELL), round((y1 - OFFICE[1]) / RENDER_CELL)
        h[iy0:iy1, ix0:ix1] = np.maximum(h[iy0:iy1, ix0:ix1], top)
        lab[iy0:iy1, ix0:ix1] = label

    for row in range(4):  # 4 desk rows x 10 desks, a monitor and a chair at each
        y = -3.0 + 2.2 * row
        for k in range(10):
            x = 0.2 + 2.0 * k
            box(x, y, x + 1.4, y + 0.7, 0.75, 14)
            box(x + 0.5, y + 0.45, x + 0.9, y + 0.55, 1.2, 25)
            box(x + 0.5, y - 0.55, x + 0.95, y - 0.1, 0.9, 5)
    return h, lab


def maze_grid(rng: np.random.Generator, size: int = 60, corridor: int = 3) -> np.ndarray:
    """(size, size) bool walls of a depth-first maze with ``corridor``-wide passages and 1 m walls."""
    cells = (size - 1) // (corridor + 1)
    wall = np.ones((size, size), bool)
    seen = np.zeros((cells, cells), bool)
    stack = [(0, 0)]
    seen[0, 0] = True

    def carve(cx: int, cy: int) -> None:
        x, y = 1 + cx * (corridor + 1), 1 + cy * (corridor + 1)
        wall[y : y + corridor, x : x + corridor] = False

    carve(0, 0)
    while stack:
        cx, cy = stack[-1]
        nbrs = [(cx + dx, cy + dy) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))]
        nbrs = [(a, b) for a, b in nbrs if 0 <= a < cells and 0 <= b < cells and not seen[b, a]]
        if not nbrs:
            stack.pop()
            continue
        a, b = nbrs[rng.integers(len(nbrs))]
        seen[b, a] = True
        carve(a, b)
        x0, y0 = 1 + min(cx, a) * (corridor + 1), 1 + min(cy, b) * (corridor + 1)  # the wall between them
        if a != cx:
            wall[y0 : y0 + corridor, x0 + corridor] = False
        else:
            wall[y0 + corridor, x0 : x0 + corridor] = False
        stack.append((a, b))
    return wall


def naive_view(cfg: VoxelMapConfig, m: VoxelMap3D, row: int, pose: np.ndarray) -> None:
    """The reference update of one robot's visibility (the tests' algorithm), written into its map."""
    nz, ny, nx = cfg.shape
    o = m.origin_m[row]
    size = np.array([cfg.cell_xy_m, cfg.cell_xy_m, cfg.cell_z_m])
    x, y, yaw, z = pose
    cam = np.array([x + cfg.camera_forward_m * math.cos(yaw), y + cfg.camera_forward_m * math.sin(yaw), z])
    cv = np.floor((cam - o) / size).astype(np.int64)
    occupied = m.has_state("obstacle", row)
    visible = m.has_state("visible", row)
    step = size.min() / 20.0
    th, tv, r = math.tan(cfg.hfov_rad / 2), math.tan(cfg.vfov_rad / 2), cfg.vision_range_m
    lo = np.maximum(np.floor((cam - r - o) / size).astype(int), 0)
    hi = np.minimum(np.floor((cam + r - o) / size).astype(int), (nx - 1, ny - 1, nz - 1))
    for iz in range(lo[2], hi[2] + 1):
        for iy in range(lo[1], hi[1] + 1):
            for ix in range(lo[0], hi[0] + 1):
                if visible[iz, iy, ix]:
                    continue
                p = o + (np.array([ix, iy, iz]) + 0.5) * size
                d = p - cam
                f = d[0] * math.cos(yaw) + d[1] * math.sin(yaw)
                left = d[1] * math.cos(yaw) - d[0] * math.sin(yaw)
                if f <= 0 or abs(left) > f * th or abs(d[2]) > f * tv or d @ d > r * r:
                    continue
                n = max(int(math.sqrt(d @ d) / step), 1)
                v = np.floor((cam + (np.arange(1, n) / n)[:, None] * d - o) / size).astype(np.int64)
                keep = ~((v == cv).all(axis=1) | (v == (ix, iy, iz)).all(axis=1))
                v = v[keep]
                if not occupied[v[:, 2], v[:, 1], v[:, 0]].any():
                    m.add_detections("visible", np.array([row]), p[None, None])


def rate(
    fn: Callable[[], None], move: Callable[[int], None], n: int, seconds: float, trials: int
) -> tuple[float, float]:
    """Median robot-updates of ``fn`` per wall second and per CPU second over ``trials`` windows; ``move(call)``
    runs between calls, untimed."""
    fn()  # compile
    wall, cpu = [], []
    calls = 0
    for _ in range(trials):
        spent, spent_cpu, done = 0.0, 0.0, 0
        while spent < seconds / trials:
            move(calls)
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            spent += time.perf_counter() - t0
            spent_cpu += time.process_time() - c0
            done += 1
            calls += 1
        wall.append(done * n / spent)
        cpu.append(done * n / spent_cpu)
    return float(np.median(wall)), float(np.median(cpu))


class Scene:
    """Robots moving in one world, their voxel map and (office) their camera and 2D map."""

    def __init__(self, preset: str, n: int, rng: np.random.Generator, episode_updates: int) -> None:
        self.preset, self.n, self.rng, self.episode = preset, n, rng, episode_updates
        state = RobotState.zeros(n)
        if preset == "office":
            h, lab = office_plan()
            self.free = lambda x, y: h[self._ij(y, OFFICE[1], h.shape[0]), self._ij(x, OFFICE[0], h.shape[1])] < 0.05
            stack = PlanStack(h[None], lab[None], OFFICE[0], OFFICE[1], RENDER_CELL, CEILING)
            worlds = SimpleNamespace(stack=stack, bounds_m=OFFICE)
            self.bounds = OFFICE
            self.camera: DepthCamera | None = DepthCamera(
                CameraConfig(height=64, width=64, hfov_deg=90.0, max_range_m=10.0), CLASSES
            )
            self.cfg = VoxelMapConfig.office(camera_forward_m=0.0)
            self.z = (1.0, 2.0)
        else:
            walls = maze_grid(rng)
            self.free = lambda x, y: ~walls[self._ij(y, 0.0, 60, 1.0), self._ij(x, 0.0, 60, 1.0)]
            worlds = SimpleNamespace(bounds_m=(0.0, 0.0, 60.0, 60.0))
            self.bounds = (0.0, 0.0, 60.0, 60.0)
            self.camera = None
            self.cfg = VoxelMapConfig.maze()
            self.z = (0.5, 0.5)
            ys, xs = np.nonzero(walls)
            wall_pts = [np.column_stack([xs + 0.5, ys + 0.5, np.full(len(xs), 0.5)])]
            for zc in (-0.5, 1.5):  # floor and ceiling layers
                gy, gx = np.mgrid[0:60, 0:60]
                wall_pts.append(np.column_stack([gx.ravel() + 0.5, gy.ravel() + 0.5, np.full(3600, zc)]))
            self.truth = np.concatenate(wall_pts)
        self.env: Any = SimpleNamespace(num_envs=n, state=state, world=np.zeros(n, np.int64), worlds=worlds)
        self.map = VoxelMap3D(self.cfg, self.camera)
        self.grid2d: OccupancyGrid2D | None = None
        parts: list[Any] = [self.map]
        if self.camera is not None:
            cam2 = DepthCamera(CameraConfig(), CLASSES)
            self.camera2 = cam2
            self.grid2d = OccupancyGrid2D(OccupancyGrid2DConfig(), cam2)
            parts = [self.camera, cam2, self.map, self.grid2d]
        self.place()
        for part in parts:
            part.bind(self.env)
        self.reset()

    @staticmethod
    def _ij(v: np.ndarray, lo: float, n: int, cell: float = RENDER_CELL) -> np.ndarray:
        return np.clip(((v - lo) / cell).astype(np.int64), 0, n - 1)

    def place(self) -> None:
        st, n, x0, y0, x1, y1 = self.env.state, self.n, *self.bounds
        k = 0
        while k < n:
            x, y = self.rng.uniform(x0 + 0.5, x1 - 0.5, 4 * n), self.rng.uniform(y0 + 0.5, y1 - 0.5, 4 * n)
            ok = self.free(x, y)
            take = min(int(ok.sum()), n - k)
            st.pose[k : k + take, 0], st.pose[k : k + take, 1] = x[ok][:take], y[ok][:take]
            k += take
        st.pose[:, 2] = self.rng.uniform(-math.pi, math.pi, n)
        st.z[:] = self.rng.uniform(*self.z, n)

    def render(self) -> None:
        for cam in (self.camera, getattr(self, "camera2", None)):
            if cam is not None:
                cam.update(self.env)

    def reset(self, first_view: bool = True) -> None:
        """New start poses and empty maps (the maze's walls given); ``first_view``: the maps integrate it."""
        rows = np.arange(self.n)
        self.place()
        self.render()
        self.map.clear(rows, np.column_stack([self.env.state.pose, self.env.state.z]))
        if self.camera is None:
            for k in range(0, self.n, 32):  # in chunks: 10 k points per robot
                chunk = rows[k : k + 32]
                self.map.add_detections("obstacle", chunk, np.broadcast_to(self.truth, (len(chunk), *self.truth.shape)))
        if first_view:
            self.map.update(self.env)
            if self.grid2d is not None:
                self.grid2d.reset(self.env, rows)

    def update(self) -> None:
        self.map.update(self.env)

    def crop(self) -> None:
        self.map.crop(self.env, None)

    def update_2d(self) -> None:
        assert self.grid2d is not None
        self.grid2d.update(self.env)

    def move(self, call: int) -> None:
        """The local navigator's actions at random: 0.25 m ahead where free, else a 10 deg turn."""
        if call % self.episode == self.episode - 1:
            self.reset()
            return
        st = self.env.state
        ahead = self.rng.random(self.n) < 0.6
        x = st.pose[:, 0] + 0.25 * np.cos(st.pose[:, 2])
        y = st.pose[:, 1] + 0.25 * np.sin(st.pose[:, 2])
        go = ahead & self.free(x, y)
        st.pose[go, 0], st.pose[go, 1] = x[go], y[go]
        st.pose[~go, 2] += np.where(self.rng.random(int((~go).sum())) < 0.5, 1.0, -1.0) * math.radians(10.0)
        self.render()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--num-envs", type=int, default=1024)
    parser.add_argument("--seconds", type=float, default=3.0, help="timed seconds per kernel")
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--episode-updates", type=int, default=64, help="updates between map resets")
    parser.add_argument("--naive-robots", type=int, default=4)
    parser.add_argument("--out", default="benchmarks/results/voxel_map.json")
    args = parser.parse_args()
    results = []
    for preset in ("office", "maze"):
        rng = np.random.default_rng(0)
        sc = Scene(preset, args.num_envs, rng, args.episode_updates)
        row: dict[str, Any] = {"preset": preset, "num_envs": args.num_envs}
        timed: dict[str, Callable[[], None]] = {"voxel_updates_per_s": sc.update, "voxel_crops_per_s": sc.crop}
        if sc.grid2d is not None:
            timed["occupancy2d_updates_per_s"] = sc.update_2d
        for name, fn in timed.items():
            sc.reset()
            wall, cpu = rate(fn, sc.move, args.num_envs, args.seconds, args.trials)
            row[name], row[name.replace("_per_s", "_per_cpu_s")] = round(wall), round(cpu)
            if name == "voxel_updates_per_s":  # the maps where the timing left them (part-way into an episode)
                row["mean_seen_voxels"] = round(float(sc.map.seen.mean()), 1)
                row["mean_newly_seen_per_update"] = round(float(sc.map.newly_seen.mean()), 2)
                row["mean_occupied_voxels"] = round(float(sc.map.counts[:, 2].mean()), 1)
        # the naive reference on a few robots, the same kind of episode (fresh maps, moving robots)
        k = args.naive_robots
        small = Scene(preset, k, np.random.default_rng(1), 10**9)
        small.reset(first_view=False)
        spent, done = 0.0, 0
        for call in range(max(2, args.episode_updates // 4)):  # the first quarter of an episode
            if call > 0:
                small.move(call)
            pose = np.column_stack([small.env.state.pose, small.env.state.z])
            t0 = time.perf_counter()
            for i in range(k):
                naive_view(small.cfg, small.map, i, pose[i])
            spent += time.perf_counter() - t0
            done += k
        row["naive_updates_per_s"] = round(done / spent, 1)
        row["speedup_vs_naive"] = round(row["voxel_updates_per_s"] / row["naive_updates_per_s"], 1)
        if "occupancy2d_updates_per_s" in row:
            row["ratio_to_occupancy2d"] = round(row["voxel_updates_per_s"] / row["occupancy2d_updates_per_s"], 3)
        row["goal_met"] = row["voxel_updates_per_s"] >= GOAL
        results.append(row)
        print(
            ", ".join(
                f"{k} {v:,}" if isinstance(v, int) and not isinstance(v, bool) else f"{k} {v}" for k, v in row.items()
            )
        )
    atomic_write_json(
        args.out,
        {
            "benchmark": "voxel_map",
            "command": "python benchmarks/voxel_map.py " + " ".join(sys.argv[1:]),
            "machine": {
                "cpus": os.cpu_count(),
                "numba_threads": numba.get_num_threads(),
                "python": platform.python_version(),
                "platform": platform.platform(),
                "load_average_1min": round(os.getloadavg()[0], 2),
                "niceness": os.nice(0),
                "note": "taken beside a training run at normal priority on the same 2 cores",
            },
            "navrl_version": navrl.__version__,
            "goal_voxel_updates_per_s_at_1024": GOAL,
            "episode_updates": args.episode_updates,
            "results": results,
        },
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
