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
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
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


def shipped_agents() -> dict[str, Path]:
    """Name -> file of every agent shipped with the package."""
    return {p.stem: p for p in sorted(SHIPPED_DIR.glob("*.zip"))}


def resolve_agent(name_or_path: str | Path) -> Path:
    """The file of a shipped agent's name, or the path itself; ``ValueError`` if it is neither."""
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
    (last ``time/elapsed_s`` of ``progress.csv``) and the best evaluation success. This is the one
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
    meta = {**meta, "name": label or name}
    meta["training"] = {
        "config": config["config"],
        "git_commit": config.get("git_commit", "unknown"),
        "best_eval_success": max(evals) if evals else None,
        "steps": meta["timesteps"],
        "wall_s": float(rows[-1]["time/elapsed_s"]) if rows else None,
        "model": model,
    }
    return save_agent(agent, Path(out_dir) / f"{name}.zip", meta)


def read_meta(path: str | Path) -> dict[str, Any]:
    """The navrl metadata of an agent file; ``ValueError`` if it is not a readable navrl agent."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"agent file {path} does not exist")
    try:
        with zipfile.ZipFile(path) as archive:
            if META_NAME not in archive.namelist():
                raise ValueError(f"{path} is a zip file but not a navrl agent (it has no {META_NAME})")
            meta = json.loads(archive.read(META_NAME))
    except (zipfile.BadZipFile, OSError, json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"agent file {path} is corrupt or not an agent: {err}") from None
    for key in ("env_id", "sensing", "algo", "observation_space"):
        if key not in meta:
            raise ValueError(f"agent file {path} lacks '{key}' in its {META_NAME}")
    return dict(meta)


def load_model(path: str | Path, env: Any = None) -> tuple[Any, dict[str, Any]]:
    """(model, metadata) of an agent file or checkpoint."""
    meta = read_meta(path)
    cls = get_algorithm(meta["algo"]).cls
    try:
        model = cls.load(str(path), env=env, device="cpu")
    except Exception as err:  # SB3 raises many kinds on a damaged archive
        raise ValueError(f"agent file {path} could not be loaded by {cls.__name__}: {err}") from None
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

    def check_env(self, env_id: str, observation_space: Any) -> None:
        """``ValueError`` unless the agent was trained for this env and observation space."""
        if env_id != self.meta["env_id"]:
            raise ValueError(f"agent {self.path} was trained for {self.meta['env_id']}, not for {env_id}")
        if str(observation_space) != self.meta["observation_space"]:
            raise ValueError(
                f"agent {self.path} was trained on observations {self.meta['observation_space']}, "
                f"not on {observation_space} (sensing {self.meta['sensing']!r})"
            )

    def act(self, obs: Any, info: Any = None) -> NDArray[np.int64]:
        if self._recurrent:
            n = len(obs["state"]) if isinstance(obs, dict) else len(obs)
            starts = np.asarray(info["new_episode"]) if info and "new_episode" in info else np.zeros(n, bool)
            actions, self._state = self.model.predict(
                obs, state=self._state, episode_start=starts, deterministic=self.deterministic
            )
        else:
            actions, _ = self.model.predict(obs, deterministic=self.deterministic)
        return np.asarray(actions)
