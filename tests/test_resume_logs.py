"""Issue 23: TensorBoard after a resume, and the SB3 face's step_async checks."""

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
    """A run killed after its checkpoint at 2 rollouts had logged rollouts 3 and 4 to TensorBoard: the
    resume logs them again; every tag's steps must still increase strictly (no restart at 0, no duplicates)."""
    from torch.utils.tensorboard import SummaryWriter

    run = tmp_path / "run"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        train(_config(timesteps=2 * ROLLOUT), run, progress=False, evaluator=Scores())  # checkpoint at 2 rollouts
        killed = SummaryWriter(str(run / "tb"))  # what the killed run had logged after it
        for step in (3 * ROLLOUT, 4 * ROLLOUT):
            for tag in ("time/fps", "eval/success_rate", "train/approx_kl"):
                killed.add_scalar(tag, 0.0, step)
        killed.close()
        train(_config(timesteps=4 * ROLLOUT), run, resume=True, progress=False, evaluator=Scores())
    steps = _tb_steps(run)
    assert {"eval/success_rate", "time/fps", "train/approx_kl"} <= set(steps)
    for tag, seen in steps.items():
        assert seen == sorted(set(seen)), (tag, seen)  # strictly increasing: no duplicate, no restart
    assert steps["time/fps"] == [k * ROLLOUT for k in range(1, 5)]
    assert steps["eval/success_rate"] == [ROLLOUT, 2 * ROLLOUT, 3 * ROLLOUT, 4 * ROLLOUT]  # the final ones once
    assert steps["train/approx_kl"][-1] == 4 * ROLLOUT  # the last update's values once at the last step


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
