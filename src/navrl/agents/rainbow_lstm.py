"""Rainbow-LSTM: seed 000's recurrent Rainbow agent, trained on stored sequences with a burn-in (R2D2).

The network (seed 000, "network architecture"): the features extractor (the input encoders), an
LSTM, a fully connected trunk, then the dueling value / advantage streams over the C51 atoms —
:class:`RecurrentRainbowNetwork`. Every Rainbow component of :class:`navrl.agents.rainbow.Rainbow`
keeps its switch; :class:`RainbowLSTM` adds the recurrent training of Kapturowski et al. 2019
(R2D2):

* **Collection** carries one LSTM state per env row; a row's state is zeroed before the first
  observation of each episode (the batch's autoresets). Each transition is stored with the state
  the network had *before* reading its observation.
* **Replay** samples sequences of ``burn_in + sequence_length`` consecutive steps of one env row
  (:class:`SequenceReplayBuffer`; a sequence never crosses the write position). The LSTM starts
  from the stored state of the sequence's first step, unrolls the burn-in without gradient to
  refresh that (stale) state, and learns on the remaining ``sequence_length`` steps. Inside a
  sequence the state is zeroed where an episode starts, exactly as in collection.
* **Targets**: n-step returns inside the sequence, stopped at episode ends and at the last learnt
  step. The bootstrap value of step ``e`` is the value of the next observation read with the
  state after ``e``: that is step ``e + 1`` of the sequence (each sampled sequence carries one
  extra step for the last learnt one), so no observation is encoded twice; where the episode
  was truncated at ``e`` the stored final observation is read instead, and a terminated one is
  not bootstrapped.
* **Priorities** per sequence: ``eta * max + (1 - eta) * mean`` of its steps' losses (R2D2's
  mixture); new sequences get the largest priority seen.
* ``predict(obs, state, episode_start)`` carries the state like sb3-contrib's recurrent policies:
  ``state`` is ``(h, c)``, each (n_envs, lstm_hidden_size); ``None`` starts from zeros.
"""

from __future__ import annotations

from typing import Any, ClassVar, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, CombinedExtractor
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.common.vec_env import VecNormalize
from torch import nn

from navrl.agents.rainbow import (
    Rainbow,
    RainbowNetwork,
    RainbowPolicy,
    _PrioritizedStorage,
    project_distribution,
)

LSTMState = tuple[th.Tensor, th.Tensor]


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
    state: LSTMState
    """Stored LSTM state before the first step, each (batch, hidden)."""
    weights: th.Tensor
    """(batch,) importance weights."""
    indices: np.ndarray
    """(batch,) flat slots of the first steps, for :meth:`SequenceReplayBuffer.update_priorities`."""
    rows: np.ndarray
    """(time, batch) buffer rows of the steps (with ``cols``: :meth:`SequenceReplayBuffer.next_observations_at`)."""
    cols: np.ndarray
    """(time, batch) env columns of the steps."""


class _SequenceMixin(_PrioritizedStorage):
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


class SequenceReplayBuffer(_SequenceMixin, ReplayBuffer):
    """SB3 ``ReplayBuffer`` plus stored LSTM states and (prioritised) sequence sampling."""


class DictSequenceReplayBuffer(_SequenceMixin, DictReplayBuffer):
    """:class:`SequenceReplayBuffer` for Dict observations (on SB3's ``DictReplayBuffer``)."""


# --------------------------------------------------------------------------- the algorithm


def _flat(obs: PyTorchObs) -> PyTorchObs:
    """(time, batch, ...) -> (time * batch, ...)."""
    if isinstance(obs, dict):
        return {k: v.flatten(0, 1) for k, v in obs.items()}
    return obs.flatten(0, 1)


def _steps(obs: PyTorchObs, start: int, stop: int) -> PyTorchObs:
    """Time steps ``start:stop`` of a (time, batch, ...) observation."""
    if isinstance(obs, dict):
        return {k: v[start:stop] for k, v in obs.items()}
    return obs[start:stop]


def _step(obs: PyTorchObs, t: int) -> PyTorchObs:
    """Time step ``t`` of a (time, batch, ...) observation: (batch, ...)."""
    if isinstance(obs, dict):
        return {k: v[t] for k, v in obs.items()}
    return obs[t]


class RainbowLSTM(Rainbow):
    """Rainbow with an LSTM, trained on sequences with a burn-in (see the module docstring).

    :param lstm_hidden_size: LSTM width.
    :param burn_in: steps at the start of each sampled sequence that only refresh the stored
        LSTM state (no loss, no gradient).
    :param sequence_length: steps of each sampled sequence that are learnt from.
    :param priority_eta: weight of a sequence's largest step loss in its priority (R2D2: 0.9).
    :param batch_size: sequences per gradient step (each ``sequence_length`` learnt steps).
    The other arguments are :class:`~navrl.agents.rainbow.Rainbow`'s.
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpPolicy": RecurrentRainbowPolicy,
        "MultiInputPolicy": MultiInputRecurrentRainbowPolicy,
        "MlpLstmPolicy": RecurrentRainbowPolicy,
        "MultiInputLstmPolicy": MultiInputRecurrentRainbowPolicy,
    }
    policy: RecurrentRainbowPolicy
    q_net: RecurrentRainbowNetwork
    q_net_target: RecurrentRainbowNetwork

    def __init__(
        self,
        policy: str | type[RecurrentRainbowPolicy],
        env: Any,
        *args: Any,
        lstm_hidden_size: int = 64,
        burn_in: int = 8,
        sequence_length: int = 16,
        priority_eta: float = 0.9,
        batch_size: int = 32,
        alpha: float = 0.6,
        _init_setup_model: bool = True,
        **kwargs: Any,
    ) -> None:
        if not isinstance(burn_in, int) or burn_in < 0:
            raise ValueError(f"RainbowLSTM.burn_in must be an int >= 0; got {burn_in!r}")
        if not isinstance(sequence_length, int) or sequence_length < 1:
            raise ValueError(f"RainbowLSTM.sequence_length must be an int >= 1; got {sequence_length!r}")
        if not 0.0 <= priority_eta <= 1.0:
            raise ValueError(f"RainbowLSTM.priority_eta must be in [0, 1]; got {priority_eta}")
        if "lstm_hidden_size" in (kwargs.get("policy_kwargs") or {}):
            raise ValueError("pass lstm_hidden_size to RainbowLSTM itself, not in policy_kwargs")
        kwargs.update(batch_size=batch_size, alpha=alpha, _init_setup_model=False)
        super().__init__(policy, env, *args, **kwargs)
        self.lstm_hidden_size = lstm_hidden_size
        self.burn_in = burn_in
        self.sequence_length = sequence_length
        self.priority_eta = priority_eta
        self._lstm_state: LSTMState | None = None
        self._episode_starts: np.ndarray | None = None
        self._state_before: tuple[np.ndarray, np.ndarray] | None = None
        if _init_setup_model:
            self._setup_model()

    def _replay_buffer(self) -> tuple[type[ReplayBuffer], dict[str, Any]]:
        is_dict = isinstance(self.observation_space, spaces.Dict)
        kwargs = {
            "seq_len": self.burn_in + self.sequence_length + 1,  # + the step that bootstraps the last one
            "lstm_hidden_size": self.lstm_hidden_size,
            "prioritized": self.prioritized,
            "alpha": self.alpha,
        }
        return (DictSequenceReplayBuffer if is_dict else SequenceReplayBuffer), kwargs

    def _setup_model(self) -> None:
        self.policy_kwargs["lstm_hidden_size"] = self.lstm_hidden_size
        super()._setup_model()

    # ------------------------------------------------------------------ collection

    def _setup_learn(self, *args: Any, **kwargs: Any) -> Any:
        last_obs = self._last_obs
        result = super()._setup_learn(*args, **kwargs)
        if self._last_obs is not last_obs or self._lstm_state is None:  # the envs were reset: new episodes
            self._lstm_state = self.q_net.initial_state(self.n_envs)
            self._episode_starts = np.ones(self.n_envs, dtype=bool)
        return result

    def _sample_action(
        self, learning_starts: int, action_noise: Any = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        """ε-greedy actions from the LSTM state carried per row (random before ``learning_starts``).

        The state is advanced in every step, also before ``learning_starts``, so that the stored
        start states match what the network computes.
        """
        assert self._lstm_state is not None and self._episode_starts is not None
        obs, _ = self.policy.obs_to_tensor(self._last_obs)  # type: ignore[arg-type]
        starts = th.as_tensor(self._episode_starts, dtype=th.float32, device=self.device)
        with th.no_grad():
            keep = (1.0 - starts).unsqueeze(-1)
            before = (self._lstm_state[0] * keep, self._lstm_state[1] * keep)
            logits, self._lstm_state = self.policy.step_logits(obs, before, starts, deterministic=False)
            greedy = self.q_net.expected(logits).argmax(dim=1).cpu().numpy()
        self._state_before = (before[0].cpu().numpy(), before[1].cpu().numpy())
        if self.num_timesteps < learning_starts:
            actions = np.array([self.action_space.sample() for _ in range(n_envs)])
        else:
            actions = greedy
            explore = np.random.rand(n_envs) < self.exploration_rate  # noqa: NPY002 (seeded by SB3)
            if explore.any():
                actions = actions.copy()
                actions[explore] = np.random.randint(0, self._n_actions, size=int(explore.sum()))  # noqa: NPY002
        return actions, actions

    def _store_transition(
        self,
        replay_buffer: Any,
        buffer_action: np.ndarray,
        new_obs: Any,
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        replay_buffer.pending_state = self._state_before
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)
        self._episode_starts = np.asarray(dones, dtype=bool).copy()

    # ------------------------------------------------------------------ learning

    def train(self, gradient_steps: int, batch_size: int = 32) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        buffer = self.replay_buffer
        assert isinstance(buffer, _SequenceMixin)
        if buffer.n_sequences < 1:
            return
        losses = []
        for _ in range(gradient_steps):
            if self.noisy:
                self.q_net.reset_noise()
                self.q_net_target.reset_noise()
            data = buffer.sample_sequences(batch_size, env=self._vec_normalize_env)
            logits, online_next, target_next = self._unroll_sequences(buffer, data)
            learn, batch = logits.shape[:2]
            burn = self.burn_in
            with th.no_grad():
                if self.double_q:
                    next_actions = self.q_net.expected(online_next).argmax(-1)
                else:
                    next_actions = self.q_net_target.expected(target_next).argmax(-1)
                index = next_actions[..., None, None].expand(-1, -1, 1, self.n_atoms)
                boot = target_next.gather(2, index).squeeze(2)  # (learn, batch, n_atoms): the chosen next action
                returns, discounts, end = self._nstep_targets(data, burn, self.n_step, learn)
                boot_end = boot.gather(0, end[..., None].expand(-1, -1, self.n_atoms))  # value at each window's end
                not_done = (1.0 - data.terminated[burn : burn + learn].gather(0, end)) * discounts
                if self.distributional:
                    target = project_distribution(
                        boot_end.softmax(-1).flatten(0, 1),
                        returns.reshape(-1, 1),
                        not_done.reshape(-1, 1),
                        self.q_net.support,
                    ).view(learn, batch, self.n_atoms)
                else:
                    target = returns[..., None] + not_done[..., None] * boot_end
            actions = data.actions[burn : burn + learn, :, None, None].expand(-1, -1, 1, self.n_atoms)
            chosen = logits.gather(2, actions).squeeze(2)
            if self.distributional:
                per_step = -(target * chosen.log_softmax(-1)).sum(-1)  # (learn, batch) cross-entropy
            else:
                per_step = th.nn.functional.smooth_l1_loss(chosen, target, reduction="none").squeeze(-1)
            loss = (data.weights[None, :] * per_step).mean()
            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()
            step_loss = per_step.detach()
            priority = self.priority_eta * step_loss.max(0).values + (1 - self.priority_eta) * step_loss.mean(0)
            buffer.update_priorities(data.indices, priority.cpu().numpy())
            losses.append(loss.item())
        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/loss", float(np.mean(losses)))
        if self.prioritized:
            self.logger.record("train/per_beta", buffer.beta)

    def _unroll_sequences(
        self, buffer: _SequenceMixin, data: SequenceSamples
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        """Online logits of the learnt steps, and the online / target logits of each learnt step's next observation.

        A sampled sequence holds ``burn_in + sequence_length + 1`` steps; the last one is read only
        to bootstrap the step before it. The next observation of step ``e`` is step ``e + 1``'s,
        read with the state after ``e`` — except where the episode ended at ``e``: a termination
        needs no bootstrap, and a truncation reads its stored final observation, from the state after ``e``.
        """
        burn = self.burn_in
        time = data.actions.shape[0]
        learn = time - burn - 1
        starts = data.episode_starts
        q, q_target = self.q_net, self.q_net_target
        with th.no_grad():
            state = data.state
            if burn:
                burn_features = q.encode(_flat(_steps(data.observations, 0, burn))).unflatten(0, (burn, -1))
                state = q.unroll(burn_features, state, starts[:burn])[2]
        features = q.encode(_flat(_steps(data.observations, burn, burn + learn))).unflatten(0, (learn, -1))
        h, c, state = q.unroll(features, state, starts[burn : burn + learn])
        logits = q.head(h.flatten(0, 1)).unflatten(0, (learn, -1))  # (learn, batch, n_actions, n_atoms)
        with th.no_grad():
            last = q.step(
                q.encode(_step(data.observations, time - 1)), (state[0].detach(), state[1].detach()), starts[-1]
            )
            online_next = th.cat([logits[1:].detach(), q.head(last[0])[None]])
            th_all, tc_all, _ = q_target.unroll(
                q_target.encode(_flat(data.observations)).unflatten(0, (time, -1)), data.state, starts
            )
            target_next = q_target.head(th_all[burn + 1 :].flatten(0, 1)).unflatten(0, (learn, -1))
            truncated = (data.ended[burn : burn + learn] > 0) & (data.terminated[burn : burn + learn] == 0)
            if truncated.any():
                t, b = truncated.nonzero(as_tuple=True)
                steps, envs = burn + t.cpu().numpy(), b.cpu().numpy()
                final_obs = buffer.next_observations_at(data.rows[steps, envs], data.cols[steps, envs])
                nets = ((q, h, c, online_next), (q_target, th_all[burn:], tc_all[burn:], target_next))
                for net, hs, cs, out in nets:
                    h_next, _ = net.lstm(net.encode(final_obs), (hs[t, b].detach(), cs[t, b].detach()))
                    out[t, b] = net.head(h_next)
        return logits, online_next, target_next

    def _nstep_targets(
        self, data: SequenceSamples, burn: int, n: int, learn: int
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        """(returns, gamma ** k, window end) of the learnt steps' n-step windows, each (learn, batch).

        A window of step t covers t .. t + k - 1 with k <= n, stopped at the first episode end and at
        the last learnt step; ``end`` indexes the learnt steps (0 = the first learnt step).
        """
        rewards, ended = data.rewards[burn : burn + learn], data.ended[burn : burn + learn]
        t = th.arange(learn, device=rewards.device)
        k = th.arange(n, device=rewards.device)
        idx = (t[:, None] + k[None, :]).clamp(max=learn - 1)  # (learn, n)
        stop_here = ended[idx] > 0  # (learn, n, batch)
        stop_here |= (t[:, None] + k[None, :] >= learn - 1)[..., None]
        stop_here[:, -1] = True
        stop = stop_here.float().argmax(dim=1)  # the first True: (learn, batch)
        mask = (k[None, :, None] <= stop[:, None, :]).float()
        gammas = self.gamma ** k.float()
        returns = (rewards[idx] * gammas[None, :, None] * mask).sum(1)
        discounts = self.gamma ** (stop.float() + 1.0)
        return returns, discounts, t[:, None] + stop

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_lstm_state", "_episode_starts", "_state_before"]

    def learn(
        self,
        total_timesteps: int,
        callback: Any = None,
        log_interval: int = 4,
        tb_log_name: str = "RainbowLSTM",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> RainbowLSTM:
        return super().learn(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps, progress_bar)


__all__ = [
    "DictSequenceReplayBuffer",
    "MultiInputRecurrentRainbowPolicy",
    "RainbowLSTM",
    "RecurrentRainbowNetwork",
    "RecurrentRainbowPolicy",
    "SequenceReplayBuffer",
    "SequenceSamples",
]
