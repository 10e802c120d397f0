"""The ``navrl`` command line: ``navrl demo | eval | testset | train | export | plot | envs | terrain``
(and ``zoo-hyperparams | report | sweep``).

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
- ``navrl zoo-hyperparams | report | sweep``: RL Zoo 3 hyperparameter files, the HTML report, Ray Tune sweeps.

One module per group of subcommands, each a :class:`~navrl.cli.common.Command` (its parser's
arguments and a thin handler): ``demo``, ``evaluate``, ``train`` (and ``plot``), ``export``,
``data`` (``envs``, ``testset``, ``terrain``) and ``ecosystem``. :data:`COMMANDS` lists them in
``navrl --help``'s order and :func:`main` dispatches on it. The work itself lives in the packages
the handlers import (inside the handler: the command line starts without torch).
"""

from __future__ import annotations

import argparse
import sys

import navrl
from navrl.cli import data, demo, ecosystem, evaluate, export, train
from navrl.cli.common import Command

__all__ = ["COMMANDS", "main"]

COMMANDS: tuple[Command, ...] = (
    demo.DEMO,
    data.ENVS,
    evaluate.EVAL,
    train.TRAIN,
    train.PLOT,
    data.TESTSET,
    data.TERRAIN,
    export.EXPORT,
    ecosystem.ZOO_HYPERPARAMS,
    ecosystem.REPORT,
    ecosystem.SWEEP,
)
"""Every subcommand, in the order ``navrl --help`` lists them."""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="navrl", description="Learned navigation for mobile robots.")
    parser.add_argument("--version", action="version", version=f"navrl {navrl.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command_parser = sub.add_parser(command.name, help=command.help, description=command.description)
        if command.arguments is not None:
            command.arguments(command_parser)
    args = parser.parse_args(argv)
    args.argv = sys.argv[1:] if argv is None else argv  # the command as typed: eval records it in its report
    try:
        return {c.name: c for c in COMMANDS}[args.command].run(args)
    except ValueError as err:  # bad input: a clear message, no stack trace
        print(f"navrl {args.command}: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # a full disk, a folder gone: what was saved before it stays (atomic writes)
        print(f"navrl {args.command}: error: {err}", file=sys.stderr)
        return 1
