"""Agents: the algorithm registry, hyper-parameter presets, training, saved agents, feature extractors.

Import the submodules (``navrl.agents.train``, ``navrl.agents.agent_file``, ...): this package
imports nothing itself, so ``import navrl`` stays free of torch.
"""
