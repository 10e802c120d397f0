"""DAgger (navrl.agents.dagger): the aggregate data set, the mixture policy, learning a teacher, the CLI path."""

import gymnasium as gym
import numpy as np
import pytest

import navrl
from navrl.agents.dagger import Aggregate, DAgger
from navrl.agents.train import TrainConfig, resolve_config, train
from navrl.cli import main

ENV = "navrl/IndoorExplore-v0"
SMALL = {"preset": "a2-o1", "map": {"crop_size": 21}, "world": {"scenes": ["D"], "procedural_worlds": 0}}
TURN_LEFT = 1  # A2: 0 forward, 1 turn left, 2 turn right


class Constant:
    """A teacher that always turns left (never collides) and is done on the odd rows."""

    def __init__(self, n: int) -> None:
        self.done = np.arange(n) % 2 == 1
        self.calls = 0
        self.first_pose = None

    def act(self, obs, info):
        assert "pose" in info and "new_episode" in info  # it is handed the env's planner_info
        if self.first_pose is None:
            self.first_pose = info["pose"].copy()
        self.calls += 1
        return np.full(len(info["pose"]), TURN_LEFT)


def _model(n: int = 4, **hyper) -> DAgger:
    venv = navrl.make_sb3_vec(ENV, num_envs=n, **SMALL)
    venv.seed(0)
    options = {"n_steps": 16, "batch_size": 32, "learning_rate": 3e-3, "bc_epochs": 4.0, **hyper}
    kwargs = {"features_extractor_class": "ImageStackExtractor", "features_extractor_kwargs": {"features": 16}}
    config = TrainConfig(env_id=ENV, algo="dagger", num_envs=n, hyperparams={**options, "policy_kwargs": kwargs})
    from navrl.agents.train import build_model

    return build_model(config, venv)


def test_the_aggregate_packs_maps_and_halves_depth_losslessly_enough_and_stays_a_uniform_reservoir():
    space = gym.spaces.Dict(
        {"map": gym.spaces.Box(0, 1, (4, 5, 5), np.uint8), "depth": gym.spaces.Box(0, 4, (1, 3, 3), np.float32)}
    )
    data = Aggregate(space, capacity=100, seed=0)
    rng = np.random.default_rng(1)
    maps = rng.integers(0, 2, (30, 4, 5, 5)).astype(np.uint8)
    depth = rng.uniform(0, 4, (30, 1, 3, 3)).astype(np.float32)
    data.add({"map": maps, "depth": depth}, np.arange(30))
    assert data.data["map"].shape == (100, 13)  # 100 bits per sample in 13 bytes
    obs, actions = data.batch(64)
    np.testing.assert_array_equal(obs["map"], maps[actions])
    np.testing.assert_allclose(obs["depth"], depth[actions], atol=4e-3)  # float16 at 4 m: < 2 mm
    assert obs["depth"].dtype == np.float32 and obs["map"].dtype == np.uint8
    for start in range(30, 10_030, 50):  # 10,000 more samples through 100 slots: each kept w.p. ~1 %
        data.add({"map": maps[:1].repeat(50, 0), "depth": depth[:1].repeat(50, 0)}, np.arange(start, start + 50))
    assert (data.size, data.seen) == (100, 10_030)
    kept = np.sort(data.actions)
    assert len(np.unique(kept)) == 100 and kept[0] < 2_000 and kept[-1] > 8_000  # spread over the whole stream
    assert 3_000 < kept.mean() < 7_000


def test_with_beta_one_the_teacher_acts_and_the_student_learns_its_action_everywhere():
    model = _model(beta=1.0, beta_decay=0.0, done_keep=0.0)  # the teacher acts in the first rollout only
    teacher = Constant(model.n_envs)
    model.set_teacher(teacher)
    model.learn(total_timesteps=model.n_steps * model.n_envs * 6)
    assert teacher.calls == model.n_steps * 6
    assert model.beta_at(0) == 1.0 and model.beta_at(model.n_steps * model.n_envs) == 0.0
    assert model._data is not None and model._data.seen == model.n_steps * model.n_envs * 6 // 2  # even rows only
    assert np.all(model._data.actions[: model._data.size] == TURN_LEFT)
    obs = model.env.reset()
    actions, _ = model.predict(obs, deterministic=True)
    np.testing.assert_array_equal(actions, TURN_LEFT)


def test_the_first_rollout_only_turns_when_the_teacher_always_acts():
    model = _model(beta=1.0, beta_decay=0.0)
    teacher = Constant(model.n_envs)
    model.set_teacher(teacher)
    model.learn(total_timesteps=1)  # one rollout of n_steps, all the teacher's (the student is untrained)
    assert model.num_timesteps == model.n_steps * model.n_envs
    pose = model.env.batched.planner_info()["pose"]
    np.testing.assert_allclose(pose[:, :2], teacher.first_pose[:, :2])  # turn-only: every row in place
    assert np.all(np.abs(pose[:, 2] - teacher.first_pose[:, 2]) > 0.1)  # and turned


@pytest.mark.parametrize(
    ("hyper", "pattern"),
    [
        ({"beta": 1.5}, r"hyperparams.beta must be a number in \[0.0, 1.0\]; got 1.5"),
        ({"beta_decay": -0.1}, r"hyperparams.beta_decay must be a number in \[0.0, 1.0\]"),
        ({"capacity": 8}, r"hyperparams.capacity must be an integer >= batch_size \(32\); got 8"),
        ({"bc_epochs": 0}, r"hyperparams.bc_epochs must be a number in \(0, 100\]"),
        ({"teacher": ""}, r"hyperparams.teacher must be a policy spec"),
        ({"teacher_options": [1]}, r"hyperparams.teacher_options must be a mapping"),
    ],
)
def test_bad_dagger_options_are_refused_naming_the_field(hyper, pattern):
    with pytest.raises(ValueError, match=pattern):
        _model(**hyper)


def test_learn_without_a_teacher_and_train_without_one_are_refused(tmp_path):
    with pytest.raises(ValueError, match=r"DAgger.learn needs a teacher: call set_teacher"):
        _model().learn(total_timesteps=64)
    config = resolve_config(ENV, "dagger", "O1", {"timesteps": 64, "num_envs": 2, "eval_test_set": "", "env": SMALL})
    with pytest.raises(ValueError, match=r"algorithm 'dagger' imitates a teacher: train\(..., teacher=policy\)"):
        train(config, tmp_path / "run", progress=False)


def test_navrl_train_dagger_imitates_the_frontier_explorer_and_the_agent_file_evaluates(tmp_path, capsys):
    from navrl.agents.agent_file import AgentPolicy, read_meta

    out = tmp_path / "run"
    args = ["train", "--env", ENV, "--algo", "dagger", "--sensing", "O1", "--timesteps", "256", "--no-progress",
            "--set", "num_envs=4", "--set", "hyperparams.n_steps=32", "--set", "hyperparams.batch_size=64",
            "--set", "eval_test_set=''", "--set", "env={preset: a2-o1, map: {crop_size: 21}}",
            "--out", str(out)]  # fmt: skip
    assert main([*args, "--set", "hyperparams.teacher_options={replan: sometimes}"]) == 2
    assert "FrontierExplorerConfig.replan" in capsys.readouterr().err
    assert main(args) == 0
    meta = read_meta(out / "final_model.zip")
    assert meta["algo"] == "dagger"
    agent = AgentPolicy(out / "final_model.zip")
    env = navrl.make_vec(ENV, num_envs=3, preset="a2-o1", map={"crop_size": 21})
    obs, _ = env.reset(seed=0)
    actions = agent.act(obs, env.planner_info())
    assert actions.shape == (3,) and set(actions.tolist()) <= {0, 1, 2}
    assert agent.model.teacher == "frontier" and agent.model.teacher_options == {"replan": "always"}
