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

As for :mod:`navrl.agents.rainbow`, the parts live beside the algorithm: the recurrent network and
policies in :mod:`navrl.agents.rainbow_policies`, the sequence buffers in :mod:`navrl.agents.replay`.
This module re-exports the classes that the shipped agents' zips name by this path
(``RecurrentRainbowPolicy``, ``MultiInputRecurrentRainbowPolicy``, ``SequenceReplayBuffer``,
``DictSequenceReplayBuffer``); ``tests/test_rainbow_lstm.py`` checks that every class a shipped zip
names resolves.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import PyTorchObs

from navrl.agents.rainbow import Rainbow
from navrl.agents.rainbow_policies import (
    LSTMState,
    MultiInputRecurrentRainbowPolicy,
    RecurrentRainbowNetwork,
    RecurrentRainbowPolicy,
)
from navrl.agents.replay import (
    DictSequenceReplayBuffer,
    SequenceMixin,
    SequenceReplayBuffer,
    SequenceSamples,
    project_distribution,
)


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
        assert isinstance(buffer, SequenceMixin)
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

    def _unroll_sequences(self, buffer: SequenceMixin, data: SequenceSamples) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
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


__all__ = [  # RainbowLSTM, and the classes that saved models (the shipped agents) name by this module's path
    "DictSequenceReplayBuffer",
    "MultiInputRecurrentRainbowPolicy",
    "RainbowLSTM",
    "RecurrentRainbowPolicy",
    "SequenceReplayBuffer",
]
