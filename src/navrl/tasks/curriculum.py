"""A curriculum of goal distance and terrain steepness, advanced by the batch's success rate (seed 003 proposed one)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_range


@dataclass(frozen=True)
class CurriculumConfig:
    """Stages of growing goal distance and terrain steepness, advanced by the batch's success rate."""

    enabled: bool = False
    """Off by default (seed 003 trained without one; it proposed it)."""
    goal_distance_max_m: tuple[float, ...] = (10.0, 20.0, 40.0, 80.0, 190.0)
    """Largest goal distance of each stage [m]; the smallest is min(goal_distance_m min, half of it)."""
    terrain_scale: tuple[float, ...] = (0.25, 0.5, 0.75, 1.0, 1.0)
    """Height scale of the worlds in each stage [-], in [0, 1] (scales tan of every slope)."""
    promote_success: float = 0.7
    """Advance when the success rate over the last ``window_episodes`` of a stage reaches this, in (0, 1]."""
    window_episodes: int = 200
    """Episodes of the current stage the success rate is measured over, in [1, 100000]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        if not isinstance(self.enabled, bool):
            raise ValueError(f"{name}.enabled must be true or false; got {self.enabled!r}")
        d, s = self.goal_distance_max_m, self.terrain_scale
        if not isinstance(d, tuple | list) or not isinstance(s, tuple | list) or not 1 <= len(d) == len(s) <= 64:
            raise ValueError(
                f"{name}.goal_distance_max_m and terrain_scale must be tuples of equal length in [1, 64]; "
                f"got {d!r}, {s!r}"
            )
        for k, v in enumerate(d):
            check_range(f"{name}.goal_distance_max_m[{k}]", v, 0.0, 2000.0, low_open=True)
        for k, v in enumerate(s):
            check_range(f"{name}.terrain_scale[{k}]", v, 0.0, 1.0)
        check_range(f"{name}.promote_success", self.promote_success, 0.0, 1.0, low_open=True)
        w = self.window_episodes
        if not isinstance(w, int | np.integer) or isinstance(w, bool) or not 1 <= w <= 100_000:
            raise ValueError(f"{name}.window_episodes must be an integer in [1, 100000]; got {w!r}")


class Curriculum:
    """The stage shared by a batch; episodes keep the stage they were drawn at."""

    def __init__(self, config: CurriculumConfig) -> None:
        self.config = config
        self.last = len(config.goal_distance_max_m) - 1
        self.stage = 0 if config.enabled else self.last
        """Current stage (the last one, i.e. the full task, when the curriculum is off)."""
        self.results: list[bool] = []
        self.log: list[tuple[int, int]] = []
        """(batch step, new stage) of every promotion."""

    def goal_distance_and_scale(
        self, goal_distance_m: tuple[float, float], goal_tolerance_m: float
    ) -> tuple[tuple[float, float], float]:
        """The goal distance range [m] and height scale of episodes drawn now."""
        if not self.config.enabled:
            return goal_distance_m, 1.0
        k = self.stage
        hi = min(self.config.goal_distance_max_m[k], goal_distance_m[1])
        lo = min(goal_distance_m[0], 0.5 * hi)
        return (max(lo, 1.01 * goal_tolerance_m), hi), float(self.config.terrain_scale[k])

    def update(
        self, step: int, done: NDArray[np.bool_], success: NDArray[np.bool_], episode_stage: NDArray[np.int64]
    ) -> None:
        """Count the episodes of the current stage that ended; promote when the window's success rate is reached."""
        c = self.config
        if self.stage >= self.last:
            return
        mine = done & (episode_stage == self.stage)
        self.results.extend(success[mine].tolist())
        if len(self.results) > c.window_episodes:
            del self.results[: len(self.results) - c.window_episodes]
        if len(self.results) >= c.window_episodes and np.mean(self.results) >= c.promote_success:
            self.stage += 1
            self.results = []
            self.log.append((step, self.stage))

    def set_stage(self, stage: int) -> None:
        """Jump to ``stage`` (for resuming a run); applies to episodes that start from now on."""
        if not isinstance(stage, int | np.integer) or not 0 <= stage <= self.last:
            raise ValueError(f"curriculum stage must be an integer in [0, {self.last}]; got {stage!r}")
        self.stage = int(stage)
        self.results = []
