"""Seed 000's Table II regenerated: the original and the extended Rainbow-LSTM agent in MuJoCo at three frictions.

Seed 000 evaluated its agents in Gazebo with a Clearpath Jackal at a high, a medium and a low
friction (10 cases each). navrl evaluates in its MuJoCo env (``dynamics="mujoco"``, a Jackal-sized
skid-steer vehicle: :mod:`navrl.robots.mujoco_vehicle`) at the friction levels ``high`` (mu = 1.0),
``medium`` (0.5) and ``low`` (0.2) (:data:`navrl.robots.physics.FRICTION_LEVELS`), on the first
``--cases`` (100) cases of ``rough-terrain-1000``: 10 unseen worlds x 10 start/goal pairs, drawn as
seed 000's ``rough-terrain-100`` is drawn, on worlds no training or selection saw. Methods:

- ``original``: Rainbow-LSTM with seed 000's local-ahead input (``--agent-original``);
- ``extended``: the same with ``+odom``, the previous step's motion and action (``--agent-extended``);
- ``ego-graph:5``: seed 000's Baseline-2 at depth 5 (its look-ahead is kinematic, as Table I's).

Both agents are trained on the slip model with mu ~ U(0.1, 1.0) per episode and kept on
``rough-terrain-val`` under slip (the ``dynamics: slip`` preset of ``rainbow-lstm``); here they run
in MuJoCo at a fixed mu (a deliberate change of dynamics and friction: ``transfer``). Per level and
method: success with its 95 % Wilson interval, the average timesteps of the successful episodes,
the outcomes, and paired sign tests on the same cases (extended vs original, each agent vs
ego-graph:5). Episodes are capped at ``--max-steps`` (3,000): the seed's medium-friction average
(1960.5) exceeds its own 1,500-step limit, so its validation runs were longer.

``--terrain obstacles`` is the seed's unseen-terrain check ("generalizes to test terrain with
different obstacles": boulders and holes): the same worlds' hills with boulders and pits added
(:class:`navrl.worlds.generators.ObstaclesConfig`, ``--obstacles`` per km^2) and cases drawn on
them as ``rough-terrain-1000`` is drawn (the set is written to ``OUT/rough-terrain-obstacles.json``).

MuJoCo is slow (~50 env steps/s per core), so the run is parallel and resumable: ``--workers K``
processes each run ``--chunk`` cases at a time; every finished chunk is written atomically to
``OUT/units/<terrain>/<method>-<level>/`` (with the configuration it was run with: a rerun with
other settings is refused, never mixed) and skipped on a rerun, so a killed run continues where it
stopped; a (method, level) unit whose chunks are all there is merged into ``.../records.json``.
Every case is deterministic (fixed friction, deterministic policies, rows that never interact), so
the results do not depend on ``--workers`` or ``--chunk``. Output: ``OUT/table_ii.md`` and
``table_ii.json`` (``table_ii_obstacles.*`` for ``--terrain obstacles``), each with the command
that regenerates it.

    python benchmarks/table_ii.py [--workers 2] [--cases 100] [--levels high medium low] \\
        [--agent-original agent:NAME|RUN/best_model.zip] [--agent-extended ...] [--terrain obstacles]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing
import shlex
import sys
import warnings
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import replace
from pathlib import Path
from typing import Any

from navrl.core.io import atomic_write_json, atomic_write_text
from navrl.eval.report import p_value
from navrl.eval.stats import paired_test, wilson_interval
from navrl.eval.test_sets import TestCase, TestSet, load_test_set, save_test_set
from navrl.robots.physics import FRICTION_LEVELS

COMMAND = "python benchmarks/table_ii.py"
TEST_SET = "rough-terrain-1000"
CASES = 100
MAX_STEPS = 3000
ORIGINAL = "agent:rainbow-lstm-slip-local-ahead"
"""The shipped original agent's name once the lead ships it (``--agent-original`` names another)."""
EXTENDED = "agent:rainbow-lstm-slip-local-ahead-odom"
BASELINE = "ego-graph:5"
OBSTACLES = (5000.0, 2500.0)
"""Boulders and pits per km^2 of ``--terrain obstacles``: ~0.5 boulders and ~0.25 pits near a 20 m path."""
SEED_TABLE = {
    "high": ("10/10", "10/10", "397.5", "381.1"),
    "medium": ("4/10", "10/10", "1960.5", "628.8"),
    "low": ("0/10", "10/10", "-", "1046.7"),
}
"""Seed 000's Table II: success original, extended; average timesteps original, extended."""
Chunk = tuple[str, str, int, int, Path, dict[str, Any]]
"""(method key, level, first case, case count, file, configuration) of one unit of work."""
TRANSFER = ("dynamics", "physics", "terrain")
"""What the agents run with on purpose other than they trained with (warned about, not refused)."""


def method_specs(args: argparse.Namespace) -> dict[str, str]:
    """Method key -> policy spec (an ``agent:`` spec, a run folder's ``.zip`` or a planner spec)."""

    def spec(value: str) -> str:
        return f"agent:{value}" if value.endswith(".zip") and not value.startswith("agent:") else value

    return {"original": spec(args.agent_original), "extended": spec(args.agent_extended), "ego-graph:5": args.baseline}


def identity(spec: str) -> str:
    """What a spec runs: an agent file's sha256 (a retrained agent under the same name is another method)."""
    if not spec.startswith("agent:"):
        return spec
    from navrl.agents.agent_file import resolve_agent

    path = resolve_agent(spec.removeprefix("agent:"))
    if not path.is_file():
        raise ValueError(f"{spec}: no agent file at {path} (train and export it, or name another with --agent-...)")
    return f"{spec} sha256:{hashlib.sha256(path.read_bytes()).hexdigest()[:16]}"


def obstacle_set(base: TestSet, cases: int, density: tuple[float, float]) -> TestSet:
    """Cases drawn as ``base`` was drawn (case seed + 1000 x world, the env's own sampler) on its worlds
    with boulders and pits added; the first ``cases`` of them, worlds of 10 cases."""
    import navrl

    obstacles = {"boulders_per_km2": density[0], "pits_per_km2": density[1]}
    options = {**base.env_options, "terrain": {**base.env_options.get("terrain", {}), "obstacles": obstacles}}
    per_world = sum(c.world == base.cases[0].world for c in base.cases)
    env: Any = navrl.make_vec(base.env_id, num_envs=per_world, **options)
    drawn: list[TestCase] = []
    for world in range(-(-cases // per_world)):
        env.reset(seed=base.seed + 1000 * world, options={"world": world})
        for i in range(per_world):
            x, y, yaw = (round(float(v), 4) for v in env.pose[i])
            drawn.append(TestCase(world, (x, y, yaw), tuple(round(float(v), 4) for v in env.goal[i])))  # type: ignore[arg-type]
    env.close()
    return TestSet(
        name="rough-terrain-obstacles",
        env_id=base.env_id,
        env_options=options,
        cases=tuple(drawn[:cases]),
        description=f"{base.name}'s worlds with {density[0]:g} boulders and {density[1]:g} pits per km^2, "
        "cases drawn as it was drawn",
        seed=base.seed,
        command=f"{COMMAND} --terrain obstacles --obstacles {density[0]:g} {density[1]:g} --cases {cases}",
        purpose="test",
    )


def run_chunk(spec: str, level: str, test_set: TestSet, first: int, count: int, max_steps: int) -> dict[str, Any]:
    """``records`` (dicts) of ``count`` cases of ``test_set`` from ``first`` on, run by ``spec`` in MuJoCo at
    ``level``, and the chunk's ``cpu_s`` (this process's CPU time) and ``wall_s``."""
    import time

    import torch

    from navrl.eval.evaluate import evaluate
    from navrl.policies import make_policy

    cpu, wall = time.process_time(), time.perf_counter()
    torch.set_num_threads(1)
    warnings.filterwarnings("ignore", message=".*is evaluated.*")  # the transfer, said in the table header
    subset = replace(test_set, cases=test_set.cases[first : first + count])
    policy, sensing = make_policy(spec)
    overrides = {"dynamics": "mujoco", "physics": {"friction": level}}
    result = evaluate(
        policy,
        subset,
        sensing=sensing,
        overrides=overrides,
        max_episode_steps=max_steps,
        transfer=TRANSFER if spec.startswith("agent:") else (),
    )
    records = [{**r.as_dict(), "case": first + r.case} for r in result.records]
    return {"records": records, "cpu_s": time.process_time() - cpu, "wall_s": time.perf_counter() - wall}


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).parents[1] / "results" / "table-ii")
    parser.add_argument(
        "--test-set", default=TEST_SET, help=f"the reporting set (default {TEST_SET}: its first --cases)"
    )
    parser.add_argument("--cases", type=int, default=CASES, help=f"cases per friction level (default {CASES})")
    parser.add_argument("--levels", nargs="+", default=list(FRICTION_LEVELS), choices=list(FRICTION_LEVELS))
    parser.add_argument(
        "--agent-original", default=ORIGINAL, help=f"agent:NAME, agent:PATH or RUN/best_model.zip (default {ORIGINAL})"
    )
    parser.add_argument("--agent-extended", default=EXTENDED, help=f"the +odom agent (default {EXTENDED})")
    parser.add_argument("--baseline", default=BASELINE, help=f"the baseline's planner spec (default {BASELINE})")
    parser.add_argument("--max-steps", type=int, default=MAX_STEPS, help=f"episode cap (default {MAX_STEPS})")
    parser.add_argument("--terrain", choices=("hills", "obstacles"), default="hills")
    parser.add_argument(
        "--obstacles",
        type=float,
        nargs=2,
        default=OBSTACLES,
        metavar=("BOULDERS", "PITS"),
        help="per km^2, for --terrain obstacles",
    )
    parser.add_argument("--workers", type=int, default=1, help="processes (one core each)")
    parser.add_argument("--chunk", type=int, default=1, help="cases one process runs at a time (one batch)")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    for name, low in (("cases", 1), ("max_steps", 1), ("workers", 1), ("chunk", 1)):
        if getattr(args, name) < low:
            raise ValueError(f"--{name.replace('_', '-')} must be >= {low}; got {getattr(args, name)}")
    if min(args.obstacles) < 0:
        raise ValueError(f"--obstacles must be >= 0 per km^2; got {args.obstacles}")
    base = load_test_set(args.test_set)
    if base.purpose != "test":
        raise ValueError(f"--test-set {base.name!r} is a {base.purpose} set; Table II reports on a test set")
    if args.cases > len(base.cases):
        raise ValueError(f"--cases {args.cases} exceeds the {len(base.cases)} cases of {base.name}")
    if args.terrain == "obstacles":
        test_set = obstacle_set(base, args.cases, tuple(args.obstacles))
        save_test_set(test_set, args.out / "rough-terrain-obstacles.json")
    else:
        test_set = replace(base, cases=base.cases[: args.cases])
    specs = method_specs(args)
    command = _command(argv if argv is not None else sys.argv[1:])
    records, cost = _run(args, specs, test_set)
    rows, paired = _table(records, args.levels, list(specs))
    stem = "table_ii" if args.terrain == "hills" else "table_ii_obstacles"
    summary = {
        "command": command,
        "test_set": base.name,
        "terrain": args.terrain,
        "cases": args.cases,
        "max_steps": args.max_steps,
        "methods": specs,
        "rows": rows,
        "paired": paired,
        "cost": cost,
    }
    if args.terrain == "obstacles":
        summary["obstacles_per_km2"] = {"boulders": args.obstacles[0], "pits": args.obstacles[1]}
    text = _markdown(summary)
    atomic_write_json(args.out / f"{stem}.json", summary)
    atomic_write_text(args.out / f"{stem}.md", text)
    print(text)
    return args.out


def _command(argv: list[str]) -> str:
    return " ".join([COMMAND, *(shlex.quote(a) for a in argv)])


def _run(
    args: argparse.Namespace, specs: dict[str, str], test_set: TestSet
) -> tuple[dict[tuple[str, str], list[dict[str, Any]]], dict[str, dict[str, float]]]:
    """Every (method, level)'s records, running the chunks not on disk yet, and what they cost (:func:`_cost`)."""
    units = args.out / "units" / args.terrain
    chunks = [(first, min(args.chunk, args.cases - first)) for first in range(0, args.cases, args.chunk)]
    todo: list[Chunk] = []
    done: dict[tuple[str, str], dict[int, dict[str, Any]]] = {}
    for key, spec in specs.items():
        method = identity(spec)
        for level in args.levels:
            done[key, level] = {}
            for first, count in chunks:
                path = units / f"{_slug(key)}-{level}" / f"cases-{first:05d}-{first + count - 1:05d}.json"
                config = {
                    "method": method,
                    "test_set": test_set.name,
                    "terrain": test_set.env_options.get("terrain"),
                    "max_steps": args.max_steps,
                    "level": level,
                    "first": first,
                    "count": count,
                }
                stored = _stored(path, config)
                if stored is None:
                    todo.append((key, level, first, count, path, config))
                else:
                    done[key, level][first] = stored
    _execute(args, specs, test_set, todo, done)
    out = {}
    for (key, level), parts in done.items():
        out[key, level] = [r for first in sorted(parts) for r in parts[first]["records"]]
        merged = units / f"{_slug(key)}-{level}" / "records.json"
        if not merged.exists():
            atomic_write_json(merged, out[key, level])
    return out, _cost(done)


def _cost(done: dict[tuple[str, str], dict[int, dict[str, Any]]]) -> dict[str, dict[str, float]]:
    """Per method: CPU seconds per case and env steps per CPU second of its chunks (one process each)."""
    cost: dict[str, dict[str, float]] = {}
    for (key, _), parts in done.items():
        c = cost.setdefault(key, {"cases": 0, "cpu_s": 0.0, "wall_s": 0.0, "steps": 0})
        for data in parts.values():
            c["cases"] += len(data["records"])
            c["cpu_s"] += float(data.get("cpu_s", 0.0))
            c["wall_s"] += float(data.get("wall_s", 0.0))
            c["steps"] += sum(r["steps"] for r in data["records"])
    for c in cost.values():
        c["cases_per_cpu_min"] = 60.0 * c["cases"] / c["cpu_s"] if c["cpu_s"] else 0.0
        c["steps_per_cpu_s"] = c["steps"] / c["cpu_s"] if c["cpu_s"] else 0.0
    return cost


def _stored(path: Path, config: dict[str, Any]) -> dict[str, Any] | None:
    """A finished chunk (``config``, ``records``, ``cpu_s``, ``wall_s``); None when it is not on disk,
    ``ValueError`` when it was run with other settings."""
    if not path.exists():
        return None
    data = json.loads(path.read_text())
    if data.get("config") != json.loads(json.dumps(config)):
        raise ValueError(
            f"{path} holds results of another configuration ({data.get('config')}, now {config}); "
            "use another --out or delete that folder"
        )
    return dict(data)


def _execute(
    args: argparse.Namespace,
    specs: dict[str, str],
    test_set: TestSet,
    todo: list[Chunk],
    done: dict[tuple[str, str], dict[int, dict[str, Any]]],
) -> None:
    """Run ``todo`` in ``args.workers`` processes, writing each chunk as it finishes (progress bar over cases)."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    if not todo:
        return
    columns = (
        TextColumn("Table II cases"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
    )
    context = multiprocessing.get_context("spawn")  # torch and numba threads do not survive a fork
    with (
        Progress(*columns, disable=args.no_progress) as bar,
        ProcessPoolExecutor(args.workers, mp_context=context) as pool,
    ):
        task = bar.add_task("cases", total=sum(t[3] for t in todo))
        running: dict[Future[dict[str, Any]], Chunk] = {}
        queue = list(todo)
        while queue or running:
            while queue and len(running) < 2 * args.workers:
                item = queue.pop(0)
                key, level, first, count = item[:4]
                running[pool.submit(run_chunk, specs[key], level, test_set, first, count, args.max_steps)] = item
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                key, level, first, count, path, config = running.pop(future)
                data = {"config": config, **future.result()}
                atomic_write_json(path, data)
                done[key, level][first] = data
                bar.advance(task, count)


def _slug(key: str) -> str:
    return key.replace(":", "-")


def _table(
    records: dict[tuple[str, str], list[dict[str, Any]]], levels: list[str], methods: list[str]
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Rows (level, method: success, interval, average timesteps of successes, outcomes) and the paired tests."""
    rows, paired = [], []
    for level in levels:
        for method in methods:
            rs = records[method, level]
            k, n = sum(r["success"] for r in rs), len(rs)
            low, high = wilson_interval(k, n)
            steps = [r["steps"] for r in rs if r["success"]]
            outcomes: dict[str, int] = {}
            for r in rs:
                outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
            rows.append(
                {
                    "level": level,
                    "mu": FRICTION_LEVELS[level],
                    "method": method,
                    "successes": k,
                    "cases": n,
                    "success_pct": 100.0 * k / n,
                    "success_ci95": [100.0 * low, 100.0 * high],
                    "avg_timesteps_success": sum(steps) / len(steps) if steps else None,
                    "outcomes": outcomes,
                }
            )
        success = {m: {r["case"]: bool(r["success"]) for r in records[m, level]} for m in methods}
        for a, b in (("extended", "original"), ("original", "ego-graph:5"), ("extended", "ego-graph:5")):
            paired.append({"level": level, "method": a, "against": b, **paired_test(success[a], success[b])})
    return rows, paired


def _markdown(s: dict[str, Any]) -> str:
    terrain = (
        ""
        if s["terrain"] == "hills"
        else (
            f", with {s['obstacles_per_km2']['boulders']:g} boulders and {s['obstacles_per_km2']['pits']:g} pits "
            "per km^2 "
            "(the seed's unseen-terrain check; cases drawn on them)"
        )
    )
    lines = [
        f"Seed 000's Table II in MuJoCo: {s['cases']} cases per friction level, the first {s['cases']} of "
        f"`{s['test_set']}` (unseen worlds){terrain}. Regenerate with:",
        "",
        f"    {s['command']}",
        "",
        f"Episodes capped at **{s['max_steps']:,} steps** (not the env's 1,500: the seed's medium-friction average",
        "of 1960.5 exceeds its own 1,500-step limit). Friction: high mu = 1.0, medium 0.5, low 0.2 (wheel-ground",
        "Coulomb coefficient). Agents trained on the slip model with mu ~ U(0.1, 1.0) and kept on",
        "`rough-terrain-val` under slip; run here in MuJoCo (a deliberate transfer of dynamics and friction).",
        "Success [95 %]: Wilson interval. Avg timesteps: mean episode length of the successful cases.",
        "Methods: " + "; ".join(f"{k} = `{v}`" for k, v in s["methods"].items()) + ".",
        "",
        "| Friction | Method | Success | Success (%) | [95 %] | Avg timesteps (successes) | Outcomes | Seed 000 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in s["rows"]:
        avg = "-" if r["avg_timesteps_success"] is None else f"{r['avg_timesteps_success']:.1f}"
        outcomes = ", ".join(f"{o} {c}" for o, c in sorted(r["outcomes"].items()))
        seed = SEED_TABLE[r["level"]]
        seed_cell = {"original": f"{seed[0]}, {seed[2]}", "extended": f"{seed[1]}, {seed[3]}"}.get(r["method"], "")
        low, high = r["success_ci95"]
        lines.append(
            f"| {r['level']} ({r['mu']:g}) | {r['method']} | {r['successes']}/{r['cases']} | {r['success_pct']:.0f} "
            f"| {low:.0f}-{high:.0f} | {avg} | {outcomes} | {seed_cell} |"
        )
    lines += [
        "",
        "Paired sign tests on the same cases (wins: cases only the first solved; losses: only the second):",
        "",
        "| Friction | Pair | Wins / losses | Ties | p (two-sided) |",
        "|---|---|---|---|---|",
    ]
    for p in s["paired"]:
        lines.append(
            f"| {p['level']} | {p['method']} vs {p['against']} | {p['wins']} / {p['losses']} | {p['ties']} "
            f"| {p_value(p['p'])} |"
        )
    lines += [
        "",
        "Cost (CPU time of the worker processes, one core each; wall clock depends on the load): "
        + "; ".join(
            f"{k} {c['cases_per_cpu_min']:.2f} cases / CPU-min ({c['steps_per_cpu_s']:.0f} env steps / CPU-s)"
            for k, c in s.get("cost", {}).items()
        )
        + ".",
    ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
