"""Goal sensing: what the robot knows of its goal (seed 000: only the angle to it)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from navrl.core.geometry import bearing_to


def goal_bearing(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    yaw: NDArray[np.float64],
    gx: NDArray[np.float64],
    gy: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Angle from the heading to the goal [rad] in [-pi, pi), positive = goal to the left."""
    return bearing_to(x, y, yaw, gx, gy)
