"""RL Zoo 3 on navrl (issue 22, part 1): the shipped hyperparameter files are the presets' current
translation, ``rl_zoo3.train`` trains on every env id, and its evaluation env gets the training env's
options (RL Zoo alone gives the eval env ``env_kwargs`` only when they come from the command line)."""

from __future__ import annotations

import sys
from dataclasses import asdict
from typing import Any

import pytest
import yaml

pytest.importorskip("rl_zoo3", reason="rl-zoo3 is in navrl[zoo] (make test installs it)")

import navrl
from navrl.agents import zoo


def test_the_shipped_files_are_what_the_presets_generate() -> None:
    generated = zoo.zoo_hyperparams()
    shipped = {p.stem: yaml.safe_load(p.read_text()) for p in sorted(zoo.SHIPPED_DIR.glob("*.yml"))}
    assert shipped == generated, f"regenerate with: {zoo.REGENERATE}"
    for base in navrl.ENV_IDS:  # every env with a preset has entries
        assert any(e.base_env_id == base for e in zoo.zoo_entries()), base


def test_an_entry_keeps_the_update_size_of_its_preset() -> None:
    entries = {e.env_id: e for e in zoo.zoo_entries()}
    ppo = zoo.zoo_entry(entries["navrl-zoo/RoughTerrain-ppo-local-ahead-v0"])
    # preset: 256 robots x 32 steps, patch extractor, lr 6e-4 (its local-ahead override)
    assert ppo["n_envs"] == zoo.ZOO_MAX_ENVS and ppo["n_envs"] * ppo["n_steps"] == 256 * 32
    assert ppo["policy"] == "MultiInputPolicy" and ppo["learning_rate"] == 6.0e-4
    assert "PatchStateExtractor" in ppo["policy_kwargs"]
    dqn = zoo.zoo_entry(entries["navrl-zoo/RoughTerrain-dqn-zero-v0"])
    assert (dqn["n_envs"], dqn["train_freq"], dqn["gradient_steps"]) == (8, 8, 4)  # 4 per 64 transitions
    assert entries["navrl-zoo/LidarNav-sac-lidar-100-v0"].env_kwargs == {"progress_reward": 2.0, "sensing": "lidar-100"}
    assert not any(e.preset.startswith("rainbow") for e in entries.values())  # navrl's own, not RL Zoo's


def _config(vec_env: Any) -> dict[str, Any]:
    return asdict(vec_env.envs[0].unwrapped.batched.config)


# One cheap entry per env id (its default sensing; RoughTerrain's Dict observation, which crashed RL
# Zoo's evaluation env before, evaluated once).
CASES = [
    ("navrl-zoo/RoughTerrain-ppo-local-ahead-v0", True),
    ("navrl-zoo/Moose-ppo-lidar-body-v0", False),
    ("navrl-zoo/LidarNav-ppo-lidar-100-v0", False),
    ("navrl-zoo/IndoorExplore-ppo-O1-v0", False),
    ("navrl-zoo/UAVGoalNav-ppo-state-v0", False),
    ("navrl-zoo/WaypointNav3D-ppo-depth-v0", False),
    ("navrl-zoo/WaypointExplore-ppo-crop-v0", False),
]


@pytest.mark.parametrize(("env_id", "evaluate"), CASES, ids=[c[0].split("/")[1] for c in CASES])
def test_rl_zoo_trains_and_evaluates_with_the_same_options(
    env_id: str, evaluate: bool, tmp_path: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    from rl_zoo3 import train as zoo_train
    from rl_zoo3.exp_manager import ExperimentManager

    made: list[tuple[bool, Any]] = []
    models: list[Any] = []
    create_envs, learn = ExperimentManager.create_envs, ExperimentManager.learn

    def recording_create_envs(self: Any, n_envs: int, eval_env: bool = False, no_log: bool = False) -> Any:
        env = create_envs(self, n_envs, eval_env=eval_env, no_log=no_log)
        made.append((eval_env, env))
        return env

    def recording_learn(self: Any, model: Any) -> None:
        models.append(model)
        learn(self, model)

    monkeypatch.setattr(ExperimentManager, "create_envs", recording_create_envs)
    monkeypatch.setattr(ExperimentManager, "learn", recording_learn)
    argv = ["rl_zoo3.train", "--algo", "ppo", "--env", env_id, "--gym-packages", "navrl.agents.zoo"]
    argv += ["-conf", str(zoo.SHIPPED_DIR / "ppo.yml"), "--num-threads", "1", "--seed", "0", "-n", "2048"]
    argv += ["-f", str(tmp_path / "logs"), "--verbose", "0", "--eval-episodes", "1"]
    argv += ["--eval-freq", "1024" if evaluate else "1000000"]  # the eval env is made either way
    argv += ["-params", "n_envs:1", "n_steps:1024", "batch_size:256", "n_epochs:1"]
    monkeypatch.setattr(sys, "argv", argv)
    zoo_train.train()

    (model,) = models
    assert model.num_timesteps == 2048
    train_envs = [env for is_eval, env in made if not is_eval]
    eval_envs = [env for is_eval, env in made if is_eval]
    assert len(train_envs) == 1 and len(eval_envs) == 1
    entry = next(e for e in zoo.zoo_entries() if e.env_id == env_id)
    expected = asdict(navrl.make_vec(entry.base_env_id, num_envs=1, **entry.env_kwargs).config)
    assert _config(train_envs[0]) == expected
    assert _config(eval_envs[0]) == expected  # not the env's defaults
    assert eval_envs[0].observation_space == model.observation_space
    if evaluate:
        assert (tmp_path / "logs" / "ppo").is_dir()
        (run,) = (tmp_path / "logs" / "ppo").iterdir()
        assert (run / "evaluations.npz").is_file() and (run / "best_model.zip").is_file()
