"""Planners: classical baselines behind one interface, ``act(obs, info) -> actions`` (batched)."""

from navrl.planners.bearing import BearingOnly, RandomPolicy
from navrl.planners.registry import PLANNERS, make_planner, parse_spec

__all__ = ["PLANNERS", "BearingOnly", "RandomPolicy", "make_planner", "parse_spec"]
