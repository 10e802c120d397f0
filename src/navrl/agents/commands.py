"""The ``navrl train`` commands that regenerate a run, from what its folder records.

A run folder's ``config.yaml`` holds the resolved config (preset + overrides) and, since issue 15,
its ``parts``: one entry per ``navrl train`` invocation on the folder (``from_steps`` it started at,
the ``timesteps`` and ``max_minutes`` it ran to). A run extended with ``--resume --timesteps`` learns
differently from one started with the longer budget (its learning-rate and exploration schedules
re-span the new total at the resume), so the recipe of such a run is its commands in order:

    from navrl.agents.commands import run_commands
    run_commands(yaml.safe_load(open("runs/X/config.yaml")), "runs/X")
    # ['navrl train --env navrl/RoughTerrain-v0 --algo rainbow-lstm --sensing local-centered --seed 0
    #   --timesteps 10000000 --set eval_every=500000 ... --out runs/X',
    #  'navrl train --resume --out runs/X --timesteps 16000000 --set max_minutes=28']

:func:`train_command` writes a config as the command that resolves to it: every config leaf that
differs from today's preset becomes a ``--set`` (so an agent trained under an older preset still gets
a command that reproduces its config).
"""

from __future__ import annotations

import shlex
from dataclasses import asdict, replace
from typing import Any

import yaml

from navrl.agents.agent_file import flatten
from navrl.agents.train import TrainConfig, resolve_config

NAMED = ("env_id", "algo", "sensing", "seed", "timesteps")
"""Config fields given as their own flags (``--env``, ``--algo``, ...), not as ``--set``."""


def _yaml(value: Any) -> str:
    """``value`` as the YAML that ``--set`` parses back to it, on one line (strings in double quotes
    where YAML needs quotes, so the shell quoting stays readable)."""
    text: str = yaml.safe_dump(value, default_flow_style=True, width=10**6)
    text = text.removesuffix("\n").removesuffix("\n...").strip()
    if isinstance(value, str) and text != value:
        text = yaml.safe_dump(value, default_style='"', width=10**6).strip()
    return text


def train_command(config: TrainConfig, out: str) -> str:
    """The ``navrl train`` command whose options resolve to ``config`` (``ValueError`` if a preset
    field that ``config`` lacks cannot be expressed as an override)."""
    preset = flatten(asdict(resolve_config(config.env_id, config.algo, config.sensing)))
    mine = flatten(asdict(config))
    lost = [k for k in preset if k not in mine and not any(m.startswith(f"{k}.") for m in mine)]
    lost = [k for k in lost if not any(k.startswith(f"{m}.") for m in mine)]
    if lost:
        raise ValueError(f"the config drops preset fields {lost}: no --set removes a field")
    sets = [
        f"--set {shlex.quote(f'{key}={_yaml(value)}')}"
        for key, value in mine.items()
        if key not in NAMED and (key not in preset or preset[key] != value)
    ]
    head = (
        f"navrl train --env {config.env_id} --algo {config.algo} --sensing {config.sensing} "
        f"--seed {config.seed} --timesteps {config.timesteps}"
    )
    return " ".join([head, *sets, f"--out {shlex.quote(out)}"])


def run_commands(record: dict[str, Any], out: str) -> list[str]:
    """The commands that regenerate the run whose ``config.yaml`` is ``record`` (a folder ``out``): its
    first part as a fresh run, each later part as ``--resume`` with that part's budget. A folder made
    before parts were recorded gives one command, the config as it stands (its last part's)."""
    config = TrainConfig(**record["config"])
    parts = record.get("parts") or []
    if not parts:
        return [train_command(config, out)]
    if parts[0]["timesteps"] is None:
        raise ValueError(
            f"{out}: its first part ran before navrl recorded parts; its budget is unknown (parts: {parts})"
        )
    first = replace(config, timesteps=parts[0]["timesteps"], max_minutes=parts[0]["max_minutes"])
    commands = [train_command(first, out)]
    for part in parts[1:]:
        budget = f" --set max_minutes={part['max_minutes']:g}" if part["max_minutes"] else ""
        commands.append(f"navrl train --resume --out {shlex.quote(out)} --timesteps {part['timesteps']}{budget}")
    return commands


__all__ = ["NAMED", "run_commands", "train_command"]
