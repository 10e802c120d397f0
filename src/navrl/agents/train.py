"""``navrl train``: SB3 / sb3-contrib algorithms on the batched env, with checkpoints and resume.

One run folder holds everything about a run:

- ``config.yaml``: the resolved config (preset + overrides), the navrl version and git commit, and
  the run's ``parts`` (one per ``navrl train`` on the folder: a resume that extends the run is a part);
- ``progress.csv``: one row per rollout (fixed columns, appended, steps strictly increasing; see
  :data:`CSV_COLUMNS`);
- ``tb/``: TensorBoard logs (episode return and length, success rate, losses, evaluation);
- ``checkpoints/step-<STEPS>/`` every ``checkpoint_every`` steps: the model (+ the replay buffer for
  off-policy algorithms) and a manifest, one atomic unit (:mod:`navrl.agents.run_folder`);
- ``best_model.zip`` (best success on the evaluation test set) and ``final_model.zip``: agent
  files (:mod:`navrl.agents.agent_file`) that ``navrl eval --policy agent:PATH`` runs.

``resume`` continues from the last checkpoint without resetting the timestep counter (seed 003,
"training protocol"), with the replay buffer where there is one; at most the steps since that
checkpoint are lost, and the log rows of those steps are dropped. The environment restarts from a
seed derived from the checkpoint step. A run stopped before its first checkpoint starts again from
step 0 (``resume`` or not); a fresh start in a folder holding a checkpointed run is refused.

Presets, the run and the run callback are one pipeline (the one way to train, issue 14); the
run folder's files live in :mod:`navrl.agents.run_folder`, the algorithm options in
:mod:`navrl.agents.hyperparams`, the algorithms and buffers elsewhere.
"""

from __future__ import annotations

import copy
import math
import subprocess
import time
import warnings
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import yaml

import navrl
from navrl.agents.agent_file import META_NAME, env_config_of, read_meta, save_agent
from navrl.agents.algorithms import get_algorithm
from navrl.agents.hyperparams import _learning_rate, _policy_kwargs, check_hyperparams, parse_overrides
from navrl.agents.run_folder import (
    CHECKPOINTS,
    MODEL,
    REPLAY,
    Checkpoint,
    ProgressWriter,
    clean_run,
    latest_checkpoint,
    once_in_tensorboard,
    read_progress,
    remove_stale,
    run_lock,
    tensorboard_writer,
    truncate_progress,
    write_checkpoint,
)
from navrl.core.io import atomic_write_text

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
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"TrainConfig.{name} must be an integer >= 1; got {value!r}")
        if not isinstance(self.seed, int) or isinstance(self.seed, bool):
            raise ValueError(f"TrainConfig.seed must be an integer; got {self.seed!r}")
        if not isinstance(self.eval_every, int) or isinstance(self.eval_every, bool) or self.eval_every < 0:
            raise ValueError(f"TrainConfig.eval_every must be an integer >= 0; got {self.eval_every!r}")
        if self.eval_test_set is None:  # `--set eval_test_set=` (YAML reads an empty value as null)
            object.__setattr__(self, "eval_test_set", "")
        if not isinstance(self.eval_test_set, str):
            raise ValueError(f"TrainConfig.eval_test_set must be a set name, a file or ''; got {self.eval_test_set!r}")
        if not isinstance(self.select_on_test, bool):
            raise ValueError(f"TrainConfig.select_on_test must be true or false; got {self.select_on_test!r}")
        if not isinstance(self.max_minutes, int | float) or not math.isfinite(self.max_minutes) or self.max_minutes < 0:
            raise ValueError(f"TrainConfig.max_minutes must be a number >= 0 (0: no budget); got {self.max_minutes!r}")
        for name in ("env", "hyperparams"):
            value = getattr(self, name)
            if not isinstance(value, dict):
                raise ValueError(f"TrainConfig.{name} must be a mapping (--set {name}.KEY=VALUE); got {value!r}")
        check_hyperparams(self.algo, self.hyperparams)


def _merge(base: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for key, value in new.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def resolve_config(env_id: str, algo: str, sensing: str, overrides: dict[str, Any] | None = None) -> TrainConfig:
    """The env's preset for ``algo``, its entry for ``sensing``, its entry for the run's ``env.dynamics``
    (a preset's ``dynamics:`` mapping, e.g. ``slip``: seed 000's physics experiment), then ``overrides``."""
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
    per_dynamics = preset.pop("dynamics", {}) or {}
    resolved = _merge(preset, per_sensing.get(sensing, {}))
    dynamics = _merge(resolved, overrides or {}).get("env", {})
    dynamics = dynamics.get("dynamics") if isinstance(dynamics, dict) else None
    if isinstance(dynamics, str) and dynamics in per_dynamics:
        resolved = _merge(resolved, per_dynamics[dynamics])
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


def make_env(config: TrainConfig, seed: int) -> Any:
    venv = navrl.make_sb3_vec(config.env_id, num_envs=config.num_envs, sensing=config.sensing, **config.env)
    venv.seed(seed)
    return venv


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
    teacher: Any = None,
) -> Path:
    """Train (or resume) the run in folder ``out``; returns the path of the final agent file.

    ``evaluator`` runs the periodic and final evaluations (``best_model.zip`` is the best of them);
    a config with an ``eval_test_set`` needs one (see :class:`Evaluator`), one without takes none.
    ``teacher``: the policy an imitation algorithm (``dagger``) learns from, resolved by the caller
    from ``hyperparams.teacher`` (``navrl train`` does, with :func:`navrl.policies.make_policy`).
    """
    import torch
    from stable_baselines3.common.logger import Logger

    out = Path(out)
    if config.eval_test_set and evaluator is None:
        raise ValueError(
            f"TrainConfig.eval_test_set={config.eval_test_set!r} needs an evaluator: train(config, out, "
            "evaluator=navrl.eval.training.training_evaluator(config)), as navrl train passes; or set eval_test_set=''"
        )
    if not config.eval_test_set and evaluator is not None:
        raise ValueError("an evaluator was given but TrainConfig.eval_test_set is '' (no evaluation): set one of them")
    if resume and not (out / "config.yaml").is_file():
        raise ValueError(f"cannot resume: {out / 'config.yaml'} does not exist (no run in {out})")
    if out.exists() and not out.is_dir():
        raise ValueError(f"run folder {out} is a file, not a folder")
    torch.set_num_threads(config.torch_threads)
    with run_lock(out):
        remove_stale(out)
        model, venv = _start(config, out, resume=resume)
        if hasattr(model, "set_teacher"):
            if teacher is None:
                raise ValueError(f"algorithm {config.algo!r} imitates a teacher: train(..., teacher=policy) needs one")
            model.set_teacher(teacher)
        saved = out / "config.yaml"  # a resume that found no checkpoint starts afresh: its parts too
        previous = yaml.safe_load(saved.read_text()) if model.num_timesteps and saved.is_file() else None
        record = {
            "config": asdict(config),
            "navrl_version": navrl.__version__,
            "git_commit": git_commit(),
            "parts": _parts(previous, config, model.num_timesteps),
        }
        atomic_write_text(out / "config.yaml", yaml.safe_dump(record, sort_keys=False))
        tensorboard = tensorboard_writer(out / "tb", model.num_timesteps)  # resumed: what came after purged
        writers = [ProgressWriter(out / "progress.csv", CSV_COLUMNS), tensorboard]
        model.set_logger(Logger(str(out), writers))
        callback = _RunCallback(config, out, venv, evaluator, progress=progress)
        callback.best = _best_so_far(out) if model.num_timesteps else -math.inf  # a resumed run keeps its best
        remaining = config.timesteps - model.num_timesteps
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=callback.sb3, reset_num_timesteps=False, progress_bar=False)
        callback.finish(model)
        model.logger.close()
    return out / "final_model.zip"


def _parts(previous: dict[str, Any] | None, config: TrainConfig, from_steps: int) -> list[dict[str, Any]]:
    """The ``parts`` a run folder's ``config.yaml`` records: one per ``navrl train`` on it (``from_steps``
    it started at, the ``timesteps`` and ``max_minutes`` it ran to; :mod:`navrl.agents.commands` turns
    them into the commands that regenerate the run). ``previous``: the folder's record before this
    part (``None``: a new run). A folder from before parts were recorded gets a first entry with
    ``timesteps`` ``None``: that part's budget is unknown."""
    parts = list((previous or {}).get("parts") or [])
    if previous is not None and not parts and from_steps > 0:
        parts.append({"from_steps": 0, "timesteps": None, "max_minutes": None})
    parts.append({"from_steps": int(from_steps), "timesteps": config.timesteps, "max_minutes": config.max_minutes})
    return parts


def _start(config: TrainConfig, out: Path, *, resume: bool) -> tuple[Any, Any]:
    """(model, env) of a run: from its newest checkpoint (``resume``), else new. A run folder killed
    before its first checkpoint starts again from step 0, its logs removed; a fresh start in a
    folder holding a checkpointed or finished run is refused."""
    checkpoint = latest_checkpoint(out)
    if not resume and (checkpoint is not None or (out / "final_model.zip").exists()):
        held = f"checkpoint at {checkpoint.steps} steps" if checkpoint is not None else "final_model.zip"
        raise ValueError(f"{out} already holds a run ({held}); resume it (--resume) or choose another --out")
    if checkpoint is not None:
        return _resume(config, out, checkpoint)
    removed = clean_run(out)
    if removed:
        warnings.warn(
            f"{out} held a run stopped before its first checkpoint: removed its {', '.join(removed)}; "
            "training starts again from step 0",
            UserWarning,
            stacklevel=3,
        )
    out.mkdir(parents=True, exist_ok=True)
    venv = make_env(config, config.seed)
    return build_model(config, venv), venv


def _resume(config: TrainConfig, out: Path, checkpoint: Checkpoint) -> tuple[Any, Any]:
    from navrl.agents.agent_file import load_model

    venv = make_env(config, config.seed + checkpoint.steps)
    model, _ = load_model(checkpoint.model, env=venv)
    if model.num_timesteps != checkpoint.steps:
        raise ValueError(
            f"checkpoint {checkpoint.model} holds a model at {model.num_timesteps} steps, not {checkpoint.steps}"
        )
    if get_algorithm(config.algo).off_policy:
        if checkpoint.replay is not None:
            model.load_replay_buffer(str(checkpoint.replay))
        else:
            warnings.warn(
                f"checkpoint {checkpoint.path} has no replay buffer: it fills again", UserWarning, stacklevel=3
            )
    truncate_progress(out / "progress.csv", checkpoint.steps)
    return model, venv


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
    rows = read_progress(out / "progress.csv")
    header = rows[0] if rows else []
    name = "eval/success_rate"
    column = header.index(name) if name in header else CSV_COLUMNS.index(name)  # the file's own header first
    scores = []
    for row in rows[1:]:
        try:
            scores.append(float(row[column]))
        except (IndexError, ValueError):
            continue  # no evaluation in that row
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
            if model.num_timesteps < self.config.timesteps:  # at the last step the final evaluation follows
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
        c = self.config
        meta = _meta(c, self.venv, model.num_timesteps, f"{c.algo}-{c.sensing}-checkpoint")
        files = {MODEL: lambda path: save_agent(model, path, meta)}
        if get_algorithm(c.algo).off_policy:
            files[REPLAY] = lambda path: model.save_replay_buffer(str(path))
        best = self.best if math.isfinite(self.best) else None
        write_checkpoint(self.out / CHECKPOINTS, model.num_timesteps, files, {"algo": c.algo, "best": best})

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
        """The last checkpoint and ``final_model.zip`` first, then the final evaluation (which may fail)."""
        self.stop()
        self.checkpoint(model)
        name = f"{self.config.algo}-{self.config.sensing}"
        save_agent(model, self.out / "final_model.zip", _meta(self.config, self.venv, model.num_timesteps, name))
        if self.evaluator is not None:
            self.evaluate(model)
            model.logger.record("time/total_timesteps", model.num_timesteps)
            once_in_tensorboard(model.logger)
            model.logger.dump(model.num_timesteps)


__all__ = ["META_NAME", "Evaluator", "TrainConfig", "parse_overrides", "resolve_config", "train"]
