"""The controlled quadrotor as a composed-env robot (navrl.robots.quadrotor_drone); IndoorExplore's quadrotor mode."""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from navrl.core.parts import RobotState
from navrl.envs.indoor_explore import IndoorExploreEnv
from navrl.robots.geometric_controller import GeometricControllerConfig
from navrl.robots.quadrotor_drone import QuadrotorDrone, QuadrotorDroneConfig, decimation_for


def stand_in(n: int) -> Any:
    env = SimpleNamespace(
        num_envs=n, state=RobotState.zeros(n), worlds=SimpleNamespace(bounds_m=(0.0, 0.0, 50.0, 50.0))
    )
    env.state.pose[:] = 25.0, 25.0, 0.3
    return env


def fly(actions: str, action: Any, steps: int, n: int = 3) -> tuple[Any, QuadrotorDrone, list[np.ndarray]]:
    env = stand_in(n)
    robot = QuadrotorDrone(QuadrotorDroneConfig(actions=actions, controller=GeometricControllerConfig(decimation=62)))
    robot.bind(env)
    robot.place(env, np.arange(n))
    heights = []
    for _ in range(steps):
        assert robot.step(env, np.asarray(action)).all()
        heights.append(env.state.z.copy())
    return env, robot, heights


def test_forward_primitive_flies_forward_at_height() -> None:
    env, robot, heights = fly("A2", [0, 0, 0], 16)
    moved = env.state.pose[:, :2] - 25.0
    distance = np.hypot(moved[:, 0], moved[:, 1])
    kinematic = 16 * robot.config.step_duration_s * robot.config.linear_speed_mps
    assert (0.7 * kinematic < distance).all() and (distance < kinematic).all()  # the smoothing's lag, no overshoot
    np.testing.assert_allclose(np.arctan2(moved[:, 1], moved[:, 0]), 0.3, atol=0.02)  # along the heading
    assert np.abs(np.array(heights) - 1.8).max() < 0.02
    np.testing.assert_allclose(env.state.velocity, [[1.0, 0.0, 0.0]] * 3)
    assert robot.body_velocity[:, 0] == pytest.approx(1.5, abs=0.05)  # up to speed after 4 s


def test_turn_primitive_turns_on_the_spot_and_rows_are_independent() -> None:
    env, _, _ = fly("A1", [4, 4, 0], 12)
    turned = (env.state.pose[:2, 2] - 0.3) % (2 * math.pi)
    assert (0.8 * 12 * 0.248 < turned).all() and (turned < 12 * 0.248).all()
    assert np.hypot(*(env.state.pose[:2, :2] - 25.0).T).max() < 0.05
    assert env.state.pose[2, 0] - 25.0 > 3.0  # row 2 flew forward meanwhile


def test_continuous_commands_are_clipped_and_the_flight_is_deterministic() -> None:
    a, _, _ = fly("continuous", [[3.0, 0.0, 0.0]] * 3, 6)
    b, _, _ = fly("continuous", [[1.0, 0.0, 0.0]] * 3, 6)
    np.testing.assert_array_equal(a.state.pose, b.state.pose)
    np.testing.assert_array_equal(a.state.z, b.state.z)


def test_leaving_the_bounds_or_the_heights_is_off_the_map() -> None:
    env = stand_in(2)
    robot = QuadrotorDrone(QuadrotorDroneConfig(actions="continuous"))
    robot.bind(env)
    env.state.pose[1] = 49.75, 25.0, 0.0  # 0.25 m from the edge: inside the 0.3 m radius
    robot.place(env, np.arange(2))
    robot.flight.state.p[0, 2] = 0.1  # fell below min_height_m
    assert not robot.step(env, np.zeros((2, 3))).any()


def test_decimation_and_bad_config() -> None:
    assert decimation_for(0.25) == 62 and decimation_for(0.016) == 4 and decimation_for(0.001) == 1
    with pytest.raises(ValueError, match=r"QuadrotorDroneConfig\.actions"):
        QuadrotorDroneConfig(actions="A3")
    with pytest.raises(ValueError, match=r"controller\.flight_height_m must lie in"):
        QuadrotorDroneConfig(max_height_m=1.5)
    with pytest.raises(ValueError, match="step_duration_s"):
        decimation_for(0.0)


def test_indoor_explore_quadrotor_mode() -> None:
    """Same spaces and seed rule as the kinematic env; steps of 0.248 s, 62 physics substeps each."""
    kin = IndoorExploreEnv(2, preset="a2-o1")
    env = IndoorExploreEnv(2, preset="a2-o1", dynamics="quadrotor")
    assert env.single_observation_space == kin.single_observation_space
    assert env.single_action_space == kin.single_action_space
    assert env.config.step_s == pytest.approx(0.248)
    env.reset(seed=4)
    again = IndoorExploreEnv(2, preset="a2-o1", dynamics="quadrotor")
    again.reset(seed=4)
    for _ in range(5):
        out, out2 = env.step(np.array([1, 0])), again.step(np.array([1, 0]))
        for key in out[0]:
            np.testing.assert_array_equal(out[0][key], out2[0][key])
    assert env.planner_info()["vehicle"].controller.decimation == 62
    with pytest.raises(ValueError, match=r"IndoorExploreConfig\.dynamics"):
        IndoorExploreEnv(1, dynamics="pybullet")
