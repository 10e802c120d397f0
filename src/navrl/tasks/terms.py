"""Rewards and terminations as data (STYLE.md): named, weighted terms over batched task state.

A :class:`RewardTerm` is ``weight * func(state, **params)`` where ``func`` is a side-effect-free
function of a :class:`TaskState` returning one value per robot. A task is a list of terms one
can read, log per term (``info["reward_terms"]``) and change from a config.
A :class:`TerminationTerm` maps the state to a boolean per robot and names the outcome it causes.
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
    parts = {t.name: (t.weight * t.func(state, **t.params)).astype(np.float32) for t in terms}
    total = np.zeros(state.distance.shape, np.float32)
    for v in parts.values():
        total += v
    return total, parts


def compute_terminations(
    terms: Sequence[TerminationTerm], state: TaskState
) -> tuple[NDArray[np.bool_], NDArray[np.int8]]:
    """(terminated, outcome) where outcome is 1 + the index of the first term that fired, 0 if none."""
    n = state.distance.shape[0]
    outcome = np.zeros(n, np.int8)
    for code in range(len(terms), 0, -1):  # earlier terms win
        outcome[terms[code - 1].func(state, **terms[code - 1].params)] = code
    return outcome > 0, outcome
