"""Every registered planner declares what it reads (``reads``, ``privileged``) and reads only that.

For each planner, each env it declares and a few sensing modes of that env, the planner runs a
dozen steps twice side by side: once on the env's observation and ``planner_info()`` wrapped in
recorders of the keys and observation fields it looks up, once on an observation whose undeclared
fields are NaN and an info holding only the declared keys. Both must act identically, and what
the first one looked up must be exactly what it declares.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import navrl
from navrl.core.composed import ObsField
from navrl.planners.reads import Reads
from navrl.planners.registry import PLANNERS, make_planner

SENSING_OF_ENV = {
    "navrl/RoughTerrain-v0": ("zero", "immediate", "local-ahead"),
    "navrl/Moose-v0": ("zero", "lidar"),
    "navrl/LidarNav-v0": ("lidar-100", "lidar-100-to-10"),
    "navrl/IndoorExplore-v0": ("O1", "O2-filtered"),
    "navrl/WaypointNav3D-v0": ("depth",),
    "navrl/WaypointExplore-v0": ("crop",),
}
"""Sensing modes each planner is run with in the env it declares: flat and Dict observations, several widths."""
STEPS = 12


class Recorder(dict[str, Any]):
    """A dict that remembers which of its keys were read (``[key]``, or ``get`` of a key it has)."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.read: set[str] = set()

    def __getitem__(self, key: str) -> Any:
        self.read.add(key)
        return super().__getitem__(key)

    def get(self, key: str, default: Any = None) -> Any:
        if key in self:
            self.read.add(key)
        return super().get(key, default)


def _planner_class(name: str) -> type:
    planner, _ = make_planner(name)
    return type(planner)


def _cases() -> list[tuple[str, str, str]]:
    cases = []
    for name in PLANNERS:
        for reads in _planner_class(name).reads:
            cases += [(name, reads.env_id, sensing) for sensing in SENSING_OF_ENV[reads.env_id]]
    return cases


def _poisoned(obs: Any, fields: dict[str, ObsField], keep: tuple[str, ...]) -> Any:
    """A copy of ``obs`` with every field not in ``keep`` set to NaN."""
    out = {k: v.astype(np.float32, copy=True) for k, v in obs.items()} if isinstance(obs, dict) else obs.copy()
    for name, where in fields.items():
        if name not in keep:
            part = out if where.key is None else out[where.key]
            part[..., where.columns] = np.nan
    return out


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_registered_planner_declares_reads_and_privileged(name):
    cls = _planner_class(name)
    assert isinstance(cls.privileged, bool)
    assert cls.reads and all(isinstance(r, Reads) for r in cls.reads)
    env_ids = [r.env_id for r in cls.reads]
    assert len(set(env_ids)) == len(env_ids), f"{name} declares an env twice"
    for r in cls.reads:
        assert r.env_id in gym.registry and r.env_id in SENSING_OF_ENV, r.env_id
        assert "observation_fields" not in r.info, "the layout is not knowledge: do not declare it"
        assert len(set(r.obs)) == len(r.obs) and len(set(r.info)) == len(r.info)
    # only A* (and seed 004's random walk, whose resampling asks the simulator whether a leg would
    # collide) sees the whole map (evaluation marks its rows "(full map)"); ego-graph reads the
    # terrain at its expanded nodes only, and says so
    assert cls.privileged == (name in ("a-star", "waypoint-a-star", "random-walk"))
    if name == "ego-graph":
        assert "heights" in cls.reads[0].info and "expanded nodes" in cls.reads[0].note


@pytest.mark.parametrize(("name", "env_id", "sensing"), _cases())
def test_planner_reads_exactly_what_it_declares(name, env_id, sensing):
    (reads,) = [r for r in _planner_class(name).reads if r.env_id == env_id]
    env = navrl.make_vec(env_id, num_envs=4, sensing=sensing)
    obs, _ = env.reset(seed=3)
    fields = env.observation_fields
    info = env.planner_info()
    assert set(reads.obs) <= set(fields), f"{name} declares fields {env_id} ({sensing}) lacks: {set(fields)}"
    assert set(reads.info) <= set(info), f"{name} declares info keys {env_id} lacks: {sorted(info)}"
    watched, blind = make_planner(name)[0], make_planner(name)[0]
    read_keys: set[str] = set()
    read_fields: set[str] = set()
    for _ in range(STEPS):
        info = env.planner_info()
        recorded_fields = Recorder(fields)
        recorded = Recorder({**info, "observation_fields": recorded_fields})
        actions = watched.act(obs, recorded)
        only_declared = {k: info[k] for k in reads.info} | {"observation_fields": fields}
        same = blind.act(_poisoned(obs, fields, reads.obs), only_declared)
        np.testing.assert_array_equal(same, actions, err_msg=f"{name} reads something it does not declare")
        read_keys |= recorded.read - {"observation_fields"}
        read_fields |= recorded_fields.read
        obs, *_ = env.step(actions)
    assert read_keys == set(reads.info), f"{name} in {env_id} ({sensing}): read {sorted(read_keys)}"
    assert read_fields == set(reads.obs), f"{name} in {env_id} ({sensing}): read fields {sorted(read_fields)}"


@pytest.mark.parametrize("name", ["potential-field", "greedy", "bearing-only"])
def test_planners_find_their_fields_by_name_wherever_the_env_puts_them(name):
    """The same values in other columns, with a layout that says so, give the same actions."""
    rng = np.random.default_rng(0)
    state = rng.uniform(-0.6, 0.6, size=(16, 3)).astype(np.float32)  # roll, pitch, angle to goal
    info = {"pose": np.zeros((16, 3)), "new_episode": np.ones(16, bool)}
    expected = make_planner(name)[0].act(state, info)
    moved = np.full((16, 7), np.nan, np.float32)
    moved[:, [5, 1, 3]] = state
    fields = {"roll": ObsField(None, slice(5, 6)), "pitch": ObsField(None, slice(1, 2)),
              "goal_bearing": ObsField(None, slice(3, 4)), "other": ObsField(None, slice(0, 1))}  # fmt: skip
    got = make_planner(name)[0].act(moved, {**info, "observation_fields": fields})
    np.testing.assert_array_equal(got, expected)
    keyed = {"state": np.zeros((16, 1), np.float32), "imu": moved}
    fields_in_dict = {k: ObsField("imu", v.columns) for k, v in fields.items()}
    got = make_planner(name)[0].act(keyed, {**info, "observation_fields": fields_in_dict})
    np.testing.assert_array_equal(got, expected)


def test_a_missing_field_is_named():
    info = {"pose": np.zeros((2, 3)), "new_episode": np.ones(2, bool), "observation_fields": {}}
    for name, who in (("potential-field", "PotentialField"), ("greedy", "Greedy"), ("bearing-only", "BearingOnly")):
        with pytest.raises(ValueError, match=rf"{who}\.act reads the observation field '(roll|goal_bearing)'"):
            make_planner(name)[0].act(np.zeros((2, 3), np.float32), info)


def test_docs_baselines_table_shows_the_declarations():
    """The baselines table of docs/guide/baselines.md has a row per registered planner naming everything it declares."""
    from pathlib import Path

    page = (Path(__file__).parents[1] / "docs" / "guide" / "baselines.md").read_text()
    table = page[page.index("| spec | planner | knows") :].split("\n\n", 1)[0].splitlines()[2:]
    for name in PLANNERS:
        rows = [row for row in table if f"`{name}`" in row.split("|")[1] or f"`{name}:" in row.split("|")[1]]
        assert len(rows) == 1, f"the baselines table (docs/guide/baselines.md) has no row for {name!r}"
        knows = rows[0].split("|")[3]
        cls = _planner_class(name)
        for reads in cls.reads:
            for what in (*reads.obs, *reads.info):
                assert f"`{what}`" in knows, f"the baselines table's row of {name!r} does not name {what!r}"
        assert ("**the whole map**" in knows) == cls.privileged, name
