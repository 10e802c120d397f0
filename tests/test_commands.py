"""navrl.agents.commands: the ``navrl train`` commands a run folder's record regenerates it with."""

from __future__ import annotations

import shlex
from dataclasses import asdict

import pytest
import yaml

from navrl.agents.agent_file import read_meta, resolve_agent, shipped_agents
from navrl.agents.commands import run_commands, train_command
from navrl.agents.hyperparams import parse_overrides
from navrl.agents.train import TrainConfig, resolve_config
from navrl.cli import main


def _resolved(command: str) -> TrainConfig:
    """The config ``navrl train`` resolves ``command`` to (its flags and ``--set`` options)."""
    words = shlex.split(command)
    flags = {words[i]: words[i + 1] for i in range(2, len(words) - 1, 2)}
    sets = [words[i + 1] for i in range(2, len(words) - 1) if words[i] == "--set"]
    overrides = parse_overrides(sets)
    overrides.update(seed=int(flags["--seed"]), timesteps=int(flags["--timesteps"]))
    return resolve_config(flags["--env"], flags["--algo"], flags["--sensing"], overrides)


AGENTS = [name for name in shipped_agents() if (read_meta(resolve_agent(name)).get("training") or {}).get("config")]


@pytest.mark.parametrize("name", AGENTS)
def test_every_shipped_agent_s_config_is_the_one_its_command_resolves_to(name):
    """Written against today's presets, so an agent trained under an older preset still gets its own config."""
    config = TrainConfig(**read_meta(resolve_agent(name))["training"]["config"])
    command = train_command(config, f"runs/{name}")
    assert command.startswith(f"navrl train --env {config.env_id} --algo {config.algo}")
    assert asdict(_resolved(command)) == asdict(config)


def test_an_extended_run_records_its_parts_and_its_commands_regenerate_it(tmp_path):
    out = tmp_path / "run"
    tiny = ["--set", "num_envs=4", "--set", "hyperparams.n_steps=64", "--set", "hyperparams.batch_size=64",
            "--set", "eval_test_set=''", "--set", "checkpoint_every=256", "--no-progress"]  # fmt: skip
    first = ["train", "--algo", "ppo", "--sensing", "zero", "--timesteps", "512", "--out", str(out), *tiny[:-1]]
    assert main([*first, "--no-progress"]) == 0
    assert main(["train", "--resume", "--out", str(out), "--timesteps", "1024", "--set", "max_minutes=5",
                 "--no-progress"]) == 0  # fmt: skip
    record = yaml.safe_load((out / "config.yaml").read_text())
    assert record["parts"] == [
        {"from_steps": 0, "timesteps": 512, "max_minutes": 0.0},
        {"from_steps": 512, "timesteps": 1024, "max_minutes": 5},
    ]
    commands = run_commands(record, str(tmp_path / "again"))
    assert len(commands) == 2 and commands[1].startswith("navrl train --resume")
    for command in commands:  # run them: the same config and the same parts
        assert main([*shlex.split(command)[1:], "--no-progress"]) == 0
    again = yaml.safe_load((tmp_path / "again" / "config.yaml").read_text())
    assert again["config"] == record["config"] and again["parts"] == record["parts"]


def test_a_folder_whose_first_part_was_not_recorded_is_refused_by_name(tmp_path):
    config = asdict(resolve_config("navrl/RoughTerrain-v0", "ppo", "zero"))
    legacy = {"config": config, "parts": [{"from_steps": 0, "timesteps": None, "max_minutes": None},
                                          {"from_steps": 512, "timesteps": 1024, "max_minutes": 5}]}  # fmt: skip
    with pytest.raises(ValueError, match=r"runs/old: its first part ran before navrl recorded parts"):
        run_commands(legacy, "runs/old")
    assert run_commands({"config": config}, "runs/older") == [train_command(TrainConfig(**config), "runs/older")]
