"""Reports of evaluations: the seeds' tables, in the terminal, as CSV and Markdown, with plots.

- Seed 000's Table I: per method, success % and average planning time per decision [s].
- Seed 003's Tables I-II: per method and metric, mean / std / min / median / max.

:func:`write_report` saves, into one run folder: ``episodes.jsonl`` (one record per case and
method), ``summary_seed000.csv|md``, ``summary_seed003.csv|md``, ``results.json``,
``success.png`` (success rate per method) and ``trajectories.png`` (every method's path over the
terrain for the first few cases). Methods that see the whole map are marked "(full map)".
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from navrl.core.io import atomic_write_json, atomic_write_text
from navrl.eval.evaluate import Evaluation

SEED003_METRICS = (
    ("success", "success (%)", 100.0),
    ("travelled_distance_m", "distance travelled (m)", 1.0),
    ("planned_distance_m", "planned distance (m)", 1.0),
    ("time_s", "time (s)", 1.0),
    ("steps", "steps", 1.0),
    ("average_speed_mps", "average speed (m/s)", 1.0),
    ("decision_time_s", "planning time per decision (s)", 1.0),
)


def label(ev: Evaluation) -> str:
    return f"{ev.method} ({ev.sensing})" + (" (full map)" if ev.privileged else "")


def seed000_table(evaluations: Sequence[Evaluation]) -> list[dict[str, Any]]:
    """Rows of seed 000's Table I: approach, success %, average planning time per decision."""
    rows = []
    for ev in evaluations:
        rows.append(
            {
                "approach": label(ev),
                "success_pct": 100.0 * float(np.mean([r.success for r in ev.records])),
                "avg_planning_time_s": float(np.mean([r.decision_time_s for r in ev.records])),
                "cases": len(ev.records),
                **{
                    f"{o}_pct": 100.0 * float(np.mean([r.outcome == o for r in ev.records]))
                    for o in ("tip_over", "off_map", "timeout", "stuck")
                },
            }
        )
    return rows


def seed003_table(evaluations: Sequence[Evaluation]) -> list[dict[str, Any]]:
    """Rows of seed 003's tables: method, metric, mean, std, min, median, max."""
    rows = []
    for ev in evaluations:
        for key, name, scale in SEED003_METRICS:
            values = np.array([float(getattr(r, key)) for r in ev.records]) * scale
            rows.append(
                {
                    "method": label(ev),
                    "metric": name,
                    "mean": float(values.mean()),
                    "std": float(values.std()),
                    "min": float(values.min()),
                    "median": float(np.median(values)),
                    "max": float(values.max()),
                }
            )
    return rows


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 1e-2 and v != 0 else f"{v:.2f}"
    return str(v)


def markdown(rows: list[dict[str, Any]], headers: dict[str, str]) -> str:
    lines = ["| " + " | ".join(headers.values()) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(_fmt(r[k]) for k in headers) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def csv_text(rows: list[dict[str, Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


SEED000_HEADERS = {
    "approach": "Approach",
    "success_pct": "Success (%)",
    "avg_planning_time_s": "Avg planning time (s)",
    "tip_over_pct": "Tip-over (%)",
    "off_map_pct": "Off map (%)",
    "timeout_pct": "Timeout (%)",
    "stuck_pct": "Stuck (%)",
}
SEED003_HEADERS = {k: k for k in ("method", "metric", "mean", "std", "min", "median", "max")}


def print_tables(evaluations: Sequence[Evaluation], title: str, *, seed003: bool = True) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    if not console.is_terminal:
        console = Console(width=140)
    t1 = Table(title=f"{title}: success and planning time per decision (seed 000, Table I)")
    for h in SEED000_HEADERS.values():
        t1.add_column(h, justify="right")
    for r in seed000_table(evaluations):
        t1.add_row(*(_fmt(r[k]) for k in SEED000_HEADERS))
    console.print(t1)
    console.print("Planning time: wall clock of one batched act() over all unfinished cases, divided by their number.")
    if any(ev.privileged for ev in evaluations):
        console.print("(full map): the method sees the whole terrain map; every other method only senses locally.")
    if not seed003:
        return
    t2 = Table(title=f"{title}: per metric (seed 003, Tables I-II)")
    for h in SEED003_HEADERS.values():
        t2.add_column(h, justify="right")
    for r in seed003_table(evaluations):
        t2.add_row(*(_fmt(r[k]) for k in SEED003_HEADERS))
    console.print(t2)


def write_report(
    out: str | Path,
    evaluations: Sequence[Evaluation],
    *,
    test_set: Any,
    command: str,
    terrain_of: Any = None,
) -> Path:
    """Write the run folder (see the module docstring); ``terrain_of(world)`` gives plot backgrounds."""
    out = Path(out)
    lines = [json.dumps({"sensing": ev.sensing, **r.as_dict()}) for ev in evaluations for r in ev.records]
    atomic_write_text(out / "episodes.jsonl", "\n".join(lines) + "\n")
    t1, t3 = seed000_table(evaluations), seed003_table(evaluations)
    atomic_write_text(out / "summary_seed000.csv", csv_text(t1))
    atomic_write_text(out / "summary_seed003.csv", csv_text(t3))
    note = (
        f"Test set `{test_set.name}` ({len(test_set.cases)} cases). Regenerate with:\n\n    {command}\n\n"
        "Planning time per decision: wall clock of one batched `act()` over all unfinished cases, divided by\n"
        "their number. Methods marked (full map) see the whole terrain map; the others sense locally.\n\n"
    )
    atomic_write_text(out / "summary_seed000.md", note + markdown(t1, SEED000_HEADERS))
    atomic_write_text(out / "summary_seed003.md", note + markdown(t3, SEED003_HEADERS))
    atomic_write_json(
        out / "results.json", {"test_set": test_set.name, "command": command, "seed000": t1, "seed003": t3}
    )
    _plot_success(out / "success.png", t1)
    if terrain_of is not None and any(ev.trajectories for ev in evaluations):
        _plot_trajectories(out / "trajectories.png", evaluations, test_set, terrain_of)
    return out


def _save(fig: Any, path: Path) -> None:
    from navrl.viz.terrain_plot import save_figure

    save_figure(fig, path, dpi=110)


def _plot_success(path: Path, rows: list[dict[str, Any]]) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(max(4.0, 1.3 * len(rows)), 3.6), layout="constrained")
    ax = fig.add_subplot()
    names = [r["approach"].replace(" (", "\n(") for r in rows]
    bars = ax.bar(names, [r["success_pct"] for r in rows], color="tab:blue")
    ax.bar_label(bars, fmt="%.0f")
    ax.set_ylim(0, 105)
    ax.set_ylabel("success (%)")
    ax.tick_params(axis="x", labelsize=7)
    _save(fig, path)


def _plot_trajectories(path: Path, evaluations: Sequence[Evaluation], test_set: Any, terrain_of: Any) -> None:
    from matplotlib.figure import Figure

    cases = sorted(set().union(*(ev.trajectories for ev in evaluations)))[:4]
    fig = Figure(figsize=(4.2 * len(cases), 4.4), layout="constrained")
    axes = fig.subplots(1, len(cases), squeeze=False)[0]
    colors = ["tab:orange", "tab:red", "white", "tab:purple", "tab:cyan", "black", "tab:green"]
    for ax, k in zip(axes, cases, strict=True):
        case = test_set.cases[k]
        terrain = terrain_of(case.world)
        start, goal = np.array(case.start[:2]), np.array(case.goal)
        centre, half = (start + goal) / 2, max(np.linalg.norm(goal - start) / 2 + 6.0, 8.0)
        x0, _, y0, _ = terrain.extent
        i0, i1 = (int(max(0, (centre[1] - half - y0) / terrain.cell_m)), int((centre[1] + half - y0) / terrain.cell_m))
        j0, j1 = (int(max(0, (centre[0] - half - x0) / terrain.cell_m)), int((centre[0] + half - x0) / terrain.cell_m))
        patch = terrain.heights[i0:i1, j0:j1]
        ext = (x0 + j0 * terrain.cell_m, x0 + (j0 + patch.shape[1]) * terrain.cell_m,
               y0 + i0 * terrain.cell_m, y0 + (i0 + patch.shape[0]) * terrain.cell_m)  # fmt: skip
        ax.imshow(patch, origin="lower", extent=ext, cmap="viridis")
        for ev, color in zip(evaluations, colors, strict=False):
            if k in ev.trajectories:
                p = ev.trajectories[k]
                outcome = ev.records[k].outcome if k < len(ev.records) else ""
                ax.plot(p[:, 0], p[:, 1], color=color, lw=1.4, label=f"{label(ev)}: {outcome}")
        ax.plot(*start, "o", color="white", mec="black")
        ax.plot(*goal, "*", color="red", ms=12, mec="black")
        ax.set_xlim(ext[0], ext[1])  # paths that wander off the window are clipped
        ax.set_ylim(ext[2], ext[3])
        ax.set_title(f"case {k} (world {case.world})", fontsize=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.legend(fontsize=6, loc="upper left")
    _save(fig, path)
