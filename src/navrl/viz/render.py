"""RGB frames of a navigation episode: terrain heatmap, reward rings, goal, vehicle, trail."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from navrl.viz.sensing import Sensed
from navrl.worlds.terrain import Terrain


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

    Terrain heights as a heatmap (perceptually uniform ``cmap``), the reward rings in white, the
    goal's success radius in red, the trail in orange and the vehicle as a white arrow; ``sensed``
    (:func:`navrl.viz.sensing.sensed`): the lidar's rays and the patch's outline in orange.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon

    x0, x1, y0, y1 = terrain.extent
    half = max(float(ring_radii.max()), float(np.hypot(*(pose[:2] - goal))) + 3.0, 5.0)
    cx, cy = float(goal[0]), float(goal[1])
    wx0, wx1 = max(x0, cx - half), min(x1, cx + half)
    wy0, wy1 = max(y0, cy - half), min(y1, cy + half)
    i0, i1 = int((wy0 - y0) / terrain.cell_m), int(np.ceil((wy1 - y0) / terrain.cell_m)) + 1
    j0, j1 = int((wx0 - x0) / terrain.cell_m), int(np.ceil((wx1 - x0) / terrain.cell_m)) + 1
    stride = max(1, (i1 - i0) // size_px)
    image = terrain.heights[i0:i1:stride, j0:j1:stride]

    dpi = 100
    fig = Figure(figsize=(size_px / dpi, size_px / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.imshow(image, origin="lower", extent=(wx0, wx1, wy0, wy1), cmap=cmap, interpolation="nearest")
    for r in ring_radii:
        ax.add_patch(Circle((cx, cy), r, fill=False, color="white", lw=0.6, alpha=0.5))
    ax.add_patch(Circle((cx, cy), goal_tolerance, color="red", alpha=0.8))
    if sensed is not None:
        from matplotlib.collections import LineCollection

        if len(sensed.rays):
            ax.add_collection(LineCollection(list(sensed.rays), colors="orange", linewidths=0.5, alpha=0.7))
        for outline in sensed.outlines:
            ax.add_patch(Polygon(outline, closed=True, fill=False, ec="orange", lw=1.0))
    if len(trail) > 1:
        ax.plot(trail[:, 0], trail[:, 1], color="orange", lw=1.2)
    length, width = footprint
    scale = max(1.0, half / 15.0)  # keep the vehicle visible on large windows
    c, s = np.cos(pose[2]), np.sin(pose[2])
    body = np.array([[length, 0.0], [-length / 2, width / 2 + 0.2], [-length / 2, -width / 2 - 0.2]]) * scale
    ax.add_patch(Polygon(pose[:2] + body @ np.array([[c, s], [-s, c]]), color="white", ec="black", lw=0.8))
    ax.set_xlim(cx - half, cx + half)  # a square window; what lies off the map shows dark grey
    ax.set_ylim(cy - half, cy + half)
    ax.set_facecolor("0.25")
    ax.set_xticks([])
    ax.set_yticks([])
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
