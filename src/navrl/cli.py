"""The ``navrl`` command line: ``navrl demo | eval | testset | train | export | plot | envs | terrain``.

- ``navrl demo``: the main job on its embedded defaults. It evaluates the shipped agents and every
  baseline on the ``rough-terrain-100`` test set (each at its own sensing range), prints seed
  000's table and writes the report (records, tables, plots) to ``--out``; then the Moose agents
  with Greedy and A* on ``moose-10x10`` (``--out/moose-10x10``) and the LidarNav agents with DWA on
  ``lidar-nav-100`` (``--out/lidar-nav-100``).
- ``navrl eval``: policies on a test set, both seeds' tables, a report folder; ``--video N``: MP4 and GIF of
  the first N cases per method in ``OUT/videos/<method>/case-<k>.mp4|.gif``.
- ``navrl testset generate|show NAME``: regenerate or describe a shipped test set.
- ``navrl train``: train an agent (presets, overrides, a scenario by name, checkpoints, ``--resume``),
  the one training path; ``navrl plot``: training curves of run folders; ``navrl export RUN --name
  NAME``: a run's best (or ``--model final``) agent with its training record, the one shipping path;
  ``navrl export RUN --onnx [OUT]`` / ``navrl export --agent NAME --onnx [OUT]``: its ONNX model.
- ``navrl envs``: the table of registered environments.
- ``navrl terrain``: generate a terrain, print its statistics and save its heatmap.

One module above ~500 lines on purpose: the argument parser of every subcommand and its thin
handler; the work itself lives in the packages the handlers import.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from dataclasses import asdict, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

import navrl


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="navrl", description="Learned navigation for mobile robots.")
    parser.add_argument("--version", action="version", version=f"navrl {navrl.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="the main job: shipped agents and baselines on a test set, tables, report")
    demo.add_argument(
        "--test-set",
        default=None,
        help="only this RoughTerrain test set (name or file); default: rough-terrain-100, moose-10x10, lidar-nav-100",
    )
    demo.add_argument("--seed", type=int, default=0, help="seed of the example episode picture")
    demo.add_argument("--out", type=Path, default=Path("runs/demo"), help="folder for the report")

    sub.add_parser("envs", help="list the registered environments")

    ev = sub.add_parser(
        "eval",
        help="evaluate policies on a test set and report the seeds' tables",
        description="Evaluate policies on a test set and write the env's tables (seed 000 and 003 for the terrain "
        "envs, seed 002's per scenario for LidarNav) with 95 % intervals and paired tests. A policy spec is "
        "NAME[:ARG][@SENSING], e.g. ego-graph:5, potential-field@zero, agent:NAME; without @SENSING a planner "
        "runs with the sensing it corresponds to (in a --scenario: the scenario's), an agent with its own, in "
        "the env it was trained in (its scenario; a contradicting --scenario / --env-option is refused).",
    )
    ev.add_argument("--policy", action="append", required=True, help="policy spec; repeat for several")
    ev.add_argument("--test-set", default="rough-terrain-100", help="shipped name or path of a test-set file")
    ev.add_argument("--env", default=None, help="env id (checked against the test set's)")
    ev.add_argument("--sensing", default=None, help="sensing for every policy without @SENSING")
    ev.add_argument(
        "--scenario",
        action="append",
        default=[],
        help="env scenario (LidarNav: no-obstacles, range-15, lidar-15, lidar-15-down-10); repeat for several: "
        "planners run in each, an agent in the one it was trained in",
    )
    ev.add_argument(
        "--env-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="env option for every run, e.g. world.obstacles=5 (not one the test set fixes)",
    )
    ev.add_argument(
        "--transfer",
        action="append",
        default=[],
        metavar="FIELD",
        help="env config field an agent runs with another value than it was trained with, on purpose "
        "(warned about, not refused), e.g. --env-option dynamics=quadrotor --transfer dynamics",
    )
    ev.add_argument("--trajectories", type=int, default=4, help="cases whose paths are plotted")
    ev.add_argument(
        "--video",
        type=int,
        default=0,
        metavar="N",
        help="MP4 and GIF of the first N cases per method: OUT/videos/<method>/case-<k>.mp4|.gif",
    )
    ev.add_argument("--out", type=Path, default=None, help="run folder (default runs/eval-<test set>)")

    tr = sub.add_parser("train", help="train an agent on the batched env (presets + overrides, checkpoints, resume)")
    tr.add_argument("--env", default="navrl/RoughTerrain-v0")
    tr.add_argument(
        "--sensing",
        default=None,
        help="sensing input (default: the env's own after its options; in a --scenario: the scenario's)",
    )
    tr.add_argument(
        "--scenario",
        default=None,
        help="env scenario (LidarNav: no-obstacles, range-15, lidar-15, lidar-15-down-10); same as --set env.scenario=",
    )
    tr.add_argument(
        "--algo", default="ppo", help="ppo, a2c, dqn, sac, recurrent-ppo, rainbow, rainbow-lstm, or a registered one"
    )
    tr.add_argument("--timesteps", type=int, default=None, help="total env steps (default: 1,000,000)")
    tr.add_argument("--seed", type=int, default=None)
    tr.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override, e.g. hyperparams.gamma=0.995"
    )
    tr.add_argument("--out", type=Path, required=True, help="run folder")
    tr.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in --out from its last checkpoint, on its saved config; --timesteps and "
        "--set max_minutes= may extend a finished or stopped run",
    )
    tr.add_argument("--no-progress", action="store_true")

    pl = sub.add_parser("plot", help="training curves of one or several run folders in one figure")
    pl.add_argument("runs", type=Path, nargs="+")
    pl.add_argument("--out", type=Path, default=Path("runs/curves.png"))

    ts = sub.add_parser(
        "testset",
        help="generate or show a test set (a shipped one, or one drawn like it from other seeds)",
        description="navrl testset generate --like rough-terrain-100 --world-seed 7 --case-seed 7 --worlds 20 "
        "--out my-set.json draws a set exactly as rough-terrain-100 is drawn, from other worlds and cases; "
        "navrl eval --test-set my-set.json runs it.",
    )
    ts.add_argument("action", choices=["generate", "show"])
    ts.add_argument("name", nargs="?", default=None, help="a shipped set (generate: regenerate it; show: describe)")
    ts.add_argument("--out", type=Path, default=None, help="file to write")
    ts.add_argument("--like", default=None, help="draw a new set as this shipped set is drawn")
    ts.add_argument("--world-seed", type=int, default=None, help="seed of the new set's worlds")
    ts.add_argument("--case-seed", type=int, default=None, help="seed of the new set's start/goal cases")
    ts.add_argument("--worlds", type=int, default=None, help="number of worlds")
    ts.add_argument("--cases-per-world", type=int, default=None, help="cases drawn on each world")
    ts.add_argument("--purpose", choices=["test", "validation"], default=None, help="what the set is for")
    ts.add_argument("--set-name", dest="set_name", default=None, help="name recorded in the file")
    ts.add_argument(
        "--overwrite-shipped", action="store_true", help="allow writing over a shipped test-set file (regeneration)"
    )

    terrain = sub.add_parser("terrain", help="generate a terrain, print statistics, save a heatmap")
    terrain.add_argument("--kind", choices=["hills", "perlin"], default="hills")
    terrain.add_argument("--seed", type=int, default=0)
    terrain.add_argument("--size-m", type=float, default=200.0)
    terrain.add_argument("--cell-m", type=float, default=0.1)
    terrain.add_argument("--out", type=Path, default=Path("runs/terrain.png"))

    export = sub.add_parser(
        "export",
        help="ship a run's agent, with its training record, under a name (loads as agent:NAME)",
        description="The one way agents are shipped: navrl export RUN --name NAME writes "
        "src/navrl/agents/shipped/NAME.zip from the run's best_model.zip (or --model final).",
    )
    export.add_argument("run", type=Path, nargs="?", default=None, help="run folder of navrl train")
    export.add_argument("--name", default=None, help="agent name (the file is NAME.zip)")
    export.add_argument("--agent", default=None, help="with --onnx: a shipped agent's name or an agent file")
    export.add_argument(
        "--onnx",
        nargs="?",
        const="",
        default=None,
        metavar="OUT",
        help="write the ONNX model of the run's agent (default RUN/best_model.onnx) or of --agent (default NAME.onnx)",
    )
    export.add_argument("--out", type=Path, default=None, help="folder (default: the package's shipped agents)")
    export.add_argument(
        "--model",
        choices=["best", "final"],
        default="best",
        help="best_model.zip (kept on the run's selection set) or final_model.zip (the last model)",
    )
    export.add_argument("--label", default=None, help="name recorded in the file, printed by tables (default NAME)")

    _add_ecosystem_parsers(sub)
    args = parser.parse_args(argv)
    try:
        if args.command in ECOSYSTEM_COMMANDS:
            return _ecosystem(args)
        if args.command == "demo":
            return _demo(args)
        if args.command == "envs":
            return _envs()
        if args.command == "eval":
            return _eval(args, argv)
        if args.command == "testset":
            return _testset(args)
        if args.command == "train":
            return _train(args)
        if args.command == "export" and (args.onnx is not None or args.agent is not None):
            return _export_onnx(args)
        if args.command == "export":
            from navrl.agents.agent_file import SHIPPED_DIR, export_agent

            if args.run is None or args.name is None:
                raise ValueError("navrl export RUN --name NAME ships a run's agent (or give --onnx [OUT])")
            _writable_folder(args.out or SHIPPED_DIR)
            path = export_agent(args.run, args.name, args.out or SHIPPED_DIR, model=args.model, label=args.label)
            print(f"wrote {path}")
            return 0
        if args.command == "plot":
            from navrl.viz.curves import plot_runs

            _writable_folder(args.out.parent)
            print(f"wrote {plot_runs(args.runs, args.out)}")
            return 0
        return _terrain(args)
    except ValueError as err:  # bad input: a clear message, no stack trace
        print(f"navrl {args.command}: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # a full disk, a folder gone: what was saved before it stays (atomic writes)
        print(f"navrl {args.command}: error: {err}", file=sys.stderr)
        return 1


def _export_onnx(args: argparse.Namespace) -> int:
    """``navrl export RUN --onnx [OUT]`` / ``navrl export --agent NAME --onnx [OUT]``: the agent's ONNX model."""
    from navrl.agents.agent_file import resolve_agent
    from navrl.agents.onnx_export import export_agent_onnx

    if (args.run is None) == (args.agent is None):
        raise ValueError("--onnx needs a run folder or --agent NAME (one of the two)")
    if args.onnx is None:
        raise ValueError("--agent is for --onnx: navrl export --agent NAME --onnx [OUT]")
    if args.agent is not None:
        source = resolve_agent(args.agent)
        default = Path(f"{source.stem}.onnx")
    else:
        source = args.run / f"{args.model}_model.zip"
        if not source.is_file():
            raise ValueError(f"{args.run} has no {source.name} (--model final exports the last model)")
        default = source.with_suffix(".onnx")
    out = Path(args.onnx) if args.onnx else default
    _writable_folder(out.parent)
    print(f"wrote {export_agent_onnx(source, out)}")
    return 0


def _writable_folder(path: Path, flag: str = "--out") -> None:
    """``ValueError`` unless ``path`` is a folder navrl can write to, or can be created as one (checked
    before any work: a result that cannot be saved is found before hours of training)."""
    if path.exists() and not path.is_dir():
        raise ValueError(f"{flag} {path} is a file, not a folder")
    probe = path
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise ValueError(f"{flag} {path} lies under {probe}, which is a file, not a folder")
    try:
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as err:
        raise ValueError(f"{flag} {path}: cannot write in {probe} ({err.strerror or err})") from None


DEMO_POLICIES = (
    "agent:rainbow-lstm-zero",
    "agent:ppo-zero",
    "potential-field",
    "agent:rainbow-lstm-immediate",
    "agent:ppo-immediate",
    "ego-graph:1",
    "agent:rainbow-lstm-local-centered",
    "agent:ppo-local-centered",
    "agent:rainbow-lstm-local-ahead",
    "agent:ppo-local-ahead",
    "ego-graph:5",
    "greedy",
    "a-star",
    "bearing-only",
    "random",
)
"""The main job on rough-terrain-100: each shipped agent (seed 000's Rainbow-LSTM with attention,
and PPO) beside its matching baseline (seed 000's pairing: zero range vs Baseline-1, immediate
range vs Baseline-2 depth 1, local range vs Baseline-2 depth 5), then the other baselines."""
ATTENTION_AGENT = "rainbow-lstm-local-ahead"
"""Its self-attention along one rough-terrain-100 episode is drawn into the demo report."""
MOOSE_DEMO_POLICIES = ("agent:moose-ppo", "agent:moose-a2c-paper", "greedy", "a-star")
"""moose-10x10 (seed 003): navrl's learned policy, the paper's A2C as it was, Greedy, A* (full map)."""
LIDAR_DEMO_AGENTS = {
    "lidar-15": ("lidar-nav-sac-lidar-15", "lidar-nav-ppo-lidar-15"),
    "lidar-15-down-10": ("lidar-nav-sac-lidar-15-down-10", "lidar-nav-ppo-lidar-15-down-10"),
}
"""lidar-nav-100 (seed 002): SAC and PPO with the full and the pooled lidar; DWA runs in every scenario."""


def _demo(args: argparse.Namespace) -> int:
    from navrl.agents.agent_file import shipped_agents

    out: Path = args.out
    _writable_folder(out)
    shipped = shipped_agents()

    def available(specs: tuple[str, ...]) -> list[str]:
        return [p for p in specs if not p.startswith("agent:") or p.removeprefix("agent:") in shipped]

    test_set = args.test_set or "rough-terrain-100"
    _run_evaluations(available(DEMO_POLICIES), test_set, None, 4, out, "navrl demo", full_tables=False)
    _save_pictures(out, "navrl/RoughTerrain-v0", "zero", args.seed)
    if ATTENTION_AGENT in shipped:
        from navrl.eval.attention import plot_attention, record_attention

        episode = record_attention(ATTENTION_AGENT, "rough-terrain-100", case=0)
        print(f"attention of {ATTENTION_AGENT} along case 0: {plot_attention(episode, out / 'attention.png')}")
    print(f"report (tables, episode records, plots) in {out}/")
    if args.test_set is None:  # the whole main job: the other two protocols too
        _run_evaluations(available(MOOSE_DEMO_POLICIES), "moose-10x10", None, 4, out / "moose-10x10", "navrl demo")
        print(f"moose-10x10 report in {out / 'moose-10x10'}/")
        agents = [f"agent:{a}" for names in LIDAR_DEMO_AGENTS.values() for a in names if a in shipped]
        lidar = out / "lidar-nav-100"
        _run_evaluations(
            [*agents, "dwa"], "lidar-nav-100", None, 0, lidar, "navrl demo", scenarios=list(LIDAR_DEMO_AGENTS)
        )
        print(f"lidar-nav-100 table in {lidar}/")
    from navrl.eval.html_report import write_html_report

    print(f"HTML report (open in a browser): {write_html_report(out)}")
    return 0


def _eval(args: argparse.Namespace, argv: list[str] | None) -> int:
    out = args.out or Path("runs") / f"eval-{Path(args.test_set).stem}"
    if args.video < 0:
        raise ValueError(f"--video must be >= 0 (cases recorded per method); got {args.video}")
    _writable_folder(out)
    command = "navrl " + " ".join(argv if argv is not None else sys.argv[1:])
    from navrl.agents.train import parse_overrides

    options = parse_overrides(args.env_option)
    _run_evaluations(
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


def _run_evaluations(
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


def _save_pictures(out: Path, env_id: str, sensing: str, seed: int) -> None:
    """A heatmap of the first world and the last frame of one bearing-only episode."""
    import gymnasium as gym

    from navrl.core.io import atomic_write_bytes
    from navrl.planners import BearingOnly
    from navrl.viz.terrain_plot import plot_terrain

    env = gym.make(env_id, sensing=sensing, render_mode="rgb_array")
    obs, info = env.reset(seed=seed)
    policy = BearingOnly()
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(int(policy.act(obs[None])[0]))
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    batched = env.unwrapped.batched  # type: ignore[attr-defined]
    plot_terrain(batched.terrain_of(0), title=f"world {info['world_id']}", path=out / "terrain.png")
    atomic_write_bytes(out / "episode.png", _png(frame))


def _png(frame: np.ndarray) -> bytes:
    import io

    from matplotlib.image import imsave

    buffer = io.BytesIO()
    imsave(buffer, frame, format="png")
    return buffer.getvalue()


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


def _train(args: argparse.Namespace) -> int:
    import yaml

    from navrl.agents.train import parse_overrides, resolve_config, train
    from navrl.eval.training import training_evaluator

    _writable_folder(args.out)
    if args.resume:
        config = _extended(_saved_config(args.out / "config.yaml"), args)
    else:
        overrides = parse_overrides(args.set)
        for key in ("timesteps", "seed"):
            if getattr(args, key) is not None:
                overrides[key] = getattr(args, key)
        if args.scenario is not None:
            overrides.setdefault("env", {})["scenario"] = args.scenario
        config = resolve_config(args.env, args.algo, _train_sensing(args.env, args.sensing, overrides), overrides)
    print(yaml.safe_dump({"resolved config": asdict(config)}, sort_keys=False), end="")
    evaluator = training_evaluator(config)  # a bad or test-set selection set fails here, before training
    teacher = _teacher(config)
    final = train(
        config, args.out, resume=args.resume, progress=not args.no_progress, evaluator=evaluator, teacher=teacher
    )
    print(f"agent: {final}  (evaluate with: navrl eval --policy agent:{final})")
    return 0


def _saved_config(saved: Path) -> Any:
    """The config of the run a ``--resume`` continues; ``ValueError`` naming ``config.yaml`` if it is damaged."""
    import yaml

    from navrl.agents.train import TrainConfig

    if not saved.is_file():
        raise ValueError(f"cannot resume: {saved} does not exist (no run in {saved.parent})")
    try:
        record = yaml.safe_load(saved.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise ValueError(f"cannot resume: {saved} is not readable YAML ({' '.join(str(err).split())})") from None
    if not isinstance(record, dict) or not isinstance(record.get("config"), dict):
        raise ValueError(f"cannot resume: {saved} holds no 'config' mapping (empty or not navrl train's)")
    unknown = sorted(set(record["config"]) - set(TrainConfig.__dataclass_fields__))
    if unknown:
        raise ValueError(f"cannot resume: {saved} has unknown train option(s) {unknown}")
    try:
        return TrainConfig(**record["config"])
    except (ValueError, TypeError) as err:
        raise ValueError(f"cannot resume: {saved}: {err}") from None


def _teacher(config: Any) -> Any:
    """The policy ``hyperparams.teacher`` names for an imitation algorithm (``dagger``: one with a
    ``set_teacher``), else None."""
    from navrl.agents.algorithms import get_algorithm
    from navrl.policies import make_policy

    cls = get_algorithm(config.algo).cls
    if not hasattr(cls, "set_teacher"):
        return None
    spec = config.hyperparams.get("teacher", cls.__init__.__kwdefaults__["teacher"])
    teacher = make_policy(spec, seed=config.seed)[0]
    options = config.hyperparams.get("teacher_options")
    if options:
        if not hasattr(teacher, "config"):
            raise ValueError(f"hyperparams.teacher_options: teacher {spec!r} takes no config; got {options!r}")
        teacher = type(teacher)(options)  # the planner's config class checks the fields, naming them
    return teacher


RESUME_OPTIONS = ("max_minutes",)
"""The ``--set`` keys a ``--resume`` may change (besides ``--timesteps``): a budget, never what is learned."""


def _extended(config: Any, args: argparse.Namespace) -> Any:
    """The saved ``config`` with a resume's ``--timesteps`` and ``--set max_minutes=`` applied (a longer or
    time-boxed continuation); any other option is refused, naming it: the run would change what it learns."""
    from navrl.agents.train import parse_overrides

    overrides = parse_overrides(args.set)
    keys = [item.partition("=")[0].strip() for item in args.set]
    refused = sorted(set(keys) - set(RESUME_OPTIONS)) + (["--seed"] if args.seed is not None else [])
    if refused:
        raise ValueError(
            f"--resume continues the run on its saved config; it may change only --timesteps and --set "
            f"{'/'.join(RESUME_OPTIONS)}=, not {refused}"
        )
    if args.timesteps is not None:
        overrides["timesteps"] = args.timesteps
    return replace(config, **overrides) if overrides else config


def _train_sensing(env_id: str, sensing: str | None, overrides: dict[str, Any]) -> str:
    """The sensing a run trains with: ``--sensing``, else the env's own under the given env options
    (a scenario's, for LidarNav). A ``--sensing`` that contradicts the scenario is refused: the env
    would silently replace the scenario's sensing by it."""
    options = overrides.get("env", {})
    if not isinstance(options, dict):
        raise ValueError(f"env options must be key=value pairs (--set env.KEY=VALUE); got env={options!r}")
    if sensing is not None and "scenario" not in options:
        return sensing
    if env_id not in navrl.ENV_IDS:
        raise ValueError(f"unknown env {env_id!r}; known: {', '.join(navrl.ENV_IDS)}")
    env: Any = navrl.make_vec(env_id, num_envs=1, **options)  # spaces only: no world is generated
    own = str(env.config.sensing)  # every env's config dataclass carries its resolved sensing
    if sensing is not None and sensing != own:
        raise ValueError(
            f"scenario {options['scenario']!r} senses {own!r}; --sensing {sensing!r} contradicts it "
            "(leave --sensing out, or pick another scenario)"
        )
    return own


def _testset(args: argparse.Namespace) -> int:
    from navrl.eval.test_sets import (
        draw_test_set,
        generate_test_set,
        is_shipped_file,
        load_test_set,
        save_test_set,
        shipped_path,
    )

    if args.action == "show":
        if args.name is None:
            raise ValueError("navrl testset show needs a test-set name or file")
        ts = load_test_set(args.name)
        print(f"{ts.name} ({ts.purpose}): {len(ts.cases)} cases on {len(ts.worlds)} worlds of {ts.env_id}")
        print(ts.description)
        print(f"env options: {json.dumps(ts.env_options)}; regenerate: {ts.command}")
        return 0
    if args.out is not None:
        _writable_folder(args.out.parent, "--out's folder")
    drawn = (args.like, args.world_seed, args.case_seed, args.worlds, args.cases_per_world)
    drawing = any(v is not None for v in drawn)
    if args.name is not None and args.like is not None:
        raise ValueError("give either a shipped set's NAME (regenerate it) or --like NAME (draw a new one), not both")
    if drawing:
        if args.like is None:
            raise ValueError("--world-seed, --case-seed, --worlds and --cases-per-world need --like NAME")
        if args.out is None:
            raise ValueError("a drawn test set needs --out PATH (shipped files are never overwritten by a new draw)")
        ts = draw_test_set(
            args.like,
            name=args.set_name,
            world_seed=args.world_seed,
            case_seed=args.case_seed,
            worlds=args.worlds,
            cases_per_world=args.cases_per_world,
            purpose=args.purpose,
            out=args.out,
        )
    else:
        if args.name is None:
            raise ValueError("navrl testset generate needs a shipped set's NAME or --like NAME")
        ts = generate_test_set(args.name)
    path = args.out or shipped_path(ts.name)
    if is_shipped_file(path) and not args.overwrite_shipped:
        raise ValueError(f"{path} is a shipped test set; pass --overwrite-shipped to regenerate it, or --out PATH")
    save_test_set(ts, path)
    print(f"wrote {len(ts.cases)} cases ({ts.purpose}) to {path}")
    return 0


def _envs() -> int:
    from rich.console import Console
    from rich.table import Table

    from navrl.envs.registration import sensing_modes

    table = Table(title="navrl environments")
    for col in ("id", "sensing", "observation space", "action space"):
        table.add_column(col)
    for env_id in navrl.ENV_IDS:
        for sensing in sensing_modes(env_id):
            env = navrl.make_vec(env_id, num_envs=1, sensing=sensing)  # spaces only: no world is generated
            table.add_row(env_id, sensing, _space(env.single_observation_space), _space(env.single_action_space))
    Console().print(table)
    return 0


def _space(space: Any) -> str:
    """A space in a few words: ``Box(-1.0, 1.0, (2,), float32)``, or ``Box(3,)`` when bounds differ per element."""
    import gymnasium as gym

    if isinstance(space, gym.spaces.Dict):
        return "Dict(" + ", ".join(f"{k}: {_space(v)}" for k, v in space.spaces.items()) + ")"
    if isinstance(space, gym.spaces.Box) and (np.ptp(space.low) > 0 or np.ptp(space.high) > 0):
        return f"Box{space.shape}"
    return str(space)


def _terrain(args: argparse.Namespace) -> int:
    from navrl.viz.terrain_plot import plot_slope_histogram, plot_terrain
    from navrl.worlds.generators import TerrainConfig, generate_terrain

    _writable_folder(args.out.parent, "--out's folder")
    config = TerrainConfig(kind=args.kind, size_m=args.size_m, cell_m=args.cell_m)
    terrain = generate_terrain(config, np.random.default_rng(args.seed))
    for key, value in terrain.stats().items():
        print(f"{key:>26s}  {value:10.4f}")
    plot_terrain(terrain, title=f"{args.kind}, seed {args.seed}", path=args.out)
    slope_path = args.out.with_name(args.out.stem + "_slopes.png")
    plot_slope_histogram(terrain, path=slope_path)
    print(f"wrote {args.out} and {slope_path}")
    return 0


ECOSYSTEM_COMMANDS = ("zoo-hyperparams", "report", "sweep")
"""Issue 22's subcommands: RL Zoo hyperparameter files, the HTML report, Ray Tune sweeps."""


def _add_ecosystem_parsers(sub: Any) -> None:
    zoo = sub.add_parser(
        "zoo-hyperparams",
        help="write RL Zoo 3 hyperparameter files (one per algorithm) generated from navrl's presets",
        description="Writes OUT/<algo>.yml for rl_zoo3.train; train with: python -m rl_zoo3.train --algo ppo "
        "--env navrl-zoo/RoughTerrain-ppo-local-ahead-v0 --gym-packages navrl.agents.zoo -conf OUT/ppo.yml",
    )
    zoo.add_argument("out", type=Path, help="folder for the files")
    report = sub.add_parser(
        "report",
        help="one self-contained HTML file of an evaluation or training folder (tables, curves, videos, replays)",
    )
    report.add_argument(
        "dir", type=Path, help="folder of navrl eval --out or navrl train --out (or one holding several)"
    )
    report.add_argument("--out", type=Path, default=None, help="HTML file (default DIR/report.html)")
    sweep = sub.add_parser(
        "sweep",
        help="a hyperparameter search over navrl train with Ray Tune (ASHA on validation success; navrl[sweep])",
        description="CONFIG.yaml: env, algo, sensing, timesteps, set, search, num_samples, max_concurrent, asha "
        "(see navrl.eval.sweep). Writes OUT/results.csv|md and OUT/best_config.yaml.",
    )
    sweep.add_argument("config", type=Path, help="sweep config (YAML)")
    sweep.add_argument("--address", default=None, help="join this Ray cluster (default: a local Ray)")
    sweep.add_argument("--out", type=Path, default=None, help="folder (default runs/sweep-<CONFIG stem>)")


def _ecosystem(args: argparse.Namespace) -> int:
    if args.command == "zoo-hyperparams":
        from navrl.agents.zoo import write_zoo_hyperparams

        _writable_folder(args.out, "OUT")
        for path in write_zoo_hyperparams(args.out):
            print(f"wrote {path}")
        return 0
    if args.command == "report":
        from navrl.eval.html_report import write_html_report

        if args.out is not None:
            _writable_folder(args.out.parent, "--out's folder")
        print(f"wrote {write_html_report(args.dir, args.out)}")
        return 0
    if args.command == "sweep":
        from navrl.eval.sweep import load_sweep_config, run_sweep

        out = args.out or Path("runs") / f"sweep-{args.config.stem}"
        _writable_folder(out)
        result = run_sweep(load_sweep_config(args.config), out, address=args.address)
        print(f"best: {result['best']['best']}\nretrain: {result['best']['command']}\nresults in {out}/")
        return 0
    raise AssertionError(args.command)


if __name__ == "__main__":
    raise SystemExit(main())
