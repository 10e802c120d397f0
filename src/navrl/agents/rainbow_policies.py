"""Networks and policies of the Rainbow agents: noisy layers, dueling C51 heads, feed-forward and recurrent.

- :class:`NoisyLinear`: factorised Gaussian weight noise (NoisyNet).
- :class:`RainbowNetwork`: features extractor, trunk, (dueling) value / advantage streams over the
  C51 atoms; :class:`RecurrentRainbowNetwork` puts an LSTM between the features and the trunk
  (seed 000's network).
- :class:`RainbowPolicy` / :class:`MultiInputRainbowPolicy` (online and target network with their
  optimizer, the shape of SB3's ``DQNPolicy``) and their recurrent twins, whose ``predict`` carries
  the LSTM state like sb3-contrib's recurrent policies.

The algorithms (:mod:`navrl.agents.rainbow`, :mod:`navrl.agents.rainbow_lstm`) import these, so the
policy classes that saved models name (``navrl.agents.rainbow_lstm.RecurrentRainbowPolicy`` in the
shipped agents) still resolve.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import (
    BaseFeaturesExtractor,
    CombinedExtractor,
    FlattenExtractor,
)
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn
from torch.nn import functional as F

LSTMState = tuple[th.Tensor, th.Tensor]
"""(h, c) of an LSTM, each (batch, hidden)."""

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


# --------------------------------------------------------------------------- the network


class RecurrentRainbowNetwork(RainbowNetwork):
    """Features extractor -> LSTM (``lstm_hidden_size``) -> trunk -> dueling C51 heads.

    :meth:`step` advances one step for a batch; :meth:`unroll` a (time, batch) sequence, zeroing
    the state where ``episode_starts`` is set.
    """

    def __init__(self, *args: Any, lstm_hidden_size: int = 64, **kwargs: Any) -> None:
        if not isinstance(lstm_hidden_size, int) or lstm_hidden_size < 1:
            raise ValueError(f"lstm_hidden_size must be a positive int; got {lstm_hidden_size!r}")
        kwargs["head_in"] = lstm_hidden_size
        super().__init__(*args, **kwargs)
        self.lstm_hidden_size = lstm_hidden_size
        self.lstm = nn.LSTMCell(self.features_dim, lstm_hidden_size)

    def encode(self, obs: PyTorchObs) -> th.Tensor:
        """Features of a (batch, ...) observation."""
        return self.extract_features(obs, self.features_extractor)

    def initial_state(self, n: int) -> LSTMState:
        zeros = th.zeros(n, self.lstm_hidden_size, device=self.device)
        return zeros, zeros.clone()

    def step(self, features: th.Tensor, state: LSTMState, episode_starts: th.Tensor | None = None) -> LSTMState:
        """The LSTM state after reading ``features``; rows with ``episode_starts`` start from zeros."""
        h, c = state
        if episode_starts is not None:
            keep = (1.0 - episode_starts.float()).unsqueeze(-1)
            h, c = h * keep, c * keep
        return self.lstm(features, (h, c))

    def unroll(
        self, features: th.Tensor, state: LSTMState, episode_starts: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor, LSTMState]:
        """(h, c) after each step, each (time, batch, hidden), for (time, batch, features) inputs."""
        hs, cs = [], []
        for t in range(features.shape[0]):
            state = self.step(features[t], state, episode_starts[t])
            hs.append(state[0])
            cs.append(state[1])
        return th.stack(hs), th.stack(cs), state

    def forward(self, obs: PyTorchObs) -> th.Tensor:
        raise TypeError("RecurrentRainbowNetwork needs its LSTM state: use step / unroll, then head")

    def _predict(self, observation: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        raise TypeError("RecurrentRainbowNetwork needs its LSTM state: use RecurrentRainbowPolicy.predict")

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {**super()._get_constructor_parameters(), "lstm_hidden_size": self.lstm_hidden_size}


class RecurrentRainbowPolicy(RainbowPolicy):
    """:class:`RainbowPolicy` whose networks are :class:`RecurrentRainbowNetwork`; ``predict`` carries state."""

    q_net: RecurrentRainbowNetwork
    q_net_target: RecurrentRainbowNetwork

    def __init__(self, *args: Any, lstm_hidden_size: int = 64, **kwargs: Any) -> None:
        self.lstm_hidden_size = lstm_hidden_size  # read by make_q_net during super().__init__
        super().__init__(*args, **kwargs)

    def make_q_net(self) -> RecurrentRainbowNetwork:
        net_args = self._update_features_extractor(self.net_args, features_extractor=None)
        return RecurrentRainbowNetwork(**net_args, lstm_hidden_size=self.lstm_hidden_size).to(self.device)

    def step_logits(
        self, obs: PyTorchObs, state: LSTMState, episode_starts: th.Tensor, deterministic: bool = True
    ) -> tuple[th.Tensor, LSTMState]:
        """(logits, new state) of the online net for one batch step (noise on when not deterministic)."""
        was_training = self.q_net.training
        self.q_net.set_training_mode(bool(self.net_args["noisy"]) and not deterministic)  # noise only when exploring
        try:
            state = self.q_net.step(self.q_net.encode(obs), state, episode_starts)
            return self.q_net.head(state[0]), state
        finally:
            self.q_net.set_training_mode(was_training)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """Greedy actions and the new ``(h, c)``; ``episode_start`` rows start from a zero state."""
        self.set_training_mode(False)
        obs, vectorized = self.obs_to_tensor(observation)
        n = (next(iter(obs.values())) if isinstance(obs, dict) else obs).shape[0]
        with th.no_grad():
            if state is None:
                lstm_state = self.q_net.initial_state(n)
            else:
                lstm_state = tuple(th.as_tensor(np.asarray(s), dtype=th.float32, device=self.device) for s in state)  # type: ignore[assignment]
                if lstm_state[0].shape != (n, self.lstm_hidden_size):
                    raise ValueError(
                        f"state must be (h, c), each ({n}, {self.lstm_hidden_size}); got {tuple(lstm_state[0].shape)}"
                    )
            starts = th.zeros(n) if episode_start is None else th.as_tensor(np.asarray(episode_start, dtype=np.float32))
            logits, (h, c) = self.step_logits(obs, lstm_state, starts.to(self.device), deterministic)
            actions = self.q_net.expected(logits).argmax(dim=1).cpu().numpy()
        if not vectorized:
            actions = actions.squeeze(axis=0)
        return actions, (h.cpu().numpy(), c.cpu().numpy())

    def _predict(self, obs: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        raise TypeError("RecurrentRainbowPolicy needs its LSTM state: call predict(obs, state, episode_start)")

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {**super()._get_constructor_parameters(), "lstm_hidden_size": self.lstm_hidden_size}


class MultiInputRecurrentRainbowPolicy(RecurrentRainbowPolicy):
    """:class:`RecurrentRainbowPolicy` for Dict observations (``CombinedExtractor`` by default)."""

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Discrete,
        lr_schedule: Schedule,
        features_extractor_class: type[BaseFeaturesExtractor] = CombinedExtractor,
        **kwargs: Any,
    ) -> None:
        super().__init__(
            observation_space, action_space, lr_schedule, features_extractor_class=features_extractor_class, **kwargs
        )


__all__ = [
    "LSTMState",
    "MultiInputRainbowPolicy",
    "MultiInputRecurrentRainbowPolicy",
    "NoisyLinear",
    "RainbowNetwork",
    "RainbowPolicy",
    "RecurrentRainbowNetwork",
    "RecurrentRainbowPolicy",
]
