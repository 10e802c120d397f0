"""Honest numbers (issue 15): test sets drawn from any seeds, validation sets, selection on them."""

import json

import pytest

from navrl.agents.agent_file import SHIPPED_DIR, read_meta
from navrl.agents.train import TrainConfig
from navrl.cli import main
from navrl.eval.test_sets import (
    DEFINITIONS,
    VALIDATION_SETS,
    TestCase,
    TestSet,
    draw_test_set,
    load_test_set,
    save_test_set,
    selection_set,
    shipped_path,
)
from navrl.eval.training import selection_name


def test_every_shipped_set_has_its_own_worlds_and_every_env_a_validation_set():
    seeds = [(d.env_id, d.world_seed) for d in DEFINITIONS.values()]
    assert len(set(seeds)) == len(seeds), "two shipped sets share a world seed"
    assert all(seed != 0 for _, seed in seeds), "training pools use world seed 0"
    assert VALIDATION_SETS == {
        "navrl/RoughTerrain-v0": "rough-terrain-val",
        "navrl/Moose-v0": "moose-val",
        "navrl/LidarNav-v0": "lidar-nav-val",
        "navrl/IndoorExplore-v0": "indoor-explore-val",
        "navrl/UAVGoalNav-v0": "uav-goal-nav-val",
        "navrl/WaypointNav3D-v0": "waypoint-nav-3d-val",
    }
    for env_id, name in VALIDATION_SETS.items():
        ts = load_test_set(name)
        assert ts.purpose == "validation" and ts.env_id == env_id
    assert load_test_set("rough-terrain-1000").purpose == "test"
    assert len(load_test_set("rough-terrain-1000").worlds) == 100


def test_a_set_drawn_like_a_shipped_one_with_its_seeds_is_that_set():
    small = draw_test_set("rough-terrain-100", worlds=2, cases_per_world=10)
    assert small.cases == load_test_set("rough-terrain-100").cases[:20]
    other = draw_test_set("rough-terrain-100", world_seed=7, case_seed=11, worlds=3, cases_per_world=4)
    assert len(other.cases) == 12 and other.worlds == [0, 1, 2]
    assert other.env_options == {"pool": {"seed": 7, "size": 3}}  # the pool sized to the set
    assert not set(other.cases) & set(load_test_set("rough-terrain-100").cases)
    lidar = draw_test_set("lidar-nav-100", world_seed=5, worlds=2, cases_per_world=3)
    assert lidar.env_options == {"world": {"seed": 5}} and len(lidar.cases) == 6


def test_draw_rejects_bad_arguments():
    with pytest.raises(ValueError, match=r"unknown test set 'nope'"):
        draw_test_set("nope")
    with pytest.raises(ValueError, match=r"worlds must be an integer >= 1; got 0"):
        draw_test_set("rough-terrain-100", worlds=0)
    with pytest.raises(ValueError, match=r"world seed must be an integer >= 0; got -3"):
        draw_test_set("rough-terrain-100", world_seed=-3)
    with pytest.raises(ValueError, match=r"purpose must be one of"):
        draw_test_set("rough-terrain-100", worlds=1, purpose="training")


def test_extra_and_purpose_round_trip(tmp_path):
    ts = TestSet(
        name="mine",
        env_id="navrl/RoughTerrain-v0",
        env_options={"pool": {"seed": 9, "size": 1}},
        cases=(TestCase(0, (20.0, 20.0, 0.0), (32.0, 25.0)),),
        extra={"note": "hand-made", "tags": [1, 2]},
        purpose="validation",
    )
    save_test_set(ts, tmp_path / "mine.json")
    assert load_test_set(tmp_path / "mine.json") == ts
    data = json.loads((tmp_path / "mine.json").read_text())
    data["purpose"] = "training"
    (tmp_path / "bad.json").write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"'purpose' must be one of"):
        load_test_set(tmp_path / "bad.json")


def test_cli_draws_a_set_and_never_overwrites_a_shipped_file(tmp_path, capsys):
    before = shipped_path("rough-terrain-100").read_text()
    out = tmp_path / "new.json"
    args = ["testset", "generate", "--like", "rough-terrain-100", "--world-seed", "4", "--case-seed", "5"]
    assert main([*args, "--worlds", "2", "--cases-per-world", "3", "--out", str(out)]) == 0
    ts = load_test_set(out)
    assert len(ts.cases) == 6
    assert ts.command.startswith("navrl testset generate --like rough-terrain-100 --world-seed 4")
    assert ts == draw_test_set("rough-terrain-100", world_seed=4, case_seed=5, worlds=2, cases_per_world=3,
                               command=ts.command)  # fmt: skip
    assert main(["testset", "generate", "rough-terrain-100"]) == 2
    assert "is a shipped test set; pass --overwrite-shipped" in capsys.readouterr().err
    shipped = str(shipped_path("rough-terrain-100"))
    assert main([*args, "--worlds", "1", "--out", shipped]) == 2
    assert main(["testset", "generate", "--world-seed", "4", "--out", str(out)]) == 2
    assert "need --like NAME" in capsys.readouterr().err
    assert shipped_path("rough-terrain-100").read_text() == before


def test_training_selects_on_the_validation_set_unless_told_otherwise():
    assert selection_name(TrainConfig()) == "rough-terrain-val"
    assert selection_name(TrainConfig(env_id="navrl/Moose-v0", sensing="lidar-body")) == "moose-val"
    assert selection_name(TrainConfig(eval_test_set="")) == ""
    with pytest.raises(ValueError, match=r"'rough-terrain-100' is a test set: selecting the kept model on it"):
        selection_name(TrainConfig(eval_test_set="rough-terrain-100"))
    assert selection_name(TrainConfig(eval_test_set="rough-terrain-100", select_on_test=True)) == "rough-terrain-100"
    with pytest.raises(ValueError, match=r"belongs to navrl/Moose-v0, not to navrl/RoughTerrain-v0"):
        selection_set("moose-val", "navrl/RoughTerrain-v0")
    assert TrainConfig(eval_test_set=None).eval_test_set == ""  # type: ignore[arg-type]  # `--set eval_test_set=`
    with pytest.raises(ValueError, match=r"select_on_test must be true or false"):
        TrainConfig(select_on_test="yes")  # type: ignore[arg-type]


REPORTED_ON = {"rough-terrain-100", "rough-terrain-1000", "moose-10x10", "lidar-nav-100"}
"""The sets the committed tables report."""
FINAL_MODELS = {  # shipped as the last model of their run: not selected on any set
    "moose-a2c-paper", "moose-ppo", "moose-ppo-no-curriculum", "lidar-nav-ppo-lidar-15",
    "lidar-nav-ppo-lidar-15-down-10", "lidar-nav-ppo-no-obstacles", "lidar-nav-ppo-range-15",
    "lidar-nav-sac-lidar-15", "lidar-nav-sac-lidar-15-down-10", "lidar-nav-sac-no-obstacles", "lidar-nav-sac-range-15",
}  # fmt: skip


@pytest.mark.parametrize("path", sorted(SHIPPED_DIR.glob("*.zip")), ids=lambda p: p.stem)
def test_no_shipped_agent_was_selected_on_a_set_its_table_reports(path):
    meta = read_meta(path)
    if path.stem in FINAL_MODELS and "selected_on" not in meta:
        assert path.stem.startswith(("moose-", "lidar-nav-"))
        return
    assert "selected_on" in meta, f"{path.name} does not record the set it was selected on"
    if meta["selected_on"]:
        assert meta["selected_on"] not in REPORTED_ON
        assert load_test_set(meta["selected_on"]).purpose == "validation"


def test_a_resumed_run_keeps_the_best_score_it_had(tmp_path, monkeypatch):
    import navrl.agents.train as train_module
    from navrl.agents.train import _best_so_far

    assert _best_so_far(tmp_path) == float("-inf")
    (tmp_path / "best_model.zip").write_bytes(b"")  # an old file without the score: progress.csv decides
    (tmp_path / "progress.csv").write_text("time/total_timesteps,eval/success_rate\n10,\n20,0.5\n30,0.75\n40,0.6\n")
    monkeypatch.setattr(train_module, "read_meta", lambda path: {})
    assert _best_so_far(tmp_path) == 0.75
    monkeypatch.setattr(train_module, "read_meta", lambda path: {"selection_success": 0.9})
    assert _best_so_far(tmp_path) == 0.9
