"""Procedural terrain heightmaps: Gaussian hills (seed 000), Perlin / fBm noise (seed 003), obstacles.

Every generator writes a square ``(n, n)`` float32 grid of heights [m] whose point ``[iy, ix]``
lies at ``(ix * cell_m, iy * cell_m)`` (see :mod:`navrl.worlds.terrain`). All randomness comes from
the ``numpy.random.Generator`` passed in, drawn in a fixed order, so the same seed gives a
bit-identical map. Work is vectorised: Gaussian hills and obstacles loop over features (a few
hundred), never over grid cells; Perlin noise is evaluated on row chunks with array ops.

:func:`generate_terrain` composes them from a :class:`TerrainConfig`: base relief (``kind``), then
obstacles, then flattening around the spawn point, so a spawn is never inside a boulder or pit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_choice, check_interval, check_range
from navrl.worlds.terrain import Terrain

F32 = np.float32

_M2_PER_KM2 = 1.0e6
_MAX_GRID_POINTS = 20_001
_HILL_WINDOW_SIGMAS = 3.0
_PERLIN_CHUNK_CELLS = 1 << 19  # grid cells per Perlin row chunk: bounds temporaries to a few MB
_MAX_FEATURES_PER_KM2 = 1.0e6  # one feature per m^2; more would only be noise, and slow
_MAX_HILLS = 5.0e6  # hills of one world (each is a Python-loop iteration): the default draws ~2,000
_MAX_HEIGHT_M = 1000.0  # amplitudes, heights and depths of the relief and obstacles [m]


@dataclass(frozen=True)
class GaussianHillsConfig:
    """Random isotropic Gaussian hills and valleys (seed 000: "random Gaussian hills and valleys").

    Hill centres are a Poisson process of the given density over the map and a ``3 * sigma``
    margin around it, so the map's edges are as hilly as its middle.

    The defaults are tuned for ``navrl/RoughTerrain-v0``: overlapping steep hills and pits
    (median slope ~29 deg, ~9 % of the ground beyond the 60 deg safety limit) on which a
    bearing-only driver that ignores the terrain reaches about half of its goals (issue 2 note).
    """

    density_per_km2: float = 45000.0
    """Hills per km^2 [1/km^2], in [0, 1e6]."""
    amplitude_m: tuple[float, float] = (1.0, 4.0)
    """Range of the peak height magnitude |a| [m], drawn uniformly; 0 <= min <= max <= 1000."""
    sigma_m: tuple[float, float] = (0.5, 2.0)
    """Range of the hill's standard deviation [m], drawn uniformly; 0 < min <= max."""
    valley_fraction: float = 0.4
    """Fraction of hills that are negative (valleys) [-], in [0, 1]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.density_per_km2", self.density_per_km2, 0.0, _MAX_FEATURES_PER_KM2)
        check_interval(f"{name}.amplitude_m", self.amplitude_m, 0.0, _MAX_HEIGHT_M)
        check_interval(f"{name}.sigma_m", self.sigma_m, 0.0, math.inf)
        check_range(f"{name}.sigma_m min", self.sigma_m[0], 0.0, low_open=True)
        check_range(f"{name}.valley_fraction", self.valley_fraction, 0.0, 1.0)


@dataclass(frozen=True)
class PerlinConfig:
    """Classic 2D Perlin gradient noise, summed over octaves (fBm); seed 003 uses one octave.

    Octave ``k`` (from 0) has frequency ``frequency_per_m * lacunarity**k`` and weight
    ``amplitude_m * persistence**k``; the sum is not normalised, so adding octaves adds detail on
    top of the same first octave, and ``|height| <= amplitude_m * sum(persistence**k) / sqrt(2)``.
    """

    amplitude_m: float = 3.0
    """Scale of the noise [m]: heights are ``noise * amplitude_m``; in [0, 1000]."""
    frequency_per_m: float = 0.05
    """Lattice cells per metre of the first octave [1/m], > 0 (0.05: one lattice cell per 20 m)."""
    octaves: int = 1
    """Number of octaves [-], in [1, 16]."""
    persistence: float = 0.5
    """Amplitude factor from one octave to the next [-], in (0, 1]."""
    lacunarity: float = 2.0
    """Frequency factor from one octave to the next [-], in [1, 16]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.amplitude_m", self.amplitude_m, 0.0, _MAX_HEIGHT_M)
        check_range(f"{name}.frequency_per_m", self.frequency_per_m, 0.0, low_open=True)
        if not isinstance(self.octaves, int | np.integer) or isinstance(self.octaves, bool):
            raise ValueError(f"{name}.octaves must be an integer in [1, 16]; got {self.octaves!r}")
        check_range(f"{name}.octaves", int(self.octaves), 1, 16)
        check_range(f"{name}.persistence", self.persistence, 0.0, 1.0, low_open=True)
        check_range(f"{name}.lacunarity", self.lacunarity, 1.0, 16.0)

    @property
    def max_frequency_per_m(self) -> float:
        """Frequency of the last octave [1/m]."""
        return self.frequency_per_m * self.lacunarity ** (self.octaves - 1)


@dataclass(frozen=True)
class ObstaclesConfig:
    """Discrete obstacles on top of the relief (seed 000 tests "binary and continuous obstacles").

    Boulders raise a disc by a random height (a steep step); pits lower a disc by a random depth.
    Centres are a Poisson process over the map; overlapping discs add up.
    """

    boulders_per_km2: float = 0.0
    """Boulders per km^2 [1/km^2], in [0, 1e6]; 0 = none."""
    boulder_radius_m: tuple[float, float] = (0.3, 1.0)
    """Range of the boulder disc radius [m], drawn uniformly; 0 < min <= max."""
    boulder_height_m: tuple[float, float] = (0.4, 1.0)
    """Range of the step height of a boulder [m], drawn uniformly; 0 <= min <= max <= 1000."""
    pits_per_km2: float = 0.0
    """Pits per km^2 [1/km^2], in [0, 1e6]; 0 = none."""
    pit_radius_m: tuple[float, float] = (0.5, 1.5)
    """Range of the pit disc radius [m], drawn uniformly; 0 < min <= max."""
    pit_depth_m: tuple[float, float] = (0.5, 1.5)
    """Range of the depth of a pit [m], drawn uniformly; 0 <= min <= max <= 1000."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        for kind in ("boulder", "pit"):
            check_range(f"{name}.{kind}s_per_km2", getattr(self, f"{kind}s_per_km2"), 0.0, _MAX_FEATURES_PER_KM2)
            radius = getattr(self, f"{kind}_radius_m")
            check_interval(f"{name}.{kind}_radius_m", radius, 0.0, math.inf)
            check_range(f"{name}.{kind}_radius_m min", radius[0], 0.0, low_open=True)
        check_interval(f"{name}.boulder_height_m", self.boulder_height_m, 0.0, _MAX_HEIGHT_M)
        check_interval(f"{name}.pit_depth_m", self.pit_depth_m, 0.0, _MAX_HEIGHT_M)


@dataclass(frozen=True)
class TerrainConfig:
    """One square terrain map: base relief, obstacles and a flat spawn area.

    The map's origin is (0, 0) and it covers ``[0, (grid_points - 1) * cell_m]^2``, that is
    ``size_m`` rounded to a whole number of cells.
    """

    kind: str = "hills"
    """Base relief [-]: "hills" (Gaussian hills, seed 000) or "perlin" (Perlin / fBm, seed 003)."""
    size_m: float = 200.0
    """Side of the square map [m], in (0, 2000] (seed 000: 200 m x 200 m)."""
    cell_m: float = 0.1
    """Grid spacing [m], in (0, 10]; coarser than seed 000's 0.025 m (see seed000_full_resolution)."""
    hills: GaussianHillsConfig = field(default_factory=GaussianHillsConfig)
    """Gaussian hills, used when kind == "hills"."""
    perlin: PerlinConfig = field(default_factory=PerlinConfig)
    """Perlin noise, used when kind == "perlin"."""
    obstacles: ObstaclesConfig = field(default_factory=ObstaclesConfig)
    """Boulders and pits added on top of the relief."""
    flatten_radius_m: float = 0.0
    """Ground is flat within this radius of the spawn point [m] (seed 003), >= 0; 0 = off."""
    flatten_blend_m: float = 2.0
    """Width of the smooth blend ring outside flatten_radius_m [m], >= 0."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.kind", self.kind, ("hills", "perlin"))
        check_range(f"{name}.size_m", self.size_m, 0.0, 2000.0, low_open=True)
        check_range(f"{name}.cell_m", self.cell_m, 0.0, 10.0, low_open=True)
        n = self.grid_points
        if not 2 <= n <= _MAX_GRID_POINTS:
            raise ValueError(
                f"{name}.cell_m must give between 2 and {_MAX_GRID_POINTS} grid points per side "
                f"(round(size_m / cell_m) + 1); got {n} from size_m={self.size_m!r}, cell_m={self.cell_m!r}"
            )
        for sub, cls in (
            ("hills", GaussianHillsConfig),
            ("perlin", PerlinConfig),
            ("obstacles", ObstaclesConfig),
        ):
            if not isinstance(getattr(self, sub), cls):
                raise ValueError(f"{name}.{sub} must be a {cls.__name__}; got {getattr(self, sub)!r}")
        check_range(f"{name}.flatten_radius_m", self.flatten_radius_m, 0.0)
        check_range(f"{name}.flatten_blend_m", self.flatten_blend_m, 0.0)
        if self.kind == "perlin":
            _check_perlin_resolution(self.perlin, self.cell_m)
        else:
            hills = self.expected_hills
            if not hills <= _MAX_HILLS:
                raise ValueError(
                    f"{name}.hills: density_per_km2={self.hills.density_per_km2!r} over the map and its "
                    f"{_HILL_WINDOW_SIGMAS:g} sigma margin (size_m={self.size_m!r}, sigma_m max "
                    f"{self.hills.sigma_m[1]!r}) gives about {hills:.3g} hills per world; at most {_MAX_HILLS:g}"
                )

    @property
    def expected_hills(self) -> float:
        """Mean number of Gaussian hills one world draws (the Poisson mean) [-]."""
        side = (self.grid_points - 1) * self.cell_m
        pad = _HILL_WINDOW_SIGMAS * self.hills.sigma_m[1]
        return self.hills.density_per_km2 * (side + 2 * pad) ** 2 / _M2_PER_KM2

    @property
    def grid_points(self) -> int:
        """Side of the heightmap in grid points [-] (a huge number when ``cell_m`` is tiny)."""
        cells = self.size_m / self.cell_m
        return round(cells) + 1 if cells < 1e15 else 10**15  # 5e-324 m cells: no OverflowError

    @property
    def memory_bytes(self) -> int:
        """Size of the float32 heightmap [bytes]."""
        return self.grid_points**2 * np.dtype(F32).itemsize


def seed000_full_resolution() -> TerrainConfig:
    """Seed 000's map: 200 m x 200 m of Gaussian hills and valleys in 0.025 m cells.

    That is 8001 x 8001 = 64 M grid points (256 MB as float32); the default TerrainConfig uses
    0.1 m cells (2001 x 2001, 16 MB) because a pool of full-resolution worlds fills memory fast.
    """
    return TerrainConfig(kind="hills", size_m=200.0, cell_m=0.025)


def generate_terrain(
    config: TerrainConfig, rng: np.random.Generator, spawn_xy: tuple[float, float] | None = None
) -> Terrain:
    """A new terrain map for ``config``, drawn from ``rng``.

    The base relief comes first, then obstacles, then (when ``spawn_xy`` is given and
    ``config.flatten_radius_m > 0``) the ground around ``spawn_xy`` [m] is flattened.
    """
    _check_rng(rng)
    if not isinstance(config, TerrainConfig):
        raise TypeError(f"config must be a TerrainConfig; got {type(config).__name__}")
    n, cell = config.grid_points, config.cell_m
    if config.kind == "hills":
        heights = gaussian_hills(n, cell, config.hills, rng)
    else:
        heights = perlin_fbm(n, cell, config.perlin, rng)
    add_obstacles(heights, cell, config.obstacles, rng)
    if spawn_xy is not None:
        side = (n - 1) * cell
        sx, sy = (float(v) for v in spawn_xy)
        if not (math.isfinite(sx) and math.isfinite(sy) and 0.0 <= sx <= side and 0.0 <= sy <= side):
            raise ValueError(f"spawn_xy must lie on the map [0, {side:g}]^2 [m]; got {spawn_xy!r}")
        if config.flatten_radius_m > 0:
            flatten_around(heights, cell, (0.0, 0.0), (sx, sy), config.flatten_radius_m, config.flatten_blend_m)
    return Terrain(heights, cell, (0.0, 0.0))


def gaussian_hills(n: int, cell_m: float, config: GaussianHillsConfig, rng: np.random.Generator) -> NDArray[np.float32]:
    """(n, n) heights [m]: a sum of random isotropic Gaussian hills (positive) and valleys (negative).

    An isotropic Gaussian is separable, so each hill is added as an outer product of two 1D
    profiles on a window of +-3 sigma. The profiles are shifted down by their value at the window
    edge and rescaled, so a hill ends at exactly zero there (no step in the map) and keeps its
    peak; the change to the shape is ~1 % of the amplitude.
    """
    _check_grid(n, cell_m)
    _check_rng(rng)
    side = (n - 1) * cell_m
    pad = _HILL_WINDOW_SIGMAS * config.sigma_m[1]
    lam = config.density_per_km2 * (side + 2 * pad) ** 2 / _M2_PER_KM2
    count = int(rng.poisson(lam))
    centres = rng.uniform(-pad, side + pad, size=(count, 2))
    amplitude = rng.uniform(*config.amplitude_m, size=count)
    sigma = rng.uniform(*config.sigma_m, size=count)
    valley = rng.random(count) < config.valley_fraction
    amplitude = np.where(valley, -amplitude, amplitude)

    heights = np.zeros((n, n), dtype=F32)
    edge = math.exp(-0.5 * _HILL_WINDOW_SIGMAS**2)
    for (cx, cy), a, s in zip(centres, amplitude, sigma, strict=True):
        reach = _HILL_WINDOW_SIGMAS * s
        ix0, ix1 = _window(cx, reach, cell_m, n)
        iy0, iy1 = _window(cy, reach, cell_m, n)
        if ix0 > ix1 or iy0 > iy1 or a == 0.0:
            continue
        px = _tapered_gaussian(np.arange(ix0, ix1 + 1) * cell_m - cx, s, edge)
        py = _tapered_gaussian(np.arange(iy0, iy1 + 1) * cell_m - cy, s, edge)
        heights[iy0 : iy1 + 1, ix0 : ix1 + 1] += np.outer(py * a, px).astype(F32)
    return heights


def perlin_fbm(n: int, cell_m: float, config: PerlinConfig, rng: np.random.Generator) -> NDArray[np.float32]:
    """(n, n) heights [m]: classic 2D Perlin gradient noise (fBm over ``config.octaves``).

    One random unit gradient per lattice point (angle uniform, drawn from ``rng``), quintic fade
    ``6t^5 - 15t^4 + 10t^3``, no bias correction (seed 003). Noise is zero at lattice points and
    lies within +-1/sqrt(2) per octave.
    """
    _check_grid(n, cell_m)
    _check_rng(rng)
    _check_perlin_resolution(config, cell_m)
    heights = np.zeros((n, n), dtype=F32)
    coord_m = np.arange(n, dtype=np.float64) * cell_m
    for k in range(config.octaves):
        frequency = config.frequency_per_m * config.lacunarity**k
        weight = config.amplitude_m * config.persistence**k
        _add_perlin_octave(heights, coord_m * frequency, weight, rng)
    return heights


def add_obstacles(
    heights: NDArray[np.float32], cell_m: float, config: ObstaclesConfig, rng: np.random.Generator
) -> None:
    """Add boulders (discs raised by a step) and pits (discs lowered) to ``heights`` in place.

    Grid point (ix, iy) is inside a disc when its distance to the centre is <= the radius.
    Boulders are drawn first, then pits; with zero densities nothing is drawn from ``rng``.
    """
    _check_rng(rng)
    ny, nx = heights.shape
    _check_grid(min(nx, ny), cell_m)
    area_km2 = (nx - 1) * (ny - 1) * cell_m**2 / _M2_PER_KM2
    features = (
        (config.boulders_per_km2, config.boulder_radius_m, config.boulder_height_m, 1.0),
        (config.pits_per_km2, config.pit_radius_m, config.pit_depth_m, -1.0),
    )
    for density, radius_range, size_range, sign in features:
        if density <= 0:
            continue
        count = int(rng.poisson(density * area_km2))
        cx = rng.uniform(0.0, (nx - 1) * cell_m, size=count)
        cy = rng.uniform(0.0, (ny - 1) * cell_m, size=count)
        radius = rng.uniform(*radius_range, size=count)
        step = sign * rng.uniform(*size_range, size=count)
        for x, y, r, dz in zip(cx, cy, radius, step, strict=True):
            ix0, ix1 = _window(x, r, cell_m, nx)
            iy0, iy1 = _window(y, r, cell_m, ny)
            if ix0 > ix1 or iy0 > iy1:
                continue
            dx = np.arange(ix0, ix1 + 1) * cell_m - x
            dy = np.arange(iy0, iy1 + 1) * cell_m - y
            inside = dy[:, None] ** 2 + dx[None, :] ** 2 <= r * r
            heights[iy0 : iy1 + 1, ix0 : ix1 + 1] += (inside * dz).astype(heights.dtype)


def flatten_around(
    heights: NDArray[np.float32],
    cell_m: float,
    origin: tuple[float, float],
    center_xy: tuple[float, float],
    radius_m: float,
    blend_m: float,
) -> None:
    """Flatten ``heights`` in place around ``center_xy`` [m] (seed 003: a flat spawn area).

    Within ``radius_m`` of the centre the ground takes the (bilinear) height at the centre; over
    the next ``blend_m`` it returns to the original height along a smoothstep ``3t^2 - 2t^3``;
    beyond ``radius_m + blend_m`` nothing changes.
    """
    check_range("flatten_around radius_m", radius_m, 0.0)
    check_range("flatten_around blend_m", blend_m, 0.0)
    ny, nx = heights.shape
    _check_grid(min(nx, ny), cell_m)
    ox, oy = (float(v) for v in origin)
    cx, cy = (float(v) for v in center_xy)
    level = _bilinear(heights, cell_m, ox, oy, cx, cy)
    reach = radius_m + blend_m
    ix0, ix1 = _window(cx - ox, reach, cell_m, nx)
    iy0, iy1 = _window(cy - oy, reach, cell_m, ny)
    if ix0 > ix1 or iy0 > iy1:
        return
    dx = ox + np.arange(ix0, ix1 + 1) * cell_m - cx
    dy = oy + np.arange(iy0, iy1 + 1) * cell_m - cy
    dist = np.hypot(dy[:, None], dx[None, :])
    if blend_m > 0:
        t = np.clip((dist - radius_m) / blend_m, 0.0, 1.0)
        keep = t * t * (3.0 - 2.0 * t)  # weight of the original height
    else:
        keep = (dist > radius_m).astype(np.float64)
    window = heights[iy0 : iy1 + 1, ix0 : ix1 + 1]
    window[...] = np.where(keep >= 1.0, window, level + keep * (window - level))


# ----------------------------------------------------------------------------- helpers


def _check_rng(rng: object) -> None:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator (np.random.default_rng(seed)); got {rng!r}")


def _check_grid(n: int, cell_m: float) -> None:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 2 <= n <= _MAX_GRID_POINTS:
        raise ValueError(f"grid side n must be an integer in [2, {_MAX_GRID_POINTS}]; got {n!r}")
    check_range("cell_m", cell_m, 0.0, low_open=True)


def _check_perlin_resolution(config: PerlinConfig, cell_m: float) -> None:
    """Each lattice cell of the finest octave must span at least two grid cells (else aliasing)."""
    top = config.max_frequency_per_m
    if top * cell_m > 0.5:
        raise ValueError(
            "PerlinConfig.frequency_per_m * lacunarity**(octaves - 1) must be <= 0.5 / TerrainConfig.cell_m "
            f"= {0.5 / cell_m:g} [1/m] (two grid cells per lattice cell); got {top:g} from "
            f"frequency_per_m={config.frequency_per_m!r}, lacunarity={config.lacunarity!r}, "
            f"octaves={config.octaves!r}"
        )


def _window(centre: float, reach: float, cell_m: float, n: int) -> tuple[int, int]:
    """Inclusive index range of grid points within ``reach`` of ``centre`` along one axis."""
    lo = max(0, math.ceil((centre - reach) / cell_m))
    hi = min(n - 1, math.floor((centre + reach) / cell_m))
    return lo, hi


def _tapered_gaussian(d: NDArray[np.float64], sigma: float, edge: float) -> NDArray[np.float64]:
    """exp(-d^2 / 2 sigma^2), shifted to 0 at the window edge and rescaled to 1 at the peak."""
    return np.maximum(np.exp(-0.5 * (d / sigma) ** 2) - edge, 0.0) / (1.0 - edge)


def _fade(t: NDArray[np.float64]) -> NDArray[np.float64]:
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def _add_perlin_octave(heights: NDArray[np.float32], u: NDArray[np.float64], weight: float, rng) -> None:
    """heights += weight * Perlin(u[ix], u[iy]); ``u`` is the lattice coordinate of each grid line.

    The grid is regular, so lattice index, offset and fade are 1D per row and per column; only the
    gradient gather and the blend are 2D, done on row chunks.
    """
    n = heights.shape[0]
    cell = np.floor(u).astype(np.int64)
    t = u - cell
    lattice = int(cell[-1]) + 2
    angle = rng.uniform(0.0, 2.0 * math.pi, size=(lattice, lattice))
    gx = np.cos(angle).astype(F32)
    gy = np.sin(angle).astype(F32)
    tx = t.astype(F32)[None, :]
    tx1 = tx - F32(1.0)
    fx = _fade(t).astype(F32)[None, :]
    w = F32(weight)
    rows = max(1, _PERLIN_CHUNK_CELLS // n)
    for r0 in range(0, n, rows):
        r1 = min(n, r0 + rows)
        iy = cell[r0:r1]
        ty = t[r0:r1].astype(F32)[:, None]
        ty1 = ty - F32(1.0)
        fy = _fade(t[r0:r1]).astype(F32)[:, None]
        # gradients of the four corners, gathered row then column: (rows, n) each
        gx0, gy0 = gx[iy][:, cell], gy[iy][:, cell]
        gx1, gy1 = gx[iy][:, cell + 1], gy[iy][:, cell + 1]
        n00 = gx0 * tx + gy0 * ty
        n10 = gx1 * tx1 + gy1 * ty
        gx0, gy0 = gx[iy + 1][:, cell], gy[iy + 1][:, cell]
        gx1, gy1 = gx[iy + 1][:, cell + 1], gy[iy + 1][:, cell + 1]
        n01 = gx0 * tx + gy0 * ty1
        n11 = gx1 * tx1 + gy1 * ty1
        n00 += fx * (n10 - n00)
        n01 += fx * (n11 - n01)
        n00 += fy * (n01 - n00)
        heights[r0:r1] += w * n00


def _bilinear(h: NDArray[np.float32], cell_m: float, ox: float, oy: float, x: float, y: float) -> float:
    """Bilinear height at (x, y), clamped to the map (as :func:`navrl.worlds.terrain.bilinear_at`)."""
    ny, nx = h.shape
    fx = min(max((x - ox) / cell_m, 0.0), nx - 1.0)
    fy = min(max((y - oy) / cell_m, 0.0), ny - 1.0)
    ix, iy = min(int(fx), nx - 2), min(int(fy), ny - 2)
    tx, ty = fx - ix, fy - iy
    row0 = float(h[iy, ix]) * (1 - tx) + float(h[iy, ix + 1]) * tx
    row1 = float(h[iy + 1, ix]) * (1 - tx) + float(h[iy + 1, ix + 1]) * tx
    return row0 * (1 - ty) + row1 * ty
