"""Replay for the Rainbow agents: the sum tree, the prioritised n-step and sequence buffers, the C51 projection.

The buffers store one transition per env row and step as SB3's buffers do (they subclass SB3's
``ReplayBuffer`` / ``DictReplayBuffer``); priorities live in a numpy :class:`SumTree` over the flat
(step, env) slots.

- :class:`PrioritizedNStepReplayBuffer` (and its Dict twin), for :class:`~navrl.agents.rainbow.Rainbow`:
  n-step returns computed at sampling time (SB3's ``NStepReplayBuffer`` algorithm, which stops
  at terminations, truncations and the write position), proportional prioritised sampling with
  importance weights.
- :class:`SequenceReplayBuffer` (and its Dict twin), for :class:`~navrl.agents.rainbow_lstm.RainbowLSTM`:
  the LSTM state stored with each step, whole sequences sampled with per-sequence priorities (R2D2).
- :func:`project_distribution`: C51's projection of sampled ``r + discount * z`` targets onto the support.

Saved models and replay buffers name the buffer classes by the module they were written from:
``navrl.agents.rainbow`` and ``navrl.agents.rainbow_lstm`` import them, so files pickled before
this module existed (the shipped Rainbow-LSTM agents name ``navrl.agents.rainbow_lstm.SequenceReplayBuffer``)
load unchanged.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import torch as th
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.type_aliases import (
    DictReplayBufferSamples,
    PyTorchObs,
    ReplayBufferSamples,
)
from stable_baselines3.common.vec_env import VecNormalize

# --------------------------------------------------------------------------- distributional maths


def project_distribution(
    next_probs: th.Tensor, rewards: th.Tensor, not_done_discounts: th.Tensor, support: th.Tensor
) -> th.Tensor:
    """Project ``r + discount * z`` onto the fixed ``support`` (C51, Bellemare et al. 2017, Alg. 1).

    :param next_probs: (batch, n_atoms) probabilities of the next state's chosen action.
    :param rewards: (batch, 1) (n-step) returns.
    :param not_done_discounts: (batch, 1) ``(1 - done) * gamma ** k``; 0 where the episode ended.
    :param support: (n_atoms,) evenly spaced atoms from ``v_min`` to ``v_max``.
    :return: (batch, n_atoms) target probabilities on ``support``.
    """
    n_atoms = support.shape[0]
    v_min, v_max = float(support[0]), float(support[-1])
    delta_z = (v_max - v_min) / (n_atoms - 1)
    tz = (rewards + not_done_discounts * support.unsqueeze(0)).clamp(v_min, v_max)  # (batch, n_atoms)
    b = (tz - v_min) / delta_z
    lower = b.floor().long()
    upper = b.ceil().long()
    # an atom that lands exactly on the support would give its mass to neither neighbour
    lower = th.where((upper > 0) & (lower == upper), lower - 1, lower)
    upper = th.where((lower < n_atoms - 1) & (lower == upper), upper + 1, upper)
    target = th.zeros_like(next_probs)
    target.scatter_add_(1, lower, next_probs * (upper.float() - b))
    target.scatter_add_(1, upper, next_probs * (b - lower.float()))
    return target


# --------------------------------------------------------------------------- prioritised replay


class SumTree:
    """A binary sum-tree over ``capacity`` non-negative priorities, vectorised over batches.

    Leaves live at ``[size, 2 * size)`` of one array (``size`` = ``capacity`` rounded up to a power
    of two); each inner node holds the sum of its two children, so the root ``tree[1]`` is the total.
    """

    def __init__(self, capacity: int) -> None:
        if capacity < 1:
            raise ValueError(f"SumTree.capacity must be >= 1; got {capacity}")
        self.capacity = capacity
        self.size = 1 << max(0, math.ceil(math.log2(capacity)))
        self.depth = int(math.log2(self.size))
        self.tree = np.zeros(2 * self.size, dtype=np.float64)

    @property
    def total(self) -> float:
        return float(self.tree[1])

    def get(self, indices: np.ndarray) -> np.ndarray:
        """The priorities of leaves ``indices``."""
        return self.tree[np.asarray(indices) + self.size]

    def set(self, indices: np.ndarray, priorities: np.ndarray) -> None:
        """Set leaves ``indices`` to ``priorities`` and refresh their ancestors."""
        indices = np.asarray(indices, dtype=np.int64)
        priorities = np.broadcast_to(np.asarray(priorities, dtype=np.float64), indices.shape)
        if np.any(priorities < 0) or not np.all(np.isfinite(priorities)):
            raise ValueError("SumTree priorities must be finite and >= 0")
        nodes = indices + self.size
        self.tree[nodes] = priorities  # with repeated indices the last one wins, as for a loop
        nodes = np.unique(nodes // 2)
        while nodes[0] >= 1:
            self.tree[nodes] = self.tree[2 * nodes] + self.tree[2 * nodes + 1]
            if nodes[0] == 1:
                break
            nodes = np.unique(nodes // 2)

    def find(self, values: np.ndarray) -> np.ndarray:
        """For each value in ``[0, total)`` the leaf whose prefix-sum interval contains it."""
        values = np.array(values, dtype=np.float64)
        nodes = np.ones(values.shape, dtype=np.int64)
        for _ in range(self.depth):
            left = 2 * nodes
            left_sum = self.tree[left]
            go_right = values >= left_sum
            values = np.where(go_right, values - left_sum, values)
            nodes = np.where(go_right, left + 1, left)
        return np.minimum(nodes - self.size, self.capacity - 1)

    def sample(self, batch_size: int, rng: np.random.Generator | None = None) -> np.ndarray:
        """``batch_size`` leaves drawn proportionally to priority, one per equal slice of the total."""
        if self.total <= 0:
            raise ValueError("SumTree.sample needs a positive total priority")
        rng = rng if rng is not None else np.random.default_rng()
        bounds = np.linspace(0.0, self.total, batch_size + 1)
        values = rng.uniform(bounds[:-1], bounds[1:])
        leaves = self.find(np.minimum(values, np.nextafter(self.total, 0)))
        # float round-off may land on an empty leaf: move those to a leaf that has mass
        empty = self.get(leaves) <= 0
        if np.any(empty):
            leaves[empty] = self.find(rng.uniform(0, self.total, int(empty.sum())) * (1 - 1e-9))
        return leaves


class PrioritizedStorage:
    """Proportional priorities over SB3's flat (step, env) replay slots, for the buffer mixins here.

    ``prioritized=False`` keeps no tree: sampling is uniform and :meth:`update_priorities` a no-op.
    """

    buffer_size: int
    n_envs: int
    pos: int
    full: bool
    device: th.device
    observations: Any
    next_observations: Any
    actions: np.ndarray
    rewards: np.ndarray
    dones: np.ndarray
    timeouts: np.ndarray

    def _init_priority_tree(self, prioritized: bool, alpha: float) -> None:
        if getattr(self, "optimize_memory_usage", False):  # both mixins read next observations from their own slots
            raise ValueError(f"{type(self).__name__} does not support optimize_memory_usage=True")
        if alpha < 0:
            raise ValueError(f"alpha must be >= 0; got {alpha}")
        self.prioritized = prioritized
        self.alpha = alpha
        self.beta = 0.4
        """Importance-sampling exponent; the algorithm anneals it to 1."""
        self.max_priority = 1.0
        self.tree = SumTree(self.buffer_size * self.n_envs) if prioritized else None

    def update_priorities(self, tree_indices: np.ndarray, priorities: np.ndarray) -> None:
        """Set the sampled slots' priorities to ``priorities`` (e.g. their losses), raised to alpha."""
        if self.tree is None:
            return
        priorities = np.asarray(priorities, dtype=np.float64) + 1e-6
        self.max_priority = max(self.max_priority, float(priorities.max()))
        self.tree.set(tree_indices, priorities**self.alpha)


class PrioritizedNStepMixin(PrioritizedStorage):
    """n-step returns and proportional prioritised sampling over SB3's (step, env) storage."""

    def __init__(
        self,
        *args: Any,
        n_steps: int = 3,
        gamma: float = 0.99,
        prioritized: bool = True,
        alpha: float = 0.5,
        **kwargs: Any,
    ) -> None:
        """SB3's buffer arguments, then the steps per return, the discount, prioritised sampling
        on / off and the priority exponent."""
        super().__init__(*args, **kwargs)
        if n_steps < 1:
            raise ValueError(f"n_steps must be >= 1; got {n_steps}")
        if not 0.0 <= gamma <= 1.0:
            raise ValueError(f"gamma must be in [0, 1]; got {gamma}")
        self.n_steps = n_steps
        self.gamma = gamma
        self._init_priority_tree(prioritized, alpha)
        self.last_tree_indices: np.ndarray | None = None
        self.last_weights: th.Tensor | None = None

    def add(self, *args: Any, **kwargs: Any) -> None:
        pos = self.pos
        super().add(*args, **kwargs)  # type: ignore[misc]
        self._after_add(pos)

    def _after_add(self, pos: int) -> None:
        if self.tree is not None:  # new transitions: the largest priority seen, so each is replayed soon
            slots = pos * self.n_envs + np.arange(self.n_envs)
            self.tree.set(slots, self.max_priority**self.alpha)

    def _draw(self, batch_size: int) -> tuple[np.ndarray, np.ndarray, th.Tensor]:
        """(step rows, env columns, importance weights) of one batch."""
        upper = self.buffer_size if self.full else self.pos
        if self.tree is None:
            rows = np.random.randint(0, upper, size=batch_size)  # noqa: NPY002 (SB3 seeds the global generator)
            envs = np.random.randint(0, self.n_envs, size=batch_size)  # noqa: NPY002
            self.last_tree_indices = rows * self.n_envs + envs
            weights = th.ones(batch_size, device=self.device)
        else:
            leaves = self.tree.sample(batch_size, np.random.default_rng(np.random.randint(2**31)))  # noqa: NPY002
            rows, envs = np.divmod(leaves, self.n_envs)
            self.last_tree_indices = leaves
            probs = self.tree.get(leaves) / self.tree.total
            w = (upper * self.n_envs * probs) ** (-self.beta)
            weights = th.as_tensor(w / w.max(), dtype=th.float32, device=self.device)
        self.last_weights = weights
        return rows, envs, weights

    def _nstep(
        self, rows: np.ndarray, envs: np.ndarray, env: VecNormalize | None
    ) -> tuple[Any, Any, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(obs, next obs after k <= n steps, actions, returns, dones, gamma ** k) for the chosen slots."""
        n = self.n_steps
        # the newest row ends every n-step window: the next one holds the oldest data once full
        last = (self.pos - 1) % self.buffer_size
        saved = self.timeouts[last].copy()
        self.timeouts[last] = np.logical_or(saved, np.logical_not(self.dones[last]))
        try:
            idx = (rows[:, None] + np.arange(n)[None, :]) % self.buffer_size  # (batch, n)
            rewards = self._normalize_reward(self.rewards[idx, envs[:, None]], env)  # type: ignore[attr-defined]
            ended = np.logical_or(self.dones[idx, envs[:, None]], self.timeouts[idx, envs[:, None]])
            stop = np.where(ended.any(axis=1), ended.argmax(axis=1), n - 1)  # (batch,)
            mask = np.arange(n)[None, :] <= stop[:, None]
            discounts = (self.gamma ** mask.sum(axis=1, keepdims=True)).astype(np.float32)
            returns = (rewards * self.gamma ** np.arange(n, dtype=np.float32)[None, :] * mask).sum(1, keepdims=True)
            end_rows = (rows + stop) % self.buffer_size
            dones = self.dones[end_rows, envs][:, None].astype(np.float32)
            dones *= 1.0 - self.timeouts[end_rows, envs][:, None].astype(np.float32)
        finally:
            self.timeouts[last] = saved
        obs = self._take(self.observations, rows, envs, env)
        next_obs = self._take(self.next_observations, end_rows, envs, env)
        return obs, next_obs, self.actions[rows, envs], returns.astype(np.float32), dones, discounts

    def _take(self, store: Any, rows: np.ndarray, envs: np.ndarray, env: VecNormalize | None) -> Any:
        if isinstance(store, dict):
            return self._normalize_obs({k: v[rows, envs] for k, v in store.items()}, env)  # type: ignore[attr-defined]
        return self._normalize_obs(store[rows, envs], env)  # type: ignore[attr-defined]


class PrioritizedNStepReplayBuffer(PrioritizedNStepMixin, ReplayBuffer):
    """SB3 ``ReplayBuffer`` with n-step returns and optional proportional prioritised replay.

    ``sample`` returns ``ReplayBufferSamples`` whose ``discounts`` are ``gamma ** k`` (k <= n_steps,
    shorter where the episode ended); the importance weights and the sampled slots of the last
    batch are in ``last_weights`` and ``last_tree_indices`` (for :meth:`update_priorities`).
    """

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> ReplayBufferSamples:
        rows, envs, _ = self._draw(batch_size)
        obs, next_obs, actions, returns, dones, discounts = self._nstep(rows, envs, env)
        return ReplayBufferSamples(
            observations=self.to_torch(obs),
            actions=self.to_torch(actions),
            next_observations=self.to_torch(next_obs),
            dones=self.to_torch(dones),
            rewards=self.to_torch(returns),
            discounts=self.to_torch(discounts),
        )


class PrioritizedNStepDictReplayBuffer(PrioritizedNStepMixin, DictReplayBuffer):
    """:class:`PrioritizedNStepReplayBuffer` for Dict observations (on SB3's ``DictReplayBuffer``)."""

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> DictReplayBufferSamples:  # type: ignore[override]
        rows, envs, _ = self._draw(batch_size)
        obs, next_obs, actions, returns, dones, discounts = self._nstep(rows, envs, env)
        return DictReplayBufferSamples(
            observations={k: self.to_torch(v) for k, v in obs.items()},
            actions=self.to_torch(actions),
            next_observations={k: self.to_torch(v) for k, v in next_obs.items()},
            dones=self.to_torch(dones),
            rewards=self.to_torch(returns),
            discounts=self.to_torch(discounts),
        )


# --------------------------------------------------------------------------- sequence replay


class SequenceSamples(NamedTuple):
    """A batch of ``batch`` sequences of ``time`` steps; arrays are (time, batch, ...)."""

    observations: PyTorchObs
    actions: th.Tensor
    rewards: th.Tensor
    terminated: th.Tensor
    """1 where the episode terminated at this step (bootstrap 0), 0 for truncations."""
    ended: th.Tensor
    """1 where the episode ended (terminated or truncated) at this step."""
    episode_starts: th.Tensor
    """1 where a step starts an episode (after an end inside the sequence)."""
    state: tuple[th.Tensor, th.Tensor]
    """Stored LSTM state before the first step, each (batch, hidden)."""
    weights: th.Tensor
    """(batch,) importance weights."""
    indices: np.ndarray
    """(batch,) flat slots of the first steps, for :meth:`SequenceReplayBuffer.update_priorities`."""
    rows: np.ndarray
    """(time, batch) buffer rows of the steps (with ``cols``: :meth:`SequenceReplayBuffer.next_observations_at`)."""
    cols: np.ndarray
    """(time, batch) env columns of the steps."""


class SequenceMixin(PrioritizedStorage):
    """Stored LSTM states and prioritised sampling of whole sequences over SB3's (step, env) storage.

    Slot ``row * n_envs + env`` of the sum-tree stands for the sequence that starts at ``row`` in
    column ``env``; it has mass only while that sequence is complete and older than the write
    position (the newest ``seq_len - 1`` rows have none).
    """

    def __init__(
        self,
        *args: Any,
        seq_len: int = 24,
        lstm_hidden_size: int = 64,
        prioritized: bool = True,
        alpha: float = 0.6,
        **kwargs: Any,
    ) -> None:
        """SB3's buffer arguments, then the sequence length (stored rows per sample), the LSTM width,
        prioritised sampling on / off and the priority exponent."""
        super().__init__(*args, **kwargs)
        if seq_len < 1 or seq_len > self.buffer_size:
            raise ValueError(
                f"sequence length ({seq_len} stored steps: burn_in + sequence_length + 1) must be in [1, buffer rows "
                f"{self.buffer_size}]; raise buffer_size or shorten the sequences"
            )
        self.seq_len = seq_len
        self._init_priority_tree(prioritized, alpha)
        self.rows_written = 0
        shape = (self.buffer_size, self.n_envs, lstm_hidden_size)
        self.states_h = np.zeros(shape, dtype=np.float32)
        self.states_c = np.zeros(shape, dtype=np.float32)
        self.pending_state: tuple[np.ndarray, np.ndarray] | None = None
        """The LSTM state before the observation of the next ``add``; set by the algorithm."""

    def add(self, *args: Any, **kwargs: Any) -> None:
        pos = self.pos
        super().add(*args, **kwargs)  # type: ignore[misc]
        self._store_state(pos)

    def _slots(self, row: int) -> np.ndarray:
        return row * self.n_envs + np.arange(self.n_envs)

    def _store_state(self, pos: int) -> None:
        if self.pending_state is None:
            raise RuntimeError("SequenceReplayBuffer.add needs pending_state (the LSTM state) set before each add")
        self.states_h[pos], self.states_c[pos] = self.pending_state
        self.pending_state = None
        self.rows_written += 1
        if self.tree is not None:
            self.tree.set(self._slots(pos), np.zeros(self.n_envs))  # the newest row starts no complete sequence
            if self.rows_written >= self.seq_len:
                self.tree.set(self._slots((pos - self.seq_len + 1) % self.buffer_size), self.max_priority**self.alpha)

    @property
    def n_sequences(self) -> int:
        """Complete sequences per env column."""
        rows = self.buffer_size if self.full else self.pos
        return max(rows - self.seq_len + 1, 0)

    def sample_sequences(self, batch_size: int, env: VecNormalize | None = None) -> SequenceSamples:
        if self.n_sequences < 1:
            raise ValueError(
                f"the buffer holds no complete sequence of {self.seq_len} steps yet (raise learning_starts)"
            )
        newest = (self.pos - 1) % self.buffer_size
        if self.tree is None:
            ages = np.random.randint(self.seq_len - 1, self.seq_len - 1 + self.n_sequences, size=batch_size)  # noqa: NPY002
            starts = (newest - ages) % self.buffer_size
            envs = np.random.randint(0, self.n_envs, size=batch_size)  # noqa: NPY002
            indices = starts * self.n_envs + envs
            weights = th.ones(batch_size, device=self.device)
        else:
            indices = self.tree.sample(batch_size, np.random.default_rng(np.random.randint(2**31)))  # noqa: NPY002
            starts, envs = np.divmod(indices, self.n_envs)
            probs = self.tree.get(indices) / self.tree.total
            w = (self.n_sequences * self.n_envs * probs) ** (-self.beta)
            weights = th.as_tensor(w / w.max(), dtype=th.float32, device=self.device)
        rows = (starts[None, :] + np.arange(self.seq_len)[:, None]) % self.buffer_size  # (time, batch)
        cols = np.broadcast_to(envs[None, :], rows.shape)
        dones = self.dones[rows, cols].astype(np.float32)
        timeouts = self.timeouts[rows, cols].astype(np.float32)
        ended = np.maximum(dones, timeouts)
        episode_starts = np.zeros_like(ended)
        episode_starts[1:] = ended[:-1]
        to = self.to_torch  # type: ignore[attr-defined]
        return SequenceSamples(
            observations=self._take(self.observations, rows, cols, env),
            actions=to(self.actions[rows, cols].reshape(rows.shape)).long(),
            rewards=to(self._normalize_reward(self.rewards[rows, cols], env)),  # type: ignore[attr-defined]
            terminated=to(dones * (1.0 - timeouts)),
            ended=to(ended),
            episode_starts=to(episode_starts),
            state=(to(self.states_h[starts, envs]), to(self.states_c[starts, envs])),
            weights=weights,
            indices=indices,
            rows=rows,
            cols=cols,
        )

    def next_observations_at(self, rows: np.ndarray, cols: np.ndarray, env: VecNormalize | None = None) -> PyTorchObs:
        """The stored next observations of steps (``rows``, ``cols``): a truncated episode's last one."""
        return self._take(self.next_observations, rows, cols, env)

    def _take(self, store: Any, rows: np.ndarray, cols: np.ndarray, env: VecNormalize | None) -> PyTorchObs:
        to = self.to_torch  # type: ignore[attr-defined]
        if isinstance(store, dict):
            return {k: to(v) for k, v in self._normalize_obs({k: v[rows, cols] for k, v in store.items()}, env).items()}  # type: ignore[attr-defined]
        return to(self._normalize_obs(store[rows, cols], env))  # type: ignore[attr-defined]

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> Any:
        raise TypeError("SequenceReplayBuffer samples whole sequences: use sample_sequences")


class SequenceReplayBuffer(SequenceMixin, ReplayBuffer):
    """SB3 ``ReplayBuffer`` plus stored LSTM states and (prioritised) sequence sampling."""


class DictSequenceReplayBuffer(SequenceMixin, DictReplayBuffer):
    """:class:`SequenceReplayBuffer` for Dict observations (on SB3's ``DictReplayBuffer``)."""


__all__ = [
    "DictSequenceReplayBuffer",
    "PrioritizedNStepDictReplayBuffer",
    "PrioritizedNStepMixin",
    "PrioritizedNStepReplayBuffer",
    "PrioritizedStorage",
    "SequenceMixin",
    "SequenceReplayBuffer",
    "SequenceSamples",
    "SumTree",
    "project_distribution",
]
