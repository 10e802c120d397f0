"""Policies by spec, planner or trained agent: what ``navrl eval --policy SPEC`` runs.

A spec is a planner's (``NAME[:ARG][@SENSING]``, e.g. ``ego-graph:5``, ``potential-field@zero``; see
:mod:`navrl.planners.registry`) or ``agent:PATH`` for a trained agent file, ``agent:NAME`` for a
shipped one (:mod:`navrl.agents.agent_file`; it runs with the sensing it was trained on).

This module sits above both ``planners`` and ``agents`` in the layers (``pyproject.toml``), so that
neither of those imports the other: every caller that takes a spec resolves it here.
"""

from __future__ import annotations

from typing import Any

from navrl.planners.registry import make_planner

AGENT_PREFIX = "agent:"


def make_policy(spec: str, seed: int = 0) -> tuple[Any, str]:
    """The policy a spec names and the sensing to run it with (``seed``: the random planner's)."""
    if spec.startswith(AGENT_PREFIX):
        import torch

        from navrl.agents.agent_file import AgentPolicy  # torch and SB3: only where an agent is named

        # an agent acts on batches of a few hundred rows: a second torch thread only contends (262 s ->
        # 33 s for one agent on rough-terrain-val with the machine loaded, issue 15)
        torch.set_num_threads(1)
        agent = AgentPolicy(spec.removeprefix(AGENT_PREFIX))
        return agent, agent.sensing
    return make_planner(spec, seed)


__all__ = ["AGENT_PREFIX", "make_policy"]
