"""navrl/UAVGoalNav-v0 (issue 17, seed 001 Task 1): the scene, spaces, check_env, the per-row seed rule,
reward terms by hand, scripted flights onto the goal and into the obstacle, bad input, test sets, the PPO
preset. The conformance suite (tests/test_env_conformance.py) runs it too."""

from __future__ import annotations

import math
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import navrl
from lockstep import assert_rows_are_singles
from navrl.core.single import SingleEnv
from navrl.envs.uav_goal_nav import FILTERED_CHANNELS, SENSING, TERMS, UAVGoalNavEnv, goal_nav_config
from navrl.eval.test_sets import DEFINITIONS, generate_test_set, load_test_set, shipped_path
from navrl.worlds.floorplan import disc_free
from navrl.worlds.goal_scenes import OBSTACLE_CLASS, GoalSceneConfig, box_distance, segment_crosses_box

ENV_ID = "navrl/UAVGoalNav-v0"
UAV_SETS = ("uav-goal-nav-100", "uav-goal-nav-val")


def make(n: int = 1, **kwargs: Any) -> UAVGoalNavEnv:
    return UAVGoalNavEnv(n, **kwargs)


def fly_to(env: UAVGoalNavEnv, waypoints: list[tuple[float, float]], steps: int) -> list[dict[str, Any]]:
    """Row 0 follows ``waypoints`` with a proportional velocity command in its body frame (yaw held) until
    its episode ends; a waypoint counts as passed within 0.3 m (the last one is the goal itself)."""
    out, k = [], 0
    for _ in range(steps):
        x, y, yaw = env.pose[0]
        wx, wy = waypoints[k]
        if k < len(waypoints) - 1 and math.hypot(wx - x, wy - y) < 0.3:
            k += 1
            wx, wy = waypoints[k]
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = wx - x, wy - y
        action = np.clip(np.array([[c * dx + s * dy, -s * dx + c * dy, 0.0]]), -1.0, 1.0).astype(np.float32)
        _, reward, term, trunc, info = env.step(action)
        out.append({"reward": float(reward[0]), "terms": {t: float(v[0]) for t, v in env.reward_terms.items()},
                    "info": info, "ended": bool(term[0] or trunc[0])})  # fmt: skip
        if term[0] or trunc[0]:
            break
    return out


# ---------------------------------------------------------------------- scene
def test_the_paper_scene_is_the_seed_cube_in_a_sealed_hall() -> None:
    env = make(1, preset="paper", sensing="state")
    env.reset(seed=0)
    np.testing.assert_allclose(env.obstacle[0], [1.75, 1.75, 3.25, 3.25], atol=1e-9)
    np.testing.assert_allclose(env.pose[0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(env.goal[0], [5.0, 5.0])
    assert env.worlds.bounds_m == (-3.75, -3.75, 8.75, 8.75)
    stack = env.worlds.stack  # type: ignore[attr-defined]
    assert stack.heights.shape == (1, 125, 125) and stack.cell_m == 0.1  # one shared slot in the paper scene
    cube = stack.heights[0] > 0
    assert cube.sum() == 15 * 15 and np.all(stack.heights[0][cube] == np.float32(2.55))
    assert np.all(stack.labels[0][cube] == OBSTACLE_CLASS)
    iy, ix = np.nonzero(cube)  # cells (55..69) cover 1.75..3.25 m
    assert (ix.min(), ix.max(), iy.min(), iy.max()) == (55, 69, 55, 69)
    assert env.heading.blocked[0]  # the cube lies on the straight line from start to goal
    # a batch of 1,024 randomized rows holds one 125 x 125 slot per row: well under 1 GB
    big = make(1024, preset="randomized", sensing="state")
    w: Any = big.worlds
    assert w.stack.heights.shape == (1024, 125, 125)
    assert w.stack.heights.nbytes + w.stack.labels.nbytes + w.open_floor.nbytes < 100e6


def test_the_closed_form_collision_test_is_disc_free_on_the_render_grid() -> None:
    env = make(16, preset="randomized", sensing="state")
    env.reset(seed=4)
    w: Any = env.worlds
    rng = np.random.default_rng(0)
    x0, y0, x1, y1 = w.bounds_m
    slots = np.repeat(env.world, 400)
    x, y = rng.uniform(x0 - 0.5, x1 + 0.5, slots.size), rng.uniform(y0 - 0.5, y1 + 0.5, slots.size)
    boxes = w.boxes[slots]  # half the points near the obstacle, where it matters
    x[::2] = rng.uniform(boxes[::2, 0] - 0.6, boxes[::2, 2] + 0.6)
    y[::2] = rng.uniform(boxes[::2, 1] - 0.6, boxes[::2, 3] + 0.6)
    oracle = np.empty(slots.size, np.bool_)
    disc_free(*w.stack, slots, x, y, 0.3, 1.8, oracle)
    ours = w.free(slots, x, y)
    assert 0.1 < ours.mean() < 0.9
    np.testing.assert_array_equal(ours, oracle)


def test_randomized_obstacles_follow_their_world_ids() -> None:
    c = GoalSceneConfig(randomized=True, seed=3)
    a, b = c.obstacle(17), c.obstacle(17)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(c.obstacle(17), GoalSceneConfig(randomized=True, seed=4).obstacle(17))
    boxes = np.array([c.obstacle(k) for k in range(300)])
    side = boxes[:, 2] - boxes[:, 0]
    np.testing.assert_allclose(side, boxes[:, 3] - boxes[:, 1])
    assert side.min() >= 0.95 and side.max() <= 2.05  # 1-2 m, snapped to 0.1 m
    assert boxes[:, :2].min() >= -3.75 + 1.0 - 0.05 and boxes[:, 2:].max() <= 8.75 - 1.0 + 0.05


def test_randomized_episodes_keep_their_clearances_and_mostly_put_the_obstacle_between() -> None:
    env = make(500, preset="randomized", sensing="state")
    env.reset(seed=1)
    box = env.obstacle
    span = np.hypot(*(env.goal - env.pose[:, :2]).T)
    assert span.min() >= 4.0 - 1e-9 and span.max() <= 9.0 + 1e-9
    for x, y in (env.pose[:, :2].T, env.goal.T):
        assert box_distance(x, y, box).min() >= 0.8 - 1e-9
        assert min(x.min() + 3.75, 8.75 - x.max(), y.min() + 3.75, 8.75 - y.max()) >= 0.8 - 1e-9
    blocked = segment_crosses_box(env.pose[:, :2], env.goal, box)
    np.testing.assert_array_equal(blocked, env.heading.blocked)
    assert 0.72 <= blocked.mean() <= 0.9  # between_fraction 0.8 (plus unaimed goals that cross by chance)
    assert len({env.worlds.world_id(env, i) for i in range(500)}) == 500


# ---------------------------------------------------------------------- spaces, check_env, seed rule
@pytest.mark.parametrize("sensing", SENSING)
def test_spaces_follow_the_sensing_and_pass_check_env(sensing: str) -> None:
    env = gym.make(ENV_ID, sensing=sensing, render_mode="rgb_array")
    space: Any = env.observation_space
    state = space["state"] if isinstance(space, gym.spaces.Dict) else space
    assert state.shape == (7,) and state.dtype == np.float32
    expected = {"O1": {"state", "depth", "semantics"}, "O1-full": {"state", "depth", "semantics"},
                "O2": {"state", "depth"}, "state": None}[sensing]  # fmt: skip
    if expected is None:
        assert isinstance(space, gym.spaces.Box)
    else:
        assert set(space.spaces) == expected
        assert space["depth"] == gym.spaces.Box(0.0, 4.0, (1, 48, 64), np.float32)
        if "semantics" in expected:
            k = 4 if sensing == "O1" else 41
            assert space["semantics"] == gym.spaces.Box(0, 1, (k, 48, 64), np.uint8)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
    fields = env.unwrapped.batched.observation_fields  # type: ignore[attr-defined]
    assert [(f, fields[f].columns) for f in ("body_velocity", "goal_body", "heading_error")] == [
        ("body_velocity", slice(0, 3)), ("goal_body", slice(3, 6)), ("heading_error", slice(6, 7))]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)
        check_env(env.unwrapped, skip_render_check=False)
    frame: Any = env.unwrapped.render()
    assert frame.shape == (500, 500, 3) and frame.dtype == np.uint8 and frame.std() > 0
    rand = gym.make(ENV_ID, sensing=sensing, preset="randomized")
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)
        check_env(rand.unwrapped)


def test_batch_row_i_is_a_single_env_seeded_s_plus_i_on_randomized_layouts_with_the_camera() -> None:
    kwargs = {"preset": "randomized", "sensing": "O1", "max_episode_steps": 25}
    batch, singles = make(3, **kwargs), [SingleEnv(make(1, **kwargs)) for _ in range(3)]
    actions = np.random.default_rng(1).uniform(-1, 1, size=(70, 3, 3)).astype(np.float32)
    ended = assert_rows_are_singles(batch, singles, actions, 9, final_keys=("outcome", "world_id"))
    assert ended >= 6
    again = make(3, **kwargs)
    np.testing.assert_array_equal(again.reset(seed=9)[0]["depth"], make(3, **kwargs).reset(seed=9)[0]["depth"])


# ---------------------------------------------------------------------- rewards and terminations
def test_reward_terms_match_hand_computed_values_at_a_known_pose() -> None:
    env = make(1, preset="paper", sensing="state")
    env.reset(seed=0, options={"start": (0.0, 0.0, 0.0), "goal": (3.0, 4.0)})
    _, reward, term, _, _ = env.step(np.zeros((1, 3), np.float32))  # hover: the pose stays put
    np.testing.assert_allclose(env.pose[0], [0.0, 0.0, 0.0], atol=1e-9)
    terms = {k: float(v[0]) for k, v in env.reward_terms.items()}
    assert set(terms) == set(TERMS) and not term[0]
    # d = 5 m, heading error atan2(4, 3) = 0.92730 rad; tanh(25) = 1 - 4e-22, tanh(0.625) = 0.554600
    assert terms["close_to_goal"] == pytest.approx(-0.004, abs=1e-9)
    assert terms["far_to_goal"] == pytest.approx(-0.004 * 0.5545997, abs=1e-9)
    assert terms["heading"] == pytest.approx(-0.0005 * 0.9272952, abs=1e-9)
    assert terms["reached_goal"] == 0.0 and terms["collision"] == 0.0 and terms["progress"] == 0.0
    assert float(reward[0]) == pytest.approx(-0.0066820, abs=1e-6)
    obs: Any = env._observe()
    np.testing.assert_allclose(obs[0, 3:7], [3.0, 4.0, 0.0, 0.9272952], atol=1e-5)  # goal_body, heading_error
    # facing the goal, the heading term vanishes and the goal lies straight ahead
    env.reset(options={"start": (0.0, 0.0, math.atan2(4.0, 3.0)), "goal": (3.0, 4.0)})
    env.step(np.zeros((1, 3), np.float32))
    assert abs(float(env.reward_terms["heading"][0])) < 1e-9
    again: Any = env._observe()
    np.testing.assert_allclose(again[0, 3:7], [5.0, 0.0, 0.0, 0.0], atol=1e-5)


def test_the_progress_shaping_pays_the_metres_come_closer() -> None:
    env = make(1, preset="paper", sensing="state", progress_reward=2.0)
    env.reset(seed=0, options={"start": (0.0, 0.0, 0.0), "goal": (5.0, 0.0)})
    total, approach = 0.0, 0.0
    for _ in range(40):
        d0 = float(env.distance[0])
        env.step(np.array([[1.0, 0.0, 0.0]], np.float32))
        total += float(env.reward_terms["progress"][0])
        approach += d0 - float(env.distance[0])
    assert approach > 0.3  # the drone flew towards the goal
    assert total == pytest.approx(2.0 * approach, rel=1e-6)
    assert make(1, preset="paper", sensing="state").config.progress_reward == 0.0  # off by default: eq. 4.1 only


def test_a_scripted_flight_around_the_cube_reaches_the_goal() -> None:
    env = make(1, preset="paper", sensing="O1")
    env.reset(seed=0)
    rollout = fly_to(env, [(0.0, 5.0), (5.0, 5.0)], 1000)
    final = rollout[-1]["info"]["final_info"]
    assert final["outcome"][0] == "success" and final["is_success"][0]
    assert rollout[-1]["terms"]["reached_goal"] == 10.0 and rollout[-1]["terms"]["collision"] == 0.0
    assert math.hypot(*(final["final_pose"][0, :2] - (5.0, 5.0))) <= 0.25
    assert 250 < len(rollout) < 1000 and final["seconds"][0] == pytest.approx(0.016 * len(rollout))
    assert final["blocked"][0] and final["world_id"][0] == 0
    assert all(s["terms"]["reached_goal"] == 0.0 for s in rollout[:-1])
    returns = {t: final[f"return_{t}"][0] for t in TERMS}
    for t in TERMS:
        assert returns[t] == pytest.approx(sum(s["terms"][t] for s in rollout), abs=1e-4)
    assert final["episode_return"][0] == pytest.approx(sum(returns.values()), abs=1e-3)
    assert 10.0 - 9.6 < final["episode_return"][0] < 10.0  # the dense cost of a flight stays below 9.6


def test_flying_into_the_cube_is_a_collision() -> None:
    env = make(1, preset="paper", sensing="O2")
    obs, _ = env.reset(seed=0, options={"start": (0.0, 0.0, math.pi / 4)})
    centre = obs["depth"][0, 0, 22:26, 30:34]  # the cube's corner 2.475 m ahead along the optical axis
    assert 2.35 < centre.min() and centre.max() < 2.55
    out = []
    for _ in range(400):
        _, reward, term, trunc, info = env.step(np.array([[1.0, 0.0, 0.0]], np.float32))
        out.append(float(reward[0]))
        if term[0] or trunc[0]:
            break
    final = info["final_info"]
    assert final["outcome"][0] == "collision" and not final["is_success"][0]
    assert float(env.reward_terms["collision"][0]) == -10.0
    x, y = final["final_pose"][0, :2]
    assert 0.28 < float(box_distance(x, y, np.array([1.75, 1.75, 3.25, 3.25]))) < 0.3
    assert len(out) < 200


def test_the_camera_labels_the_obstacle_in_the_filtered_and_full_semantics() -> None:
    for sensing, channel in (("O1", FILTERED_CHANNELS.index(OBSTACLE_CLASS)), ("O1-full", OBSTACLE_CLASS)):
        env = make(1, preset="paper", sensing=sensing)
        obs, _ = env.reset(seed=0, options={"start": (0.0, 0.0, math.pi / 4)})
        sem = obs["semantics"][0]
        assert sem[channel, 24, 32] == 1 and sem[:, 24, 32].sum() == 1
        assert sem.sum(axis=0).max() == 1  # one-hot


def test_the_time_limit_is_16_seconds() -> None:
    env = make(1, preset="paper", sensing="state")
    env.reset(seed=0)
    assert env.max_episode_steps == 1000
    for t in range(1000):
        _, _, term, trunc, info = env.step(np.zeros((1, 3), np.float32))
        assert not term[0] and trunc[0] == (t == 999)
    assert info["final_info"]["outcome"][0] == "timeout" and info["final_info"]["seconds"][0] == pytest.approx(16.0)
    assert abs(env.height[0] - 1.8) < 0.01


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("fields", "pattern"),
    [
        ({"world": {"obstacle_xy": (20.0, 20.0)}}, r"GoalSceneConfig\.obstacle_xy must keep the 1\.5 m box inside"),
        ({"world": {"obstacle_xy": (8.5, 2.5)}}, r"GoalSceneConfig\.obstacle_xy must keep"),
        ({"goal": (50.0, 0.0)}, r"UAVGoalNavConfig\.goal must lie on the map \[-3\.45, 8\.45\]"),
        ({"goal": (2.5, 3.4)}, r"UAVGoalNavConfig\.goal \(2\.5, 3\.4\) is within the drone's radius"),
        ({"start": (0.0, math.nan, 0.0)}, r"UAVGoalNavConfig\.start must be 3 finite numbers"),
        ({"drone": {"actions": "A1"}}, r"UAVGoalNavConfig\.drone\.actions must be 'continuous'"),
        ({"world": {"hall_size_m": 12.55}}, r"GoalSceneConfig\.hall_size_m must be a whole number of cells"),
        ({"world": {"cell_m": 0.0}}, r"GoalSceneConfig\.cell_m must be in \[0\.02, 0\.5\]; got 0\.0"),
        ({"world": {"obstacle_side_range_m": (0.0, 2.0)}}, r"obstacle_side_range_m must start above 0"),
        ({"world": {"world_count": 0}}, r"GoalSceneConfig\.world_count must be an integer"),
        ({"goal_tolerance_m": -1.0}, r"UAVGoalNavConfig\.goal_tolerance_m must be in \(0, 2\]; got -1\.0"),
        ({"between_fraction": 1.5}, r"UAVGoalNavConfig\.between_fraction must be in \[0, 1\]"),
        ({"heading_weight": -1.0}, r"UAVGoalNavConfig\.heading_weight must be in \[0, inf\)"),
        ({"max_time_s": 0.0}, r"UAVGoalNavConfig\.max_time_s must be in \(0"),
        ({"observations": "O3"}, r"UAVGoalNavConfig\.observations must be one of"),
        ({"preset": "nope"}, r"UAVGoalNavConfig\.preset must be one of 'paper', 'randomized'"),
        ({"sensing": "O3"}, r"UAVGoalNavEnv sensing must be one of"),
    ],
)
def test_bad_config_raises_value_error_naming_the_field(fields: dict[str, Any], pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        make(1, **fields)


def test_bad_actions_and_reset_options_are_refused_naming_them() -> None:
    env = make(2, preset="paper", sensing="state")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action \[nan, 0\.0, 0\.0\] of row 1 is outside the action space"):
        env.step(np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]], np.float32))
    with pytest.raises(ValueError, match=r"action \[2\.0, 0\.0, 0\.0\] of row 0"):
        env.step(np.array([[2.0, 0.0, 0.0], [0.0, 0.0, 0.0]], np.float32))
    with pytest.raises(ValueError, match=r"actions must have shape \(2, 3\)"):
        env.step(np.zeros(3, np.float32))
    bad: list[tuple[dict[str, Any], str]] = [
        ({"goal": (50.0, 0.0)}, r"reset option goal=\[50\.0, 0\.0\] of row 0 is not on the map"),
        ({"goal": [(5.0, 5.0), (2.5, 3.3)]}, r"reset option goal=\[2\.5, 3\.3\] of row 1 is within the drone's radius"),
        ({"start": (2.0, 2.0, 0.0)}, r"reset option start=\[2\.0, 2\.0, 0\.0\] of row 0 collides"),
        ({"start": (0.0, math.inf, 0.0)}, r"reset option 'start' must be finite"),
        ({"world": 1}, r"reset option 'world': id 1 of row 0 names no world; GoalSceneWorlds serves ids 0\.\.0"),
    ]
    for options, pattern in bad:
        with pytest.raises(ValueError, match=pattern):
            env.reset(options=options)
    rand = make(1, preset="randomized", sensing="state")
    with pytest.raises(ValueError, match=r"id 1000000 of row 0 names no world; GoalSceneWorlds serves ids 0\.\.999999"):
        rand.reset(seed=0, options={"world": 1_000_000})


def test_reset_options_place_rows_exactly_and_a_fixed_end_is_kept() -> None:
    env = make(2, preset="randomized", sensing="state")
    env.reset(seed=2, options={"world": [5, 5], "start": [(0.0, 0.0, 7.0), (1.0, -1.0, 0.0)]})
    np.testing.assert_allclose(env.pose, [[0.0, 0.0, 7.0 - 2 * math.pi], [1.0, -1.0, 0.0]])
    span = np.hypot(*(env.goal - env.pose[:, :2]).T)
    assert (span >= 4.0).all() and (span <= 9.0).all()
    np.testing.assert_array_equal(env.obstacle[0], env.obstacle[1])
    env.reset(options={"world": 5, "goal": (6.0, 6.0)})
    np.testing.assert_allclose(env.goal, [[6.0, 6.0], [6.0, 6.0]])


# ---------------------------------------------------------------------- test sets and the PPO preset
@pytest.mark.parametrize("name", UAV_SETS)
def test_the_test_sets_regenerate_byte_for_byte_and_replay_in_the_env(name: str) -> None:
    assert generate_test_set(name).to_json() == shipped_path(name).read_text()
    ts, d = load_test_set(name), DEFINITIONS[name]
    assert ts.purpose == ("test" if name.endswith("100") else "validation") and ts.env_id == ENV_ID
    assert len(ts.cases) == d.worlds == len(ts.worlds)
    env: Any = navrl.make_vec(ENV_ID, num_envs=len(ts.cases), sensing="state", **ts.env_options)
    env.reset(seed=0, options=ts.options())
    np.testing.assert_allclose(env.pose, [c.start for c in ts.cases], atol=1e-9)
    np.testing.assert_allclose(env.goal, np.array([c.goal for c in ts.cases], np.float64), atol=1e-9)
    assert not env.worlds.collides(env, env.pose[:, 0], env.pose[:, 1]).any()
    assert 0.6 <= env.heading.blocked.mean() <= 0.95
    assert [env.worlds.world_id(env, i) for i in range(len(ts.cases))] == [c.world for c in ts.cases]


def test_the_paper_set_is_the_seed_s_one_scene_and_regenerates() -> None:
    assert generate_test_set("uav-goal-nav-paper").to_json() == shipped_path("uav-goal-nav-paper").read_text()
    ts = load_test_set("uav-goal-nav-paper")
    assert ts.purpose == "test" and ts.env_options == {"preset": "paper"}
    ((case),) = ts.cases
    assert (case.world, case.start, case.goal) == (0, (0.0, 0.0, 0.0), (5.0, 5.0))


def test_the_sets_draw_unseen_obstacles() -> None:
    seeds = {name: DEFINITIONS[name].world_seed for name in UAV_SETS}
    assert len(set(seeds.values())) == 2 and 0 not in seeds.values()  # training draws world seed 0
    assert goal_nav_config("randomized").world.seed == 0


def test_the_ppo_preset_builds_a_gaussian_policy_on_the_image_stack(monkeypatch: Any) -> None:
    import navrl.agents.train as train_module
    from navrl.agents.extractors import ImageStackExtractor
    from navrl.agents.train import build_model, make_env, resolve_config

    monkeypatch.setitem(train_module.PRESET_FILES, ENV_ID, "uav_goal_nav.yaml")
    config = resolve_config(ENV_ID, "ppo", "O1")
    h = config.hyperparams
    assert config.env == {"preset": "randomized"}
    assert h["policy_kwargs"]["net_arch"] == {"pi": [128, 64], "vf": [128, 64]}
    assert config.num_envs * h["n_steps"] == 8192
    small = resolve_config(ENV_ID, "ppo", "O1", {"num_envs": 2, "hyperparams": {"n_steps": 8, "batch_size": 16}})
    model = build_model(small, make_env(small, 0))
    assert isinstance(model.policy.features_extractor, ImageStackExtractor)
    actions, _ = model.predict(make_env(small, 1).reset(), deterministic=True)
    assert actions.shape == (2, 3)
    flat = resolve_config(ENV_ID, "ppo", "state", {"num_envs": 2, "hyperparams": {"n_steps": 8, "batch_size": 16}})
    assert flat.hyperparams["policy_kwargs"]["features_extractor_class"] == "FlattenExtractor"
    assert build_model(flat, make_env(flat, 0)).predict(make_env(flat, 1).reset())[0].shape == (2, 3)


def test_an_agent_trained_at_another_control_rate_is_evaluated_at_it(tmp_path: Any) -> None:
    """``drone`` is adopted from the agent (like its preset): a run at decimation 16 is evaluated at 16 on a
    test set that does not name it (its episodes then last at most 16 s / 0.064 s = 250 steps)."""
    import dataclasses

    from navrl.agents.agent_file import AgentPolicy
    from navrl.cli import main
    from navrl.eval.evaluate import evaluate

    out = tmp_path / "run"
    args = ["train", "--env", ENV_ID, "--algo", "ppo", "--sensing", "state", "--timesteps", "64", "--no-progress",
            "--set", "num_envs=4", "--set", "hyperparams.n_steps=16", "--set", "hyperparams.batch_size=32",
            "--set", "eval_test_set=''", "--set", "env.drone.controller.decimation=16", "--out", str(out)]  # fmt: skip
    assert main(args) == 0
    test_set = load_test_set("uav-goal-nav-val")
    small = dataclasses.replace(test_set, cases=test_set.cases[:3])
    result = evaluate(AgentPolicy(out / "final_model.zip"), small)
    assert len(result.records) == 3 and all(r.steps <= 250 for r in result.records)
    assert any(r.steps > 0 for r in result.records)
