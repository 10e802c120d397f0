"""Sensors: what a robot perceives of its world."""

from navrl.sensors.elevation_patch import ElevationPatchConfig, elevation_patch
from navrl.sensors.goal import goal_bearing

__all__ = ["ElevationPatchConfig", "elevation_patch", "goal_bearing"]
