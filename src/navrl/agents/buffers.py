"""A rollout buffer for Dict observations that keeps its memory between rollouts.

SB3's ``DictRolloutBuffer`` allocates fresh zeroed arrays at every ``reset`` (after each update),
copies every observation twice on ``add`` (``np.array``, then into its slot) and replaces its
arrays by flattened copies on ``get``. With 256 robots, 32 steps and a 32 x 32 float patch that
is 32 MB of new memory per rollout, whose pages the kernel faults in and zeroes on first write
while the rollout runs. :class:`ReusedDictRolloutBuffer` allocates its observation arrays once,
writes each observation once, flattens into a second set of arrays that it also keeps, and turns
minibatches into tensors without a second copy (SB3's ``_get_samples`` indexes with an index
array, which already copies). Everything else (advantages, returns, sampling) is SB3's own code.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.buffers import DictRolloutBuffer
from stable_baselines3.common.type_aliases import DictRolloutBufferSamples


class ReusedDictRolloutBuffer(DictRolloutBuffer):
    """``DictRolloutBuffer`` whose observation memory is allocated once (see the module docstring)."""

    _steps: dict[str, np.ndarray]
    """(n_steps, n_envs, ...) per key: where ``add`` writes."""
    _flat: dict[str, np.ndarray]
    """(n_envs * n_steps, ...) per key: what ``get`` samples from."""

    def reset(self) -> None:
        if not hasattr(self, "_steps"):
            super().reset()
            self._steps = dict(self.observations)
            self._flat = {k: self.swap_and_flatten(v) for k, v in self._steps.items()}
            return
        big, self.obs_shape = self.obs_shape, {}  # let the base class reset only the small arrays
        try:
            super().reset()
        finally:
            self.obs_shape = big
        self.observations = dict(self._steps)

    def add(self, obs: dict[str, np.ndarray], *args: Any, **kwargs: Any) -> None:  # type: ignore[override]
        views = {}
        for key, value in obs.items():
            slot = self._steps[key][self.pos]
            slot[...] = np.reshape(value, slot.shape)
            views[key] = slot
        observations, self.observations = self.observations, {}  # the base class would copy them again
        try:
            super().add(views, *args, **kwargs)
        finally:
            self.observations = observations

    def get(self, batch_size: int | None = None) -> Generator[DictRolloutBufferSamples, None, None]:  # type: ignore[override]
        if not self.generator_ready:
            for key, steps in self._steps.items():
                flat = self._flat[key]
                flat.reshape(self.n_envs, self.buffer_size, *flat.shape[1:])[...] = steps.swapaxes(0, 1)
            # the base class flattens self.observations: hand it the flat arrays as (n, 1, ...) views
            self.observations = {k: v[:, None] for k, v in self._flat.items()}
        yield from super().get(batch_size)

    def to_torch(self, array: np.ndarray, copy: bool = True) -> th.Tensor:
        # only called on fresh arrays (fancy-indexed minibatches), so sharing their memory is safe
        return th.as_tensor(array, device=self.device)


__all__ = ["ReusedDictRolloutBuffer"]
