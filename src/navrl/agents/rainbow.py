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

The parts live where SB3 keeps DQN's: the replay buffers (:class:`PrioritizedNStepReplayBuffer`,
n-step returns at sampling time over a sum tree) and the C51 projection in :mod:`navrl.agents.replay`,
the noisy layers, networks and policies in :mod:`navrl.agents.rainbow_policies`, the algorithm here.
This module re-exports the classes that saved models name by this path (``RainbowPolicy``,
``MultiInputRainbowPolicy``, ``PrioritizedNStepReplayBuffer``, ``PrioritizedNStepDictReplayBuffer``),
so agents and checkpoints written before the split still load.
"""

from __future__ import annotations

from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import LinearSchedule, polyak_update
from torch.nn import functional as F

from navrl.agents.rainbow_policies import MultiInputRainbowPolicy, RainbowNetwork, RainbowPolicy
from navrl.agents.replay import (
    PrioritizedNStepDictReplayBuffer,
    PrioritizedNStepMixin,
    PrioritizedNStepReplayBuffer,
    project_distribution,
)

SelfRainbow = TypeVar("SelfRainbow", bound="Rainbow")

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
        if isinstance(buffer, PrioritizedNStepMixin):
            buffer.beta = self.beta_initial + (1.0 - self.beta_initial) * (1.0 - self._current_progress_remaining)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        buffer = self.replay_buffer
        assert isinstance(buffer, PrioritizedNStepMixin)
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


__all__ = [  # Rainbow, and the classes that saved models name by this module's path
    "MultiInputRainbowPolicy",
    "PrioritizedNStepDictReplayBuffer",
    "PrioritizedNStepReplayBuffer",
    "Rainbow",
    "RainbowPolicy",
]
