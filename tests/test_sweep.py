"""``navrl sweep`` (issue 22, part 5): two tiny trials in a local Ray, ASHA on the validation success."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest
import yaml

pytest.importorskip("ray.tune", reason="ray[tune] is in navrl[sweep] (make test installs it)")

from navrl.agents.run_folder import read_progress
from navrl.cli import main
from navrl.eval.sweep import SweepConfig, load_sweep_config
from navrl.eval.test_sets import draw_test_set, save_test_set


def test_bad_sweep_configs_name_the_field(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"SweepConfig.search is empty"):
        SweepConfig()
    with pytest.raises(ValueError, match=r"SweepConfig.search.hyperparams.gamma must be one of"):
        SweepConfig(search={"hyperparams.gamma": {"normal": [0.9, 0.99]}})
    with pytest.raises(ValueError, match=r"loguniform needs 0 < low < high"):
        SweepConfig(search={"hyperparams.learning_rate": {"loguniform": [0.0, 1e-3]}})
    (tmp_path / "bad.yaml").write_text("algo: ppo\nsearch: {hyperparams.gamma: {choice: [0.9]}}\ntrials: 3\n")
    with pytest.raises(ValueError, match=r"unknown field\(s\) \['trials'\]"):
        load_sweep_config(tmp_path / "bad.yaml")


def test_two_tiny_trials_in_a_local_ray(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    val = draw_test_set("rough-terrain-val", name="tiny-val", world_seed=11, case_seed=11, worlds=1, cases_per_world=4)
    save_test_set(val, tmp_path / "tiny-val.json")
    config = {
        "env": "navrl/RoughTerrain-v0",
        "algo": "ppo",
        "sensing": "zero",
        "timesteps": 1024,
        "set": {
            "num_envs": 16,
            "eval_every": 512,
            "checkpoint_every": 100000,
            "eval_test_set": str(tmp_path / "tiny-val.json"),
            "env.pool.size": 1,
            "hyperparams": {"n_steps": 32, "batch_size": 256, "n_epochs": 1},
        },
        "search": {"hyperparams.learning_rate": {"choice": [3.0e-4, 3.0e-3]}},
        "num_samples": 2,
        "max_concurrent": 2,
    }
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump(config))
    out = tmp_path / "sweep"
    assert main(["sweep", str(tmp_path / "sweep.yaml"), "--out", str(out)]) == 0
    import ray

    ray.shutdown()
    with (out / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 and {float(r["hyperparams.learning_rate"]) for r in rows} <= {3.0e-4, 3.0e-3}
    assert {r["status"] for r in rows} <= {"finished", "stopped"} and "finished" in {r["status"] for r in rows}
    for row in rows:  # the reported scores are the run's own logged evaluations on the validation set
        progress = read_progress(Path(row["folder"]) / "progress.csv")
        column = progress[0].index("eval/success_rate")
        logged = [float(r[column]) for r in progress[1:] if r[column] != ""]
        reported = int(row["evaluations"])
        assert 1 <= reported <= len(logged) <= 2 and all(0.0 <= s <= 1.0 for s in logged)
        assert math.isclose(float(row["best_val_success"]), max(logged[:reported]))
        assert math.isclose(float(row["last_val_success"]), logged[reported - 1])
        if row["status"] == "finished":  # periodic at 512 steps, final at 1,024
            assert reported == len(logged) == 2 and int(row["timesteps"]) == 1024
    best = yaml.safe_load((out / "best_config.yaml").read_text())
    assert best["best"]["best_val_success"] == max(float(r["best_val_success"]) for r in rows)
    assert best["config"]["hyperparams"]["learning_rate"] == best["best"]["hyperparams.learning_rate"]
    assert best["config"]["eval_test_set"].endswith("tiny-val.json") and best["config"]["timesteps"] == 1024
    assert "navrl train --env navrl/RoughTerrain-v0 --algo ppo --sensing zero" in best["command"]
    assert "retrain: navrl train" in capsys.readouterr().out
    assert (out / "results.md").read_text().count("\n|") == 4  # header, rule, two trials
