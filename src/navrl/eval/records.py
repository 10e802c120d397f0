"""The one record of an evaluated episode, and what evaluation reads from an env to fill it.

:class:`EpisodeRecord` is what both runners write (:func:`navrl.eval.evaluate` per test-set case,
:func:`navrl.eval.run_episodes` per episode of a batch): fixed fields every navigation env has,
plus ``metrics``, the env-declared per-episode figures (coverage, precision / recall, ...): the
``final_info`` entries an env names in its ``metric_names``.

Evaluation reads an env only through its public faces: the episode info of finished rows
(``final_info``: ``is_success``, ``outcome``, ``episode_length``, ``episode_return``,
``planned_distance_m``, ``travelled_distance_m``, ``final_pose``, optional ``world_id`` and the
env's ``metric_names``), ``planner_info()`` (``pose`` for paths and stuck detection, ``dt`` or
``vehicle.step_duration_s`` for time) and the env's outcome names (:func:`env_outcomes`).
"""

from __future__ import annotations

import importlib
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

STUCK = "stuck"
"""The outcome evaluation gives a timeout spent in place (seed 003's stuck detection)."""


@dataclass(frozen=True)
class EpisodeRecord:
    """One episode of one method: fixed fields, then the env's own ``metrics``."""

    method: str
    case: int
    """Test-set case index (:func:`~navrl.eval.evaluate`) or batch row (:func:`~navrl.eval.run_episodes`)."""
    world: int
    """World id of the episode (-1 where the env does not report it)."""
    outcome: str
    """One of the env's outcomes (:func:`env_outcomes`) or ``stuck``."""
    success: bool
    steps: int
    time_s: float
    """Simulated time: steps x the env's step duration [s]."""
    planned_distance_m: float
    """Straight line start to goal [m]."""
    travelled_distance_m: float
    average_speed_mps: float
    decision_time_s: float
    """Wall clock of the policy's ``act`` per decision and robot [s]."""
    episode_return: float
    episode: int = 0
    """Which episode of its row (0 for test-set cases: every case runs once)."""
    metrics: dict[str, float] = field(default_factory=dict)
    """Env-declared per-episode metrics (``env.metric_names`` of ``final_info``), e.g. coverage."""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def env_outcomes(env: Any) -> tuple[str, ...]:
    """The outcome names an env's episodes end with (``success`` and ``timeout`` included).

    ``env.outcomes`` where the env declares it, else its module's ``OUTCOMES`` (outcome codes,
    ``running`` first) without ``running``.
    """
    declared = getattr(env, "outcomes", None)
    if declared is None:
        declared = getattr(importlib.import_module(type(env).__module__), "OUTCOMES", None)
    if declared is None:
        raise ValueError(f"{type(env).__name__} declares no outcomes (env.outcomes or its module's OUTCOMES)")
    return tuple(str(o) for o in declared if o != "running")


def env_metric_names(env: Any) -> tuple[str, ...]:
    """The per-episode metrics an env adds to ``final_info`` (``env.metric_names``; none if it declares none)."""
    return tuple(str(m) for m in getattr(env, "metric_names", ()))


def step_seconds(planner_info: dict[str, Any]) -> float:
    """Simulated seconds per env step, from an env's ``planner_info()`` (nan if it gives none)."""
    if "dt" in planner_info:
        return float(planner_info["dt"])
    vehicle = planner_info.get("vehicle")
    return float(getattr(vehicle, "step_duration_s", float("nan")))


def positions(planner_info: dict[str, Any]) -> NDArray[Any]:
    """(N, 2) x, y of every robot, from an env's ``planner_info()`` (a copy in the env's dtype)."""
    return np.array(planner_info["pose"][:, :2])


def make_record(
    final: dict[str, Any],
    i: int,
    *,
    method: str,
    case: int,
    step_s: float,
    act_time_s: float,
    outcome: str | None = None,
    world: int | None = None,
    episode: int = 0,
    metric_names: tuple[str, ...] = (),
) -> EpisodeRecord:
    """The record of row ``i`` of an episode info dict (``outcome`` / ``world`` override the env's;
    ``metric_names``: the env's, see :func:`env_metric_names`)."""
    steps = int(final["episode_length"][i])
    travelled = float(final["travelled_distance_m"][i]) if "travelled_distance_m" in final else float("nan")
    if world is None:
        world = int(final["world_id"][i]) if "world_id" in final else -1
    metrics = {name: float(final[name][i]) for name in metric_names}
    return EpisodeRecord(
        method=method,
        case=case,
        world=world,
        outcome=str(final["outcome"][i]) if outcome is None else outcome,
        success=bool(final["is_success"][i]),
        steps=steps,
        time_s=steps * step_s,
        planned_distance_m=float(final["planned_distance_m"][i]) if "planned_distance_m" in final else float("nan"),
        travelled_distance_m=travelled,
        average_speed_mps=travelled / (steps * step_s),
        decision_time_s=float(act_time_s / steps),
        episode_return=float(final["episode_return"][i]),
        episode=episode,
        metrics=metrics,
    )
