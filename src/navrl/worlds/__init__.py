"""Worlds: terrain heightmaps and their generators."""

from navrl.worlds.generators import (
    GaussianHillsConfig,
    ObstaclesConfig,
    PerlinConfig,
    TerrainConfig,
    add_obstacles,
    flatten_around,
    gaussian_hills,
    generate_terrain,
    perlin_fbm,
    seed000_full_resolution,
)
from navrl.worlds.terrain import Terrain

__all__ = [
    "GaussianHillsConfig",
    "ObstaclesConfig",
    "PerlinConfig",
    "Terrain",
    "TerrainConfig",
    "add_obstacles",
    "flatten_around",
    "gaussian_hills",
    "generate_terrain",
    "perlin_fbm",
    "seed000_full_resolution",
]
