"""navrl: deep reinforcement learning for navigation of mobile robots in unknown environments.

``import navrl`` registers the environments with Gymnasium (``gymnasium.make("navrl/RoughTerrain-v0")``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from navrl.core.batched_env import BatchedEnv
from navrl.envs.registration import ENV_IDS, register_envs

__version__ = "0.1.0"
__all__ = ["ENV_IDS", "BatchedEnv", "__version__", "make_sb3_vec", "make_vec"]

register_envs()


def make_vec(id: str, num_envs: int = 1, **options: Any) -> BatchedEnv:
    """The batched env of ``id`` with ``num_envs`` robots: a Gymnasium ``VectorEnv`` (same-step autoreset)."""
    env = gym.make_vec(id, num_envs=num_envs, vectorization_mode="vector_entry_point", **options)
    assert isinstance(env, BatchedEnv)
    return env


def make_sb3_vec(id: str, num_envs: int = 1, **options: Any) -> Any:
    """The batched env of ``id`` as a Stable-Baselines3 ``VecEnv`` (imports SB3 on first use)."""
    from navrl.core.sb3 import SB3VecEnv

    return SB3VecEnv(make_vec(id, num_envs=num_envs, **options))
