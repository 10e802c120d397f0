"""The single-env face: a :class:`gymnasium.Env` over a :class:`BatchedEnv` with one row.

It does not autoreset: when an episode ends, the caller resets, as the Gymnasium API says. The
episode's outcome (``is_success``, ``outcome``, ``episode_return``, ``episode_length``) is added to
the ``info`` of the step that ends it.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.batched_env import BatchedEnv, Obs


class SingleEnv(gym.Env):
    """Gymnasium env of one robot, backed by a batched env of ``num_envs == 1``."""

    def __init__(self, batched: BatchedEnv) -> None:
        if batched.num_envs != 1:
            raise ValueError(f"SingleEnv needs a batched env with num_envs == 1; got {batched.num_envs}")
        self.batched = batched
        batched.autoreset = False
        self.observation_space = batched.single_observation_space
        self.action_space = batched.single_action_space
        self.metadata = {k: v for k, v in batched.metadata.items() if k != "autoreset_mode"}
        self.render_mode = batched.render_mode

    @property  # type: ignore[misc]
    def np_random(self) -> np.random.Generator:
        return self.batched.np_random

    @property
    def _np_random(self) -> np.random.Generator | None:  # type: ignore[override]
        return self.batched._row_rngs[0] if self.batched._row_rngs else None

    @property
    def np_random_seed(self) -> int:
        return self.batched.seeds[0] if self.batched.seeds else -1

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Obs, dict[str, Any]]:
        obs, _ = self.batched.reset(seed=seed, options=options)
        return _row0(obs), self.batched._step_info(0)

    def step(self, action: Any) -> tuple[Obs, float, bool, bool, dict[str, Any]]:
        if not (isinstance(action, int | np.integer) and isinstance(self.action_space, gym.spaces.Discrete)):
            action = np.asarray(action)[None]  # an integer goes as it is: the batch's cheapest check takes it
        obs, reward, terminated, truncated, info = self.batched.step(action)
        out = self.batched._step_info(0)
        if "final_info" in info:
            out.update({k: _item(v[0]) for k, v in info["final_info"].items() if not k.startswith("_")})
        return _row0(obs), float(reward[0]), bool(terminated[0]), bool(truncated[0]), out

    def render(self) -> NDArray[np.uint8] | None:
        return self.batched.render()

    def close(self) -> None:
        self.batched.close()


def _row0(obs: Obs) -> Obs:
    if isinstance(obs, dict):
        return {k: v[0] for k, v in obs.items()}
    return obs[0]


def _item(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v
