"""``navrl eval``: policies on a test set, the env's tables, a report folder (and videos); the
evaluation loop ``navrl demo`` runs too."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

import navrl
from navrl.cli.common import Command, writable_folder


def _eval_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", action="append", required=True, help="policy spec; repeat for several")
    parser.add_argument("--test-set", default="rough-terrain-100", help="shipped name or path of a test-set file")
    parser.add_argument("--env", default=None, help="env id (checked against the test set's)")
    parser.add_argument("--sensing", default=None, help="sensing for every policy without @SENSING")
    parser.add_argument(
        "--scenario",
        action="append",
        default=[],
        help="env scenario (LidarNav: no-obstacles, range-15, lidar-15, lidar-15-down-10); repeat for several: "
        "planners run in each, an agent in the one it was trained in",
    )
    parser.add_argument(
        "--env-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="env option for every run, e.g. world.obstacles=5 (not one the test set fixes)",
    )
    parser.add_argument(
        "--transfer",
        action="append",
        default=[],
        metavar="FIELD",
        help="env config field an agent runs with another value than it was trained with, on purpose "
        "(warned about, not refused), e.g. --env-option dynamics=quadrotor --transfer dynamics",
    )
    parser.add_argument("--trajectories", type=int, default=4, help="cases whose paths are plotted")
    parser.add_argument(
        "--video",
        type=int,
        default=0,
        metavar="N",
        help="MP4 and GIF of the first N cases per method: OUT/videos/<method>/case-<k>.mp4|.gif",
    )
    parser.add_argument("--out", type=Path, default=None, help="run folder (default runs/eval-<test set>)")


def _eval(args: argparse.Namespace) -> int:
    out = args.out or Path("runs") / f"eval-{Path(args.test_set).stem}"
    if args.video < 0:
        raise ValueError(f"--video must be >= 0 (cases recorded per method); got {args.video}")
    writable_folder(out)
    command = "navrl " + " ".join(args.argv)
    from navrl.agents.train import parse_overrides

    options = parse_overrides(args.env_option)
    run_evaluations(
        args.policy,
        args.test_set,
        args.sensing,
        args.trajectories,
        out,
        command,
        env_id=args.env,
        scenarios=args.scenario,
        env_options=options,
        transfer=tuple(args.transfer),
        videos=args.video,
    )
    if args.video:
        print(f"videos of the first {args.video} cases per method in {out / 'videos'}/")
    print(f"report in {out}/")
    return 0


EVAL = Command(
    "eval",
    help="evaluate policies on a test set and report the seeds' tables",
    arguments=_eval_arguments,
    run=_eval,
    description="Evaluate policies on a test set and write the env's tables (seed 000 and 003 for the terrain "
    "envs, seed 002's per scenario for LidarNav) with 95 % intervals and paired tests. A policy spec is "
    "NAME[:ARG][@SENSING], e.g. ego-graph:5, potential-field@zero, agent:NAME; without @SENSING a planner "
    "runs with the sensing it corresponds to (in a --scenario: the scenario's), an agent with its own, in "
    "the env it was trained in (its scenario; a contradicting --scenario / --env-option is refused).",
)


def run_evaluations(
    specs: list[str],
    test_set_name: str,
    sensing: str | None,
    trajectories: int,
    out: Path,
    command: str,
    *,
    env_id: str | None = None,
    full_tables: bool = True,
    scenarios: list[str] | None = None,
    env_options: dict[str, Any] | None = None,
    transfer: tuple[str, ...] = (),
    videos: int = 0,
) -> None:
    """Evaluate every spec (in every scenario: planners in each, agents in their own), print and write the tables."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from navrl.eval.evaluate import evaluate
    from navrl.eval.report import print_tables, write_report
    from navrl.eval.test_sets import load_test_set
    from navrl.policies import make_policy

    test_set = load_test_set(test_set_name)
    planners = [make_policy(spec) for spec in specs]  # fail on a bad spec before any work
    runs = _scenario_runs(planners, specs, scenarios or [])
    evaluations = []
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn()) as bar:
        for scenario, (policy, own_sensing), spec in runs:
            run_sensing = sensing if sensing and "@" not in spec else own_sensing
            if scenario is not None and "@" not in spec and not sensing and not hasattr(policy, "check_env"):
                run_sensing = None  # a planner in a scenario: the scenario's sensing
            overrides = {**(env_options or {}), **({"scenario": scenario} if scenario is not None else {})}
            where = ", ".join(str(v) for v in (run_sensing, scenario) if v is not None) or "default"
            task = bar.add_task(f"{policy.name:>16s} ({where})", total=len(test_set.cases))
            evaluations.append(
                evaluate(
                    policy,
                    test_set,
                    sensing=run_sensing,
                    env_id=env_id,
                    overrides=overrides,
                    trajectories=trajectories,
                    on_case=partial(_advance, bar, task),
                    transfer=transfer,
                    videos=videos,
                    video_dir=out,
                )
            )
    print_tables(evaluations, test_set.name, seed003=full_tables, env_id=test_set.env_id)
    write_report(out, evaluations, test_set=test_set, command=command, terrain_of=_terrain_lookup(test_set))


def _scenario_runs(planners: list[Any], specs: list[str], scenarios: list[str]) -> list[tuple[str | None, Any, str]]:
    """(scenario, (policy, sensing), spec) per run, grouped by scenario in the given order.

    Without scenarios every spec runs once (an agent in the env it was trained in). With them a
    planner runs in each, an agent in the one it was trained in (one trained without a scenario
    option in each: evaluation refuses what differs from its training env).
    """
    if not scenarios:
        return [(None, p, s) for p, s in zip(planners, specs, strict=True)]
    for (policy, _), spec in zip(planners, specs, strict=True):
        trained = getattr(policy, "env_options", {}).get("scenario") if hasattr(policy, "check_env") else None
        if trained is not None and trained not in scenarios:
            raise ValueError(
                f"{spec} was trained in scenario {trained!r}; --scenario gives {', '.join(scenarios)} "
                f"(add --scenario {trained} to evaluate it)"
            )
    runs: list[tuple[str | None, Any, str]] = []
    for scenario in dict.fromkeys(scenarios):
        for (policy, sensing), spec in zip(planners, specs, strict=True):
            trained = getattr(policy, "env_options", {}).get("scenario") if hasattr(policy, "check_env") else None
            if trained is None or trained == scenario:
                runs.append((scenario, (policy, sensing), spec))
    return runs


def _advance(progress: Any, task: Any, _record: Any) -> None:
    progress.advance(task)


def _terrain_lookup(test_set: Any) -> Any:
    """world id -> Terrain of a test set's worlds (for plots); None for envs without terrain."""
    from navrl.core.config import build
    from navrl.worlds.generators import TerrainConfig
    from navrl.worlds.pool import WorldPool, WorldPoolConfig

    if not hasattr(navrl.make_vec(test_set.env_id, num_envs=1).config, "terrain"):  # type: ignore[attr-defined]
        return None
    options = test_set.env_options
    pool = WorldPool(build(TerrainConfig, options.get("terrain")), build(WorldPoolConfig, options.get("pool")), 1)

    def lookup(world: int) -> Any:
        return pool.terrain(pool.acquire_world(world, np.zeros(0, np.int64)))

    return lookup
