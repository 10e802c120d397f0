"""The 2D traversability map (navrl.mapping.occupancy2d) and its crop sensor (navrl.sensors.map_view)."""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from navrl.core.composed import ComposedEnv, Map, Recipe, Robot, Spawner, WorldSource
from navrl.core.terms import RewardTerm, TerminationTerm
from navrl.mapping import OccupancyGrid2D, OccupancyGrid2DConfig
from navrl.mapping.occupancy2d import HOVERED, OBSTACLE, SURFACE_DEPTH_M, TRAVERSABLE, UNKNOWN
from navrl.sensors.camera import CameraConfig, DepthCamera, PlanStack, SemanticView
from navrl.sensors.map_view import MapCropSensor
from test_camera import CELL, CLASSES, floorplan_classes, floorplan_env, free_poses, make_env, random_plan

RANK = np.array([0, 2, 3, 1])  # order of the cell values: unknown < hovered < traversable < obstacle


# ---------------------------------------------------------------------- a naive reference
def ray_cells(px: float, py: float, dx: float, dy: float, reach: float) -> list[tuple[int, int]]:
    """Cells [ix, iy] a ray from (px, py) [cells] along the unit (dx, dy) enters within ``reach`` [cells], in
    order: every crossing of a grid line sorted, each cell named by the midpoint of its piece."""
    ts = [0.0]
    for p, d in ((px, dx), (py, dy)):
        if d != 0.0:
            first = math.floor(p) + 1 if d > 0 else math.ceil(p) - 1 if p == math.floor(p) else math.floor(p)
            k = first
            while (t := (k - p) / d) <= reach:
                ts.append(t)
                k += 1 if d > 0 else -1
    ts = [*sorted(set(ts)), math.inf]
    out = []
    for a, b in itertools.pairwise(ts):
        m = a + min(b - a, 1e-3) / 2 if b == math.inf else (a + b) / 2
        out.append((math.floor(px + m * dx), math.floor(py + m * dy)))
    return out


def reference_update(
    grid: np.ndarray, depth: np.ndarray, pose: np.ndarray, c: CameraConfig, cell: float, tol: float
) -> np.ndarray:
    """One view into a copy of ``grid``, point by point and ray by ray in Python (the map's module docstring)."""
    g = grid.copy()
    ny, nx = g.shape
    x, y, yaw, z = pose
    f = 0.5 * c.width / math.tan(math.radians(c.hfov_deg) / 2)

    def mark(ix: int, iy: int, value: int) -> None:
        if 0 <= ix < nx and 0 <= iy < ny and RANK[value] > RANK[g[iy, ix]]:
            g[iy, ix] = value

    for i in range(c.height):
        for j in range(c.width):
            d = float(depth[i, j])
            if d >= c.max_range_m:
                continue
            left, up = (c.width / 2 - j - 0.5) / f, (c.height / 2 - i - 0.5) / f
            db = d + SURFACE_DEPTH_M  # binned just inside the surface
            p = (x + db * (math.cos(yaw) - math.sin(yaw) * left), y + db * (math.sin(yaw) + math.cos(yaw) * left))
            pz = z + d * up
            if pz - z <= tol:
                mark(math.floor(p[0] / cell), math.floor(p[1] / cell), OBSTACLE if pz - z >= -tol else TRAVERSABLE)
    px, py = x / cell, y / cell
    for j in range(c.width):
        left = (c.width / 2 - j - 0.5) / f
        n = math.hypot(1.0, left)
        dx, dy = (math.cos(yaw) - math.sin(yaw) * left) / n, (math.sin(yaw) + math.cos(yaw) * left) / n
        for k, (ix, iy) in enumerate(ray_cells(px, py, dx, dy, c.max_range_m / cell)):
            if not (0 <= ix < nx and 0 <= iy < ny) or (k > 0 and g[iy, ix] == OBSTACLE):
                break
            mark(ix, iy, HOVERED)
    return g


# ---------------------------------------------------------------------- a stand-in env
def map_env(
    plans: list[tuple[Any, Any]],
    poses: np.ndarray,
    config: OccupancyGrid2DConfig,
    camera: CameraConfig,
    truth: Any = None,
) -> tuple[SimpleNamespace, DepthCamera, OccupancyGrid2D]:
    env = make_env(plans, poses)
    ny, nx = plans[0][0].shape
    env.worlds.bounds_m = (0.0, 0.0, nx * CELL, ny * CELL)
    if truth is not None:
        env.worlds.reachable = truth
    cam = DepthCamera(camera, CLASSES)
    grid = OccupancyGrid2D(config, cam)
    env.maps = {"map": grid}
    for part in (cam, grid):
        part.bind(env)  # type: ignore[arg-type]
    rows = np.arange(len(poses))
    cam.reset(env, rows)  # type: ignore[arg-type]
    grid.reset(env, rows)  # type: ignore[arg-type]
    return env, cam, grid


def walk(env: SimpleNamespace, rng: np.random.Generator, plans: list[tuple[Any, Any]]) -> None:
    """Move every robot by up to 0.3 m and 0.5 rad, staying over cells lower than the camera."""
    for k, pose in enumerate(env.state.pose):
        h = plans[env.world[k]][0]
        for _ in range(20):
            step = rng.uniform(0.0, 0.3)
            yaw = pose[2] + rng.uniform(-0.5, 0.5)
            x, y = pose[0] + step * math.cos(yaw), pose[1] + step * math.sin(yaw)
            iy, ix = int(y / CELL), int(x / CELL)
            if 0 <= iy < h.shape[0] and 0 <= ix < h.shape[1] and h[iy, ix] < 1.7:
                pose[:] = x, y, yaw
                break


# ---------------------------------------------------------------------- tests
@pytest.mark.parametrize("hfov", [47.0, 90.0])
def test_matches_naive_reference_over_a_random_walk(hfov: float) -> None:
    rng = np.random.default_rng(int(hfov))
    camera = CameraConfig(height=24, width=32, hfov_deg=hfov)
    config = OccupancyGrid2DConfig()
    plans = [random_plan(rng, ny=160, nx=200) for _ in range(2)]
    poses = np.concatenate([free_poses(rng, p, 2) for p in plans])
    env, cam, grid = map_env([plans[k // 2] for k in range(4)], poses, config, camera)
    env.world[:] = [0, 0, 1, 1]
    ref = [
        reference_update(np.zeros(grid.shape, np.uint8), cam.depth[k], cam.pose[k], camera, 0.4, 0.2) for k in range(4)
    ]
    for t in range(8):
        for k in range(4):
            np.testing.assert_array_equal(grid.grid[k], ref[k], err_msg=f"robot {k}, step {t}")
        np.testing.assert_allclose(grid.known(env), [0.16 * (r != UNKNOWN).sum() for r in ref])  # type: ignore[arg-type]
        walk(env, rng, [plans[0], plans[1]])
        cam.update(env)  # type: ignore[arg-type]
        grid.update(env)  # type: ignore[arg-type]
        ref = [reference_update(ref[k], cam.depth[k], cam.pose[k], camera, 0.4, 0.2) for k in range(4)]
    assert {OBSTACLE, TRAVERSABLE, HOVERED} <= set(np.unique(grid.grid).tolist())


def test_cells_only_move_up_and_obstacles_never_revert() -> None:
    rng = np.random.default_rng(7)
    plans = [random_plan(rng, ny=160, nx=200)]
    poses = free_poses(rng, plans[0], 16)
    env, cam, grid = map_env(plans, poses, OccupancyGrid2DConfig(), CameraConfig(hfov_deg=90.0))
    env.world[:] = 0
    before = grid.grid.copy()
    for _ in range(30):
        walk(env, rng, plans)
        cam.update(env)  # type: ignore[arg-type]
        grid.update(env)  # type: ignore[arg-type]
        assert (grid.grid[before == OBSTACLE] == OBSTACLE).all()
        assert (RANK[grid.grid] >= RANK[before]).all()
        before = grid.grid.copy()
    assert (before == OBSTACLE).sum() > 0


def open_scene(n: int = 1) -> tuple[Any, Any]:
    """A 20 m x 20 m plan with nothing in it: from 1.8 m the default camera sees no floor within 4 m."""
    return np.zeros((400, 400), np.float32), np.full((400, 400), CLASSES.floor, np.uint8)


def test_rays_stop_at_a_known_obstacle() -> None:
    plan = open_scene()
    env, cam, grid = map_env([plan], np.array([[10.2, 10.2, 0.4]]), OccupancyGrid2DConfig(), CameraConfig())
    assert (cam.labels[0][cam.valid[0]] == CLASSES.ceiling).all()  # only the ceiling in range: a hovered wedge
    wedge = grid.grid[0] == HOVERED
    assert (grid.grid[0][~wedge] == UNKNOWN).all() and wedge.sum() > 20
    centre = (np.arange(50) + 0.5) * 0.4
    dist = np.hypot(centre[None, :] - 10.2, centre[:, None] - 10.2)
    assert dist[wedge].max() <= 4.0 + 0.4 * math.sqrt(2)
    # a ring of obstacle cells 2 m away, known before the next view: no ray passes it
    grid.reset(env, np.array([0]))  # type: ignore[arg-type]
    grid.grid[0] = np.where(grid.grid[0] == HOVERED, UNKNOWN, grid.grid[0])
    ring = np.abs(dist - 2.0) < 0.4
    grid.grid[0][ring] = OBSTACLE
    grid.update(env)  # type: ignore[arg-type]
    assert (grid.grid[0][dist > 2.4] == UNKNOWN).all()
    assert (grid.grid[0][dist < 1.4] == HOVERED).sum() > 5


def test_a_wall_is_obstacle_and_nothing_behind_it_is_known() -> None:
    h, lab = open_scene()
    h[:, 240:], lab[:, 240:] = 3.0, CLASSES.wall  # a wall from x = 12 m
    _, _, grid = map_env([(h, lab)], np.array([[10.3, 10.1, 0.0]]), OccupancyGrid2DConfig(), CameraConfig())
    g = grid.grid[0]
    assert (g[:, 30] == OBSTACLE).sum() >= 3  # the wall's first column of cells, x in [12, 12.4)
    assert (g[:, 31:] == UNKNOWN).all()
    assert (g[:, 25:30] == HOVERED).any() and not (g[:, 25:30] == OBSTACLE).any()


def test_known_and_coverage_count_cells() -> None:
    plan = open_scene()
    truth = np.zeros((50, 50), bool)
    truth[20:30, 20:35] = True  # 150 reachable cells
    env, _, grid = map_env(
        [plan], np.array([[10.2, 10.2, 0.0], [3.0, 3.0, 1.0]]), OccupancyGrid2DConfig(), CameraConfig(), lambda i: truth
    )
    g = grid.grid
    np.testing.assert_allclose(grid.known(env), 0.16 * (g != UNKNOWN).sum(axis=(1, 2)))  # type: ignore[arg-type]
    expected = ((g != UNKNOWN) & truth).sum(axis=(1, 2)) / 150
    np.testing.assert_allclose(grid.coverage(env), expected)  # type: ignore[arg-type]
    assert grid.coverage(env)[0] > 0 and grid.coverage(env)[1] == 0  # type: ignore[arg-type,index]
    grid.reset(env, np.array([0]))  # type: ignore[arg-type]  # reset rebuilds the counts from the first view
    np.testing.assert_allclose(grid.coverage(env), expected)  # type: ignore[arg-type]
    del env.worlds.reachable
    grid.bind(env)  # type: ignore[arg-type]
    assert grid.coverage(env) is None  # type: ignore[arg-type]


def test_coverage_on_the_floor_plan_worlds() -> None:
    """After a turn on the spot, coverage is the known share of ``FloorPlanWorlds.reachable`` (its ground truth)."""
    env = floorplan_env()
    cam = DepthCamera(CameraConfig(), floorplan_classes())
    grid = OccupancyGrid2D(OccupancyGrid2DConfig(), cam)
    env.maps = {"map": grid}
    for part in (cam, grid):
        part.bind(env)  # type: ignore[arg-type]
    cam.reset(env, np.arange(4))  # type: ignore[arg-type]
    grid.reset(env, np.arange(4))  # type: ignore[arg-type]
    for _ in range(8):
        env.state.pose[:, 2] += math.pi / 4
        cam.update(env)  # type: ignore[arg-type]
        grid.update(env)  # type: ignore[arg-type]
    coverage: Any = grid.coverage(env)  # type: ignore[arg-type]
    for k in range(4):
        truth = env.worlds.reachable(k)
        assert truth.shape == grid.shape
        assert coverage[k] == pytest.approx(((grid.grid[k] != UNKNOWN) & truth).sum() / truth.sum())
        assert 0.01 < coverage[k] < 1.0


# ---------------------------------------------------------------------- the crop
MAP = np.array([[1, 1, 0, 0], [0, 1, 3, 2], [2, 2, 2, 2]], np.uint8)  # grid[iy, ix], 0.4 m cells
U, T, O, D = 0, 1, 2, 3  # crop channels
NORTH_UP = np.array(  # the drone in cell (1, 1); row 0 north, column 0 west; outside the map unknown
    [
        [U, U, U, U, U],
        [U, O, O, O, O],
        [U, U, D, T, O],
        [U, T, T, U, U],
        [U, U, U, U, U],
    ]
)


def crop_of(yaw: float, north_up: bool = False, size: int = 5) -> np.ndarray:
    env = SimpleNamespace(num_envs=1, state=SimpleNamespace(pose=np.array([[0.6, 0.6, yaw]])))
    grid = OccupancyGrid2D(
        OccupancyGrid2DConfig(crop_size=size, north_up=north_up), DepthCamera(CameraConfig(), CLASSES)
    )
    grid.grid, grid.origin_m, grid._all = MAP[None].copy(), (0.0, 0.0), np.arange(1)
    out = grid.crop(env, None)  # type: ignore[arg-type]
    assert out.shape == (1, 4, size, size) and (out.sum(axis=1) == 1).all()  # one-hot
    return np.argmax(out[0], axis=0)


def test_crop_equals_the_hand_made_expectation() -> None:
    np.testing.assert_array_equal(crop_of(0.3, north_up=True), NORTH_UP)
    np.testing.assert_array_equal(crop_of(math.pi / 2), NORTH_UP)  # heading north: heading-up is north-up
    np.testing.assert_array_equal(crop_of(0.0), np.rot90(NORTH_UP, 1))  # heading east: east is up
    np.testing.assert_array_equal(crop_of(math.pi), np.rot90(NORTH_UP, -1))  # heading west: west is up
    np.testing.assert_array_equal(crop_of(-math.pi / 2), np.rot90(NORTH_UP, 2))
    for yaw in (0.0, 0.4, 2.0):  # turning the drone by 90 deg turns the crop by 90 deg the other way
        np.testing.assert_array_equal(crop_of(yaw + math.pi / 2), np.rot90(crop_of(yaw), -1))
    np.testing.assert_array_equal(crop_of(0.0, size=1), [[D]])


def test_map_crop_sensor_reads_the_named_map() -> None:
    rng = np.random.default_rng(2)
    plan = random_plan(rng, ny=160, nx=200)
    env, _, grid = map_env([plan], free_poses(rng, plan, 3), OccupancyGrid2DConfig(crop_size=41), CameraConfig())
    sensor = MapCropSensor("map")
    space = sensor.space(env)  # type: ignore[arg-type]
    assert space.shape == (4, 41, 41) and space.dtype == np.uint8 and sensor.key == "map"
    obs = sensor.read(env, np.array([2, 0]))  # type: ignore[arg-type]
    np.testing.assert_array_equal(obs, grid.crop(env, np.array([2, 0])))  # type: ignore[arg-type]
    assert all(space.contains(o) for o in obs)
    with pytest.raises(ValueError, match=r"MapCropSensor\.map_name 'voxels' names no map of the env; it has \['map'\]"):
        MapCropSensor("voxels").space(env)  # type: ignore[arg-type]
    env.maps["bare"] = type("BareMap", (Map,), {})()
    with pytest.raises(NotImplementedError, match="BareMap has no crop"):
        MapCropSensor("bare").space(env)  # type: ignore[arg-type]


# ---------------------------------------------------------------------- through the core loop
class PlanWorlds(WorldSource):
    """One synthetic plan for every row, with a stack and a ground truth (as the floor-plan worlds give)."""

    def __init__(self, plan: tuple[Any, Any], truth: np.ndarray) -> None:
        self.stack = PlanStack(plan[0][None], plan[1][None], 0.0, 0.0, CELL, 3.0)
        self.bounds_m = (0.0, 0.0, plan[0].shape[1] * CELL, plan[0].shape[0] * CELL)
        self.truth = truth

    def acquire(self, env: ComposedEnv, rows: np.ndarray, opts: Any) -> None:
        env.world[rows] = 0

    def world_id(self, env: ComposedEnv, row: int) -> int:
        return 0

    def reachable(self, row: int) -> np.ndarray:
        return self.truth


class Hover(Robot):
    """Forward 0.3 m or turn 0.5 rad either way, at 1.8 m."""

    config, radius_m, action_space = None, 0.3, gym.spaces.Discrete(3)

    def place(self, env: ComposedEnv, rows: np.ndarray) -> None:
        env.state.z[rows] = 1.8

    def step(self, env: ComposedEnv, actions: np.ndarray) -> np.ndarray:
        pose = env.state.pose
        pose[:, 2] += np.where(actions == 1, 0.5, np.where(actions == 2, -0.5, 0.0))
        fwd = np.where(actions == 0, 0.3, 0.0)
        pose[:, 0] = np.clip(pose[:, 0] + fwd * np.cos(pose[:, 2]), 0.5, 9.5)
        pose[:, 1] = np.clip(pose[:, 1] + fwd * np.sin(pose[:, 2]), 0.5, 7.5)
        return np.ones(len(pose), bool)


class FixedStart(Spawner):
    def place(self, env: ComposedEnv, rows: np.ndarray, opts: Any) -> None:
        env.state.pose[rows] = opts["start"][rows] if "start" in opts else (5.0, 4.0, 0.0)


def test_camera_map_and_crop_in_a_composed_env() -> None:
    h, lab = random_plan(np.random.default_rng(4), ny=160, nx=200)
    h[70:90, 90:110] = 0.0  # a clear start at (5, 4)
    truth = np.ones((20, 25), bool)
    cam = DepthCamera(CameraConfig(), CLASSES)
    grid = OccupancyGrid2D(OccupancyGrid2DConfig(crop_size=41), cam)
    recipe = Recipe(
        worlds=PlanWorlds((h, lab), truth),
        robot=Hover(),
        sensors=[cam, SemanticView(cam, "filtered"), MapCropSensor("map")],
        rewards=[RewardTerm("area", lambda s: s.known - s.known_prev)],
        terminations=[TerminationTerm("complete", lambda s: s.coverage >= 0.95)],
        spawner=FixedStart(),
        maps=[grid],
    )
    env = ComposedEnv(3, {}, recipe, max_episode_steps=50)
    obs, _ = env.reset(seed=0, options={"start": [[5.0, 4.0, 0.0], [5.0, 4.0, 2.0], [5.0, 4.0, -2.0]]})
    space: Any = env.single_observation_space
    assert space["depth"].shape == (1, 48, 64) and space["semantics"].shape == (4, 48, 64)
    assert space["map"].shape == (4, 41, 41)
    rng = np.random.default_rng(0)
    known = grid.known(env).copy()
    assert (known > 0).all() and (obs["map"][:, 3, 20, 20] == 1).all()  # the first view is mapped at reset
    for _ in range(20):
        obs, reward, *_ = env.step(rng.integers(3, size=3))
        assert all(space[k].contains(obs[k][i]) for k in ("depth", "semantics", "map") for i in range(3))
        np.testing.assert_allclose(reward, grid.known(env) - known, rtol=1e-6)
        assert (reward >= 0).all()
        known = grid.known(env).copy()
        np.testing.assert_array_equal(obs["depth"][:, 0], cam.depth)
        np.testing.assert_array_equal(obs["map"], grid.crop(env, None))
    coverage: Any = grid.coverage(env)
    np.testing.assert_allclose(coverage, (grid.grid != UNKNOWN).sum(axis=(1, 2)) / truth.sum())
    assert env.planner_info()["map_grid"] is grid.grid


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"cell_m": 0.0}, r"OccupancyGrid2DConfig\.cell_m must be in \(0, 2\]; got 0\.0"),
        ({"cell_m": 2.5}, r"OccupancyGrid2DConfig\.cell_m must be in \(0, 2\]; got 2\.5"),
        ({"crop_size": 60}, r"OccupancyGrid2DConfig\.crop_size must be an odd integer in \[1, 201\]; got 60"),
        ({"crop_size": 203}, r"OccupancyGrid2DConfig\.crop_size must be an odd integer in \[1, 201\]; got 203"),
        ({"crop_size": 0}, r"OccupancyGrid2DConfig\.crop_size"),
        ({"height_tol_m": 0.0}, r"OccupancyGrid2DConfig\.height_tol_m must be in \(0, 100\]; got 0\.0"),
        ({"north_up": "yes"}, r"OccupancyGrid2DConfig\.north_up must be a bool; got 'yes'"),
    ],
)
def test_bad_config_names_the_field(kwargs: dict[str, Any], pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        OccupancyGrid2DConfig(**kwargs)


def test_bad_fit_to_the_world_names_the_field() -> None:
    plan = open_scene()
    with pytest.raises(ValueError, match=r"OccupancyGrid2DConfig\.cell_m must divide the world's size .*got 0\.3"):
        map_env([plan], np.array([[10.0, 10.0, 0.0]]), OccupancyGrid2DConfig(cell_m=0.3), CameraConfig())
    with pytest.raises(ValueError, match=r"OccupancyGrid2DConfig\.height_tol_m must be below half the ceiling"):
        map_env([plan], np.array([[10.0, 10.0, 0.0]]), OccupancyGrid2DConfig(height_tol_m=1.5), CameraConfig())
    with pytest.raises(ValueError, match=r"worlds\.reachable\(0\) must be a bool grid of at most \(50, 50\)"):
        map_env(
            [plan], np.array([[10.0, 10.0, 0.0]]), OccupancyGrid2DConfig(), CameraConfig(), lambda i: np.ones((60, 50))
        )
    assert isinstance(make_env([plan], np.zeros((1, 3))).worlds.stack, PlanStack)


def test_no_phantom_obstacles_in_the_named_scenes() -> None:
    """Turning on the spot at random starts of every named scene never marks a cell that is all free space obstacle.

    Scene faces lie on map cell boundaries (doorway jambs, walls on the 0.4 m grid): without
    :data:`SURFACE_DEPTH_M` rounding put about half the points of such a face into the free cell in
    front of it, which sealed scene A's rooms in the frontier baseline's map.
    """
    from navrl.envs.indoor_explore import IndoorExploreEnv
    from navrl.worlds.floorplan import free_at_height

    scenes = ("A", "B", "C", "D")
    env = IndoorExploreEnv(16, world={"scenes": scenes, "procedural_worlds": 0})
    env.reset(seed=3, options={"world": np.arange(16) % 4})
    turn = 4  # A1: turn left, 0.25 rad a step
    for _ in range(26):
        env.step(np.full(16, turn))
    grid = env.maps["map"]
    f = round(grid.config.cell_m / env.worlds.plan(env, 0).cell_m)
    for i in range(16):
        free = free_at_height(env.worlds.plan(env, i), 1.8)
        ny, nx = grid.shape
        all_free = free[: ny * f, : nx * f].reshape(ny, f, nx, f).all(axis=(1, 3))
        assert (grid.grid[i] == OBSTACLE).any()
        assert not ((grid.grid[i] == OBSTACLE) & all_free).any(), f"row {i} (scene {scenes[i % 4]})"
