"""Reward and termination terms (re-exported from :mod:`navrl.core.terms`, where the composed env's loop uses them)."""

from navrl.core.terms import RewardTerm, TaskState, TerminationTerm, compute_rewards, compute_terminations

__all__ = ["RewardTerm", "TaskState", "TerminationTerm", "compute_rewards", "compute_terminations"]
