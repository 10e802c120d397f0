"""RGB frames of a navigation episode: terrain heatmap, reward rings, goal, vehicle, trail, what it senses.

Pure numpy (the colour map is matplotlib's, read once as a lookup table), so a frame costs a few
milliseconds and ``navrl eval --video`` can render every step of a 1,500-step episode.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from numpy.typing import NDArray

from navrl.viz.sensing import RAY, Sensed, draw_segments
from navrl.worlds.terrain import Terrain

_OFF_MAP = 64  # grey of what lies off the map (matplotlib's "0.25")
_TRAIL = (255, 165, 0)
_GOAL = (230, 20, 20)


@cache
def _lut(cmap: str) -> NDArray[np.uint8]:
    """(256, 3) uint8 colours of a matplotlib colour map."""
    import matplotlib

    return (matplotlib.colormaps[cmap](np.linspace(0.0, 1.0, 256))[:, :3] * 255).round().astype(np.uint8)


def render_navigation(
    terrain: Terrain,
    *,
    pose: NDArray[np.float64],
    goal: NDArray[np.float64],
    trail: NDArray[np.float64],
    ring_radii: NDArray[np.float64],
    goal_tolerance: float,
    footprint: tuple[float, float],
    size_px: int = 480,
    cmap: str = "viridis",
    sensed: Sensed | None = None,
) -> NDArray[np.uint8]:
    """A ``(size_px, size_px, 3)`` uint8 frame of the square window around the goal that holds the vehicle.

    Terrain heights as a heatmap (perceptually uniform ``cmap``, scaled to the window's heights),
    the reward rings in white, the goal's success radius in red, the trail in orange, the vehicle
    as a white arrow; ``sensed`` (:func:`navrl.viz.sensing.sensed`): the lidar's rays and the
    patch's outline in orange. What lies off the map is dark grey.
    """
    x0, x1, y0, y1 = terrain.extent
    half = max(float(ring_radii.max()), float(np.hypot(*(pose[:2] - goal))) + 3.0, 5.0)
    cx, cy = float(goal[0]), float(goal[1])
    mpp = 2.0 * half / size_px  # [m/px]
    centres = (np.arange(size_px) + 0.5) * mpp
    xs, ys = cx - half + centres, cy + half - centres  # columns left to right, rows top to bottom
    ix = np.floor((xs - x0) / terrain.cell_m).astype(np.int64)
    iy = np.floor((ys - y0) / terrain.cell_m).astype(np.int64)
    ny, nx = terrain.heights.shape
    okx, oky = (ix >= 0) & (ix < nx) & (xs <= x1), (iy >= 0) & (iy < ny) & (ys <= y1)
    img = np.full((size_px, size_px, 3), _OFF_MAP, np.uint8)
    if okx.any() and oky.any():
        h = terrain.heights[np.ix_(iy[oky], ix[okx])]
        lo, hi = float(h.min()), float(h.max())
        level = np.zeros(h.shape, np.int64) if hi <= lo else ((h - lo) / (hi - lo) * 255).astype(np.int64)
        img[np.ix_(oky, okx)] = _lut(cmap)[np.clip(level, 0, 255)]
    d = np.hypot(xs[None, :] - cx, ys[:, None] - cy)
    radii = np.sort(np.asarray(ring_radii, np.float64))
    k = np.clip(np.searchsorted(radii, d), 1, len(radii) - 1) if len(radii) > 1 else np.zeros(d.shape, np.int64)
    gap = np.minimum(np.abs(d - radii[k - 1]), np.abs(d - radii[k])) if len(radii) > 1 else np.abs(d - radii[0])
    ring = gap < 0.6 * mpp  # within ~1 px of the nearest ring
    img[ring] = (img[ring].astype(np.uint16) + 255) // 2  # white at half opacity
    img[d <= max(goal_tolerance, 2.0 * mpp)] = _GOAL

    def to_px(xy: NDArray[np.float64]) -> NDArray[np.float64]:
        """(..., 2) world (x, y) -> (..., 2) pixel (row, col)."""
        return np.stack([(cy + half - xy[..., 1]) / mpp, (xy[..., 0] - cx + half) / mpp], axis=-1)

    if len(trail) > 1:
        path = to_px(np.asarray(trail, np.float64))
        draw_segments(img, path[:-1], path[1:], _TRAIL)
    length, width = footprint
    scale = max(1.0, half / 15.0)  # keep the vehicle visible on large windows
    c, s = np.cos(pose[2]), np.sin(pose[2])
    body = np.array([[length, 0.0], [-length / 2, width / 2 + 0.2], [-length / 2, -width / 2 - 0.2]]) * scale
    _triangle(img, to_px(pose[:2] + body @ np.array([[c, s], [-s, c]])))
    if sensed is not None:  # over the vehicle, whose drawn size grows with the window and would hide short rays
        if len(sensed.rays):
            draw_segments(img, to_px(sensed.rays[:, 0]), to_px(sensed.rays[:, 1]), RAY)
        for outline in sensed.outlines:
            corners = to_px(outline)
            draw_segments(img, corners, np.roll(corners, -1, axis=0), RAY)
    return img


def _triangle(img: NDArray[np.uint8], corners: NDArray[np.float64]) -> None:
    """A white triangle with a black edge; ``corners`` (3, 2) pixel (row, col)."""
    r0, c0 = np.floor(corners.min(axis=0)).astype(int)
    r1, c1 = np.ceil(corners.max(axis=0)).astype(int) + 1
    r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1, img.shape[0]), min(c1, img.shape[1])
    if r0 < r1 and c0 < c1:
        rr, cc = np.mgrid[r0:r1, c0:c1] + 0.5
        sides = []
        for k in range(3):
            (ar, ac), (br, bc) = corners[k], corners[(k + 1) % 3]
            sides.append((bc - ac) * (rr - ar) - (br - ar) * (cc - ac))
        inside = np.all([si >= 0 for si in sides], axis=0) | np.all([si <= 0 for si in sides], axis=0)
        img[r0:r1, c0:c1][inside] = 255
    draw_segments(img, corners, np.roll(corners, -1, axis=0), (0, 0, 0))
