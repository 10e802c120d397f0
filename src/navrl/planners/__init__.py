"""Planners: classical baselines behind one interface, ``act(obs, info) -> actions`` (batched)."""

from navrl.planners.astar import AStar, AStarConfig
from navrl.planners.bearing import BearingOnly, RandomPolicy
from navrl.planners.ego_graph import EgoGraph, EgoGraphConfig
from navrl.planners.greedy import Greedy, GreedyConfig
from navrl.planners.potential_field import PotentialField, PotentialFieldConfig
from navrl.planners.registry import PLANNERS, make_planner, parse_spec

__all__ = [
    "PLANNERS",
    "AStar",
    "AStarConfig",
    "BearingOnly",
    "EgoGraph",
    "EgoGraphConfig",
    "Greedy",
    "GreedyConfig",
    "PotentialField",
    "PotentialFieldConfig",
    "RandomPolicy",
    "make_planner",
    "parse_spec",
]
