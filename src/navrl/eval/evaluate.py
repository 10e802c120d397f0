"""The evaluation harness: any policy, on a test set's fixed cases, the same metrics for all.

:func:`evaluate` puts row i of one batch on case i of the test set, runs the policy until every
case has ended once, and records per case: outcome (success / tip-over / off the map /
timeout), planned distance (straight line start to goal), distance travelled, steps, simulated
time and average speed, and the policy's planning time per decision (wall clock of ``act``,
divided by the robots it decided for). Finished rows stay where they ended and are ignored.

A timeout is reported as ``stuck`` when the robot stayed within ``stuck_radius_m`` of its final
position for the last ``stuck_window`` steps (seed 003's stuck detection: "minimal displacement
over a defined window"); the env itself does not end episodes for it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import navrl
from navrl.eval.runner import Policy
from navrl.eval.test_sets import TestSet


@dataclass(frozen=True)
class CaseRecord:
    method: str
    case: int
    world: int
    outcome: str
    success: bool
    steps: int
    time_s: float
    planned_distance_m: float
    travelled_distance_m: float
    average_speed_mps: float
    decision_time_s: float
    episode_return: float

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Evaluation:
    """The records of one method on one test set, and the trajectories asked for."""

    method: str
    sensing: str
    test_set: str
    records: list[CaseRecord]
    trajectories: dict[int, NDArray[np.float64]]
    """Case index -> (T, 2) positions, for the first ``trajectories`` cases."""
    privileged: bool = False
    """True for methods that see the whole map (A*): printed beside their results."""


def env_options(test_set: TestSet, sensing: str, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """The env options of a run: the test set's, the sensing, and overrides that do not contradict them."""
    options = dict(test_set.env_options)
    for key, value in (overrides or {}).items():
        if key in options and options[key] != value:
            raise ValueError(
                f"test set {test_set.name!r} fixes {key}={options[key]!r}; it cannot be run with {key}={value!r}"
            )
        options[key] = value
    options["sensing"] = sensing
    return options


def evaluate(
    policy: Policy,
    test_set: TestSet,
    *,
    sensing: str,
    env_id: str | None = None,
    overrides: dict[str, Any] | None = None,
    trajectories: int = 0,
    max_episode_steps: int | None = None,
    stuck_window: int = 200,
    stuck_radius_m: float = 1.0,
    on_case: Callable[[CaseRecord], None] | None = None,
) -> Evaluation:
    """Run ``policy`` once on every case of ``test_set`` (all cases in one batch)."""
    if stuck_window < 1 or stuck_radius_m <= 0:
        raise ValueError(f"stuck_window must be >= 1 and stuck_radius_m > 0; got {stuck_window}, {stuck_radius_m}")
    if env_id is not None and env_id != test_set.env_id:
        raise ValueError(f"test set {test_set.name!r} belongs to {test_set.env_id}, not to {env_id}")
    n = len(test_set.cases)
    if max_episode_steps is None:  # the env's registered time limit
        max_episode_steps = gym.spec(test_set.env_id).max_episode_steps
    env = navrl.make_vec(
        test_set.env_id, num_envs=n, max_episode_steps=max_episode_steps, **env_options(test_set, sensing, overrides)
    )
    env.autoreset = False
    obs, _ = env.reset(seed=test_set.seed, options=test_set.options())
    step_s = env.config.vehicle.step_duration_s  # type: ignore[attr-defined]
    active = np.ones(n, bool)
    act_time = np.zeros(n)
    paths: dict[int, list[NDArray[np.float64]]] = {i: [env.pose[i, :2].copy()] for i in range(min(trajectories, n))}  # type: ignore[attr-defined]
    records: list[CaseRecord | None] = [None] * n
    name = getattr(policy, "name", type(policy).__name__)
    recent = np.repeat(env.pose[None, :, :2], stuck_window, axis=0)  # type: ignore[attr-defined]
    t = 0
    while active.any():
        t0 = time.perf_counter()
        actions = policy.act(obs, env.planner_info())
        act_time[active] += (time.perf_counter() - t0) / active.sum()
        obs, _, terminated, truncated, info = env.step(actions)
        t += 1
        recent[t % stuck_window] = env.pose[:, :2]  # type: ignore[attr-defined]
        for i in paths:
            if active[i]:
                paths[i].append(env.pose[i, :2].copy())  # type: ignore[attr-defined]
        ended = (terminated | truncated) & active
        if ended.any():
            final = info["final_info"]
            for i in np.flatnonzero(ended).tolist():
                steps = int(final["episode_length"][i])
                travelled = float(final["travelled_distance_m"][i])
                outcome = str(final["outcome"][i])
                if outcome == "timeout" and steps >= stuck_window:
                    spread = np.hypot(*(recent[:, i] - final["final_pose"][i, :2]).T).max()
                    outcome = "stuck" if spread < stuck_radius_m else outcome
                record = CaseRecord(
                    method=name,
                    case=int(i),
                    world=test_set.cases[i].world,
                    outcome=outcome,
                    success=bool(final["is_success"][i]),
                    steps=steps,
                    time_s=steps * step_s,
                    planned_distance_m=float(final["planned_distance_m"][i]),
                    travelled_distance_m=travelled,
                    average_speed_mps=travelled / (steps * step_s),
                    decision_time_s=float(act_time[i] / steps),
                    episode_return=float(final["episode_return"][i]),
                )
                records[i] = record
                if on_case is not None:
                    on_case(record)
            active &= ~ended
    return Evaluation(
        method=name,
        sensing=sensing,
        test_set=test_set.name,
        records=[r for r in records if r is not None],
        trajectories={i: np.asarray(p) for i, p in paths.items()},
        privileged=bool(getattr(policy, "privileged", False)),
    )
