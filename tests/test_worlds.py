"""Terrain heightmaps (navrl.worlds.terrain), their generators and plots."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from navrl.core.config import build, replace
from navrl.viz.terrain_plot import plot_slope_histogram, plot_terrain
from navrl.worlds.generators import (
    GaussianHillsConfig,
    ObstaclesConfig,
    PerlinConfig,
    TerrainConfig,
    add_obstacles,
    flatten_around,
    gaussian_hills,
    generate_terrain,
    perlin_fbm,
    seed000_full_resolution,
)
from navrl.worlds.terrain import Terrain

PROPERTY = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

# small maps keep the file fast; non-square grids and an offset origin catch x/y mix-ups
SMALL = TerrainConfig(size_m=20.0, cell_m=0.1)


def plane(a: float, b: float, c: float, shape=(13, 17), cell=0.5, origin=(-2.0, 3.0)) -> Terrain:
    ny, nx = shape
    x = origin[0] + np.arange(nx) * cell
    y = origin[1] + np.arange(ny) * cell
    return Terrain(a * x[None, :] + b * y[:, None] + c, cell, origin)


@pytest.fixture(scope="module")
def rough() -> Terrain:
    """A random terrain with a non-square grid and an offset origin."""
    rng = np.random.default_rng(7)
    return Terrain(rng.normal(0.0, 1.0, (19, 23)), 0.25, (1.5, -4.0))


@pytest.fixture(scope="module")
def hills_map() -> Terrain:
    return generate_terrain(TerrainConfig(size_m=60.0, cell_m=0.1), np.random.default_rng(3))


# ----------------------------------------------------------------------------- Terrain


def test_height_exact_at_grid_points(rough: Terrain) -> None:
    ny, nx = rough.shape
    iy, ix = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    x = rough.origin[0] + ix * rough.cell_m
    y = rough.origin[1] + iy * rough.cell_m
    np.testing.assert_allclose(rough.height(x, y), rough.heights, rtol=0, atol=1e-5)


def test_plane_height_gradient_slope_normal() -> None:
    a, b, c = 0.3, -0.7, 2.0
    t = plane(a, b, c)
    x0, x1, y0, y1 = t.extent
    rng = np.random.default_rng(0)
    x = rng.uniform(x0 + 1e-3, x1 - 1e-3, 200)
    y = rng.uniform(y0 + 1e-3, y1 - 1e-3, 200)
    np.testing.assert_allclose(t.height(x, y), a * x + b * y + c, atol=1e-5)
    g = t.gradient(x, y)
    assert g.shape == (200, 2)
    np.testing.assert_allclose(g[:, 0], a, atol=1e-5)
    np.testing.assert_allclose(g[:, 1], b, atol=1e-5)
    np.testing.assert_allclose(t.slope(x, y), math.atan(math.hypot(a, b)), atol=1e-6)
    expected = np.array([-a, -b, 1.0]) / math.sqrt(a * a + b * b + 1)
    np.testing.assert_allclose(t.normal(x, y), np.broadcast_to(expected, (200, 3)), atol=1e-6)


def test_bilinear_is_linear_between_grid_points(rough: Terrain) -> None:
    # along a grid line the surface is the straight segment between neighbouring heights
    iy, ix = 5, 8
    y = rough.origin[1] + iy * rough.cell_m
    s = np.linspace(0.0, 1.0, 11)
    x = rough.origin[0] + (ix + s) * rough.cell_m
    h0, h1 = rough.heights[iy, ix], rough.heights[iy, ix + 1]
    np.testing.assert_allclose(rough.height(x, y), h0 + s * (h1 - h0), atol=1e-5)


def test_query_broadcasts_shapes(rough: Terrain) -> None:
    x = np.full((3, 1), 2.0)
    y = np.linspace(-3.0, -1.0, 4)[None, :]
    assert rough.height(x, y).shape == (3, 4)
    assert rough.gradient(x, y).shape == (3, 4, 2)
    assert rough.normal(x, y).shape == (3, 4, 3)


def test_gradient_matches_finite_differences(hills_map: Terrain) -> None:
    t = hills_map
    rng = np.random.default_rng(1)
    c = t.cell_m
    # keep points away from cell edges, where the bilinear gradient is discontinuous
    x = (rng.integers(0, t.shape[1] - 1, 500) + rng.uniform(0.05, 0.95, 500)) * c
    y = (rng.integers(0, t.shape[0] - 1, 500) + rng.uniform(0.05, 0.95, 500)) * c
    eps = 1e-3 * c
    fd_x = (t.height(x + eps, y) - t.height(x - eps, y)) / (2 * eps)
    fd_y = (t.height(x, y + eps) - t.height(x, y - eps)) / (2 * eps)
    g = t.gradient(x, y)
    scale = max(1.0, float(np.abs(g).max()))
    np.testing.assert_allclose(g[:, 0], fd_x, atol=2e-3 * scale)
    np.testing.assert_allclose(g[:, 1], fd_y, atol=2e-3 * scale)


def test_gradient_approximates_smooth_function() -> None:
    cell = 0.05
    x = np.arange(201) * cell
    kx, ky = 0.7, 0.4
    t = Terrain(np.sin(kx * x)[None, :] * np.cos(ky * x)[:, None], cell)
    rng = np.random.default_rng(2)
    px, py = rng.uniform(0, 10, 300), rng.uniform(0, 10, 300)
    g = t.gradient(px, py)
    np.testing.assert_allclose(g[:, 0], kx * np.cos(kx * px) * np.cos(ky * py), atol=0.02)
    np.testing.assert_allclose(g[:, 1], -ky * np.sin(kx * px) * np.sin(ky * py), atol=0.02)


@PROPERTY
@given(
    x=st.floats(-50.0, 50.0, allow_nan=False),
    y=st.floats(-50.0, 50.0, allow_nan=False),
)
def test_height_within_min_max(rough: Terrain, x: float, y: float) -> None:
    h = float(rough.height(x, y))
    assert rough.heights.min() - 1e-5 <= h <= rough.heights.max() + 1e-5


@PROPERTY
@given(x=st.floats(-30.0, 30.0, allow_nan=False), y=st.floats(-30.0, 30.0, allow_nan=False))
def test_out_of_map_queries_clamp(rough: Terrain, x: float, y: float) -> None:
    x0, x1, y0, y1 = rough.extent
    cx, cy = min(max(x, x0), x1), min(max(y, y0), y1)
    assert float(rough.height(x, y)) == pytest.approx(float(rough.height(cx, cy)), abs=1e-5)
    inside = bool(rough.contains(x, y))
    assert inside == (x0 <= x <= x1 and y0 <= y <= y1)


def test_corners_and_gradient_off_map() -> None:
    t = plane(0.3, -0.7, 2.0)
    x0, x1, y0, y1 = t.extent
    assert float(t.height(x0 - 10, y0 - 10)) == pytest.approx(float(t.heights[0, 0]), abs=1e-6)
    assert float(t.height(x1 + 10, y1 + 10)) == pytest.approx(float(t.heights[-1, -1]), abs=1e-6)
    g = t.gradient(x0 - 1.0, (y0 + y1) / 2)
    assert g[0] == 0.0 and g[1] == pytest.approx(-0.7, abs=1e-5)


@pytest.mark.parametrize(
    ("heights", "cell", "field"),
    [
        (np.zeros(5), 0.1, "Terrain.heights"),
        (np.zeros((1, 5)), 0.1, "Terrain.heights"),
        (np.zeros((2, 2, 2)), 0.1, "Terrain.heights"),
        (np.array([[0.0, np.nan], [0.0, 0.0]]), 0.1, "Terrain.heights"),
        (np.array([[0.0, np.inf], [0.0, 0.0]]), 0.1, "Terrain.heights"),
        (np.zeros((3, 3)), 0.0, "Terrain.cell_m"),
        (np.zeros((3, 3)), -1.0, "Terrain.cell_m"),
        (np.zeros((3, 3)), math.inf, "Terrain.cell_m"),
        (np.zeros((3, 3)), math.nan, "Terrain.cell_m"),
    ],
)
def test_terrain_validation(heights: np.ndarray, cell: float, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        Terrain(heights, cell)


def test_stats_keys_and_consistency(hills_map: Terrain) -> None:
    s = hills_map.stats()
    for key in (
        "height_mean_m",
        "height_std_m",
        "height_min_m",
        "height_max_m",
        "slope_mean_deg",
        "slope_max_deg",
    ):
        assert key in s and math.isfinite(s[key])
    assert s["height_min_m"] <= s["height_mean_m"] <= s["height_max_m"]
    assert s["height_std_m"] > 0
    assert 0 <= s["slope_p50_deg"] <= s["slope_p90_deg"] <= s["slope_p99_deg"] <= s["slope_max_deg"] < 90
    fracs = [s[f"slope_frac_over_{d}deg"] for d in (15, 30, 45, 60)]
    assert all(0 <= f <= 1 for f in fracs) and fracs == sorted(fracs, reverse=True)


# ----------------------------------------------------------------------------- generators


@pytest.mark.parametrize("kind", ["hills", "perlin"])
def test_generate_shape_dtype_and_determinism(kind: str) -> None:
    config = replace(SMALL, kind=kind, obstacles={"boulders_per_km2": 5000.0, "pits_per_km2": 5000.0})
    a = generate_terrain(config, np.random.default_rng(11), spawn_xy=(10.0, 10.0))
    b = generate_terrain(config, np.random.default_rng(11), spawn_xy=(10.0, 10.0))
    c = generate_terrain(config, np.random.default_rng(12), spawn_xy=(10.0, 10.0))
    n = config.grid_points
    assert n == 201
    assert a.shape == (n, n) and a.heights.dtype == np.float32
    assert a.cell_m == config.cell_m and a.origin == (0.0, 0.0)
    assert a.extent == pytest.approx((0.0, 20.0, 0.0, 20.0))
    np.testing.assert_array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)


def test_grid_points_and_memory() -> None:
    assert TerrainConfig().grid_points == 2001
    assert TerrainConfig().memory_bytes == 2001 * 2001 * 4
    full = seed000_full_resolution()
    assert full.cell_m == 0.025 and full.size_m == 200.0 and full.kind == "hills"
    assert full.grid_points == 8001
    assert full.memory_bytes == pytest.approx(256e6, rel=0.01)


def test_hills_statistics() -> None:
    h = gaussian_hills(601, 0.1, GaussianHillsConfig(), np.random.default_rng(0))
    assert h.shape == (601, 601) and h.dtype == np.float32
    assert h.std() > 0.05
    assert abs(h.mean()) < h.std()  # valleys balance hills (60 / 40 by default)
    assert h.min() < 0 < h.max()
    assert np.abs(h).max() < 10.0


def test_hills_without_valleys_are_nonnegative() -> None:
    h = gaussian_hills(301, 0.1, GaussianHillsConfig(valley_fraction=0.0), np.random.default_rng(1))
    assert h.min() >= 0.0 and h.max() > 0.0
    v = gaussian_hills(301, 0.1, GaussianHillsConfig(valley_fraction=1.0), np.random.default_rng(1))
    assert v.max() <= 0.0 and v.min() < 0.0


def test_hills_have_no_step_at_window_edge() -> None:
    # An untapered Gaussian cut at +-3 sigma would end in a step of a * exp(-4.5) = 22 mm here;
    # a step shows as a second difference far above the Gaussian's own curvature a / sigma^2.
    a, sigma, cell = 2.0, 2.0, 0.1
    cfg = GaussianHillsConfig(density_per_km2=2000.0, amplitude_m=(a, a), sigma_m=(sigma, sigma))
    h = gaussian_hills(401, cell, cfg, np.random.default_rng(5)).astype(np.float64)
    assert np.abs(h).max() > 0.5  # a few hills on the map
    curvature = max(np.abs(np.diff(h, 2, axis=0)).max(), np.abs(np.diff(h, 2, axis=1)).max())
    step = a * math.exp(-4.5)
    assert curvature <= 2.1 * a / sigma**2 * cell**2 < step / 2  # two overlapping hills at most


def test_hill_density_sets_count() -> None:
    none = gaussian_hills(101, 0.1, GaussianHillsConfig(density_per_km2=0.0), np.random.default_rng(0))
    assert not none.any()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_perlin_single_octave_bounded_and_smooth(seed: int) -> None:
    cfg = PerlinConfig(amplitude_m=3.0, frequency_per_m=0.05)
    h = perlin_fbm(1001, 0.1, cfg, np.random.default_rng(seed))
    assert h.shape == (1001, 1001) and h.dtype == np.float32
    assert np.abs(h).max() <= cfg.amplitude_m / math.sqrt(2) + 1e-5
    assert h.std() > 0.05 * cfg.amplitude_m
    # a smooth surface: neighbouring points differ by a small share of the amplitude
    step = max(np.abs(np.diff(h, axis=0)).max(), np.abs(np.diff(h, axis=1)).max())
    assert step < 0.02 * cfg.amplitude_m
    # Perlin noise is zero at every lattice point (every 20 m = 200 cells here)
    np.testing.assert_allclose(h[::200, ::200], 0.0, atol=1e-5)


def _high_frequency_share(h: np.ndarray, cell_m: float, above_per_m: float) -> float:
    # a Hann window stops the map's non-periodic edges leaking power into high frequencies
    window = np.hanning(h.shape[0])[:, None] * np.hanning(h.shape[1])[None, :]
    power = np.abs(np.fft.rfft2((h - h.mean()) * window)) ** 2
    fy = np.fft.fftfreq(h.shape[0], cell_m)[:, None]
    fx = np.fft.rfftfreq(h.shape[1], cell_m)[None, :]
    return float(power[np.hypot(fx, fy) > above_per_m].sum() / power.sum())


def test_perlin_octaves_add_high_frequencies() -> None:
    one = perlin_fbm(401, 0.1, PerlinConfig(frequency_per_m=0.1, octaves=1), np.random.default_rng(4))
    four = perlin_fbm(401, 0.1, PerlinConfig(frequency_per_m=0.1, octaves=4), np.random.default_rng(4))
    assert _high_frequency_share(four, 0.1, 0.3) > 100 * _high_frequency_share(one, 0.1, 0.3)
    # the first octave is drawn first, so extra octaves add detail on top of the same relief
    assert np.corrcoef(one.ravel(), four.ravel())[0, 1] > 0.8
    bound = 3.0 * (1 + 0.5 + 0.25 + 0.125) / math.sqrt(2)
    assert np.abs(four).max() <= bound + 1e-5


def test_perlin_rejects_aliased_octaves() -> None:
    with pytest.raises(ValueError, match=r"PerlinConfig\.frequency_per_m"):
        perlin_fbm(101, 0.1, PerlinConfig(frequency_per_m=1.0, octaves=4), np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"TerrainConfig\.cell_m"):
        TerrainConfig(kind="perlin", cell_m=1.0, perlin=PerlinConfig(frequency_per_m=0.6))


def test_flatten_around() -> None:
    rng = np.random.default_rng(6)
    cell, origin = 0.1, (2.0, -1.0)
    original = perlin_fbm(201, cell, PerlinConfig(frequency_per_m=0.2), rng)
    original += rng.normal(0.0, 0.01, original.shape).astype(np.float32)
    centre, radius, blend = (10.37, 7.81), 2.0, 1.5
    level = float(Terrain(original, cell, origin).height(*centre))
    h = original.copy()
    flatten_around(h, cell, origin, centre, radius, blend)
    x = origin[0] + np.arange(201) * cell
    y = origin[1] + np.arange(201) * cell
    dist = np.hypot(x[None, :] - centre[0], y[:, None] - centre[1])
    np.testing.assert_allclose(h[dist <= radius], level, atol=1e-5)
    outside = dist >= radius + blend
    np.testing.assert_array_equal(h[outside], original[outside])
    ring = ~outside & (dist > radius)
    lo, hi = np.minimum(original, level), np.maximum(original, level)
    assert ((h[ring] >= lo[ring] - 1e-5) & (h[ring] <= hi[ring] + 1e-5)).all()


def test_flatten_at_spawn_via_generate() -> None:
    cfg = replace(SMALL, flatten_radius_m=1.5, flatten_blend_m=1.0)
    flat = generate_terrain(cfg, np.random.default_rng(8), spawn_xy=(4.0, 15.0))
    plain = generate_terrain(cfg, np.random.default_rng(8))
    x = np.arange(cfg.grid_points) * cfg.cell_m
    dist = np.hypot(x[None, :] - 4.0, x[:, None] - 15.0)
    inner = flat.heights[dist <= 1.5]
    assert np.ptp(inner) < 1e-5
    assert inner[0] == pytest.approx(float(plain.height(4.0, 15.0)), abs=1e-5)
    np.testing.assert_array_equal(flat.heights[dist >= 2.5], plain.heights[dist >= 2.5])
    with pytest.raises(ValueError, match="spawn_xy"):
        generate_terrain(cfg, np.random.default_rng(8), spawn_xy=(25.0, 1.0))


def test_flatten_without_blend_is_a_hard_edge() -> None:
    h = np.arange(100, dtype=np.float32).reshape(10, 10)
    original = h.copy()
    flatten_around(h, 1.0, (0.0, 0.0), (5.0, 5.0), 2.0, 0.0)
    d = np.hypot(*np.meshgrid(np.arange(10) - 5.0, np.arange(10) - 5.0))
    assert (h[d <= 2.0] == original[5, 5]).all()
    np.testing.assert_array_equal(h[d > 2.0], original[d > 2.0])


def test_boulders_are_raised_steps() -> None:
    base_cfg = replace(SMALL, hills={"density_per_km2": 500.0})
    cfg = replace(base_cfg, obstacles={"boulders_per_km2": 20_000.0})
    base = generate_terrain(base_cfg, np.random.default_rng(9))
    rocky = generate_terrain(cfg, np.random.default_rng(9))
    diff = rocky.heights - base.heights
    lo = cfg.obstacles.boulder_height_m[0]
    assert diff.min() >= -1e-5
    raised = diff > 1e-5
    assert raised.mean() > 0.005
    assert diff[raised].min() >= lo - 1e-4  # a step, not a slope: every raised point is raised fully
    assert np.degrees(rocky.grid_slope()).max() > 60.0 > np.degrees(base.grid_slope()).max()


def test_pits_are_lowered_discs() -> None:
    heights = np.zeros((201, 201), np.float32)
    cfg = ObstaclesConfig(pits_per_km2=20_000.0, pit_radius_m=(0.5, 0.5), pit_depth_m=(1.0, 1.0))
    add_obstacles(heights, 0.1, cfg, np.random.default_rng(10))
    assert heights.max() == 0.0
    assert heights.min() <= -1.0
    values = np.unique(heights)
    np.testing.assert_allclose(values, np.round(values))  # overlapping pits of depth 1 stack in whole metres
    # pits cover about density * pi r^2 of the map (less where they overlap)
    expected = 20_000.0 / 1e6 * math.pi * 0.5**2
    assert 0.3 * expected < (heights < 0).mean() < 3 * expected


def test_no_obstacles_draw_nothing() -> None:
    heights = np.ones((11, 11), np.float32)
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    add_obstacles(heights, 0.1, ObstaclesConfig(), rng)
    assert (heights == 1).all() and rng.bit_generator.state == state


# ----------------------------------------------------------------------------- config


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: TerrainConfig(cell_m=-0.1), "TerrainConfig.cell_m"),
        (lambda: TerrainConfig(cell_m=0.0), "TerrainConfig.cell_m"),
        (lambda: TerrainConfig(cell_m=0.005), "TerrainConfig.cell_m"),  # 40_001 points per side
        (lambda: TerrainConfig(size_m=4.0, cell_m=10.0), "TerrainConfig.cell_m"),  # 1 point per side
        (lambda: TerrainConfig(kind="maze"), "TerrainConfig.kind"),
        (lambda: TerrainConfig(size_m=0.0), "TerrainConfig.size_m"),
        (lambda: TerrainConfig(size_m=5000.0), "TerrainConfig.size_m"),
        (lambda: TerrainConfig(flatten_radius_m=-1.0), "TerrainConfig.flatten_radius_m"),
        (lambda: TerrainConfig(flatten_blend_m=math.nan), "TerrainConfig.flatten_blend_m"),
        (lambda: TerrainConfig(hills={"density_per_km2": 1}), "TerrainConfig.hills"),  # type: ignore[arg-type]
        (lambda: GaussianHillsConfig(amplitude_m=(2.0, 1.0)), "GaussianHillsConfig.amplitude_m"),
        (lambda: GaussianHillsConfig(amplitude_m=(-1.0, 1.0)), "GaussianHillsConfig.amplitude_m"),
        (lambda: GaussianHillsConfig(sigma_m=(0.0, 1.0)), "GaussianHillsConfig.sigma_m"),
        (lambda: GaussianHillsConfig(sigma_m=(1.0,)), "GaussianHillsConfig.sigma_m"),  # type: ignore[arg-type]
        (lambda: GaussianHillsConfig(valley_fraction=1.5), "GaussianHillsConfig.valley_fraction"),
        (lambda: GaussianHillsConfig(density_per_km2=-1.0), "GaussianHillsConfig.density_per_km2"),
        (lambda: PerlinConfig(octaves=0), "PerlinConfig.octaves"),
        (lambda: PerlinConfig(octaves=2.5), "PerlinConfig.octaves"),  # type: ignore[arg-type]
        (lambda: PerlinConfig(persistence=0.0), "PerlinConfig.persistence"),
        (lambda: PerlinConfig(lacunarity=0.5), "PerlinConfig.lacunarity"),
        (lambda: PerlinConfig(frequency_per_m=0.0), "PerlinConfig.frequency_per_m"),
        (lambda: PerlinConfig(amplitude_m=-1.0), "PerlinConfig.amplitude_m"),
        (lambda: ObstaclesConfig(boulders_per_km2=-5.0), "ObstaclesConfig.boulders_per_km2"),
        (lambda: ObstaclesConfig(pit_radius_m=(0.0, 1.0)), "ObstaclesConfig.pit_radius_m"),
        (lambda: ObstaclesConfig(boulder_height_m=(1.0, 0.5)), "ObstaclesConfig.boulder_height_m"),
    ],
)
def test_config_validation_names_the_field(make, field: str) -> None:
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        make()


@PROPERTY
@given(cell=st.floats(-10.0, 0.0) | st.floats(10.0, 1e6, exclude_min=True))
def test_any_cell_out_of_range_is_rejected(cell: float) -> None:
    with pytest.raises(ValueError, match=r"TerrainConfig\.cell_m"):
        TerrainConfig(cell_m=cell)


@PROPERTY
@given(lo=st.floats(0.0, 100.0), hi=st.floats(0.0, 100.0))
def test_intervals_must_be_ordered(lo: float, hi: float) -> None:
    if lo <= hi:
        assert GaussianHillsConfig(amplitude_m=(lo, hi)).amplitude_m == (lo, hi)
    else:
        with pytest.raises(ValueError, match=r"GaussianHillsConfig\.amplitude_m"):
            GaussianHillsConfig(amplitude_m=(lo, hi))


def test_build_from_nested_mapping() -> None:
    cfg = build(TerrainConfig, {"cell_m": 0.5, "hills": {"density_per_km2": 10, "amplitude_m": [0.1, 0.2]}})
    assert cfg.cell_m == 0.5 and cfg.grid_points == 401
    assert cfg.hills.density_per_km2 == 10
    assert cfg.hills.amplitude_m == (0.1, 0.2)  # YAML lists become tuples
    assert cfg.hills.sigma_m == GaussianHillsConfig().sigma_m and cfg.perlin == PerlinConfig()
    with pytest.raises(ValueError, match="colour"):
        build(TerrainConfig, {"colour": "green"})
    with pytest.raises(ValueError, match=r"TerrainConfig\.hills has no field 'height'"):
        build(TerrainConfig, {"hills": {"height": 1.0}})
    with pytest.raises(ValueError, match=r"GaussianHillsConfig\.valley_fraction"):
        build(TerrainConfig, {"hills": {"valley_fraction": 2.0}})


def test_configs_are_frozen_and_hashable() -> None:
    cfg = TerrainConfig()
    with pytest.raises(AttributeError):
        cfg.cell_m = 1.0  # type: ignore[misc]
    assert hash(cfg) == hash(TerrainConfig())


def test_generate_rejects_bad_arguments() -> None:
    with pytest.raises(TypeError, match="Generator"):
        generate_terrain(SMALL, 0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="TerrainConfig"):
        generate_terrain({"kind": "hills"}, np.random.default_rng(0))  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- plots


def test_plot_terrain_writes_png(tmp_path, hills_map: Terrain) -> None:
    path = tmp_path / "terrain.png"
    fig = plot_terrain(hills_map, title="Gaussian hills", path=path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
    ax = fig.axes[0]
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]" and ax.get_title() == "Gaussian hills"
    assert fig.axes[1].get_ylabel() == "height [m]"  # the colour bar
    left, right, _, top = ax.images[0].get_extent()
    assert left == pytest.approx(-0.05) and right == pytest.approx(60.05) and top == pytest.approx(60.05)
    assert not list(tmp_path.glob("*.tmp"))  # the atomic write left no temporary file


def test_plot_terrain_strides_large_maps(tmp_path) -> None:
    t = Terrain(np.random.default_rng(0).normal(size=(2501, 1201)), 0.1)
    fig = plot_terrain(t)
    image = fig.axes[0].images[0].get_array()
    assert max(image.shape) <= 1000
    _, right, _, top = fig.axes[0].images[0].get_extent()
    assert right == pytest.approx(120.0, abs=0.3) and top == pytest.approx(250.0, abs=0.3)


def test_plot_slope_histogram_writes_png(tmp_path, hills_map: Terrain) -> None:
    from matplotlib.figure import Figure

    path = tmp_path / "slope.png"
    fig = plot_slope_histogram(hills_map, path=path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5_000
    ax = fig.axes[0]
    assert ax.get_xlabel() == "slope [deg]"
    assert any(list(line.get_xdata()) == [60.0, 60.0] for line in ax.lines)
    # drawing into given axes returns their figure
    own = Figure()
    axes = own.subplots(1, 2)
    assert plot_terrain(hills_map, ax=axes[0]) is own
    assert plot_slope_histogram(hills_map, ax=axes[1]) is own
