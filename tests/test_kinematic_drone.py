"""The fixed-height drone of seed 001 (eq. 4.3) and the exploration task terms."""

import math

import numpy as np
import pytest

from navrl.core.terms import TaskState
from navrl.robots.kinematic_drone import PRIMITIVES, KinematicDroneConfig, drone_step
from navrl.tasks import exploration as ex


@pytest.mark.parametrize("actions", ["A1", "A2"])
def test_each_primitive_moves_as_its_flu_vector_says(actions):
    c = KinematicDroneConfig(actions=actions)
    yaw = 0.3
    pose = np.array([1.0, 2.0, yaw])
    for (name, (vx, vy, wz)), new in zip(PRIMITIVES[actions], drone_step(pose, c.primitives, c), strict=True):
        step = 0.25 * 1.5
        expected_xy = pose[:2] + step * np.array(
            [math.cos(yaw) * vx - math.sin(yaw) * vy, math.sin(yaw) * vx + math.cos(yaw) * vy]
        )
        np.testing.assert_allclose(new[:2], expected_xy, atol=1e-12)
        assert new[2] == pytest.approx(yaw + 0.25 * wz)
        if name == "left":  # FLU: +y is the drone's left, i.e. counter-clockwise of its heading
            d = new[:2] - pose[:2]
            assert math.cos(yaw) * d[1] - math.sin(yaw) * d[0] > 0
        if name == "turn left":
            assert new[2] > yaw


def test_a_forward_step_and_a_turn_have_the_seeds_sizes():
    c = KinematicDroneConfig()
    fwd, *_, turn_right = drone_step(np.zeros(3), c.primitives, c)
    assert np.hypot(*fwd[:2]) == pytest.approx(0.375) and turn_right[2] == pytest.approx(-0.25)
    assert c.action_names[2] == "left" and len(c.primitives) == 6


def test_yaw_is_wrapped():
    c = KinematicDroneConfig(actions="A2", yaw_rate_radps=10.0, step_duration_s=1.0)
    out = drone_step(np.array([0.0, 0.0, 3.0]), c.primitives[1], c)
    assert -math.pi <= out[2] < math.pi and out[2] == pytest.approx(13.0 - 4 * math.pi)


@pytest.mark.parametrize(
    ("field", "value"),
    [("actions", "A3"), ("step_duration_s", 0.0), ("linear_speed_mps", -1.0), ("radius_m", 5.0),
     ("flight_height_m", float("nan"))],
)  # fmt: skip
def test_bad_drone_config_names_the_field(field, value):
    with pytest.raises(ValueError, match=rf"KinematicDroneConfig\.{field} must"):
        KinematicDroneConfig(**{field: value})


def _state(known_prev, known, coverage, outcome=None):
    n = len(known)
    z = np.zeros(n)
    return TaskState(z, z, z, z, np.ones(n, bool), known_prev=np.array(known_prev), known=np.array(known),
                     coverage=None if coverage is None else np.array(coverage),
                     outcome=None if outcome is None else np.array(outcome, np.int8),
                     outcome_names=("running", "collision", "complete", "timeout"))  # fmt: skip


def test_exploration_terms():
    s = _state([0.0, 1.6, 3.2], [0.32, 1.6, 4.8], [0.5, 0.95, 0.96], outcome=[1, 0, 2])
    np.testing.assert_allclose(ex.newly_known(s, 0.16), [2.0, 0.0, 10.0])
    assert ex.map_complete(s, 0.95).tolist() == [False, True, True]
    assert ex.completed(s).tolist() == [0.0, 0.0, 1.0] and ex.crashed(s).tolist() == [1.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="needs the task state's coverage"):
        ex.map_complete(_state([0.0], [0.0], None), 0.95)
