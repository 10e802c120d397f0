"""Saved agents: an SB3 model zip with navrl's metadata inside, and the policy that runs it.

A navrl agent file is the zip ``model.save`` writes plus one member, ``navrl.json``: the env id,
sensing, observation space, algorithm, timesteps and the navrl version it was trained with.
It is written atomically (temporary file, then rename). :class:`AgentPolicy` loads one by path
and acts like every planner (``act(obs, info) -> actions``), so ``navrl eval --policy
agent:PATH`` measures a trained agent exactly as it measures a baseline. A corrupt file, a file
that is not a navrl agent, or one trained for another env or observation space gets a clear
``ValueError``.

Shipped agents live in ``navrl/agents/shipped/NAME.zip`` and load by name: ``agent:ppo-local-ahead``
(see :func:`shipped_agents`; a path is taken as a path, anything else as a shipped name).

The env an agent was trained in
-------------------------------
``meta["env"]`` holds the env options training was given and ``meta["env_config"]`` the full
resolved env config (every field of the env's config dataclass); files written before
``env_config`` was recorded get it rebuilt from ``env_id``, ``sensing`` and ``env``
(:func:`trained_env_config`). :meth:`AgentPolicy.check_env` compares it with the env an
evaluation runs, field by field, and

- ignores what a test set fixes (the fields of its env options), what only shapes training
  (:data:`TRAINING_ONLY`: the world pool, the curriculum) and how training drew its starts and
  goals (:data:`CASE_SAMPLING`: a test set's cases fix them);
- warns where only rewards differ (:func:`reward_only`: returns change, outcomes do not) and
  where the worlds differ (:data:`WORLD_FIELDS`: the test set's terrain or maps are not the
  ones trained on, which is what a test set may do);
- warns, too, on the fields a caller names in ``transfer``: a deliberate change of the env the agent
  runs in (sim-to-sim transfer, e.g. ``navrl eval --env-option dynamics=quadrotor --transfer
  dynamics`` flies a kinematically trained explorer through the quadrotor controller);
- refuses (``ValueError`` naming each field, the trained and the evaluated value) on anything
  else (sensing, vehicle, lidar, tip-over limit, goal tolerance, ...) and on another
  ``scenario`` than the one trained in (seed 002's scenarios, given by name).
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
import warnings
import zipfile
import zlib
from collections.abc import Iterable
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import navrl
from navrl.agents.algorithms import get_algorithm

META_NAME = "navrl.json"
SHIPPED_DIR = Path(__file__).parent / "shipped"
NOT_SAVED = ("_last_obs", "_last_original_obs", "_last_episode_starts")
"""Model attributes left out of agent files: the last batch of observations (1 MB for 256 robots
with a 32 x 32 patch) only resumes a rollout, and a resumed run starts from a fresh env anyway."""


TRAINING_ONLY = ("pool", "curriculum")
"""Env config fields that shape training only: which worlds it drew (a test set fixes its own) and
the curriculum (an evaluation runs the full task)."""
CASE_SAMPLING = ("goal_distance_m", "start_max_tilt_deg", "centre_padding_m")
"""Env config fields that only shape how episodes draw starts and goals (a test set's cases fix them)."""
WORLD_FIELDS = ("terrain", "world")
"""Env config sections that generate the worlds: a test set may run other worlds than training's."""
REWARD_FIELDS = (
    "rings", "ring_spacing_m", "ring_alpha", "progress_scale", "shaping_weight",
    "close_weight", "far_weight", "heading_weight", "close_std_m", "far_std_m",
)  # fmt: skip
"""Reward-only env config fields whose names do not end in ``_reward`` or ``_penalty``."""


def reward_only(key: str) -> bool:
    """Whether the env config field ``key`` (dotted) changes only rewards, not what the robot sees or does."""
    leaf = key.rpartition(".")[2]
    return leaf.endswith(("_reward", "_penalty")) or leaf in REWARD_FIELDS


def flatten(tree: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}`` (lists and tuples are leaves)."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def env_config_of(env: Any) -> dict[str, Any]:
    """The full config of an env (a batched env, or a face of one with ``batched``) as JSON data."""
    batched = getattr(env, "batched", env)
    config = getattr(batched, "config", None)
    if config is None or not dataclasses.is_dataclass(config) or isinstance(config, type):
        raise ValueError(f"{type(batched).__name__} has no config dataclass to record")
    return dict(json.loads(json.dumps(dataclasses.asdict(config))))  # tuples -> lists, as read from a file


def trained_env_config(meta: dict[str, Any]) -> dict[str, Any]:
    """The full env config an agent was trained with: recorded, or rebuilt from its options."""
    if "env_config" in meta:
        return dict(meta["env_config"])
    env = navrl.make_vec(meta["env_id"], num_envs=1, sensing=meta["sensing"], **meta.get("env", {}))
    return env_config_of(env)


def shipped_agents() -> dict[str, Path]:
    """Name -> file of every agent shipped with the package."""
    return {p.stem: p for p in sorted(SHIPPED_DIR.glob("*.zip"))}


def resolve_agent(name_or_path: str | Path) -> Path:
    """The file of a shipped agent's name, or the path itself; ``ValueError`` if it is neither."""
    if not str(name_or_path).strip():
        names = ", ".join(shipped_agents()) or "none"
        raise ValueError(f"an agent needs a name or a file (agent:NAME or agent:PATH); shipped: {names}")
    path = Path(name_or_path)
    if path.suffix == ".zip" or path.exists() or len(path.parts) > 1:
        return path
    shipped = shipped_agents()
    if str(name_or_path) not in shipped:
        raise ValueError(
            f"{name_or_path!r} is neither an agent file nor a shipped agent; shipped: {', '.join(shipped) or 'none'}"
        )
    return shipped[str(name_or_path)]


def save_agent(model: Any, path: str | Path, meta: dict[str, Any]) -> Path:
    """Write ``model`` and ``meta`` to ``path`` atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".zip")
    os.close(fd)
    try:
        model.save(tmp, exclude=list(NOT_SAVED))
        with zipfile.ZipFile(tmp, "a") as archive:
            archive.writestr(META_NAME, json.dumps({"navrl_version": navrl.__version__, **meta}, indent=1))
        os.chmod(tmp, 0o644)  # mkstemp makes it private; an agent file is meant to be shared
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def export_agent(
    run: str | Path,
    name: str,
    out_dir: str | Path = SHIPPED_DIR,
    *,
    model: str = "best",
    label: str | None = None,
) -> Path:
    """Copy a run's ``best_model.zip`` (or ``final_model.zip``) to ``out_dir/NAME.zip`` with its training record.

    The record (``meta["training"]``): the run's resolved config, its steps, the wall time it took
    (``time/elapsed_s`` of ``progress.csv``, summed over the resumed parts of the run) and the best
    evaluation success. The optimizer's running moments are not shipped (they are twice the weights'
    size; training from a shipped agent starts them afresh). This is the one
    way agents are shipped into ``navrl/agents/shipped/`` (``navrl export RUN --name NAME``); they
    then load as ``agent:NAME``.

    :param model: ``"best"`` (the model kept on the run's selection set) or ``"final"`` (the
        last one: runs shipped as they ended, e.g. a wall-clock budget without a validation set).
    :param label: the name recorded in the file, which tables print (default ``name``).
    """
    import csv

    import yaml

    run = Path(run)
    if model not in ("best", "final"):
        raise ValueError(f"export model must be 'best' or 'final'; got {model!r}")
    source = run / f"{model}_model.zip"
    if not source.is_file():
        hint = " (was it trained with an evaluation set? --model final exports the last model)"
        raise ValueError(f"{run} has no {source.name}{hint if model == 'best' else ''}")
    if not (run / "config.yaml").is_file():
        raise ValueError(f"{run} is not a navrl train run folder (it has no config.yaml)")
    if not name or not all(c.isalnum() or c in "-_" for c in name):
        raise ValueError(f"agent name must be letters, digits, '-' or '_'; got {name!r}")
    config = yaml.safe_load((run / "config.yaml").read_text())
    with (run / "progress.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    evals = [float(r["eval/success_rate"]) for r in rows if r.get("eval/success_rate")]
    rows = [r for r in rows if r.get("time/elapsed_s")]
    agent, meta = load_model(source)
    optimizer = getattr(getattr(agent, "policy", None), "optimizer", None)
    if optimizer is not None:  # Adam's running moments: twice the weights' size, and a shipped agent is for running
        optimizer.state.clear()
    meta = {**meta, "name": label or name}
    meta["training"] = {
        "config": config["config"],
        "git_commit": config.get("git_commit", "unknown"),
        "best_eval_success": max(evals) if evals else None,
        "steps": meta["timesteps"],
        "wall_s": wall_seconds([float(r["time/elapsed_s"]) for r in rows]) if rows else None,
        "model": model,
        "parts": config.get("parts") or [],
    }
    return save_agent(agent, Path(out_dir) / f"{name}.zip", meta)


def wall_seconds(elapsed: list[float]) -> float:
    """The wall time of a run from its ``time/elapsed_s`` column, which restarts at each resume:
    the sum of each part's last value (a part ends where the column falls)."""
    ends = [a for a, b in pairwise(elapsed) if b < a]
    return float(sum(ends) + elapsed[-1])


def read_meta(path: str | Path) -> dict[str, Any]:
    """The navrl metadata of an agent file; ``ValueError`` (one line naming the file) if it is not a
    readable navrl agent."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"agent file {path} does not exist" + (" (it is a folder)" if path.is_dir() else ""))
    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
            if infos and min(info.header_offset for info in infos) > 0:  # the directory of a zip stored inside
                raise ValueError(f"agent file {path} is truncated or damaged (its end is not its own zip directory)")
            if META_NAME not in archive.namelist():
                raise ValueError(f"{path} is a zip file but not a navrl agent (it has no {META_NAME})")
            meta = json.loads(archive.read(META_NAME))
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"agent file {path}: its {META_NAME} is not JSON ({_one_line(err)})") from None
    except ValueError:
        raise
    except (zipfile.BadZipFile, OSError, EOFError, RuntimeError, NotImplementedError, zlib.error) as err:
        raise ValueError(f"agent file {path} is corrupt or not an agent: {_one_line(err)}") from None
    if not isinstance(meta, dict):
        raise ValueError(f"agent file {path}: its {META_NAME} holds {_one_line(meta)}, not a JSON object")
    for key in ("env_id", "sensing", "algo", "observation_space"):
        if key not in meta:
            raise ValueError(f"agent file {path} lacks '{key}' in its {META_NAME}")
        if not isinstance(meta[key], str):
            raise ValueError(f"agent file {path}: '{key}' in its {META_NAME} is {_one_line(meta[key])}, not a string")
    return dict(meta)


def _one_line(what: Any, limit: int = 160) -> str:
    """An exception's message (or a value's repr) on one line, cut to ``limit`` characters."""
    text = " ".join((str(what) if isinstance(what, BaseException) else repr(what)).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _bad_pth(path: Path) -> bool:
    """Whether some ``.pth`` member of the agent file is no readable torch file (whatever error torch gives)."""
    import io

    import torch

    try:
        with zipfile.ZipFile(path) as archive:
            for name in (n for n in archive.namelist() if n.endswith(".pth")):
                torch.load(io.BytesIO(archive.read(name)), map_location="cpu", weights_only=True)
    except Exception:  # any failure to read a member is the answer
        return True
    return False


def _load_error(path: Path, cls_name: str, err: Exception) -> ValueError:
    """What went wrong when SB3 loaded an agent file, in one line."""
    text = str(err)
    if "state_dict" in text:
        what = "its weights (policy.pth) do not fit its model: another agent's?"
    elif "weights_only" in text.lower() or "pickle" in text.lower() or "torch" in text.lower() or _bad_pth(path):
        what = "its weights (policy.pth or another .pth member) are not a readable torch file"
    else:
        what = _one_line(err)
    return ValueError(f"agent file {path} could not be loaded by {cls_name}: {what}")


def load_model(path: str | Path, env: Any = None) -> tuple[Any, dict[str, Any]]:
    """(model, metadata) of an agent file or checkpoint."""
    meta = read_meta(path)
    try:
        cls = get_algorithm(meta["algo"]).cls
    except ValueError as err:
        raise ValueError(f"agent file {path}: 'algo' in its {META_NAME}: {err}") from None
    try:
        model = cls.load(str(path), env=env, device="cpu")
    except Exception as err:  # SB3 raises many kinds on a damaged archive
        raise _load_error(Path(path), cls.__name__, err) from None
    return model, meta


class AgentPolicy:
    """A trained agent behind the planner interface. Knows exactly its observation (its sensing)."""

    privileged = False

    def __init__(self, path: str | Path, *, deterministic: bool = True) -> None:
        self.path = resolve_agent(path)
        model, meta = load_model(self.path)
        self._init(model, meta, deterministic)

    @classmethod
    def from_model(cls, model: Any, meta: dict[str, Any], *, deterministic: bool = True) -> AgentPolicy:
        """A policy for a model in memory (a run's periodic evaluation); ``meta`` as in an agent file."""
        self = cls.__new__(cls)
        self.path = Path(meta.get("name", "model"))
        self._init(model, meta, deterministic)
        return self

    def _init(self, model: Any, meta: dict[str, Any], deterministic: bool) -> None:
        self.model, self.meta = model, meta
        self.sensing: str = self.meta["sensing"]
        self.name = self.meta.get("name") or f"{self.meta['algo']}:{self.path.stem}"
        self.deterministic = deterministic
        self._recurrent = get_algorithm(self.meta["algo"]).recurrent
        self._state: Any = None

    @property
    def env_options(self) -> dict[str, Any]:
        """The env options the agent was trained with (``sensing`` aside)."""
        return dict(self.meta.get("env") or {})

    def check_env(
        self,
        env_id: str,
        observation_space: Any,
        env_config: dict[str, Any] | None = None,
        *,
        fixed: Iterable[str] = (),
        options: dict[str, Any] | None = None,
        transfer: Iterable[str] = (),
    ) -> None:
        """``ValueError`` unless the agent was trained for this env, env config and observation space.

        ``env_config``: the full config of the evaluated env (:func:`env_config_of`); fields in
        ``fixed`` (dotted, with what lies below them: a test set's options) may differ;
        ``options``: the env options of the run (its ``scenario`` must be the agent's); fields in
        ``transfer`` (dotted) are changed on purpose and only warned about. See the module
        docstring for what is ignored, warned about and refused.
        """
        if env_id != self.meta["env_id"]:
            raise ValueError(f"agent {self.path} was trained for {self.meta['env_id']}, not for {env_id}")
        trained, running = self.env_options.get("scenario"), (options or {}).get("scenario")
        if trained is not None and running is not None and trained != running:
            raise ValueError(f"agent {self.name} ({self.path}) was trained in scenario {trained!r}, not in {running!r}")
        if env_config is not None:
            self._check_env_config(env_config, (*fixed, *TRAINING_ONLY, *CASE_SAMPLING), tuple(transfer))
        if str(observation_space) != self.meta["observation_space"]:
            raise ValueError(
                f"agent {self.path} was trained on observations {self.meta['observation_space']}, "
                f"not on {observation_space} (sensing {self.meta['sensing']!r})"
            )

    def _check_env_config(
        self, env_config: dict[str, Any], ignored: tuple[str, ...], transfer: tuple[str, ...] = ()
    ) -> None:
        trained = flatten(trained_env_config(self.meta))
        running = flatten(json.loads(json.dumps(env_config)))
        added = [k for k in running if k not in trained]
        if added:  # fields the env gained after the agent was saved: what its own options give today
            today = flatten(trained_env_config({k: v for k, v in self.meta.items() if k != "env_config"}))
            trained.update({k: today[k] for k in added if k in today})

        def under(key: str, heads: Iterable[str]) -> bool:
            return any(key == h or key.startswith(f"{h}.") for h in heads)

        differ = sorted(
            k for k in set(trained) | set(running)
            if trained.get(k, "<absent>") != running.get(k, "<absent>") and not under(k, ignored)
        )  # fmt: skip
        if not differ:
            return

        def listing(keys: list[str]) -> str:
            return "; ".join(
                f"{k}: trained {trained.get(k, '<absent>')!r}, evaluated {running.get(k, '<absent>')!r}" for k in keys
            )

        warned = (*WORLD_FIELDS, *transfer)
        refused = [k for k in differ if not reward_only(k) and not under(k, warned)]
        if refused:
            raise ValueError(
                f"agent {self.name} ({self.path}) was trained in another env than this evaluation runs: "
                f"{listing(refused)} (its training env options: {json.dumps(self.env_options)}; "
                "run it with those, e.g. navrl eval --scenario / --env-option)"
            )
        worlds = [k for k in differ if under(k, WORLD_FIELDS)]
        moved = [k for k in differ if under(k, transfer) and not under(k, WORLD_FIELDS)]
        rewards = [k for k in differ if reward_only(k) and not under(k, transfer)]
        notes = {
            "on other worlds than it was trained on": worlds,
            "in a deliberately changed env (transfer)": moved,
            "with other rewards than it was trained with (returns differ, outcomes do not)": rewards,
        }
        for what, keys in notes.items():
            if keys:
                warnings.warn(f"agent {self.name} is evaluated {what}: {listing(keys)}", UserWarning, stacklevel=4)

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        if self._recurrent:
            n = len(next(iter(obs.values()))) if isinstance(obs, dict) else len(obs)  # rows of any entry
            starts = np.asarray(info["new_episode"]) if info and "new_episode" in info else np.zeros(n, bool)
            actions, self._state = self.model.predict(
                obs, state=self._state, episode_start=starts, deterministic=self.deterministic
            )
        else:
            actions, _ = self.model.predict(obs, deterministic=self.deterministic)
        return np.asarray(actions)
