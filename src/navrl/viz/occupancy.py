"""RGB frames of an occupancy-grid world as in seed 002's Figure 3.1: grid, obstacles, robot arrow, beams.

Pure numpy (no figure objects), so ``render()`` stays cheap enough for videos of every step.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray

_WHITE = (255, 255, 255)
_GRID = (225, 225, 225)
_OBSTACLE = (40, 80, 200)
_BEAM = (220, 30, 30)
_TRAIL = (120, 120, 120)
_GOAL = (30, 160, 60)
_ROBOT = (0, 0, 0)


def render_occupancy(
    grid: NDArray[np.uint8],
    bounds: tuple[float, float, float, float],
    *,
    pose: NDArray[np.float64],
    goal: NDArray[np.float64],
    goal_tolerance: float,
    ranges: NDArray[np.float32],
    beam_angles: NDArray[np.float64],
    max_range: float,
    trail: NDArray[np.float64],
    pixels_per_cell: int = 4,
) -> NDArray[np.uint8]:
    """A ``(H, W, 3)`` uint8 frame, +y up. Beams end at their hit, or at ``max_range`` where they hit nothing."""
    ny, nx = grid.shape
    p = pixels_per_cell
    img = np.empty((ny * p, nx * p, 3), np.uint8)
    img[:] = _WHITE
    img[::p, :] = _GRID
    img[:, ::p] = _GRID
    occupied = np.kron(grid[::-1] != 0, np.ones((p, p), bool))
    img[occupied] = _OBSTACLE
    x0, _y0, x1, y1 = bounds
    scale = nx * p / (x1 - x0)  # [px/m]

    def to_px(x: NDArray[np.float64], y: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        col = np.floor((np.asarray(x) - x0) * scale).astype(np.int64)
        row = np.floor((y1 - np.asarray(y)) * scale).astype(np.int64)
        return row, col

    def put(rows: NDArray[np.int64], cols: NDArray[np.int64], colour: tuple[int, int, int]) -> None:
        ok = (rows >= 0) & (rows < img.shape[0]) & (cols >= 0) & (cols < img.shape[1])
        img[rows[ok], cols[ok]] = colour

    def segment(a: tuple[float, float], b: tuple[float, float], colour: tuple[int, int, int]) -> None:
        steps = max(2, int(2 * scale * math.hypot(b[0] - a[0], b[1] - a[1])))
        t = np.linspace(0.0, 1.0, steps)
        put(*to_px(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])), colour)

    x, y, theta = (float(v) for v in pose)
    for d, alpha in zip(ranges, beam_angles, strict=True):
        length = float(d) if d >= 0 else max_range
        segment((x, y), (x + length * math.cos(theta + alpha), y + length * math.sin(theta + alpha)), _BEAM)
    if len(trail) > 1:
        for a, b in itertools.pairwise(trail):
            segment((float(a[0]), float(a[1])), (float(b[0]), float(b[1])), _TRAIL)
    # goal: a filled disc of the success radius
    rr, cc = np.mgrid[0 : img.shape[0], 0 : img.shape[1]]
    goal_row, goal_col = (y1 - float(goal[1])) * scale, (float(goal[0]) - x0) * scale
    img[(rr - goal_row) ** 2 + (cc - goal_col) ** 2 <= (goal_tolerance * scale) ** 2] = _GOAL
    # robot: an arrow (shaft and head) along the heading, 1.5 m long
    head = (x + 1.5 * math.cos(theta), y + 1.5 * math.sin(theta))
    segment((x, y), head, _ROBOT)
    for side in (-1, 1):
        back = theta + math.pi - side * 0.5
        segment(head, (head[0] + 0.6 * math.cos(back), head[1] + 0.6 * math.sin(back)), _ROBOT)
    return img
