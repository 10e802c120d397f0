"""The batched core: base env class, faces, configuration helpers."""

from navrl.core.batched_env import BatchedEnv
from navrl.core.config import build, check_choice, check_interval, check_range, replace, to_dict
from navrl.core.single import SingleEnv

__all__ = [
    "BatchedEnv",
    "SingleEnv",
    "build",
    "check_choice",
    "check_interval",
    "check_range",
    "replace",
    "to_dict",
]
