"""What a robot senses, as top-view geometry for its frames: rays of its cameras and lidars, its patch.

:func:`sensed` looks at the sensors of a composed env and returns, for one row, world-frame
(x, y) geometry every renderer draws the same way (:func:`draw_segments` for the numpy frames):

- a depth camera (:class:`~navrl.sensors.camera.DepthCamera`): one ray per 4th image column of the
  middle image row, to where it hits (its depth along the optical axis, turned into a distance
  along the ray), or to the camera's range;
- a 3D lidar (:class:`~navrl.sensors.lidar3d.HeightmapLidarSensor`): each beam's hit, projected on
  the ground plane (beams that hit nothing end at their range, drawn too);
- an elevation patch (:class:`~navrl.sensors.elevation_patch.ElevationPatchSensor`): its square's
  outline, centred on or ahead of the vehicle.

The 2D lidar of LidarNav draws its beams in :func:`navrl.viz.occupancy.render_occupancy` already.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from navrl.sensors.camera import DepthCamera
from navrl.sensors.elevation_patch import ElevationPatchSensor
from navrl.sensors.lidar3d import HeightmapLidarSensor

RAY = (255, 140, 0)
"""Colour of sensed rays and outlines (orange)."""

__all__ = ["RAY", "Sensed", "draw_segments", "sensed"]


class Sensed(NamedTuple):
    """World-frame top-view geometry of what one robot senses."""

    rays: NDArray[np.float64]
    """(K, 2, 2): ray k from ``rays[k, 0]`` to ``rays[k, 1]`` (x, y) [m]."""
    outlines: list[NDArray[np.float64]]
    """Closed polygons (M, 2) [m]: a patch's square."""


def sensed(env: Any, row: int) -> Sensed:
    """The rays and outlines of every sensor of ``env`` (a composed env) that senses in space, for ``row``."""
    rays: list[NDArray[np.float64]] = []
    outlines: list[NDArray[np.float64]] = []
    for sensor in getattr(env, "sensors", ()):
        if isinstance(sensor, DepthCamera):
            rays.append(_camera_rays(sensor, row))
        elif isinstance(sensor, HeightmapLidarSensor):
            rays.append(_lidar_rays(sensor, env, row))
        elif isinstance(sensor, ElevationPatchSensor):
            outlines.append(_patch_outline(sensor, env.pose[row]))
    return Sensed(np.concatenate(rays) if rays else np.zeros((0, 2, 2)), outlines)


def _camera_rays(camera: DepthCamera, row: int, every: int = 4) -> NDArray[np.float64]:
    c = camera.config
    x, y, yaw = (float(v) for v in camera.pose[row, :3])
    tan = c.column_tangents()[::every]  # leftward offset per metre of depth
    depth = camera.depth[row, c.height // 2, ::every].astype(np.float64)  # to the image plane [m]
    forward = np.array([math.cos(yaw), math.sin(yaw)])
    left = np.array([-math.sin(yaw), math.cos(yaw)])
    ends = np.array([x, y]) + depth[:, None] * (forward[None] + tan[:, None] * left[None])
    return np.stack([np.broadcast_to([x, y], ends.shape), ends], axis=1)


def _lidar_rays(lidar: HeightmapLidarSensor, env: Any, row: int) -> NDArray[np.float64]:
    from navrl.sensors.lidar3d import rotation

    c = lidar.config
    x, y, yaw = (float(v) for v in env.pose[row])
    reading = lidar.readings[row].astype(np.float64)
    distance = np.where(reading == c.no_hit_value, 1.0, reading) * c.max_range_m  # readings are range / max range
    world = c.directions() @ rotation(float(env.roll[row]), float(env.pitch[row]), yaw).T
    ends = np.array([x, y]) + distance[:, None] * world[:, :2]
    return np.stack([np.broadcast_to([x, y], ends.shape), ends], axis=1)


def _patch_outline(patch: ElevationPatchSensor, pose: NDArray[np.float64]) -> NDArray[np.float64]:
    c = patch.config
    u0 = 0.0 if c.placement == "ahead" else -0.5 * c.size_m
    half = 0.5 * c.size_m
    corners = np.array([[u0, -half], [u0 + c.size_m, -half], [u0 + c.size_m, half], [u0, half]])
    cy, sy = math.cos(float(pose[2])), math.sin(float(pose[2]))
    return pose[:2] + corners @ np.array([[cy, sy], [-sy, cy]])


def draw_segments(
    img: NDArray[np.uint8],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    colour: tuple[int, int, int],
) -> None:
    """Draw segments from pixel points ``a[k]`` to ``b[k]`` ((K, 2) as (row, col), floats) into ``img`` in place."""
    if len(a) == 0:
        return
    steps = int(max(2, np.ceil(np.abs(b - a).max()) + 1))
    t = np.linspace(0.0, 1.0, steps)[None, :, None]
    points = np.rint(a[:, None] + t * (b - a)[:, None]).astype(np.int64).reshape(-1, 2)
    ok = (points[:, 0] >= 0) & (points[:, 0] < img.shape[0]) & (points[:, 1] >= 0) & (points[:, 1] < img.shape[1])
    img[points[ok, 0], points[ok, 1]] = colour
