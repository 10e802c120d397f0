"""Rainbow DQN (Hessel et al. 2018) as an SB3 off-policy algorithm, every component switchable.

:class:`Rainbow` subclasses SB3's ``OffPolicyAlgorithm`` the way SB3's ``DQN`` does, so ``learn``,
``save`` / ``load``, ``predict``, callbacks, TensorBoard logging and ``save_replay_buffer`` behave as
for SB3's own algorithms, and vectorised envs with many rows train through ``train_freq`` and
``gradient_steps``. The components, each a constructor argument so that an ablation is one flag:

============================  =====================  ===============================================
component                     argument               off means
============================  =====================  ===============================================
C51 distributional value      ``distributional``     one scalar Q per action, Huber loss
dueling streams               ``dueling``            one stream straight to the action outputs
double-Q targets              ``double_q``           the target net picks the next action
n-step returns                ``n_step``             ``n_step=1``
prioritised replay            ``prioritized``        uniform sampling, unit importance weights
noisy linear layers           ``noisy``              plain ``nn.Linear`` (default)
ε-greedy (linear schedule)    ``exploration_*``      ``exploration_initial_eps=0`` (use with noisy)
============================  =====================  ===============================================

The replay buffer (:class:`PrioritizedNStepReplayBuffer`) stores one transition per env row and
step as SB3's buffers do and computes n-step returns at sampling time (SB3's ``NStepReplayBuffer``
algorithm, which stops at terminations, truncations and the write position); priorities live in a
numpy sum-tree over the flat (step, env) slots.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import (
    BaseFeaturesExtractor,
    CombinedExtractor,
    FlattenExtractor,
)
from stable_baselines3.common.type_aliases import (
    DictReplayBufferSamples,
    GymEnv,
    MaybeCallback,
    PyTorchObs,
    ReplayBufferSamples,
    Schedule,
)
from stable_baselines3.common.utils import LinearSchedule, polyak_update
from stable_baselines3.common.vec_env import VecNormalize
from torch import nn
from torch.nn import functional as F

SelfRainbow = TypeVar("SelfRainbow", bound="Rainbow")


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


class _PrioritizedStorage:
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


class _PrioritizedNStepMixin(_PrioritizedStorage):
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


class PrioritizedNStepReplayBuffer(_PrioritizedNStepMixin, ReplayBuffer):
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


class PrioritizedNStepDictReplayBuffer(_PrioritizedNStepMixin, DictReplayBuffer):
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


# --------------------------------------------------------------------------- networks


class NoisyLinear(nn.Module):
    """Linear layer with factorised Gaussian weight noise (Fortunato et al. 2018, NoisyNet).

    The noise is used in training mode and dropped (mean weights) in eval mode; :meth:`reset_noise`
    draws a fresh sample.
    """

    eps_in: th.Tensor
    eps_out: th.Tensor

    def __init__(self, in_features: int, out_features: int, sigma0: float = 0.5) -> None:
        super().__init__()
        self.in_features = in_features
        self.out_features = out_features
        bound = 1.0 / math.sqrt(in_features)
        self.weight_mu = nn.Parameter(th.empty(out_features, in_features).uniform_(-bound, bound))
        self.weight_sigma = nn.Parameter(th.full((out_features, in_features), sigma0 * bound))
        self.bias_mu = nn.Parameter(th.empty(out_features).uniform_(-bound, bound))
        self.bias_sigma = nn.Parameter(th.full((out_features,), sigma0 * bound))
        self.register_buffer("eps_in", th.zeros(in_features))
        self.register_buffer("eps_out", th.zeros(out_features))
        self.reset_noise()

    @staticmethod
    def _scaled(x: th.Tensor) -> th.Tensor:
        return x.sign() * x.abs().sqrt()

    def reset_noise(self) -> None:
        self.eps_in.copy_(self._scaled(th.randn(self.in_features)))
        self.eps_out.copy_(self._scaled(th.randn(self.out_features)))

    def forward(self, x: th.Tensor) -> th.Tensor:
        if not self.training:
            return F.linear(x, self.weight_mu, self.bias_mu)
        weight = self.weight_mu + self.weight_sigma * th.outer(self.eps_out, self.eps_in)
        return F.linear(x, weight, self.bias_mu + self.bias_sigma * self.eps_out)


def _mlp(sizes: list[int], activation_fn: type[nn.Module], noisy: bool, last_activation: bool) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(itertools.pairwise(sizes)):
        layers.append(NoisyLinear(a, b) if noisy else nn.Linear(a, b))
        if last_activation or i < len(sizes) - 2:
            layers.append(activation_fn())
    return nn.Sequential(*layers)


class RainbowNetwork(BasePolicy):
    """Features extractor, a shared MLP, then (dueling) value / advantage heads over ``n_atoms`` atoms.

    ``forward`` returns logits (batch, n_actions, n_atoms); :meth:`q_values` the expected values.
    With ``n_atoms == 1`` (non-distributional) the single "logit" is the Q-value itself.
    """

    action_space: spaces.Discrete
    support: th.Tensor

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Discrete,
        features_extractor: BaseFeaturesExtractor,
        features_dim: int,
        net_arch: list[int],
        activation_fn: type[nn.Module],
        n_atoms: int,
        v_min: float,
        v_max: float,
        dueling: bool,
        noisy: bool,
        normalize_images: bool = True,
        head_in: int | None = None,
    ) -> None:
        super().__init__(
            observation_space, action_space, features_extractor=features_extractor, normalize_images=normalize_images
        )
        self.features_dim = features_dim
        self.net_arch = net_arch
        self.activation_fn = activation_fn
        self.n_atoms = n_atoms
        self.v_min = v_min
        self.v_max = v_max
        self.dueling = dueling
        self.noisy = noisy
        self.n_actions = int(action_space.n)
        # the last hidden layer is split into the value and advantage streams when dueling
        # (a recurrent subclass puts its LSTM between the features and the trunk: head_in = its width)
        trunk, head = net_arch[:-1], net_arch[-1:]
        head_in = features_dim if head_in is None else head_in
        self.trunk = _mlp([head_in, *trunk], activation_fn, noisy=False, last_activation=True)
        width = trunk[-1] if trunk else head_in
        self.advantage = _mlp([width, *head, self.n_actions * n_atoms], activation_fn, noisy, last_activation=False)
        self.value = _mlp([width, *head, n_atoms], activation_fn, noisy, last_activation=False) if dueling else None
        self.register_buffer("support", th.linspace(v_min, v_max, n_atoms) if n_atoms > 1 else th.zeros(1))

    def forward(self, obs: PyTorchObs) -> th.Tensor:
        return self.head(self.extract_features(obs, self.features_extractor))

    def head(self, features: th.Tensor) -> th.Tensor:
        """(batch, n_actions, n_atoms) logits from (batch, head input) features: trunk, then the streams."""
        hidden = self.trunk(features)
        adv = self.advantage(hidden).view(-1, self.n_actions, self.n_atoms)
        if self.value is None:
            return adv
        value = self.value(hidden).view(-1, 1, self.n_atoms)
        return value + adv - adv.mean(dim=1, keepdim=True)

    def q_values(self, obs: PyTorchObs) -> th.Tensor:
        """(batch, n_actions) expected values."""
        return self.expected(self(obs))

    def expected(self, logits: th.Tensor) -> th.Tensor:
        """(..., n_actions) expected values of (..., n_actions, n_atoms) logits."""
        if self.n_atoms == 1:
            return logits.squeeze(-1)
        return (logits.softmax(dim=-1) * self.support).sum(-1)

    def reset_noise(self) -> None:
        for module in self.modules():
            if isinstance(module, NoisyLinear):
                module.reset_noise()

    def _predict(self, observation: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        return self.q_values(observation).argmax(dim=1).reshape(-1)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            net_arch=self.net_arch,
            features_dim=self.features_dim,
            activation_fn=self.activation_fn,
            features_extractor=self.features_extractor,
            n_atoms=self.n_atoms,
            v_min=self.v_min,
            v_max=self.v_max,
            dueling=self.dueling,
            noisy=self.noisy,
        )
        return data


class RainbowPolicy(BasePolicy):
    """Online and target :class:`RainbowNetwork` with their optimizer (the shape of SB3's ``DQNPolicy``).

    Stochastic predictions (data collection) use the noisy layers' noise; deterministic ones the means.
    """

    q_net: RainbowNetwork
    q_net_target: RainbowNetwork

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Discrete,
        lr_schedule: Schedule,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        features_extractor_class: type[BaseFeaturesExtractor] = FlattenExtractor,
        features_extractor_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = True,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        n_atoms: int = 51,
        v_min: float = -10.0,
        v_max: float = 10.0,
        dueling: bool = True,
        noisy: bool = False,
    ) -> None:
        if optimizer_kwargs is None:
            optimizer_kwargs = {"eps": 1.5e-4} if optimizer_class is th.optim.Adam else {}
        super().__init__(
            observation_space,
            action_space,
            features_extractor_class,
            features_extractor_kwargs,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            normalize_images=normalize_images,
        )
        self.net_arch = [64, 64] if net_arch is None else list(net_arch)
        if any(int(w) < 1 for w in self.net_arch):
            raise ValueError(f"net_arch widths must be >= 1; got {self.net_arch}")
        self.activation_fn = activation_fn
        self.net_args = {
            "observation_space": self.observation_space,
            "action_space": self.action_space,
            "net_arch": self.net_arch,
            "activation_fn": self.activation_fn,
            "normalize_images": normalize_images,
            "n_atoms": n_atoms,
            "v_min": v_min,
            "v_max": v_max,
            "dueling": dueling,
            "noisy": noisy,
        }
        self._build(lr_schedule)

    def _build(self, lr_schedule: Schedule) -> None:
        self.q_net = self.make_q_net()
        self.q_net_target = self.make_q_net()
        self.q_net_target.load_state_dict(self.q_net.state_dict())
        self.q_net_target.set_training_mode(False)
        self.optimizer = self.optimizer_class(  # type: ignore[call-arg]
            self.q_net.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    def make_q_net(self) -> RainbowNetwork:
        net_args = self._update_features_extractor(self.net_args, features_extractor=None)
        return RainbowNetwork(**net_args).to(self.device)

    def forward(self, obs: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        return self._predict(obs, deterministic=deterministic)

    def _predict(self, obs: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        if self.net_args["noisy"] and not deterministic:
            was_training = self.q_net.training
            self.q_net.set_training_mode(True)
            try:
                return self.q_net._predict(obs)
            finally:
                self.q_net.set_training_mode(was_training)
        return self.q_net._predict(obs, deterministic=deterministic)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            net_arch=self.net_args["net_arch"],
            activation_fn=self.net_args["activation_fn"],
            lr_schedule=self._dummy_schedule,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            features_extractor_class=self.features_extractor_class,
            features_extractor_kwargs=self.features_extractor_kwargs,
            n_atoms=self.net_args["n_atoms"],
            v_min=self.net_args["v_min"],
            v_max=self.net_args["v_max"],
            dueling=self.net_args["dueling"],
            noisy=self.net_args["noisy"],
        )
        return data

    def set_training_mode(self, mode: bool) -> None:
        self.q_net.set_training_mode(mode)
        self.training = mode


class MultiInputRainbowPolicy(RainbowPolicy):
    """:class:`RainbowPolicy` for Dict observations (``CombinedExtractor`` by default)."""

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Discrete,
        lr_schedule: Schedule,
        features_extractor_class: type[BaseFeaturesExtractor] = CombinedExtractor,
        **kwargs: Any,
    ) -> None:
        super().__init__(
            observation_space,
            action_space,
            lr_schedule,
            features_extractor_class=features_extractor_class,
            **kwargs,
        )


# --------------------------------------------------------------------------- the algorithm

_NET_KEYS = ("n_atoms", "v_min", "v_max", "dueling", "noisy")


class Rainbow(OffPolicyAlgorithm):
    """Rainbow DQN with switchable components (see the module docstring).

    :param n_atoms: atoms of the C51 support (used when ``distributional``; >= 2).
    :param v_min: lowest atom [return units].
    :param v_max: highest atom [return units]; > ``v_min``.
    :param distributional: C51 value distribution; off gives scalar Q-values and a Huber loss.
    :param dueling: separate value and advantage streams.
    :param double_q: the online net picks the next action, the target net evaluates it.
    :param n_step: steps per return (``n_step=1``: one-step TD).
    :param prioritized: proportional prioritised replay with importance weights.
    :param alpha: priority exponent (0 = uniform).
    :param beta_initial: importance-sampling exponent at the start, annealed linearly to 1 by
        the end of ``learn``'s ``total_timesteps``.
    :param noisy: noisy linear layers in the heads (set ``exploration_initial_eps=0`` to explore by noise only).
    :param exploration_fraction: fraction of training over which ε falls linearly.
    :param exploration_initial_eps: ε at the start.
    :param exploration_final_eps: ε at the end of the schedule; drawn per env row.
    :param target_update_interval: env steps (all rows together) between target updates.
    :param max_grad_norm: gradient clipping norm.
    The other arguments are ``OffPolicyAlgorithm``'s.
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpPolicy": RainbowPolicy,
        "MultiInputPolicy": MultiInputRainbowPolicy,
    }
    policy: RainbowPolicy
    q_net: RainbowNetwork
    q_net_target: RainbowNetwork
    exploration_schedule: Schedule

    def __init__(
        self,
        policy: str | type[RainbowPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 6.25e-5,
        buffer_size: int = 1_000_000,
        learning_starts: int = 1000,
        batch_size: int = 32,
        tau: float = 1.0,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 4,
        gradient_steps: int = 1,
        n_atoms: int = 51,
        v_min: float = -10.0,
        v_max: float = 10.0,
        distributional: bool = True,
        dueling: bool = True,
        double_q: bool = True,
        n_step: int = 3,
        prioritized: bool = True,
        alpha: float = 0.5,
        beta_initial: float = 0.4,
        noisy: bool = False,
        target_update_interval: int = 8000,
        exploration_fraction: float = 0.1,
        exploration_initial_eps: float = 1.0,
        exploration_final_eps: float = 0.01,
        max_grad_norm: float = 10.0,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ) -> None:
        if distributional and n_atoms < 2:
            raise ValueError(f"Rainbow.n_atoms must be >= 2 when distributional; got {n_atoms}")
        if distributional and not v_min < v_max:
            raise ValueError(f"Rainbow.v_min must be < v_max; got v_min={v_min}, v_max={v_max}")
        if n_step < 1:
            raise ValueError(f"Rainbow.n_step must be >= 1; got {n_step}")
        if alpha < 0:
            raise ValueError(f"Rainbow.alpha must be >= 0; got {alpha}")
        if not 0.0 <= beta_initial <= 1.0:
            raise ValueError(f"Rainbow.beta_initial must be in [0, 1]; got {beta_initial}")
        for name, eps in (
            ("exploration_initial_eps", exploration_initial_eps),
            ("exploration_final_eps", exploration_final_eps),
        ):
            if not 0.0 <= eps <= 1.0:
                raise ValueError(f"Rainbow.{name} must be in [0, 1]; got {eps}")
        if not 0.0 < exploration_fraction <= 1.0:
            raise ValueError(f"Rainbow.exploration_fraction must be in (0, 1]; got {exploration_fraction}")
        if target_update_interval < 1:
            raise ValueError(f"Rainbow.target_update_interval must be >= 1; got {target_update_interval}")
        clash = sorted(set(_NET_KEYS) & set(policy_kwargs or {}))
        if clash:
            raise ValueError(f"pass {clash} to Rainbow itself, not in policy_kwargs")
        super().__init__(
            policy,
            env,
            learning_rate,
            buffer_size,
            learning_starts,
            batch_size,
            tau,
            gamma,
            train_freq,
            gradient_steps,
            action_noise=None,
            replay_buffer_class=None,
            replay_buffer_kwargs=None,
            optimize_memory_usage=False,
            policy_kwargs=dict(policy_kwargs or {}),
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            sde_support=False,
            supported_action_spaces=(spaces.Discrete,),
            support_multi_env=True,
        )
        self.n_atoms = n_atoms if distributional else 1
        self.v_min = v_min
        self.v_max = v_max
        self.distributional = distributional
        self.dueling = dueling
        self.double_q = double_q
        self.n_step = n_step
        self.prioritized = prioritized
        self.alpha = alpha
        self.beta_initial = beta_initial
        self.noisy = noisy
        self.target_update_interval = target_update_interval
        self.exploration_fraction = exploration_fraction
        self.exploration_initial_eps = exploration_initial_eps
        self.exploration_final_eps = exploration_final_eps
        self.max_grad_norm = max_grad_norm
        self.exploration_rate = 0.0
        self._n_calls = 0
        if _init_setup_model:
            self._setup_model()

    def _replay_buffer(self) -> tuple[type[ReplayBuffer], dict[str, Any]]:
        """The replay buffer class for this observation space and its extra arguments."""
        is_dict = isinstance(self.observation_space, spaces.Dict)
        kwargs = {"n_steps": self.n_step, "gamma": self.gamma, "prioritized": self.prioritized, "alpha": self.alpha}
        return (PrioritizedNStepDictReplayBuffer if is_dict else PrioritizedNStepReplayBuffer), kwargs

    def _setup_model(self) -> None:
        self.replay_buffer_class, self.replay_buffer_kwargs = self._replay_buffer()
        self.policy_kwargs.update({k: getattr(self, k) for k in _NET_KEYS})
        super()._setup_model()
        self.q_net = self.policy.q_net
        self._n_actions = self.q_net.n_actions
        self.q_net_target = self.policy.q_net_target
        self.exploration_schedule = LinearSchedule(
            self.exploration_initial_eps, self.exploration_final_eps, self.exploration_fraction
        )

    def _on_step(self) -> None:
        """After each vectorised env step: the target update, ε and β."""
        self._n_calls += 1
        if self._n_calls % max(self.target_update_interval // self.n_envs, 1) == 0:
            polyak_update(self.q_net.parameters(), self.q_net_target.parameters(), self.tau)
            polyak_update(self.q_net.buffers(), self.q_net_target.buffers(), 1.0)
        self.exploration_rate = self.exploration_schedule(self._current_progress_remaining)
        self.logger.record("rollout/exploration_rate", self.exploration_rate)
        buffer = self.replay_buffer
        if isinstance(buffer, _PrioritizedNStepMixin):
            buffer.beta = self.beta_initial + (1.0 - self.beta_initial) * (1.0 - self._current_progress_remaining)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        buffer = self.replay_buffer
        assert isinstance(buffer, _PrioritizedNStepMixin)
        losses = []
        for _ in range(gradient_steps):
            if self.noisy:
                self.q_net.reset_noise()
                self.q_net_target.reset_noise()
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            weights = buffer.last_weights
            assert weights is not None and data.discounts is not None
            not_done_discounts = (1.0 - data.dones) * data.discounts
            actions = data.actions.long().view(-1)
            rows = th.arange(actions.shape[0], device=self.device)
            with th.no_grad():
                if self.double_q:
                    next_actions = self.q_net.q_values(data.next_observations).argmax(dim=1)
                else:
                    next_actions = self.q_net_target.q_values(data.next_observations).argmax(dim=1)
                next_out = self.q_net_target(data.next_observations)[rows, next_actions]  # (batch, n_atoms)
                if self.distributional:
                    target = project_distribution(
                        next_out.softmax(-1), data.rewards, not_done_discounts, self.q_net.support
                    )
                else:
                    target = data.rewards + not_done_discounts * next_out
            out = self.q_net(data.observations)[rows, actions]
            if self.distributional:
                per_sample = -(target * out.log_softmax(-1)).sum(-1)  # cross-entropy, Rainbow's priority too
            else:
                per_sample = F.smooth_l1_loss(out, target, reduction="none").squeeze(-1)
            loss = (weights * per_sample).mean()
            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()
            assert buffer.last_tree_indices is not None
            buffer.update_priorities(buffer.last_tree_indices, per_sample.detach().cpu().numpy())
            losses.append(loss.item())
        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/loss", float(np.mean(losses)))
        if self.prioritized:
            self.logger.record("train/per_beta", buffer.beta)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """The greedy action, replaced by a random one with probability ε per env row unless deterministic."""
        action, state = self.policy.predict(observation, state, episode_start, deterministic)
        if deterministic or self.exploration_rate <= 0:
            return action, state
        if self.policy.is_vectorized_observation(observation):
            explore = np.random.rand(action.shape[0]) < self.exploration_rate  # noqa: NPY002 (seeded by SB3)
            if explore.any():
                action = action.copy()
                action[explore] = np.random.randint(0, self._n_actions, size=int(explore.sum()))  # noqa: NPY002
        elif np.random.rand() < self.exploration_rate:  # noqa: NPY002
            action = np.array(self.action_space.sample())
        return action, state

    def learn(
        self: SelfRainbow,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "Rainbow",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfRainbow:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "q_net", "q_net_target"]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy", "policy.optimizer"], []


__all__ = [
    "MultiInputRainbowPolicy",
    "NoisyLinear",
    "PrioritizedNStepDictReplayBuffer",
    "PrioritizedNStepReplayBuffer",
    "Rainbow",
    "RainbowNetwork",
    "RainbowPolicy",
    "SumTree",
    "project_distribution",
]
