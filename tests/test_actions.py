"""Bad actions (issue 23): a clear ValueError naming the action and the space, the env usable after it."""

import os
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import navrl

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
SMALL: dict[str, Any] = {"terrain": {"size_m": 40.0, "cell_m": 0.2}, "goal_distance_m": (5.0, 10.0)}
BAD = [
    ("abc", r"holds strings, not numbers"),
    ("1", r"holds strings, not numbers"),  # a numeric string was accepted
    (b"1", r"holds bytes, not numbers"),
    ({"a": 1}, r"is not an array of numbers"),
    (True, r"holds bools, not numbers"),
    (1 + 2j, r"holds complex numbers, not numbers"),
    (10**400, r"is not an array of numbers"),  # an OverflowError before
    (None, r"is not an array of numbers"),
]


@pytest.fixture(scope="module")
def discrete():
    env = gym.make("navrl/RoughTerrain-v0", sensing="zero", **SMALL).unwrapped
    env.reset(seed=0)
    return env


@pytest.fixture(scope="module")
def box():
    env = gym.make("navrl/LidarNav-v0").unwrapped
    assert isinstance(env.action_space, gym.spaces.Box)
    env.reset(seed=0)
    return env


@pytest.mark.parametrize(("action", "pattern"), BAD)
def test_a_bad_discrete_action_names_the_action_and_the_space(discrete, action, pattern):
    with pytest.raises(ValueError, match=pattern) as err:
        discrete.step(action)
    assert "Discrete(3)" in str(err.value)
    discrete.step(1)  # unchanged and usable


def test_discrete_refuses_a_float_index(discrete):
    with pytest.raises(ValueError, match=r"actions must be integers in \[0, 3\) for Discrete\(3\)"):
        discrete.step(1.0)


@pytest.mark.parametrize(("action", "pattern"), [*BAD, ([10**400, 0], r"is not an array of numbers")])
def test_a_bad_continuous_action_names_the_action_and_the_space(box, action, pattern):
    with pytest.raises(ValueError, match=pattern) as err:
        box.step(action)
    assert "Box(" in str(err.value)
    box.step(np.zeros(box.action_space.shape, box.action_space.dtype))


def test_a_continuous_action_beyond_float32_is_outside_the_space(box):
    with pytest.raises(ValueError, match=r"is outside the action space Box"):
        box.step(np.full(box.action_space.shape, 1e300))


@settings(max_examples=600 if LONG else 60, deadline=None)
@given(
    st.one_of(
        st.text(max_size=4), st.binary(max_size=4), st.booleans(), st.complex_numbers(), st.none(),
        st.integers(), st.floats(), st.lists(st.one_of(st.integers(), st.floats(), st.text(max_size=2)), max_size=3),
        st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
    )
)  # fmt: skip
def test_fuzzed_actions_step_or_fail_with_a_value_error(action):
    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=1, sensing="zero", **SMALL)
    env.reset(seed=0)
    try:
        env.step(action)
    except ValueError as err:
        assert "action" in str(err)
    env.step(np.zeros(1, np.int64))
