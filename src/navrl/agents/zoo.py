"""RL Zoo 3 (``rl_zoo3.train``) on navrl's envs: hyperparameter files generated from the presets, and one
registered env id per preset so that RL Zoo's evaluation env gets the training env's options.

Why env ids of their own: RL Zoo copies ``env_kwargs`` to its evaluation env only when they are given on
the command line (``--env-kwargs``); an ``env_kwargs`` entry in the hyperparameter file alone leaves the
evaluation env at the env's default options (for RoughTerrain a Box observation against the trained
Dict one: it crashes at the first evaluation). Here every preset's env options (sensing included) are
the registered *kwargs* of a ``navrl-zoo/...`` id, so both of RL Zoo's envs, made with ``spec.make()``,
get them; the hyperparameter files hold no ``env_kwargs``.

Ids: ``navrl-zoo/<Env>-<preset>-<sensing>-v0``, e.g. ``navrl-zoo/RoughTerrain-ppo-local-ahead-v0``
(the ``ppo`` preset of ``navrl/RoughTerrain-v0`` with its ``local-ahead`` overrides). ``import
navrl.agents.zoo`` registers them (``--gym-packages navrl.agents.zoo``). Train::

    navrl zoo-hyperparams zoo/      # or use the shipped files, navrl/agents/zoo_hyperparams/
    python -m rl_zoo3.train --algo ppo --env navrl-zoo/RoughTerrain-ppo-local-ahead-v0 \\
        --gym-packages navrl.agents.zoo -conf zoo/ppo.yml --num-threads 1 --seed 0

How a preset becomes an RL Zoo entry (:func:`zoo_entry`): RL Zoo steps ``n_envs`` separate
single-robot envs in a ``DummyVecEnv``, not navrl's batched env, so ``n_envs`` is the preset's
``num_envs`` capped at :data:`ZOO_MAX_ENVS` and the update keeps its size in samples: on-policy
``n_steps`` grows by ``num_envs / n_envs``, off-policy ``train_freq`` (in vector steps) likewise, so
the gradient steps per collected transition stay the preset's. Feature extractors become
``policy_kwargs`` strings (RL Zoo evaluates them). navrl's own algorithms (``rainbow``,
``rainbow-lstm``) are not RL Zoo algorithms and have no entries; neither has a learning-rate schedule
RL Zoo cannot write (it has ``lin_X`` only).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

ZOO_NAMESPACE = "navrl-zoo"
ZOO_ALGOS = {"ppo": "ppo", "a2c": "a2c", "dqn": "dqn", "sac": "sac", "recurrent-ppo": "ppo_lstm"}
"""navrl algorithm name -> RL Zoo's ``--algo`` name."""
ZOO_MAX_ENVS = 8
"""RL Zoo's env count at most: each is a separate single-robot env (its own world pool) in a DummyVecEnv."""
ON_POLICY = ("ppo", "a2c", "ppo_lstm")
SHIPPED_DIR = Path(str(resources.files("navrl.agents").joinpath("zoo_hyperparams")))
"""Where the generated files are committed (``navrl zoo-hyperparams`` regenerates them)."""
REGENERATE = "navrl zoo-hyperparams src/navrl/agents/zoo_hyperparams"


@dataclass(frozen=True)
class ZooEntry:
    """One preset x sensing as an RL Zoo experiment."""

    env_id: str
    """The registered ``navrl-zoo/...`` id (its kwargs are ``env_kwargs``)."""
    base_env_id: str
    """The navrl env it is made from (``navrl/RoughTerrain-v0``)."""
    preset: str
    """The preset's key in the env's preset file (``ppo``, ``ppo-paper-toys``)."""
    algo: str
    """RL Zoo's algorithm name (``ppo``, ``ppo_lstm``)."""
    sensing: str
    env_kwargs: dict[str, Any]
    """The env options (sensing and the preset's ``env``), registered with the id."""
    preset_config: dict[str, Any]
    """The preset resolved for this sensing (``num_envs``, ``hyperparams``, ...)."""


def _presets(env_id: str) -> dict[str, Any]:
    from navrl.agents.train import PRESET_FILES

    text = resources.files("navrl.agents").joinpath("presets", PRESET_FILES[env_id]).read_text()
    return dict(yaml.safe_load(text))


def _algo_of(preset: str) -> str | None:
    """The navrl algorithm of a preset key: itself, or the longest algorithm it starts with plus ``-``
    (``ppo-paper-toys`` is a ``ppo`` variant); ``None`` for one RL Zoo does not have."""
    if preset in ZOO_ALGOS:
        return preset
    if preset in ("rainbow", "rainbow-lstm"):
        return None
    prefixes = [a for a in ZOO_ALGOS if preset.startswith(a + "-")]
    return max(prefixes, key=len) if prefixes else None


def zoo_env_id(base_env_id: str, preset: str, sensing: str) -> str:
    """``navrl-zoo/<Env>-<preset>-<sensing>-v0`` (the env's name without namespace and version)."""
    name = base_env_id.partition("/")[2].rsplit("-v", 1)[0]
    return f"{ZOO_NAMESPACE}/{name}-{preset}-{sensing}-v0"


def zoo_entries() -> list[ZooEntry]:
    """Every navrl env x preset with an RL Zoo algorithm x sensing mode the preset's env options allow
    (reads the preset files only: no env is built)."""
    import navrl
    from navrl.agents.train import PRESET_FILES, _merge
    from navrl.envs.registration import sensing_modes

    entries = []
    for base in navrl.ENV_IDS:
        if base not in PRESET_FILES:
            continue
        for preset, body in _presets(base).items():
            algo = _algo_of(preset) if isinstance(body, dict) else None
            if algo is None:
                continue
            body = copy.deepcopy(body)
            per_sensing = body.pop("sensing", {}) or {}
            for sensing in sensing_modes(base):
                resolved = _merge(body, per_sensing.get(sensing, {}))
                options = {**resolved.get("env", {}), "sensing": sensing}
                entries.append(
                    ZooEntry(
                        zoo_env_id(base, preset, sensing), base, preset, ZOO_ALGOS[algo], sensing, options, resolved
                    )
                )
    return entries


def register_zoo_envs() -> None:
    """Register every :func:`zoo_entries` id with its env options as kwargs (idempotent)."""
    import gymnasium as gym

    import navrl  # noqa: F401  (registers the base ids)

    for entry in zoo_entries():
        if entry.env_id in gym.registry:
            continue
        spec = gym.spec(entry.base_env_id)
        gym.register(
            id=entry.env_id,
            entry_point=spec.entry_point,
            vector_entry_point=spec.vector_entry_point,
            max_episode_steps=spec.max_episode_steps,
            kwargs=copy.deepcopy(entry.env_kwargs),
        )


def _extractor_expr(name: str) -> str:
    """A Python expression (RL Zoo ``eval``s ``policy_kwargs`` strings) that imports the extractor class."""
    if ":" in name:
        module, _, cls = name.partition(":")
    else:
        from stable_baselines3.common import torch_layers

        from navrl.agents import extractors

        module = next((m.__name__ for m in (extractors, torch_layers) if hasattr(m, name)), "")
        if not module:
            raise ValueError(f"unknown features_extractor_class {name!r} in a preset")
        cls = name
    return f"__import__({module!r}, fromlist=[{cls!r}]).{cls}"


def _policy_kwargs(kwargs: dict[str, Any]) -> str | dict[str, Any]:
    if "features_extractor_class" not in kwargs:
        return kwargs
    parts = []
    for key, value in kwargs.items():
        expr = _extractor_expr(value) if key == "features_extractor_class" else repr(value)
        parts.append(f"{key}={expr}")
    return f"dict({', '.join(parts)})"


def _policy(entry: ZooEntry) -> str:
    from gymnasium import spaces

    import navrl

    space = navrl.make_vec(entry.base_env_id, num_envs=1, **entry.env_kwargs).single_observation_space
    is_dict = isinstance(space, spaces.Dict)
    if entry.algo == "ppo_lstm":
        return "MultiInputLstmPolicy" if is_dict else "MlpLstmPolicy"
    return "MultiInputPolicy" if is_dict else "MlpPolicy"


def zoo_entry(entry: ZooEntry) -> dict[str, Any]:
    """The RL Zoo hyperparameters of one entry (see the module docstring for how they are derived)."""
    from navrl.agents.train import TrainConfig

    preset = entry.preset_config
    hyper = copy.deepcopy(preset.get("hyperparams", {}))
    num_envs = int(preset.get("num_envs", TrainConfig.num_envs))
    n_envs = min(num_envs, ZOO_MAX_ENVS)
    scale = max(num_envs // n_envs, 1)
    timesteps = preset.get("timesteps", preset.get("total_timesteps", TrainConfig.timesteps))
    out: dict[str, Any] = {"n_timesteps": int(timesteps), "policy": _policy(entry), "n_envs": n_envs}
    learning_rate = hyper.pop("learning_rate", None)
    if isinstance(learning_rate, dict):
        if learning_rate.get("end") != 0 or learning_rate.get("end_fraction", 1.0) != 1.0:
            raise ValueError(f"{entry.env_id}: learning_rate {learning_rate} has no RL Zoo form (only lin_X)")
        learning_rate = f"lin_{learning_rate['start']}"
    if learning_rate is not None:
        out["learning_rate"] = learning_rate
    if entry.algo in ON_POLICY:
        hyper["n_steps"] = int(hyper.get("n_steps", 2048 if entry.algo != "a2c" else 5)) * scale
    else:
        train_freq = hyper.get("train_freq", 1)
        if not isinstance(train_freq, int):
            raise ValueError(f"{entry.env_id}: train_freq {train_freq!r} is not a number of steps")
        hyper["train_freq"] = train_freq * scale
    if "policy_kwargs" in hyper:
        hyper["policy_kwargs"] = _policy_kwargs(hyper["policy_kwargs"])
    out.update(hyper)
    return out


def zoo_hyperparams() -> dict[str, dict[str, dict[str, Any]]]:
    """RL Zoo algorithm -> {zoo env id -> hyperparameters}: the contents of one file per algorithm."""
    files: dict[str, dict[str, dict[str, Any]]] = {}
    for entry in zoo_entries():
        files.setdefault(entry.algo, {})[entry.env_id] = zoo_entry(entry)
    return files


def _header(algo: str, entries: list[ZooEntry]) -> str:
    example = entries[0]
    lines = [
        f"# RL Zoo 3 hyperparameters ({algo}) for navrl's envs, generated from navrl's presets",
        f"# (src/navrl/agents/presets/*.yaml) by: {REGENERATE}",
        "# Do not edit: change the preset and regenerate. Each key is an env id that `import navrl.agents.zoo`",
        "# registers with the preset's env options (its sensing included), so RL Zoo's training and",
        "# evaluation envs get the same options without --env-kwargs. Train, e.g.:",
        f"#   python -m rl_zoo3.train --algo {algo} --env {example.env_id} \\",
        f"#       --gym-packages navrl.agents.zoo -conf {algo}.yml --num-threads 1 --seed 0",
        "# Env options of each id:",
    ]
    lines += [f"#   {e.env_id}: {e.env_kwargs}" for e in entries]
    return "\n".join(lines) + "\n"


def write_zoo_hyperparams(out: str | Path) -> list[Path]:
    """Write ``<algo>.yml`` per RL Zoo algorithm into folder ``out`` (atomically); returns the paths."""
    from navrl.core.io import atomic_write_text

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    entries = zoo_entries()
    paths = []
    for algo, table in zoo_hyperparams().items():
        mine = [e for e in entries if e.algo == algo]
        text = _header(algo, mine) + "\n" + yaml.safe_dump(table, sort_keys=False, width=200)
        path = out / f"{algo}.yml"
        atomic_write_text(path, text)
        paths.append(path)
    return paths


register_zoo_envs()  # `--gym-packages navrl.agents.zoo` imports this module for its registrations

__all__ = [
    "ZOO_ALGOS",
    "ZooEntry",
    "register_zoo_envs",
    "write_zoo_hyperparams",
    "zoo_entries",
    "zoo_entry",
    "zoo_env_id",
    "zoo_hyperparams",
]
