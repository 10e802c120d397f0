"""Tasks: reward and termination terms over batched state."""

from navrl.tasks.navigation import goal_reached, off_map, ring_crossing, ring_potential, tipped_over
from navrl.tasks.terms import RewardTerm, TaskState, TerminationTerm, compute_rewards, compute_terminations

__all__ = [
    "RewardTerm",
    "TaskState",
    "TerminationTerm",
    "compute_rewards",
    "compute_terminations",
    "goal_reached",
    "off_map",
    "ring_crossing",
    "ring_potential",
    "tipped_over",
]
