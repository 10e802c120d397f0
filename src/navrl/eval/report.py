"""Reports of evaluations: the seeds' tables, in the terminal, as CSV and Markdown, with plots.

The tables are the table specs of :mod:`navrl.eval.tables` an env's report holds
(:func:`~navrl.eval.tables.tables_for`): for the terrain envs seed 000's Table I (per method,
success % and average planning time per decision [s], every outcome rate, 95 % intervals, paired
tests) and seed 003's Tables I-II (per method and metric, mean / std / min / median / max); for
LidarNav seed 002's table per scenario.

:func:`write_report` saves, into one run folder: ``episodes.jsonl`` (one record per case and
method), per table ``summary_seed000.csv|md`` / ``summary_seed003.csv|md`` (``table.csv|md``
for seed 002), ``results.json`` (every table's rows under its name, and the command), and for
the terrain envs ``success.png`` (success rate per method) and ``trajectories.png`` (every
method's path over the terrain for the first few cases) and ``replays.json`` (every step of those
cases' paths, for ``navrl report``'s replay viewer: :mod:`navrl.eval.replays`). Methods that see the whole map are
marked "(full map)".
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
from navrl.eval.replays import write_replays
from navrl.eval.tables import SEED000, SEED003, SEED003_METRICS, TableSpec, label, tables_for

__all__ = [
    "SEED000_HEADERS",
    "SEED003_HEADERS",
    "SEED003_METRICS",
    "csv_text",
    "label",
    "markdown",
    "p_value",
    "print_tables",
    "seed000_table",
    "seed003_table",
    "write_report",
]


def seed000_table(evaluations: Sequence[Evaluation], env_id: str = "") -> list[dict[str, Any]]:
    """Rows of seed 000's Table I (see :data:`navrl.eval.tables.SEED000`); ``env_id`` picks the
    matching baselines of the paired tests (default: the terrain pairing when it applies)."""
    return SEED000.rows(evaluations, env_id or "navrl/RoughTerrain-v0")


def seed003_table(evaluations: Sequence[Evaluation]) -> list[dict[str, Any]]:
    """Rows of seed 003's tables: method, metric, mean, std, min, median, max."""
    return SEED003.rows(evaluations, "")


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 1e-2 and v != 0 else f"{v:.2f}"
    return str(v)


def p_value(p: float) -> str:
    """A p value for a table: three decimals, scientific below 0.001."""
    return f"{p:.1e}" if p < 1e-3 else f"{p:.3f}"


def _paired(tests: list[dict[str, Any]]) -> str:
    return "; ".join(f"{t['baseline']}: {t['wins']} / {t['losses']}, p = {p_value(t['p'])}" for t in tests)


def _cell(row: dict[str, Any], key: str) -> str:
    value = row[key]
    if key == "paired":
        return _paired(value)
    ci = row.get(f"{key.removesuffix('_pct')}_ci95") if key.endswith("_pct") else None
    if ci is not None:
        return f"{_fmt(value)} [{ci[0]:.1f}, {ci[1]:.1f}]"
    return _fmt(value)


def markdown(rows: list[dict[str, Any]], headers: dict[str, str]) -> str:
    """A Markdown table of ``headers``' columns; a rate with its ``*_ci95`` prints its interval."""
    lines = ["| " + " | ".join(headers.values()) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(_cell(r, k) for k in headers) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def csv_text(rows: list[dict[str, Any]]) -> str:
    """CSV of the rows (intervals and paired tests as JSON in their cells)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
    writer.writeheader()
    for row in rows:
        writer.writerow({k: json.dumps(v) if isinstance(v, list | dict) else v for k, v in row.items()})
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
"""The columns of seed 000's Table I on the terrain envs (other envs' tables have their outcomes)."""
SEED003_HEADERS = {k: k for k in ("method", "metric", "mean", "std", "min", "median", "max")}


def _tables(evaluations: Sequence[Evaluation], env_id: str) -> list[tuple[TableSpec, list[dict[str, Any]]]]:
    return [(spec, spec.rows(evaluations, env_id)) for spec in tables_for(env_id)]


def print_tables(evaluations: Sequence[Evaluation], title: str, *, seed003: bool = True, env_id: str = "") -> None:
    """Print the env's tables (``env_id``; default the terrain tables) with rich."""
    from rich.console import Console
    from rich.table import Table

    console = Console()
    if not console.is_terminal:
        console = Console(width=160)
    for spec, rows in _tables(evaluations, env_id or "navrl/RoughTerrain-v0"):
        if (spec is SEED003 and not seed003) or not rows:
            continue
        headers = spec.headers(rows)
        table = Table(title=f"{title}: {spec.title}")
        for h in headers.values():
            table.add_column(h, justify="right")
        for r in rows:
            table.add_row(*(_cell(r, k) for k in headers))
        console.print(table)
        for note in spec.notes:
            console.print(note)
    if any(ev.privileged for ev in evaluations):
        console.print("(full map): the method sees the whole terrain map; every other method only senses locally.")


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
    lines = [
        json.dumps({"sensing": ev.sensing, **({"scenario": ev.scenario} if ev.scenario else {}), **r.as_dict()})
        for ev in evaluations
        for r in ev.records
    ]
    atomic_write_text(out / "episodes.jsonl", "\n".join(lines) + "\n")
    results: dict[str, Any] = {"test_set": test_set.name, "command": command}
    note = (
        f"Test set `{test_set.name}` ({len(test_set.cases)} cases). Regenerate with:\n\n    {command}\n\n"
        "Planning time per decision: wall clock of one batched `act()` over all unfinished cases, divided by\n"
        "their number. Methods marked (full map) see the whole map; the others sense locally.\n"
    )
    tables = _tables(evaluations, test_set.env_id)
    for spec, rows in tables:
        notes = "".join(f"{n}\n" for n in spec.notes if not n.startswith("Planning time:"))
        atomic_write_text(out / f"{spec.file_stem}.csv", csv_text(rows))
        atomic_write_text(out / f"{spec.file_stem}.md", note + notes + "\n" + markdown(rows, spec.headers(rows)))
        results[spec.name] = rows
    atomic_write_json(out / "results.json", results)
    if SEED000.name in results:
        _plot_success(out / "success.png", results[SEED000.name])
    if terrain_of is not None and any(ev.trajectories for ev in evaluations):
        _plot_trajectories(out / "trajectories.png", evaluations, test_set, terrain_of)
    write_replays(out, evaluations, test_set, terrain_of)  # every step of those cases, for navrl report's viewer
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
