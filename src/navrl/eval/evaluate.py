"""The evaluation harness: any policy, on a test set's fixed cases, the same metrics for all.

:func:`evaluate` puts row i of one batch on case i of the test set, runs the policy until every
case has ended once, and writes one :class:`~navrl.eval.records.EpisodeRecord` per case: outcome
(one of the env's outcomes, or ``stuck``), planned distance (straight line start to goal),
distance travelled, steps, simulated time and average speed, the policy's planning time per
decision (wall clock of ``act``, divided by the robots it decided for), the return, and the
env's own ``metrics``. Finished rows stay where they ended and are ignored.

A timeout is reported as ``stuck`` when the robot stayed within ``stuck_radius_m`` of its final
position for the last ``stuck_window`` steps (seed 003's stuck detection: "minimal displacement
over a defined window"); the env itself does not end episodes for it.

With ``videos=N`` the first N cases are rendered every step (robot, trail, goal, what it senses) into
``video_dir/videos/<method>/case-<k>.mp4`` and ``.gif`` (:mod:`navrl.viz.video`; ``navrl eval --video N``).

A trained agent runs in the env it was trained in: its sensing and its scenario (LidarNav's seed
002 scenarios) are taken where the caller gives none, and ``AgentPolicy.check_env`` then refuses
an env that still differs (another scenario given explicitly, another sensing, vehicle, ...) and
warns where only the worlds or the rewards differ (see :mod:`navrl.agents.agent_file`).
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import navrl
from navrl.eval.records import (
    STUCK,
    EpisodeRecord,
    env_metric_names,
    env_outcomes,
    make_record,
    positions,
    step_seconds,
)
from navrl.eval.runner import Policy
from navrl.eval.test_sets import TestSet


@dataclass
class Evaluation:
    """The records of one method on one test set, and the trajectories asked for."""

    method: str
    sensing: str
    test_set: str
    records: list[EpisodeRecord]
    trajectories: dict[int, NDArray[np.float64]]
    """Case index -> (T, 2) positions, for the first ``trajectories`` cases."""
    privileged: bool = False
    """True for methods that see the whole map (A*): printed beside their results."""
    outcomes: tuple[str, ...] = ()
    """Every outcome an episode of this env can have (the env's, then ``stuck``): the table columns."""
    options: dict[str, Any] = field(default_factory=dict)
    """The env options of the run beyond the test set's (``scenario``, overrides)."""
    learned: bool = False
    """A trained agent (its rows carry a paired test against the matching baseline)."""
    agent: str = ""
    """The agent file's name (stem) of a trained agent."""
    algo: str = ""
    """The algorithm of a trained agent (``sac``, ``rainbow-lstm``, ...)."""

    @property
    def scenario(self) -> str:
        """The run's ``scenario`` option ('' without one)."""
        return str(self.options.get("scenario", ""))


ADOPTED = ("scenario", "preset", "frontier_field", "drone")
"""Env options an agent brings to its evaluation unless told otherwise: the named task variant it
was trained in (LidarNav's seed 002 scenarios, IndoorExplore's seed 001 presets), what it
observes beyond its sensing (IndoorExplore's frontier field) and the drone it was trained to fly
(the UAV envs' ``drone``: its actions, control rate and controller, e.g. UAVGoalNav's
``drone.controller.decimation``). Everything else
it was trained with is compared, not taken over (a test set defines its worlds; see :meth:`AgentPolicy.check_env`)."""


def env_options(
    test_set: TestSet,
    sensing: str | None,
    overrides: dict[str, Any] | None = None,
    trained: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The env options of a run: the test set's, overrides that do not contradict them, the sensing.

    ``trained``: the env options an agent was trained with; its :data:`ADOPTED` ones (the
    scenario) are taken where neither the test set nor ``overrides`` set them. ``sensing`` None
    leaves the env's (or the scenario's) own.
    """
    from navrl.agents.agent_file import flatten

    options = copy.deepcopy(test_set.env_options)
    fixed = flatten(options)
    for key, value in flatten(overrides or {}).items():
        clash = [k for k in fixed if _overlap(k, key) and (k != key or fixed[k] != value)]
        if clash:
            head = key.partition(".")[0]
            raise ValueError(
                f"test set {test_set.name!r} fixes {head}={options[head]!r}; it cannot be run with "
                f"{head}={(overrides or {})[head]!r}"
            )
        _set(options, key, value)
    for key in ADOPTED:
        if trained and key in trained and key not in options:
            options[key] = copy.deepcopy(trained[key])
    if sensing is not None:
        options["sensing"] = sensing
    return options


def _overlap(a: str, b: str) -> bool:
    """Whether dotted keys ``a`` and ``b`` name the same field or one lies inside the other."""
    return a == b or a.startswith(f"{b}.") or b.startswith(f"{a}.")


def _set(options: dict[str, Any], key: str, value: Any) -> None:
    *parents, leaf = key.split(".")
    node = options
    for p in parents:
        node = node.setdefault(p, {})
    node[leaf] = copy.deepcopy(value)


def _check_transfer(env: Any, env_id: str, transfer: tuple[str, ...]) -> None:
    """``ValueError`` naming each ``transfer`` field that is no field of ``env``'s config."""
    from navrl.agents.agent_file import env_config_of, flatten

    keys = flatten(env_config_of(env))
    unknown = [t for t in transfer if not any(_overlap(k, t) for k in keys)]
    if unknown:
        raise ValueError(f"transfer: {', '.join(map(repr, unknown))} is no field of {env_id}'s config")


def evaluate(
    policy: Policy,
    test_set: TestSet,
    *,
    sensing: str | None = None,
    env_id: str | None = None,
    overrides: dict[str, Any] | None = None,
    trajectories: int = 0,
    max_episode_steps: int | None = None,
    stuck_window: int = 200,
    stuck_radius_m: float = 1.0,
    on_case: Callable[[EpisodeRecord], None] | None = None,
    transfer: tuple[str, ...] = (),
    videos: int = 0,
    video_dir: str | Path | None = None,
) -> Evaluation:
    """Run ``policy`` once on every case of ``test_set`` (all cases in one batch).

    ``videos``: the first ``videos`` cases are rendered every step (``render()``: robot, trail, goal,
    what it senses) into ``video_dir/videos/<method>/case-<k>.mp4`` and ``.gif``
    (:func:`navrl.viz.video.video_stem`; needs the ``video`` extra).

    ``sensing``: the env's sensing (an agent's own when None; else the env's or scenario's).
    ``transfer``: env config fields (dotted) an agent is deliberately run with other values of than
    it was trained with (``overrides`` sets them), warned about instead of refused.
    """
    if stuck_window < 1 or stuck_radius_m <= 0:
        raise ValueError(f"stuck_window must be >= 1 and stuck_radius_m > 0; got {stuck_window}, {stuck_radius_m}")
    if env_id is not None and env_id != test_set.env_id:
        raise ValueError(f"test set {test_set.name!r} belongs to {test_set.env_id}, not to {env_id}")
    check = getattr(policy, "check_env", None)
    trained = getattr(policy, "env_options", None) if check is not None else None
    if sensing is None and check is not None:
        sensing = getattr(policy, "sensing", None)
    n = len(test_set.cases)
    if max_episode_steps is None:  # the env's registered time limit
        max_episode_steps = gym.spec(test_set.env_id).max_episode_steps
    options = env_options(test_set, sensing, overrides, trained)
    if not isinstance(videos, int) or videos < 0:
        raise ValueError(f"videos must be an integer >= 0; got {videos!r}")
    if videos and video_dir is None:
        raise ValueError("videos > 0 needs a video_dir to write them into")
    render = {"render_mode": "rgb_array"} if videos else {}
    env = navrl.make_vec(test_set.env_id, num_envs=n, max_episode_steps=max_episode_steps, **options, **render)
    if transfer:
        _check_transfer(env, test_set.env_id, transfer)
    if check is not None:
        from navrl.agents.agent_file import env_config_of, flatten

        fixed = flatten(test_set.env_options)
        config = env_config_of(env)
        check(test_set.env_id, env.single_observation_space, config, fixed=fixed, options=options, transfer=transfer)
    env.autoreset = False
    if videos:
        env.trail_rows = tuple(range(min(videos, n)))  # type: ignore[attr-defined]  # their paths are drawn
    outcomes = env_outcomes(env)
    metric_names = env_metric_names(env)
    obs, _ = env.reset(seed=test_set.seed, options=test_set.options())
    info = env.planner_info()
    step_s = step_seconds(info)
    active = np.ones(n, bool)
    act_time = np.zeros(n)
    start = positions(info)
    paths: dict[int, list[NDArray[np.float64]]] = {i: [start[i]] for i in range(min(trajectories, n))}
    records: list[EpisodeRecord | None] = [None] * n
    name = getattr(policy, "name", type(policy).__name__)
    recent = np.repeat(start[None], stuck_window, axis=0)
    recorder = _Recorder(env, min(videos, n), video_dir, name, options.get("scenario")) if videos else None
    t = 0
    while active.any():
        t0 = time.perf_counter()
        actions = policy.act(obs, env.planner_info())
        act_time[active] += (time.perf_counter() - t0) / active.sum()
        obs, _, terminated, truncated, step_info = env.step(actions)
        t += 1
        now = positions(env.planner_info())
        recent[t % stuck_window] = now
        for i in paths:
            if active[i]:
                paths[i].append(now[i])
        ended = (terminated | truncated) & active
        if recorder is not None:
            recorder.frame(active)
        if ended.any():
            final = step_info["final_info"]
            for i in np.flatnonzero(ended).tolist():
                steps = int(final["episode_length"][i])
                outcome = str(final["outcome"][i])
                if outcome == "timeout" and steps >= stuck_window:
                    spread = np.hypot(*(recent[:, i] - final["final_pose"][i, :2]).T).max()
                    outcome = STUCK if spread < stuck_radius_m else outcome
                record = make_record(
                    final,
                    i,
                    method=name,
                    case=i,
                    world=test_set.cases[i].world,
                    outcome=outcome,
                    step_s=step_s,
                    act_time_s=float(act_time[i]),
                    metric_names=metric_names,
                )
                records[i] = record
                if on_case is not None:
                    on_case(record)
            active &= ~ended
    if recorder is not None:
        recorder.close()
    meta = getattr(policy, "meta", None) if check is not None else None
    return Evaluation(
        method=name,
        sensing=str(getattr(getattr(env, "config", None), "sensing", sensing)),
        test_set=test_set.name,
        records=[r for r in records if r is not None],
        trajectories={i: np.asarray(p) for i, p in paths.items()},
        privileged=bool(getattr(policy, "privileged", False)),
        outcomes=(*outcomes, *((STUCK,) if STUCK not in outcomes else ())),
        options={k: v for k, v in options.items() if k not in test_set.env_options and k != "sensing"},
        learned=meta is not None,
        agent=getattr(getattr(policy, "path", None), "stem", "") if meta is not None else "",
        algo=str(meta.get("algo", "")) if meta is not None else "",
    )


class _Recorder:
    """The videos of the first ``k`` rows of an evaluation batch, one frame per step while a row runs."""

    def __init__(self, env: Any, k: int, folder: str | Path | None, method: str, scenario: Any) -> None:
        from navrl.viz.video import EpisodeVideo, video_stem

        self.env = env
        label = f"{method}-{scenario}" if scenario else method
        fps = float(env.metadata.get("render_fps", 15))
        self.videos = [EpisodeVideo(video_stem(Path(str(folder)), label, i), fps=fps) for i in range(k)]
        self.frame(np.ones(env.num_envs, bool))

    def frame(self, active: NDArray[np.bool_]) -> None:
        """A frame of every recorded row that ran this step (its last one shows where it ended)."""
        for i, video in enumerate(self.videos):
            if active[i]:
                self.env.render_row = i
                video.append(self.env.render())

    def close(self) -> None:
        for video in self.videos:
            video.close()
