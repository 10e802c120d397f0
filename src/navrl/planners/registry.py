"""Planners by name, for the command line and policy specs: ``"ego-graph:5"``, ``"a-star"``.

A spec is ``NAME`` or ``NAME:ARG``; the one argument a planner takes is named in its entry.
Specs that may also name a trained agent (``agent:PATH``, ``agent:NAME``) are resolved one layer up,
by :func:`navrl.policies.make_policy`: planners do not import agents.
Each entry also names the sensing input the planner is the counterpart of (seed 000's pairing).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class PlannerEntry:
    target: str
    """``module:Class`` of the planner."""
    sensing: str
    """The sensing input it corresponds to (its default when a spec does not name one)."""
    arg: str | None = None
    """Config field set by ``NAME:ARG`` (converted to int), if any."""
    default_arg: int | None = None
    sensing_by_arg: tuple[tuple[int, str], ...] = ()
    """Sensing counterparts that depend on the argument (ego-graph depth 1: immediate range)."""


PLANNERS: dict[str, PlannerEntry] = {
    "bearing-only": PlannerEntry("navrl.planners.bearing:BearingOnly", "zero"),
    "random": PlannerEntry("navrl.planners.bearing:RandomPolicy", "zero"),
    "potential-field": PlannerEntry("navrl.planners.potential_field:PotentialField", "zero"),
    "ego-graph": PlannerEntry(
        "navrl.planners.ego_graph:EgoGraph",
        "local-ahead",
        arg="depth",
        default_arg=5,
        sensing_by_arg=((1, "immediate"),),
    ),
    "greedy": PlannerEntry("navrl.planners.greedy:Greedy", "zero"),
    "a-star": PlannerEntry("navrl.planners.astar:AStar", "zero"),
    "dwa": PlannerEntry("navrl.planners.dwa:DWA", "lidar-100"),  # navrl/LidarNav-v0, lidar returns only
    # navrl/IndoorExplore-v0 (seed 001): Yamauchi's frontier exploration on the drone's own map, and random primitives
    "frontier": PlannerEntry("navrl.planners.frontier:FrontierExplorer", "O1"),
    "random-explorer": PlannerEntry("navrl.planners.frontier:RandomExplorer", "O1"),
    # navrl/WaypointExplore-v0 (seed 004): its random walk (random-walk:SIGMA, a variance) and a frontier planner
    "random-walk": PlannerEntry("navrl.planners.waypoint_explorers:RandomWalk", "map", arg="sigma", default_arg=20),
    "waypoint-frontier": PlannerEntry("navrl.planners.waypoint_explorers:FrontierPlanner", "map"),
    # navrl/WaypointNav3D-v0 (seed 004): privileged A* on the true voxel grid, and the depth-only reactive navigator
    "waypoint-a-star": PlannerEntry("navrl.planners.waypoint_baselines:WaypointAStar", "depth"),
    "waypoint-reactive": PlannerEntry("navrl.planners.waypoint_baselines:ReactiveNavigator", "depth"),
}


def parse_spec(spec: str) -> tuple[str, int | None, str | None]:
    """``NAME[:ARG][@SENSING]`` -> (name, arg, sensing)."""
    body, _, sensing = spec.partition("@")
    name, _, arg = body.partition(":")
    if name not in PLANNERS:
        raise ValueError(f"unknown planner {name!r} in policy spec {spec!r}; known: {', '.join(PLANNERS)}")
    entry = PLANNERS[name]
    if arg and entry.arg is None:
        raise ValueError(f"planner {name!r} takes no argument; got {spec!r}")
    if arg and not arg.isdigit():
        raise ValueError(f"the argument of {name!r} ({entry.arg}) must be a positive integer; got {arg!r}")
    return name, int(arg) if arg else entry.default_arg, sensing or None


def make_planner(spec: str, seed: int = 0) -> tuple[Any, str]:
    """The planner a spec names and the sensing to run it with."""
    if spec.startswith("agent:"):
        raise ValueError(f"{spec!r} names a trained agent, not a planner: resolve it with navrl.policies.make_policy")
    name, arg, sensing = parse_spec(spec)
    entry = PLANNERS[name]
    module, _, cls_name = entry.target.partition(":")
    cls = getattr(importlib.import_module(module), cls_name)
    if name in ("random", "random-explorer"):
        planner = cls(seed=seed)
    elif entry.arg is not None:
        config_cls = getattr(importlib.import_module(module), f"{cls_name}Config")
        planner = cls(config_cls(**{entry.arg: arg}))
    else:
        planner = cls()
    if entry.arg is not None:
        planner.name = f"{name}:{arg}"
    return planner, sensing or dict(entry.sensing_by_arg).get(arg, entry.sensing)  # type: ignore[arg-type]
