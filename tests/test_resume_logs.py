"""Issue 23: TensorBoard after a resume, and the SB3 face's step_async checks."""

import shutil
import warnings

import numpy as np
import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

import navrl
from kill_writes import ROLLOUT, TINY, Scores
from navrl.agents.train import resolve_config, train


def _config(**changes):
    return resolve_config("navrl/RoughTerrain-v0", "ppo", "zero", {**TINY, **changes})


def _tb_steps(run):
    events = EventAccumulator(str(run / "tb"), size_guidance={"scalars": 0})
    events.Reload()
    return {tag: [e.step for e in events.Scalars(tag)] for tag in events.Tags()["scalars"]}


def test_tensorboard_steps_run_on_from_the_checkpoint_after_a_resume(tmp_path):
    """A run killed after its checkpoint at 6 rollouts had logged up to 8 to TensorBoard: the resume
    logs 7 and 8 again; every tag's steps must still increase strictly (no restart at 0, no duplicates)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ahead = tmp_path / "ahead"
        train(_config(timesteps=8 * ROLLOUT), ahead, progress=False, evaluator=Scores())
        run = tmp_path / "run"
        train(_config(), run, progress=False, evaluator=Scores())  # checkpoint at 6 rollouts
        shutil.rmtree(run / "tb")
        shutil.copytree(ahead / "tb", run / "tb")  # what the killed run had logged: up to 8 rollouts
        train(_config(timesteps=8 * ROLLOUT), run, resume=True, progress=False, evaluator=Scores())
    steps = _tb_steps(run)
    assert "eval/success_rate" in steps and "time/fps" in steps
    for tag, seen in steps.items():
        assert seen == sorted(set(seen)), (tag, seen)  # strictly increasing: no duplicate, no restart
    assert steps["time/fps"] == [k * ROLLOUT for k in range(1, 9)]
    assert steps["eval/success_rate"][-1] == 8 * ROLLOUT  # the final evaluation, once


@pytest.fixture
def sb3():
    env = navrl.make_sb3_vec("navrl/RoughTerrain-v0", num_envs=2, sensing="zero", **TINY["env"])
    env.reset()
    return env


@pytest.mark.parametrize(
    ("actions", "pattern"),
    [
        (None, r"action None is not an array of numbers for the action space Discrete\(3\)"),
        (np.zeros(3, np.int64), r"actions must have shape \(2,\) for Discrete\(3\); got shape \(3,\)"),
        (np.zeros((2, 2), np.int64), r"actions must have shape \(2,\)"),
        (np.array(["a", "b"]), r"holds strings, not numbers"),
        (np.array([0, 5]), r"action 5 of row 1 is outside the action space Discrete\(3\)"),
    ],
)
def test_sb3_step_async_refuses_a_bad_batch_naming_it(sb3, actions, pattern):
    """Regression: step_async(None) then step_wait() said 'step_wait() called without step_async()'."""
    with pytest.raises(ValueError, match=pattern):
        sb3.step_async(actions)
    with pytest.raises(RuntimeError, match=r"step_wait\(\) called without step_async\(\)"):
        sb3.step_wait()  # the refused batch is not kept
    obs, reward, _done, _infos = sb3.step(np.array([0, 1]))  # the env is unchanged and usable
    assert obs.shape == (2, 3) and reward.shape == (2,) and np.isfinite(reward).all()
