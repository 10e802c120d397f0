"""Per-episode trackers of the composed env: they add to the task state before the terminations."""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Monitor
from navrl.core.config import check_choice
from navrl.core.terms import TaskState

STUCK_MODES = ("displacement", "progress", "off")


class BestDistance(Monitor):
    """The smallest distance to the goal reached so far in the episode (seed 003's ``d_min``).

    ``state.best_distance_prev`` is the value before the step; then the step's distance counts.
    """

    def __init__(self) -> None:
        self.best = np.zeros(0)

    def bind(self, env: ComposedEnv) -> None:
        self.best = np.zeros(env.num_envs)

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        self.best[rows] = env.distance[rows]

    def update(self, env: ComposedEnv, state: TaskState) -> None:
        state.best_distance_prev = self.best
        self.best = np.minimum(self.best, state.distance)


@nb.njit(cache=True)
def _displacement_stuck(
    track: NDArray[np.float64],
    pose: NDArray[np.float64],
    t: NDArray[np.int64],
    w: int,
    distance_m: float,
    stuck: NDArray[np.bool_],
) -> None:
    """Record every row's position in its ring buffer at ``t % (w + 1)``; ``stuck``: at least ``w`` steps taken and
    less than ``distance_m`` moved since the position ``w`` steps ago (the start early on)."""
    for i in range(pose.shape[0]):
        track[i, t[i] % (w + 1), 0] = pose[i, 0]
        track[i, t[i] % (w + 1), 1] = pose[i, 1]
        k = (t[i] - w) % (w + 1)
        moved = math.hypot(pose[i, 0] - track[i, k, 0], pose[i, 1] - track[i, k, 1])
        stuck[i] = t[i] >= w and moved < distance_m


class StuckDetector(Monitor):
    """Sets ``state.stuck``: ``displacement`` (seed 003): moved less than ``distance_m`` in the last
    ``window_steps``; ``progress``: the best distance did not shrink by ``progress_m`` within
    ``progress_steps``; ``off``: never."""

    def __init__(self, mode: str, window_steps: int, distance_m: float, progress_steps: int, progress_m: float) -> None:
        check_choice("StuckDetector.mode", mode, STUCK_MODES)
        self.mode, self.window, self.distance_m = mode, int(window_steps), distance_m
        self.progress_steps, self.progress_m = int(progress_steps), progress_m
        self.track = np.zeros((0, self.window + 1, 2))  # ring buffer of the last window + 1 positions
        self.progress_ref = np.zeros(0)
        self.progress_t = np.zeros(0, np.int64)

    def bind(self, env: ComposedEnv) -> None:
        n = env.num_envs
        self.track = np.zeros((n, self.window + 1, 2))
        self.progress_ref = np.zeros(n)
        self.progress_t = np.zeros(n, np.int64)
        self._rows = np.arange(n)

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        self.track[rows] = env.pose[rows, None, :2]
        self.progress_ref[rows] = env.distance[rows]
        self.progress_t[rows] = 0

    def update(self, env: ComposedEnv, state: TaskState) -> None:
        t = state.elapsed
        assert t is not None
        if self.mode == "off":
            state.stuck = np.zeros(env.num_envs, bool)
        elif self.mode == "displacement":
            state.stuck = np.empty(env.num_envs, bool)
            _displacement_stuck(self.track, env.pose, t, self.window, self.distance_m, state.stuck)
        else:
            better = state.distance <= self.progress_ref - self.progress_m
            self.progress_ref = np.where(better, state.distance, self.progress_ref)
            self.progress_t = np.where(better, t, self.progress_t)
            state.stuck = t - self.progress_t >= self.progress_steps
