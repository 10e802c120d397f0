"""Evaluation: run any policy on the same episodes and report the same metrics."""

from navrl.eval.runner import EpisodeRecord, Policy, run_episodes, summarize

__all__ = ["EpisodeRecord", "Policy", "run_episodes", "summarize"]
