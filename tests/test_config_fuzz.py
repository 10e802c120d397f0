"""Issue 23 configs: every ``gymnasium.make`` config either builds an env whose observations stay finite
and inside the space (checked with ``check_observations``) and whose rewards stay finite, or is refused
at construction with a one-line ``ValueError`` naming the field; numpy scalars are accepted.

One kind is found at the first reset, not at construction: terrain too rough for the start tilt (a
:class:`~navrl.core.composed.SpawnError`, a one-line ``ValueError`` naming the config and the field)."""

import os
import re
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import navrl
from navrl.core.composed import SpawnError
from navrl.core.config import available_memory_bytes, check_int, check_memory, check_range, format_bytes
from navrl.core.terms import step_limit
from navrl.envs.lidar_nav import LidarNavConfig
from navrl.envs.moose import MooseConfig
from navrl.envs.rough_terrain import RoughTerrainConfig
from navrl.worlds.pool import WorldPoolConfig

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
R, M, L = "navrl/RoughTerrain-v0", "navrl/Moose-v0", "navrl/LidarNav-v0"
SMALL: dict[str, dict[str, Any]] = {
    R: {"sensing": "immediate", "terrain": {"size_m": 40.0, "cell_m": 0.2}, "goal_distance_m": (5.0, 10.0)},
    M: {"sensing": "zero", "terrain": {"size_m": 40.0, "cell_m": 0.5}, "goal_distance_m": (5.0, 10.0)},
    L: {"sensing": "range-10"},
}


@pytest.mark.parametrize(
    ("env_id", "overrides", "pattern"),
    [
        ("navrl/IndoorExplore-v0", {"camera": {"hfov_deg": 5e-324}}, r"CameraConfig\.hfov_deg must be in \[1, 170\]"),
        ("navrl/UAVGoalNav-v0", {"drone": {"model": {"dt_s": 5e-324}}}, r"MultirotorConfig\.dt_s must be in \[0\.0001"),
        ("navrl/WaypointNav3D-v0", {"voxel_m": 5e-324}, r"WaypointNav3DConfig\.voxel_m must be in \[0\.01, 1\]"),
        ("navrl/UAVGoalNav-v0", {"drone": {"model": {"dt_s": True}}}, r"UAVGoalNavConfig\.drone\.model\.dt_s must be"),
    ],
)  # fmt: skip
def test_tiny_values_of_the_drone_envs_are_refused_naming_the_field(env_id, overrides, pattern):
    """Regression (found by probing every field of these envs): ZeroDivisionError, OverflowError."""
    with pytest.raises(ValueError, match=pattern):
        navrl.make_vec(env_id, num_envs=1, **overrides)


def test_a_tiny_step_keeps_the_step_limit():
    """Regression: a 5e-324 s drone step (IndoorExplore ``drone.step_duration_s``) was an OverflowError."""
    assert step_limit(100, 10.0, 0.5) == 20 and step_limit(100, 10.0, 5e-324) == 100 and step_limit(100, 0.1, 1.0) == 1


@pytest.mark.parametrize(
    ("env_id", "overrides", "pattern"),
    [
        (L, {"goal_xy": 5}, r"LidarNavConfig\.goal_xy must be a pair of numbers; got 5$"),
        (L, {"world": {"bounds_m": 5}}, r"LidarNavConfig\.world\.bounds_m must be a list of 4 numbers; got 5$"),
        (R, {"terrain": {1: 2, "a": 3}}, r"RoughTerrainConfig\.terrain has no field 'a', 1; allowed: kind"),
        (R, {"sensing": np.array(["zero", "zero"])}, r"RoughTerrainConfig\.sensing must be a string; got array"),
        (M, {"vehicle": {"step_duration_s": 1e-300}}, r"DiffDriveConfig\.step_duration_s must be in \[0\.001, 10\]"),
        (L, {"world": {"resolution_m": 1e-137}}, r"OccupancyWorldConfig\.resolution_m must give at most 20000 cells"),
        (R, {"terrain": {"cell_m": 5e-324}}, r"TerrainConfig\.cell_m must give between 2 and 20001 grid points"),
        (M, {"vehicle": {"step_duration_s": 5e-324}}, r"DiffDriveConfig\.step_duration_s must be in"),
        (L, {"world": {"resolution_m": 5e-324}}, r"OccupancyWorldConfig\.resolution_m must give at most"),
        (R, {"goal_tolerance_m": 10**400}, r"RoughTerrainConfig\.goal_tolerance_m must be a number; got 1000+\.\.\.$"),
        (R, {"rings": 10**400}, r"RoughTerrainConfig\.rings must be an integer in \[1, 1000\]"),
        (R, {"rings": True}, r"RoughTerrainConfig\.rings must be an integer; got True"),
        (R, {"goal_tolerance_m": True}, r"RoughTerrainConfig\.goal_tolerance_m must be a number; got True"),
        (M, {"vehicle": {"track_m": 5e-324}}, r"DiffDriveConfig\.track_m must be in \[0\.01, 20\]"),  # NaN after a step
        (R, {"terrain": {"hills": {"amplitude_m": (1.0, 1e39)}}}, r"GaussianHillsConfig\.amplitude_m must be a pair"),
        (R, {"terrain": {"perlin": {"amplitude_m": 1e39}}}, r"PerlinConfig\.amplitude_m must be in \[0, 1000\]"),
        (R, {"terrain": {"hills": {"sigma_m": (0.5, 1e6)}}}, r"TerrainConfig\.hills: .* gives about 1\.62e\+12 hills"),
        (R, {"start_max_tilt_deg": 5e-324}, r"RoughTerrainConfig\.start_max_tilt_deg must be in \[1, 60\]"),
        (L, {"world": {"bounds_m": (-1e6, -1e6, 1e6, 1e6)}}, r"OccupancyWorldConfig\.resolution_m must give at most"),
        (L, {"centre_padding_m": 60}, r"LidarNavConfig\.centre_padding_m=60 leaves no start: .* 38\.2 m from goal_xy"),
        (L, {"world": {"obstacles": 200, "obstacle_size_m": (30, 60)}}, r"OccupancyWorldConfig: no obstacle of"),
        (R, {"rings": 999}, r"RoughTerrainConfig\.rings=999 with ring_alpha=1\.2 .* worth about 1e79; at most 1e\+09"),
        (R, {"goal_reward": 1e300}, r"RoughTerrainConfig\.goal_reward must be in \[0, 1e\+09\]"),
    ],
)  # fmt: skip
def test_issue_23_configs_are_refused_in_one_line_naming_the_field(env_id, overrides, pattern):
    with pytest.raises(ValueError, match=pattern) as err:
        gym.make(env_id, **overrides)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    ("env_id", "overrides"),
    [
        (M, {"terrain": {"size_m": 15.0, "cell_m": 10.0}, "goal_distance_m": (2.5, 5.0), "edge_margin_m": 1.0}),
        (L, {"vehicle": {"linear_speed_mps": (0.5, 1.0)}}),  # v = 0 at reset was below the space's low
    ],
)
def test_issue_23_configs_that_are_accepted_observe_inside_their_space(env_id, overrides):
    """Regression: x = 18.56 with a space high of 15 (the map is rounded up to 20 m); v = 0 below 0.5."""
    env = navrl.make_vec(env_id, num_envs=8, **overrides)
    env.check_observations = True
    env.reset(seed=0)
    for _ in range(40):
        env.step(env.action_space.sample())


def test_numpy_scalars_are_accepted_where_python_numbers_are():
    env = gym.make(R, rings=np.int64(10), goal_tolerance_m=np.float32(1.0), ring_alpha=np.float64(1.1), **SMALL[R])
    config = env.unwrapped.batched.config  # type: ignore[attr-defined]
    assert config.rings == 10 and type(config.rings) is int and type(config.goal_tolerance_m) is float
    env = gym.make(L, goal_xy=np.array([1.0, 2.0]), world={"obstacles": np.int32(3)}, sensing=np.str_("range-10"))
    lidar = env.unwrapped.batched.config  # type: ignore[attr-defined]
    assert lidar.goal_xy == (1.0, 2.0) and lidar.world.obstacles == 3


def test_a_config_that_cannot_fit_in_memory_is_refused_before_allocating():
    with pytest.raises(ValueError, match=r"WorldPoolConfig\.size=1024 and TerrainConfig\.size_m=2000, cell_m=0\.1 "
                       r"\(20001 x 20001 points\) need about 4\.47 TiB for the pool's 3 x 1024 heightmaps; "
                       r"this machine has .* available"):  # fmt: skip
        gym.make(R, terrain={"size_m": 2000}, pool={"size": 1024})
    with pytest.raises(ValueError, match=r"num_envs=1099511627776 with \d[\d,]* bytes .* need about [\d.]+ TiB"):
        navrl.make_vec(R, num_envs=2**40, **SMALL[R])
    with pytest.raises(ValueError, match=r"num_envs=10000 and OccupancyWorldConfig.bounds_m=.*one occupancy grid"):
        navrl.make_vec(L, num_envs=10**4, world={"bounds_m": (-500.0, -500.0, 500.0, 500.0), "resolution_m": 0.1})
    available = available_memory_bytes()
    assert available is not None and available > 0
    check_memory("x=1", available / 2, "a test")  # fits: no error
    assert format_bytes(3 * 2**40) == "3 TiB" and format_bytes(512) == "512 bytes"


def test_check_range_refuses_bools_and_huge_integers_and_accepts_numpy_numbers():
    check_range("f", np.float32(0.5), 0.0, 1.0)
    check_range("f", np.int64(1), 0.0, 1.0)
    bad_values: list[Any] = [True, np.bool_(True), 10**400, float("nan"), "0.5", None]
    for bad in bad_values:
        with pytest.raises(ValueError, match=r"^f must be in \[0, 1\]; got "):
            check_range("f", bad, 0.0, 1.0)


def test_check_int_refuses_bools_floats_and_names_a_huge_integer_in_a_short_line():
    check_int("n", np.int64(3), 1, 10)
    for bad in (True, 3.0, 0, 11, "3"):
        with pytest.raises(ValueError, match=r"^n must be an integer in \[1, 10\]; got "):
            check_int("n", bad, 1, 10)
    with pytest.raises(ValueError, match=r"^WorldPoolConfig\.size must be an integer in \[1, 1024\]; got 1000+\.\.\.$"):
        WorldPoolConfig(size=10**400)


def test_observation_check_names_the_row_and_the_field():
    env = navrl.make_vec(R, num_envs=2, **SMALL[R])
    env.check_observations = True
    env.reset(seed=0)
    env.step(np.zeros(2, np.int64))
    space: Any = env.single_observation_space
    space.high[2] = -10.0  # the goal bearing is now always above its bound
    with pytest.raises(RuntimeError, match=r"RoughTerrainEnv at step 2: observation entry 2 of row 0 is .*outside"):
        env.step(np.zeros(2, np.int64))


FIELDS = {
    R: ["goal_tolerance_m", "rings", "ring_alpha", "ring_reward", "goal_reward", "max_tilt_deg", "edge_margin_m",
        "start_max_tilt_deg", "terrain.cell_m", "terrain.size_m", "terrain.hills.amplitude_m", "terrain.hills.sigma_m",
        "terrain.hills.density_per_km2", "terrain.kind", "vehicle.forward_step_m", "vehicle.turn_step_deg",
        "pool.size", "sensing", "goal_distance_m", "patch.size_m"],
    M: ["vehicle.track_m", "vehicle.step_duration_s", "vehicle.max_wheel_speed_mps", "vehicle.substeps",
        "goal_distance_m", "edge_margin_m", "stuck_window_s", "terrain.perlin.amplitude_m"],
    L: ["world.resolution_m", "goal_xy", "centre_padding_m", "edge_padding_m", "vehicle.linear_speed_mps",
        "world.bounds_m", "world.obstacles", "world.obstacle_size_m", "world.clear_radius_m", "goal_tolerance_m"],
}  # fmt: skip
_number = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(0.0, 100.0),
    st.floats(5e-324, 1e-300),
    st.integers(-(10**400), 10**400),
    st.integers(-5, 2000),
)


def _numpy_scalar(v: float) -> np.generic:
    if isinstance(v, float):
        with np.errstate(over="ignore"):  # 1e300 as float32: inf, a value to refuse
            return np.float32(v)
    return np.int64(max(min(v, 2**62), -(2**62)))


VALUES = st.one_of(
    _number,
    st.booleans(),
    st.none(),
    st.text(max_size=3),
    st.tuples(_number, _number),
    st.lists(st.floats(-100.0, 100.0), max_size=5),
    _number.map(_numpy_scalar),
)


def _nested(path: str, value: Any) -> dict[str, Any]:
    head, _, rest = path.partition(".")
    return {head: _nested(rest, value) if rest else value}


def _merge(base: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in new.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


CONFIGS = {R: RoughTerrainConfig(), M: MooseConfig(), L: LidarNavConfig()}


def _near_default(env_id: str, path: str) -> st.SearchStrategy[Any]:
    """The field's default scaled by 1/100 to 100: mostly in range, where accepted-but-broken configs hide."""
    default: Any = CONFIGS[env_id]
    for part in path.split("."):
        default = getattr(default, part)
    factor = st.floats(0.01, 100.0)
    if isinstance(default, bool) or isinstance(default, str):
        return st.just(default)
    if isinstance(default, int):
        return factor.map(lambda f: max(0, round(default * f)))
    if isinstance(default, float):
        return factor.map(lambda f: default * f)
    if isinstance(default, tuple):
        scaled = st.tuples(*[factor for _ in default])
        return scaled.map(lambda fs: tuple(sorted(d * f for d, f in zip(default, fs, strict=True))))
    return st.just(default)


@st.composite
def _overrides(draw: st.DrawFn) -> tuple[str, dict[str, Any]]:
    env_id = draw(st.sampled_from(sorted(FIELDS)))
    paths = draw(st.lists(st.sampled_from(FIELDS[env_id]), min_size=1, max_size=3, unique=True))
    overrides = SMALL[env_id]
    for path in paths:
        value = draw(st.one_of(VALUES, _near_default(env_id, path), _near_default(env_id, path)))
        overrides = _merge(overrides, _nested(path, value))
    return env_id, overrides


@settings(max_examples=1000 if LONG else 80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_overrides())
def test_fuzzed_configs_build_a_sound_env_or_are_refused_naming_the_field(drawn):
    env_id, overrides = drawn
    try:
        env = navrl.make_vec(env_id, num_envs=2, **overrides)
    except ValueError as err:
        message = str(err)
        assert "\n" not in message and re.search(r"\w+Config\b|num_envs", message), message
        return
    env.check_observations = True  # every observation finite and inside the space, rewards finite
    try:
        env.reset(seed=0)
    except SpawnError as err:  # terrain too rough for the start tilt: found by the spawn, at reset (see module doc)
        assert "\n" not in str(err) and re.match(r"\w+Config: no ", str(err)), str(err)
        return
    for _ in range(10):
        env.step(env.action_space.sample())


def test_a_terrain_too_rough_for_any_start_is_a_value_error_naming_the_config():
    """Regression: a RuntimeError at reset. What the terrain allows is known only once a world is drawn,
    so this check runs at the first reset (a trial world at construction would cost ~1.5 s per env)."""
    env = gym.make(R, start_max_tilt_deg=1.0, **SMALL[R])
    with pytest.raises(ValueError, match=r"^RoughTerrainConfig: no start/goal pair with tilt below "
                       r"start_max_tilt_deg=1\.0 found on world \d+; the terrain is too rough"):  # fmt: skip
        env.reset(seed=0)
