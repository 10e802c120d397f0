"""Planners: classical baselines behind one interface, ``act(obs, info) -> actions`` (batched).

Each declares what it reads per env (``reads``, :class:`Reads`) and whether it sees the whole map (``privileged``).
"""

from navrl.planners.astar import AStar, AStarConfig
from navrl.planners.bearing import BearingOnly, RandomPolicy
from navrl.planners.ego_graph import EgoGraph, EgoGraphConfig
from navrl.planners.greedy import Greedy, GreedyConfig
from navrl.planners.potential_field import PotentialField, PotentialFieldConfig
from navrl.planners.reads import Reads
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
    "Reads",
    "make_planner",
    "parse_spec",
]
