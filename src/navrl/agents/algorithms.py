"""The algorithm registry: SB3 and sb3-contrib algorithms by name, open to navrl's own.

``register_algorithm("rainbow", Rainbow, off_policy=True)`` adds one; every entry trains,
checkpoints and resumes the same way (``learn``, ``save``, ``load``, replay buffers where the
algorithm has one).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class AlgorithmEntry:
    cls: Any
    off_policy: bool
    """Has a replay buffer (checkpointed beside the model)."""
    discrete_only: bool = False
    continuous_only: bool = False
    recurrent: bool = False
    """``predict`` takes and returns a state, and ``episode_start`` (the LSTM policies)."""


ALGORITHMS: dict[str, AlgorithmEntry] = {}


def register_algorithm(
    name: str,
    cls: Any,
    *,
    off_policy: bool,
    discrete_only: bool = False,
    continuous_only: bool = False,
    recurrent: bool = False,
) -> None:
    if name in ALGORITHMS and ALGORITHMS[name].cls is not cls:
        raise ValueError(f"algorithm {name!r} is already registered to {ALGORITHMS[name].cls.__name__}")
    ALGORITHMS[name] = AlgorithmEntry(cls, off_policy, discrete_only, continuous_only, recurrent)


def _register_builtin() -> None:
    from sb3_contrib import RecurrentPPO
    from stable_baselines3 import A2C, DQN, PPO, SAC

    from navrl.agents.dagger import DAgger
    from navrl.agents.rainbow import Rainbow
    from navrl.agents.rainbow_lstm import RainbowLSTM

    register_algorithm("ppo", PPO, off_policy=False)
    register_algorithm("a2c", A2C, off_policy=False)
    register_algorithm("dqn", DQN, off_policy=True, discrete_only=True)
    register_algorithm("sac", SAC, off_policy=True, continuous_only=True)
    register_algorithm("recurrent-ppo", RecurrentPPO, off_policy=False, recurrent=True)
    register_algorithm("rainbow", Rainbow, off_policy=True, discrete_only=True)
    register_algorithm("rainbow-lstm", RainbowLSTM, off_policy=True, discrete_only=True, recurrent=True)
    register_algorithm("dagger", DAgger, off_policy=False, discrete_only=True)  # imitation of a planner


def get_algorithm(name: str) -> AlgorithmEntry:
    if not ALGORITHMS:
        _register_builtin()
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}; known: {', '.join(sorted(ALGORITHMS))}")
    return ALGORITHMS[name]
