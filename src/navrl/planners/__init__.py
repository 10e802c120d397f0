"""Planners: classical baselines behind one interface, ``act(obs, info) -> actions`` (batched)."""

from navrl.planners.bearing import BearingOnly, RandomPolicy

__all__ = ["BearingOnly", "RandomPolicy"]
