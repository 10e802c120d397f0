"""Feature extractor for ``navrl/LidarNav-v0`` agents: the goal in the robot's frame, from the observation alone.

Seed 002's observation (eq. 3.2) gives the pose ``x, y, theta`` in the world frame; the goal is the
map centre (0, 0). A small MLP learns slowly to compute the bearing ``atan2(-y, -x) - theta`` from
raw coordinates (with a wrap at +-pi): PPO and SAC on the raw vector reached 0-9 % success in 1 M
steps. :class:`GoalFrameFeatures` hands the policy that geometry directly — distance and bearing to
the goal, heading as cos/sin, the velocities, and the lidar with "no hit" read as the maximum range
— and SAC reaches the goal within ~60 k steps. It uses nothing but the observation, whose fields
(``pose``, ``command``, ``lidar``) it reads by name (:func:`lidar_nav_fields`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from navrl.envs.lidar_nav import LidarNavConfig, recipe

FIELDS = ("pose", "command", "lidar")
"""The observation fields the extractor reads: x, y, theta; v, omega; the lidar values."""


def lidar_nav_fields(width: int) -> dict[str, tuple[int, int]]:
    """Columns ``(start, stop)`` by name of a ``navrl/LidarNav-v0`` observation ``width`` columns wide.

    The fields are the ones LidarNav's recipe sensors declare, in the recipe's order (as the env
    lays them out); the lidar's width depends on the sensing mode, so it takes the columns from
    its start to ``width``.
    """
    fields: dict[str, tuple[int, int]] = {}
    start = 0
    for sensor in recipe(LidarNavConfig()).sensors:
        for name, columns in sensor.fields:
            fields[name] = (start, start + columns)
            start += columns
    first, _ = fields["lidar"]
    fields["lidar"] = (first, width)
    return fields


class GoalFrameFeatures(BaseFeaturesExtractor):
    """``[pose x, y, theta | command v, omega | lidar]`` -> ``[d / scale, cos b, sin b, cos theta, sin theta, v,
    omega, lidar / r]``.

    ``d`` and ``b`` are the distance and bearing of the goal (the origin) from the robot; ``r`` is
    the lidar's maximum range (the observation space's upper bound), "no hit" (-1) becomes 1.
    ``fields`` locates ``pose`` (3 columns), ``command`` (2) and ``lidar`` as ``(start, stop)``
    columns (an env's ``observation_fields``); by default LidarNav's (:func:`lidar_nav_fields`).
    """

    scale: torch.Tensor
    max_range: torch.Tensor

    def __init__(self, observation_space: gym.spaces.Box, fields: Mapping[str, Sequence[int]] | None = None) -> None:
        if not isinstance(observation_space, gym.spaces.Box) or len(observation_space.shape) != 1:
            raise ValueError(f"GoalFrameFeatures needs LidarNav's Box observation; got {observation_space}")
        width = observation_space.shape[0]
        layout = dict(lidar_nav_fields(width) if fields is None else fields)
        missing = [name for name in FIELDS if name not in layout]
        if missing:
            raise ValueError(f"GoalFrameFeatures needs observation fields {missing}; got {sorted(layout)}")
        (p0, p1), (c0, c1), (l0, l1) = (tuple(int(i) for i in layout[name]) for name in FIELDS)
        if (p1 - p0, c1 - c0) != (3, 2) or not 0 <= l0 < l1 <= width or max(p1, c1) > width:
            raise ValueError(
                f"GoalFrameFeatures needs pose (3 columns), command (2) and a lidar inside the observation's "
                f"{width} columns; got pose {p0}..{p1}, command {c0}..{c1}, lidar {l0}..{l1} in {observation_space}"
            )
        super().__init__(observation_space, features_dim=3 + 2 + (l1 - l0) + 2)
        self._pose, self._command, self._lidar = p0, c0, slice(l0, l1)
        high = torch.as_tensor(observation_space.high, dtype=torch.float32)
        self.register_buffer("scale", high[p0 : p0 + 2].abs().max().reshape(1))
        self.register_buffer("max_range", high[self._lidar].max().reshape(1))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        p, c = self._pose, self._command
        x, y, theta = obs[:, p], obs[:, p + 1], obs[:, p + 2]
        bearing = torch.atan2(-y, -x) - theta
        lidar = obs[:, self._lidar]
        lidar = torch.where(lidar < 0, torch.ones_like(lidar), lidar / self.max_range)
        state = [torch.hypot(x, y) / self.scale, torch.cos(bearing), torch.sin(bearing), torch.cos(theta),
                 torch.sin(theta), obs[:, c], obs[:, c + 1]]  # fmt: skip
        return torch.cat([torch.stack(state, dim=1), lidar], dim=1)
