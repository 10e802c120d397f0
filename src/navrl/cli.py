"""The ``navrl`` command line: ``navrl demo | envs | terrain``.

- ``navrl demo``: the main job on its embedded defaults. Until trained agents exist it runs the
  scripted policies (bearing-only and random) on ``navrl/RoughTerrain-v0`` and prints their table;
  results, episode records and pictures go to ``--out``.
- ``navrl envs``: the table of registered environments.
- ``navrl terrain``: generate a terrain, print its statistics and save its heatmap.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

import navrl
from navrl.core.io import atomic_write_json, atomic_write_text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="navrl", description="Learned navigation for mobile robots.")
    parser.add_argument("--version", action="version", version=f"navrl {navrl.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="run the main job on its defaults and print the result table")
    demo.add_argument("--episodes", type=int, default=400, help="episodes per policy (default 400)")
    demo.add_argument("--num-envs", type=int, default=200, help="robots simulated at once (default 200)")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--out", type=Path, default=Path("runs/demo"), help="folder for results and pictures")

    sub.add_parser("envs", help="list the registered environments")

    terrain = sub.add_parser("terrain", help="generate a terrain, print statistics, save a heatmap")
    terrain.add_argument("--kind", choices=["hills", "perlin"], default="hills")
    terrain.add_argument("--seed", type=int, default=0)
    terrain.add_argument("--size-m", type=float, default=200.0)
    terrain.add_argument("--cell-m", type=float, default=0.1)
    terrain.add_argument("--out", type=Path, default=Path("runs/terrain.png"))

    args = parser.parse_args(argv)
    try:
        if args.command == "demo":
            return _demo(args)
        if args.command == "envs":
            return _envs()
        return _terrain(args)
    except ValueError as err:  # bad input: a clear message, no stack trace
        print(f"navrl {args.command}: error: {err}", file=sys.stderr)
        return 2


def _demo(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
    from rich.table import Table

    from navrl.eval.runner import Policy, run_episodes, summarize
    from navrl.planners import BearingOnly, RandomPolicy

    console = Console()
    if not console.is_terminal:  # CI logs and pipes: wide enough for the table
        console = Console(width=120)
    env_id, sensing = "navrl/RoughTerrain-v0", "zero"
    policies: list[Policy] = [BearingOnly(), RandomPolicy(seed=args.seed)]
    out: Path = args.out
    results: dict[str, Any] = {"env": env_id, "sensing": sensing, "seed": args.seed, "policies": {}}
    episodes_path = out / "episodes.jsonl"
    lines: list[str] = []
    with Progress(
        TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=console
    ) as progress:
        for policy in policies:
            env = navrl.make_vec(env_id, num_envs=min(args.num_envs, args.episodes), sensing=sensing)
            total = env.num_envs * -(-args.episodes // env.num_envs)  # every row runs the same number
            task = progress.add_task(f"{policy.name:>13s}", total=total)
            t0 = time.perf_counter()
            records = run_episodes(
                env, policy, args.episodes, seed=args.seed, on_episode=partial(_advance, progress, task)
            )
            wall = time.perf_counter() - t0
            summary = summarize(records)
            summary["wall_time_s"] = wall
            summary["env_steps_per_s"] = sum(r.steps for r in records) / wall
            results["policies"][policy.name] = summary
            lines += [json.dumps({"policy": policy.name, **r.as_dict()}) for r in records]

    table = Table(title=f"{env_id} (sensing={sensing}), {args.episodes} episodes per policy, seed {args.seed}")
    columns = ("policy", "success %", "tip-over %", "off map %", "timeout %", "steps", "travelled (m)", "ms / decision")
    for col in columns:
        table.add_column(col, justify="right")
    for name, s in results["policies"].items():
        table.add_row(
            name,
            f"{s['success_pct']:.1f}",
            f"{s['tip_over_pct']:.1f}",
            f"{s['off_map_pct']:.1f}",
            f"{s['timeout_pct']:.1f}",
            f"{s['mean_steps']:.0f}",
            f"{s['mean_travelled_distance_m']:.1f}",
            f"{1e3 * s['mean_decision_time_s']:.4f}",
        )
    console.print(table)
    atomic_write_text(episodes_path, "\n".join(lines) + "\n")
    atomic_write_json(out / "results.json", results)
    _save_pictures(out, env_id, sensing, args.seed)
    console.print(f"results, episode records and pictures in {out}/")
    return 0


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


def _envs() -> int:
    from rich.console import Console
    from rich.table import Table

    from navrl.envs.rough_terrain import SENSING, RoughTerrainEnv

    table = Table(title="navrl environments")
    for col in ("id", "sensing", "observation space", "action space"):
        table.add_column(col)
    for sensing in SENSING:
        env = RoughTerrainEnv(num_envs=1, sensing=sensing, terrain={"size_m": 20.0})
        table.add_row("navrl/RoughTerrain-v0", sensing, str(env.single_observation_space), str(env.single_action_space))
    Console().print(table)
    return 0


def _terrain(args: argparse.Namespace) -> int:
    from navrl.viz.terrain_plot import plot_slope_histogram, plot_terrain
    from navrl.worlds.generators import TerrainConfig, generate_terrain

    config = TerrainConfig(kind=args.kind, size_m=args.size_m, cell_m=args.cell_m)
    terrain = generate_terrain(config, np.random.default_rng(args.seed))
    for key, value in terrain.stats().items():
        print(f"{key:>26s}  {value:10.4f}")
    plot_terrain(terrain, title=f"{args.kind}, seed {args.seed}", path=args.out)
    slope_path = args.out.with_name(args.out.stem + "_slopes.png")
    plot_slope_histogram(terrain, path=slope_path)
    print(f"wrote {args.out} and {slope_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
