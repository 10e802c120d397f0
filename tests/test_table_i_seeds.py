"""benchmarks/table_i_seeds.py: the best periodic evaluation of each run, and the spread over seeds."""

from __future__ import annotations

import importlib.util
from dataclasses import asdict
from pathlib import Path

import pytest
import yaml

from navrl.agents.train import resolve_config

SCRIPT = Path(__file__).parents[1] / "benchmarks" / "table_i_seeds.py"
spec = importlib.util.spec_from_file_location("table_i_seeds", SCRIPT)
assert spec is not None and spec.loader is not None
seeds = importlib.util.module_from_spec(spec)
spec.loader.exec_module(seeds)


def _run(folder: Path, seed: int, attention: bool, evals: list[tuple[int, float | None]]) -> Path:
    folder.mkdir(parents=True)
    overrides = {"seed": seed, "timesteps": 12_000_000, "max_minutes": 27, "eval_every": 500_000,
                 "hyperparams": {"policy_kwargs": {"features_extractor_kwargs": {"attention": attention}}}}  # fmt: skip
    config = asdict(resolve_config("navrl/RoughTerrain-v0", "rainbow-lstm", "local-centered", overrides))
    (folder / "config.yaml").write_text(yaml.safe_dump({"config": config}))
    lines = ["time/total_timesteps,time/elapsed_s,eval/success_rate"]
    lines += [f"{step},{step / 1e4},{'' if success is None else success}" for step, success in evals]
    (folder / "progress.csv").write_text("\n".join(lines) + "\n")
    (folder / "final_model.zip").write_bytes(b"")
    (folder / "best_model.zip").write_bytes(b"")
    return folder


def test_the_first_best_evaluation_is_kept_and_seeds_are_summarised(tmp_path):
    a = seeds.read_run(
        _run(tmp_path / "a", 0, True, [(500_000, 0.9), (700_000, None), (1_000_000, 0.97), (1_500_000, 0.97)])
    )
    assert (a["best_success_pct"], a["best_at_steps"], a["steps"]) == (97, 1_000_000, 1_500_000)
    assert a["model"] == f"agent:{tmp_path / 'a' / 'best_model.zip'}" and a["selected_on"] == "auto"
    (command,) = a["commands"]  # no parts recorded: the config as one fresh run, written against the preset
    assert command.startswith("navrl train --env navrl/RoughTerrain-v0 --algo rainbow-lstm --sensing local-centered")
    assert "--seed 0 --timesteps 12000000" in command and "--set max_minutes=27" in command
    b = seeds.read_run(_run(tmp_path / "b", 1, True, [(500_000, 0.93)]))
    plain = seeds.read_run(_run(tmp_path / "c", 0, False, [(500_000, 0.95)]))
    assert "attention=false" in plain["commands"][0]
    for run, pct, bar in ((a, 97.0, True), (b, 95.5, False), (plain, 95.0, False)):
        run.update(report_pct=pct, meets_bar=bar, baseline="ego-graph:5", baseline_pct=93.9, report_set="rt-1000",
                   report_ci95=[pct - 1, pct + 1], gap=round(pct - 93.9, 1), wins=9, losses=1, p=0.02)  # fmt: skip
    summary = seeds.summarise([b, a, plain])
    assert [(s["attention"], s["seeds"], s["report_pct"], s["mean"], s["min"], s["max"], s["meets_bar"])
            for s in summary] == [(True, [0, 1], [97.0, 95.5], 96.2, 95.5, 97.0, 1),
                                  (False, [0], [95.0], 95.0, 95.0, 95.0, 0)]  # fmt: skip
    table = seeds.markdown([a, b, plain], summary, "python benchmarks/table_i_seeds.py a b c")
    assert "| local-centered | yes | 0, 1 | 97 / 93 | 97 / 95.5 | 96.2 | 95.5–97 | ego-graph:5 93.9 | 1 of 2 |" in table
    assert "| 97 [96, 98] | +3.1: 9 / 1, p = 0.020 |" in table and "reported on `rt-1000`" in table


def test_an_unfinished_run_or_one_without_evaluations_is_refused_by_name(tmp_path):
    with pytest.raises(SystemExit, match=r"config\.yaml is missing"):
        seeds.read_run(tmp_path)
    folder = _run(tmp_path / "r", 0, True, [(500_000, None)])
    (folder / "final_model.zip").unlink()
    with pytest.raises(SystemExit, match=r"final_model\.zip is missing"):
        seeds.read_run(folder)
    (folder / "final_model.zip").write_bytes(b"")
    with pytest.raises(SystemExit, match="no eval/success_rate"):
        seeds.read_run(folder)


def test_a_shipped_agent_is_read_from_its_training_record():
    run = seeds.read("agent:rainbow-lstm-local-ahead-no-attention")
    assert (run["sensing"], run["attention"], run["seed"], run["steps"]) == ("local-ahead", False, 0, None)
    assert run["selected_on"] == "rough-terrain-val" and run["model"] == "agent:rainbow-lstm-local-ahead-no-attention"
    assert 90 <= run["best_success_pct"] <= 100 and run["best_at_steps"] > 0 and 0 < run["wall_min"] <= 60
    assert "attention=false" in run["commands"][0]


def test_a_run_is_reported_on_the_unseen_set_against_its_matching_baseline(monkeypatch):
    """The report step on a stand-in evaluation: wins / losses and the bar from per-case outcomes."""
    run = seeds.read("agent:rainbow-lstm-local-ahead-no-attention")
    outcomes = {"ego-graph:5": [True] * 90 + [False] * 10, run["model"]: [True] * 96 + [False] * 4}

    def fake_evaluate(policy, test_set, sensing):
        records = [type("R", (), {"case": i, "success": s})() for i, s in enumerate(outcomes[policy])]
        return type("E", (), {"records": records})()

    monkeypatch.setattr(seeds, "load_test_set", lambda name: name)
    monkeypatch.setattr(seeds, "make_policy", lambda spec: (spec, "local-ahead"))
    monkeypatch.setattr(seeds, "evaluate", fake_evaluate)
    seeds.report([run], "rough-terrain-1000")
    assert (run["report_pct"], run["baseline_pct"], run["gap"], run["wins"], run["losses"]) == (96.0, 90.0, 6.0, 6, 0)
    assert run["p"] == pytest.approx(2 / 2**6) and run["meets_bar"] is True
    with pytest.raises(SystemExit, match="was selected on rough-terrain-val: it cannot be reported on it"):
        seeds.report([run], "rough-terrain-val")
