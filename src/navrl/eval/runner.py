"""Run a policy on a batched env for a fixed number of episodes and record each one.

Every row runs the same number of episodes (``ceil(episodes / num_envs)``) and only those count,
so short episodes are not over-represented the way "the first K episodes to finish" would be.
Per episode: outcome, steps, return, straight-line start-goal distance, distance travelled, and
the policy's wall-clock time per decision and robot.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from navrl.core.batched_env import BatchedEnv


class Policy(Protocol):
    """What navrl runs: a planner or a trained agent, batched over robots."""

    name: str

    def act(self, obs: Any, info: Any = None) -> NDArray[Any]: ...


@dataclass(frozen=True)
class EpisodeRecord:
    row: int
    episode: int
    outcome: str
    success: bool
    steps: int
    episode_return: float
    planned_distance_m: float
    travelled_distance_m: float
    decision_time_s: float

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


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
    act_time = np.zeros(n)
    done_count = np.zeros(n, np.int64)
    records: list[EpisodeRecord] = []
    while (done_count < quota).any():
        t0 = time.perf_counter()
        actions = policy.act(obs, env.planner_info())
        act_time += (time.perf_counter() - t0) / n
        obs, _, terminated, truncated, info = env.step(actions)
        for i in np.flatnonzero(terminated | truncated):
            if done_count[i] < quota:
                final = info["final_info"]
                steps = int(final["episode_length"][i])
                record = EpisodeRecord(
                    row=int(i),
                    episode=int(done_count[i]),
                    outcome=str(final["outcome"][i]),
                    success=bool(final["is_success"][i]),
                    steps=steps,
                    episode_return=float(final["episode_return"][i]),
                    planned_distance_m=float(final.get("planned_distance_m", np.full(n, np.nan))[i]),
                    travelled_distance_m=float(final.get("travelled_distance_m", np.full(n, np.nan))[i]),
                    decision_time_s=float(act_time[i] / steps),
                )
                records.append(record)
                if on_episode is not None:
                    on_episode(record)
            done_count[i] += 1
            act_time[i] = 0.0
    records.sort(key=lambda r: (r.row, r.episode))
    return records


def summarize(records: list[EpisodeRecord]) -> dict[str, float]:
    """Rate [%] of every outcome and the mean of the other metrics."""
    if not records:
        raise ValueError("summarize() needs at least one episode record")
    outcomes = [r.outcome for r in records]
    out: dict[str, float] = {"episodes": float(len(records))}
    for name in ("success", "tip_over", "off_map", "timeout"):
        out[f"{name}_pct"] = 100.0 * outcomes.count(name) / len(records)
    for key in ("steps", "episode_return", "planned_distance_m", "travelled_distance_m", "decision_time_s"):
        out[f"mean_{key}"] = float(np.mean([getattr(r, key) for r in records]))
    return out
