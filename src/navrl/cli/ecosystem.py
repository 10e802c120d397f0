"""Issue 22's subcommands, navrl beside other tools: ``navrl zoo-hyperparams`` (RL Zoo 3 hyperparameter
files), ``navrl report`` (the self-contained HTML report), ``navrl sweep`` (Ray Tune searches)."""

from __future__ import annotations

import argparse
from pathlib import Path

from navrl.cli.common import Command, writable_folder


def _zoo_hyperparams_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("out", type=Path, help="folder for the files")


def _zoo_hyperparams(args: argparse.Namespace) -> int:
    from navrl.agents.zoo import write_zoo_hyperparams

    writable_folder(args.out, "OUT")
    for path in write_zoo_hyperparams(args.out):
        print(f"wrote {path}")
    return 0


ZOO_HYPERPARAMS = Command(
    "zoo-hyperparams",
    help="write RL Zoo 3 hyperparameter files (one per algorithm) generated from navrl's presets",
    arguments=_zoo_hyperparams_arguments,
    run=_zoo_hyperparams,
    description="Writes OUT/<algo>.yml for rl_zoo3.train; train with: python -m rl_zoo3.train --algo ppo "
    "--env navrl-zoo/RoughTerrain-ppo-local-ahead-v0 --gym-packages navrl.agents.zoo -conf OUT/ppo.yml",
)


def _report_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "dir", type=Path, help="folder of navrl eval --out or navrl train --out (or one holding several)"
    )
    parser.add_argument("--out", type=Path, default=None, help="HTML file (default DIR/report.html)")


def _report(args: argparse.Namespace) -> int:
    from navrl.eval.html_report import write_html_report

    if args.out is not None:
        writable_folder(args.out.parent, "--out's folder")
    print(f"wrote {write_html_report(args.dir, args.out)}")
    return 0


REPORT = Command(
    "report",
    help="one self-contained HTML file of an evaluation or training folder (tables, curves, videos, replays)",
    arguments=_report_arguments,
    run=_report,
)


def _sweep_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", type=Path, help="sweep config (YAML)")
    parser.add_argument("--address", default=None, help="join this Ray cluster (default: a local Ray)")
    parser.add_argument("--out", type=Path, default=None, help="folder (default runs/sweep-<CONFIG stem>)")


def _sweep(args: argparse.Namespace) -> int:
    from navrl.eval.sweep import load_sweep_config, run_sweep

    out = args.out or Path("runs") / f"sweep-{args.config.stem}"
    writable_folder(out)
    result = run_sweep(load_sweep_config(args.config), out, address=args.address)
    print(f"best: {result['best']['best']}\nretrain: {result['best']['command']}\nresults in {out}/")
    return 0


SWEEP = Command(
    "sweep",
    help="a hyperparameter search over navrl train with Ray Tune (ASHA on validation success; navrl[sweep])",
    arguments=_sweep_arguments,
    run=_sweep,
    description="CONFIG.yaml: env, algo, sensing, timesteps, set, search, num_samples, max_concurrent, asha "
    "(see navrl.eval.sweep). Writes OUT/results.csv|md and OUT/best_config.yaml.",
)
