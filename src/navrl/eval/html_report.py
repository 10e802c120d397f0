"""``navrl report DIR``: an evaluation folder (``navrl eval --out``) or a training run folder (``navrl
train --out``), or a folder holding several, as one self-contained HTML file (no network, no libraries:
pictures, videos and data are inlined as base64 / JSON).

An evaluation folder (it holds ``episodes.jsonl``) gives: the command that made it, success bars with 95 %
Wilson intervals per method (from ``episodes.jsonl``), every table of ``results.json`` (sortable: click a
header), its pictures (``*.png``), its videos (``videos/<method>/case-<k>.mp4|gif``, inline up to
:data:`MAX_MEDIA_BYTES` in all, listed beyond) and, where ``replays.json`` exists (``navrl eval`` writes it
for its ``--trajectories`` cases), an episode replay viewer: choose a case, scrub or play through its steps,
every method's robot and trail over the map. A training run folder (``progress.csv``) gives its
training curves and its ``config.yaml``. Sub-folders of either kind (two levels down, as ``navrl demo``
writes) become sections of the same page.
"""

from __future__ import annotations

import base64
import html
import json
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from navrl.core.io import atomic_write_text

MAX_MEDIA_BYTES = 40_000_000
"""Videos inlined in one page at most (base64 adds a third); the rest are listed by path."""
CURVES = (
    "rollout/ep_rew_mean",
    "rollout/success_rate",
    "eval/success_rate",
    "rollout/ep_len_mean",
    "time/fps",
    "train/loss",
    "train/value_loss",
    "train/entropy_loss",
    "train/critic_loss",
    "train/actor_loss",
)
MEDIA = {".mp4": "video/mp4", ".webm": "video/webm", ".gif": "image/gif"}


def _esc(value: Any) -> str:
    return html.escape(str(value), quote=True)


def _asset(name: str) -> str:
    return resources.files("navrl.eval").joinpath("report_assets", name).read_text()


def _sections(folder: Path) -> list[tuple[str, Path]]:
    """(kind, folder) of ``folder`` and its sub-folders up to two levels: ``eval`` or ``train``."""
    found = []
    for candidate in [folder, *sorted(p for p in folder.glob("*") if p.is_dir()), *sorted(folder.glob("*/*/"))]:
        if not candidate.is_dir() or candidate.name in ("videos", "checkpoints", "tb"):
            continue
        if (candidate / "episodes.jsonl").is_file():
            found.append(("eval", candidate))
        elif (candidate / "progress.csv").is_file():
            found.append(("train", candidate))
    return list(dict.fromkeys(found))


def _episodes(folder: Path) -> list[dict[str, Any]]:
    rows = []
    for number, line in enumerate((folder / "episodes.jsonl").read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            raise ValueError(f"{folder / 'episodes.jsonl'} line {number} is not JSON") from None
    return rows


def success_intervals(episodes: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per method (and its sensing / scenario), in first-seen order: successes, cases, rate and the 95 %
    Wilson interval (fractions)."""
    from navrl.eval.stats import wilson_interval

    groups: dict[str, list[bool]] = {}
    for row in episodes:
        where = ", ".join(str(row[k]) for k in ("sensing", "scenario") if row.get(k))
        name = f"{row['method']} ({where})" if where else str(row["method"])
        groups.setdefault(name, []).append(bool(row["success"]))
    out = []
    for name, successes in groups.items():
        k, n = int(sum(successes)), len(successes)
        low, high = wilson_interval(k, n)
        out.append({"method": name, "successes": k, "cases": n, "rate": k / n, "low": low, "high": high})
    return out


def _success_svg(bars: list[dict[str, Any]]) -> str:
    width, left, row = 760, 260, 22
    plot = width - left - 170
    parts = [f'<svg class="success" width="{width}" height="{row * len(bars) + 30}" role="img">']
    for i, b in enumerate(bars):
        y = 8 + i * row
        x_rate, x_low, x_high = (left + plot * v for v in (b["rate"], b["low"], b["high"]))
        text = f"{100 * b['rate']:.1f} % [{100 * b['low']:.1f}, {100 * b['high']:.1f}] ({b['successes']}/{b['cases']})"
        parts += [
            f'<text x="{left - 6}" y="{y + 13}" text-anchor="end">{_esc(b["method"])}</text>',
            f'<rect x="{left}" y="{y + 3}" width="{x_rate - left:.1f}" height="14" fill="#4c8bf5"/>',
            f'<line x1="{x_low:.1f}" x2="{x_high:.1f}" y1="{y + 10}" y2="{y + 10}" stroke="#111" stroke-width="1.5"/>',
            f'<line x1="{x_low:.1f}" x2="{x_low:.1f}" y1="{y + 5}" y2="{y + 15}" stroke="#111"/>',
            f'<line x1="{x_high:.1f}" x2="{x_high:.1f}" y1="{y + 5}" y2="{y + 15}" stroke="#111"/>',
            f'<text x="{left + plot + 8}" y="{y + 13}">{text}</text>',
        ]
    axis = 8 + len(bars) * row
    parts.append(f'<line x1="{left}" x2="{left + plot}" y1="{axis}" y2="{axis}" stroke="#888"/>')
    for tick in (0, 25, 50, 75, 100):
        x = left + plot * tick / 100
        parts.append(f'<text x="{x:.1f}" y="{axis + 14}" text-anchor="middle">{tick} %</text>')
    return "".join(parts) + "</svg>"


def _cell(key: str, value: Any) -> str:
    """A table cell: numbers sort by value; intervals, paired tests and lists read as text."""
    if key == "paired" and isinstance(value, list):
        text = "; ".join(
            f"{t.get('baseline')}: {t.get('wins')} / {t.get('losses')}, p = {t.get('p', 0):.3g}" for t in value
        )
        return f"<td>{_esc(text)}</td>"
    if isinstance(value, list) and len(value) == 2 and all(isinstance(v, int | float) for v in value):
        return f'<td data-sort="{value[0]}">[{value[0]:.1f}, {value[1]:.1f}]</td>'
    if isinstance(value, float):
        shown = f"{value:.3g}" if value != 0 and abs(value) < 1e-2 else f"{value:.2f}"
        return f'<td data-sort="{value!r}">{shown}</td>'
    if isinstance(value, dict | list):
        return f"<td>{_esc(json.dumps(value))}</td>"
    return f"<td>{_esc(value)}</td>"


def table_html(rows: list[dict[str, Any]]) -> str:
    """A sortable ``<table>`` of dict rows (the columns of every row, in first-seen order)."""
    columns = list(dict.fromkeys(key for row in rows for key in row))
    head = "".join(f"<th>{_esc(c)}</th>" for c in columns)
    body = "".join("<tr>" + "".join(_cell(c, r.get(c, "")) for c in columns) + "</tr>" for r in rows)
    return (
        f'<div class="scroll"><table class="sortable"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'
    )


def _data_url(path: Path, mime: str) -> str:
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _pictures(folder: Path) -> str:
    out = []
    for png in sorted(folder.glob("*.png")):
        out.append(
            f'<h3>{_esc(png.name)}</h3><img class="picture" alt="{_esc(png.name)}" src="{_data_url(png, "image/png")}">'
        )
    return "".join(out)


def _videos(folder: Path, budget: list[int], root: Path) -> str:
    files = (
        sorted(p for p in (folder / "videos").rglob("*") if p.suffix.lower() in MEDIA)
        if (folder / "videos").is_dir()
        else []
    )
    if not files:
        return ""
    figures, skipped = [], []
    for path in files:
        size = path.stat().st_size
        caption = _esc(path.relative_to(folder / "videos"))
        if size > budget[0]:
            skipped.append(str(path.relative_to(root)))
            continue
        budget[0] -= size
        url = _data_url(path, MEDIA[path.suffix.lower()])
        media = (
            f'<img alt="{caption}" src="{url}">'
            if path.suffix.lower() == ".gif"
            else f'<video controls muted loop src="{url}"></video>'
        )
        figures.append(f"<figure>{media}<figcaption>{caption}</figcaption></figure>")
    note = (
        f'<p class="muted">not inlined (over {MAX_MEDIA_BYTES:,} bytes in all): {_esc(", ".join(skipped))}</p>'
        if skipped
        else ""
    )
    return f'<h3>Videos</h3><div class="media">{"".join(figures)}</div>{note}'


def _replay(key: str) -> str:
    return (
        f'<h3>Episode replay</h3><div class="replay" data-key="{_esc(key)}"><canvas width="520" height="520"></canvas>'
        '<div class="controls"><label>case <select></select></label> <button type="button">play</button><br>'
        '<input type="range" min="0" max="0" value="0" aria-label="step"> <span class="step"></span>'
        '<div class="legend"></div><p class="muted">white dot: start, red star: goal; drag the slider to scrub.</p>'
        "</div></div>"
    )


def _eval_section(folder: Path, key: str, replays: dict[str, Any], budget: list[int], root: Path) -> str:
    results = json.loads((folder / "results.json").read_text()) if (folder / "results.json").is_file() else {}
    parts = []
    if results.get("command"):
        parts.append(
            f"<p>Test set <code>{_esc(results.get('test_set', ''))}</code>; "
            f"made by <code>{_esc(results['command'])}</code></p>"
        )
    bars = success_intervals(_episodes(folder))
    if bars:
        parts.append("<h3>Success rate, 95 % Wilson intervals</h3>" + _success_svg(bars))
    for name, rows in results.items():
        if isinstance(rows, list) and rows and all(isinstance(r, dict) for r in rows):
            parts.append(f"<h3>Table {_esc(name)}</h3>" + table_html(rows))
    if (folder / "replays.json").is_file():
        replays[key] = json.loads((folder / "replays.json").read_text())
        parts.append(_replay(key))
    parts.append(_videos(folder, budget, root))
    parts.append(_pictures(folder))
    return "".join(parts)


def _curve_svg(x: np.ndarray, y: np.ndarray, title: str) -> str:
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    width, height, pad = 360, 200, 38
    if len(x) == 0:
        return ""
    x0, x1 = float(x.min()), float(x.max()) if x.max() > x.min() else float(x.min()) + 1
    y0, y1 = float(y.min()), float(y.max()) if y.max() > y.min() else float(y.min()) + 1
    u = pad + (x - x0) / (x1 - x0) * (width - pad - 10)
    v = height - pad + 12 - (y - y0) / (y1 - y0) * (height - pad - 10)
    points = " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(u, v, strict=True))
    marker = (
        "".join(f'<circle cx="{a:.1f}" cy="{b:.1f}" r="2.5" fill="#c92a2a"/>' for a, b in zip(u, v, strict=True))
        if len(x) < 40
        else ""
    )
    return (
        f'<svg class="curve" width="{width}" height="{height}" role="img"><text x="{pad}" y="12">{_esc(title)}</text>'
        f'<rect x="{pad}" y="16" width="{width - pad - 10}" height="{height - pad - 4}" fill="none" stroke="#ccc"/>'
        f'<polyline fill="none" stroke="#c92a2a" stroke-width="1.6" points="{points}"/>{marker}'
        f'<text x="{pad - 4}" y="24" text-anchor="end">{y1:.3g}</text>'
        f'<text x="{pad - 4}" y="{height - pad + 12}" text-anchor="end">{y0:.3g}</text>'
        f'<text x="{pad}" y="{height - 8}">{x0:,.0f}</text>'
        f'<text x="{width - 10}" y="{height - 8}" text-anchor="end">{x1:,.0f} steps</text></svg>'
    )


def _train_section(folder: Path, budget: list[int], root: Path) -> str:
    from navrl.viz.curves import read_progress

    columns = read_progress(folder)
    steps = columns["time/total_timesteps"]
    charts = [_curve_svg(steps, columns[k], k) for k in CURVES if k in columns and np.isfinite(columns[k]).any()]
    parts = [f"<p>{len(steps)} rows of progress.csv, up to {np.nanmax(steps) if len(steps) else 0:,.0f} steps.</p>"]
    parts.append('<h3>Training curves</h3><div class="media">' + "".join(charts) + "</div>")
    if (folder / "config.yaml").is_file():
        parts.append(f"<h3>config.yaml</h3><pre>{_esc((folder / 'config.yaml').read_text())}</pre>")
    parts.append(_videos(folder, budget, root))
    parts.append(_pictures(folder))
    return "".join(parts)


def build_report(folder: str | Path) -> str:
    """The HTML text of the report of ``folder`` (``ValueError`` when it holds no evaluation or run)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder} is not a folder")
    sections = _sections(folder)
    if not sections:
        raise ValueError(
            f"{folder} holds no evaluation (episodes.jsonl, from navrl eval --out) and no training run "
            "(progress.csv, from navrl train --out), nor any in its sub-folders"
        )
    replays: dict[str, Any] = {}
    budget = [MAX_MEDIA_BYTES]
    body, nav = [], []
    for i, (kind, path) in enumerate(sections):
        name = folder.resolve().name if path == folder else str(path.relative_to(folder))
        anchor = f"section-{i}"
        title = f"{'Evaluation' if kind == 'eval' else 'Training run'}: {name}"
        content = (
            _eval_section(path, anchor, replays, budget, folder)
            if kind == "eval"
            else _train_section(path, budget, folder)
        )
        body.append(f'<section id="{anchor}"><h2>{_esc(title)}</h2>{content}</section>')
        nav.append(f'<a href="#{anchor}">{_esc(name)}</a>')
    data = json.dumps(replays, separators=(",", ":")).replace("</", "<\\/")
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>navrl report: {_esc(folder.resolve().name)}</title><style>{_asset('report.css')}</style></head><body>"
        f"<h1>navrl report: {_esc(folder.resolve().name)}</h1>"
        f'<p class="muted">Regenerate with <code>navrl report {_esc(folder)}</code></p><nav>{"".join(nav)}</nav>'
        + "".join(body)
        + f'<script id="navrl-replays" type="application/json">{data}</script><script>{_asset("report.js")}</script>'
        "</body></html>\n"
    )


def write_html_report(folder: str | Path, out: str | Path | None = None) -> Path:
    """Write the report of ``folder`` to ``out`` (default ``folder/report.html``), atomically; its path."""
    path = Path(out) if out is not None else Path(folder) / "report.html"
    text = build_report(folder)
    atomic_write_text(path, text)
    return path


__all__ = ["build_report", "success_intervals", "table_html", "write_html_report"]
