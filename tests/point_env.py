"""``PointNav``: a point robot on flat, empty ground drives to a goal — an env written only as a recipe.

Action ``Box(-1, 1, (2,))``: a world-frame velocity [m/s] for 0.5 s. Observation ``Box(4)``:
x, y, yaw (``pose``), then the angle to the goal (``goal_bearing``). Reward: metres of approach,
+10 on success. Ends on success (1 m), leaving the map, or after ``max_episode_steps`` (200).
"""

from typing import Any

import gymnasium as gym
import numpy as np

from navrl.core.composed import ComposedEnv, Recipe, Robot, inside
from navrl.core.single import SingleEnv
from navrl.core.terms import RewardTerm, TerminationTerm
from navrl.sensors.state import GoalBearingSensor, PoseSensor
from navrl.tasks import navigation as nav
from navrl.tasks.spawn import FreeStartSpawner
from navrl.worlds.occupancy import OccupancyWorldConfig
from navrl.worlds.sources import OccupancyWorlds

SENSING = ("pose-bearing",)


class PointRobot(Robot):
    """Moves by ``action * dt`` in the world frame and faces where it moves."""

    config, radius_m, action_space = None, 0.1, gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    def step(self, env: ComposedEnv, actions: np.ndarray) -> np.ndarray:
        st = env.state
        xy = st.pose[:, :2] + 0.5 * actions
        yaw = np.where(np.any(actions != 0, axis=1), np.arctan2(actions[:, 1], actions[:, 0]), st.pose[:, 2])
        st.pose = np.column_stack([xy, yaw])
        return inside(env.worlds.bounds_m, self.radius_m, xy[:, 0], xy[:, 1])


class PointNavEnv(ComposedEnv):
    def __init__(self, num_envs: int = 1, *, sensing: str = "pose-bearing", max_episode_steps: int = 200,
                 render_mode: str | None = None) -> None:  # fmt: skip
        tol = {"goal_tolerance": 1.0}
        recipe = Recipe(
            worlds=OccupancyWorlds(OccupancyWorldConfig(bounds_m=(-10, -10, 10, 10), obstacles=0), keep_clear=(0, 0)),
            robot=PointRobot(),
            sensors=[PoseSensor(), GoalBearingSensor()],
            rewards=[RewardTerm("approach", nav.approach), RewardTerm("goal", nav.goal_reached, 10.0, tol)],
            terminations=[TerminationTerm("off_map", nav.off_map), TerminationTerm("success", nav.goal_reached, tol)],
            spawner=FreeStartSpawner(goal_xy=(0.0, 0.0), edge_padding_m=1.0, centre_padding_m=3.0),
        )
        super().__init__(num_envs, {"sensing": sensing}, recipe, max_episode_steps, render_mode)

    def _render_row(self, row: int) -> np.ndarray:
        frame = np.full((64, 64, 3), 255, np.uint8)
        for x, y in np.vstack([self.trail(row), self.goal[row : row + 1]]):
            frame[int(np.clip(31.5 - 3 * y, 0, 63)), int(np.clip(31.5 + 3 * x, 0, 63))] = (200, 30, 30)
        return frame


def make_single(**kwargs: Any) -> SingleEnv:
    return SingleEnv(PointNavEnv(num_envs=1, **kwargs))
