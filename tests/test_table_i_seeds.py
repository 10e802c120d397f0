"""benchmarks/table_i_seeds.py: the best periodic evaluation of each run, and the spread over seeds."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
import yaml

SCRIPT = Path(__file__).parents[1] / "benchmarks" / "table_i_seeds.py"
spec = importlib.util.spec_from_file_location("table_i_seeds", SCRIPT)
assert spec is not None and spec.loader is not None
seeds = importlib.util.module_from_spec(spec)
spec.loader.exec_module(seeds)


def _run(folder: Path, seed: int, attention: bool, evals: list[tuple[int, float | None]]) -> Path:
    folder.mkdir(parents=True)
    config = {
        "algo": "rainbow-lstm",
        "sensing": "local-centered",
        "seed": seed,
        "timesteps": 12_000_000,
        "max_minutes": 27,
        "eval_every": 500_000,
        "hyperparams": {"policy_kwargs": {"features_extractor_kwargs": {"attention": attention}}},
    }
    (folder / "config.yaml").write_text(yaml.safe_dump({"config": config}))
    lines = ["time/total_timesteps,time/elapsed_s,eval/success_rate"]
    lines += [f"{step},{step / 1e4},{'' if success is None else success}" for step, success in evals]
    (folder / "progress.csv").write_text("\n".join(lines) + "\n")
    (folder / "final_model.zip").write_bytes(b"")
    return folder


def test_the_first_best_evaluation_is_kept_and_seeds_are_summarised(tmp_path):
    a = seeds.read_run(
        _run(tmp_path / "a", 0, True, [(500_000, 0.9), (700_000, None), (1_000_000, 0.97), (1_500_000, 0.97)])
    )
    assert (a["best_success_pct"], a["best_at_steps"], a["steps"]) == (97, 1_000_000, 1_500_000)
    assert a["command"].endswith("--seed 0 --timesteps 12000000 --set max_minutes=27 --set eval_every=500000")
    b = seeds.read_run(_run(tmp_path / "b", 1, True, [(500_000, 0.93)]))
    plain = seeds.read_run(_run(tmp_path / "c", 0, False, [(500_000, 0.95)]))
    assert plain["command"].endswith(seeds.ATTENTION_OFF)
    summary = seeds.summarise([b, a, plain])
    assert [(s["attention"], s["best_success_pct"], s["mean"], s["min"], s["max"]) for s in summary] == [
        (True, [97, 93], 95.0, 93, 97),
        (False, [95], 95.0, 95, 95),
    ]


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
    assert run["best_success_pct"] == 94 and run["best_at_steps"] > 0 and 0 < run["wall_min"] <= 30
    assert run["command"].endswith(seeds.ATTENTION_OFF)
