"""Plots of terrain heightmaps: an elevation heatmap (as seed 003, Fig. 1) and a slope histogram.

Figures are built with matplotlib's object-oriented API (no pyplot state), so they work headless
and in threads. matplotlib is imported inside the functions: importing this module is cheap.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from navrl.worlds.terrain import Terrain

MAX_IMAGE_PX = 1000
"""Longest side of the image drawn by :func:`plot_terrain` [px]; larger maps are strided down."""
SAVE_DPI = 120
"""Resolution of saved figures [dots per inch]."""


def plot_terrain(
    terrain: Terrain,
    ax: Axes | None = None,
    *,
    cmap: str = "viridis",
    title: str | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Figure:
    """Heatmap of ``terrain``'s heights [m] over x, y [m], with a colour bar; returns the figure.

    Draws into ``ax`` when given, else into a new figure. Maps larger than ``MAX_IMAGE_PX`` a
    side are shown at every k-th grid point (k the smallest stride that fits). ``cmap`` should be
    perceptually uniform (viridis, cividis, magma, ...) so colour differences read as height
    differences. With ``path`` the figure is also saved there (format from the suffix).
    """
    fig, ax = _figure_and_axes(ax, figsize=(6.4, 5.2))
    ny, nx = terrain.shape
    stride = max(1, math.ceil(max(nx, ny) / MAX_IMAGE_PX))
    image = terrain.heights[::stride, ::stride]
    x0, _, y0, _ = terrain.extent
    step = stride * terrain.cell_m
    # grid points are pixel centres: the image spans half a (strided) cell beyond them
    extent = (
        x0 - step / 2,
        x0 + (image.shape[1] - 0.5) * step,
        y0 - step / 2,
        y0 + (image.shape[0] - 0.5) * step,
    )
    im = ax.imshow(image, origin="lower", extent=extent, cmap=cmap, interpolation="nearest")
    ax.figure.colorbar(im, ax=ax, label="height [m]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    if title is not None:
        ax.set_title(title)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_slope_histogram(
    terrain: Terrain,
    ax: Axes | None = None,
    path: str | os.PathLike[str] | None = None,
    *,
    limit_deg: float = 60.0,
) -> Figure:
    """Histogram of the grid-point slopes of ``terrain`` [deg], with the safety limit marked.

    Bars are the share of grid points per 1-degree bin [%] on a log scale (the steep tail is
    rare but decides safety); the vertical line is ``limit_deg`` (60 deg: the roll / pitch
    safety limit) and the legend gives the share of grid points beyond it.
    """
    fig, ax = _figure_and_axes(ax, figsize=(6.4, 4.0))
    slope = np.degrees(terrain.grid_slope())
    counts, edges = np.histogram(slope, bins=np.arange(0.0, 91.0, 1.0))
    share = 100.0 * counts / slope.size
    ax.stairs(share, edges, fill=True, alpha=0.8, label="grid points")
    beyond = 100.0 * float((slope > limit_deg).mean())
    ax.axvline(
        limit_deg,
        color="tab:red",
        linestyle="--",
        label=f"safety limit {limit_deg:g}° ({beyond:.2g} % beyond)",
    )
    ax.set_xlim(0.0, 90.0)
    # log scale: the steep tail that matters for safety is orders of magnitude below the mode
    ax.set_yscale("log")
    if share.any():
        ax.set_ylim(0.5 * share[share > 0].min(), 2.0 * share.max())
    ax.set_xlabel("slope [deg]")
    ax.set_ylabel("grid points [%]")
    ax.legend(loc="upper right")
    if path is not None:
        save_figure(fig, path)
    return fig


def save_figure(fig: Figure, path: str | os.PathLike[str], dpi: int = SAVE_DPI) -> Path:
    """Save ``fig`` to ``path`` atomically: write a temporary file in the same folder, then rename.

    A reader never sees a half-written file, and an interrupted save leaves the old file intact.
    """
    import io

    from navrl.core.io import atomic_write_bytes

    path = Path(path)
    buffer = io.BytesIO()
    fig.savefig(buffer, format=path.suffix.lstrip(".").lower() or "png", dpi=dpi)
    atomic_write_bytes(path, buffer.getvalue())
    return path


def _figure_and_axes(ax: Axes | None, figsize: tuple[float, float]) -> tuple[Figure, Axes]:
    from matplotlib.figure import Figure

    if ax is not None:
        # ax.figure is the (sub)figure holding ax; .figure of that is the root, which saves
        return ax.figure.figure, ax
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()
