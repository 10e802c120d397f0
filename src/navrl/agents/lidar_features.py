"""Feature extractor for ``navrl/LidarNav-v0`` agents: the goal in the robot's frame, from the observation alone.

Seed 002's observation (eq. 3.2) gives the pose ``x, y, theta`` in the world frame; the goal is the
map centre (0, 0). A small MLP learns slowly to compute the bearing ``atan2(-y, -x) - theta`` from
raw coordinates (with a wrap at +-pi): PPO and SAC on the raw vector reached 0-9 % success in 1 M
steps. :class:`GoalFrameFeatures` hands the policy that geometry directly — distance and bearing to
the goal, heading as cos/sin, the velocities, and the lidar with "no hit" read as the maximum range
— and SAC reaches the goal within ~60 k steps. It uses nothing but the observation.
"""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from navrl.envs.lidar_nav import STATE_COLUMNS


class GoalFrameFeatures(BaseFeaturesExtractor):
    """``[x, y, theta, v, omega, lidar]`` -> ``[d / scale, cos b, sin b, cos theta, sin theta, v, omega, lidar / r]``.

    ``d`` and ``b`` are the distance and bearing of the goal (the origin) from the robot; ``r`` is
    the lidar's maximum range (the observation space's upper bound), "no hit" (-1) becomes 1.
    """

    scale: torch.Tensor
    max_range: torch.Tensor

    def __init__(self, observation_space: gym.spaces.Box) -> None:
        if not isinstance(observation_space, gym.spaces.Box) or observation_space.shape[0] <= STATE_COLUMNS:
            raise ValueError(f"GoalFrameFeatures needs LidarNav's Box observation; got {observation_space}")
        super().__init__(observation_space, features_dim=observation_space.shape[0] + 2)
        high = torch.as_tensor(observation_space.high, dtype=torch.float32)
        self.register_buffer("scale", high[:2].abs().max().reshape(1))
        self.register_buffer("max_range", high[STATE_COLUMNS:].max().reshape(1))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x, y, theta = obs[:, 0], obs[:, 1], obs[:, 2]
        bearing = torch.atan2(-y, -x) - theta
        lidar = obs[:, STATE_COLUMNS:]
        lidar = torch.where(lidar < 0, torch.ones_like(lidar), lidar / self.max_range)
        state = [torch.hypot(x, y) / self.scale, torch.cos(bearing), torch.sin(bearing), torch.cos(theta),
                 torch.sin(theta), obs[:, 3], obs[:, 4]]  # fmt: skip
        return torch.cat([torch.stack(state, dim=1), lidar], dim=1)
