"""Learning curves of training runs: return, success rate and loss against environment steps.

One figure, three panels, one line per run, as seed 002's Figures 4.1, 4.3 and 4.5 compare SAC
and PPO. Each run folder holds a ``progress.csv`` as SB3's CSV logger (or ``navrl train``) writes
it: a header of keys such as ``time/total_timesteps``, ``rollout/ep_rew_mean``,
``rollout/success_rate``, ``train/loss``, ``eval/success_rate``, then one row per log dump;
a key missing in a row is an empty cell (evaluation rows, for instance, carry no rollout keys).
Figures use matplotlib's object-oriented API and matplotlib is imported inside the functions.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from matplotlib.axes import Axes

STEPS = "time/total_timesteps"
RETURN = "rollout/ep_rew_mean"
SUCCESS = "rollout/success_rate"
EVAL_SUCCESS = "eval/success_rate"
LOSSES = ("train/loss", "train/value_loss", "train/critic_loss")
"""Loss columns in order of preference: PPO / A2C's total loss, else their value loss, else SAC's critic loss."""


def read_progress(path: str | os.PathLike[str]) -> dict[str, NDArray[np.float64]]:
    """The columns of an SB3 ``progress.csv`` as float arrays; empty or non-numeric cells are NaN.

    A run folder may be given instead of the file. Raises ``ValueError`` when the file does not
    exist or has no ``time/total_timesteps`` column.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "progress.csv"
    if not path.is_file():
        raise ValueError(f"no training log at {path} (a run folder should hold the progress.csv SB3 writes)")
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0] if rows else []
    if STEPS not in header:
        raise ValueError(f"{path} has no {STEPS!r} column; its columns are {header}")
    columns: dict[str, NDArray[np.float64]] = {}
    for j, key in enumerate(header):
        columns[key] = np.array([_number(row[j]) if j < len(row) else np.nan for row in rows[1:]], np.float64)
    return columns


def plot_runs(
    run_dirs: Sequence[str | os.PathLike[str]],
    out: str | os.PathLike[str],
    labels: Sequence[str] | None = None,
    *,
    title: str | None = None,
) -> Path:
    """Draw the learning curves of ``run_dirs`` into one figure saved at ``out``; returns ``out``.

    Panels, all against ``time/total_timesteps``: mean episode return (``rollout/ep_rew_mean``);
    success rate (``rollout/success_rate`` as a line, ``eval/success_rate`` as markers of the same
    colour where logged); loss (the first of :data:`LOSSES` the run logged, named in the legend).
    ``labels`` name the runs (default: the folder names). The image format follows the suffix of
    ``out`` (PNG, PDF, SVG, ...); the file is written atomically.
    """
    from matplotlib.figure import Figure

    from navrl.viz.terrain_plot import save_figure

    if not run_dirs:
        raise ValueError("plot_runs needs at least one run folder")
    dirs = [Path(d) for d in run_dirs]
    if labels is None:
        labels = [d.resolve().name for d in dirs]
    elif len(labels) != len(dirs):
        raise ValueError(f"plot_runs got {len(labels)} labels for {len(dirs)} run folders")
    runs = [read_progress(d) for d in dirs]  # all checked before drawing anything

    fig = Figure(figsize=(15.0, 4.2), layout="constrained")
    ax_return, ax_success, ax_loss = fig.subplots(1, 3, sharex=True)
    for i, (run, label) in enumerate(zip(runs, labels, strict=True)):
        color = f"C{i % 10}"
        _line(ax_return, run, RETURN, color=color, label=label)
        _line(ax_success, run, SUCCESS, color=color, label=f"{label} (rollout)")
        _line(
            ax_success,
            run,
            EVAL_SUCCESS,
            color=color,
            label=f"{label} (eval)",
            marker="o",
            markersize=4,
            linestyle=":",
            linewidth=0.8,
        )
        loss = next((k for k in LOSSES if k in run and np.isfinite(run[k]).any()), None)
        if loss is not None:
            _line(ax_loss, run, loss, color=color, label=f"{label} ({loss.removeprefix('train/')})")

    ax_return.set_ylabel("mean episode return")
    ax_success.set_ylabel("success rate")
    ax_success.set_ylim(-0.03, 1.03)
    ax_loss.set_ylabel("training loss")
    for ax, name in ((ax_return, "Episode return"), (ax_success, "Success rate"), (ax_loss, "Loss")):
        ax.set_title(name)
        ax.set_xlabel("environment steps")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small")
        else:
            ax.text(0.5, 0.5, "not logged", transform=ax.transAxes, ha="center", va="center", color="0.5")
    if title is not None:
        fig.suptitle(title)
    return save_figure(fig, out)


def _line(ax: Axes, run: dict[str, NDArray[np.float64]], key: str, **style: object) -> None:
    """Plot column ``key`` of ``run`` against steps, skipping rows where either is missing."""
    if key not in run:
        return
    x, y = run[STEPS], run[key]
    keep = np.isfinite(x) & np.isfinite(y)
    if keep.any():
        ax.plot(x[keep], y[keep], **style)  # type: ignore[arg-type]


def _number(cell: str) -> float:
    try:
        return float(cell)
    except ValueError:  # "" for a key missing in that row; text a run logged under a numeric key
        return float("nan")
