"""Per-episode trackers of the composed env: they add to the task state before the terminations."""

from __future__ import annotations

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
            w, pose = self.window, env.pose
            self.track[self._rows, t % (w + 1)] = pose[:, :2]
            old = self.track[self._rows, (t - w) % (w + 1)]  # the position w steps ago (the start early on)
            moved = np.hypot(pose[:, 0] - old[:, 0], pose[:, 1] - old[:, 1])
            state.stuck = (t >= w) & (moved < self.distance_m)
        else:
            better = state.distance <= self.progress_ref - self.progress_m
            self.progress_ref = np.where(better, state.distance, self.progress_ref)
            self.progress_t = np.where(better, t, self.progress_t)
            state.stuck = t - self.progress_t >= self.progress_steps
