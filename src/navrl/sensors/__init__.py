"""Sensors: what a robot perceives of its world."""

from navrl.sensors.elevation_patch import ElevationPatchConfig, sample_patch
from navrl.sensors.goal import goal_bearing

__all__ = ["ElevationPatchConfig", "goal_bearing", "sample_patch"]
