"""What navrl ships and generates: ``navrl envs`` (the registered environments), ``navrl testset``
(regenerate, describe or draw a test set) and ``navrl terrain`` (a terrain's statistics and heatmap)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

import navrl
from navrl.cli.common import Command, writable_folder


def _envs(_args: argparse.Namespace) -> int:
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


ENVS = Command("envs", help="list the registered environments", run=_envs)


def _testset_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("action", choices=["generate", "show"])
    parser.add_argument("name", nargs="?", default=None, help="a shipped set (generate: regenerate it; show: describe)")
    parser.add_argument("--out", type=Path, default=None, help="file to write")
    parser.add_argument("--like", default=None, help="draw a new set as this shipped set is drawn")
    parser.add_argument("--world-seed", type=int, default=None, help="seed of the new set's worlds")
    parser.add_argument("--case-seed", type=int, default=None, help="seed of the new set's start/goal cases")
    parser.add_argument("--worlds", type=int, default=None, help="number of worlds")
    parser.add_argument("--cases-per-world", type=int, default=None, help="cases drawn on each world")
    parser.add_argument("--purpose", choices=["test", "validation"], default=None, help="what the set is for")
    parser.add_argument("--set-name", dest="set_name", default=None, help="name recorded in the file")
    parser.add_argument(
        "--overwrite-shipped", action="store_true", help="allow writing over a shipped test-set file (regeneration)"
    )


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
        writable_folder(args.out.parent, "--out's folder")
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


TESTSET = Command(
    "testset",
    help="generate or show a test set (a shipped one, or one drawn like it from other seeds)",
    arguments=_testset_arguments,
    run=_testset,
    description="navrl testset generate --like rough-terrain-100 --world-seed 7 --case-seed 7 --worlds 20 "
    "--out my-set.json draws a set exactly as rough-terrain-100 is drawn, from other worlds and cases; "
    "navrl eval --test-set my-set.json runs it.",
)


def _terrain_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--kind", choices=["hills", "perlin"], default="hills")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--size-m", type=float, default=200.0)
    parser.add_argument("--cell-m", type=float, default=0.1)
    parser.add_argument("--out", type=Path, default=Path("runs/terrain.png"))


def _terrain(args: argparse.Namespace) -> int:
    from navrl.viz.terrain_plot import plot_slope_histogram, plot_terrain
    from navrl.worlds.generators import TerrainConfig, generate_terrain

    writable_folder(args.out.parent, "--out's folder")
    config = TerrainConfig(kind=args.kind, size_m=args.size_m, cell_m=args.cell_m)
    terrain = generate_terrain(config, np.random.default_rng(args.seed))
    for key, value in terrain.stats().items():
        print(f"{key:>26s}  {value:10.4f}")
    plot_terrain(terrain, title=f"{args.kind}, seed {args.seed}", path=args.out)
    slope_path = args.out.with_name(args.out.stem + "_slopes.png")
    plot_slope_histogram(terrain, path=slope_path)
    print(f"wrote {args.out} and {slope_path}")
    return 0


TERRAIN = Command(
    "terrain",
    help="generate a terrain, print statistics, save a heatmap",
    arguments=_terrain_arguments,
    run=_terrain,
)
