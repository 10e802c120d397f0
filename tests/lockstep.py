"""The per-row seed rule, checked in lock-step: row i of a batch reset with seed s is the single env
reset with seed s + i, step for step, across episode ends (DESIGN.md, "Batched core").

Every env's test module runs :func:`assert_rows_are_singles` on its own options; it checks the
observations before each step, the rewards and end flags after it, and at each episode end the
batch's ``final_obs`` row and the ``final_info`` fields named in ``final_keys`` against what the
single env returned, then restarts the single env with a plain ``reset()`` (the batch restarts its
row by itself: same-step autoreset).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def leaves(obs: Any) -> list[Any]:
    """The arrays of an observation: a dict's entries in key order, or the array itself."""
    return [obs[k] for k in sorted(obs)] if isinstance(obs, dict) else [obs]


def row(obs: Any, i: int) -> Any:
    """Row ``i`` of a batched observation (a dict of arrays or one array)."""
    return {k: v[i] for k, v in obs.items()} if isinstance(obs, dict) else obs[i]


def assert_same(a: Any, b: Any) -> None:
    """Two observations are equal entry for entry, bit for bit."""
    for x, y in zip(leaves(a), leaves(b), strict=True):
        np.testing.assert_array_equal(x, y)


def assert_rows_are_singles(
    batch: Any,
    singles: Sequence[Any],
    actions: Sequence[Any],
    seed: int,
    final_keys: tuple[str, ...] = ("outcome",),
) -> int:
    """Step ``batch`` (reset with ``seed``) and ``singles[i]`` (reset with ``seed + i``) on ``actions[t][i]``
    and assert they agree throughout; returns how many episodes ended (over all rows)."""
    b_obs, _ = batch.reset(seed=seed)
    s_obs = [env.reset(seed=seed + i)[0] for i, env in enumerate(singles)]
    ended = 0
    for t, step_actions in enumerate(actions):
        for i in range(len(singles)):
            assert_same(row(b_obs, i), s_obs[i])
        b_obs, b_r, b_term, b_trunc, b_info = batch.step(np.stack([np.asarray(a) for a in step_actions]))
        for i, env in enumerate(singles):
            obs, r, term, trunc, info = env.step(step_actions[i])
            assert (r, term, trunc) == (b_r[i], b_term[i], b_trunc[i]), (t, i)
            if term or trunc:
                ended += 1
                if "final_obs" in b_info:
                    assert_same(b_info["final_obs"][i], obs)
                for key in final_keys:
                    assert b_info["final_info"][key][i] == info[key], (t, i, key)
                obs, _ = env.reset()
            s_obs[i] = obs
    return ended
