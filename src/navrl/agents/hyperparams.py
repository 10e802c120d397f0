"""The algorithm options of a training run (``TrainConfig.hyperparams``): overrides as given on the
command line, checked against the algorithm's constructor before any work, and turned into what the
constructor takes (a feature extractor by name, a learning-rate schedule)."""

from __future__ import annotations

import importlib
import math
import re
from typing import Any

import yaml

from navrl.agents.algorithms import get_algorithm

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
            raise ValueError(f"override {item!r}: the value is not valid YAML ({' '.join(str(err).split())})") from None
        if isinstance(value, str) and _FLOAT.fullmatch(value.strip()):
            value = float(value)  # YAML 1.1 reads 1e-3 (no dot) as a string
        node = out
        *parents, leaf = key.split(".")
        for depth, part in enumerate(parents):
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ValueError(
                    f"override {item!r}: {'.'.join(parents[: depth + 1])} was set to {node!r} by an earlier override, "
                    "not to a mapping"
                )
        node[leaf] = value
    return out


def check_hyperparams(algo: str, hyperparams: dict[str, Any]) -> None:
    """``ValueError`` naming ``hyperparams.KEY`` where a value cannot be what the algorithm's
    constructor takes: a string, bool, mapping, null or non-finite number where its default is a
    number, not a bool where it is a bool (SB3 would fail only at the first update, after a rollout)."""
    import inspect

    cls = get_algorithm(algo).cls
    signature = inspect.signature(cls.__init__).parameters
    for key, value in hyperparams.items():
        if key == "learning_rate":
            if isinstance(value, dict):
                _learning_rate(value)
            elif not _positive_number(value):
                raise ValueError(f"hyperparams.learning_rate must be a number > 0 or {{start, end}}; got {value!r}")
            continue
        default = signature[key].default if key in signature else None  # unknown keys: build_model names them
        if isinstance(default, bool) and not isinstance(value, bool):
            raise ValueError(f"hyperparams.{key} must be true or false ({cls.__name__}); got {value!r}")
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if isinstance(default, int | float) and not isinstance(default, bool):  # a tuple may do (train_freq)
            if isinstance(value, str | bool | dict) or value is None or (number and not math.isfinite(value)):
                raise ValueError(
                    f"hyperparams.{key} must be a finite number ({cls.__name__}'s default: {default!r}); got {value!r}"
                )


def _positive_number(value: Any) -> bool:
    number = isinstance(value, int | float) and not isinstance(value, bool)
    return callable(value) or (number and math.isfinite(value) and value > 0)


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


__all__ = ["check_hyperparams", "parse_overrides"]
