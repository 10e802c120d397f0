"""The training pipeline: presets and overrides, run folders, agent files, checkpoints and resume."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
import zipfile

import numpy as np
import pytest

from navrl.agents.agent_file import AgentPolicy, read_meta
from navrl.agents.run_folder import latest_checkpoint
from navrl.agents.train import TrainConfig, _learning_rate, parse_overrides, resolve_config, train
from navrl.eval.evaluate import evaluate
from navrl.eval.test_sets import TestCase, TestSet
from navrl.eval.training import training_evaluator

FAST = {
    "num_envs": 32,
    "checkpoint_every": 2048,
    "env": {"terrain": {"size_m": 60.0}, "pool": {"size": 2, "refresh_every_steps": 0}},
    "hyperparams": {"n_steps": 32, "batch_size": 512, "n_epochs": 2},
}
SMALL_SET = TestSet(
    name="small",
    env_id="navrl/RoughTerrain-v0",
    env_options={"terrain": {"size_m": 60.0}, "pool": {"seed": 9, "size": 2}},
    cases=(TestCase(0, (20.0, 20.0, 0.0), (32.0, 25.0)), TestCase(1, (40.0, 40.0, 2.0), (28.0, 30.0))),
)


def _rows(run):
    with (run / "progress.csv").open() as f:
        return list(csv.DictReader(f))


def _saved_steps(run):
    """Steps of the newest checkpoint of a run being written (0: none yet)."""
    try:
        checkpoint = latest_checkpoint(run, verify=False)
    except (ValueError, OSError):  # a checkpoint being renamed while it is read
        return 0
    return checkpoint.steps if checkpoint is not None else 0


def test_presets_and_overrides():
    config = resolve_config("navrl/RoughTerrain-v0", "ppo", "local-ahead", parse_overrides(["hyperparams.gamma=0.995"]))
    assert config.hyperparams["gamma"] == 0.995 and config.hyperparams["n_steps"] == 32
    assert config.hyperparams["policy_kwargs"]["features_extractor_class"] == "PatchStateExtractor"
    zero = resolve_config("navrl/RoughTerrain-v0", "ppo", "zero")
    assert "features_extractor_class" not in zero.hyperparams["policy_kwargs"]
    assert parse_overrides(["a.b.c=[1, 2]", "n=3"]) == {"a": {"b": {"c": [1, 2]}}, "n": 3}
    # YAML 1.1 reads 1e-3 (no dot) as a string; an override means the number
    assert parse_overrides(["lr=1e-3", "x=-2E+2", "name=e5"]) == {"lr": 0.001, "x": -200.0, "name": "e5"}
    # a linear learning-rate schedule, and a clear error for a malformed one
    schedule = _learning_rate(parse_overrides(["lr={start: 5.0e-4, end: 5.0e-5}"])["lr"])
    assert schedule(1.0) == pytest.approx(5e-4) and schedule(0.0) == pytest.approx(5e-5)
    assert _learning_rate(3e-4) == 3e-4
    with pytest.raises(ValueError, match=r"needs keys start, end"):
        _learning_rate({"start": 1e-3, "stop": 1e-4})
    with pytest.raises(ValueError, match=r"learning_rate.end must be a number > 0; got '1e-4'"):
        _learning_rate({"start": 1e-3, "end": "1e-4"})
    with pytest.raises(ValueError, match=r"an override must look like key=value"):
        parse_overrides(["gamma"])
    with pytest.raises(
        ValueError,
        match=r"unknown algorithm 'xyz'; known: a2c, dagger, dqn, ppo, rainbow, rainbow-lstm, recurrent-ppo, sac",
    ):
        resolve_config("navrl/RoughTerrain-v0", "xyz", "zero")
    with pytest.raises(ValueError, match=r"unknown train option\(s\) \['epochs'\]"):
        resolve_config("navrl/RoughTerrain-v0", "ppo", "zero", {"epochs": 3})
    with pytest.raises(ValueError, match=r"TrainConfig.timesteps must be an integer >= 1; got 0"):
        resolve_config("navrl/RoughTerrain-v0", "ppo", "zero", {"timesteps": 0})


def test_train_writes_a_run_folder_and_an_agent_that_navrl_evaluates(tmp_path):
    config = resolve_config("navrl/RoughTerrain-v0", "ppo", "immediate", {**FAST, "timesteps": 4096})
    final = train(config, tmp_path / "run", progress=False, evaluator=training_evaluator(config))
    run = tmp_path / "run"
    saved = json.loads(json.dumps(__import__("yaml").safe_load((run / "config.yaml").read_text())))
    assert saved["config"]["timesteps"] == 4096 and saved["navrl_version"] and saved["git_commit"]
    rows = _rows(run)
    steps = [int(r["time/total_timesteps"]) for r in rows if r["time/total_timesteps"]]
    assert steps == sorted(steps) and steps[-1] >= 4096 and any(r["train/value_loss"] for r in rows)
    assert list((run / "tb").iterdir())
    agent = AgentPolicy(final)
    assert agent.sensing == "immediate" and read_meta(final)["timesteps"] >= 4096
    result = evaluate(agent, SMALL_SET, sensing=agent.sensing)
    assert len(result.records) == 2
    import navrl

    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=1, sensing="zero")
    with pytest.raises(ValueError, match=r"was trained on observations Box"):
        agent.check_env("navrl/RoughTerrain-v0", env.single_observation_space)
    with pytest.raises(ValueError, match=r"was trained for navrl/RoughTerrain-v0, not for navrl/Moose-v0"):
        agent.check_env("navrl/Moose-v0", env.single_observation_space)
    with pytest.raises(ValueError, match=r"already holds a run \(checkpoint at \d+ steps\); resume it"):
        train(config, run, progress=False, evaluator=training_evaluator(config))


def test_corrupt_and_foreign_agent_files(tmp_path):
    junk = tmp_path / "junk.zip"
    junk.write_bytes(b"not a zip at all")
    with pytest.raises(ValueError, match=r"is corrupt or not an agent"):
        AgentPolicy(junk)
    foreign = tmp_path / "foreign.zip"
    with zipfile.ZipFile(foreign, "w") as z:
        z.writestr("data", "{}")
    with pytest.raises(ValueError, match=r"is a zip file but not a navrl agent"):
        AgentPolicy(foreign)
    with pytest.raises(ValueError, match=r"does not exist"):
        AgentPolicy(tmp_path / "missing.zip")


def test_sigkill_then_resume_loses_at_most_the_steps_since_the_last_checkpoint(tmp_path):
    run = tmp_path / "run"
    sets = ["num_envs=32", "checkpoint_every=2048", "env={terrain: {size_m: 60.0}, pool: {size: 2}}",
            "hyperparams.n_steps=32", "hyperparams.batch_size=512", "hyperparams.n_epochs=2"]  # fmt: skip
    cmd = [sys.executable, "-m", "navrl.cli", "train", "--sensing", "zero", "--timesteps", "30000", "--no-progress",
           "--out", str(run)] + [a for s in sets for a in ("--set", s)]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 600  # generous: a loaded machine runs this tiny training slowly
    while time.time() < deadline and _saved_steps(run) < 4096:
        assert proc.poll() is None, proc.communicate()[1].decode()
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert latest_checkpoint(run) is not None, "no checkpoint within the deadline"
    saved = getattr(latest_checkpoint(run), "steps", 0)
    logged = [int(r["time/total_timesteps"]) for r in _rows(run)]
    assert saved >= 4096 and max(logged) < 30000  # killed mid-run
    lost = max(logged) - saved
    # The checkpoint is written inside a rollout (at its step), the rollout's CSV row after it: a kill in between
    # leaves the log one rollout behind the checkpoint. Otherwise at most one interval plus the rollout in flight.
    assert -32 * 32 <= lost <= 2048 + 32 * 32

    import yaml

    config = TrainConfig(**yaml.safe_load((run / "config.yaml").read_text())["config"])
    final = train(config, run, resume=True, progress=False, evaluator=training_evaluator(config))
    steps = [int(r["time/total_timesteps"]) for r in _rows(run)]
    assert steps == sorted(steps)  # the counter went on from the checkpoint: no reset to 0
    assert steps[0] < saved < steps[-1] and steps[-1] >= 30000
    rollouts = steps[:-1]  # the last row is the final evaluation, at the last rollout's step
    assert rollouts == sorted(set(rollouts))  # rows logged after the checkpoint before the kill were dropped
    assert read_meta(final)["timesteps"] >= 30000


def test_dqn_checkpoints_its_replay_buffer_and_resumes(tmp_path):
    fast = {**FAST, "hyperparams": {"learning_starts": 256, "buffer_size": 5000, "batch_size": 64}}
    config = resolve_config("navrl/RoughTerrain-v0", "dqn", "zero", {**fast, "timesteps": 3000})
    train(config, tmp_path / "run", progress=False, evaluator=training_evaluator(config))
    buffer = getattr(latest_checkpoint(tmp_path / "run"), "replay", None)
    assert buffer is not None and buffer.stat().st_size > 0
    longer = TrainConfig(**{**config.__dict__, "timesteps": 5000})
    final = train(longer, tmp_path / "run", resume=True, progress=False, evaluator=training_evaluator(longer))
    assert read_meta(final)["timesteps"] >= 5000
    assert np.isfinite([float(r["time/total_timesteps"]) for r in _rows(tmp_path / "run")]).all()


def test_feature_extractors_by_name():
    from stable_baselines3.common.torch_layers import CombinedExtractor

    from navrl.agents.extractors import PatchStateExtractor
    from navrl.agents.train import _policy_kwargs

    assert _policy_kwargs({"features_extractor_class": "PatchStateExtractor"})["features_extractor_class"] is (
        PatchStateExtractor
    )
    assert _policy_kwargs({"features_extractor_class": "CombinedExtractor"})["features_extractor_class"] is (
        CombinedExtractor
    )
    with pytest.raises(ValueError, match=r"unknown features_extractor_class 'Nope'"):
        _policy_kwargs({"features_extractor_class": "Nope"})


def test_shipped_agents_load_by_name_and_match_their_env():
    import gymnasium as gym
    import pytest

    import navrl
    from navrl.agents.agent_file import AgentPolicy, read_meta, resolve_agent, shipped_agents
    from navrl.policies import make_policy

    shipped = shipped_agents()
    rough = ("ppo-zero", "ppo-immediate", "ppo-local-centered", "ppo-local-ahead")
    assert set(shipped) >= set(rough)
    for name, path in shipped.items():
        assert path.stat().st_size < 2_000_000, f"{name} is not a small file"
        assert read_meta(path)["env_id"] in gym.registry
    for name in rough:
        agent, sensing = make_policy(f"agent:{name}")
        assert isinstance(agent, AgentPolicy) and sensing == agent.meta["sensing"]
        env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=3, sensing=sensing)
        agent.check_env("navrl/RoughTerrain-v0", env.single_observation_space)
        obs, _ = env.reset(seed=1)
        actions = agent.act(obs, env.planner_info())
        assert actions.shape == (3,) and env.single_action_space.contains(int(actions[0]))
    with pytest.raises(ValueError, match=r"'ppo-nope' is neither an agent file nor a shipped agent; shipped: .*ppo"):
        resolve_agent("ppo-nope")


def test_a_wall_clock_budget_stops_training_and_still_saves(tmp_path):
    config = resolve_config(
        "navrl/RoughTerrain-v0",
        "ppo",
        "zero",
        {**FAST, "timesteps": 10_000_000, "max_minutes": 1e-6, "eval_test_set": ""},
    )
    final = train(config, tmp_path / "run", progress=False, evaluator=training_evaluator(config))
    steps = read_meta(final)["timesteps"]
    assert 0 < steps < 10_000_000  # stopped at the first step past the budget, far short of the target
    assert getattr(latest_checkpoint(tmp_path / "run"), "steps", None) == steps
    with pytest.raises(ValueError, match=r"TrainConfig.max_minutes must be a number >= 0 \(0: no budget\); got -1"):
        resolve_config("navrl/RoughTerrain-v0", "ppo", "zero", {"max_minutes": -1})


def test_export_copies_the_best_agent_with_its_training_record(tmp_path):
    from navrl.agents.agent_file import export_agent

    config = resolve_config("navrl/RoughTerrain-v0", "ppo", "zero", {**FAST, "timesteps": 4096})
    train(config, tmp_path / "run", progress=False, evaluator=training_evaluator(config))
    with pytest.raises(ValueError, match=r"agent name must be letters, digits, '-' or '_'; got 'a/b'"):
        export_agent(tmp_path / "run", "a/b", tmp_path / "shipped")
    with pytest.raises(ValueError, match=r"has no best_model.zip"):
        export_agent(tmp_path, "x", tmp_path / "shipped")
    path = export_agent(tmp_path / "run", "my-agent", tmp_path / "shipped")
    meta = read_meta(path)
    assert path.name == "my-agent.zip" and meta["name"] == "my-agent"
    record = meta["training"]
    assert record["config"]["timesteps"] == 4096 and record["steps"] >= 4096 and record["wall_s"] > 0
    assert 0.0 <= record["best_eval_success"] <= 1.0
    shipped = AgentPolicy(path)
    assert shipped.name == "my-agent"
    kept = AgentPolicy(tmp_path / "run" / "best_model.zip")
    assert len(kept.model.policy.optimizer.state) > 0 and len(shipped.model.policy.optimizer.state) == 0  # not shipped
    for a, b in zip(kept.model.policy.parameters(), shipped.model.policy.parameters(), strict=True):
        assert a.equal(b)  # the weights are


def test_recurrent_ppo_trains_evaluates_and_loads(tmp_path):
    config = resolve_config("navrl/RoughTerrain-v0", "recurrent-ppo", "zero", {**FAST, "timesteps": 2048})
    final = train(config, tmp_path / "run", progress=False, evaluator=training_evaluator(config))
    evals = [r["eval/success_rate"] for r in _rows(tmp_path / "run") if r["eval/success_rate"]]
    assert len(evals) == 1 and 0.0 <= float(evals[0]) <= 1.0  # the final evaluation ran, with recurrent state
    assert (tmp_path / "run" / "best_model.zip").is_file()
    agent = AgentPolicy(final)
    result = evaluate(agent, SMALL_SET, sensing="zero")
    assert len(result.records) == 2 and agent._state is not None  # the LSTM state was carried


def test_navrl_train_takes_a_scenario_by_name_and_navrl_export_ships_the_final_model(tmp_path, capsys):
    """The one training path for LidarNav (the scenario sets the sensing) and the one shipping path
    (``--model final`` for runs shipped as they ended, ``--label`` for the name tables print)."""
    from navrl.cli import main
    from navrl.cli.train import _train_sensing

    run, shipped = tmp_path / "run", tmp_path / "shipped"
    fast = ["--set", "num_envs=8", "--set", "hyperparams.n_steps=16", "--set", "hyperparams.batch_size=64"]
    args = ["train", "--env", "navrl/LidarNav-v0", "--algo", "ppo", "--scenario", "no-obstacles", "--timesteps", "256"]
    assert main([*args, *fast, "--set", "eval_test_set=''", "--no-progress", "--out", str(run)]) == 0
    meta = read_meta(run / "final_model.zip")
    assert meta["sensing"] == "range-10" and meta["env"]["scenario"] == "no-obstacles"
    assert [r["time/total_timesteps"] for r in _rows(run)]  # navrl train's progress.csv columns
    assert main(["export", str(run), "--name", "lidar-x", "--out", str(shipped)]) == 2  # no selection set: no best
    err = capsys.readouterr().err
    assert "has no best_model.zip" in err and "--model final exports the last model" in err
    assert main(["export", str(run), "--name", "lidar-x", "--model", "final", "--label", "agent:lidar-x",
                 "--out", str(shipped)]) == 0  # fmt: skip
    exported = read_meta(shipped / "lidar-x.zip")
    assert exported["name"] == "agent:lidar-x" and exported["training"]["model"] == "final"
    assert exported["training"]["config"]["env"]["scenario"] == "no-obstacles"
    assert AgentPolicy(shipped / "lidar-x.zip").sensing == "range-10"
    # the sensing a run gets: --sensing, else the env's own, else the scenario's; a contradiction is refused
    assert _train_sensing("navrl/RoughTerrain-v0", None, {}) == "local-ahead"
    assert _train_sensing("navrl/Moose-v0", None, {}) == "lidar"
    assert _train_sensing("navrl/LidarNav-v0", None, {"env": {"scenario": "lidar-15-down-10"}}) == "lidar-100-to-10"
    assert _train_sensing("navrl/LidarNav-v0", "range-10", {"env": {"scenario": "range-15"}}) == "range-10"
    with pytest.raises(ValueError, match=r"scenario 'lidar-15' senses 'lidar-100'; --sensing 'range-10' contradicts"):
        _train_sensing("navrl/LidarNav-v0", "range-10", {"env": {"scenario": "lidar-15"}})
    from navrl.agents.agent_file import export_agent

    (tmp_path / "bare").mkdir()
    (tmp_path / "bare" / "final_model.zip").write_bytes((run / "final_model.zip").read_bytes())
    with pytest.raises(ValueError, match=r"is not a navrl train run folder \(it has no config.yaml\)"):
        export_agent(tmp_path / "bare", "x", shipped, model="final")
    with pytest.raises(ValueError, match=r"export model must be 'best' or 'final'; got 'last'"):
        export_agent(run, "x", shipped, model="last")


def test_the_trainer_evaluates_through_the_callback_it_is_given(tmp_path):
    """agents.train imports nothing of navrl.eval: its evaluation is a callback (navrl train passes
    navrl.eval.training's); a config with a selection set needs one, a config without takes none."""
    from navrl.eval.training import SelectionEvaluator, selection_name

    config = resolve_config("navrl/RoughTerrain-v0", "ppo", "zero", {**FAST, "timesteps": 3072, "eval_every": 1024})
    with pytest.raises(ValueError, match=r"eval_test_set='auto' needs an evaluator: train\(config, out, evaluator="):
        train(config, tmp_path / "refused", progress=False)
    assert not (tmp_path / "refused").exists()  # refused before anything was written
    without = TrainConfig(**{**config.__dict__, "eval_test_set": ""})
    with pytest.raises(ValueError, match=r"an evaluator was given but TrainConfig.eval_test_set is ''"):
        train(without, tmp_path / "refused", progress=False, evaluator=training_evaluator(config))
    assert training_evaluator(without) is None and selection_name(without) == ""
    evaluator = training_evaluator(config)
    assert isinstance(evaluator, SelectionEvaluator) and evaluator.set_name == "rough-terrain-val"
    calls: list[tuple[int, str]] = []

    class Scripted:
        """Scores 0.5, then 0.25, then 0.75: best_model.zip must follow the best one."""

        set_name = "scripted-set"

        def __call__(self, model, meta):
            calls.append((model.num_timesteps, meta["sensing"]))
            return (0.5, 0.25, 0.75)[len(calls) - 1]

    train(config, tmp_path / "run", progress=False, evaluator=Scripted())
    # two periodic evaluations (at 1024 and 2048; none at the last step: the final one follows) and the final one
    assert [(steps, sensing) for steps, sensing in calls] == [(1024, "zero"), (2048, "zero"), (3072, "zero")]
    evals = [float(r["eval/success_rate"]) for r in _rows(tmp_path / "run") if r["eval/success_rate"]]
    assert evals == [0.5, 0.25, 0.75]
    best = read_meta(tmp_path / "run" / "best_model.zip")
    assert best["selected_on"] == "scripted-set" and best["timesteps"] == calls[-1][0]
    assert read_meta(tmp_path / "run" / "final_model.zip")["selected_on"] == ""


def test_planners_leave_agent_specs_to_the_policy_resolver():
    from navrl.planners.registry import make_planner
    from navrl.policies import make_policy

    with pytest.raises(ValueError, match=r"names a trained agent, not a planner: resolve it with navrl.policies"):
        make_planner("agent:ppo-zero")
    agent, sensing = make_policy("agent:ppo-zero")
    assert isinstance(agent, AgentPolicy) and sensing == "zero"
    planner, sensing = make_policy("ego-graph:1")
    assert planner.name == "ego-graph:1" and sensing == "immediate"
    with pytest.raises(ValueError, match=r"is neither an agent file nor a shipped agent"):
        make_policy("agent:no-such-agent")
