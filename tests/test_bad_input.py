"""Bad configuration, actions and reset options fail early with a message naming what was wrong."""

import re

import gymnasium as gym
import numpy as np
import pytest

import navrl
from navrl.core.config import build
from navrl.envs.lidar_nav import LidarNavConfig
from navrl.envs.moose import MooseConfig
from navrl.envs.rough_terrain import RoughTerrainConfig, RoughTerrainEnv

SMALL = {"terrain": {"size_m": 40.0, "cell_m": 0.2}, "goal_distance_m": (5.0, 10.0)}


@pytest.mark.parametrize(
    ("overrides", "pattern"),
    [
        ({"terrain": {"cell_m": -0.1}}, r"TerrainConfig\.cell_m must be in \(0, 10\]; got -0\.1"),
        ({"sensing": "lidar"}, r"RoughTerrainConfig\.sensing must be one of 'zero', 'immediate'.*got 'lidar'"),
        ({"patch": {"size_m": 500.0}}, r"RoughTerrainConfig\.patch\.size_m must be in \(0, 200\]; got 500\.0"),
        ({"goal_distance_m": (10.0, 400.0)}, r"RoughTerrainConfig\.goal_distance_m .*<= 190; got \(10\.0, 400\.0\)"),
        ({"goal_distance_m": (30.0, 10.0)}, r"RoughTerrainConfig\.goal_distance_m"),
        ({"goal_distance_m": (0.5, 10.0)}, r"RoughTerrainConfig\.goal_distance_m"),
        ({"max_tilt_deg": 95.0}, r"RoughTerrainConfig\.max_tilt_deg must be in \(0, 90\]; got 95\.0"),
        ({"ring_alpha": 0.5}, r"RoughTerrainConfig\.ring_alpha must be in \[1, 10\]; got 0\.5"),
        ({"rings": 0}, r"RoughTerrainConfig\.rings must be an integer in \[1, 1000\]; got 0"),
        ({"vehicle": {"forward_step_m": 0.0}}, r"GridYawVehicleConfig\.forward_step_m must be in \(0, 10\]; got 0\.0"),
        ({"patch": {"placement": "behind"}}, r"ElevationPatchConfig\.placement must be one of"),
        ({"patch": {"interpolation": "cubic"}}, r"ElevationPatchConfig\.interpolation must be one of"),
        ({"pool": {"size": 0}}, r"WorldPoolConfig\.size must be an integer in \[1, 1024\]; got 0"),
        ({"pool": {"refresh_every_steps": 10}}, r"refresh_every_steps must be 0 or at least max_episode_steps"),
        ({"edge_margin_m": 0.1}, r"RoughTerrainConfig\.edge_margin_m must be in"),
        ({"no_such_field": 1}, r"RoughTerrainConfig has no field 'no_such_field'; allowed: sensing, terrain"),
        ({"terrain": {"roughness": 1}}, r"RoughTerrainConfig\.terrain has no field 'roughness'"),
    ],
)
def test_config_out_of_range_names_field_value_and_range(overrides, pattern):
    with pytest.raises(ValueError, match=pattern):
        gym.make("navrl/RoughTerrain-v0", **overrides)


def test_config_from_nested_dict_and_yaml_lists():
    cfg = build(RoughTerrainConfig, {"sensing": "zero", "goal_distance_m": [12, 20], "terrain": {"cell_m": 0.2}})
    assert cfg.goal_distance_m == (12, 20) and cfg.terrain.cell_m == 0.2 and cfg.sensing == "zero"
    env = RoughTerrainEnv(config=cfg, goal_tolerance_m=2.0)
    assert env.config.goal_tolerance_m == 2.0 and env.config.terrain.cell_m == 0.2


@pytest.mark.parametrize(
    ("cls", "sub", "value"),
    [(RoughTerrainConfig, "terrain", {"cell_m": 0.2}), (MooseConfig, "vehicle", RoughTerrainConfig()),
     (LidarNavConfig, "world", None)],
)  # fmt: skip
def test_a_nested_config_of_the_wrong_type_is_named(cls, sub, value):
    """Built directly (not through ``build``), a sub-config that is not its dataclass is refused by name."""
    with pytest.raises(ValueError, match=rf"{cls.__name__}\.{sub} must be a \w+Config; got"):
        cls(**{sub: value})


@pytest.mark.parametrize(
    ("action", "pattern"),
    [
        (3, r"action 3 of row 0 is outside the action space Discrete\(3\) \(valid: 0\.\.2\)"),
        (-1, r"action -1 of row 0 is outside the action space"),
        (1.5, r"actions must be integers in \[0, 3\)"),
        ([0, 1], r"actions must have shape \(1,\)"),
    ],
)
def test_single_env_action_outside_space(action, pattern):
    env = gym.make("navrl/RoughTerrain-v0", sensing="zero", **SMALL).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=pattern):
        env.step(action)


def test_batched_action_errors_name_the_row():
    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=4, sensing="zero", **SMALL)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action 7 of row 2"):
        env.step(np.array([0, 1, 7, 2]))
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        env.step(np.zeros(3, np.int64))
    with pytest.raises(ValueError, match=r"actions must be integers in \[0, 3\)"):  # issue 23: a float is no index
        env.step(np.array([0.0, 1.0, 2.0, 0.0]))
    env.step(np.array([0, 1, 2, 0]))  # the env is unchanged and usable after a refused action


def test_step_before_reset_is_an_error():
    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=2, sensing="zero", **SMALL)
    with pytest.raises(RuntimeError, match="before reset"):
        env.step(np.zeros(2, np.int64))


def test_bad_reset_options():
    env = gym.make("navrl/RoughTerrain-v0", sensing="zero", **SMALL)
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['begin'\]"):
        env.reset(seed=0, options={"begin": (1, 2, 3)})
    with pytest.raises(ValueError, match=r"reset option 'start' must be finite with shape \(3,\)"):
        env.reset(seed=0, options={"start": (1.0, 2.0)})
    with pytest.raises(ValueError, match=r"reset option start=\[-5\.0, 10\.0\] of row 0 is not on the map"):
        env.reset(seed=0, options={"start": (-5.0, 10.0, 0.0), "goal": (10.0, 10.0)})
    with pytest.raises(ValueError, match=r"world id must be an integer >= 0"):
        env.reset(seed=0, options={"world": -3})


def test_bad_constructor_arguments():
    with pytest.raises(ValueError, match=r"num_envs must be an integer >= 1; got 0"):
        RoughTerrainEnv(num_envs=0)
    with pytest.raises(ValueError, match=r"max_episode_steps must be an integer >= 1"):
        RoughTerrainEnv(max_episode_steps=0)
    with pytest.raises(ValueError, match=r"render_mode must be one of \['rgb_array'\]"):
        RoughTerrainEnv(render_mode="human")
    env = RoughTerrainEnv(num_envs=2, **SMALL)
    with pytest.raises(ValueError, match=r"one seed per row \(2\); got 3"):
        env.reset(seed=[1, 2, 3])


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["train", "--env", "navrl/LidarNav-v0", "--scenario", "nowhere"], r"LidarNavEnv scenario must be one of"),
        (["train", "--env", "navrl/Nope-v0", "--scenario", "x"], r"unknown env 'navrl/Nope-v0'; known: navrl/"),
        (
            ["train", "--env", "navrl/LidarNav-v0", "--scenario", "lidar-15", "--sensing", "range-10"],
            r"scenario 'lidar-15' senses 'lidar-100'; --sensing 'range-10' contradicts it",
        ),
        (["train", "--sensing", "zero", "--set", "env=3"], r"env options must be key=value pairs"),
        (
            ["train", "--sensing", "zero", "--set", "eval_test_set=rough-terrain-100"],
            r"evaluation set 'rough-terrain-100' is a test set",
        ),
    ],
)
def test_train_refuses_bad_input_before_training(args, pattern, tmp_path, capsys):
    from navrl.cli import main

    assert main([*args, "--no-progress", "--out", str(tmp_path / "run")]) == 2
    assert re.search(pattern, capsys.readouterr().err)
    assert not (tmp_path / "run").exists()  # nothing trained, nothing written


def test_export_refuses_a_folder_that_is_not_a_run(tmp_path, capsys):
    from navrl.cli import main

    assert main(["export", str(tmp_path), "--name", "x", "--out", str(tmp_path / "shipped")]) == 2
    assert "has no best_model.zip (was it trained with an evaluation set? --model final" in capsys.readouterr().err
    assert main(["export", str(tmp_path), "--name", "x", "--model", "final"]) == 2
    assert f"{tmp_path} has no final_model.zip" in capsys.readouterr().err
