"""Rewards and terminations as data (STYLE.md): named, weighted terms over batched task state.

A :class:`RewardTerm` is ``weight * func(state, **params)`` where ``func`` is a side-effect-free
function of a :class:`TaskState` returning one value per robot. A task is a list of terms one
can read, log per term (``info["reward_terms"]``) and change from a config.
A :class:`TerminationTerm` maps the state to a boolean per robot and names the outcome it causes.
The composed env (:mod:`navrl.core.composed`) evaluates terminations first, writes the outcome
codes into the state, then the rewards, so a reward term may depend on how the step ended.
The concrete terms of each seed live in :mod:`navrl.tasks`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass
class TaskState:
    """What reward and termination terms see of the batch after a step (arrays of shape (N,))."""

    distance_prev: NDArray[np.float64]
    """Distance to the goal before the step [m]."""
    distance: NDArray[np.float64]
    """Distance to the goal after the step [m]."""
    roll: NDArray[np.float64]
    """Roll after the step [rad]."""
    pitch: NDArray[np.float64]
    """Pitch after the step [rad]."""
    on_map: NDArray[np.bool_]
    """Whether the whole footprint is on the map."""
    collided: NDArray[np.bool_] | None = None
    """Whether the robot touches an obstacle of its world (worlds without obstacles: None)."""
    elapsed: NDArray[np.int64] | None = None
    """Steps taken in the episode, this one included."""
    last_step: NDArray[np.bool_] | None = None
    """This step reaches the step limit."""
    planned_distance: NDArray[np.float64] | None = None
    """Straight-line start-goal distance of the episode [m]."""
    stuck: NDArray[np.bool_] | None = None
    """Set by a stuck monitor (:mod:`navrl.tasks.monitors`) before the terminations."""
    best_distance_prev: NDArray[np.float64] | None = None
    """Smallest distance to the goal before this step (seed 003's d_min), set by a monitor."""
    known_prev: NDArray[np.float64] | None = None
    """Known area (or volume) of the robot's map before the step, for exploration rewards (the
    recipe's first :class:`~navrl.core.parts.Map`; None without a map)."""
    known: NDArray[np.float64] | None = None
    """Known area (or volume) of the map after the step."""
    coverage: NDArray[np.float64] | None = None
    """Fraction of the world's ground truth the map knows after the step (None: no ground truth)."""
    outcome: NDArray[np.int8] | None = None
    """Outcome codes of this step (0 running, 1 + index of the termination term that fired),
    written before the rewards are computed."""
    outcome_names: tuple[str, ...] = ()
    """Outcome names by code ("running" first)."""

    def ended_as(self, name: str) -> NDArray[np.bool_]:
        """Rows whose step ended with outcome ``name`` (after the terminations)."""
        if self.outcome is None or name not in self.outcome_names:
            raise ValueError(f"outcome {name!r} is unknown here; known: {self.outcome_names}")
        return self.outcome == self.outcome_names.index(name)


@dataclass(frozen=True)
class RewardTerm:
    name: str
    func: Callable[..., NDArray[Any]]
    weight: float = 1.0
    params: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class TerminationTerm:
    name: str
    """The outcome this term causes (``success``, ``tip_over``, ``off_map``, ...)."""
    func: Callable[..., NDArray[np.bool_]]
    params: Mapping[str, Any] = field(default_factory=dict)


def compute_rewards(
    terms: Sequence[RewardTerm], state: TaskState
) -> tuple[NDArray[np.float32], dict[str, NDArray[np.float32]]]:
    """Total reward and the weighted value of every term."""
    parts = {t.name: _weighted(t.weight, t.func(state, **t.params)) for t in terms}
    total = np.zeros(state.distance.shape, np.float32)
    for v in parts.values():
        total += v
    return total, parts


def _weighted(weight: float, value: NDArray[Any]) -> NDArray[np.float32]:
    """``(weight * value).astype(np.float32)``; a weight of 1 multiplies nothing (the same numbers, one call less)."""
    return (value if weight == 1.0 else weight * value).astype(np.float32)


def compute_terminations(
    terms: Sequence[TerminationTerm], state: TaskState
) -> tuple[NDArray[np.bool_], NDArray[np.int8]]:
    """(terminated, outcome) where outcome is 1 + the index of the first term that fired, 0 if none."""
    n = state.distance.shape[0]
    outcome = np.zeros(n, np.int8)
    for code in range(len(terms), 0, -1):  # earlier terms win
        outcome[terms[code - 1].func(state, **terms[code - 1].params)] = code
    return outcome > 0, outcome


class TermReturns:
    """Each row's sums of named reward terms over its current episode (``final_info["return_<term>"]``).

    An env calls :meth:`begin` for rows that start an episode, :meth:`add` with ``env.reward_terms``
    after every step, and reads :meth:`metrics` for the rows that ended.
    """

    def __init__(self, num_envs: int, terms: Sequence[str]) -> None:
        self.terms = tuple(terms)
        self.sums = np.zeros((num_envs, len(self.terms)))
        """(N, T) this episode's sum of each term, in :attr:`terms` order."""

    @staticmethod
    def names(terms: Sequence[str]) -> tuple[str, ...]:
        """The metric names: ``return_<term>`` per term."""
        return tuple(f"return_{t}" for t in terms)

    def begin(self, rows: NDArray[np.int64]) -> None:
        self.sums[rows] = 0.0

    def add(self, reward_terms: dict[str, NDArray[np.floating]]) -> None:
        for k, name in enumerate(self.terms):
            self.sums[:, k] += reward_terms[name]

    def metrics(self, rows: NDArray[np.int64]) -> dict[str, NDArray[np.float64]]:
        return {f"return_{t}": self.sums[rows, k].copy() for k, t in enumerate(self.terms)}


def step_limit(max_episode_steps: Any, max_time_s: float, step_s: float) -> Any:
    """The env's step limit: ``max_episode_steps``, or fewer when ``max_time_s`` of ``step_s`` steps ends first.

    A value that is not an integer >= 1 passes through unchanged, for the core's check to name it.
    """
    if isinstance(max_episode_steps, int | np.integer) and max_episode_steps >= 1:
        steps = max_time_s / step_s  # inf for a 5e-324 s step: the step limit holds
        if not steps < max_episode_steps:
            return int(max_episode_steps)
        return max(1, round(steps))
    return max_episode_steps
