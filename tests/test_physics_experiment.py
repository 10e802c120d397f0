"""Seed 000's physics experiment (issue 20): the slip presets of rainbow-lstm, selection under slip, Table II."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from navrl.agents.agent_file import AgentPolicy, read_meta
from navrl.agents.train import resolve_config, train
from navrl.eval.test_sets import TestCase, TestSet, save_test_set
from navrl.eval.training import SelectionEvaluator, training_evaluator

ENV = "navrl/RoughTerrain-v0"
SCRIPT = Path(__file__).parents[1] / "benchmarks" / "table_ii.py"
SMALL = {"terrain": {"size_m": 60.0}}
CASES = (TestCase(0, (20.0, 20.0, 0.0), (26.0, 22.0)), TestCase(1, (40.0, 40.0, 2.0), (35.0, 36.0)))
TINY: dict[str, Any] = {  # the preset's network on a small batch, a small map and a short run
    "num_envs": 16,
    "timesteps": 1536,
    "checkpoint_every": 100_000,
    "eval_every": 0,
    "env": {**SMALL, "pool": {"size": 2, "refresh_every_steps": 0}},
    "hyperparams": {"learning_starts": 512, "buffer_size": 4096, "batch_size": 4},
}


def test_the_slip_presets_train_under_slip_and_leave_the_kinematic_ones_alone():
    kinematic = resolve_config(ENV, "rainbow-lstm", "local-ahead")
    assert "dynamics" not in kinematic.env and kinematic.timesteps == 1_000_000 and kinematic.max_minutes == 0
    for sensing in ("local-ahead", "local-ahead+odom"):
        slip = resolve_config(ENV, "rainbow-lstm", sensing, {"env": {"dynamics": "slip"}})
        assert slip.env["dynamics"] == "slip" and slip.env["physics"] == {"friction": "train"}
        assert slip.timesteps == 12_000_000 and 0 < slip.max_minutes <= 60  # issue 20: each run <= 60 min
        assert slip.eval_every == 500_000
        assert slip.hyperparams == kinematic.hyperparams  # the original network; +odom only widens its state
        assert slip.env["pool"] == kinematic.env["pool"]
        evaluator = training_evaluator(slip)
        assert evaluator is not None and evaluator.set_name == "rough-terrain-val"
        assert evaluator.options == {"dynamics": "slip", "physics": {"friction": "train"}}
    # the command line still wins over the dynamics entry
    high = resolve_config(
        ENV,
        "rainbow-lstm",
        "local-ahead+odom",
        {"env": {"dynamics": "slip", "physics": {"friction": "high"}}, "timesteps": 5},
    )
    assert high.env["physics"] == {"friction": "high"} and high.timesteps == 5
    mujoco = resolve_config(ENV, "rainbow-lstm", "local-ahead", {"env": {"dynamics": "mujoco"}})
    assert "physics" not in mujoco.env and mujoco.timesteps == 1_000_000  # no preset for training in MuJoCo


@pytest.fixture(scope="module")
def slip_run(tmp_path_factory):
    """A few thousand steps of the extended agent's slip preset, kept on a two-case validation set."""
    folder = tmp_path_factory.mktemp("slip")
    val = TestSet("tiny-val", ENV, {**SMALL, "pool": {"seed": 9, "size": 2}}, CASES, purpose="validation")
    save_test_set(val, folder / "val.json")
    overrides = {**TINY, "env": {**TINY["env"], "dynamics": "slip"}, "eval_test_set": str(folder / "val.json")}
    config = resolve_config(ENV, "rainbow-lstm", "local-ahead+odom", overrides)
    train(config, folder / "run", progress=False, evaluator=training_evaluator(config))
    return config, folder


def test_the_extended_agent_trains_under_slip_and_is_selected_under_slip(slip_run):
    config, folder = slip_run
    best = folder / "run" / "best_model.zip"
    meta = read_meta(best)
    assert meta["selected_on"] == "tiny-val" and meta["sensing"] == "local-ahead+odom"
    assert meta["env_config"]["dynamics"] == "slip" and meta["env_config"]["physics"]["friction"] == "train"
    assert "(12,)" in meta["observation_space"]  # state: roll, pitch, bearing, 3 look-ahead, 3 odometry, 3 actions
    agent = AgentPolicy(str(best))
    evaluator = training_evaluator(config)
    assert evaluator is not None
    assert 0.0 <= evaluator(agent.model, agent.meta) <= 1.0
    # without the run's dynamics the validation env would be kinematic, which the agent file refuses
    with pytest.raises(ValueError, match="dynamics: trained 'slip', evaluated 'kinematic'"):
        SelectionEvaluator(evaluator.test_set, config.sensing)(agent.model, agent.meta)


def _table(out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src"), "NUMBA_NUM_THREADS": "1"}
    return subprocess.run(
        [sys.executable, str(SCRIPT), "--out", str(out), "--no-progress", *extra],
        capture_output=True, text=True, env=env, timeout=600, check=False,
    )  # fmt: skip


def test_table_ii_end_to_end_resumes_and_refuses_mixed_settings(slip_run, tmp_path):
    _, folder = slip_run
    test = TestSet("tiny-test", ENV, {**SMALL, "pool": {"seed": 11, "size": 2}}, CASES)
    save_test_set(test, tmp_path / "test.json")
    agents = [
        "--agent-original",
        "agent:rainbow-lstm-local-ahead",
        "--agent-extended",
        str(folder / "run" / "best_model.zip"),
    ]
    args = ["--test-set", str(tmp_path / "test.json"), "--cases", "2", "--levels", "low", "--max-steps", "40", *agents]
    out = tmp_path / "table"
    run = _table(out, *args, "--workers", "2")
    assert run.returncode == 0, run.stderr[-3000:]
    summary = json.loads((out / "table_ii.json").read_text())
    assert (
        summary["command"].startswith("python benchmarks/table_ii.py --out") and "--max-steps 40" in summary["command"]
    )
    assert [(r["level"], r["method"], r["cases"]) for r in summary["rows"]] == [
        ("low", "original", 2), ("low", "extended", 2), ("low", "ego-graph:5", 2)]  # fmt: skip
    for row in summary["rows"]:
        assert (
            sum(row["outcomes"].values()) == 2
            and row["success_ci95"][0] <= row["success_pct"] <= row["success_ci95"][1]
        )
    pairs = [(p["method"], p["against"], p["wins"] + p["losses"] + p["ties"]) for p in summary["paired"]]
    assert pairs == [("extended", "original", 2), ("original", "ego-graph:5", 2), ("extended", "ego-graph:5", 2)]
    assert {k: c["cases"] for k, c in summary["cost"].items()} == {"original": 2, "extended": 2, "ego-graph:5": 2}
    assert all(c["cpu_s"] > 0 and c["steps_per_cpu_s"] > 0 for c in summary["cost"].values())
    md = (out / "table_ii.md").read_text()
    assert "3,000" not in md and "**40 steps**" in md and summary["command"] in md
    # every case ran in MuJoCo at mu = 0.2 for at most 40 steps, per chunk of one case
    unit = out / "units" / "hills" / "extended-low"
    chunk = json.loads((unit / "cases-00001-00001.json").read_text())
    assert chunk["config"]["level"] == "low" and "sha256:" in chunk["config"]["method"]
    assert [r["case"] for r in json.loads((unit / "records.json").read_text())] == [0, 1]
    assert all(r["steps"] <= 40 for r in chunk["records"])
    # a killed run continues: the missing chunk is run again, alone, and gives the same episode
    killed = unit / "cases-00001-00001.json"
    before = {p: p.stat().st_mtime_ns for p in (out / "units").rglob("cases-*.json") if p != killed}
    killed.unlink()
    (unit / "records.json").unlink()
    again = _table(out, *args, "--workers", "1")
    assert again.returncode == 0, again.stderr[-3000:]
    redone = json.loads((unit / "cases-00001-00001.json").read_text())
    wall = ("decision_time_s",)
    assert [{k: v for k, v in r.items() if k not in wall} for r in redone["records"]] == [
        {k: v for k, v in r.items() if k not in wall} for r in chunk["records"]]  # fmt: skip
    assert all(p.stat().st_mtime_ns == t for p, t in before.items())  # the other chunks were not run again
    # other settings in the same folder are refused, never mixed in
    mixed = _table(out, *[a if a != "40" else "30" for a in args])
    assert mixed.returncode != 0 and "holds results of another configuration" in mixed.stderr
