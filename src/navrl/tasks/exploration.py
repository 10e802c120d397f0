"""Exploration task terms (seed 001, eqs. 4.2 and 4.4): reward the newly mapped area, finish when the map is complete.

``R = w_a R_a + w_ca R_ca + w_c R_c + w_r R_r`` with ``R_a = A_{t+1} - A_t`` the known cells gained in
the step, ``R_ca = 1`` on completing the map, ``R_c = -1`` on a collision and ``R_r = -1`` every step
(the large task only). The known area and the coverage come from the recipe's first map through
:class:`~navrl.core.terms.TaskState` (``known_prev``, ``known``, ``coverage``); the seed gives no weights.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from navrl.core.terms import TaskState


def _require(value: NDArray[np.float64] | None, what: str) -> NDArray[np.float64]:
    if value is None:
        raise ValueError(f"an exploration term needs the task state's {what}: give the recipe a map")
    return value


def newly_known(state: TaskState, cell_area_m2: float) -> NDArray[np.float64]:
    """``R_a = A_{t+1} - A_t``: map cells that became known in this step (known area / ``cell_area_m2``)."""
    return (_require(state.known, "known") - _require(state.known_prev, "known_prev")) / cell_area_m2


def map_complete(state: TaskState, complete_fraction: float) -> NDArray[np.bool_]:
    """The map knows at least ``complete_fraction`` of the world's ground truth (the termination ``complete``)."""
    return _require(state.coverage, "coverage (a world with a ground truth)") >= complete_fraction


def completed(state: TaskState) -> NDArray[np.float64]:
    """``R_ca``: 1 in the step that completes the map, else 0."""
    return state.ended_as("complete").astype(np.float64)


def crashed(state: TaskState) -> NDArray[np.float64]:
    """``-R_c``: 1 in the step of a collision, else 0 (weight the term by ``-w_c``)."""
    return state.ended_as("collision").astype(np.float64)
