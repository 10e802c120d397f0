"""DAgger (Ross, Gordon and Bagnell 2011): a policy network learns to act like a planner on its own states.

The *teacher* is any navrl policy that acts from ``planner_info`` (a classical planner such as the
frontier explorer of ``navrl/IndoorExplore-v0``, or a trained agent); the *student* is an SB3
actor-critic policy on the env's observations only, so the result is an ordinary agent file that
``navrl eval``, ``navrl export`` and ONNX take as they take PPO's.

Iteration i (one rollout of ``n_steps`` x N rows):

1. **Collect.** Every row steps with the teacher's action with probability ``beta_i = beta *
   beta_decay ** i``, else with the student's most likely action (DAgger's mixture policy
   ``beta_i pi* + (1 - beta_i) pi_i``); the teacher sees every step (its memory follows the real
   trajectory) and labels every visited state with its action.
2. **Aggregate.** (observation, teacher action) pairs join one data set of at most ``capacity``
   samples; when it is full, reservoir sampling keeps a uniform sample of every state visited so
   far. States where the teacher reports itself done (``teacher.done``: nothing left to explore)
   join with probability ``done_keep`` only: they are many and all alike. Binary uint8 entries (map
   crops) are stored bit-packed and float images as float16 (~8 KB per IndoorExplore sample).
3. **Fit.** ``bc_epochs`` x (new samples) / ``batch_size`` Adam steps on minibatches drawn
   uniformly from the whole set: cross-entropy of the teacher's action under the student's
   categorical head (minus ``ent_coef`` x entropy). The value head is not trained.

Logged: ``train/loss`` (the cross-entropy), ``train/bc_accuracy`` (minibatch agreement), ``rollout/teacher_agreement``
(the student's action equals the teacher's on this rollout's states, the on-policy figure),
``train/beta``, ``train/dataset_size``. Checkpoints hold the policy, not the data set: a resumed run
aggregates again from its resumed policy (``beta`` continues from the step count).

The teacher is given by a spec (``teacher="frontier"``, ``teacher_options`` its config fields, both
recorded in the agent file) and resolved one layer up (``navrl.policies``, which ``navrl train``
calls): agents do not import planners. Call :meth:`DAgger.set_teacher` before :meth:`learn`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from numpy.typing import NDArray
from stable_baselines3 import PPO
from stable_baselines3.common.utils import obs_as_tensor


class Aggregate:
    """At most ``capacity`` (observation, action) pairs, reservoir-sampled when full; compact storage."""

    def __init__(self, space: spaces.Space, capacity: int, seed: int) -> None:
        self.capacity, self.size, self.seen = capacity, 0, 0
        self.rng = np.random.default_rng(seed)
        entries = dict(space.spaces) if isinstance(space, spaces.Dict) else {"": space}
        if not all(isinstance(box, spaces.Box) for box in entries.values()):
            raise ValueError(f"DAgger stores Box observations or Dicts of Boxes; got {space}")
        self.spaces: dict[str, spaces.Box] = entries  # type: ignore[assignment]
        self.data: dict[str, NDArray[Any]] = {}
        self.packed: dict[str, int] = {}
        for key, box in self.spaces.items():
            shape = box.shape
            if box.dtype == np.uint8 and np.all(box.low == 0) and np.all(box.high == 1):
                self.packed[key] = int(np.prod(shape))
                self.data[key] = np.zeros((capacity, (self.packed[key] + 7) // 8), np.uint8)
            else:
                floating = np.issubdtype(box.dtype, np.floating) and np.all(np.abs(box.high) <= 6e4)
                self.data[key] = np.zeros((capacity, *shape), np.float16 if floating else box.dtype)
        self.actions = np.zeros(capacity, np.int64)

    def add(self, obs: Any, actions: NDArray[np.int64], rows: NDArray[np.int64] | None = None) -> None:
        """Offer the batch rows ``rows`` (all when None) of ``obs`` with their ``actions`` (one per batch row)."""
        obs = obs if isinstance(obs, dict) else {"": obs}
        offered = np.arange(len(actions)) if rows is None else rows
        n = len(offered)
        slots = np.arange(self.seen, self.seen + n)
        free = slots < self.capacity
        draws = self.rng.integers(0, slots + 1)  # reservoir: sample t replaces a uniform slot w.p. C / (t + 1)
        slots = np.where(free, slots, draws)
        keep = free | (draws < self.capacity)
        self.seen += n
        self.size = min(self.seen, self.capacity)
        if not keep.any():
            return
        rows, slots = offered[keep], slots[keep]  # the batch rows kept: each entry is copied once
        for key, store in self.data.items():
            values = np.asarray(obs[key])[rows]
            store[slots] = np.packbits(values.reshape(len(rows), -1), axis=1) if key in self.packed else values
        self.actions[slots] = actions[rows]

    def batch(self, size: int) -> tuple[dict[str, NDArray[Any]], NDArray[np.int64]]:
        index = self.rng.integers(0, self.size, size)
        obs = {}
        for key, store in self.data.items():
            box = self.spaces[key]
            if key in self.packed:
                flat = np.unpackbits(store[index], axis=1, count=self.packed[key])
                obs[key] = flat.reshape(size, *box.shape)
            else:
                obs[key] = store[index].astype(box.dtype)
        return obs, self.actions[index]


class DAgger(PPO):
    """DAgger with an SB3 actor-critic student (module docstring). PPO's options give the network, the
    rollout length (``n_steps``), the minibatch (``batch_size``), the optimiser (``learning_rate``) and
    ``ent_coef``; PPO's own update is not used."""

    def __init__(
        self,
        policy: Any,
        env: Any,
        *,
        teacher: str = "frontier",
        teacher_options: dict[str, Any] | None = None,
        beta: float = 1.0,
        beta_decay: float = 0.7,
        capacity: int = 200_000,
        bc_epochs: float = 2.0,
        done_keep: float = 0.05,
        n_steps: int = 128,
        batch_size: int = 256,
        learning_rate: Any = 3e-4,
        ent_coef: float = 0.0,
        **kwargs: Any,
    ) -> None:
        checks = {"beta": (beta, 0.0, 1.0), "beta_decay": (beta_decay, 0.0, 1.0), "done_keep": (done_keep, 0.0, 1.0)}
        for name, (value, low, high) in checks.items():
            if not isinstance(value, int | float) or isinstance(value, bool) or not low <= value <= high:
                raise ValueError(f"hyperparams.{name} must be a number in [{low}, {high}]; got {value!r}")
        if not isinstance(capacity, int) or isinstance(capacity, bool) or capacity < batch_size:
            raise ValueError(f"hyperparams.capacity must be an integer >= batch_size ({batch_size}); got {capacity!r}")
        if not isinstance(bc_epochs, int | float) or isinstance(bc_epochs, bool) or not 0 < bc_epochs <= 100:
            raise ValueError(f"hyperparams.bc_epochs must be a number in (0, 100]; got {bc_epochs!r}")
        if not isinstance(teacher, str) or not teacher:
            raise ValueError(f"hyperparams.teacher must be a policy spec (e.g. 'frontier'); got {teacher!r}")
        if teacher_options is not None and not isinstance(teacher_options, dict):
            raise ValueError(
                f"hyperparams.teacher_options must be a mapping of the teacher's config; got {teacher_options!r}"
            )
        self.teacher, self.teacher_options = teacher, dict(teacher_options or {})
        self.beta, self.beta_decay = float(beta), float(beta_decay)
        self.capacity, self.bc_epochs, self.done_keep = capacity, float(bc_epochs), float(done_keep)
        super().__init__(
            policy,
            env,
            n_steps=n_steps,
            batch_size=batch_size,
            learning_rate=learning_rate,
            ent_coef=ent_coef,
            **kwargs,
        )
        if getattr(self, "action_space", None) is not None and not isinstance(self.action_space, spaces.Discrete):
            raise ValueError(f"DAgger needs a Discrete action space (a planner's actions); got {self.action_space}")
        self._teacher_policy: Any = None
        self._data: Aggregate | None = None
        self._new_samples = 0

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_teacher_policy", "_data"]

    def set_teacher(self, policy: Any) -> None:
        """The teacher (anything with ``act(obs, info) -> actions`` that reads the env's ``planner_info``)."""
        if not callable(getattr(policy, "act", None)):
            raise ValueError(f"a DAgger teacher needs an act(obs, info) method; got {type(policy).__name__}")
        self._teacher_policy = policy

    def beta_at(self, steps: int) -> float:
        """The teacher's share of the actions in the rollout that starts at ``steps``."""
        return self.beta * self.beta_decay ** (steps // (self.n_steps * self.n_envs))

    def _batched(self) -> Any:
        env: Any = self.env
        while hasattr(env, "venv"):
            env = env.venv
        batched = getattr(env, "batched", None)
        if batched is None or not hasattr(batched, "planner_info"):
            raise ValueError("DAgger needs navrl's batched env (navrl.make_sb3_vec): its teacher reads planner_info()")
        return batched

    def collect_rollouts(self, env: Any, callback: Any, rollout_buffer: Any, n_rollout_steps: int) -> bool:
        if self._teacher_policy is None:
            raise ValueError(f"DAgger.learn needs a teacher: call set_teacher(policy for {self.teacher!r}) first")
        if self._data is None:
            self._data = Aggregate(self.observation_space, self.capacity, self.seed or 0)
        batched, rng = self._batched(), np.random.default_rng((self.seed or 0, self.num_timesteps))
        beta = self.beta_at(self.num_timesteps)
        self.policy.set_training_mode(False)
        callback.on_rollout_start()
        agree, total = 0, 0
        for _ in range(n_rollout_steps):
            obs: Any = self._last_obs
            expert = np.asarray(self._teacher_policy.act(obs, batched.planner_info()), np.int64)
            with th.no_grad():
                student = self.policy.get_distribution(obs_as_tensor(obs, self.device)).mode().numpy()
            done = np.asarray(getattr(self._teacher_policy, "done", np.zeros(len(expert), bool)), bool)
            keep = ~done | (rng.random(len(expert)) < self.done_keep)
            if keep.any():
                rows = np.flatnonzero(keep)
                self._data.add(obs, expert, rows)
                self._new_samples += len(rows)
            agree, total = agree + int((student == expert).sum()), total + len(expert)
            actions = np.where(rng.random(len(expert)) < beta, expert, student)
            new_obs, _, dones, infos = env.step(actions)
            self.num_timesteps += env.num_envs
            callback.update_locals(locals())
            if not callback.on_step():
                return False
            self._update_info_buffer(infos, dones)
            self._last_obs = new_obs
            self._last_episode_starts = dones
        self.logger.record("rollout/teacher_agreement", agree / max(total, 1))
        self.logger.record("train/beta", beta)
        callback.update_locals(locals())
        callback.on_rollout_end()
        return True

    def train(self) -> None:
        assert self._data is not None
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        steps = max(1, math.ceil(self.bc_epochs * self._new_samples / self.batch_size))
        self._new_samples = 0
        losses, hits = [], []
        for _ in range(steps):
            obs, labels = self._data.batch(self.batch_size)
            target = th.as_tensor(labels, device=self.device)
            dist = self.policy.get_distribution(obs_as_tensor(obs, self.device))
            loss = -dist.log_prob(target).mean()
            entropy = dist.entropy()
            if self.ent_coef and entropy is not None:
                loss = loss - self.ent_coef * entropy.mean()
            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()
            losses.append(loss.item())
            hits.append(float((dist.mode() == target).float().mean()))
        self._n_updates += steps
        self.logger.record("train/loss", float(np.mean(losses)))  # the cross-entropy (progress.csv has this column)
        self.logger.record("train/bc_accuracy", float(np.mean(hits)))
        self.logger.record("train/dataset_size", self._data.size)
        self.logger.record("train/n_updates", self._n_updates)
