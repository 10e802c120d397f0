"""The depth + semantic camera (navrl.sensors.camera) against a brute-force per-pixel 3D ray march."""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from navrl.core.parts import RobotState
from navrl.sensors.camera import (
    ISAAC_HFOV_DEG,
    NO_LABEL,
    CameraConfig,
    DepthCamera,
    PlanStack,
    SemanticClasses,
    SemanticView,
    plan_stack,
)

CELL = 0.05
CEILING = 3.0
CLASSES = SemanticClasses(num_classes=41, wall=1, floor=2, ceiling=22, door=8)


# ---------------------------------------------------------------------- scenes and a stand-in env
def random_plan(rng: np.random.Generator, ny: int = 140, nx: int = 160, boxes: int = 40) -> tuple[Any, Any]:
    """A walled plan with random boxes: some below flight height (tables), some above, some to the ceiling."""
    h = np.zeros((ny, nx), np.float32)
    lab = np.full((ny, nx), CLASSES.floor, np.uint8)
    for _ in range(boxes):
        w, d = rng.integers(1, 20, size=2)
        x, y = rng.integers(0, nx - w), rng.integers(0, ny - d)
        height = rng.choice([rng.uniform(0.1, 1.7), rng.uniform(0.1, 1.7), rng.uniform(1.7, 2.9), CEILING])
        h[y : y + d, x : x + w] = height
        lab[y : y + d, x : x + w] = rng.integers(3, 41)
    wall = rng.integers(2, 5)
    for s in (np.s_[:wall, :], np.s_[-wall:, :], np.s_[:, :wall], np.s_[:, -wall:]):
        h[s], lab[s] = CEILING, CLASSES.wall
    if rng.random() < 0.5:  # a doorway in the wall: the camera sees out of the plan (outside = wall)
        x = rng.integers(5, nx - 30)
        h[:wall, x : x + 20], lab[:wall, x : x + 20] = 0.0, CLASSES.floor
    return h, lab


def make_env(plans: list[tuple[Any, Any]], poses: np.ndarray, z: float = 1.8) -> SimpleNamespace:
    heights = np.stack([p[0] for p in plans]).astype(np.float32)
    labels = np.stack([p[1] for p in plans]).astype(np.uint8)
    n = len(poses)
    state = RobotState.zeros(n)
    state.pose[:] = poses
    state.z[:] = z
    stack = PlanStack(heights, labels, 0.0, 0.0, CELL, CEILING)
    return SimpleNamespace(
        num_envs=n, state=state, world=np.arange(n) % len(plans), worlds=SimpleNamespace(stack=stack)
    )


def free_poses(rng: np.random.Generator, plan: tuple[Any, Any], n: int, z: float = 1.8) -> np.ndarray:
    """Poses in cells lower than the camera (some above furniture, so rays hit top faces)."""
    h = plan[0]
    out: list[tuple[float, float, float]] = []
    while len(out) < n:
        x, y = rng.uniform(0.3, h.shape[1] * CELL - 0.3), rng.uniform(0.3, h.shape[0] * CELL - 0.3)
        if h[int(y / CELL), int(x / CELL)] < z - 0.1:
            out.append((x, y, rng.uniform(-math.pi, math.pi)))
    return np.array(out)


def ray_march(
    heights: np.ndarray,
    labels: np.ndarray,
    pose: np.ndarray,
    z: float,
    c: CameraConfig,
    step: float = 0.002,
    claimed: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-pixel 3D ray march at ``step`` [m]: the first sample inside a box, below the floor or above the
    ceiling, bisected to the event within that step; depth = distance along the optical axis. Written
    from the pinhole model, not from the kernel.

    A ray that clips a box corner by less than ``step`` slips through the march; where ``claimed``
    depths (the kernel's) are nearer than the march's, the ray is marched again at 1 um within one
    cell of the claim, and the claim stands only if that finds the box.
    """
    f = 0.5 * c.width / math.tan(math.radians(c.hfov_deg) / 2)
    jj, ii = np.meshgrid(np.arange(c.width), np.arange(c.height))
    left = (c.width / 2 - (jj + 0.5)) / f
    up = (c.height / 2 - (ii + 0.5)) / f
    cy, sy = math.cos(pose[2]), math.sin(pose[2])
    d = np.stack([cy - sy * left, sy + cy * left, up], axis=-1).reshape(-1, 3)  # per metre of depth
    length = np.linalg.norm(d, axis=1)
    u = d / length[:, None]
    depth = np.full(len(d), c.max_range_m, np.float32)
    label = np.full(len(d), NO_LABEL, np.uint8)
    open_ = np.ones(len(d), bool)
    ny, nx = heights.shape
    origin = np.array([pose[0], pose[1], z])

    def probe(e: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Whether the points at distances ``e`` along ``u`` are in something, and that thing's class."""
        p = origin + e[:, None] * u
        ix, iy = np.floor(p[:, 0] / CELL).astype(int), np.floor(p[:, 1] / CELL).astype(int)
        inside = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        h = np.full(len(p), np.inf)  # outside the plan: a wall
        lab = np.full(len(p), CLASSES.wall)
        h[inside] = heights[iy[inside], ix[inside]]
        lab[inside] = labels[iy[inside], ix[inside]]
        in_box = p[:, 2] < h
        lab = np.where(in_box, lab, np.where(p[:, 2] <= 0.0, CLASSES.floor, CLASSES.ceiling))
        return in_box | (p[:, 2] <= 0.0) | (p[:, 2] >= CEILING), lab

    for e in np.arange(0.0, c.max_range_m * length.max() + step, step):
        idx = np.flatnonzero(open_)
        hit, _ = probe(np.full(len(idx), e), u[idx])
        idx = idx[hit]
        if idx.size == 0:
            continue
        lo, hi = np.full(len(idx), max(e - step, 0.0)), np.full(len(idx), e)
        for _ in range(30):  # bisect the step to the event, so the floor and a box base are told apart
            mid = 0.5 * (lo + hi)
            inside, _ = probe(mid, u[idx])
            hi, lo = np.where(inside, mid, hi), np.where(inside, lo, mid)
        _, lab = probe(hi, u[idx])
        dd = hi / length[idx]
        near = dd < c.max_range_m
        depth[idx[near]] = dd[near]
        label[idx[near]] = lab[near]
        open_[idx] = False
        if not open_.any():
            break
    if claimed is not None:  # re-march at 1 um around earlier hits claimed by the kernel (corner clips)
        for p in np.flatnonzero(claimed.ravel() < depth - CELL):
            e0 = max(float(claimed.ravel()[p]) - CELL, 0.0) * length[p]
            es = e0 + np.arange(0.0, 2 * CELL * length[p], 1e-6)
            inside, lab = probe(es, np.broadcast_to(u[p], (len(es), 3)))
            if inside.any():
                depth[p], label[p] = es[np.argmax(inside)] / length[p], lab[np.argmax(inside)]
    return depth.reshape(c.height, c.width), label.reshape(c.height, c.width)


# ---------------------------------------------------------------------- tests
@pytest.mark.parametrize(("hfov", "height", "width"), [(ISAAC_HFOV_DEG, 24, 32), (90.0, 23, 31)])
def test_matches_brute_force_ray_march(hfov: float, height: int, width: int) -> None:
    rng = np.random.default_rng(int(hfov))
    c = CameraConfig(height=height, width=width, hfov_deg=hfov)
    plans = [random_plan(rng) for _ in range(3)]
    poses = np.concatenate([free_poses(rng, p, 3) for p in plans])
    env = make_env([plans[k // 3] for k in range(len(poses))], poses)
    cam = DepthCamera(c, CLASSES)
    cam.bind(env)  # type: ignore[arg-type]
    cam.update(env)  # type: ignore[arg-type]
    close = same_label = total = 0
    for k, pose in enumerate(poses):
        depth, label = ray_march(*plans[k // 3], pose, 1.8, c, claimed=cam.depth[k])
        ok = np.abs(cam.depth[k] - depth) <= CELL
        close += int(ok.sum())
        same_label += int((cam.labels[k] == label)[ok].sum())
        total += depth.size
    assert close >= 0.999 * total, f"{total - close} of {total} pixels off by more than one cell"
    assert same_label == close


def floorplan_env(n: int = 4) -> SimpleNamespace:
    """``n`` robots at free poses in scenes A (rows 0, 1, ...) and D of navrl's floor-plan worlds."""
    from navrl.worlds.sources import FloorPlanWorlds

    worlds = FloorPlanWorlds(("A", "D"))
    env = SimpleNamespace(num_envs=n, state=RobotState.zeros(n), world=np.arange(n) % 2, worlds=worlds)
    worlds.bind(env)  # type: ignore[arg-type]
    rng = np.random.default_rng(1)
    for i in range(n):
        while True:
            x, y = rng.uniform(0, worlds.bounds_m[2]), rng.uniform(0, worlds.bounds_m[3])
            if worlds.free(env.world[i : i + 1], np.array([x]), np.array([y]))[0]:
                break
        env.state.pose[i] = x, y, rng.uniform(-math.pi, math.pi)
    env.state.z[:] = 1.8
    return env


def floorplan_classes() -> SemanticClasses:
    from navrl.worlds.floorplan import CEILING, DOOR, FLOOR, SEMANTIC_CLASSES, WALL

    return SemanticClasses(len(SEMANTIC_CLASSES), WALL, FLOOR, CEILING, DOOR)


def test_renders_the_floor_plan_worlds() -> None:
    """The camera on ``FloorPlanWorlds.stack`` (the world layer's contract) agrees with the ray march."""
    env = floorplan_env()
    c = CameraConfig(height=24, width=32)
    cam = DepthCamera(c, floorplan_classes())
    cam.bind(env)  # type: ignore[arg-type]
    cam.update(env)  # type: ignore[arg-type]
    stack = env.worlds.stack
    assert cam.classes.floor == CLASSES.floor and cam.classes.ceiling == CLASSES.ceiling  # the test scenes' classes
    for k in range(env.num_envs):
        w = env.world[k]
        depth, label = ray_march(stack.heights[w], stack.labels[w], env.state.pose[k], 1.8, c, claimed=cam.depth[k])
        ok = np.abs(cam.depth[k] - depth) <= CELL
        assert ok.mean() >= 0.999 and (cam.labels[k] == label)[ok].all()


def test_strides_over_open_floor_change_no_pixel() -> None:
    """Rendering with ``FloorPlanWorlds.open_floor`` (strides over bare floor) gives the images that visiting
    every cell gives, bit for bit, at 256 free poses in the named scenes and generated plans of both families."""
    from navrl.worlds.floorplan_scenes import FloorPlanConfig
    from navrl.worlds.sources import FloorPlanWorlds

    n = 256
    worlds = FloorPlanWorlds(("A", "B", "C", "D"), FloorPlanConfig(family="mixed"), 12, pool_size=12)
    env = SimpleNamespace(num_envs=n, state=RobotState.zeros(n), world=np.zeros(n, np.int64), worlds=worlds)
    worlds.bind(env)  # type: ignore[arg-type]
    rng = np.random.default_rng(7)
    for i in range(n):
        env.world[i] = worlds._slot_for(i % 16, set())
        while True:
            x, y = rng.uniform(0, worlds.bounds_m[2]), rng.uniform(0, worlds.bounds_m[3])
            if worlds.free(env.world[i : i + 1], np.array([x]), np.array([y]))[0]:
                break
        env.state.pose[i] = x, y, rng.uniform(-math.pi, math.pi)
    env.state.z[:] = 1.8
    assert (worlds.open_floor[env.world] >= 4).mean() > 0.1  # there is open floor to stride over (padding is wall)
    cam = DepthCamera(CameraConfig(), floorplan_classes())
    cam.bind(env)  # type: ignore[arg-type]
    cam.update(env)  # type: ignore[arg-type]
    strided = cam.depth.copy(), cam.labels.copy()
    env.worlds = SimpleNamespace(stack=worlds.stack)  # a world source without open_floor: every cell is visited
    cam.update(env)  # type: ignore[arg-type]
    np.testing.assert_array_equal(cam.depth, strided[0])
    np.testing.assert_array_equal(cam.labels, strided[1])


def test_wall_at_distance_reads_that_depth_on_every_pixel() -> None:
    for hfov, distances in ((ISAAC_HFOV_DEG, (0.5, 1.23, 2.5, 3.7)), (90.0, (0.4, 1.0, 1.45))):
        c = CameraConfig(hfov_deg=hfov)
        for d in distances:
            h = np.zeros((200, 200), np.float32)
            lab = np.full((200, 200), CLASSES.floor, np.uint8)
            h[:, 140:], lab[:, 140:] = CEILING, CLASSES.wall  # a wall from x = 7 m, faced by a drone d before it
            env = make_env([(h, lab)], np.array([[7.0 - d, 5.013, 0.0]]))
            cam = DepthCamera(c, CLASSES)
            cam.bind(env)  # type: ignore[arg-type]
            cam.update(env)  # type: ignore[arg-type]
            np.testing.assert_allclose(cam.depth[0], d, atol=1e-5)
            assert (cam.labels[0] == CLASSES.wall).all()
            assert cam.valid.all()


def test_table_top_seen_from_above_between_cell_edges() -> None:
    """Rays descending onto a 1 m table top hit it where z = 1 m, inside cells (not at cell entry)."""
    c = CameraConfig(hfov_deg=90.0)
    h = np.zeros((200, 300), np.float32)
    lab = np.full((200, 300), CLASSES.floor, np.uint8)
    h[:, 140:200], lab[:, 140:200] = 1.0, 7  # a table from x = 7 m to 10 m, 1 m high
    env = make_env([(h, lab)], np.array([[6.0, 5.0, 0.0]]))
    cam = DepthCamera(c, CLASSES)
    cam.bind(env)  # type: ignore[arg-type]
    cam.update(env)  # type: ignore[arg-type]
    t = c.row_tangents()
    top = np.flatnonzero(t <= -0.2)  # these rows meet z = 1 m within 4 m of depth, beyond the edge x = 7 m
    expected = -0.8 / t[top]  # depth where 1.8 + t * depth = 1.0
    np.testing.assert_allclose(cam.depth[0, top], np.broadcast_to(expected[:, None], (len(top), c.width)), rtol=1e-5)
    assert (cam.labels[0, top] == 7).all()


def test_open_space_reads_max_range_and_floor_ceiling() -> None:
    c = CameraConfig(hfov_deg=90.0)  # vertical FOV 73.7 deg: top rows see the ceiling, bottom rows the floor
    h = np.zeros((400, 400), np.float32)
    lab = np.full((400, 400), CLASSES.floor, np.uint8)
    env = make_env([(h, lab)], np.array([[10.0, 10.0, 0.3]]))
    cam = DepthCamera(c, CLASSES)
    cam.bind(env)  # type: ignore[arg-type]
    cam.update(env)  # type: ignore[arg-type]
    t = c.row_tangents()
    bottom, top = cam.depth[0, -1], cam.depth[0, 0]
    np.testing.assert_allclose(bottom, 1.8 / -t[-1], rtol=1e-5)  # floor at depth z / |t|
    np.testing.assert_allclose(top, 1.2 / t[0], rtol=1e-5)  # ceiling at (3 - z) / t
    assert (cam.labels[0, -1] == CLASSES.floor).all() and (cam.labels[0, 0] == CLASSES.ceiling).all()
    middle = c.height // 2
    assert (cam.depth[0, middle] == c.max_range_m).all() and (cam.labels[0, middle] == NO_LABEL).all()
    assert not cam.valid[0, middle].any()


def test_label_range_resolves_labels_beyond_the_depth_range() -> None:
    h = np.zeros((200, 200), np.float32)
    lab = np.full((200, 200), CLASSES.floor, np.uint8)
    h[:, 180:], lab[:, 180:] = CEILING, CLASSES.wall  # a wall 6 m ahead
    env = make_env([(h, lab)], np.array([[3.0, 5.0, 0.0]]))
    near, far = DepthCamera(CameraConfig(), CLASSES), DepthCamera(CameraConfig(label_range_m=8.0), CLASSES)
    for cam in (near, far):
        cam.bind(env)  # type: ignore[arg-type]
        cam.update(env)  # type: ignore[arg-type]
    row = CameraConfig().height // 2
    assert (near.labels[0, row] == NO_LABEL).all() and (far.labels[0, row] == CLASSES.wall).all()
    np.testing.assert_array_equal(near.depth, far.depth)


def test_reset_renders_only_its_rows_and_read_shapes() -> None:
    rng = np.random.default_rng(3)
    plan = random_plan(rng)
    poses = free_poses(rng, plan, 4)
    env = make_env([plan], poses)
    cam = DepthCamera(CameraConfig(), CLASSES)
    cam.bind(env)  # type: ignore[arg-type]
    cam.reset(env, np.array([1, 3]))  # type: ignore[arg-type]
    assert (cam.depth[[0, 2]] == 4.0).all() and (cam.depth[[1, 3]] < 4.0).any()
    full = cam.depth.copy()
    cam.update(env)  # type: ignore[arg-type]
    np.testing.assert_array_equal(cam.depth[[1, 3]], full[[1, 3]])  # serial and parallel builds agree
    obs = cam.read(env, np.array([2]))  # type: ignore[arg-type]
    assert obs.shape == (1, 1, 48, 64) and obs.dtype == np.float32
    assert cam.space(env).contains(obs[0])  # type: ignore[arg-type]
    np.testing.assert_array_equal(cam.pose[:, :3], poses)


@pytest.mark.parametrize("semantics", ["full", "filtered"])
def test_semantic_view_is_one_hot(semantics: str) -> None:
    rng = np.random.default_rng(5)
    plan = random_plan(rng)
    env = make_env([plan], free_poses(rng, plan, 3))
    cam = DepthCamera(CameraConfig(hfov_deg=90.0), CLASSES)
    view = SemanticView(cam, semantics)
    cam.bind(env)  # type: ignore[arg-type]
    cam.update(env)  # type: ignore[arg-type]
    obs = view.read(env, None)  # type: ignore[arg-type]
    k = 41 if semantics == "full" else 4
    assert obs.shape == (3, k, 48, 64) and view.space(env).contains(obs[0])  # type: ignore[arg-type]
    classes = view.channels
    for c, cls in enumerate(classes):
        np.testing.assert_array_equal(obs[:, c], cam.labels == cls)
    kept = np.isin(cam.labels, classes)
    np.testing.assert_array_equal(obs.sum(axis=1), kept)  # other classes and NO_LABEL: all-zero
    if semantics == "filtered":
        assert list(classes) == [CLASSES.wall, CLASSES.floor, CLASSES.ceiling, CLASSES.door]


def test_plan_stack_reads_the_floor_plan_names() -> None:
    stack = SimpleNamespace(
        heights=np.zeros((1, 2, 2), np.float32),
        labels=np.zeros((1, 2, 2), np.uint8),
        origin_m=(1.0, -2.0),
        cell_m=0.05,
        ceiling_m=3.0,
    )
    s = plan_stack(stack)
    assert (s.x0, s.y0, s.cell_m, s.ceiling_m) == (1.0, -2.0, 0.05, 3.0)
    assert plan_stack(s) is s


def test_intrinsics() -> None:
    c = CameraConfig()
    assert c.hfov_deg == pytest.approx(47.2, abs=0.05) and c.vfov_deg == pytest.approx(36.3, abs=0.1)
    k = c.intrinsics
    assert k[0, 0] == k[1, 1] == pytest.approx(32 / math.tan(math.radians(c.hfov_deg) / 2))
    # column tangents project back to the pixel centres through K
    u = k[0, 2] - k[0, 0] * c.column_tangents()
    np.testing.assert_allclose(u, np.arange(64) + 0.5)
    assert CameraConfig(hfov_deg=90.0).focal_px == pytest.approx(32.0)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"height": 0}, r"CameraConfig\.height must be an integer in \[1, 512\]; got 0"),
        ({"width": 513}, r"CameraConfig\.width must be an integer in \[1, 512\]; got 513"),
        ({"width": 64.0}, r"CameraConfig\.width must be an integer"),
        ({"hfov_deg": 0.0}, r"CameraConfig\.hfov_deg must be in \[1, 170\]; got 0\.0"),
        ({"hfov_deg": 171.0}, r"CameraConfig\.hfov_deg must be in \[1, 170\]; got 171\.0"),
        ({"max_range_m": 0.0}, r"CameraConfig\.max_range_m must be in \(0, 100\]; got 0\.0"),
        ({"max_range_m": -1.0}, r"CameraConfig\.max_range_m"),
        ({"label_range_m": 3.0}, r"CameraConfig\.label_range_m must be in \[4, 1000\]; got 3\.0"),
    ],
)
def test_bad_config_names_the_field(kwargs: dict[str, Any], pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        CameraConfig(**kwargs)


def test_bad_classes_and_semantics() -> None:
    with pytest.raises(ValueError, match=r"SemanticClasses\.door must be a class index in \[0, 40\]; got 41"):
        SemanticClasses(41, 1, 2, 22, 41)
    with pytest.raises(ValueError, match=r"SemanticClasses\.num_classes"):
        SemanticClasses(300, 1, 2, 3, 4)
    with pytest.raises(ValueError, match="distinct"):
        SemanticClasses(41, 1, 1, 22, 8)
    with pytest.raises(ValueError, match=r"SemanticView\.semantics must be one of 'full', 'filtered'; got 'rgb'"):
        SemanticView(DepthCamera(CameraConfig(), CLASSES), "rgb")
