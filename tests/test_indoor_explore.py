"""navrl/IndoorExplore-v0 (issue 16, seed 001): spawns, reward terms, terminations, success, presets, test sets,
the seed 001 table and the image extractor. The conformance suite (tests/test_env_conformance.py) runs it too."""

from __future__ import annotations

import json
import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import navrl
from lockstep import assert_rows_are_singles
from navrl.core.single import SingleEnv
from navrl.envs.indoor_explore import PRESETS, SENSING, IndoorExploreConfig, IndoorExploreEnv, indoor_config
from navrl.eval.evaluate import evaluate
from navrl.eval.report import write_report
from navrl.eval.test_sets import DEFINITIONS, TestSet, generate_test_set, load_test_set, shipped_path
from navrl.mapping.occupancy2d import OBSTACLE, TRAVERSABLE, UNKNOWN
from navrl.worlds.floorplan_scenes import SCENE_NAMES, FloorPlanConfig, generate_floorplan, scene

A1_FORWARD, A1_TURN_LEFT = 0, 4
INDOOR_SETS = sorted(n for n in DEFINITIONS if n.startswith("indoor-explore"))
PROCEDURAL = {"procedural_worlds": 3, "procedural": {"seed": 17, "max_size_m": 16.0, "rooms": [2, 3]}}


def make(n: int = 1, **kwargs: Any) -> IndoorExploreEnv:
    return IndoorExploreEnv(n, **kwargs)


def spin_then_forward(env: IndoorExploreEnv, steps: int) -> list[dict[str, Any]]:
    """A scripted rollout of row 0: a full turn in place, then forward until the episode ends (or ``steps``)."""
    out = []
    for t in range(steps):
        known_prev = float(env.map.known(env)[0])
        _, reward, term, trunc, info = env.step(np.array([A1_TURN_LEFT if t < 26 else A1_FORWARD]))
        terms = {k: float(v[0]) for k, v in env.reward_terms.items()}
        known = float(info["final_info"]["known_m2"][0]) if term[0] or trunc[0] else float(env.map.known(env)[0])
        out.append({"known_prev": known_prev, "known": known, "reward": float(reward[0]), "terms": terms,
                    "returns": env.returns[0].copy(), "ended": bool(term[0] or trunc[0]), "info": info})  # fmt: skip
        if term[0] or trunc[0]:
            break
    return out


# ---------------------------------------------------------------------- spaces, presets, config
def test_spaces_have_no_flat_state_and_follow_the_observation_set() -> None:
    shapes = {
        "O1": {"depth": (1, 48, 64), "map": (4, 61, 61)},
        "O2-full": {"depth": (1, 48, 64), "semantics": (41, 48, 64), "map": (4, 61, 61)},
        "O2-filtered": {"depth": (1, 48, 64), "semantics": (4, 48, 64), "map": (4, 61, 61)},
        "S-full": {"semantics": (41, 48, 64), "map": (4, 61, 61)},
        "S-filtered": {"semantics": (4, 48, 64), "map": (4, 61, 61)},
    }
    assert set(shapes) == set(SENSING)
    for sensing, expected in shapes.items():
        env = make(2, sensing=sensing)
        space: Any = env.single_observation_space
        assert {k: s.shape for k, s in space.spaces.items()} == expected, sensing
        assert env.config.sensing == sensing
        obs, _ = env.reset(seed=0)
        assert set(obs) == set(expected) and all(space[k].contains(obs[k][0]) for k in obs)
    depth = make(1).single_observation_space["depth"]  # type: ignore[index]
    assert depth.dtype == np.float32 and depth.high.max() == 4.0
    assert make(1).single_observation_space["map"].dtype == np.uint8  # type: ignore[index]


def test_presets_set_the_seed_models_and_explicit_fields_win() -> None:
    expected = {
        "a1-o1": ("A1", "O1", 6),
        "a1-o2-full": ("A1", "O2-full", 6),
        "a2-o1": ("A2", "O1", 3),
        "a2-o1-rnn": ("A2", "O1", 3),
        "a2-o2-filtered": ("A2", "O2-filtered", 3),
        "small": ("A1", "S-full", 6),
    }
    assert set(expected) == set(PRESETS)
    for preset, (actions, sensing, n) in expected.items():
        env = make(1, preset=preset)
        assert (env.config.drone.actions, env.config.sensing, env.config.preset) == (actions, sensing, preset)
        assert env.single_action_space == gym.spaces.Discrete(n)
    rnn, plain = indoor_config("a2-o1-rnn"), indoor_config("a2-o1")
    assert rnn == IndoorExploreConfig(**{**plain.__dict__, "preset": "a2-o1-rnn"})  # the RNN is the agent's
    small = make(1, preset="small")
    assert small.config.world.scenes == ("room-4-columns",) and small.config.world.spawn_poses == 20
    assert small.config.map.crop_size == 41 and small.max_episode_steps == 840  # 210 s of 0.25 s
    assert small.config.step_penalty == 0.0  # eq. 4.2: no R_r in the small task
    assert indoor_config("a2-o1").world.spawn_poses == 64  # seed 001: 64 start poses per scene
    mine = indoor_config("small", map={"crop_size": 61}, max_time_s=100.0)  # explicit fields win
    assert mine.map.crop_size == 61 and mine.max_time_s == 100.0 and mine.world.scenes == ("room-4-columns",)
    assert indoor_config(sensing="O2-filtered", preset="a1-o1").sensing == "O2-filtered"
    assert make(1, preset="a2-o1", max_episode_steps=30).max_episode_steps == 30  # the tighter limit ends episodes


@pytest.mark.parametrize(
    ("fields", "pattern"),
    [
        ({"camera": {"height": 0}}, r"CameraConfig\.height must be an integer in \[1, 512\]; got 0"),
        ({"camera": {"width": 513}}, r"CameraConfig\.width must be an integer in \[1, 512\]; got 513"),
        ({"camera": {"hfov_deg": 171.0}}, r"CameraConfig\.hfov_deg must be in \[1, 170\]; got 171\.0"),
        ({"camera": {"hfov_deg": 0.0}}, r"CameraConfig\.hfov_deg must be in \[1, 170\]; got 0\.0"),
        ({"camera": {"max_range_m": 0.0}}, r"CameraConfig\.max_range_m must be in \(0, 100\]; got 0\.0"),
        ({"map": {"cell_m": 0.3}}, r"IndoorExploreConfig\.map\.cell_m must be a whole number of 0\.05 m render cells"),
        ({"map": {"cell_m": 2.4}}, r"OccupancyGrid2DConfig\.cell_m must be in \(0, 2\]; got 2\.4"),
        ({"map": {"crop_size": 60}}, r"OccupancyGrid2DConfig\.crop_size must be an odd integer in \[1, 201\]; got 60"),
        ({"map": {"crop_size": 203}}, r"OccupancyGrid2DConfig\.crop_size must be an odd integer"),
        ({"drone": {"flight_height_m": 3.0}}, r"IndoorExploreConfig\.drone\.flight_height_m must be in \(0, 3\)"),
        ({"map": {"height_tol_m": 1.5}}, r"IndoorExploreConfig\.map\.height_tol_m must be in \[0, 1\.5\); got 1\.5"),
        ({"world": {"scenes": ["A", "Z"]}}, r"IndoorWorldConfig\.scenes must be a tuple of scene names .*'Z'"),
        ({"semantics": "all"}, r"IndoorExploreConfig\.semantics must be one of 'full', 'filtered'; got 'all'"),
        ({"observations": "O3"}, r"IndoorExploreConfig\.observations must be one of 'O1', 'O2', 'S'; got 'O3'"),
        ({"drone": {"step_duration_s": 0.0}}, r"KinematicDroneConfig\.step_duration_s must be in \(0, 10\]; got 0\.0"),
        ({"area_reward": math.nan}, r"IndoorExploreConfig\.area_reward must be in \[0, inf\); got nan"),
        ({"collision_penalty": math.inf}, r"IndoorExploreConfig\.collision_penalty must be in \[0, inf\)"),
        ({"complete_reward": -1.0}, r"IndoorExploreConfig\.complete_reward must be in \[0, inf\); got -1\.0"),
        ({"complete_fraction": 1.2}, r"IndoorExploreConfig\.complete_fraction must be in \(0, 1\]; got 1\.2"),
        ({"max_time_s": 0.0}, r"IndoorExploreConfig\.max_time_s must be in \(0, 1e\+06\]; got 0\.0"),
        ({"world": {"spawn_poses": -1}}, r"IndoorWorldConfig\.spawn_poses must be an integer in \[0, 10000\]"),
        ({"world": {"scenes": [], "procedural_worlds": 0}}, r"IndoorWorldConfig serves no world"),
        ({"world": {"procedural": {"family": "caves"}}}, r"FloorPlanConfig\.family must be one of"),
        ({"preset": "a3-o1"}, r"IndoorExploreConfig\.preset must be one of 'a1-o1', .*; got 'a3-o1'"),
        ({"sensing": "O3"}, r"IndoorExploreEnv sensing must be one of 'O1', .*; got 'O3'"),
        ({"stop_when_no_frontier": "yes"}, r"IndoorExploreConfig\.stop_when_no_frontier must be a bool"),
        ({"wings": 2}, r"IndoorExploreConfig has no field 'wings'"),
    ],
)
def test_bad_input_raises_value_error_naming_the_field(fields: dict[str, Any], pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        make(1, **fields)


def test_an_action_outside_the_space_and_bad_reset_options_are_refused() -> None:
    env = make(2, preset="a2-o1")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action 3 of row 1 is outside the action space Discrete\(3\)"):
        env.step(np.array([0, 3]))
    with pytest.raises(ValueError, match=r"reset option 'goal': an exploration episode has no goal"):
        env.reset(options={"goal": (1.0, 1.0)})
    with pytest.raises(ValueError, match=r"reset option start=\[0\.2, 5\.0, 0\.0\] of row 0 collides"):
        env.reset(options={"world": 0, "start": [[0.2, 5.0, 0.0], [7.0, 5.6, 0.0]]})  # row 0 is in a wall
    with pytest.raises(ValueError, match=r"id 5 names no world"):
        env.reset(options={"world": 5})
    with pytest.raises(ValueError, match=r"sensing 'O1' contradicts \{'observations': 'O2'\}"):
        make(1, sensing="O1", observations="O2")


# ---------------------------------------------------------------------- spawns
def test_spawns_are_collision_free_in_the_ground_truth_region_and_cover_it() -> None:
    env = make(64, world={"scenes": ["A", "B", "C", "D"], **PROCEDURAL})
    hits: dict[int, list[Any]] = {}
    for seed in range(0, 192, 64):
        env.reset(seed=seed)
        x, y = env.pose[:, 0], env.pose[:, 1]
        assert env.worlds.free(env.world, x, y).all()  # type: ignore[attr-defined]
        for i in range(env.num_envs):
            truth = env.worlds.reachable(i)  # type: ignore[attr-defined]
            assert truth[int(y[i] // 0.4), int(x[i] // 0.4)], (seed, i)
            hits.setdefault(env.worlds.world_id(env, i), []).append(env.pose[i])
        np.testing.assert_array_equal(env.goal, env.pose[:, :2])  # no goal: the start's (x, y)
        assert np.all(np.abs(env.pose[:, 2]) <= math.pi)
    assert sorted(hits) == list(range(7))  # every scene and generated plan is drawn
    yaw = np.concatenate([np.asarray(v)[:, 2] for v in hits.values()])
    assert yaw.min() < -2.5 and yaw.max() > 2.5  # uniform heading
    a = np.asarray(hits[0])  # scene A: starts in the corridor and in all three rooms
    assert ((a[:, 1] > 4.8) & (a[:, 1] < 6.0)).any() and (a[:, 1] > 6.0).any() and (a[:, 1] < 4.8).any()


def test_fixed_start_poses_are_drawn_once_per_world_whatever_the_batch() -> None:
    env = make(40, world={"spawn_poses": 5})
    starts = set()
    for seed in range(0, 160, 40):  # rows are seeded seed + i: 160 distinct episodes
        env.reset(seed=seed)
        starts |= {(env.worlds.world_id(env, i), *np.round(env.pose[i], 9)) for i in range(40)}
    assert len({s for s in starts if s[0] == 0}) == 5 and len({s for s in starts if s[0] == 1}) == 5
    other = make(1, world={"spawn_poses": 5})
    for seed in range(12):
        other.reset(seed=seed)
        assert (other.worlds.world_id(other, 0), *np.round(other.pose[0], 9)) in starts
    assert other.worlds.free(other.world, other.pose[:, 0], other.pose[:, 1]).all()  # type: ignore[attr-defined]


def test_the_start_option_places_rows_exactly() -> None:
    env = make(2)
    start = np.array([[7.0, 5.6, 0.5], [6.0, 7.0, 7.0]])  # A's corridor; D's hall, yaw wrapped
    obs, _ = env.reset(seed=3, options={"world": [0, 1], "start": start})
    np.testing.assert_allclose(env.pose, [[7.0, 5.6, 0.5], [6.0, 7.0, 7.0 - 2 * math.pi]])
    assert [env.worlds.world_id(env, i) for i in range(2)] == [0, 1]
    assert (obs["map"][:, 3, 30, 30] == 1).all() and (env.map.known(env) > 0).all()  # the first view is mapped


def test_batch_row_i_is_a_single_env_seeded_s_plus_i_with_generated_plans_and_fixed_poses() -> None:
    kwargs = {"world": {**PROCEDURAL, "spawn_poses": 3}, "max_episode_steps": 25}
    batch, singles = make(3, **kwargs), [SingleEnv(make(1, **kwargs)) for _ in range(3)]
    actions = np.random.default_rng(1).integers(6, size=(60, 3))
    assert assert_rows_are_singles(batch, singles, actions, 9, final_keys=("outcome", "coverage")) >= 6


# ---------------------------------------------------------------------- rewards, terminations, success
def test_reward_terms_are_logged_and_equal_their_definitions() -> None:
    env = make(1, world={"scenes": ["D"]})
    env.reset(seed=0, options={"start": (6.0, 7.0, 0.0)})
    c, known_0 = env.config, float(env.map.known(env)[0])  # the first view is mapped at reset, unpaid
    rollout = spin_then_forward(env, 200)
    assert rollout[-1]["ended"], "the forward leg ends in a wall of D's hall"
    total = np.zeros(4)
    for step in rollout:
        terms, gained = step["terms"], (step["known"] - step["known_prev"]) / 0.16
        assert terms["area"] == pytest.approx(c.area_reward * gained, abs=1e-4)
        assert terms["step"] == pytest.approx(-c.step_penalty)
        assert terms["collision"] == (-c.collision_penalty if step["ended"] else 0.0)
        assert terms["complete"] == 0.0
        assert step["reward"] == pytest.approx(sum(terms.values()), abs=1e-4)
        if not step["ended"]:  # the episode's sums (a finished row's restart at its reset)
            total += [terms[k] for k in ("area", "complete", "collision", "step")]
            np.testing.assert_allclose(step["returns"], total, rtol=1e-5)
    assert sum(s["terms"]["area"] for s in rollout) > 100  # the turn and the flight mapped something
    final = rollout[-1]["info"]["final_info"]
    assert final["outcome"][0] == "collision" and final["return_collision"][0] == -c.collision_penalty
    assert final["return_step"][0] == pytest.approx(-c.step_penalty * len(rollout))
    assert final["return_area"][0] == pytest.approx((final["known_m2"][0] - known_0) / 0.16, abs=1e-3)  # A_T - A_0
    returns = sum(final[f"return_{k}"][0] for k in ("area", "complete", "collision", "step"))
    assert final["episode_return"][0] == pytest.approx(returns, abs=1e-3)


def test_coverage_rises_monotonically_and_a_collision_ends_the_episode() -> None:
    env = make(1)
    env.reset(seed=0, options={"world": 0, "start": (7.0, 5.6, math.pi / 2)})  # A's corridor, facing its wall
    coverage = [float(env.coverage[0])]
    for step in spin_then_forward(env, 60):
        if step["ended"]:
            break
        coverage.append(float(env.coverage[0]))
    assert len(coverage) >= 27 and np.all(np.diff(coverage) >= 0) and coverage[-1] > coverage[0]
    final = step["info"]["final_info"]
    assert final["outcome"][0] == "collision" and not final["is_success"][0]
    assert final["coverage"][0] >= coverage[-1]
    x, y = final["final_pose"][0, :2]
    assert not env.worlds.free(np.array([0]), np.array([x]), np.array([y]))[0]  # type: ignore[attr-defined]
    assert final["steps"][0] == 27  # the full turn, then the first step toward the wall 0.45 m ahead


def test_complete_fires_at_its_threshold_and_success_is_coverage_whatever_ended_it() -> None:
    start = {"world": 0, "start": (4.2, 4.2, 0.0)}  # room-4-columns, between the columns
    probe = make(1, preset="small", complete_fraction=1.0)
    probe.reset(seed=0, options=start)
    coverage = []
    for _ in range(26):  # a full turn in place
        probe.step(np.array([A1_TURN_LEFT]))
        coverage.append(float(probe.coverage[0]))
    assert coverage[-1] > 0.3 and np.all(np.diff(coverage) >= 0)
    k = int(np.argmax(np.asarray(coverage) > coverage[5]))  # the first step above coverage[5]
    threshold = coverage[k]
    env = make(1, preset="small", complete_fraction=threshold, success_coverage=min(1.0, threshold + 0.05))
    env.reset(seed=0, options=start)
    for t in range(26):  # noqa: B007 (t is read after the loop)
        _, _, term, _, info = env.step(np.array([A1_TURN_LEFT]))
        if term[0]:
            break
    assert t == k, "complete fires on the first step at the threshold, not before"
    final = info["final_info"]
    assert final["outcome"][0] == "complete" and final["coverage"][0] == pytest.approx(threshold)
    assert final["return_complete"][0] == env.config.complete_reward
    assert not final["is_success"][0]  # complete below success_coverage: no success
    crash = make(1, preset="small", success_coverage=0.2, complete_fraction=1.0)
    crash.reset(seed=0, options=start)
    for _ in range(26):
        crash.step(np.array([A1_TURN_LEFT]))
    for _ in range(40):
        _, _, term, _, info = crash.step(np.array([A1_FORWARD]))
        if term[0]:
            break
    final = info["final_info"]
    assert final["outcome"][0] == "collision" and final["coverage"][0] >= 0.2 and final["is_success"][0]


def test_the_time_limit_truncates_at_max_time_s() -> None:
    env = make(1, max_time_s=2.0)  # 8 steps of 0.25 s
    env.reset(seed=0, options={"world": 1, "start": (6.0, 7.0, 0.0)})
    for _ in range(8):
        _, _, term, trunc, info = env.step(np.array([A1_TURN_LEFT]))
    assert trunc[0] and not term[0] and info["final_info"]["steps"][0] == 8
    assert info["final_info"]["outcome"][0] == "timeout" and info["final_info"]["seconds"][0] == 2.0


def test_stop_when_no_frontier_ends_an_episode_on_a_closed_map() -> None:
    pytest.importorskip("navrl.mapping.frontiers")
    env = make(1, stop_when_no_frontier=True)
    assert "no_frontier" in env.outcomes
    env.reset(seed=0, options={"world": 1, "start": (6.0, 7.0, 0.0)})
    _, _, term, _, _ = env.step(np.array([A1_TURN_LEFT]))
    assert not term[0]  # the map has frontiers
    env.autoreset = False  # keep the ended episode's map
    env.map.grid[0] = OBSTACLE  # a map with no unknown cell left: nothing to explore
    env.map.grid[0, 15:20, 12:18] = TRAVERSABLE
    _, _, term, _, info = env.step(np.array([A1_TURN_LEFT]))
    assert term[0] and info["final_info"]["outcome"][0] == "no_frontier"
    assert (env.map.grid != UNKNOWN).all()


# ---------------------------------------------------------------------- info, render
def test_planner_info_metrics_and_render() -> None:
    env = make(2, world={"scenes": ["D", "A"]}, render_mode="rgb_array")
    env.reset(seed=0)
    info = env.planner_info()
    assert info["vehicle"] is env.config.drone and info["primitives"].shape == (6, 3)
    assert info["map_grid"] is env.map.grid and info["map_cell_m"] == 0.4
    assert env.metric_names[:6] == ("coverage", "known_m2", "steps", "seconds", "world_id", "scene")
    metrics = env.episode_metrics(np.array([0, 1]))
    names = [env.config.world.scenes[w] for w in metrics["world_id"]]
    assert [SCENE_NAMES[s] for s in metrics["scene"]] == names
    frame = env.render()
    assert frame is not None and frame.ndim == 3 and frame.dtype == np.uint8 and frame.std() > 0


# ---------------------------------------------------------------------- test sets, evaluation
@pytest.mark.parametrize("name", INDOOR_SETS)
def test_exploration_sets_regenerate_byte_for_byte_and_have_no_goals(name: str) -> None:
    assert generate_test_set(name).to_json() == shipped_path(name).read_text()
    ts = load_test_set(name)
    assert ts.env_id == "navrl/IndoorExplore-v0" and all(c.goal is None for c in ts.cases)
    assert "goal" not in ts.options() and '"goal"' not in shipped_path(name).read_text()
    scenes = tuple(ts.env_options["world"]["scenes"])
    env: Any = navrl.make_vec(ts.env_id, num_envs=len(ts.cases), **ts.env_options)
    env.reset(seed=0, options=ts.options())  # every start is free in its world
    assert [env.worlds.world_id(env, i) for i in range(len(ts.cases))] == [c.world for c in ts.cases]
    if name == "indoor-explore-268":
        assert scenes == ("A", "B", "C", "D") and ts.purpose == "test"
        assert [sum(c.world == w for c in ts.cases) for w in range(4)] == [67] * 4
    elif name == "indoor-explore-val":
        assert (
            scenes == ("A", "D")
            and ts.purpose == "validation"
            and "never in the unseen scenes B and C" in (ts.description)
        )
        assert {c.world for c in ts.cases} == set(range(10))
        seeds = {d.world_seed for n, d in DEFINITIONS.items() if n.startswith("indoor")}
        assert len(seeds) == 3 and 0 not in seeds  # training plans are world seed 0
    else:
        assert scenes == () and len(ts.worlds) == 100 and ts.purpose == "test"
        plan = generate_floorplan(FloorPlanConfig(**ts.env_options["world"]["procedural"]), 7)
        row = next(i for i, c in enumerate(ts.cases) if c.world == 7)
        ny, nx = plan.shape
        np.testing.assert_array_equal(env.worlds.plan(env, row).heights[:ny, :nx], plan.heights)


def test_a_case_without_a_goal_round_trips_and_a_mixed_set_is_refused(tmp_path: Any) -> None:
    ts = load_test_set("indoor-explore-268")
    path = tmp_path / "mine.json"
    path.write_text(ts.to_json())
    assert load_test_set(path) == ts
    data = json.loads(ts.to_json())
    data["cases"][0]["goal"] = None  # null reads as no goal too
    path.write_text(json.dumps(data))
    assert load_test_set(path).cases == ts.cases
    data["cases"][1]["goal"] = [1.0, 2.0]
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="some cases have a goal and others none"):
        load_test_set(path)
    with pytest.raises(ValueError, match="runs fixed scenes: it takes no world seed"):
        from navrl.eval.test_sets import draw_test_set

        draw_test_set("indoor-explore-268", world_seed=4)


class RandomActions:
    """Uniform primitives (knows the number of rows and of primitives only)."""

    name = "random"

    def __init__(self) -> None:
        self.rng = np.random.default_rng(0)

    def act(self, obs: Any, info: Any = None) -> Any:
        return self.rng.integers(len(info["primitives"]), size=len(info["pose"]))


def test_a_random_policy_eval_writes_the_seed_001_table(tmp_path: Any) -> None:
    full = load_test_set("indoor-explore-268")
    cases = tuple(c for w in range(4) for c in [c for c in full.cases if c.world == w][:3])
    ts = TestSet("ie-small", full.env_id, full.env_options, cases, seed=full.seed)
    ev = evaluate(RandomActions(), ts, max_episode_steps=60)
    assert len(ev.records) == 12 and {r.metrics["scene"] for r in ev.records} == {0, 2, 3, 5}  # A, B, C, D
    assert all(r.success == (r.metrics["coverage"] >= 0.8) for r in ev.records)
    write_report(tmp_path, [ev], test_set=ts, command="navrl eval --test-set indoor-explore-268 --policy random")
    table = (tmp_path / "summary_seed001.md").read_text()
    header = next(line for line in table.splitlines() if line.startswith("| scene"))
    for column in ("scene", "method", "cases", "area coverage (%)", "avg episode time (s)", "avg steps",
                   "collision rate (%)", "success rate (%)", "complete (%)", "timeout (%)"):  # fmt: skip
        assert f" {column} |" in header
    rows = json.loads((tmp_path / "results.json").read_text())["seed001"]
    ours = [r for r in rows if r["method"] == "random (O1)"]
    assert [r["scene"] for r in ours] == ["A (train)", "D (train)", "B (unseen)", "C (unseen)"]
    assert all(r["cases"] == 3 and len(r["success_ci95"]) == 2 for r in ours)
    paper = {(r["scene"], r["method"]): r for r in rows if r["method"].startswith("seed 001")}
    assert paper[("B (unseen)", "seed 001: O1+A2")]["success_pct"] == 0.0
    assert paper[("A (train)", "seed 001: O1+A1")]["steps"] == 1978.11
    assert paper[("A (train)", "seed 001: O1+A1")]["time_s"] == pytest.approx(1978.11 * 0.25)
    assert (tmp_path / "summary_seed003.md").exists()


# ---------------------------------------------------------------------- agents
def test_image_stack_extractor_and_the_ppo_preset(monkeypatch: Any) -> None:
    import torch as th

    import navrl.agents.train as train_module
    from navrl.agents.extractors import ImageStackExtractor, PatchEmbedding
    from navrl.agents.train import build_model, make_env, resolve_config

    for sensing, width in (("O1", 128), ("O2-full", 192), ("S-filtered", 128)):
        space: Any = make(1, sensing=sensing).single_observation_space
        ex = ImageStackExtractor(space)
        batch = {k: th.as_tensor(np.stack([s.sample() for _ in range(3)])).float() for k, s in space.spaces.items()}
        assert ex(batch).shape == (3, width) and ex.features_dim == width
    embed, conv = PatchEmbedding(3, 5, 4), th.nn.Conv2d(3, 5, 4, stride=4)  # the same function as the conv
    with th.no_grad():
        conv.weight.copy_(embed.linear.weight.reshape(5, 3, 4, 4))
        conv.bias.copy_(embed.linear.bias)  # type: ignore[union-attr]
        x = th.rand(2, 3, 13, 18)
        th.testing.assert_close(embed(x), conv(x), atol=1e-5, rtol=1e-5)
    with pytest.raises(ValueError, match=r"ImageStackExtractor\.patch names no entry of the observation: \['x'\]"):
        ImageStackExtractor(space, patch={"x": 2})
    monkeypatch.setitem(train_module.PRESET_FILES, "navrl/IndoorExplore-v0", "indoor_explore.yaml")
    config = resolve_config("navrl/IndoorExplore-v0", "ppo", "O1")
    h = config.hyperparams
    assert config.num_envs * h["n_steps"] == 3584 and h["policy_kwargs"]["net_arch"] == {
        "pi": [128, 64],
        "vf": [128, 64],
    }
    small = resolve_config("navrl/IndoorExplore-v0", "ppo", "O1", {"num_envs": 2, "hyperparams": {"n_steps": 8,
                           "batch_size": 16}})  # fmt: skip
    venv = make_env(small, 0)
    model = build_model(small, venv)
    actions, _ = model.predict(venv.reset(), deterministic=True)
    assert actions.shape == (2,)
    rnn = resolve_config("navrl/IndoorExplore-v0", "recurrent-ppo", "O1")
    assert rnn.env == {"preset": "a2-o1-rnn"} and rnn.hyperparams["policy_kwargs"]["lstm_hidden_size"] == 128
    assert scene("A").shape == (224, 296)  # the scenes these tests place starts in
