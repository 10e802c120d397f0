"""The composed env's own contract (navrl.core.composed): recipe checks, reset options, the spawn loop."""

import numpy as np
import pytest

from navrl.core.composed import ComposedEnv, Map, Recipe, RobotState, row_options
from navrl.core.terms import RewardTerm, TerminationTerm
from navrl.sensors.state import GoalBearingSensor, PoseSensor
from navrl.tasks import navigation as nav
from navrl.tasks.spawn import FreeStartSpawner
from navrl.worlds.occupancy import OccupancyWorldConfig
from navrl.worlds.sources import OccupancyWorlds
from point_env import PointNavEnv, PointRobot


def _recipe(**changes):
    parts = dict(
        worlds=OccupancyWorlds(OccupancyWorldConfig(bounds_m=(-10, -10, 10, 10), obstacles=0), keep_clear=(0, 0)),
        robot=PointRobot(),
        sensors=[PoseSensor(), GoalBearingSensor()],
        rewards=[],
        terminations=[TerminationTerm("success", nav.goal_reached, {"goal_tolerance": 1.0})],
        spawner=FreeStartSpawner(goal_xy=(0.0, 0.0), edge_padding_m=1.0, centre_padding_m=3.0),
    )
    return Recipe(**{**parts, **changes})


def test_a_recipe_of_wrong_parts_fails_early_naming_the_part():
    with pytest.raises(TypeError, match=r"Recipe.robot must be a Robot"):
        ComposedEnv(2, {}, _recipe(robot=object()), 10)
    with pytest.raises(TypeError, match=r"Recipe.sensors must hold Sensors"):
        ComposedEnv(2, {}, _recipe(sensors=[PoseSensor(), "lidar"]), 10)
    with pytest.raises(ValueError, match=r"distinct outcome names"):
        ComposedEnv(2, {}, _recipe(terminations=[TerminationTerm("timeout", nav.off_map)]), 10)
    with pytest.raises(ValueError, match=r"declare an observation field twice"):
        ComposedEnv(2, {}, _recipe(sensors=[PoseSensor(), PoseSensor()]), 10)


def test_reset_options_are_validated_once_for_every_env():
    opts = row_options({"world": 3, "start": [[1, 2, 0], [3, 4, 1]]}, 2)
    assert opts["world"].tolist() == [3, 3] and opts["start"].shape == (2, 3)
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['pose'\]"):
        row_options({"pose": (0, 0, 0)}, 2)
    with pytest.raises(ValueError, match=r"must be finite with shape \(2,\) or \(2, 2\)"):
        row_options({"goal": [np.nan, 0.0]}, 2)
    with pytest.raises(ValueError, match=r"world id must be an integer >= 0; got -1"):
        row_options({"world": [0, -1]}, 2)


def test_fixed_starts_are_checked_and_the_goal_must_be_the_fixed_one():
    env = PointNavEnv(num_envs=2)
    obs, _ = env.reset(seed=0, options={"start": [[5.0, 5.0, 4.0], [-5.0, 2.0, 0.0]]})
    np.testing.assert_allclose(env.pose[:, :2], [[5, 5], [-5, 2]])
    assert -np.pi <= env.pose[0, 2] < np.pi  # the yaw is wrapped
    np.testing.assert_allclose(env.field(obs, "pose")[:, :2], [[5, 5], [-5, 2]])
    with pytest.raises(ValueError, match=r"start=\[12.0, 0.0, 0.0\] of row 0 is off the map"):
        env.reset(options={"start": [12.0, 0.0, 0.0]})
    with pytest.raises(ValueError, match=r"reset option 'goal' must be the env's goal_xy"):
        env.reset(options={"goal": [1.0, 1.0]})


def test_a_spawner_that_finds_nothing_names_the_world():
    env = ComposedEnv(1, {}, _recipe(spawner=FreeStartSpawner((0.0, 0.0), 1.0, centre_padding_m=50.0)), 10)
    with pytest.raises(RuntimeError, match=r"no free start found in world \d+"):
        env.reset(seed=0)


def test_robot_state_holds_a_3d_position_and_attitude():
    s = RobotState.zeros(2, command_dims=2)
    s.pose[:] = [[1, 2, 0.5], [3, 4, -0.5]]
    s.z[:], s.roll[:], s.pitch[:] = [5, 6], [0.1, 0.2], [0.3, 0.4]
    np.testing.assert_array_equal(s.position, [[1, 2, 5], [3, 4, 6]])
    np.testing.assert_array_equal(s.attitude, [[0.1, 0.3, 0.5], [0.2, 0.4, -0.5]])
    assert s.velocity.shape == (2, 2)


def test_a_step_ends_episodes_with_the_outcomes_the_terms_name():
    env = PointNavEnv(num_envs=2, max_episode_steps=3)
    env.reset(seed=1, options={"start": [[0.5, 0.0, 0.0], [-9.5, 0.0, 0.0]]})
    _, _, term, trunc, info = env.step(np.array([[-1.0, 0.0], [-1.0, 0.0]], np.float32))
    assert term.tolist() == [True, True] and not trunc.any()
    assert info["final_info"]["outcome"].tolist() == ["success", "off_map"]
    assert info["final_info"]["is_success"].tolist() == [True, False]
    assert env.outcomes == ("off_map", "success", "timeout")


class _VisitedCells(Map):
    """A toy map: the unit cells each robot has stood in; its ground truth is the 400 cells of the world."""

    def bind(self, env):
        self.seen = [set() for _ in range(env.num_envs)]
        self.order = []

    def reset(self, env, rows):
        self.order.append("reset")
        for i in rows:
            self.seen[i] = {tuple(np.floor(env.pose[i, :2]).astype(int))}

    def update(self, env):
        self.order.append(f"update at {env.pose[0, 0]:.1f}")  # the robot has moved: the map sees the new pose
        for i in range(env.num_envs):
            self.seen[i].add(tuple(np.floor(env.pose[i, :2]).astype(int)))

    def known(self, env):
        return np.array([float(len(s)) for s in self.seen])

    def coverage(self, env):
        return self.known(env) / 400.0


def test_maps_are_reset_with_the_episode_and_updated_before_the_task_terms():
    seen = {}

    def newly_known(state):
        seen["known_prev"], seen["known"], seen["coverage"] = state.known_prev, state.known, state.coverage
        return state.known - state.known_prev

    cells = _VisitedCells()
    env = ComposedEnv(1, {}, _recipe(maps=[cells], rewards=[RewardTerm("new", newly_known)]), 10)
    env.reset(seed=0, options={"start": [5.5, 5.5, 0.0]})
    assert env.maps == {"map": cells} and cells.order == ["reset"]
    _, reward, *_ = env.step(np.array([[1.0, 0.0]], np.float32))  # 5.5 -> 6.0: a new cell
    assert cells.order[-1] == "update at 6.0" and reward.tolist() == [1.0]
    assert seen["known_prev"].tolist() == [1.0] and seen["known"].tolist() == [2.0]
    assert seen["coverage"].tolist() == [2.0 / 400]
    _, reward, *_ = env.step(np.array([[0.0, 0.0]], np.float32))
    assert reward.tolist() == [0.0]


def test_a_recipe_with_two_maps_of_one_name_fails_early():
    with pytest.raises(ValueError, match=r"Recipe\.maps need distinct names"):
        ComposedEnv(1, {}, _recipe(maps=[_VisitedCells(), _VisitedCells()]), 10)
    with pytest.raises(TypeError, match=r"Recipe\.maps must hold Maps"):
        ComposedEnv(1, {}, _recipe(maps=[object()]), 10)
