"""The RGB camera as an observation of the composed UAV envs (issue 19): ``rgb`` equals ``render_rgb`` at the pose."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from navrl.envs.waypoint_explore import WaypointExploreEnv, make_single
from navrl.envs.waypoint_nav3d import WaypointNav3DEnv
from navrl.sensors.rgb_camera import Appearance, RGBCameraConfig, render_rgb
from navrl.worlds.floorplan import stack_plans
from navrl.worlds.office_monitors import office_monitors
from navrl.worlds.waypoint_scenes import viktoria_office

CAM = RGBCameraConfig(height=40, width=48)


def expected(env, row: int, variant: int) -> np.ndarray:
    """The RGB camera's own render of office ``variant`` at ``row``'s pose, as (3, H, W)."""
    stack = stack_plans([viktoria_office(variant)])
    app = Appearance.build(stack, [office_monitors(variant)])
    pose = np.asarray(env.state.pose, np.float64)[row : row + 1]
    z = np.asarray(env.state.z, np.float64)[row : row + 1]
    return render_rgb(stack, app, np.zeros(1, np.int64), pose, z, CAM).rgb[0].transpose(2, 0, 1)


def test_waypoint_nav3d_rgb_equals_the_cameras_render_at_the_pose():
    env = WaypointNav3DEnv(3, rgb=CAM, world={"worlds": 2})
    obs, _ = env.reset(seed=5)
    space = env.single_observation_space
    assert isinstance(space, gym.spaces.Dict)
    assert space["rgb"].shape == (3, 40, 48) and space["rgb"].dtype == np.uint8
    for step in range(3):
        assert env.observation_space.contains(obs)
        for i in range(env.num_envs):
            np.testing.assert_array_equal(obs["rgb"][i], expected(env, i, env.worlds.world_id(env, i)))
        assert (obs["rgb"] > 0).mean() > 0.5  # the room is lit
        obs, *_ = env.step(np.array([1, 2, 1]) if step == 0 else np.array([3, 1, 4]))
    default = WaypointNav3DEnv(1).single_observation_space
    assert isinstance(default, gym.spaces.Dict) and "rgb" not in default.spaces  # off by default: the code's


def test_waypoint_explore_rgb_after_each_leg():
    env = WaypointExploreEnv(2, preset="office", rgb={"height": 40, "width": 48})
    obs, _ = env.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(3):
        assert env.observation_space.contains(obs)
        for i in range(2):
            np.testing.assert_array_equal(obs["rgb"][i], expected(env, i, 0))
        obs, *_ = env.step(rng.uniform(-1.5, 1.5, (2, 2)).astype(np.float32))


def test_rgb_env_passes_gymnasium_check_env():
    check_env(make_single(preset="office", rgb={"height": 16, "width": 16}))


def test_bad_rgb_config_names_the_field():
    with pytest.raises(ValueError, match=r"RGBCameraConfig.height must be an integer"):
        WaypointNav3DEnv(1, rgb={"height": 0})
    with pytest.raises(ValueError, match=r"WaypointExploreConfig.rgb must be a"):
        WaypointExploreEnv(1, preset="office", rgb=3)
