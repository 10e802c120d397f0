"""``navrl export``: the one shipping path (a run's agent with its training record, under a name)
and the ONNX model of a run's or a shipped agent."""

from __future__ import annotations

import argparse
from pathlib import Path

from navrl.cli.common import Command, writable_folder


def _export_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", type=Path, nargs="?", default=None, help="run folder of navrl train")
    parser.add_argument("--name", default=None, help="agent name (the file is NAME.zip)")
    parser.add_argument("--agent", default=None, help="with --onnx: a shipped agent's name or an agent file")
    parser.add_argument(
        "--onnx",
        nargs="?",
        const="",
        default=None,
        metavar="OUT",
        help="write the ONNX model of the run's agent (default RUN/best_model.onnx) or of --agent (default NAME.onnx)",
    )
    parser.add_argument("--out", type=Path, default=None, help="folder (default: the package's shipped agents)")
    parser.add_argument(
        "--model",
        choices=["best", "final"],
        default="best",
        help="best_model.zip (kept on the run's selection set) or final_model.zip (the last model)",
    )
    parser.add_argument("--label", default=None, help="name recorded in the file, printed by tables (default NAME)")


def _export(args: argparse.Namespace) -> int:
    if args.onnx is not None or args.agent is not None:
        return _export_onnx(args)
    from navrl.agents.agent_file import SHIPPED_DIR, export_agent

    if args.run is None or args.name is None:
        raise ValueError("navrl export RUN --name NAME ships a run's agent (or give --onnx [OUT])")
    writable_folder(args.out or SHIPPED_DIR)
    path = export_agent(args.run, args.name, args.out or SHIPPED_DIR, model=args.model, label=args.label)
    print(f"wrote {path}")
    return 0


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
    writable_folder(out.parent)
    print(f"wrote {export_agent_onnx(source, out)}")
    return 0


EXPORT = Command(
    "export",
    help="ship a run's agent, with its training record, under a name (loads as agent:NAME)",
    arguments=_export_arguments,
    run=_export,
    description="The one way agents are shipped: navrl export RUN --name NAME writes "
    "src/navrl/agents/shipped/NAME.zip from the run's best_model.zip (or --model final).",
)
