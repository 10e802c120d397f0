"""The 3D voxel map (navrl.mapping.voxel3d): exact visibility against a naive Python reference, detections,
unprojection against the depth camera, the crop, and bad input."""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from navrl.core.parts import RobotState
from navrl.mapping.voxel3d import STATES, VoxelMap3D, VoxelMapConfig
from navrl.mapping.voxel3d_kernels import SURFACE_DEPTH_M
from navrl.sensors.camera import CameraConfig, DepthCamera, SemanticClasses
from navrl.worlds.floorplan import FLOOR, WALL, FloorPlan, stack_plans

ONES = {"threshold_visible": 1, "threshold_visited": 1, "threshold_obstacle": 1, "threshold_target": 1}
SMALL = {
    "office": VoxelMapConfig.office(extent_xy_m=(9.8, 9.8), border_m=3.0, **ONES),
    "maze": VoxelMapConfig.maze(extent_xy_m=(18.0, 18.0), border_m=8.0),
}
TIE = 1e-9


# ---------------------------------------------------------------------- the naive reference
def centres(cfg: VoxelMapConfig, origin: np.ndarray) -> np.ndarray:
    """(Z, Y, X, 3) world centres of every voxel of a map at ``origin``."""
    nz, ny, nx = cfg.shape
    z = origin[2] + (np.arange(nz) + 0.5) * cfg.cell_z_m
    y = origin[1] + (np.arange(ny) + 0.5) * cfg.cell_xy_m
    x = origin[0] + (np.arange(nx) + 0.5) * cfg.cell_xy_m
    zz, yy, xx = np.meshgrid(z, y, x, indexing="ij")
    return np.stack([xx, yy, zz], axis=-1)


def pyramid_margin(cfg: VoxelMapConfig, cam: np.ndarray, yaw: float, p: np.ndarray) -> np.ndarray:
    """Signed margin of centres ``p`` (..., 3) inside the view pyramid and range (> 0 inside, < 0 outside)."""
    r = p - cam
    f = r[..., 0] * math.cos(yaw) + r[..., 1] * math.sin(yaw)
    left = r[..., 1] * math.cos(yaw) - r[..., 0] * math.sin(yaw)
    h, v = math.tan(cfg.hfov_rad / 2), math.tan(cfg.vfov_rad / 2)
    rng = cfg.vision_range_m**2 - (r**2).sum(axis=-1)
    m = np.minimum(np.minimum(f, f * h - np.abs(left)), np.minimum(f * v - np.abs(r[..., 2]), rng))
    return np.where(f > 0, m, np.minimum(f, -TIE * 10))


def camera_of(cfg: VoxelMapConfig, pose: np.ndarray) -> np.ndarray:
    x, y, yaw, z = pose
    return np.array([x + cfg.camera_forward_m * math.cos(yaw), y + cfg.camera_forward_m * math.sin(yaw), z])


def voxel_of(cfg: VoxelMapConfig, origin: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(..., 3) integer (ix, iy, iz) of points ``p``."""
    size = np.array([cfg.cell_xy_m, cfg.cell_xy_m, cfg.cell_z_m])
    return np.floor((p - origin) / size).astype(np.int64)


def reference_visible(cfg: VoxelMapConfig, origin: np.ndarray, occupied: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """(Z, Y, X) voxels seen from ``pose`` (x, y, yaw, z): per voxel in Python, each segment sampled at 1/20 voxel."""
    cam = camera_of(cfg, pose)
    cv = voxel_of(cfg, origin, cam)
    step = min(cfg.cell_xy_m, cfg.cell_z_m) / 20.0
    ctr = centres(cfg, origin)
    inside = pyramid_margin(cfg, cam, pose[2], ctr) >= 0
    seen = np.zeros(cfg.shape, bool)
    nz, ny, nx = cfg.shape
    for iz, iy, ix in np.argwhere(inside):
        p = ctr[iz, iy, ix]
        n = max(int(np.linalg.norm(p - cam) / step), 1)
        t = np.arange(1, n) / n
        v = voxel_of(cfg, origin, cam + t[:, None] * (p - cam))
        keep = ~((v == cv).all(axis=1) | (v == (ix, iy, iz)).all(axis=1))
        keep &= (v >= 0).all(axis=1) & (v < (nx, ny, nz)).all(axis=1)
        v = v[keep]
        seen[iz, iy, ix] = not occupied[v[:, 2], v[:, 1], v[:, 0]].any()
    return seen


def chords(cfg: VoxelMapConfig, origin: np.ndarray, a: np.ndarray, b: np.ndarray, voxels: np.ndarray) -> np.ndarray:
    """Length [m] of segment a -> b inside each voxel (K, 3) of ``voxels`` (slab test, exact)."""
    size = np.array([cfg.cell_xy_m, cfg.cell_xy_m, cfg.cell_z_m])
    lo, hi = origin + voxels * size, origin + (voxels + 1) * size
    d = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        t0, t1 = (lo - a) / d, (hi - a) / d
    t_in = np.where(d == 0, np.where((a >= lo) & (a < hi), -np.inf, np.inf), np.minimum(t0, t1)).max(axis=1)
    t_out = np.where(d == 0, np.where((a >= lo) & (a < hi), np.inf, -np.inf), np.maximum(t0, t1)).min(axis=1)
    return np.clip(np.minimum(t_out, 1.0) - np.maximum(t_in, 0.0), 0.0, None) * np.linalg.norm(d)


def explained(
    cfg: VoxelMapConfig, origin: np.ndarray, occupied: np.ndarray, pose: np.ndarray, voxel: tuple[int, int, int]
) -> bool:
    """Whether a disagreement at ``voxel`` (iz, iy, ix) is a documented tie: its centre on a pyramid plane or the
    range sphere, or the segment clipping an occupied voxel by less than the reference's sampling step (which
    then misses it) or by nothing (an edge or corner exactly)."""
    cam, ctr = camera_of(cfg, pose), centres(cfg, origin)[voxel]
    if abs(float(pyramid_margin(cfg, cam, pose[2], ctr))) < TIE:
        return True
    occ = np.argwhere(occupied)[:, ::-1]  # (ix, iy, iz)
    cv, end = voxel_of(cfg, origin, cam), np.array(voxel[::-1])
    occ = occ[~((occ == cv).all(axis=1) | (occ == end).all(axis=1))]
    length = chords(cfg, origin, cam, ctr, occ)
    hit = length[length > TIE]
    step = min(cfg.cell_xy_m, cfg.cell_z_m) / 20.0 * 1.01
    return bool(hit.size == 0 or hit.max() < step)


# ---------------------------------------------------------------------- helpers
def random_poses(rng: np.random.Generator, cfg: VoxelMapConfig, origin: np.ndarray, n: int) -> np.ndarray:
    nz, ny, nx = cfg.shape
    b = cfg.border_m + 0.01
    x = rng.uniform(origin[0] + b, origin[0] + nx * cfg.cell_xy_m - b, n)
    y = rng.uniform(origin[1] + b, origin[1] + ny * cfg.cell_xy_m - b, n)
    z = rng.uniform(origin[2] + 0.01, origin[2] + nz * cfg.cell_z_m - 0.01, n)
    return np.column_stack([x, y, rng.uniform(-math.pi, math.pi, n), z])


def with_obstacles(m: VoxelMap3D, rows: np.ndarray, occupied: np.ndarray) -> None:
    """Mark ``occupied[k]`` (Z, Y, X) of each row occupied (one detection per voxel centre, threshold 1)."""
    per_row = [centres(m.config, m.origin_m[i])[occupied[k]] for k, i in enumerate(rows)]
    pts = np.full((len(rows), max(len(p) for p in per_row), 3), np.nan)  # padded: non-finite points are dropped
    for k, p in enumerate(per_row):
        pts[k, : len(p)] = p
    m.add_detections("obstacle", rows, pts)


def random_occupancy(rng: np.random.Generator, cfg: VoxelMapConfig, n: int, share: float) -> np.ndarray:
    """(n, Z, Y, X) random obstacles, a share ``share`` of the voxels."""
    shape = cfg.shape
    k = int(share * np.prod(shape))
    occ = np.zeros((n, *shape), bool)
    for r in range(n):
        occ[r].flat[rng.choice(occ[r].size, k, replace=False)] = True
    return occ


# ---------------------------------------------------------------------- visibility
@pytest.mark.parametrize("preset", ["office", "maze"])
def test_visibility_equals_the_naive_reference(preset: str) -> None:
    cfg = SMALL[preset]
    rng = np.random.default_rng(len(preset))
    n = 12
    m = VoxelMap3D(cfg)
    m.allocate(n)
    rows = np.arange(n)
    m.clear(rows, np.zeros((n, 4)))
    poses = random_poses(rng, cfg, m.origin_m[0], n)
    occ = random_occupancy(rng, cfg, n, 0.12)
    for k in range(n):  # keep the camera's and the body's voxels free: they would hide nothing anyway
        for p in (poses[k], np.r_[camera_of(cfg, poses[k])[:2], poses[k, 2], poses[k, 3]]):
            ix, iy, iz = voxel_of(cfg, m.origin_m[k], np.array([p[0], p[1], p[3]]))
            occ[k, iz, iy, ix] = False
    with_obstacles(m, rows, occ)
    m.integrate(rows, poses)
    seen_total = disagree = 0
    for k in range(n):
        ref = reference_visible(cfg, m.origin_m[k], occ[k], poses[k])
        got = m.has_state("visible", k)
        seen_total += int(ref.sum())
        for voxel in np.argwhere(ref != got):
            disagree += 1
            assert explained(cfg, m.origin_m[k], occ[k], poses[k], tuple(voxel)), (k, voxel, got[tuple(voxel)])
        assert m.newly_seen[k] == m.seen[k] == got.sum()
    assert seen_total > 50 * n  # real views, with occlusion
    assert disagree <= 0.025 * seen_total  # (about 1 %: corner clips shorter than the reference's step)


@pytest.mark.parametrize("preset", ["office", "maze"])
def test_an_empty_world_sees_the_full_pyramid(preset: str) -> None:
    cfg = SMALL[preset]
    rng = np.random.default_rng(3)
    n = 12
    m = VoxelMap3D(cfg)
    m.allocate(n)
    rows = np.arange(n)
    m.clear(rows, np.zeros((n, 4)))
    poses = random_poses(rng, cfg, m.origin_m[0], n)
    poses[6:, 2] = [0.0, math.pi / 2, math.pi, -math.pi / 2, math.pi / 4, -3 * math.pi / 4]  # the search box's cases
    m.integrate(rows, poses)
    for k in range(n):
        margin = pyramid_margin(cfg, camera_of(cfg, poses[k]), poses[k, 2], centres(cfg, m.origin_m[k]))
        got = m.has_state("visible", k)
        assert np.array_equal(got, margin >= 0) or np.all(np.abs(margin[got != (margin >= 0)]) < TIE)
        assert got.sum() > 20


def test_a_wall_hides_everything_behind_it() -> None:
    cfg = SMALL["maze"]
    m = VoxelMap3D(replace(cfg, z_range_m=(-1.0, 4.0)))
    m.allocate(1)
    m.clear(np.arange(1), np.zeros((1, 4)))
    cfg = m.config
    nz, ny, nx = cfg.shape
    wall_ix = nx // 2 + 3
    occ = np.zeros((1, nz, ny, nx), bool)
    occ[0, :, :, wall_ix] = True
    with_obstacles(m, np.arange(1), occ)
    o = m.origin_m[0]
    pose = np.array([[o[0] + (nx // 2 + 0.3) * cfg.cell_xy_m, o[1] + (ny / 2) * cfg.cell_xy_m, 0.1, 1.4]])
    m.integrate(np.arange(1), pose)
    seen = m.has_state("visible", 0)
    inside = pyramid_margin(cfg, camera_of(cfg, pose[0]), 0.1, centres(cfg, o)) >= 0
    assert not seen[:, :, wall_ix + 1 :].any()  # behind the wall
    assert inside[:, :, wall_ix + 1 :].any()  # ... though in range and view
    assert np.array_equal(seen[:, :, :wall_ix], inside[:, :, :wall_ix])  # everything in front
    # of the wall, the voxels whose centre segment enters the wall through their own face (not a neighbour's)
    cam, ctr = camera_of(cfg, pose[0]), centres(cfg, o)[:, :, wall_ix]  # (Z, Y, 3)
    t = (o[0] + wall_ix * cfg.cell_xy_m - cam[0]) / (ctr[..., 0] - cam[0])
    entry = voxel_of(cfg, o, cam + t[..., None] * (ctr - cam))
    zz, yy = np.meshgrid(np.arange(nz), np.arange(ny), indexing="ij")
    own_face = (entry[..., 1] == yy) & (entry[..., 2] == zz)
    assert seen[:, :, wall_ix].sum() > 5
    assert np.array_equal(seen[:, :, wall_ix], inside[:, :, wall_ix] & own_face)


def test_seen_voxels_never_return_to_unknown() -> None:
    cfg = VoxelMapConfig.office(extent_xy_m=(9.8, 9.8), border_m=3.0)  # thresholds 2 / 1 / 2 / 2
    rng = np.random.default_rng(5)
    n = 4
    m = VoxelMap3D(cfg)
    m.allocate(n)
    rows = np.arange(n)
    m.clear(rows, np.zeros((n, 4)))
    poses = random_poses(rng, cfg, m.origin_m[0], n)
    before = np.zeros((n, *cfg.shape), bool)
    seen_prev = np.zeros(n, np.int64)
    o, (_, ny, nx) = m.origin_m[0], cfg.shape
    size = np.array([nx, ny]) * cfg.cell_xy_m
    lo, hi = o[:2] + cfg.border_m + 0.05, o[:2] + size - cfg.border_m - 0.05
    for step in range(12):
        pts = np.stack([centres(cfg, m.origin_m[k]).reshape(-1, 3)[rng.choice(cfg.voxels, 40)] for k in rows])
        m.add_detections("obstacle", rows, pts)
        poses[:, 2] += rng.uniform(-0.8, 0.8, n)
        poses[:, :2] = np.clip(poses[:, :2] + rng.normal(0, 0.3, (n, 2)), lo, hi)
        m.integrate(rows, poses)
        now = np.stack([m.has_state("visible", k) for k in rows])
        assert (now | ~before).all(), f"step {step}: a seen voxel lost its state"
        assert np.array_equal(m.newly_seen, now.reshape(n, -1).sum(axis=1) - seen_prev)
        before, seen_prev = now, m.seen.copy()
    assert m.seen.min() > 0
    for k in rows:  # the counts the kernel keeps are the states' sizes
        states = [m.has_state(s, k) for s in ("visible", "visited", "obstacle", "target")]
        assert list(m.counts[k, :4]) == [int(s.sum()) for s in states]
        assert m.counts[k, 4] == int(np.logical_or.reduce(states).sum())


def test_thresholds_count_detections() -> None:
    cfg = VoxelMapConfig.office(extent_xy_m=(9.8, 9.8), border_m=3.0, threshold_target=3)
    m = VoxelMap3D(cfg)
    m.allocate(1)
    m.clear(np.arange(1), np.zeros((1, 4)))
    p = centres(cfg, m.origin_m[0])[4, 7, 7][None, None]
    for _ in range(3):
        assert m.counts[0, 3] == 0
        m.add_detections("target", np.arange(1), p)
    assert m.counts[0, 3] == 1 and m.has_state("target", 0)[4, 7, 7]
    m.add_detections("target", np.arange(1), p)  # past the threshold: the counter stays
    assert m.counts[0, 3] == 1 and (m.cells[0, 4, 7, 7] >> 12) & 15 == 3


def test_a_row_updates_alike_in_a_batch_and_alone() -> None:
    """The parallel build (batches of 8 rows and more) and the serial one give every row the same map."""
    cfg = SMALL["office"]
    rng = np.random.default_rng(11)
    n = 10
    maps = [VoxelMap3D(cfg), VoxelMap3D(cfg)]
    rows = np.arange(n)
    occ = random_occupancy(rng, cfg, n, 0.08)
    for m in maps:
        m.allocate(n)
        m.clear(rows, np.zeros((n, 4)))
        with_obstacles(m, rows, occ)
    poses = random_poses(rng, cfg, maps[0].origin_m[0], n)
    maps[0].integrate(rows, poses)
    for i in rows:
        maps[1].integrate(np.array([i]), poses)
    assert np.array_equal(maps[0].cells, maps[1].cells) and np.array_equal(maps[0].counts, maps[1].counts)


# ---------------------------------------------------------------------- obstacle detection against the camera
def room_env(poses: np.ndarray, z: float) -> SimpleNamespace:
    """A bare 10 m x 10 m room (walls 0.1 m thick on its edge, ceiling 3 m) as a FloorPlan world."""
    h = np.zeros((200, 200), np.float32)
    lab = np.full((200, 200), FLOOR, np.uint8)
    for s in (np.s_[:2, :], np.s_[-2:, :], np.s_[:, :2], np.s_[:, -2:]):
        h[s], lab[s] = 3.0, WALL
    stack = stack_plans([FloorPlan("room", h, lab)])
    n = len(poses)
    state = RobotState.zeros(n)
    state.pose[:] = poses
    state.z[:] = z
    worlds = SimpleNamespace(stack=stack, bounds_m=(0.0, 0.0, 10.0, 10.0))
    return SimpleNamespace(num_envs=n, state=state, world=np.zeros(n, np.int64), worlds=worlds)


def expected_obstacles(cfg: VoxelMapConfig, cc: CameraConfig, origin: np.ndarray, pose: np.ndarray) -> set[Any]:
    """Voxels of the sampled pixels' rays cut with the room's planes (ray-plane intersection, not the depth)."""
    x, y, yaw, z = pose
    f = cc.width / (2 * math.tan(math.radians(cc.hfov_deg) / 2))
    g = cfg.detect_grid
    out = set()
    for i in np.floor((np.arange(g) + 0.5) * cc.height / g).astype(int):
        for j in np.floor((np.arange(g) + 0.5) * cc.width / g).astype(int):
            left, up = (cc.width / 2 - j - 0.5) / f, (cc.height / 2 - i - 0.5) / f
            u = np.array([math.cos(yaw) - math.sin(yaw) * left, math.sin(yaw) + math.cos(yaw) * left, up])
            s = [(0.0 - z) / up if up < 0 else math.inf, (3.0 - z) / up if up > 0 else math.inf]
            for axis, lo, hi in ((0, 0.1, 9.9), (1, 0.1, 9.9)):
                c0 = (x, y)[axis]
                s.append((hi - c0) / u[axis] if u[axis] > 0 else (lo - c0) / u[axis] if u[axis] < 0 else math.inf)
            d = min(s)  # distance to the image plane: u has forward component 1
            if d < min(cfg.obstacle_range_m, cc.max_range_m):
                p = np.array([x, y, z]) + (d + SURFACE_DEPTH_M) * u
                out.add(tuple(voxel_of(cfg, origin, p)))
    return out


def test_obstacles_unprojected_from_the_camera_lie_on_the_walls() -> None:
    rng = np.random.default_rng(7)
    poses = np.column_stack([rng.uniform(2, 8, 4), rng.uniform(2, 8, 4), rng.uniform(-math.pi, math.pi, 4)])
    env = room_env(poses, 1.45)
    cc = CameraConfig(height=64, width=64, hfov_deg=90.0, max_range_m=10.0)
    camera = DepthCamera(cc, SemanticClasses(41, WALL, FLOOR, 22, 8))
    cfg = VoxelMapConfig.office(threshold_obstacle=1, camera_forward_m=0.0, extent_xy_m=(42.0, 42.0))
    m = VoxelMap3D(cfg, camera)
    camera.bind(env)  # type: ignore[arg-type]
    m.bind(env)  # type: ignore[arg-type]
    camera.reset(env, np.arange(4))  # type: ignore[arg-type]
    m.reset(env, np.arange(4))  # type: ignore[arg-type]
    for k in range(4):
        got = {tuple(v[::-1]) for v in np.argwhere(m.has_state("obstacle", k))}  # (ix, iy, iz)
        want = expected_obstacles(cfg, cc, m.origin_m[k], np.r_[poses[k], 1.45])
        assert len(want) > 10
        assert got == want
        o = m.origin_m[k]
        for ix, iy, iz in got:  # every detected voxel holds a wall, the floor or the ceiling
            lo = o + np.array([ix, iy, 0]) * cfg.cell_xy_m + np.array([0, 0, iz * cfg.cell_z_m])
            hi = lo + np.array([cfg.cell_xy_m, cfg.cell_xy_m, cfg.cell_z_m])
            on = [lo[a] <= v <= hi[a] for a, v in ((0, 0.1), (0, 9.9), (1, 0.1), (1, 9.9), (2, 0.0), (2, 3.0))]
            assert any(on), (ix, iy, iz)


def test_a_camera_without_the_mount_offset_is_refused() -> None:
    env = room_env(np.array([[5.0, 5.0, 0.0]]), 1.5)
    camera = DepthCamera(CameraConfig(), SemanticClasses(41, WALL, FLOOR, 22, 8))
    m = VoxelMap3D(VoxelMapConfig.office(), camera)  # camera_forward_m 0.46: navrl's camera has no offset
    with pytest.raises(ValueError, match=r"VoxelMapConfig\.camera_forward_m must equal .* got 0\.46"):
        m.bind(env)  # type: ignore[arg-type]


# ---------------------------------------------------------------------- the crop and the Map part
def test_crop_layout_precedence_and_the_map_part() -> None:
    cfg = VoxelMapConfig.office(extent_xy_m=(42.0, 42.0), **ONES)
    m = VoxelMap3D(cfg)
    env = room_env(np.array([[5.0, 5.0, 0.0], [4.0, 6.0, 1.0]]), 1.5)
    m.bind(env)  # type: ignore[arg-type]
    m.reset(env, np.arange(2))  # type: ignore[arg-type]
    c, half = cfg.crop_xy, cfg.crop_xy // 2
    assert m.crop_space(env).shape == (len(STATES) * 3, c, c)  # type: ignore[arg-type]
    z = 1.5
    target = np.array([[[5.0 + 2 * 0.7, 5.0 + 0.7, z + 0.35]], [[4.0, 6.0, z]]])
    m.add_detections("target", np.arange(2), target)
    m.add_detections("obstacle", np.arange(2), target + np.array([0.7, 0, 0]))  # right of robot 0's target
    m.add_detections("obstacle", np.arange(2), target)  # the target's own voxel: the target shows
    crop = m.crop(env, None)  # type: ignore[arg-type]
    assert crop.shape == (2, len(STATES) * 3, c, c)
    assert (crop.reshape(2, len(STATES), 3, c, c).sum(axis=1) == 1).all()  # one-hot per voxel
    ch = {s: STATES.index(s) * 3 for s in STATES}
    assert crop[0, ch["target"] + 2, half - 1, half + 2] == 1  # +1 layer, +y one row up, +x two columns right
    assert crop[0, ch["occupied"] + 2, half - 1, half + 3] == 1
    assert crop[0, ch["agent"] + 1, half, half] == 1 and crop[0, ch["agent"]].sum() == 0
    assert crop[1, ch["agent"] + 1, half, half] == 1  # the agent over the target in its own voxel
    assert crop[0, ch["visible"] + 1, half, half + 1] == 1  # seen ahead (yaw 0: +x)
    assert m.known(env)[0] == pytest.approx(m.counts[0, 4] * 0.7 * 0.7 * 0.35)  # type: ignore[arg-type]
    seen = m.seen.copy()
    env.state.pose[:, 2] += math.pi  # turn around: more to see
    m.update(env)  # type: ignore[arg-type]
    assert (m.newly_seen > 0).all() and np.array_equal(m.seen, seen + m.newly_seen)
    sub = VoxelMap3D(replace(cfg, crop_states=("visible", "visited", "occupied")))
    sub.bind(env)  # type: ignore[arg-type]
    sub.reset(env, np.arange(2))  # type: ignore[arg-type]
    three = sub.crop(env, np.array([1]))  # type: ignore[arg-type]
    assert three.shape == (1, 9, c, c)
    assert three[0, 3 + 1, half, half] == 1 and three[0, :, half, half].sum() == 1  # no agent channel: visited
    assert set(m.planner_info(env)) == {f"voxel_map_{k}" for k in ("cells", "thresholds", "origin_m", "cell_m")}  # type: ignore[arg-type]


def test_crop_equals_a_python_crop() -> None:
    """Random states, robots at the lowest and highest layers too (the crop reaches past the map in z)."""
    cfg = VoxelMapConfig.office(extent_xy_m=(9.8, 9.8), border_m=3.0, crop_xy=9, crop_z=5, **ONES)
    rng = np.random.default_rng(13)
    n = 5
    m = VoxelMap3D(cfg)
    m.allocate(n)
    rows = np.arange(n)
    m.clear(rows, np.zeros((n, 4)))
    poses = random_poses(rng, cfg, m.origin_m[0], n)
    poses[0, 3], poses[1, 3] = -0.3, 3.45  # the floor layer, the top layer
    for kind in ("visible", "visited", "obstacle", "target"):
        occ = random_occupancy(rng, cfg, n, 0.2)
        per_row = [centres(cfg, m.origin_m[i])[occ[i]] for i in rows]
        m.add_detections(kind, rows, np.stack(per_row))
    crop = m.crop_rows(rows, poses)
    nz, ny, nx = cfg.shape
    half, hz = cfg.crop_xy // 2, cfg.crop_z // 2
    for i in rows:
        bx, by, bz = voxel_of(cfg, m.origin_m[i], poses[i, [0, 1, 3]])
        code = np.zeros(cfg.shape, np.int64)  # precedence: later assignments win
        for state, c in (("visible", 1), ("visited", 2), ("obstacle", 3), ("target", 4)):
            code[m.has_state(state, i)] = c
        want = np.zeros_like(crop[i])
        for layer in range(cfg.crop_z):
            for r in range(cfg.crop_xy):
                for q in range(cfg.crop_xy):
                    iz, iy, ix = bz - hz + layer, by + half - r, bx - half + q
                    c = code[iz, iy, ix] if 0 <= iz < nz and 0 <= iy < ny and 0 <= ix < nx else 0
                    c = 5 if (layer, r, q) == (hz, half, half) else c
                    want[c * cfg.crop_z + layer, r, q] = 1
        assert np.array_equal(crop[i], want), i


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("overrides", "pattern"),
    [
        ({"cell_xy_m": 0.0}, r"VoxelMapConfig\.cell_xy_m must be in \(0, 10\]; got 0\.0"),
        ({"cell_z_m": -0.35}, r"VoxelMapConfig\.cell_z_m must be in \(0, 10\]; got -0\.35"),
        ({"threshold_visible": 0}, r"VoxelMapConfig\.threshold_visible must be an integer in \[1, 15\]; got 0"),
        ({"threshold_visited": 0}, r"VoxelMapConfig\.threshold_visited .* got 0"),
        ({"threshold_obstacle": -1}, r"VoxelMapConfig\.threshold_obstacle .* got -1"),
        ({"threshold_target": 0}, r"VoxelMapConfig\.threshold_target .* got 0"),
        ({"vision_range_m": 0.0}, r"VoxelMapConfig\.vision_range_m must be in \(0, 50\]; got 0\.0"),
        ({"vision_range_m": 51.0}, r"VoxelMapConfig\.vision_range_m must be in \(0, 50\]; got 51\.0"),
        ({"hfov_rad": 0.0}, r"VoxelMapConfig\.hfov_rad must be in \(0, 3\.14159\); got 0\.0"),
        ({"vfov_rad": math.pi}, r"VoxelMapConfig\.vfov_rad must be in \(0, 3\.14159\); got 3\.14"),
        ({"crop_xy": 32}, r"VoxelMapConfig\.crop_xy must be an odd integer in \[1, 255\]; got 32"),
        ({"crop_xy": -3}, r"VoxelMapConfig\.crop_xy must be an odd integer .* got -3"),
        ({"crop_z": 0}, r"VoxelMapConfig\.crop_z must be an odd integer in \[1, 63\]; got 0"),
        ({"crop_z": 2}, r"VoxelMapConfig\.crop_z .* got 2"),
        ({"crop_states": ("visible", "free")}, r"VoxelMapConfig\.crop_states must be distinct states"),
        ({"border_m": 2.0}, r"VoxelMapConfig\.border_m must be in \[3, 1000\]; got 2\.0"),
        ({"extent_xy_m": (20.0, 42.0)}, r"VoxelMapConfig\.extent_xy_m must be a pair .* >= 2 border_m .* 30\.7"),
        ({"z_range_m": (2.0, 1.0)}, r"VoxelMapConfig\.z_range_m must be a pair"),
        ({"extent_xy_m": (1000.0, 1000.0)}, r"VoxelMapConfig\.extent_xy_m .* voxels per robot; at most"),
        ({"camera_forward_m": -0.1}, r"VoxelMapConfig\.camera_forward_m must be in \[0, 5\]; got -0\.1"),
        ({"detect_grid": 0}, r"VoxelMapConfig\.detect_grid must be an integer in \[1, 512\]; got 0"),
        ({"obstacle_range_m": 0.0}, r"VoxelMapConfig\.obstacle_range_m must be in \(0, 100\]; got 0\.0"),
    ],
)
def test_bad_config_names_the_field_and_value(overrides: dict[str, Any], pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        VoxelMapConfig.office(**overrides)


def test_a_map_that_would_outgrow_its_extent_raises() -> None:
    m = VoxelMap3D(VoxelMapConfig.maze())  # 90 x 90 m, 15 m border
    with pytest.raises(ValueError, match=r"VoxelMapConfig\.extent_xy_m must hold the world \(70 x 60 m\).* got \(90"):
        m.allocate(2, (0.0, 0.0, 70.0, 60.0))
    m.allocate(2, (0.0, 0.0, 60.0, 60.0))
    pose = np.array([[30.0, 30.0, 0.0, 0.5], [59.0, 30.0, 0.0, 0.5]])
    m.clear(np.arange(2), pose)
    assert np.allclose(m.origin_m[:, :2], -15.0)
    m.integrate(np.arange(2), pose)  # inside the world: fine
    for bad in ((76.0, 30.0, 0.0, 0.5), (30.0, -0.5, 0.0, 0.5), (30.0, 30.0, 0.0, 2.5)):  # x, y, z
        pose[1] = bad
        with pytest.raises(ValueError, match=r"VoxelMapConfig\.extent_xy_m = \(90\.0, 90\.0\) is too small: robot 1"):
            m.integrate(np.arange(2), pose)
    with pytest.raises(ValueError, match=r"add_detections kind must be one of"):
        m.add_detections("free", np.arange(1), np.zeros((1, 1, 3)))
