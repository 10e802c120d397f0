"""Bad command lines and damaged run folders: found before any work, one line naming the input, exit 2."""

import json
import os
import shutil
import string

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from navrl.agents.train import TrainConfig, parse_overrides, resolve_config, train
from navrl.cli import main

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
TINY = ["--sensing", "zero", "--timesteps", "256", "--no-progress", "--set", "num_envs=16",
        "--set", "hyperparams.n_steps=16", "--set", "hyperparams.batch_size=256", "--set", "hyperparams.n_epochs=1",
        "--set", "env={terrain: {size_m: 40.0}, pool: {size: 2}}"]  # fmt: skip


def _error(capsys):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


@pytest.mark.parametrize("command", ["train", "eval"])
def test_an_unwritable_out_is_found_before_any_work(tmp_path, capsys, command):
    (tmp_path / "file").write_text("x")
    args = ["train", *TINY] if command == "train" else ["eval", "--policy", "greedy"]
    assert main([*args, "--out", str(tmp_path / "file")]) == 2
    assert f"--out {tmp_path / 'file'} is a file, not a folder" in _error(capsys)
    assert main([*args, "--out", str(tmp_path / "file" / "run")]) == 2
    assert f"lies under {tmp_path / 'file'}, which is a file" in _error(capsys)
    if os.geteuid() != 0:  # root writes into read-only folders
        (tmp_path / "ro").mkdir(mode=0o500)
        assert main([*args, "--out", str(tmp_path / "ro" / "run")]) == 2
        assert "cannot write in" in _error(capsys)


@pytest.mark.parametrize(
    ("override", "pattern"),
    [
        ("env=5", r"env options must be key=value pairs"),
        ("hyperparams=5", r"TrainConfig.hyperparams must be a mapping \(--set hyperparams.KEY=VALUE\); got 5"),
        ("hyperparams.gamma=abc", r"hyperparams.gamma must be a finite number \(PPO's default: 0.99\); got 'abc'"),
        ("hyperparams.normalize_advantage=3", r"hyperparams.normalize_advantage must be true or false"),
        ("hyperparams.learning_rate=fast", r"hyperparams.learning_rate must be a number > 0"),
        ("eval_test_set=rough-terrain-vall", r"rough-terrain-vall"),
        ("eval_test_set=nope.json", r"test set file .*nope.json does not exist"),
        ("seed=abc", r"TrainConfig.seed must be an integer; got 'abc'"),
        ("env={a: [1", r"the value is not valid YAML \(.*\)$"),
    ],
)
def test_bad_train_overrides_are_refused_before_training(tmp_path, capsys, override, pattern):
    import re

    assert main(["train", *TINY, "--set", override, "--out", str(tmp_path / "run")]) == 2
    err = _error(capsys)
    assert re.search(pattern, err), err
    assert not (tmp_path / "run").exists()  # nothing trained, nothing written


def test_a_test_set_file_naming_an_unregistered_env_is_refused(tmp_path, capsys):
    """Regression: Gymnasium's NameNotFound traceback."""
    from navrl.eval.test_sets import load_test_set

    data = json.loads(load_test_set("rough-terrain-val").to_json())
    (tmp_path / "set.json").write_text(json.dumps({**data, "env_id": "navrl/Nowhere-v0"}))
    assert main(["eval", "--policy", "greedy", "--test-set", str(tmp_path / "set.json"), "--out", str(tmp_path)]) == 2
    assert "env_id 'navrl/Nowhere-v0' is not a registered env; navrl's: navrl/" in _error(capsys)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A finished tiny run folder (no evaluation)."""
    out = tmp_path_factory.mktemp("cli") / "run"
    assert main(["train", *TINY, "--set", "eval_test_set=''", "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize(
    ("damage", "pattern"),
    [
        ({"config.yaml": ""}, r"cannot resume: .*config.yaml holds no 'config' mapping \(empty or not navrl train's\)"),
        ({"config.yaml": "config: [1, 2"}, r"cannot resume: .*config.yaml is not readable YAML \("),
        ({"config.yaml": "- a\n- b\n"}, r"config.yaml holds no 'config' mapping"),
        ({"config.yaml": "config: {epochs: 3}\n"}, r"config.yaml has unknown train option\(s\) \['epochs'\]"),
        ({"config.yaml": "config: {timesteps: -5}\n"}, r"config.yaml: TrainConfig.timesteps must be an integer >= 1"),
        ({"progress.csv": "time/total_timesteps,x\nabc,1\n"}, r"progress.csv line 2: 'abc,1' does not start"),
        ({"progress.csv": "junk\n"}, r"progress.csv line 1: not a navrl progress.csv header"),
        ({"config.yaml": None}, r"cannot resume: .*config.yaml does not exist"),
    ],
)  # fmt: skip
def test_a_damaged_run_folder_is_named_on_resume(run, tmp_path, capsys, damage, pattern):
    import re

    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    for name, text in damage.items():
        (copy / name).unlink() if text is None else (copy / name).write_text(text)
    assert main(["train", "--resume", "--no-progress", "--out", str(copy)]) == 2
    err = _error(capsys)
    assert re.search(pattern, err), err


def test_an_old_layout_run_folder_whose_last_json_lacks_steps_resumes(run, tmp_path):
    """Regression: last.json without 'steps' (or empty) was a KeyError traceback; the model's own step is used."""
    from navrl.agents.run_folder import latest_checkpoint

    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    checkpoint = latest_checkpoint(copy)
    assert checkpoint is not None
    shutil.move(checkpoint.model, copy / "checkpoints" / "last.zip")
    shutil.rmtree(checkpoint.path)
    for text in ("{}", ""):
        (copy / "checkpoints" / "last.json").write_text(text)
        assert getattr(latest_checkpoint(copy), "steps", None) == 256
    assert main(["train", "--resume", "--no-progress", "--out", str(copy)]) == 0


def test_the_final_model_is_saved_before_the_final_evaluation(tmp_path):
    """Regression: an evaluation failing at the end of training left no final_model.zip."""
    config = resolve_config("navrl/RoughTerrain-v0", "ppo", "zero", parse_overrides([*TINY[6::2], "timesteps=256"]))

    class Failing:
        set_name = "failing"

        def __call__(self, model, meta):
            raise RuntimeError("the evaluation broke")

    with pytest.raises(RuntimeError, match="the evaluation broke"):
        train(config, tmp_path / "run", progress=False, evaluator=Failing())
    assert (tmp_path / "run" / "final_model.zip").is_file()


def test_an_os_error_is_one_line_with_exit_1(tmp_path, capsys, monkeypatch):
    """A full disk during training: one line (the previous checkpoint stays, atomic writes), exit 1."""
    import navrl.agents.train as train_module

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(train_module, "train", full)
    assert main(["train", *TINY, "--set", "eval_test_set=''", "--out", str(tmp_path / "run")]) == 1
    assert _error(capsys) == "navrl train: error: [Errno 28] No space left on device"


KEYS = st.sampled_from(
    ["timesteps", "seed", "num_envs", "torch_threads", "checkpoint_every", "eval_every", "select_on_test",
     "max_minutes", "env", "hyperparams", "hyperparams.gamma", "hyperparams.n_steps", "hyperparams.learning_rate",
     "hyperparams.normalize_advantage", "hyperparams.clip_range", "hyperparams.policy_kwargs", "eval_test_set"]
)  # fmt: skip
VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-(10**30), 10**30), st.floats(), st.text(string.printable, max_size=12),
    st.lists(st.integers(-5, 5), max_size=3), st.dictionaries(st.sampled_from(["a", "start", "end"]), st.floats(0, 1)),
)  # fmt: skip


@settings(max_examples=400 if LONG else 15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(KEYS, VALUES), min_size=1, max_size=3))
def test_fuzzed_overrides_resolve_or_fail_with_a_value_error(pairs):
    """Any ``--set KEY=VALUE`` resolves to a config, or is refused with a ValueError: no other exception."""
    from navrl.eval.training import training_evaluator

    items = [f"{key}={yaml.safe_dump(value, default_flow_style=True).strip().removesuffix('...').strip()}"
             for key, value in pairs]  # fmt: skip
    try:
        config = resolve_config("navrl/RoughTerrain-v0", "ppo", "zero", parse_overrides(items))
        if any(key == "eval_test_set" for key, _ in pairs):
            training_evaluator(config)
    except ValueError as err:
        assert "\n" not in str(err)
    else:
        assert isinstance(config, TrainConfig)


@pytest.mark.parametrize(
    ("extra", "refused"),
    [(["--set", "hyperparams.gamma=0.9"], "['hyperparams.gamma']"), (["--seed", "3"], "['seed']")],
)
def test_a_resume_changing_what_is_learned_is_refused(run, tmp_path, capsys, extra, refused):
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    assert main(["train", "--resume", "--no-progress", *extra, "--out", str(copy)]) == 2
    assert f"it may change only --timesteps and --set max_minutes=, not {refused}" in _error(capsys)


def test_a_resume_may_repeat_the_options_that_started_the_run(run, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    assert main(["train", "--resume", *TINY, "--set", "eval_test_set=''", "--out", str(copy)]) == 0


def test_a_finished_run_is_extended_by_a_resume_with_more_timesteps(run, tmp_path):
    """``--resume --timesteps N`` continues a finished run to N steps on its saved config (a longer run)."""
    from navrl.agents.agent_file import load_model

    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    assert main(["train", "--resume", "--no-progress", "--timesteps", "512", "--set", "max_minutes=5",
                 "--out", str(copy)]) == 0  # fmt: skip
    saved = yaml.safe_load((copy / "config.yaml").read_text())["config"]
    assert (saved["timesteps"], saved["max_minutes"]) == (512, 5)
    assert load_model(copy / "final_model.zip")[0].num_timesteps == 512
