"""Gymnasium registration of every navrl env id (run on ``import navrl``)."""

from __future__ import annotations

import gymnasium as gym

ENV_IDS = (
    "navrl/RoughTerrain-v0",
    "navrl/Moose-v0",
    "navrl/LidarNav-v0",
    "navrl/IndoorExplore-v0",
    "navrl/UAVGoalNav-v0",
    "navrl/WaypointNav3D-v0",
)


def sensing_modes(env_id: str) -> tuple[str, ...]:
    """The named sensing modes of a registered env: its module's ``SENSING`` without ``custom``
    (which needs a sensor config of its own)."""
    import importlib

    module = importlib.import_module(str(gym.spec(env_id).vector_entry_point).partition(":")[0])
    return tuple(m for m in module.SENSING if m != "custom")


def register_envs() -> None:
    if "navrl/RoughTerrain-v0" not in gym.registry:
        gym.register(
            id="navrl/RoughTerrain-v0",
            entry_point="navrl.envs.rough_terrain:make_single",
            vector_entry_point="navrl.envs.rough_terrain:RoughTerrainEnv",
            max_episode_steps=1500,
        )
    if "navrl/Moose-v0" not in gym.registry:
        gym.register(
            id="navrl/Moose-v0",
            entry_point="navrl.envs.moose:make_single",
            vector_entry_point="navrl.envs.moose:MooseEnv",
            max_episode_steps=1500,  # 600 s of 0.4 s steps (seed 003's timeout)
        )
    if "navrl/LidarNav-v0" not in gym.registry:
        gym.register(
            id="navrl/LidarNav-v0",
            entry_point="navrl.envs.lidar_nav:make_single",
            vector_entry_point="navrl.envs.lidar_nav:LidarNavEnv",
            max_episode_steps=600,  # 120 s of 0.2 s steps
        )
    if "navrl/IndoorExplore-v0" not in gym.registry:
        gym.register(
            id="navrl/IndoorExplore-v0",
            entry_point="navrl.envs.indoor_explore:make_single",
            vector_entry_point="navrl.envs.indoor_explore:IndoorExploreEnv",
            max_episode_steps=2800,  # 700 s of 0.25 s steps (seed 001's episode time)
        )
    if "navrl/UAVGoalNav-v0" not in gym.registry:
        gym.register(
            id="navrl/UAVGoalNav-v0",
            entry_point="navrl.envs.uav_goal_nav:make_single",
            vector_entry_point="navrl.envs.uav_goal_nav:UAVGoalNavEnv",
            max_episode_steps=1000,  # 16 s of 0.016 s steps (seed 001's episode time, decimation 4)
        )
    if "navrl/WaypointNav3D-v0" not in gym.registry:
        gym.register(
            id="navrl/WaypointNav3D-v0",
            entry_point="navrl.envs.waypoint_nav3d:make_single",
            vector_entry_point="navrl.envs.waypoint_nav3d:WaypointNav3DEnv",
            max_episode_steps=512,  # seed 004's code
        )
