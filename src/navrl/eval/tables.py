"""The seeds' tables as table specs over evaluation records.

A :class:`TableSpec` turns a list of :class:`~navrl.eval.evaluate.Evaluation` (one per method and
scenario, all on one test set) into rows: its own columns, a rate column for **every outcome the
env declares** (so a collision column appears wherever collisions can happen), a 95 % Wilson
interval on success and on every outcome rate, and for each learned row a paired sign test
against its matching baseline on the same cases (:mod:`navrl.eval.stats`).

- :data:`SEED000`: seed 000's Table I (success %, planning time per decision, outcome rates).
- :data:`SEED003`: seed 003's Tables I-II (mean / std / min / median / max per metric, the
  env's own ``metrics`` included).
- :data:`SEED002`: seed 002's lidar table (per scenario: success, collision, out-of-bounds and
  timeout rates, path length and time to goal over the successes, planning time).
- :data:`SEED001`: seed 001's exploration table (Fig. 5.8-5.9: per scene, coverage, time, collision
  and success rates), with the seed's own rows beside.

:func:`tables_for` names the tables an env's report holds; :data:`MATCHING_BASELINES` the
baseline(s) each learned row is tested against (seed 000's pairing by sensing range, Greedy and
A* for seed 003, DWA for seed 002).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from navrl.eval.evaluate import Evaluation
from navrl.eval.records import STUCK
from navrl.eval.stats import paired_test, wilson_interval
from navrl.worlds.floorplan_scenes import SCENE_NAMES

OUTCOME_HEADERS = {
    "tip_over": "Tip-over (%)",
    "off_map": "Off map (%)",
    "collision": "Collision (%)",
    "out_of_bounds": "Out of bounds (%)",
    "timeout": "Timeout (%)",
    "stuck": "Stuck (%)",
}
"""Headers of the outcome columns; an outcome not listed gets its name, capitalised."""

SEED000_BASELINES = {"zero": "potential-field", "immediate": "ego-graph:1", "local-centered": "ego-graph:5",
                     "local-ahead": "ego-graph:5"}  # fmt: skip
"""Seed 000's pairing: zero range vs Baseline-1, immediate vs Baseline-2 depth 1, local vs depth 5."""


def _rough_terrain_baselines(ev: Evaluation) -> tuple[str, ...]:
    return (SEED000_BASELINES[ev.sensing],) if ev.sensing in SEED000_BASELINES else ()


MATCHING_BASELINES: dict[str, Callable[[Evaluation], tuple[str, ...]]] = {
    "navrl/RoughTerrain-v0": _rough_terrain_baselines,
    "navrl/Moose-v0": lambda ev: ("greedy", "a-star"),
    "navrl/LidarNav-v0": lambda ev: ("dwa",),
    "navrl/IndoorExplore-v0": lambda ev: ("frontier",),
    "navrl/WaypointNav3D-v0": lambda ev: ("waypoint-reactive",),  # the depth-only baseline (A* sees the whole map)
}
"""Env id -> the baseline methods a learned row is compared with (in the same scenario)."""


def outcome_header(outcome: str) -> str:
    return OUTCOME_HEADERS.get(outcome, outcome.replace("_", " ").capitalize() + " (%)")


def outcome_columns(
    evaluations: Sequence[Evaluation], order: Sequence[str] = (), merge: dict[str, tuple[str, ...]] | None = None
) -> list[str]:
    """The outcome columns of a table: every outcome of the evaluations' env but success, those in
    ``order`` first; an outcome merged into another column (``merge``) has none of its own."""
    merged = {o for column, names in (merge or {}).items() for o in names if o != column}
    seen: list[str] = []
    for ev in evaluations:
        names = ev.outcomes or tuple(dict.fromkeys(r.outcome for r in ev.records))
        seen += [o for o in names if o not in seen]
    present = [o for o in seen if o != "success" and o not in merged]
    return [o for o in order if o in present] + [o for o in present if o not in order]


def percent_of_share(k: int, n: int) -> float:
    """100 x (k / n): how seed 000's and 003's tables have always computed a rate (bit for bit)."""
    return 100.0 * (k / n)


def percent(k: int, n: int) -> float:
    """100 k / n: how seed 002's table has always computed a rate (bit for bit)."""
    return 100.0 * k / n


def rate(
    ev: Evaluation, names: Sequence[str], pct: Callable[[int, int], float] = percent_of_share
) -> tuple[float, list[float]]:
    """Rate [%] of the cases whose outcome is one of ``names`` and its 95 % Wilson interval [%]."""
    k = sum(r.outcome in names for r in ev.records)
    n = len(ev.records)
    low, high = wilson_interval(k, n)
    return pct(k, n), [100.0 * low, 100.0 * high]


def rate_columns(
    ev: Evaluation,
    columns: Sequence[str],
    merge: dict[str, tuple[str, ...]] | None = None,
    pct: Callable[[int, int], float] = percent_of_share,
) -> dict[str, Any]:
    """``success_pct``, ``success_ci95`` and ``{outcome}_pct`` / ``{outcome}_ci95`` of every column."""
    out: dict[str, Any] = {}
    k = sum(r.success for r in ev.records)
    out["success_pct"] = pct(k, len(ev.records))
    out["success_ci95"] = [100.0 * v for v in wilson_interval(k, len(ev.records))]
    for column in columns:
        value, ci = rate(ev, (merge or {}).get(column, (column,)), pct)
        out[f"{column}_pct"], out[f"{column}_ci95"] = value, ci
    return out


def paired_columns(ev: Evaluation, evaluations: Sequence[Evaluation], env_id: str) -> list[dict[str, Any]]:
    """Paired sign tests of a learned row against each matching baseline run on the same cases."""
    if not ev.learned:
        return []
    out = []
    for name in MATCHING_BASELINES.get(env_id, lambda _: ())(ev):
        baseline = next(
            (b for b in evaluations if not b.learned and b.method == name and b.scenario == ev.scenario), None
        )
        if baseline is None:
            continue
        test = paired_test({r.case: r.success for r in ev.records}, {r.case: r.success for r in baseline.records})
        out.append({"baseline": name, **test})
    return out


def label(ev: Evaluation) -> str:
    inside = ev.sensing + (f", {ev.scenario}" if ev.scenario else "")
    return f"{ev.method} ({inside})" + (" (full map)" if ev.privileged else "")


@dataclass(frozen=True)
class TableSpec:
    """One seed's table: how rows come from evaluations and which columns print."""

    name: str
    """Key in ``results.json`` and suffix of the files (``summary_NAME`` or ``table``)."""
    title: str
    rows: Callable[[Sequence[Evaluation], str], list[dict[str, Any]]]
    """(evaluations, env id) -> rows."""
    headers: Callable[[list[dict[str, Any]]], dict[str, str]]
    """Rows -> printed columns (key -> header)."""
    stem: str = ""
    """File stem of its CSV / Markdown (default ``summary_NAME``)."""
    notes: tuple[str, ...] = field(default=())
    """Lines printed under the table."""

    @property
    def file_stem(self) -> str:
        return self.stem or f"summary_{self.name}"


SEED000_ORDER = ("tip_over", "off_map", "collision", "out_of_bounds", "timeout", STUCK)


def seed000_rows(evaluations: Sequence[Evaluation], env_id: str = "") -> list[dict[str, Any]]:
    """Rows of seed 000's Table I: approach, success %, planning time per decision, outcome rates."""
    columns = outcome_columns(evaluations, SEED000_ORDER)
    rows = []
    for ev in evaluations:
        rates = rate_columns(ev, columns)
        rows.append(
            {
                "approach": label(ev),
                "success_pct": rates.pop("success_pct"),
                "avg_planning_time_s": float(np.mean([r.decision_time_s for r in ev.records])),
                "cases": len(ev.records),
                **{f"{o}_pct": rates[f"{o}_pct"] for o in columns},
                "success_ci95": rates["success_ci95"],
                **{f"{o}_ci95": rates[f"{o}_ci95"] for o in columns},
                "paired": paired_columns(ev, evaluations, env_id),
            }
        )
    return rows


def _seed000_headers(rows: list[dict[str, Any]]) -> dict[str, str]:
    outcomes = [k.removesuffix("_pct") for k in rows[0] if k.endswith("_pct") and k != "success_pct"]
    return {
        "approach": "Approach",
        "success_pct": "Success (%)",
        "avg_planning_time_s": "Avg planning time (s)",
        **{f"{o}_pct": outcome_header(o) for o in outcomes},
        "paired": "Paired vs baseline (wins / losses, sign-test p)",
    }


SEED003_METRICS = (
    ("success", "success (%)", 100.0),
    ("travelled_distance_m", "distance travelled (m)", 1.0),
    ("planned_distance_m", "planned distance (m)", 1.0),
    ("time_s", "time (s)", 1.0),
    ("steps", "steps", 1.0),
    ("average_speed_mps", "average speed (m/s)", 1.0),
    ("decision_time_s", "planning time per decision (s)", 1.0),
)


def seed003_rows(evaluations: Sequence[Evaluation], env_id: str = "") -> list[dict[str, Any]]:
    """Rows of seed 003's tables: method, metric, mean, std, min, median, max (env metrics last)."""
    rows = []
    for ev in evaluations:
        extra = list(dict.fromkeys(k for r in ev.records for k in r.metrics))
        metrics = [*((key, name, scale, False) for key, name, scale in SEED003_METRICS),
                   *((key, key, 1.0, True) for key in extra)]  # fmt: skip
        for key, name, scale, env_metric in metrics:
            if env_metric:
                values = np.array([r.metrics.get(key, np.nan) for r in ev.records], float) * scale
            else:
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


SEED002_MERGE: dict[str, tuple[str, ...]] = {"timeout": ("timeout", STUCK)}
"""Seed 002 counts a robot that stopped short as a timeout: evaluation's ``stuck`` joins it."""


def seed002_rows(evaluations: Sequence[Evaluation], env_id: str = "") -> list[dict[str, Any]]:
    """Rows of seed 002's table, per scenario and method (an agent's row names its algorithm)."""
    columns = outcome_columns(evaluations, ("collision", "out_of_bounds", "timeout"), SEED002_MERGE)
    rows = []
    for ev in evaluations:
        records = ev.records
        successes = [r for r in records if r.success]
        nan = float("nan")
        rates = rate_columns(ev, columns, SEED002_MERGE, percent)
        rows.append(
            {
                "scenario": ev.scenario,
                "method": ev.algo.upper() if ev.learned else ev.method.upper(),
                "success_pct": rates["success_pct"],
                **{f"{o}_pct": rates[f"{o}_pct"] for o in columns},
                "path_length_m": float(np.mean([r.travelled_distance_m for r in successes])) if successes else nan,
                "time_to_goal_s": float(np.mean([r.time_s for r in successes])) if successes else nan,
                "decision_time_ms": 1e3 * float(np.mean([r.decision_time_s for r in records])),
                "cases": len(records),
                "agent": ev.agent,
                "approach": label(ev),
                "success_ci95": rates["success_ci95"],
                **{f"{o}_ci95": rates[f"{o}_ci95"] for o in columns},
                "paired": paired_columns(ev, evaluations, env_id),
            }
        )
    return rows


def _seed002_headers(rows: list[dict[str, Any]]) -> dict[str, str]:
    outcomes = [k.removesuffix("_pct") for k in rows[0] if k.endswith("_pct") and k != "success_pct"]
    return {
        "scenario": "scenario",
        "method": "method",
        "success_pct": "success (%)",
        **{f"{o}_pct": outcome_header(o).lower() for o in outcomes},
        "path_length_m": "path length (m)",
        "time_to_goal_s": "time to goal (s)",
        "decision_time_ms": "planning time per decision (ms)",
        "paired": "paired vs DWA (wins / losses, sign-test p)",
    }


_RATE_NOTE = (
    "Rates are % of the cases with a 95 % Wilson interval in brackets. Paired: a learned row against "
    "its matching baseline on the same cases; wins / losses count the cases only one of the two solved "
    "(the rest are ties) and p is the two-sided exact sign test."
)
SEED000 = TableSpec(
    "seed000",
    "success and planning time per decision (seed 000, Table I)",
    seed000_rows,
    _seed000_headers,
    notes=(
        "Planning time: wall clock of one batched act() over all unfinished cases, divided by their number.",
        _RATE_NOTE,
    ),
)
SEED003 = TableSpec(
    "seed003",
    "per metric (seed 003, Tables I-II)",
    seed003_rows,
    lambda rows: {k: k for k in ("method", "metric", "mean", "std", "min", "median", "max")},
)
SEED002 = TableSpec(
    "seed002",
    "per scenario (seed 002, lidar navigation)",
    seed002_rows,
    _seed002_headers,
    stem="table",
    notes=(
        "A timeout includes seed 003's stuck; path length and time to goal are means over the successful cases; "
        "planning time is the wall clock of act() per robot.",
        _RATE_NOTE,
    ),
)

SEED001_PAPER: dict[str, dict[str, tuple[float, float, float, float]]] = {
    "O1+A1": {"A": (69, 1978.11, 21, 57), "D": (93, 406, 28, 92), "B": (57, 1814.16, 43, 0),
              "C": (54, 1264.16, 74, 4)},
    "O2full+A1": {"A": (59, 1023.86, 77, 47), "D": (81, 257.07, 56, 78), "B": (58, 1942.13, 58, 0),
                  "C": (31, 871.72, 84, 1)},
    "O1+A2": {"A": (72, 2417.95, 28, 65), "D": (98, 582.4, 6, 100), "B": (70, 2613.68, 18, 0),
              "C": (61, 2432.22, 29, 5)},
    "O1+A2+RNN": {"A": (73, 2400.86, 26, 64), "D": (95, 597.25, 19, 94), "B": (70, 2627.38, 12, 0),
                  "C": (59, 2160.89, 45, 5)},
}  # fmt: skip
"""Seed 001's Fig. 5.8-5.9, model -> scene -> (coverage %, "average episode time (s)", collision %, success %).
Its time column exceeds its own 700 s limit, so it is read as 0.25 s steps (issue 16)."""
SEED001_SCENES = {"A": "A (train)", "D": "D (train)", "B": "B (unseen)", "C": "C (unseen)"}
SEED001_STEP_S = 0.25
"""The step the seed's time column is read in [s]."""


def scene_of(record: Any) -> str:
    """The scene name of an exploration record (its ``scene`` metric), ``"procedural"`` for a generated plan."""
    index = int(record.metrics.get("scene", -1))
    return SCENE_NAMES[index] if index >= 0 else "procedural"


def _on_scene(ev: Evaluation, scene: str) -> Evaluation:
    return dataclasses.replace(ev, records=[r for r in ev.records if scene_of(r) == scene])


def seed001_rows(evaluations: Sequence[Evaluation], env_id: str = "") -> list[dict[str, Any]]:
    """Rows of seed 001's Fig. 5.8-5.9 per scene (A, D, B, C, other scenes, generated plans) and method:
    coverage (mean and std [%] of the final coverage), time (s and steps), success (coverage >= 80 % at
    the end) and every outcome rate with 95 % intervals, a learned row's paired sign test against
    ``frontier`` on the scene's cases; then the seed's own rows for its scenes (``cases`` empty)."""
    columns = outcome_columns(evaluations, ("collision", "complete", "timeout"))
    order = [*SEED001_SCENES, *sorted({scene_of(r) for ev in evaluations for r in ev.records} - set(SEED001_SCENES))]
    order.sort(key=lambda s: s == "procedural")
    rows: list[dict[str, Any]] = []
    for scene in order:
        parts = [part for ev in evaluations if (part := _on_scene(ev, scene)).records]
        if not parts:
            continue
        for part in parts:
            coverage = 100.0 * np.array([r.metrics.get("coverage", np.nan) for r in part.records])
            rows.append(
                {
                    "scene": SEED001_SCENES.get(scene, scene),
                    "method": label(part),
                    "cases": len(part.records),
                    "coverage_pct": float(coverage.mean()),
                    "coverage_std": float(coverage.std()),
                    "time_s": float(np.mean([r.time_s for r in part.records])),
                    "steps": float(np.mean([r.steps for r in part.records])),
                    **rate_columns(part, columns),
                    "paired": paired_columns(part, parts, env_id or "navrl/IndoorExplore-v0"),
                }
            )
        for model, values in SEED001_PAPER.items() if scene in SEED001_SCENES else ():
            cov, steps, collision, success = values[scene]
            paper = {"scene": SEED001_SCENES[scene], "method": f"seed 001: {model}", "cases": "",
                     "coverage_pct": float(cov), "time_s": steps * SEED001_STEP_S, "steps": float(steps),
                     "collision_pct": float(collision), "success_pct": float(success), "paired": []}  # fmt: skip
            rows.append({k: paper.get(k, None if k.endswith("_ci95") else "") for k in rows[-1]})
    return rows


def _seed001_headers(rows: list[dict[str, Any]]) -> dict[str, str]:
    outcomes = [
        k.removesuffix("_pct") for k in rows[0] if k.endswith("_pct") and k not in ("success_pct", "coverage_pct")
    ]
    return {
        "scene": "scene",
        "method": "method",
        "cases": "cases",
        "coverage_pct": "area coverage (%)",
        "time_s": "avg episode time (s)",
        "steps": "avg steps",
        "collision_pct": "collision rate (%)",
        "success_pct": "success rate (%)",
        **{f"{o}_pct": outcome_header(o).lower() for o in outcomes if o != "collision"},
        "paired": "paired vs frontier (wins / losses, sign-test p)",
    }


SEED001 = TableSpec(
    "seed001",
    "per scene (seed 001, Fig. 5.8-5.9: A and D are its training scenes, B and C unseen)",
    seed001_rows,
    _seed001_headers,
    notes=(
        "Success: coverage of the ground truth >= 80 % at the episode's end, whatever ended it (seed 001), so "
        "success + collision can exceed 100 %. Coverage: mean over the cases of the final coverage. The seed's "
        "rows: its 'average episode time (s)' exceeds its 700 s limit and is read as 0.25 s steps (seconds = "
        "steps x 0.25).",
        _RATE_NOTE,
    ),
)

TABLES: dict[str, tuple[TableSpec, ...]] = {
    "navrl/LidarNav-v0": (SEED002,),
    "navrl/IndoorExplore-v0": (SEED001, SEED003),
}
"""The tables of an env's report where they are not seed 000's and seed 003's."""


def tables_for(env_id: str) -> tuple[TableSpec, ...]:
    return TABLES.get(env_id, (SEED000, SEED003))
