"""Planar geometry written once: angle wrapping, bearings, frames (DESIGN.md conventions).

World frame z up, body frame FLU (x forward, y left, z up), yaw counter-clockwise from +x.
Every function comes as a batched numpy version; the ones kernels need also come as a scalar
numba function (``*_scalar``) that numba inlines, with the same arithmetic, so a kernel and
numpy code agree bit for bit.

Wrapping uses ``(a + pi) % (2 pi) - pi``: the result is in ``[-pi, pi)`` and both numpy's and
numba's (Python's) float modulo take the sign of the divisor, so the two versions agree.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

TWO_PI = 2.0 * math.pi
Floats = NDArray[np.float64] | float
"""An angle or coordinate, or a batch of them."""


def wrap_angle(a: Floats) -> NDArray[np.float64]:
    """Angles wrapped to ``[-pi, pi)`` [rad]."""
    return (np.asarray(a) + np.pi) % TWO_PI - np.pi


@nb.njit(cache=True, inline="always")
def wrap_angle_scalar(a: float) -> float:
    """:func:`wrap_angle` of one angle, for numba kernels."""
    return (a + math.pi) % TWO_PI - math.pi


def heading_to(x: Floats, y: Floats, tx: Floats, ty: Floats) -> NDArray[np.float64]:
    """World-frame direction from (x, y) to the target (tx, ty) [rad], in ``[-pi, pi]``."""
    return np.arctan2(ty - y, tx - x)


def bearing_to(x: Floats, y: Floats, yaw: Floats, tx: Floats, ty: Floats) -> NDArray[np.float64]:
    """Angle from the heading ``yaw`` to the target (tx, ty) [rad] in ``[-pi, pi)``, positive = to the left."""
    return wrap_angle(heading_to(x, y, tx, ty) - yaw)


def body_to_world(
    x: Floats, y: Floats, yaw: Floats, u: Floats, v: Floats
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """World (x, y) of the body-frame point (u forward, v left) of robots at (x, y, yaw)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return x + c * u - s * v, y + s * u + c * v


def world_to_body(
    x: Floats, y: Floats, yaw: Floats, px: Floats, py: Floats
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Body-frame (u forward, v left) of the world point (px, py) seen from robots at (x, y, yaw)."""
    c, s = np.cos(yaw), np.sin(yaw)
    dx, dy = px - x, py - y
    return c * dx + s * dy, -s * dx + c * dy


def rotation_matrix(roll: Floats, pitch: Floats, yaw: Floats) -> NDArray[np.float64]:
    """``(..., 3, 3)`` body-to-world rotations ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (FLU body frame)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    rows = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    return np.stack([np.stack(np.broadcast_arrays(*r), axis=-1) for r in rows], axis=-2)
