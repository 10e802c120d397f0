"""Evaluation: run any policy on the same episodes and report the same metrics."""

from navrl.eval.evaluate import Evaluation, evaluate
from navrl.eval.records import EpisodeRecord, env_outcomes
from navrl.eval.runner import Policy, run_episodes, summarize
from navrl.eval.test_sets import TestSet, load_test_set

__all__ = [
    "EpisodeRecord",
    "Evaluation",
    "Policy",
    "TestSet",
    "env_outcomes",
    "evaluate",
    "load_test_set",
    "run_episodes",
    "summarize",
]
