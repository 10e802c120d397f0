"""Checkpoints and resume under kills: every run resumes, loses at most one checkpoint interval, logs
strictly increasing steps, keeps its best model, and leaves no temporaries behind.

The kill-at-every-write-boundary tests run ``tests/kill_writes.py``: a tiny training run is killed
(``os._exit`` in a forked child: no cleanup, as SIGKILL) just before its k-th write to the run
folder, then resumed here. By default at every write of its first two checkpoints and of its end;
``HYPOTHESIS_PROFILE=long`` kills it at every write of the run.
"""

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from kill_writes import ROLLOUT, TINY, Scores
from navrl.agents.agent_file import read_meta
from navrl.agents.run_folder import latest_checkpoint, read_progress
from navrl.agents.train import resolve_config, train

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
HELPER = Path(__file__).with_name("kill_writes.py")
needs_fork = pytest.mark.skipif(not os.path.isdir("/proc/self/fd") or not hasattr(os, "fork"), reason="fork, /proc")


def _config(algo="ppo", **changes):
    overrides = {**TINY, **changes}
    if algo == "dqn":
        overrides["hyperparams"] = {"learning_starts": 64, "buffer_size": 2000, "batch_size": 32}
    return resolve_config("navrl/RoughTerrain-v0", algo, "zero", overrides)


def _kill_runs(config, root, kills="default"):
    """The census and the killed run folders of ``kill_writes.py`` (every boundary with ``LONG``)."""
    spec = root / "spec.json"
    spec.write_text(json.dumps({"config": config.__dict__, "root": str(root), "kills": "all" if LONG else kills}))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HELPER.parent), *sys.path])}
    done = subprocess.run(
        [sys.executable, str(HELPER), str(spec)], capture_output=True, text=True, env=env, timeout=1800
    )
    assert done.returncode == 0, done.stderr[-3000:]
    result = json.loads(done.stdout.strip().splitlines()[-1])
    return result["ops"], {int(k): code for k, code in result["codes"].items()}


def _steps(run):
    return [float(r[0]) for r in read_progress(run / "progress.csv")[1:] if r[0]]


def _hidden(run):
    return sorted(p.name for folder in (run, run / "checkpoints") if folder.is_dir() for p in folder.glob(".*"))


def _check_resumes(config, run, killed_at_steps):
    """Resume a killed run to its end; assert what a kill may cost and what it must not."""
    checkpoint = latest_checkpoint(run)
    saved = checkpoint.steps if checkpoint is not None else 0
    every = config.checkpoint_every
    assert killed_at_steps - saved <= every + ROLLOUT, run  # at most one interval (and the rollout in flight) lost
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "stopped before its first checkpoint", ...
        resume = (run / "config.yaml").is_file()  # killed before it was written: nothing to resume, start it
        final = train(config, run, resume=resume, progress=False, evaluator=Scores())
    steps = _steps(run)
    assert steps == sorted(set(steps)) and steps[-1] >= config.timesteps, (run, steps)  # strictly increasing
    assert read_meta(final)["timesteps"] >= config.timesteps
    assert _hidden(run) == [], run  # no temporaries of the killed writes are left
    newest = latest_checkpoint(run)
    assert newest is not None and [p.name for p in (run / "checkpoints").iterdir()] == [newest.path.name]
    rows = read_progress(run / "progress.csv")
    column = rows[0].index("eval/success_rate")
    evals = [float(r[column]) for r in rows[1:] if r[column]]
    assert read_meta(run / "best_model.zip")["selection_success"] >= max(evals), run  # never a worse model


@needs_fork
def test_a_kill_at_every_write_boundary_resumes_and_keeps_the_log_and_best_model(tmp_path):
    config = _config()
    ops, codes = _kill_runs(config, tmp_path)
    assert {"fsync", "rename", "replace", "rmtree", "row"} <= {op for op, _, _ in ops} and len(ops) > 40
    assert len(codes) >= 30 and all(code == 0 for code in codes.values()), codes  # every child reached its kill
    for k in codes:
        _check_resumes(config, tmp_path / f"kill-{k}", ops[k][2])


@needs_fork
def test_a_kill_inside_an_off_policy_checkpoint_keeps_model_and_replay_buffer_together(tmp_path):
    """The replay buffer is written inside the checkpoint: a kill anywhere leaves a model and its buffer of one step."""
    config = _config("dqn", eval_every=0)
    ops, codes = _kill_runs(config, tmp_path, "replay")
    assert len(codes) >= 10 and any(path.endswith("replay_buffer.pkl") for _, path, _ in ops)
    assert all(code == 0 for code in codes.values()), codes
    for k in codes:
        checkpoint = latest_checkpoint(tmp_path / f"kill-{k}")
        if checkpoint is not None:
            assert checkpoint.replay is not None and read_meta(checkpoint.model)["timesteps"] == checkpoint.steps
        _check_resumes(config, tmp_path / f"kill-{k}", ops[k][2])


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A tiny run trained to its end with the scripted scores (best 0.75 at step 512, last 0.2)."""
    run = tmp_path_factory.mktemp("finished") / "run"
    train(_config(), run, progress=False, evaluator=Scores())
    return run


def _copy(run, tmp_path):
    shutil.copytree(run, tmp_path / "run", ignore=shutil.ignore_patterns("train.lock"))
    return tmp_path / "run"


def test_resuming_a_finished_run_keeps_its_best_model(finished_run, tmp_path):
    """Regression: a resume with nothing left to train never ran the callback's start, so its best was
    forgotten and the final evaluation (0.2) replaced best_model.zip (0.75)."""
    run = _copy(finished_run, tmp_path)
    assert read_meta(run / "best_model.zip")["selection_success"] == 0.75
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        train(_config(), run, resume=True, progress=False, evaluator=Scores())
        assert read_meta(run / "best_model.zip")["selection_success"] == 0.75
        longer = _config(timesteps=8 * ROLLOUT)  # two more rollouts: 0.9 at 1792, 0.5 at 2048
        train(longer, run, resume=True, progress=False, evaluator=Scores())
    best = read_meta(run / "best_model.zip")
    assert best["selection_success"] == 0.9 and best["timesteps"] == 7 * ROLLOUT
    steps = _steps(run)
    assert steps == sorted(set(steps)) and steps[-1] == 8 * ROLLOUT  # the final evaluations merged into the last row


def test_a_fresh_start_over_a_run_stopped_before_its_first_checkpoint_starts_a_new_log(finished_run, tmp_path):
    """Regression: progress.csv went 1024, 2048, 1024, 2048 when a run killed before its first
    checkpoint was started again in the same folder."""
    run = _copy(finished_run, tmp_path)
    shutil.rmtree(run / "checkpoints")
    (run / "final_model.zip").unlink()
    with pytest.warns(UserWarning, match=r"held a run stopped before its first checkpoint: removed its config.yaml"):
        train(_config(eval_every=0, timesteps=2 * ROLLOUT), run, progress=False, evaluator=Scores())
    assert _steps(run) == [ROLLOUT, 2 * ROLLOUT]
    (run / "notes.txt").write_text("mine")  # not a file of the run: left alone
    shutil.rmtree(run / "checkpoints")
    (run / "final_model.zip").unlink()
    with pytest.warns(UserWarning, match=r"training starts again from step 0"):  # --resume: the same
        train(_config(eval_every=0, timesteps=ROLLOUT), run, resume=True, progress=False, evaluator=Scores())
    assert _steps(run) == [ROLLOUT] and (run / "notes.txt").read_text() == "mine"


def test_a_fresh_start_over_a_checkpointed_or_finished_run_is_refused(finished_run, tmp_path):
    run = _copy(finished_run, tmp_path)
    with pytest.raises(ValueError, match=r"already holds a run \(checkpoint at 1536 steps\); resume it \(--resume\)"):
        train(_config(), run, progress=False, evaluator=Scores())
    shutil.rmtree(run / "checkpoints")
    with pytest.raises(ValueError, match=r"already holds a run \(final_model.zip\)"):
        train(_config(), run, progress=False, evaluator=Scores())
    with pytest.raises(ValueError, match=r"cannot resume: .*config.yaml does not exist"):
        train(_config(), tmp_path / "nothing", resume=True, progress=False, evaluator=Scores())


def test_stale_temporaries_of_killed_writes_are_removed(finished_run, tmp_path):
    """Regression: killed writes left .last.zip.*.zip (and replay-buffer, manifest) temporaries behind."""
    run = _copy(finished_run, tmp_path)
    stale = [
        run / "checkpoints" / ".last.zip.abc123.zip",
        run / "checkpoints" / ".last_replay_buffer.tmp.pkl",
        run / "checkpoints" / ".tmp-xyz" / "model.zip",
        run / "checkpoints" / ".trash-step-000000000512" / "model.zip",
        run / ".best_model.zip.q1w2.zip",
        run / ".progress.csv.e3r4.tmp",
    ]
    for path in stale:
        path.parent.mkdir(exist_ok=True)
        path.write_bytes(b"half")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        train(_config(), run, resume=True, progress=False, evaluator=Scores())
    assert _hidden(run) == []


def test_run_folders_of_the_last_zip_layout_still_resume(finished_run, tmp_path):
    """Folders written before checkpoint directories (checkpoints/last.zip + last.json) resume at the
    model's own step, also after a kill between those two writes (last.json behind or absent)."""
    for case, record in (("same", {"steps": 1536}), ("behind", {"steps": 1024}), ("absent", None)):
        run = tmp_path / case
        shutil.copytree(finished_run, run, ignore=shutil.ignore_patterns("train.lock"))
        checkpoint = latest_checkpoint(run)
        assert checkpoint is not None
        shutil.move(checkpoint.model, run / "checkpoints" / "last.zip")
        shutil.rmtree(checkpoint.path)
        if record is not None:
            (run / "checkpoints" / "last.json").write_text(json.dumps(record))
        legacy = latest_checkpoint(run)
        assert legacy is not None and legacy.legacy and legacy.steps == 1536
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            final = train(_config(timesteps=7 * ROLLOUT), run, resume=True, progress=False, evaluator=Scores())
        assert read_meta(final)["timesteps"] == 7 * ROLLOUT and _steps(run)[-2:] == [1536, 7 * ROLLOUT]
        assert sorted(p.name for p in (run / "checkpoints").iterdir()) == ["step-000000001792"]  # old files gone


def test_a_damaged_checkpoint_is_named_and_the_one_before_it_used(finished_run, tmp_path):
    run = _copy(finished_run, tmp_path)
    newest = latest_checkpoint(run)
    assert newest is not None
    older = run / "checkpoints" / "step-000000001024"
    shutil.copytree(newest.path, older)  # a complete older checkpoint (its manifest says 1536, but a valid one)
    model = newest.path / "model.zip"
    data = bytearray(model.read_bytes())
    data[len(data) // 2] ^= 0xFF
    model.write_bytes(bytes(data))  # same size, other bytes: only the hash tells
    with pytest.warns(
        UserWarning, match=r"skipped damaged checkpoint\(s\): checkpoint file .*model.zip does not match"
    ):
        assert getattr(latest_checkpoint(run), "path", None) == older
    shutil.rmtree(older)
    with pytest.raises(ValueError, match=r"no usable checkpoint in .*model.zip does not match the SHA-256"):
        latest_checkpoint(run)
    (newest.path / "checkpoint.json").write_text("{")
    with pytest.raises(ValueError, match=r"checkpoint manifest .*checkpoint.json is not readable JSON"):
        latest_checkpoint(run)
    (newest.path / "checkpoint.json").write_text(json.dumps({"format": 2, "files": {}}))
    with pytest.raises(ValueError, match=r"checkpoint.json lacks an integer 'steps'"):
        latest_checkpoint(run)


def test_progress_csv_junk_is_named_and_a_torn_last_row_dropped(tmp_path):
    from navrl.agents.run_folder import truncate_progress
    from navrl.agents.train import CSV_COLUMNS

    path = tmp_path / "progress.csv"
    header = ",".join(CSV_COLUMNS)
    path.write_text(f"{header}\n256,1,2\n512,1,2\n768,1")  # killed in the middle of its last row
    assert [r[0] for r in read_progress(path)[1:]] == ["256", "512"]
    truncate_progress(path, 256)
    assert path.read_text() == f"{header}\n256,1,2\n"
    path.write_text(f"{header}\n256,1,2\nabc,1,2\n")
    with pytest.raises(ValueError, match=rf"{path} line 3: 'abc,1,2' does not start with a step count"):
        read_progress(path)
    path.write_text("garbage\n")
    with pytest.raises(ValueError, match=rf"{path} line 1: not a navrl progress.csv header"):
        read_progress(path)
    path.write_bytes(b"\xff\xfe")
    with pytest.raises(ValueError, match=rf"{path} is not a readable progress.csv"):
        read_progress(path)


def test_a_second_train_in_the_same_folder_is_refused(tmp_path):
    from navrl.agents.run_folder import run_lock

    with run_lock(tmp_path), pytest.raises(ValueError, match=r"another navrl train is running in .*train.lock"):
        train(_config(), tmp_path, progress=False, evaluator=Scores())


def test_sigkills_at_random_moments_of_navrl_train_all_resume(tmp_path):
    """``navrl train`` (then ``--resume``) killed with SIGKILL at random moments (3 kills; 20 with
    ``HYPOTHESIS_PROFILE=long``): after each the log's steps strictly increase and the checkpoint
    never goes back; the last resume finishes the run."""
    run, rng = tmp_path / "run", random.Random(23)
    sets = ["num_envs=16", f"checkpoint_every={2 * ROLLOUT}", "eval_test_set=''", "hyperparams.n_steps=16",
            "hyperparams.batch_size=256", "hyperparams.n_epochs=1",
            "env={terrain: {size_m: 40.0}, pool: {size: 2}}"]  # fmt: skip
    base = [sys.executable, "-m", "navrl.cli", "train", "--sensing", "zero", "--timesteps", str(40 * ROLLOUT)]
    base += ["--no-progress", "--out", str(run)] + [a for s in sets for a in ("--set", s)]
    saved = 0
    for _ in range(20 if LONG else 3):
        resume = ["--resume"] if (run / "config.yaml").is_file() else []
        proc = subprocess.Popen(base + resume, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        time.sleep(rng.uniform(1.0, 12.0))  # the import takes seconds: some kills come before any write
        if proc.poll() is not None:  # it finished (or failed) before the kill
            assert proc.returncode == 0, proc.communicate()[1].decode()[-2000:]
            break
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        checkpoint = latest_checkpoint(run)
        steps = _steps(run) if (run / "progress.csv").exists() else []
        assert steps == sorted(set(steps))
        now = checkpoint.steps if checkpoint is not None else 0
        assert now >= saved
        saved = now
    resume = ["--resume"] if (run / "config.yaml").is_file() else []
    done = subprocess.run(base + resume, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=600)
    assert done.returncode == 0, done.stderr.decode()[-2000:]
    steps = _steps(run)
    assert steps == sorted(set(steps)) and steps[-1] == 40 * ROLLOUT
    assert read_meta(run / "final_model.zip")["timesteps"] == 40 * ROLLOUT and _hidden(run) == []
