"""Robots: motion models and their attitude on a world."""

from navrl.robots.grid_yaw import ACTION_NAMES, GridYawVehicleConfig, attitude, next_pose, wrap_angle

__all__ = ["ACTION_NAMES", "GridYawVehicleConfig", "attitude", "next_pose", "wrap_angle"]
