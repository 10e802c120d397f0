"""The monitors of seed 004's office (§3.7, §4.4): where they stand, which way they face, what their screens show.

The office plan (:func:`~navrl.worlds.waypoint_scenes.viktoria_office`) holds 40 monitors (code: 4 desk
rows x 10) as boxes of class ``"television"`` on the desks. :func:`office_monitors` turns them into
search targets: each monitor's *front* is its face towards the desk it stands on (where the chair is),
and on that face, a ``screen_w_m`` x ``screen_h_m`` screen inside a bezel shows one of
``n_screens`` reference images (the seed searched for three screenshots), drawn per monitor from
``default_rng([MONITOR_SEED, seed])``; the rest of the box (stand, casing, back) is casing. The screen's
centre on the front face is the object's ground-truth position (what the detector's unprojection
reaches, and what the metrics compare reported objects with).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_int
from navrl.worlds.waypoint_scenes import MONITOR_LABEL, office_pieces

MONITOR_SEED = 20200419
"""Seed of the screens' assignment: ``office_monitors(seed=s)`` draws from ``default_rng([MONITOR_SEED, s])``."""
SCREEN_W_M = 0.46
"""Screen width [m] (the 0.5 m monitor less a 0.02 m bezel on each side)."""
SCREEN_Z_M = (0.79, 1.18)
"""Screen bottom and top [m] (the desk top is 0.75 m, the monitor's top 1.2 m)."""


@dataclass(frozen=True, eq=False)
class Monitors:
    """Monitors as axis-aligned boxes with one screen each (module docstring)."""

    boxes: NDArray[np.float64]
    """(M, 4) x0, y0, x1, y1 of every monitor's box [m]."""
    top_m: NDArray[np.float64]
    """(M,) height of every box's top [m]."""
    axis: NDArray[np.int64]
    """(M,) 0: the front faces along x (a face x = const), 1: along y."""
    facing: NDArray[np.int64]
    """(M,) +1 / -1: the front's outward normal points to +axis / -axis."""
    screen: NDArray[np.int64]
    """(M,) index of the reference image each screen shows."""
    screen_w_m: float = SCREEN_W_M
    """Screen width [m], centred on the front face."""
    screen_z_m: tuple[float, float] = SCREEN_Z_M
    """Screen bottom and top [m]."""

    def __len__(self) -> int:
        return len(self.boxes)

    @property
    def centres(self) -> NDArray[np.float64]:
        """(M, 3) the screen centres on the front faces [m]: the objects' ground-truth positions."""
        b = self.boxes
        cx, cy = 0.5 * (b[:, 0] + b[:, 2]), 0.5 * (b[:, 1] + b[:, 3])
        fx = np.where(self.facing > 0, b[:, 2], b[:, 0])
        fy = np.where(self.facing > 0, b[:, 3], b[:, 1])
        x = np.where(self.axis == 0, fx, cx)
        y = np.where(self.axis == 1, fy, cy)
        return np.stack([x, y, np.full(len(b), 0.5 * sum(self.screen_z_m))], axis=1)

    @property
    def normals(self) -> NDArray[np.float64]:
        """(M, 3) outward unit normals of the screens."""
        n = np.zeros((len(self.boxes), 3))
        n[np.arange(len(self.boxes)), self.axis] = self.facing
        return n


def office_monitors(variant: int = 0, seed: int = 0, n_screens: int = 3) -> Monitors:
    """The monitors of office ``variant`` facing their desks, each showing one of ``n_screens`` images drawn
    with ``seed`` (module docstring; variant 0: 40 monitors)."""
    check_int("office_monitors seed", seed, 0)
    check_int("office_monitors n_screens", n_screens, 1, 64)
    pieces = office_pieces(variant)
    desks = np.array([p[1:5] for p in pieces if p.label == "desk"], np.float64)
    mons = [p for p in pieces if p.label == MONITOR_LABEL]
    boxes = np.array([p[1:5] for p in mons], np.float64).reshape(-1, 4)
    axis = np.zeros(len(mons), np.int64)
    facing = np.zeros(len(mons), np.int64)
    for k, b in enumerate(boxes):
        cx, cy = 0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])
        on = (desks[:, 0] <= cx) & (cx <= desks[:, 2]) & (desks[:, 1] <= cy) & (cy <= desks[:, 3])
        d = desks[np.flatnonzero(on)[0]]  # the desk under the monitor
        dx, dy = 0.5 * (d[0] + d[2]) - cx, 0.5 * (d[1] + d[3]) - cy
        axis[k] = 0 if abs(dx) >= abs(dy) else 1
        facing[k] = 1 if (dx if axis[k] == 0 else dy) > 0 else -1
    rng = np.random.default_rng([MONITOR_SEED, seed])
    screen = rng.integers(0, n_screens, len(mons)).astype(np.int64)
    return Monitors(boxes, np.array([p.top for p in mons], np.float64), axis, facing, screen)
