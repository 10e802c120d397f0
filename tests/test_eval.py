"""The evaluation protocol: test sets, the harness, reports, the CLI."""

import json

import numpy as np
import pytest

from navrl.cli import main
from navrl.eval.evaluate import evaluate
from navrl.eval.report import seed000_table, seed003_table, write_report
from navrl.eval.test_sets import DEFINITIONS, TestCase, TestSet, generate_test_set, load_test_set, shipped_path
from navrl.planners import BearingOnly, RandomPolicy, make_planner, parse_spec
from navrl.policies import make_policy

SMALL = TestSet(
    name="small",
    env_id="navrl/RoughTerrain-v0",
    env_options={"terrain": {"size_m": 40.0, "cell_m": 0.2}, "pool": {"seed": 5, "size": 2}},
    cases=(
        TestCase(0, (10.0, 10.0, 0.0), (22.0, 12.0)),
        TestCase(0, (30.0, 30.0, 1.0), (15.0, 28.0)),
        TestCase(1, (12.0, 30.0, -2.0), (25.0, 18.0)),
    ),
    seed=1,
)


@pytest.mark.parametrize("name", sorted(DEFINITIONS))
def test_shipped_test_sets_regenerate_byte_for_byte(name):
    assert generate_test_set(name).to_json() == shipped_path(name).read_text()
    ts, d = load_test_set(name), DEFINITIONS[name]
    assert len(ts.cases) == d.worlds * d.cases_per_world and len(ts.worlds) == d.worlds
    assert ts.command == f"navrl testset generate {name} --overwrite-shipped" and ts.purpose == d.purpose


def test_bad_test_set_names_and_files(tmp_path):
    with pytest.raises(
        ValueError, match=r"unknown test set 'nope'; known: lidar-nav-100, lidar-nav-val, moose-10x10, moose-val, "
    ):
        load_test_set("nope")
    with pytest.raises(ValueError, match=r"does not exist"):
        load_test_set(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match=r"is not readable JSON"):
        load_test_set(bad)
    data = json.loads(SMALL.to_json())
    data["cases"][1]["start"] = [1.0, 2.0]
    bad.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"malformed test set file .*: case 1 must have"):
        load_test_set(bad)
    data["format"] = 7
    bad.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"format must be 1; got 7"):
        load_test_set(bad)


def test_evaluate_records_every_case_deterministically():
    first = evaluate(BearingOnly(), SMALL, sensing="zero", trajectories=2)
    second = evaluate(BearingOnly(), SMALL, sensing="zero")
    assert [r.case for r in first.records] == [0, 1, 2]
    strip = [{k: v for k, v in r.as_dict().items() if k != "decision_time_s"} for r in first.records]
    assert strip == [{k: v for k, v in r.as_dict().items() if k != "decision_time_s"} for r in second.records]
    for r, case in zip(first.records, SMALL.cases, strict=True):
        assert r.success == (r.outcome == "success")
        assert r.planned_distance_m == pytest.approx(np.hypot(*(np.array(case.goal) - case.start[:2])))
        assert r.travelled_distance_m > 0 and r.time_s == pytest.approx(0.5 * r.steps) and r.decision_time_s > 0
    path = first.trajectories[0]
    np.testing.assert_allclose(path[0], SMALL.cases[0].start[:2])
    assert len(path) == first.records[0].steps + 1 and set(first.trajectories) == {0, 1}


def test_evaluate_rejects_a_mismatched_env():
    with pytest.raises(ValueError, match=r"test set 'small' belongs to navrl/RoughTerrain-v0, not to navrl/Other-v0"):
        evaluate(BearingOnly(), SMALL, sensing="zero", env_id="navrl/Other-v0")
    with pytest.raises(ValueError, match=r"test set 'small' fixes terrain="):
        evaluate(BearingOnly(), SMALL, sensing="zero", overrides={"terrain": {"size_m": 60.0}})


def test_tables_and_report_files(tmp_path):
    evals = [evaluate(p, SMALL, sensing="zero", trajectories=2) for p in (BearingOnly(), RandomPolicy(seed=1))]
    t1 = seed000_table(evals)
    assert [r["approach"] for r in t1] == ["bearing-only (zero)", "random (zero)"]
    assert t1[0]["success_pct"] == pytest.approx(100 * np.mean([r.success for r in evals[0].records]))
    t3 = seed003_table(evals)
    row = next(r for r in t3 if r["method"] == "random (zero)" and r["metric"] == "steps")
    steps = [r.steps for r in evals[1].records]
    assert (row["min"], row["median"], row["max"]) == (min(steps), float(np.median(steps)), max(steps))
    from navrl.cli import _terrain_lookup

    out = write_report(
        tmp_path / "run", evals, test_set=SMALL, command="navrl eval ...", terrain_of=_terrain_lookup(SMALL)
    )
    names = {p.name for p in out.iterdir()}
    assert {"episodes.jsonl", "summary_seed000.md", "summary_seed003.csv", "results.json", "success.png"} <= names
    assert "trajectories.png" in names
    assert len((out / "episodes.jsonl").read_text().splitlines()) == 6
    assert (
        "| Approach | Success (%) | Avg planning time (s) | Tip-over (%) |" in (out / "summary_seed000.md").read_text()
    )


def test_policy_specs():
    assert parse_spec("ego-graph:3@immediate") == ("ego-graph", 3, "immediate")
    assert parse_spec("bearing-only") == ("bearing-only", None, None)
    with pytest.raises(ValueError, match=r"unknown planner 'rrt' in policy spec 'rrt'; known: bearing-only"):
        parse_spec("rrt")
    with pytest.raises(ValueError, match=r"planner 'greedy' takes no argument"):
        parse_spec("greedy:3")
    with pytest.raises(ValueError, match=r"must be a positive integer; got 'x'"):
        parse_spec("ego-graph:x")
    planner, sensing = make_planner("bearing-only")
    assert planner.name == "bearing-only" and sensing == "zero"


def test_cli_eval_and_testset(tmp_path, capsys):
    assert main(["eval", "--policy", "nope", "--out", str(tmp_path)]) == 2
    assert "unknown planner 'nope'" in capsys.readouterr().err
    assert main(["testset", "show", "moose-10x10"]) == 0
    assert "100 cases on worlds [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]" in capsys.readouterr().out
    assert main(["eval", "--test-set", "nope", "--policy", "random"]) == 2


def test_cli_demo_writes_a_report(tmp_path):
    from navrl.eval.test_sets import save_test_set

    path = tmp_path / "small.json"
    save_test_set(SMALL, path)
    out = tmp_path / "demo"
    assert main(["demo", "--test-set", str(path), "--out", str(out)]) == 0
    rows = json.loads((out / "results.json").read_text())["seed000"]
    approaches = [r["approach"] for r in rows]
    # each shipped agent (Rainbow-LSTM, PPO) beside its matching baseline (seed 000's pairing), then the others
    assert approaches[:6] == [
        "rainbow-lstm-zero (zero)",
        "ppo-zero (zero)",
        "potential-field (zero)",
        "rainbow-lstm-immediate (immediate)",
        "ppo-immediate (immediate)",
        "ego-graph:1 (immediate)",
    ]
    assert approaches[6:11] == [
        "rainbow-lstm-local-centered (local-centered)",
        "ppo-local-centered (local-centered)",
        "rainbow-lstm-local-ahead (local-ahead)",
        "ppo-local-ahead (local-ahead)",
        "ego-graph:5 (local-ahead)",
    ]
    assert (out / "attention.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # seed 000's attention picture
    assert any("(full map)" in r["approach"] for r in rows)
    assert (out / "episode.png").stat().st_size > 0 and (out / "trajectories.png").stat().st_size > 0


def test_a_timeout_in_place_is_reported_as_stuck():
    class Circle:
        name = "circle"

        def act(self, obs, info=None):
            return np.full(len(obs), 2)  # always left: a 0.4 m circle

    flat = TestSet(
        name="flat",
        env_id="navrl/RoughTerrain-v0",
        env_options={"terrain": {"size_m": 40.0, "cell_m": 0.2, "hills": {"density_per_km2": 0.0}}},
        cases=(TestCase(0, (10.0, 10.0, 0.0), (25.0, 25.0)),),
    )
    circling = evaluate(Circle(), flat, sensing="zero", max_episode_steps=300).records[0]
    assert circling.outcome == "stuck" and circling.steps == 300 and not circling.success
    assert evaluate(BearingOnly(), flat, sensing="zero").records[0].outcome == "success"  # flat: straight there
    with pytest.raises(ValueError, match="stuck_window must be >= 1"):
        evaluate(Circle(), flat, sensing="zero", stuck_window=0)


@pytest.mark.parametrize("test_set", ["rough-terrain-100", "moose-10x10"])
def test_committed_result_tables_regenerate(test_set):
    """The committed tables are what their command gives (success and outcomes are seeded)."""
    from pathlib import Path

    committed = json.loads((Path(__file__).parents[1] / "results" / test_set / "results.json").read_text())
    ts = load_test_set(test_set)
    for row in committed["seed000"]:
        spec = row["approach"].split(" (")[0]
        policy, sensing = make_policy(spec)  # agent rows too
        fresh = seed000_table([evaluate(policy, ts, sensing=sensing)])[0]
        assert fresh["approach"] == row["approach"]
        for key in ("success_pct", "tip_over_pct", "off_map_pct", "timeout_pct", "stuck_pct"):
            assert fresh[key] == row[key], (spec, key)


def test_cli_envs_lists_every_env_and_sensing(capsys):
    import navrl

    assert main(["envs"]) == 0
    out = capsys.readouterr().out
    for env_id in navrl.ENV_IDS:
        assert env_id.split("/")[1][:8] in out  # the table may cut long ids
    for sensing in ("local-ahead", "lidar-body", "lidar-100-to-10"):
        assert sensing in out
