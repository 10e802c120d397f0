"""The Stable-Baselines3 face: a ``VecEnv`` over a :class:`BatchedEnv`, no copies of single envs.

SB3 expects same-step autoreset: the observation returned for a finished row is already the
first one of its next episode, and the last observation of the finished episode is in
``infos[i]["terminal_observation"]``; ``infos[i]["TimeLimit.truncated"]`` tells a time-out from
a real termination, and ``infos[i]["episode"] = {"r", "l", "t"}`` and ``infos[i]["is_success"]``
feed SB3's episode logging, as its ``Monitor`` would. ``seed(s)`` followed by ``reset()`` seeds
row i with ``s + i`` (SB3's rule, and navrl's).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from navrl.core.batched_env import BatchedEnv


class SB3VecEnv(VecEnv):
    """SB3 ``VecEnv`` whose rows are the rows of one :class:`BatchedEnv`."""

    def __init__(self, batched: BatchedEnv) -> None:
        self.batched = batched
        batched.autoreset = True
        self._actions: NDArray[Any] | None = None
        self._t0 = time.time()
        super().__init__(batched.num_envs, batched.single_observation_space, batched.single_action_space)

    def reset(self) -> VecEnvObs:
        seed: list[int] | None = None
        if any(s is not None for s in self._seeds):
            if any(s is None for s in self._seeds):
                raise ValueError("SB3VecEnv.reset: either every row or no row must have a seed")
            seed = [int(s) for s in self._seeds if s is not None]
        options = self._options[0] if self._options and self._options[0] else None
        obs, _ = self.batched.reset(seed=seed, options=options)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        """Checks ``actions`` now (``None``, a batch of the wrong shape, strings, ...: a ``ValueError`` naming
        the action and the space, as ``step`` gives), so ``step_wait`` never runs a batch it cannot step."""
        self._actions = None
        self._actions = self.batched._check_actions(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        obs, reward, terminated, truncated, info = self.batched.step(self._actions)
        self._actions = None
        done = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if done.any():
            final = info["final_info"]
            final_obs = info["final_obs"]
            now = round(time.time() - self._t0, 6)
            for i in np.flatnonzero(done):
                d = infos[i]
                d["terminal_observation"] = final_obs[i]
                d["TimeLimit.truncated"] = bool(truncated[i])
                d["episode"] = {
                    "r": float(final["episode_return"][i]),
                    "l": int(final["episode_length"][i]),
                    "t": now,
                }
                for k, v in final.items():
                    if not k.startswith("_") and k not in ("episode_return", "episode_length"):
                        d[k] = v[i].item() if isinstance(v[i], np.generic) else v[i].copy()
        return obs, reward.astype(np.float32), done, infos

    def close(self) -> None:
        self.batched.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [self.batched.render()]

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        return list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.batched, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.batched, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        method = getattr(self.batched, method_name)
        result = method(*method_args, **method_kwargs)
        return [result for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def _get_indices(self, indices: VecEnvIndices) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices
