"""The batched core: one environment class that simulates N robots at once.

A :class:`BatchedEnv` holds the state of ``num_envs`` robots in arrays whose first axis is the
robot, advances all of them in one :meth:`step`, and resets finished robots in place in the same
step (Gymnasium's ``SAME_STEP`` autoreset, which is also what Stable-Baselines3 expects). It *is*
a :class:`gymnasium.vector.VectorEnv`; the single-env face (:class:`navrl.core.single.SingleEnv`)
and the SB3 face (:class:`navrl.core.sb3.SB3VecEnv`) wrap it.

Randomness and the per-row seed rule
------------------------------------
``reset(seed=s)`` gives row ``i`` its own ``numpy.random.Generator`` built exactly as Gymnasium
builds ``np_random`` for a single env seeded ``s + i`` (``gymnasium.utils.seeding.np_random``).
Every random draw of row ``i`` (its spawns, goals, choice of world) comes from that generator and
nothing else, and shared state (the world pool) depends only on the config and the step counter.
Hence **row i of a batch seeded s behaves exactly as a single env seeded s + i** that is reset as
soon as its episode ends — the same rule as SB3's ``VecEnv.seed`` and Gymnasium's vector envs.
``reset(seed=[s0, s1, ...])`` seeds rows individually. A first ``reset()`` without a seed draws
``s`` from the OS entropy pool. ``np_random`` is row 0's generator (for N = 1, the env's one).

Subclasses implement four hooks, all batched over an index array ``rows`` of robots:
``_reset_rows`` (draw new episodes), ``_advance`` (physics, reward, termination for all rows),
``_observe`` (write observations) and ``_episode_info`` (outcome of finished episodes).
"""

from __future__ import annotations

import abc
import os
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numba as nb
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from navrl.core.config import check_memory

Obs = NDArray[Any] | dict[str, NDArray[Any]]
_BUFFERS_PER_ROW = 4
"""Copies of a row's observation a batch holds at least: its space's low and high, the observation, a copy."""


class BatchedEnv(VectorEnv, abc.ABC):
    """Base class of every navrl environment; see the module docstring for the contract."""

    metadata: dict[str, Any] = {  # noqa: RUF012 (VectorEnv declares it an instance attribute)
        "render_modes": ["rgb_array"],
        "render_fps": 15,
        "autoreset_mode": AutoresetMode.SAME_STEP,
    }

    def __init__(
        self,
        num_envs: int,
        single_observation_space: gym.Space[Any],
        single_action_space: gym.Space[Any],
        max_episode_steps: int,
        render_mode: str | None = None,
    ) -> None:
        if not isinstance(num_envs, int | np.integer) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1; got {num_envs!r}")
        if not isinstance(max_episode_steps, int | np.integer) or max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be an integer >= 1; got {max_episode_steps!r}")
        per_row = _space_bytes(single_observation_space) + _space_bytes(single_action_space)
        check_memory(  # the batched spaces' bounds and the observation buffers, before they are allocated
            f"num_envs={num_envs!r} with {per_row:,} bytes of observation and action per robot",
            _BUFFERS_PER_ROW * float(num_envs) * per_row,
            "the batched spaces and observations",
        )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None; got {render_mode!r}")
        self.num_envs = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.single_observation_space = single_observation_space
        self.single_action_space = single_action_space
        self.observation_space = batch_space(single_observation_space, self.num_envs)
        self.action_space = batch_space(single_action_space, self.num_envs)
        box = single_action_space
        self._finite_box = (
            (box.low.reshape(-1), box.high.reshape(-1))
            if isinstance(box, gym.spaces.Box) and box.bounded_below.all() and box.bounded_above.all()
            else None
        )
        """A Box action space's flat bounds when all are finite (the fast action check), else None."""
        self.autoreset = True
        """Reset finished rows inside ``step`` (the vector faces); the single-env face turns it off."""
        self.step_count = 0
        """Batch steps since the last seeded reset; shared schedules (world pool refresh) key on it."""
        self.render_row = 0
        """Which robot ``render()`` draws."""
        self.check_observations = os.environ.get("NAVRL_CHECK_OBS", "") not in ("", "0")
        """Debug check (``NAVRL_CHECK_OBS=1``, or set it): every observation finite and inside the space, else
        ``RuntimeError`` naming the row and the field. Rewards are always checked to be finite (cheap)."""
        self.elapsed = np.zeros(self.num_envs, np.int64)
        self.episode_return = np.zeros(self.num_envs, np.float64)
        self._row_rngs: list[np.random.Generator] = []
        self._seeds: list[int] = []

    # ------------------------------------------------------------------ subclass hooks
    @abc.abstractmethod
    def _reset_rows(self, rows: NDArray[np.int64], options: dict[str, Any] | None) -> None:
        """Start new episodes for ``rows``, drawing only from ``self.row_rng(i)`` for row i."""

    @abc.abstractmethod
    def _advance(self, actions: NDArray[Any]) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
        """Advance every row by one step; return (reward, terminated)."""

    @abc.abstractmethod
    def _observe(self, rows: NDArray[np.int64] | None = None) -> Obs:
        """Observations of ``rows`` (all rows when None) in arrays the env never writes again."""

    @abc.abstractmethod
    def _episode_info(self, rows: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        """Per-row arrays describing the episodes of ``rows`` that just ended (``is_success``, ...)."""

    def _step_info(self, row: int) -> dict[str, Any]:
        """Per-step information of one row for the single-env face; subclasses add their own."""
        return {}

    def planner_info(self) -> dict[str, Any]:
        """Privileged state a classical planner may read (each env documents its keys)."""
        return {}

    def _render_row(self, row: int) -> NDArray[np.uint8]:
        raise NotImplementedError(f"{type(self).__name__} does not render")

    # ------------------------------------------------------------------ randomness
    def row_rng(self, row: int) -> np.random.Generator:
        return self._row_rngs[row]

    @property  # type: ignore[misc]
    def np_random(self) -> np.random.Generator:
        if not self._row_rngs:
            self._seed_rows(None)
        return self._row_rngs[0]

    @property
    def seeds(self) -> list[int]:
        """The seed of every row (row i of a batch seeded s has s + i)."""
        return list(self._seeds)

    def _seed_rows(self, seed: int | Sequence[int] | None) -> None:
        if seed is None:
            base = int(np.random.SeedSequence().entropy) % (2**63)  # type: ignore[arg-type]
            seeds = [base + i for i in range(self.num_envs)]
        elif isinstance(seed, int | np.integer):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = [int(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"reset(seed=[...]) needs one seed per row ({self.num_envs}); got {len(seeds)}")
        self._seeds = seeds
        self._row_rngs = [seeding.np_random(s)[0] for s in seeds]

    # ------------------------------------------------------------------ the API
    def reset(
        self, *, seed: int | Sequence[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Obs, dict[str, Any]]:
        """Reset every row. A seed restarts all randomness and the step counter (see module doc)."""
        if seed is not None or not self._row_rngs:
            self._seed_rows(seed)
            self.step_count = 0
        self.reset_idx(np.ones(self.num_envs, bool), options)
        obs = self._observe()
        if self.check_observations:
            self._check_observations(obs, "reset")
        return obs, {}

    def reset_idx(self, mask: NDArray[np.bool_], options: dict[str, Any] | None = None) -> None:
        """Start new episodes for the rows where ``mask`` is true, in place."""
        if not self._row_rngs:
            self._seed_rows(None)
        rows = np.flatnonzero(mask)
        if rows.size:
            self._reset_rows(rows, options)
            self.elapsed[rows] = 0
            self.episode_return[rows] = 0.0

    def step(
        self, actions: Any
    ) -> tuple[Obs, NDArray[np.float32], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]]:
        if not self._row_rngs:
            raise RuntimeError(f"{type(self).__name__}.step() called before reset()")
        actions = self._check_actions(actions)
        self.step_count += 1
        reward, terminated = self._advance(actions)
        truncated, done = np.empty(self.num_envs, np.bool_), np.empty(self.num_envs, np.bool_)
        # one compiled call for the bookkeeping of every row (a dozen numpy calls, most of a small batch's step)
        bad, ended = _finish_step(reward, terminated, self.elapsed, self.episode_return, self.max_episode_steps,
                                  truncated, done)  # fmt: skip
        if bad >= 0:
            raise RuntimeError(
                f"{type(self).__name__} gave row {bad} the reward {reward[bad]!r} at step {self.step_count}: rewards "
                "must be finite (a config the checks let through: please report it)"
            )
        info: dict[str, Any] = {}
        if ended:
            rows = np.flatnonzero(done)
            final = self._episode_info(rows)
            final["episode_return"] = self.episode_return[rows].astype(np.float32)
            final["episode_length"] = self.elapsed[rows].copy()
            info["final_info"] = {k: _scatter(v, rows, self.num_envs) for k, v in final.items()}
            info["final_info"].update({f"_{k}": done for k in final})
            if self.autoreset:
                info["final_obs"] = _rows_as_objects(self._observe(rows), rows, self.num_envs)
                info["_final_obs"] = done
                info["_final_info"] = done
                self.reset_idx(done)
        obs = self._observe()
        if self.check_observations:
            self._check_observations(obs, f"step {self.step_count}")
            if "final_obs" in info:
                for row in np.flatnonzero(done).tolist():
                    self._check_observations(_batch_of_one(info["final_obs"][row]), f"step {self.step_count}", row)
        return obs, reward, terminated, truncated, info

    def render(self) -> NDArray[np.uint8] | None:  # type: ignore[override]
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode='rgb_array'; returning None")
            return None
        return self._render_row(self.render_row)

    def close(self, **kwargs: Any) -> None:
        self.closed = True

    def _check_observations(self, obs: Obs, when: str, row: int | None = None) -> None:
        """``RuntimeError`` naming the row, the field and the values unless ``obs`` is finite and in the space."""
        space = self.single_observation_space
        parts = obs.items() if isinstance(obs, dict) else [(None, obs)]
        for key, values in parts:
            box = space[key] if isinstance(space, gym.spaces.Dict) and key is not None else space
            assert isinstance(box, gym.spaces.Box)
            flat = values.reshape(len(values), -1)
            low, high = np.broadcast_to(box.low, box.shape).ravel(), np.broadcast_to(box.high, box.shape).ravel()
            bad = ~np.isfinite(flat) | (flat < low) | (flat > high)
            if bad.any():
                k, j = (int(v[0]) for v in np.nonzero(bad))
                name = f"observation {key!r}" if key is not None else "observation"
                raise RuntimeError(
                    f"{type(self).__name__} at {when}: {name} entry {j} of row {row if row is not None else k} is "
                    f"{flat[k, j]!r}, outside [{low[j]!r}, {high[j]!r}] of {box}"
                )

    # ------------------------------------------------------------------ input checks
    def _check_actions(self, actions: Any) -> NDArray[Any]:
        space = self.single_action_space
        fast = self._fast_actions(actions, space)
        if fast is not None:
            return fast
        a = _numeric_actions(actions, space)
        if isinstance(space, gym.spaces.Discrete):
            a = a.reshape(-1) if a.ndim == 0 and self.num_envs == 1 else a
            if a.shape != (self.num_envs,):
                raise ValueError(f"actions must have shape ({self.num_envs},) for {space}; got shape {a.shape}")
            if not np.issubdtype(a.dtype, np.integer):  # 1.0 is refused too: a float is no action index
                raise ValueError(f"actions must be integers in [0, {space.n}) for {space}; got {a!r}")
            bad = (a < space.start) | (a >= space.start + space.n)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise ValueError(
                    f"action {a[i].item()!r} of row {i} is outside the action space {space} "
                    f"(valid: {space.start}..{space.start + space.n - 1})"
                )
            return a.astype(np.int64, copy=False)
        if isinstance(space, gym.spaces.Box):
            with np.errstate(over="ignore"):  # a float64 beyond float32: inf, refused below as outside the space
                a = np.asarray(a, dtype=space.dtype)
            if a.shape == space.shape and self.num_envs == 1:
                a = a[None]
            if a.shape != (self.num_envs, *space.shape):
                raise ValueError(
                    f"actions must have shape {(self.num_envs, *space.shape)} for {space}; got shape {a.shape}"
                )
            bad = ~np.isfinite(a) | (a < space.low) | (a > space.high)
            if bad.any():
                i = int(np.flatnonzero(bad.reshape(self.num_envs, -1).any(axis=1))[0])
                raise ValueError(f"action {a[i].tolist()!r} of row {i} is outside the action space {space}")
            return a
        raise TypeError(f"unsupported action space {space}")  # pragma: no cover

    def _fast_actions(self, actions: Any, space: gym.Space[Any]) -> NDArray[Any] | None:
        """The checked actions in a few cheap calls when they already have the right type and shape and lie
        in the space (the common case); None to take the general path, which names what is wrong."""
        n = self.num_envs
        if isinstance(space, gym.spaces.Discrete):
            lo, hi = int(space.start), int(space.start + space.n)
            if n == 1 and isinstance(actions, int | np.integer) and not isinstance(actions, bool | np.bool_):
                if lo <= actions < hi:  # a Python or numpy integer: the single-env face's usual action
                    return np.array([actions], np.int64)
                return None
            if type(actions) is np.ndarray and actions.dtype == np.int64 and actions.shape == (n,):
                if _all_in_range(actions, lo, hi):
                    return actions
            return None
        if self._finite_box is not None and isinstance(space, gym.spaces.Box):
            if type(actions) is not np.ndarray or actions.dtype != space.dtype:
                return None
            a = actions[None] if n == 1 and actions.shape == space.shape else actions
            # finite bounds: NaN and +-inf fail one of the two comparisons
            if a.shape == (n, *space.shape) and _all_in_box(a.reshape(n, -1), *self._finite_box):
                return a
        return None


def _numeric_actions(actions: Any, space: gym.Space[Any]) -> NDArray[Any]:
    """``actions`` as a real-number array; ``ValueError`` naming the action and the space for strings,
    bytes, mappings, bools, complex numbers, objects and integers too large for any float."""
    try:
        a = np.asarray(actions)
    except (ValueError, TypeError, OverflowError) as err:  # ragged nestings
        raise ValueError(
            f"action {actions!r} is not an array of numbers for the action space {space} ({err})"
        ) from None
    if a.dtype == object:  # None, mappings, integers beyond 64 bits (10**400), ragged nestings
        raise ValueError(f"action {actions!r} is not an array of numbers for the action space {space}")
    if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)):
        kind = {"b": "bools", "c": "complex numbers", "U": "strings", "S": "bytes"}.get(a.dtype.kind, a.dtype.name)
        raise ValueError(f"action {actions!r} holds {kind}, not numbers, for the action space {space}")
    return a


@nb.njit(cache=True)
def _finish_step(
    reward: NDArray[np.float32],
    terminated: NDArray[np.bool_],
    elapsed: NDArray[np.int64],
    episode_return: NDArray[np.float64],
    max_steps: int,
    truncated: NDArray[np.bool_],
    done: NDArray[np.bool_],
) -> tuple[int, int]:
    """Count the step of every row and write ``truncated`` (time limit, not terminated) and ``done``;
    return (first row with a reward that is not finite, else -1; rows done). Nothing changes on a bad reward."""
    for i in range(reward.shape[0]):
        if not np.isfinite(reward[i]):
            return i, 0
    ended = 0
    for i in range(reward.shape[0]):
        elapsed[i] += 1
        episode_return[i] += reward[i]
        truncated[i] = elapsed[i] >= max_steps and not terminated[i]
        done[i] = terminated[i] or truncated[i]
        ended += done[i]
    return -1, ended


@nb.njit(cache=True)
def _all_in_range(a: NDArray[np.int64], lo: int, hi: int) -> bool:
    for i in range(a.shape[0]):
        if a[i] < lo or a[i] >= hi:
            return False
    return True


@nb.njit(cache=True)
def _all_in_box(a: NDArray[Any], low: NDArray[Any], high: NDArray[Any]) -> bool:
    """Every entry of the rows of ``a`` within [low, high] (NaN is not)."""
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            if not (low[j] <= a[i, j] <= high[j]):
                return False
    return True


def _space_bytes(space: gym.Space[Any]) -> int:
    """Bytes of one sample of ``space`` (a Dict: its parts'; a Discrete: one integer)."""
    if isinstance(space, gym.spaces.Dict):
        return sum(_space_bytes(s) for s in space.spaces.values())
    shape = space.shape or ()
    itemsize = space.dtype.itemsize if space.dtype is not None else 8
    return int(np.prod(shape, dtype=np.int64)) * itemsize


def _batch_of_one(obs: Any) -> Obs:
    """One row's observation (a final observation) as a batch of one."""
    if isinstance(obs, dict):
        return {k: np.asarray(v)[None] for k, v in obs.items()}
    return np.asarray(obs)[None]


def _scatter(values: NDArray[Any], rows: NDArray[np.int64], n: int) -> NDArray[Any]:
    out = np.zeros((n, *values.shape[1:]), dtype=values.dtype)
    out[rows] = values
    return out


def _rows_as_objects(obs: Obs, rows: NDArray[np.int64], n: int) -> NDArray[np.object_]:
    """An object array of ``n`` entries holding, at ``rows``, the observations ``obs`` has for them."""
    out = np.full(n, None, dtype=object)
    for k, i in enumerate(rows):
        out[i] = {key: v[k] for key, v in obs.items()} if isinstance(obs, dict) else obs[k]
    return out
