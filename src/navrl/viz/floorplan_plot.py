"""Plots of office floor plans (:mod:`navrl.worlds.floorplan`): semantic labels from above, with the ground truth.

Cells above the flight height are drawn full colour, lower furniture paler, bare floor white; the
coverage ground truth (:func:`~navrl.worlds.floorplan.reachable_cells`) can be outlined on its 0.4 m
grid. Figures use matplotlib's object-oriented API (no pyplot state); matplotlib is imported inside
the function, so importing this module is cheap.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from navrl.worlds.floorplan import FLOOR, SEMANTIC_CLASSES, FloorPlan

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

SAVE_DPI = 120
"""Resolution of saved figures [dots per inch]."""


def plot_floorplan(
    plan: FloorPlan,
    ax: Axes | None = None,
    *,
    flight_height_m: float = 1.8,
    reachable: NDArray[np.bool_] | None = None,
    title: str | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Figure:
    """``plan``'s labels over x, y [m] with a legend of the classes present; returns the figure.

    ``reachable`` (bool on a coarser grid that tiles the plan) is shaded light green. Draws into ``ax``
    when given, else into a new figure; saves to ``path`` when given.
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    if ax is None:
        fig = Figure(figsize=(7.0, 7.0 * plan.shape[0] / plan.shape[1] + 0.8))
        ax = fig.add_subplot()
    else:
        fig = ax.get_figure()  # type: ignore[assignment]
    palette = [colormaps[name](i)[:3] for name in ("tab20", "tab20b", "tab20c") for i in range(20)]
    colours = np.array([palette[k % len(palette)] for k in range(len(SEMANTIC_CLASSES))])
    colours[SEMANTIC_CLASSES.index("wall")] = (0.25, 0.25, 0.25)
    colours[SEMANTIC_CLASSES.index("door")] = (0.85, 0.1, 0.1)
    rgb = colours[plan.labels]
    low = (plan.heights > 0) & (plan.heights < flight_height_m)
    rgb[low] = 0.45 * rgb[low] + 0.55
    rgb[plan.labels == FLOOR] = 1.0
    if reachable is not None:
        k = plan.shape[0] // reachable.shape[0]
        fine = np.kron(reachable, np.ones((k, k), bool))
        rgb[fine & (plan.labels == FLOOR)] = (0.85, 0.95, 0.85)
    x0, y0, x1, y1 = plan.bounds_m
    ax.imshow(rgb, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest")
    present = [k for k in np.unique(plan.labels).tolist() if k != FLOOR]
    ax.legend(
        handles=[Patch(color=colours[k], label=SEMANTIC_CLASSES[k]) for k in present],
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=7,
        frameon=False,
    )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title if title is not None else plan.name)
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=SAVE_DPI)
    return fig
