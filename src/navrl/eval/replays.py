"""``replays.json`` of an evaluation folder: every step's position of the cases whose trajectories were
recorded (``navrl eval --trajectories K``: the first K cases), per method, with the case's start, goal
and a picture of the map under them, for the replay viewer of ``navrl report``.

Format (version 1)::

    {"version": 1, "test_set": NAME, "env_id": ID,
     "cases": {"<k>": {"world": W, "start": [x, y, yaw], "goal": [x, y] | null,
                       "map": {"png": "data:image/png;base64,...", "extent": [x0, x1, y0, y1], "label": "height [m]"}
                              | null,
                       "runs": [{"method": LABEL, "outcome": O, "xy_cm": [x0, y0, x1, y1, ...]}, ...]}}}

Positions are whole centimetres, flattened (x, y per step; step 0 is the start): ~10 bytes a step.
The map (terrain envs: the height map, viridis) covers the square around the paths plus 4 m, at most
:data:`MAP_PIXELS` on a side.
"""

from __future__ import annotations

import base64
import io
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from navrl.core.io import atomic_write_text

MAP_PIXELS = 320
MARGIN_M = 4.0


def _png_data_url(image: np.ndarray) -> str:
    from matplotlib.image import imsave

    buffer = io.BytesIO()
    imsave(buffer, image, format="png", origin="lower", cmap="viridis")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def _map(terrain: Any, lo: np.ndarray, hi: np.ndarray) -> dict[str, Any] | None:
    x0, _, y0, _ = terrain.extent
    h, w = terrain.heights.shape
    j0, j1 = int(max(0, (lo[0] - x0) / terrain.cell_m)), int(min(w, (hi[0] - x0) / terrain.cell_m + 1))
    i0, i1 = int(max(0, (lo[1] - y0) / terrain.cell_m)), int(min(h, (hi[1] - y0) / terrain.cell_m + 1))
    if j1 - j0 < 2 or i1 - i0 < 2:
        return None
    stride = max(1, int(np.ceil(max(i1 - i0, j1 - j0) / MAP_PIXELS)))
    patch = terrain.heights[i0:i1:stride, j0:j1:stride]
    extent = [x0 + j0 * terrain.cell_m, x0 + j1 * terrain.cell_m, y0 + i0 * terrain.cell_m, y0 + i1 * terrain.cell_m]
    return {"png": _png_data_url(patch), "extent": [round(float(v), 3) for v in extent], "label": "height [m]"}


def replay_data(evaluations: Sequence[Any], test_set: Any, terrain_of: Any = None) -> dict[str, Any]:
    """The ``replays.json`` record (see the module docstring) of ``evaluations``' trajectories."""
    from navrl.eval.tables import label

    cases: dict[str, Any] = {}
    for k in sorted(set().union(*(ev.trajectories for ev in evaluations))):
        case = test_set.cases[k]
        runs = []
        points = [np.asarray(case.start[:2], float)[None]]
        if case.goal is not None:
            points.append(np.asarray(case.goal, float)[None])
        for ev in evaluations:
            if k not in ev.trajectories:
                continue
            path = np.asarray(ev.trajectories[k], float)[:, :2]
            points.append(path)
            outcome = next((r.outcome for r in ev.records if r.case == k), "")
            xy = np.rint(path * 100.0).astype(np.int64).ravel().tolist()
            runs.append({"method": label(ev), "outcome": outcome, "xy_cm": xy})
        every = np.concatenate(points)
        centre = (every.min(axis=0) + every.max(axis=0)) / 2
        half = (every.max(axis=0) - every.min(axis=0)).max() / 2 + MARGIN_M  # a square window: the canvas is one
        lo, hi = centre - half, centre + half
        picture = _map(terrain_of(case.world), lo, hi) if terrain_of is not None else None
        cases[str(k)] = {
            "world": int(case.world),
            "start": [round(float(v), 3) for v in case.start],
            "goal": None if case.goal is None else [round(float(v), 3) for v in case.goal],
            "map": picture,
            "runs": runs,
        }
    return {"version": 1, "test_set": test_set.name, "env_id": test_set.env_id, "cases": cases}


def write_replays(out: str | Path, evaluations: Sequence[Any], test_set: Any, terrain_of: Any = None) -> Path | None:
    """Write ``out/replays.json`` (atomically) when any evaluation recorded trajectories; its path or None."""
    if not any(ev.trajectories for ev in evaluations):
        return None
    path = Path(out) / "replays.json"
    atomic_write_text(path, json.dumps(replay_data(evaluations, test_set, terrain_of), separators=(",", ":")) + "\n")
    return path


__all__ = ["replay_data", "write_replays"]
