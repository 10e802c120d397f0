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

import functools
import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.kernels import clip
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
    out = np.empty(state.distance.shape)
    _ring_difference(
        _ring_table(rings, alpha), goal_tolerance, spacing, rings, state.distance, state.distance_prev, out
    )
    return out


@nb.njit(cache=True)
def _ring_index(table_rings: int, d: float, goal_tolerance: float, spacing: float) -> int:
    """The number of rings with r_k > d: :func:`_potentials`' index, scalar."""
    inside = table_rings - np.floor((d - goal_tolerance) / spacing)
    return int(min(max(inside, 0.0), float(table_rings)))


@nb.njit(cache=True)
def _ring_difference(
    table: NDArray[np.float64],
    goal_tolerance: float,
    spacing: float,
    rings: int,
    distance: NDArray[np.float64],
    distance_prev: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """``Phi(d) - Phi(d_prev)`` per row in one compiled pass (the arithmetic of :func:`_potentials`)."""
    for i in range(distance.shape[0]):
        now = table[_ring_index(rings, distance[i], goal_tolerance, spacing)]
        before = table[_ring_index(rings, distance_prev[i], goal_tolerance, spacing)]
        out[i] = now - before


def _potentials(
    goal_tolerance: float, spacing: float, rings: int, alpha: float, *distances: NDArray[np.float64]
) -> list[NDArray[np.float64]]:
    """``Phi / R_ring`` at each array of distances, from one table of cumulative ring weights."""
    table = _ring_table(rings, alpha)
    out = []
    for distance in distances:
        inside = rings - np.floor((distance - goal_tolerance) / spacing)
        out.append(table[clip(inside, 0, rings).astype(np.int64)])  # index: rings with r_k > d
    return out


@functools.lru_cache(maxsize=64)
def _ring_table(rings: int, alpha: float) -> NDArray[np.float64]:
    """Cumulative ring weights ``[0, 1, 1 + alpha, ...]`` (computed once per ring set, read-only)."""
    weights = alpha ** np.arange(rings, dtype=np.float64)  # alpha**(n - k) for k = n, n-1, ..., 1
    table = np.concatenate([[0.0], np.cumsum(weights)])
    table.flags.writeable = False
    return table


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


def tilted_over(state: TaskState, max_roll_deg: float, max_pitch_deg: float) -> NDArray[np.bool_]:
    """|roll| or |pitch| reached its own limit (seed 003's Moose: 35 and 40 deg)."""
    return (np.abs(state.roll) >= math.radians(max_roll_deg)) | (np.abs(state.pitch) >= math.radians(max_pitch_deg))


def tipped_or_off_map(state: TaskState, max_tilt_deg: float) -> NDArray[np.bool_]:
    """A safety failure of seed 000: a tip-over or leaving the map."""
    return tipped_over(state, max_tilt_deg) | off_map(state)


def collided(state: TaskState) -> NDArray[np.bool_]:
    """The robot touches an obstacle."""
    assert state.collided is not None, "collided needs a world with obstacles"
    return state.collided


def out_of_bounds(state: TaskState) -> NDArray[np.bool_]:
    """Left the map without colliding first (seed 002)."""
    return ~state.on_map & ~collided(state)


def reached_safely(state: TaskState, goal_tolerance: float) -> NDArray[np.bool_]:
    """Within the goal radius, on the map and not colliding (seed 002)."""
    return goal_reached(state, goal_tolerance) & state.on_map & ~collided(state)


def timed_out(state: TaskState, goal_tolerance: float) -> NDArray[np.bool_]:
    """The step that reaches the step limit, with no other outcome (seed 002's timeout penalty)."""
    assert state.last_step is not None
    return state.last_step & ~collided(state) & state.on_map & ~goal_reached(state, goal_tolerance)


def every_step(state: TaskState) -> NDArray[np.float64]:
    """1 per step (a step penalty's unit)."""
    return np.ones_like(state.distance)


def approach(state: TaskState) -> NDArray[np.float64]:
    """Metres come closer to the goal in this step (negative when moving away): a potential difference."""
    return state.distance_prev - state.distance


def failed(state: TaskState) -> NDArray[np.bool_]:
    """Ended by a failure outcome (any but success) or by the time limit."""
    assert state.outcome is not None and state.last_step is not None
    return ((state.outcome > 0) & ~state.ended_as("success")) | (state.last_step & (state.outcome == 0))


def goal_time_bonus(state: TaskState, base: float, dt: float) -> NDArray[np.float64]:
    """Seed 003 III-E goal reward ``base + d_start / T_total`` on success, else 0."""
    assert state.planned_distance is not None and state.elapsed is not None
    return np.where(state.ended_as("success"), base + state.planned_distance / (state.elapsed * dt), 0.0)


def failure_penalty(state: TaskState, penalty: float) -> NDArray[np.float64]:
    """Seed 003 III-E: ``-penalty`` when stuck, timed out, tipped over or off the map, else 0."""
    return np.where(failed(state), -penalty, 0.0)


def record_progress(state: TaskState, scale: float, dt: float) -> NDArray[np.float64]:
    """Seed 003 III-E progress ``scale * (d_min - d_t) / dt`` when ``d_t`` beats the episode's best ``d_min``.

    Paid only on steps that neither succeed nor fail (the failure case comes first in the seed).
    Needs a :class:`~navrl.tasks.monitors.BestDistance` monitor.
    """
    best = state.best_distance_prev
    assert best is not None, "record_progress needs the BestDistance monitor"
    improved = state.distance < best
    paid = improved & ~failed(state) & ~state.ended_as("success")
    return np.where(paid, scale * (best - state.distance) / dt, 0.0)


def stuck(state: TaskState) -> NDArray[np.bool_]:
    """Set by a :class:`~navrl.tasks.monitors.StuckDetector`."""
    assert state.stuck is not None, "stuck needs the StuckDetector monitor"
    return state.stuck
