"""Run a policy on a batched env for a fixed number of episodes and record each one.

Every row runs the same number of episodes (``ceil(episodes / num_envs)``) and only those count,
so short episodes are not over-represented the way "the first K episodes to finish" would be.
Each episode becomes an :class:`~navrl.eval.records.EpisodeRecord` (``case`` is the row,
``episode`` its count), the same record :func:`navrl.eval.evaluate` writes per test-set case.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from navrl.core.batched_env import BatchedEnv
from navrl.eval.records import EpisodeRecord, env_metric_names, make_record, step_seconds


class Policy(Protocol):
    """What navrl runs: a planner or a trained agent, batched over robots."""

    name: str

    def act(self, obs: Any, info: Any = None) -> NDArray[Any]: ...


def run_episodes(
    env: BatchedEnv,
    policy: Policy,
    episodes: int,
    *,
    seed: int = 0,
    on_episode: Callable[[EpisodeRecord], None] | None = None,
) -> list[EpisodeRecord]:
    """Run ``episodes`` episodes (rounded up to a multiple of ``env.num_envs``), records sorted by row."""
    if not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1; got {episodes!r}")
    n = env.num_envs
    quota = math.ceil(episodes / n)
    obs, _ = env.reset(seed=seed)
    name = getattr(policy, "name", type(policy).__name__)
    step_s = step_seconds(env.planner_info())
    metric_names = env_metric_names(env)
    act_time = np.zeros(n)
    done_count = np.zeros(n, np.int64)
    records: list[EpisodeRecord] = []
    while (done_count < quota).any():
        t0 = time.perf_counter()
        actions = policy.act(obs, env.planner_info())
        act_time += (time.perf_counter() - t0) / n
        obs, _, terminated, truncated, info = env.step(actions)
        for i in np.flatnonzero(terminated | truncated).tolist():
            if done_count[i] < quota:
                record = make_record(
                    info["final_info"],
                    i,
                    method=name,
                    case=i,
                    episode=int(done_count[i]),
                    step_s=step_s,
                    act_time_s=float(act_time[i]),
                    metric_names=metric_names,
                )
                records.append(record)
                if on_episode is not None:
                    on_episode(record)
            done_count[i] += 1
            act_time[i] = 0.0
    records.sort(key=lambda r: (r.case, r.episode))
    return records


TERRAIN_OUTCOMES = ("success", "tip_over", "off_map", "timeout")
"""The outcomes :func:`summarize` rates when it is not told the env's (the terrain envs')."""


def summarize(records: list[EpisodeRecord], outcomes: Sequence[str] | None = None) -> dict[str, float]:
    """Rate [%] of every outcome and the mean of the other metrics.

    ``outcomes``: the env's (:func:`~navrl.eval.records.env_outcomes`); without it, the terrain
    envs' outcomes. Any other outcome that occurred is rated too, so none goes missing.
    """
    if not records:
        raise ValueError("summarize() needs at least one episode record")
    seen = [r.outcome for r in records]
    names = list(dict.fromkeys([*(outcomes if outcomes is not None else TERRAIN_OUTCOMES), *seen]))
    out: dict[str, float] = {"episodes": float(len(records))}
    for name in names:
        out[f"{name}_pct"] = 100.0 * seen.count(name) / len(records)
    for key in ("steps", "episode_return", "planned_distance_m", "travelled_distance_m", "decision_time_s"):
        out[f"mean_{key}"] = float(np.mean([getattr(r, key) for r in records]))
    return out
