"""Mapping: what the robots have seen, accumulated from their sensors (the :class:`~navrl.core.parts.Map` parts)."""

from navrl.mapping.occupancy2d import OccupancyGrid2D, OccupancyGrid2DConfig
from navrl.mapping.voxel3d import VoxelMap3D, VoxelMapConfig

__all__ = ["OccupancyGrid2D", "OccupancyGrid2DConfig", "VoxelMap3D", "VoxelMapConfig"]
