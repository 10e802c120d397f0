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
        ValueError,
        match=r"unknown test set 'nope'; known: indoor-explore-268, indoor-explore-procedural-100, "
        r"indoor-explore-val, lidar-nav-100, lidar-nav-val, moose-10x10, moose-val, ",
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
    from navrl.cli.evaluate import _terrain_lookup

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
    shown = capsys.readouterr().out  # `testset show` prints the purpose and the world count (issue 15)
    assert "moose-10x10 (test): 100 cases on 10 worlds of navrl/Moose-v0" in shown
    assert "regenerate: navrl testset generate moose-10x10" in shown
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
        for key in ("success_pct", "tip_over_pct", "off_map_pct", "timeout_pct", "stuck_pct", "success_ci95"):
            assert fresh[key] == row[key], (spec, key)


@pytest.mark.parametrize("folder", ["rough-terrain-100", "moose-10x10", "lidar-nav-100", "table-i"])
def test_committed_intervals_and_paired_tests_follow_from_the_committed_episodes(folder):
    """Every committed table's intervals and paired tests are what its own episode records give."""
    from pathlib import Path

    from navrl.eval.stats import paired_test, wilson_interval

    root = Path(__file__).parents[1] / "results" / folder
    results = json.loads((root / "results.json").read_text())
    table = "seed002" if "seed002" in results else "seed000"
    success: dict[str, dict[int, bool]] = {}  # approach (as the tables label it) -> case -> success
    for line in (root / "episodes.jsonl").read_text().splitlines():
        e = json.loads(line)
        approach = f"{e['method']} ({e['sensing']}" + (f", {e['scenario']})" if "scenario" in e else ")")
        success.setdefault(approach, {})[e["case"]] = e["success"]
    learned = 0
    for row in results[table]:
        cases = success[row["approach"].removesuffix(" (full map)")]
        k = sum(cases.values())
        assert row["success_ci95"] == [100 * v for v in wilson_interval(k, len(cases))]
        for test in row["paired"]:
            learned += 1
            same_scenario = f", {row['scenario']})" if table == "seed002" else ")"  # a baseline in the row's scenario
            (baseline,) = [
                v for a, v in success.items() if a.split(" (")[0] == test["baseline"] and a.endswith(same_scenario)
            ]
            assert test == {"baseline": test["baseline"], **paired_test(cases, baseline)}
    assert learned >= {"rough-terrain-100": 0, "moose-10x10": 6, "lidar-nav-100": 8, "table-i": 12}[folder]


def test_cli_envs_lists_every_env_and_sensing(capsys):
    import navrl

    assert main(["envs"]) == 0
    out = capsys.readouterr().out
    for env_id in navrl.ENV_IDS:
        assert env_id.split("/")[1][:8] in out  # the table may cut long ids
    for sensing in ("local-ahead", "lidar-body", "lidar-100-to-10"):
        assert sensing in out


# ---------------------------------------------------------------- one record, env outcomes, tables, agent envs
def _lidar_cases(k: int = 6) -> TestSet:
    import dataclasses

    return dataclasses.replace(load_test_set("lidar-nav-100"), cases=load_test_set("lidar-nav-100").cases[:k])


def test_both_runners_write_the_one_record_type():
    import dataclasses

    import navrl
    import navrl.eval as public
    from navrl.eval import EpisodeRecord, run_episodes

    assert public.evaluate is evaluate and public.load_test_set is load_test_set
    case = evaluate(BearingOnly(), SMALL, sensing="zero").records[0]
    episode = run_episodes(navrl.make_vec("navrl/RoughTerrain-v0", num_envs=2, sensing="zero"), BearingOnly(), 2)[0]
    assert type(case) is type(episode) is EpisodeRecord
    assert [f.name for f in dataclasses.fields(EpisodeRecord)][-2:] == ["episode", "metrics"]
    for r in (case, episode):
        assert r.metrics == {} and r.episode == 0 and r.method == "bearing-only"
        assert r.time_s == pytest.approx(0.5 * r.steps) and r.average_speed_mps == pytest.approx(
            r.travelled_distance_m / r.time_s
        )
    assert case.world == SMALL.cases[0].world and episode.case == 0 and episode.world == -1


def test_every_env_outcome_gets_a_column():
    from navrl.eval.records import env_outcomes
    from navrl.eval.tables import SEED002
    from navrl.planners.dwa import DWA

    ev = evaluate(DWA(), _lidar_cases(), overrides={"scenario": "lidar-15"})
    assert ev.outcomes == ("collision", "out_of_bounds", "success", "timeout", "stuck") and ev.scenario == "lidar-15"
    assert ev.sensing == "lidar-100"  # the scenario's, as no sensing was given
    # the env's declared metrics ride along in every record (LidarNav declares its world id)
    assert [r.metrics for r in ev.records] == [{"world_id": float(c.world)} for c in _lidar_cases().cases]
    row = seed000_table([ev], "navrl/LidarNav-v0")[0]
    assert [k for k in row if k.endswith("_pct")] == [
        "success_pct", "collision_pct", "out_of_bounds_pct", "timeout_pct", "stuck_pct"
    ]  # fmt: skip
    assert row["approach"] == "dwa (lidar-100, lidar-15)"
    lidar = SEED002.rows([ev], "navrl/LidarNav-v0")[0]
    assert lidar["timeout_pct"] == 100.0 * sum(r.outcome in ("timeout", "stuck") for r in ev.records) / 6
    terrain = evaluate(BearingOnly(), SMALL, sensing="zero")
    assert terrain.outcomes == ("off_map", "tip_over", "success", "timeout", "stuck")
    assert list(seed000_table([terrain])[0])[4:8] == ["tip_over_pct", "off_map_pct", "timeout_pct", "stuck_pct"]
    import navrl

    assert env_outcomes(navrl.make_vec("navrl/Moose-v0", num_envs=1)) == (
        "off_map", "tip_over", "success", "stuck", "timeout"
    )  # fmt: skip


def test_rates_carry_wilson_intervals_and_agents_a_paired_test():
    from navrl.eval.stats import sign_test, wilson_interval

    agent, _ = make_policy("agent:rainbow-lstm-zero")
    baseline, _ = make_planner("potential-field")
    evals = [evaluate(baseline, SMALL, sensing="zero"), evaluate(agent, SMALL), evaluate(BearingOnly(), SMALL)]
    assert [ev.learned for ev in evals] == [False, True, False] and evals[1].sensing == "zero"
    rows = seed000_table(evals)
    k = sum(r.success for r in evals[1].records)
    assert rows[1]["success_ci95"] == pytest.approx([100 * v for v in wilson_interval(k, 3)])
    a = [r.success for r in evals[1].records]
    b = [r.success for r in evals[0].records]
    wins = sum(x and not y for x, y in zip(a, b, strict=True))
    losses = sum(y and not x for x, y in zip(a, b, strict=True))
    assert rows[1]["paired"] == [
        {"baseline": "potential-field", "wins": wins, "losses": losses, "ties": 3 - wins - losses,
         "p": sign_test(wins, losses)}
    ]  # fmt: skip
    assert rows[0]["paired"] == rows[2]["paired"] == []  # baselines carry none
    from navrl.eval.report import csv_text, markdown
    from navrl.eval.tables import SEED000

    text = markdown(rows, SEED000.headers(rows))
    assert f"potential-field: {wins} / {losses}, p = " in text and "[" in text.splitlines()[2]
    assert '"baseline": "potential-field"' in csv_text(rows).replace('""', '"')


def test_an_agent_runs_in_the_env_it_was_trained_in_or_is_refused():
    import warnings

    from navrl.agents.agent_file import AgentPolicy, env_config_of, trained_env_config

    agent = AgentPolicy("lidar-nav-sac-no-obstacles")
    with pytest.warns(UserWarning, match=r"other rewards .*progress_reward: trained 2.0, evaluated 0.0"):
        ev = evaluate(agent, _lidar_cases(3))  # picks the agent's scenario: no obstacles
    assert ev.scenario == "no-obstacles" and ev.sensing == "range-10" and ev.agent == "lidar-nav-sac-no-obstacles"
    with pytest.raises(ValueError, match=r"trained in scenario 'no-obstacles', not in 'lidar-15'"):
        evaluate(agent, _lidar_cases(3), overrides={"scenario": "lidar-15"})
    with pytest.raises(ValueError, match=r"trained in another env .*goal_tolerance_m: trained 1.0, evaluated 2.0.*"
                       r"\"scenario\": \"no-obstacles\""):  # fmt: skip
        evaluate(agent, _lidar_cases(3), overrides={"goal_tolerance_m": 2.0})
    with pytest.warns(UserWarning, match=r"on other worlds than it was trained on: world\.obstacles: trained 0, eval"):
        evaluate(agent, _lidar_cases(3), overrides={"world": {"obstacles": 3}})
    with pytest.raises(ValueError, match=r"sensing: trained 'range-10', evaluated 'lidar-100'"):
        evaluate(agent, _lidar_cases(3), sensing="lidar-100")
    # training-only fields (the pool) and the test set's worlds may differ without a word
    terrain = AgentPolicy("ppo-zero")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        evaluate(terrain, SMALL)
    with pytest.raises(ValueError, match=r"max_tilt_deg: trained 60.0, evaluated 30.0"):
        evaluate(terrain, SMALL, overrides={"max_tilt_deg": 30.0})
    # a field the env gained after the agent was saved counts as what the agent's options give today
    older = AgentPolicy("ppo-zero")
    del older.meta["env_config"]["max_tilt_deg"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        evaluate(older, SMALL)
    with pytest.raises(ValueError, match=r"max_tilt_deg: trained 60.0, evaluated 30.0"):
        evaluate(older, SMALL, overrides={"max_tilt_deg": 30.0})
    # an agent file records its full env config; older files get it rebuilt from their options
    import navrl

    rebuilt = trained_env_config(terrain.meta)
    today = env_config_of(navrl.make_vec("navrl/RoughTerrain-v0", num_envs=1, sensing="zero",
                                         pool={"size": 8, "refresh_every_steps": 20000}))  # fmt: skip
    assert rebuilt == {key: today[key] for key in rebuilt}  # fields gained since (issue 20's dynamics) aside
    assert set(today) - set(rebuilt) <= {"dynamics", "physics"}
    assert trained_env_config({**terrain.meta, "env_config": {"sensing": "x"}}) == {"sensing": "x"}


def test_cli_eval_runs_agents_in_their_scenario_and_planners_in_each(tmp_path, capsys):
    from navrl.eval.test_sets import save_test_set

    path = tmp_path / "few.json"
    save_test_set(_lidar_cases(4), path)
    out = tmp_path / "run"
    args = ["eval", "--test-set", str(path), "--out", str(out), "--scenario", "no-obstacles", "--scenario", "lidar-15",
            "--policy", "agent:lidar-nav-sac-no-obstacles", "--policy", "dwa"]  # fmt: skip
    assert main(args) == 0
    rows = json.loads((out / "results.json").read_text())["seed002"]
    assert [(r["scenario"], r["method"], r["agent"]) for r in rows] == [
        ("no-obstacles", "SAC", "lidar-nav-sac-no-obstacles"), ("no-obstacles", "DWA", ""), ("lidar-15", "DWA", "")
    ]  # fmt: skip
    assert rows[0]["paired"][0]["baseline"] == "dwa" and rows[1]["paired"] == []
    # replays.json: every step of the --trajectories cases (default 4), for navrl report's viewer (issue 22)
    written = {"episodes.jsonl", "results.json", "replays.json", "table.csv", "table.md"}
    assert {p.name for p in out.iterdir()} == written
    assert (
        "| scenario | method | success (%) | collision (%) | out of bounds (%) | timeout (%) |"
        in (out / "table.md").read_text()
    )
    capsys.readouterr()
    bad = ["eval", "--test-set", str(path), "--out", str(out), "--scenario", "lidar-15", "--policy",
           "agent:lidar-nav-sac-no-obstacles"]  # fmt: skip
    assert main(bad) == 2
    assert "was trained in scenario 'no-obstacles'; --scenario gives lidar-15" in capsys.readouterr().err
    assert main([*bad[:5], "--policy", "agent:lidar-nav-sac-no-obstacles", "--env-option", "goal_tolerance_m=2"]) == 2
    assert "goal_tolerance_m: trained 1.0, evaluated 2" in capsys.readouterr().err


def test_training_records_the_full_env_config_and_evaluation_checks_it():
    import navrl
    from navrl.agents.agent_file import AgentPolicy, env_config_of
    from navrl.agents.train import _meta, make_env, resolve_config

    config = resolve_config(
        "navrl/LidarNav-v0", "ppo", "range-10", {"env": {"scenario": "no-obstacles"}, "num_envs": 2}
    )
    venv = make_env(config, 0)
    meta = _meta(config, venv, 0, "tiny")
    assert meta["env_config"] == env_config_of(venv) and meta["env_config"]["world"]["obstacles"] == 0
    json.dumps(meta)  # the record is plain JSON
    policy = AgentPolicy.from_model(None, meta)
    among_obstacles = navrl.make_vec("navrl/LidarNav-v0", num_envs=1, scenario="range-15")
    space, config = among_obstacles.single_observation_space, env_config_of(among_obstacles)
    with pytest.raises(ValueError, match=r"trained in scenario 'no-obstacles', not in 'range-15'"):
        policy.check_env("navrl/LidarNav-v0", space, config, options={"scenario": "range-15"})
    with pytest.warns(UserWarning, match=r"world\.obstacles: trained 0, evaluated 15"):
        policy.check_env("navrl/LidarNav-v0", space, config)  # the same task on other worlds
    same = navrl.make_vec("navrl/LidarNav-v0", num_envs=1, scenario="no-obstacles", progress_reward=2.0)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no word: the same env (the preset's progress reward included)
        policy.check_env("navrl/LidarNav-v0", same.single_observation_space, env_config_of(same))


def test_a_deliberate_change_of_dynamics_is_refused_unless_named_as_a_transfer():
    import navrl
    from navrl.agents.agent_file import AgentPolicy, env_config_of
    from navrl.agents.train import _meta, make_env, resolve_config
    from navrl.eval.evaluate import evaluate
    from navrl.eval.test_sets import TestSet, load_test_set

    config = resolve_config("navrl/IndoorExplore-v0", "ppo", None, {"env": {"preset": "a2-o1"}, "num_envs": 1})
    policy = AgentPolicy.from_model(None, _meta(config, make_env(config, 0), 0, "tiny"))
    flying = navrl.make_vec("navrl/IndoorExplore-v0", num_envs=1, preset="a2-o1", dynamics="quadrotor")
    space, running = flying.single_observation_space, env_config_of(flying)
    with pytest.raises(ValueError, match=r"dynamics: trained 'kinematic', evaluated 'quadrotor'"):
        policy.check_env("navrl/IndoorExplore-v0", space, running)
    with pytest.warns(UserWarning, match=r"deliberately changed env \(transfer\): dynamics: trained 'kinematic'"):
        policy.check_env("navrl/IndoorExplore-v0", space, running, transfer=("dynamics",))
    full = load_test_set("indoor-explore-268")
    small = TestSet("ie-one", full.env_id, full.env_options, full.cases[:1], seed=full.seed)
    with pytest.raises(ValueError, match=r"transfer: 'dynamic' is no field of navrl/IndoorExplore-v0's config"):
        evaluate(policy, small, overrides={"dynamics": "quadrotor"}, transfer=("dynamic",))
