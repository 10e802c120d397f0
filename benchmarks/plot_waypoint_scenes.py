"""Figures of seed 004's worlds (issue 18): the *Viktoria* office and the nine toy mazes, from above.

Run: ``.venv/bin/python benchmarks/plot_waypoint_scenes.py [--out results/waypoint-scenes]`` (a few seconds).

Writes ``office-labels.png`` (variant 0's labels, navrl's floor-plan plot), ``office-heights.png``
(heights of variant 0, with the code's valid-target aisles and target box, and of variant 1),
``toy-mazes.png`` (the code's six training and three validation layouts, walls and start points,
with their free cells at flight level) and ``generated-mazes.png`` (worlds 0-8 of the default
:class:`~navrl.worlds.waypoint_mazes.MazeConfig`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from numpy.typing import NDArray

from navrl.viz.floorplan_plot import SAVE_DPI, plot_floorplan
from navrl.worlds.floorplan import FloorPlan
from navrl.worlds.waypoint_scenes import (
    OFFICE_AISLES,
    OFFICE_TARGET_BOX,
    TOY_MAZES,
    TOY_MAZES_TRAIN,
    MazeConfig,
    generate_maze,
    maze_free_cells,
    toy_maze,
    toy_maze_code_index,
    toy_maze_starts,
    viktoria_office,
)


def _heights(ax: Axes, plan: FloorPlan, title: str) -> AxesImage:
    x0, y0, x1, y1 = plan.bounds_m
    im = ax.imshow(plan.heights, origin="lower", extent=(x0, x1, y0, y1), cmap="viridis", vmin=0.0,
                   vmax=plan.ceiling_m, interpolation="nearest")  # fmt: skip
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return im


def office_figures(out: Path) -> None:
    plot_floorplan(viktoria_office(0), flight_height_m=1.0, title="viktoria-0: semantic labels (pale: below 1 m)",
                   path=out / "office-labels.png")  # fmt: skip
    fig = Figure(figsize=(9.0, 8.0), layout="constrained")
    for k, ax in enumerate(fig.subplots(2, 1)):
        p = viktoria_office(k)
        note = ", the code's valid-target aisles (red) and target box (dashed)" if k == 0 else " (a perturbed variant)"
        im = _heights(ax, p, f"{p.name}: heights [m]{note}")
        if k == 0:
            for xa, ya, xb, yb, _ in OFFICE_AISLES:
                ax.plot([xa, xb], [ya, yb], color="red", lw=1.2)
            bx0, bx1, by0, by1 = OFFICE_TARGET_BOX
            ax.plot([bx0, bx1, bx1, bx0, bx0], [by0, by0, by1, by1, by0], "w--", lw=0.8)
        fig.colorbar(im, ax=ax, fraction=0.03, pad=0.01)
    fig.savefig(out / "office-heights.png", dpi=SAVE_DPI)


def mazes_figure(path: Path, plans: list[FloorPlan], titles: list[str], starts: list[NDArray[np.float64]]) -> None:
    fig = Figure(figsize=(11.0, 11.5), layout="constrained")
    axes = fig.subplots(3, 3)
    for ax, plan, title, pts in zip(axes.ravel(), plans, titles, starts, strict=True):
        _heights(ax, plan, title)
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], "r.", ms=5)
    fig.savefig(path, dpi=SAVE_DPI)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/waypoint-scenes"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    office_figures(args.out)
    toys = [toy_maze(name) for name in TOY_MAZES]
    titles = [
        f"{name} ({'train' if name in TOY_MAZES_TRAIN else 'val'}, code {toy_maze_code_index(name)}): "
        f"{maze_free_cells(p):,} free"
        for name, p in zip(TOY_MAZES, toys, strict=True)
    ]
    mazes_figure(args.out / "toy-mazes.png", toys, titles, [toy_maze_starts(n) for n in TOY_MAZES])
    gen = [generate_maze(MazeConfig(), k) for k in range(9)]
    mazes_figure(args.out / "generated-mazes.png", gen, [f"{p.name}: {maze_free_cells(p):,} free" for p in gen],
                 [np.zeros((0, 2)) for _ in gen])  # fmt: skip
    print(f"wrote {args.out}/office-labels.png, office-heights.png, toy-mazes.png, generated-mazes.png")


if __name__ == "__main__":
    main()
