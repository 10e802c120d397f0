"""Composed environments and their registration."""

from navrl.envs.registration import ENV_IDS, register_envs
from navrl.envs.rough_terrain import RoughTerrainConfig, RoughTerrainEnv

__all__ = ["ENV_IDS", "RoughTerrainConfig", "RoughTerrainEnv", "register_envs"]
