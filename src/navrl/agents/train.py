"""``navrl train``: SB3 / sb3-contrib algorithms on the batched env, with checkpoints and resume.

One run folder holds everything about a run:

- ``config.yaml``: the resolved config (preset + overrides), the navrl version and git commit;
- ``progress.csv``: one row per rollout (fixed columns, appended; see :data:`CSV_COLUMNS`);
- ``tb/``: TensorBoard logs (episode return and length, success rate, losses, evaluation);
- ``checkpoints/last.zip`` (+ ``last_replay_buffer.pkl`` for off-policy algorithms) every
  ``checkpoint_every`` steps, written atomically, and ``checkpoints/last.json`` with its step;
- ``best_model.zip`` (best success on the evaluation test set) and ``final_model.zip``: agent
  files (:mod:`navrl.agents.agent_file`) that ``navrl eval --policy agent:PATH`` runs.

``resume`` continues from the last checkpoint without resetting the timestep counter (seed 003,
"training protocol"), with the replay buffer where there is one; at most the steps since that
checkpoint are lost. The environment restarts from a seed derived from the checkpoint step.

A little over 500 lines on purpose: presets, the run folder, checkpoints and the run callback are
one pipeline (the one way to train, issue 14); the algorithms and buffers live elsewhere.
"""

from __future__ import annotations

import copy
import csv
import importlib
import json
import math
import os
import re
import subprocess
import time
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import yaml
from stable_baselines3.common.logger import KVWriter

import navrl
from navrl.agents.agent_file import META_NAME, env_config_of, read_meta, save_agent
from navrl.agents.algorithms import get_algorithm
from navrl.core.io import atomic_write_json, atomic_write_text

PRESET_FILES = {
    "navrl/RoughTerrain-v0": "rough_terrain.yaml",
    "navrl/Moose-v0": "moose.yaml",
    "navrl/LidarNav-v0": "lidar_nav.yaml",
    "navrl/IndoorExplore-v0": "indoor_explore.yaml",
    "navrl/UAVGoalNav-v0": "uav_goal_nav.yaml",
    "navrl/WaypointNav3D-v0": "waypoint_nav3d.yaml",
    "navrl/WaypointExplore-v0": "waypoint_explore.yaml",
}
CSV_COLUMNS = (
    "time/total_timesteps",
    "time/fps",
    "time/elapsed_s",
    "rollout/ep_rew_mean",
    "rollout/ep_len_mean",
    "rollout/success_rate",
    "train/loss",
    "train/value_loss",
    "train/policy_gradient_loss",
    "train/entropy_loss",
    "train/critic_loss",
    "train/actor_loss",
    "eval/success_rate",
)


@dataclass(frozen=True)
class TrainConfig:
    """Everything a run needs; printed and saved with it."""

    env_id: str = "navrl/RoughTerrain-v0"
    sensing: str = "local-ahead"
    algo: str = "ppo"
    timesteps: int = 1_000_000
    """Total environment steps (over all robots)."""
    seed: int = 0
    num_envs: int = 256
    """Robots simulated at once (rows of the batched env)."""
    torch_threads: int = 1
    env: dict[str, Any] = field(default_factory=dict)
    """Env options (``navrl.make_vec`` keywords)."""
    hyperparams: dict[str, Any] = field(default_factory=dict)
    """Keyword arguments of the algorithm's constructor."""
    checkpoint_every: int = 100_000
    eval_every: int = 0
    """Evaluate on ``eval_test_set`` every this many steps (0: only at the end)."""
    eval_test_set: str = "auto"
    """Set of the periodic and the final evaluation, on which ``best_model.zip`` is selected:
    ``"auto"`` is the env's validation set (``rough-terrain-val``, ``moose-val``, ``lidar-nav-val``),
    or a set's name or file; ``""``: no evaluation, no ``best_model.zip``."""
    select_on_test: bool = False
    """Allow ``eval_test_set`` to be a test set (refused otherwise: a model kept for its score on
    the set it is reported on is optimistic). Agent files record the set they were selected on."""
    max_minutes: float = 0.0
    """Wall-clock budget of this invocation (0: none); training stops at the first step past it,
    then checkpoints, evaluates and saves as at the end of ``timesteps``."""

    def __post_init__(self) -> None:
        for name in ("timesteps", "num_envs", "torch_threads", "checkpoint_every"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"TrainConfig.{name} must be an integer >= 1; got {value!r}")
        if not isinstance(self.eval_every, int) or self.eval_every < 0:
            raise ValueError(f"TrainConfig.eval_every must be an integer >= 0; got {self.eval_every!r}")
        if self.eval_test_set is None:  # `--set eval_test_set=` (YAML reads an empty value as null)
            object.__setattr__(self, "eval_test_set", "")
        if not isinstance(self.eval_test_set, str):
            raise ValueError(f"TrainConfig.eval_test_set must be a set name, a file or ''; got {self.eval_test_set!r}")
        if not isinstance(self.select_on_test, bool):
            raise ValueError(f"TrainConfig.select_on_test must be true or false; got {self.select_on_test!r}")
        if not isinstance(self.max_minutes, int | float) or not math.isfinite(self.max_minutes) or self.max_minutes < 0:
            raise ValueError(f"TrainConfig.max_minutes must be a number >= 0 (0: no budget); got {self.max_minutes!r}")
        get_algorithm(self.algo)


def _merge(base: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for key, value in new.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["hyperparams.learning_rate=1e-3", "num_envs=64"]`` -> a nested dict (values parsed as YAML)."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise ValueError(f"an override must look like key=value or a.b=value; got {item!r}")
        try:
            value = yaml.safe_load(raw)
        except yaml.YAMLError as err:
            raise ValueError(f"override {item!r}: the value is not valid YAML ({err})") from None
        if isinstance(value, str) and _FLOAT.fullmatch(value.strip()):
            value = float(value)  # YAML 1.1 reads 1e-3 (no dot) as a string
        node = out
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return out


def resolve_config(env_id: str, algo: str, sensing: str, overrides: dict[str, Any] | None = None) -> TrainConfig:
    """The env's preset for ``algo`` (and ``sensing``), then ``overrides``."""
    get_algorithm(algo)
    if env_id not in PRESET_FILES:
        raise ValueError(f"no presets for env {env_id!r}; known: {', '.join(PRESET_FILES)}")
    text = resources.files("navrl.agents").joinpath("presets", PRESET_FILES[env_id]).read_text()
    presets = yaml.safe_load(text)
    if algo not in presets:
        known = ", ".join(k for k in presets if k != "env_id")
        raise ValueError(f"no preset for algorithm {algo!r} on {env_id}; presets: {known}")
    preset = dict(presets[algo])
    per_sensing = preset.pop("sensing", {}) or {}
    resolved = _merge(preset, per_sensing.get(sensing, {}))
    resolved = _merge(resolved, overrides or {})
    resolved.update(env_id=env_id, algo=algo, sensing=sensing)
    unknown = sorted(set(resolved) - {f for f in TrainConfig.__dataclass_fields__})
    if unknown:
        raise ValueError(f"unknown train option(s) {unknown}; allowed: {', '.join(TrainConfig.__dataclass_fields__)}")
    return TrainConfig(**resolved)


def git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, cwd=Path(__file__).parent
        )
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _policy_kwargs(kwargs: dict[str, Any]) -> dict[str, Any]:
    kwargs = dict(kwargs)
    extractor = kwargs.get("features_extractor_class")
    if isinstance(extractor, str) and ":" in extractor:  # "package.module:Class"
        module_name, _, cls_name = extractor.partition(":")
        try:
            kwargs["features_extractor_class"] = getattr(importlib.import_module(module_name), cls_name)
        except (ImportError, AttributeError) as err:
            raise ValueError(f"features_extractor_class {extractor!r} cannot be imported: {err}") from None
    elif isinstance(extractor, str):  # navrl's extractors first, then SB3's (CombinedExtractor, ...)
        from stable_baselines3.common import torch_layers

        from navrl.agents import extractors

        for module in (extractors, torch_layers):
            if hasattr(module, extractor):
                kwargs["features_extractor_class"] = getattr(module, extractor)
                break
        else:
            raise ValueError(
                f"unknown features_extractor_class {extractor!r} (looked in navrl.agents.extractors and "
                "stable_baselines3.common.torch_layers; name any other as 'package.module:Class')"
            )
    return kwargs


def make_env(config: TrainConfig, seed: int) -> Any:
    venv = navrl.make_sb3_vec(config.env_id, num_envs=config.num_envs, sensing=config.sensing, **config.env)
    venv.seed(seed)
    return venv


def _learning_rate(value: Any) -> Any:
    """A number, or ``{start, end[, end_fraction]}``: linear from ``start`` to ``end`` over the first
    ``end_fraction`` (default 1) of ``timesteps``, then constant (SB3's ``LinearSchedule``)."""
    if not isinstance(value, dict):
        return value
    from stable_baselines3.common.utils import LinearSchedule

    unknown = set(value) - {"start", "end", "end_fraction"}
    if unknown or not {"start", "end"} <= set(value):
        raise ValueError(
            "hyperparams.learning_rate as a schedule needs keys start, end (and optionally end_fraction); "
            f"got {value!r}"
        )
    start, end, fraction = value["start"], value["end"], value.get("end_fraction", 1.0)
    for key, number in (("start", start), ("end", end), ("end_fraction", fraction)):
        if not isinstance(number, (int, float)) or isinstance(number, bool) or not number > 0:
            raise ValueError(f"hyperparams.learning_rate.{key} must be a number > 0; got {number!r}")
    if fraction > 1:
        raise ValueError(f"hyperparams.learning_rate.end_fraction must be in (0, 1]; got {fraction!r}")
    return LinearSchedule(float(start), float(end), float(fraction))


def build_model(config: TrainConfig, venv: Any) -> Any:
    from gymnasium import spaces

    entry = get_algorithm(config.algo)
    is_dict = isinstance(venv.observation_space, spaces.Dict)
    if entry.recurrent:
        policy = "MultiInputLstmPolicy" if is_dict else "MlpLstmPolicy"
    else:
        policy = "MultiInputPolicy" if is_dict else "MlpPolicy"
    hyper = dict(config.hyperparams)
    hyper["policy_kwargs"] = _policy_kwargs(hyper.get("policy_kwargs", {}))
    if "learning_rate" in hyper:
        hyper["learning_rate"] = _learning_rate(hyper["learning_rate"])
    if is_dict and config.algo in ("ppo", "a2c") and "rollout_buffer_class" not in hyper:
        from navrl.agents.buffers import ReusedDictRolloutBuffer

        hyper["rollout_buffer_class"] = ReusedDictRolloutBuffer  # same samples, ~10 % faster rollouts
    try:
        return entry.cls(policy, venv, seed=config.seed, device="cpu", verbose=0, **hyper)
    except TypeError as err:
        raise ValueError(f"bad hyperparams for {config.algo}: {err}") from None


class _CSVWriter(KVWriter):
    """Appends fixed columns to ``progress.csv`` (SB3's own CSV writer rewrites the whole file)."""

    def __init__(self, path: Path) -> None:
        new = not path.exists() or path.stat().st_size == 0
        self.file = path.open("a", newline="")
        self.writer = csv.writer(self.file)
        if new:
            self.writer.writerow(CSV_COLUMNS)
            self.file.flush()

    def write(self, key_values: dict[str, Any], key_excluded: dict[str, Any], step: int = 0) -> None:
        row = []
        for key in CSV_COLUMNS:
            value = key_values.get(key, "")
            row.append(f"{value:.6g}" if isinstance(value, float) else value)
        self.writer.writerow(row)
        self.file.flush()

    def close(self) -> None:
        self.file.close()


def _truncate_progress(path: Path, steps: int) -> None:
    """Drop rows logged after the checkpoint a run resumes from (they belong to lost steps)."""
    if not path.exists():
        return
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return
    keep = [rows[0]] + [r for r in rows[1:] if r and r[0] and float(r[0]) <= steps]
    atomic_write_text(path, "".join(",".join(r) + "\n" for r in keep))


def _meta(config: TrainConfig, venv: Any, steps: int, name: str, *, selected_on: str = "") -> dict[str, Any]:
    """The agent file's record; ``selected_on``: the set the model was kept for its score on. Other
    agent files of a run (the final model, checkpoints) record ``""``: they were not chosen by a score."""
    return {
        "name": name,
        "env_id": config.env_id,
        "sensing": config.sensing,
        "algo": config.algo,
        "observation_space": str(venv.observation_space),
        "env": config.env,
        "env_config": env_config_of(venv),
        "timesteps": steps,
        "git_commit": git_commit(),
        "selected_on": selected_on,
    }


class Evaluator(Protocol):
    """A run's periodic and final evaluation, handed to :func:`train`: the trainer knows no test sets
    (``agents`` sits below ``eval``). ``navrl train`` passes :func:`navrl.eval.training.training_evaluator`'s,
    which resolves ``eval_test_set`` and refuses a test set unless ``select_on_test``, before any training."""

    @property
    def set_name(self) -> str:
        """The set the kept model (``best_model.zip``) is selected on, recorded as its ``selected_on``."""
        ...

    def __call__(self, model: Any, meta: dict[str, Any]) -> float:
        """The success rate of ``model`` (``meta``: its agent-file record) on the selection set."""
        ...


def train(
    config: TrainConfig,
    out: str | Path,
    *,
    resume: bool = False,
    progress: bool = True,
    evaluator: Evaluator | None = None,
) -> Path:
    """Train (or resume) the run in folder ``out``; returns the path of the final agent file.

    ``evaluator`` runs the periodic and final evaluations (``best_model.zip`` is the best of them);
    a config with an ``eval_test_set`` needs one (see :class:`Evaluator`), one without takes none.
    """
    import torch
    from stable_baselines3.common.logger import Logger, TensorBoardOutputFormat

    out = Path(out)
    ckpt = out / "checkpoints" / "last.zip"
    if config.eval_test_set and evaluator is None:
        raise ValueError(
            f"TrainConfig.eval_test_set={config.eval_test_set!r} needs an evaluator: train(config, out, "
            "evaluator=navrl.eval.training.training_evaluator(config)), as navrl train passes; or set eval_test_set=''"
        )
    if not config.eval_test_set and evaluator is not None:
        raise ValueError("an evaluator was given but TrainConfig.eval_test_set is '' (no evaluation): set one of them")
    torch.set_num_threads(config.torch_threads)
    if resume:
        if not ckpt.exists():
            raise ValueError(f"cannot resume: {ckpt} does not exist")
        steps_done = int(json.loads((out / "checkpoints" / "last.json").read_text())["steps"])
        venv = make_env(config, config.seed + steps_done)
        from navrl.agents.agent_file import load_model

        model, _ = load_model(ckpt, env=venv)
        replay = out / "checkpoints" / "last_replay_buffer.pkl"
        if get_algorithm(config.algo).off_policy and replay.exists():
            model.load_replay_buffer(str(replay))
        _truncate_progress(out / "progress.csv", steps_done)
    else:
        if ckpt.exists():
            raise ValueError(f"{out} already holds a run; resume it (--resume) or choose another --out")
        out.mkdir(parents=True, exist_ok=True)
        venv = make_env(config, config.seed)
        model = build_model(config, venv)
        steps_done = 0
    record = {"config": asdict(config), "navrl_version": navrl.__version__, "git_commit": git_commit()}
    atomic_write_text(out / "config.yaml", yaml.safe_dump(record, sort_keys=False))
    model.set_logger(Logger(str(out), [_CSVWriter(out / "progress.csv"), TensorBoardOutputFormat(str(out / "tb"))]))
    callback = _RunCallback(config, out, venv, evaluator, progress=progress)
    remaining = config.timesteps - model.num_timesteps
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=callback.sb3, reset_num_timesteps=False, progress_bar=False)
    callback.finish(model)
    return out / "final_model.zip"


def _best_so_far(out: Path) -> float:
    """The selection score of the run's ``best_model.zip`` (-inf when there is none yet).

    Agent files before ``selection_success`` was recorded: the best ``eval/success_rate`` of
    ``progress.csv``, which is what kept them.
    """
    best = out / "best_model.zip"
    if not best.exists():
        return -math.inf
    recorded = read_meta(best).get("selection_success")
    if recorded is not None:
        return float(recorded)
    with (out / "progress.csv").open() as f:
        scores = [float(row["eval/success_rate"]) for row in csv.DictReader(f) if row.get("eval/success_rate")]
    return max(scores, default=-math.inf)


class _RunCallback:
    """Progress bar, checkpoints, periodic evaluation with the best model kept, extra log keys."""

    def __init__(
        self, config: TrainConfig, out: Path, venv: Any, evaluator: Evaluator | None, *, progress: bool
    ) -> None:
        from stable_baselines3.common.callbacks import BaseCallback

        parent = self

        class _Callback(BaseCallback):
            def _on_training_start(self) -> None:
                parent.start(self.model)

            def _on_step(self) -> bool:
                parent.step(self.model)
                return not parent.out_of_time()

            def _on_rollout_end(self) -> None:
                parent.rollout_end(self.model)

            def _on_training_end(self) -> None:
                parent.stop()

        self.sb3 = _Callback()
        self.config, self.out, self.venv, self.evaluator = config, out, venv, evaluator
        self.show_progress = progress
        self.best = -math.inf
        self.t0 = time.perf_counter()
        self.start_steps = 0
        self.next_checkpoint = 0
        self.next_eval = 0
        self.bar: Any = None
        self.task: Any = None

    def start(self, model: Any) -> None:
        every = self.config.checkpoint_every
        self.start_steps = model.num_timesteps
        self.best = _best_so_far(self.out) if model.num_timesteps else -math.inf  # a resumed run keeps its best
        self.next_checkpoint = (model.num_timesteps // every + 1) * every
        if self.config.eval_every:
            self.next_eval = (model.num_timesteps // self.config.eval_every + 1) * self.config.eval_every
        if self.show_progress:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[rate]} steps/s  success {task.fields[success]}"),
                TimeRemainingColumn(),
            )
            self.bar.start()
            self.task = self.bar.add_task(
                f"{self.config.algo} {self.config.sensing}",
                total=self.config.timesteps,
                completed=model.num_timesteps,
                rate="-",
                success="-",
            )

    def step(self, model: Any) -> None:
        if model.num_timesteps >= self.next_checkpoint:
            self.checkpoint(model)
            self.next_checkpoint += self.config.checkpoint_every
        if self.config.eval_every and self.evaluator is not None and model.num_timesteps >= self.next_eval:
            self.evaluate(model)
            self.next_eval += self.config.eval_every

    def out_of_time(self) -> bool:
        budget = self.config.max_minutes
        return bool(budget) and time.perf_counter() - self.t0 > 60.0 * budget

    def rollout_end(self, model: Any) -> None:
        elapsed = time.perf_counter() - self.t0
        rate = (model.num_timesteps - self.start_steps) / max(elapsed, 1e-9)
        success = float(np.mean(model.ep_success_buffer)) if len(model.ep_success_buffer) else float("nan")
        model.logger.record("rollout/success_rate", success)
        model.logger.record("time/elapsed_s", elapsed)
        stage = getattr(getattr(self.venv, "batched", None), "curriculum_stage", None)
        if stage is not None:  # navrl/Moose-v0's curriculum stage (issue 6), to TensorBoard
            model.logger.record("rollout/curriculum_stage", stage)
        if self.bar is not None:
            self.bar.update(self.task, completed=model.num_timesteps, rate=f"{rate:,.0f}", success=f"{success:.2f}")

    def stop(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None

    def checkpoint(self, model: Any) -> None:
        folder = self.out / "checkpoints"
        save_agent(
            model,
            folder / "last.zip",
            _meta(self.config, self.venv, model.num_timesteps, f"{self.config.algo}-{self.config.sensing}-checkpoint"),
        )
        if get_algorithm(self.config.algo).off_policy:
            tmp = folder / ".last_replay_buffer.tmp.pkl"
            model.save_replay_buffer(str(tmp))
            os.replace(tmp, folder / "last_replay_buffer.pkl")
        atomic_write_json(folder / "last.json", {"steps": int(model.num_timesteps)})

    def evaluate(self, model: Any) -> float:
        assert self.evaluator is not None
        c = self.config
        success = float(self.evaluator(model, _meta(c, self.venv, model.num_timesteps, f"{c.algo}-{c.sensing}")))
        model.logger.record("eval/success_rate", success)
        if success > self.best:
            self.best = success
            name = f"{c.algo}-{c.sensing}-best"
            meta = _meta(c, self.venv, model.num_timesteps, name, selected_on=self.evaluator.set_name)
            save_agent(model, self.out / "best_model.zip", {**meta, "selection_success": success})
        return success

    def finish(self, model: Any) -> None:
        self.stop()
        self.checkpoint(model)
        if self.evaluator is not None:
            self.evaluate(model)
            model.logger.record("time/total_timesteps", model.num_timesteps)
            model.logger.dump(model.num_timesteps)
        name = f"{self.config.algo}-{self.config.sensing}"
        save_agent(model, self.out / "final_model.zip", _meta(self.config, self.venv, model.num_timesteps, name))


__all__ = ["META_NAME", "Evaluator", "TrainConfig", "parse_overrides", "resolve_config", "train"]
