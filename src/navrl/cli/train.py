"""``navrl train``: the one training path (presets, overrides, a scenario by name, checkpoints,
``--resume``); ``navrl plot``: training curves of run folders."""

from __future__ import annotations

import argparse
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import navrl
from navrl.cli.common import Command, writable_folder


def _train_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env", default="navrl/RoughTerrain-v0")
    parser.add_argument(
        "--sensing",
        default=None,
        help="sensing input (default: the env's own after its options; in a --scenario: the scenario's)",
    )
    parser.add_argument(
        "--scenario",
        default=None,
        help="env scenario (LidarNav: no-obstacles, range-15, lidar-15, lidar-15-down-10); same as --set env.scenario=",
    )
    parser.add_argument(
        "--algo",
        default="ppo",
        help="ppo, a2c, dqn, sac, recurrent-ppo, rainbow, rainbow-lstm, dagger (imitation), or a registered one",
    )
    parser.add_argument("--timesteps", type=int, default=None, help="total env steps (default: 1,000,000)")
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override, e.g. hyperparams.gamma=0.995"
    )
    parser.add_argument("--out", type=Path, required=True, help="run folder")
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in --out from its last checkpoint, on its saved config; --timesteps and "
        "--set max_minutes= may extend a finished or stopped run",
    )
    parser.add_argument("--no-progress", action="store_true")


def _train(args: argparse.Namespace) -> int:
    import yaml

    from navrl.agents.train import parse_overrides, resolve_config, train
    from navrl.eval.training import training_evaluator

    writable_folder(args.out)
    if args.resume:
        config = _extended(_saved_config(args.out / "config.yaml"), args)
    else:
        overrides = parse_overrides(args.set)
        for key in ("timesteps", "seed"):
            if getattr(args, key) is not None:
                overrides[key] = getattr(args, key)
        if args.scenario is not None:
            overrides.setdefault("env", {})["scenario"] = args.scenario
        config = resolve_config(args.env, args.algo, _train_sensing(args.env, args.sensing, overrides), overrides)
    print(yaml.safe_dump({"resolved config": asdict(config)}, sort_keys=False), end="")
    evaluator = training_evaluator(config)  # a bad or test-set selection set fails here, before training
    teacher = _teacher(config)
    final = train(
        config, args.out, resume=args.resume, progress=not args.no_progress, evaluator=evaluator, teacher=teacher
    )
    print(f"agent: {final}  (evaluate with: navrl eval --policy agent:{final})")
    return 0


def _saved_config(saved: Path) -> Any:
    """The config of the run a ``--resume`` continues; ``ValueError`` naming ``config.yaml`` if it is damaged."""
    import yaml

    from navrl.agents.train import TrainConfig

    if not saved.is_file():
        raise ValueError(f"cannot resume: {saved} does not exist (no run in {saved.parent})")
    try:
        record = yaml.safe_load(saved.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise ValueError(f"cannot resume: {saved} is not readable YAML ({' '.join(str(err).split())})") from None
    if not isinstance(record, dict) or not isinstance(record.get("config"), dict):
        raise ValueError(f"cannot resume: {saved} holds no 'config' mapping (empty or not navrl train's)")
    unknown = sorted(set(record["config"]) - set(TrainConfig.__dataclass_fields__))
    if unknown:
        raise ValueError(f"cannot resume: {saved} has unknown train option(s) {unknown}")
    try:
        return TrainConfig(**record["config"])
    except (ValueError, TypeError) as err:
        raise ValueError(f"cannot resume: {saved}: {err}") from None


def _teacher(config: Any) -> Any:
    """The policy ``hyperparams.teacher`` names for an imitation algorithm (``dagger``: one with a
    ``set_teacher``), else None."""
    from navrl.agents.algorithms import get_algorithm
    from navrl.policies import make_policy

    cls = get_algorithm(config.algo).cls
    if not hasattr(cls, "set_teacher"):
        return None
    spec = config.hyperparams.get("teacher", cls.__init__.__kwdefaults__["teacher"])
    teacher = make_policy(spec, seed=config.seed)[0]
    options = config.hyperparams.get("teacher_options")
    if options:
        if not hasattr(teacher, "config"):
            raise ValueError(f"hyperparams.teacher_options: teacher {spec!r} takes no config; got {options!r}")
        teacher = type(teacher)(options)  # the planner's config class checks the fields, naming them
    return teacher


RESUME_OPTIONS = ("max_minutes",)
"""The ``--set`` keys a ``--resume`` may change (besides ``--timesteps``): a budget, never what is learned."""


def _extended(config: Any, args: argparse.Namespace) -> Any:
    """The saved ``config`` with a resume's ``--timesteps`` and ``--set max_minutes=`` applied (a longer or
    time-boxed continuation). Other ``--set`` options and ``--seed`` may repeat the run's own values (the
    command that started it, run again with ``--resume``); one that would change them is refused, naming
    it: the run would change what it learns."""
    from navrl.agents.agent_file import flatten
    from navrl.agents.train import parse_overrides, resolve_config

    overrides = parse_overrides(args.set)
    if args.seed is not None:
        overrides["seed"] = args.seed
    given = {k: v for k, v in overrides.items() if k not in RESUME_OPTIONS}
    if given:  # resolved as a fresh run of the same env, algorithm and sensing would resolve them
        fresh = flatten(asdict(resolve_config(config.env_id, config.algo, config.sensing, given)))
        saved = flatten(asdict(config))
        changed = sorted(k for k in flatten(given) if fresh.get(k) != saved.get(k))
        if changed:
            raise ValueError(
                f"--resume continues the run on its saved config; it may change only --timesteps and --set "
                f"{'/'.join(RESUME_OPTIONS)}=, not {changed}"
            )
    extension = {k: v for k, v in overrides.items() if k in RESUME_OPTIONS}
    if args.timesteps is not None:
        extension["timesteps"] = args.timesteps
    return replace(config, **extension) if extension else config


def _train_sensing(env_id: str, sensing: str | None, overrides: dict[str, Any]) -> str:
    """The sensing a run trains with: ``--sensing``, else the env's own under the given env options
    (a scenario's, for LidarNav). A ``--sensing`` that contradicts the scenario is refused: the env
    would silently replace the scenario's sensing by it."""
    options = overrides.get("env", {})
    if not isinstance(options, dict):
        raise ValueError(f"env options must be key=value pairs (--set env.KEY=VALUE); got env={options!r}")
    if sensing is not None and "scenario" not in options:
        return sensing
    if env_id not in navrl.ENV_IDS:
        raise ValueError(f"unknown env {env_id!r}; known: {', '.join(navrl.ENV_IDS)}")
    env: Any = navrl.make_vec(env_id, num_envs=1, **options)  # spaces only: no world is generated
    own = str(env.config.sensing)  # every env's config dataclass carries its resolved sensing
    if sensing is not None and sensing != own:
        raise ValueError(
            f"scenario {options['scenario']!r} senses {own!r}; --sensing {sensing!r} contradicts it "
            "(leave --sensing out, or pick another scenario)"
        )
    return own


TRAIN = Command(
    "train",
    help="train an agent on the batched env (presets + overrides, checkpoints, resume)",
    arguments=_train_arguments,
    run=_train,
)


def _plot_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs", type=Path, nargs="+")
    parser.add_argument("--out", type=Path, default=Path("runs/curves.png"))


def _plot(args: argparse.Namespace) -> int:
    from navrl.viz.curves import plot_runs

    writable_folder(args.out.parent)
    print(f"wrote {plot_runs(args.runs, args.out)}")
    return 0


PLOT = Command(
    "plot",
    help="training curves of one or several run folders in one figure",
    arguments=_plot_arguments,
    run=_plot,
)
