"""Goal-reaching task terms: seed 000's ring reward and the safety terminations.

Ring reward (seed 000, "reward function"): ``n`` concentric rings around the goal with radii
``r_k = goal_tolerance + k * spacing`` (k = 1..n, k = 1 innermost). Crossing ring ``k`` inward pays
``+R_ring * alpha**(n - k)``, crossing it outward ``-R_ring * alpha**(n - k)``; ``alpha >= 1`` makes
inner rings worth more. That is the difference of the potential
``Phi(d) = R_ring * sum_{k: r_k > d} alpha**(n - k)`` before and after the step, so a loop that
leaves and re-enters a ring earns nothing (the seed's "prevents exploitation"), and the return of
an episode that reaches the goal from distance d0 is ``R_goal + Phi(0) - Phi(d0)``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from navrl.tasks.terms import TaskState


def ring_potential(
    distance: NDArray[np.float64], goal_tolerance: float, spacing: float, rings: int, alpha: float
) -> NDArray[np.float64]:
    """``Phi(d) / R_ring``: the summed weight of the rings whose radius exceeds ``d``."""
    return _potentials(goal_tolerance, spacing, rings, alpha, distance)[0]


def ring_crossing(
    state: TaskState, goal_tolerance: float, spacing: float, rings: int, alpha: float
) -> NDArray[np.float64]:
    """Seed 000 ring reward in units of R_ring (weight the term by R_ring)."""
    phi, phi_prev = _potentials(goal_tolerance, spacing, rings, alpha, state.distance, state.distance_prev)
    return phi - phi_prev


def _potentials(
    goal_tolerance: float, spacing: float, rings: int, alpha: float, *distances: NDArray[np.float64]
) -> list[NDArray[np.float64]]:
    """``Phi / R_ring`` at each array of distances, from one table of cumulative ring weights."""
    weights = alpha ** np.arange(rings, dtype=np.float64)  # alpha**(n - k) for k = n, n-1, ..., 1
    table = np.concatenate([[0.0], np.cumsum(weights)])
    out = []
    for distance in distances:
        inside = rings - np.floor((distance - goal_tolerance) / spacing)
        out.append(table[np.clip(inside, 0, rings).astype(np.int64)])  # index: rings with r_k > d
    return out


def goal_reached(state: TaskState, goal_tolerance: float) -> NDArray[np.bool_]:
    """Within the epsilon-neighbourhood of the goal."""
    return state.distance <= goal_tolerance


def tipped_over(state: TaskState, max_tilt_deg: float) -> NDArray[np.bool_]:
    """|roll| or |pitch| reached the safety limit (seed 000: 60 deg)."""
    limit = math.radians(max_tilt_deg)
    return (np.abs(state.roll) >= limit) | (np.abs(state.pitch) >= limit)


def off_map(state: TaskState) -> NDArray[np.bool_]:
    """Part of the footprint left the map."""
    return ~state.on_map
