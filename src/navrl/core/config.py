"""Typed, validated configuration: plain frozen dataclasses, built from dicts or overrides.

Every component of navrl is configured by one frozen dataclass with a docstring under each
field. ``build(cls, value)`` turns a nested ``dict`` (from YAML, the CLI or ``gymnasium.make``
keyword arguments) into that dataclass, recursively, and rejects unknown keys with a message
that lists the allowed ones. Range checks live in each dataclass's ``__post_init__`` and use
:func:`check_range` / :func:`check_choice`, so every message names the field, its value and the
allowed range, e.g. ``TerrainConfig.cell_m must be in (0, 10]; got -1.0``.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Iterable, Mapping
from typing import Any, TypeVar

T = TypeVar("T")


def check_range(
    field: str,
    value: float,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> None:
    """Raise ``ValueError`` naming ``field`` unless ``low <= value <= high`` (bounds open on request)."""
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        ok = (value > low if low_open else value >= low) and (value < high if high_open else value <= high)
    if not ok:
        left = "(" if low_open or low == -math.inf else "["
        right = ")" if high_open or high == math.inf else "]"
        raise ValueError(f"{field} must be in {left}{_fmt(low)}, {_fmt(high)}{right}; got {value!r}")


def check_choice(field: str, value: Any, choices: Iterable[Any]) -> None:
    """Raise ``ValueError`` naming ``field`` unless ``value`` is one of ``choices``."""
    choices = tuple(choices)
    if value not in choices:
        raise ValueError(f"{field} must be one of {', '.join(repr(c) for c in choices)}; got {value!r}")


def check_interval(field: str, value: tuple[float, float], low: float, high: float) -> None:
    """Raise ``ValueError`` unless ``value`` is a pair ``(a, b)`` with ``low <= a <= b <= high``."""
    if (
        not isinstance(value, tuple | list)
        or len(value) != 2
        or not all(isinstance(v, int | float) and math.isfinite(v) for v in value)
        or not low <= value[0] <= value[1] <= high
    ):
        raise ValueError(
            f"{field} must be a pair (min, max) with {_fmt(low)} <= min <= max <= {_fmt(high)}; got {value!r}"
        )


def check_nested(config: Any) -> None:
    """Raise ``ValueError`` unless every field of ``config`` typed as a dataclass holds an instance of it
    (a mapping left unbuilt, or another config, is caught here instead of deep in a kernel)."""
    hints = typing.get_type_hints(type(config))
    for f in dataclasses.fields(config):
        cls, value = hints[f.name], getattr(config, f.name)
        if dataclasses.is_dataclass(cls) and isinstance(cls, type) and not isinstance(value, cls):
            raise ValueError(f"{type(config).__name__}.{f.name} must be a {cls.__name__}; got {value!r}")


def _fmt(x: float) -> str:
    if x in (math.inf, -math.inf):
        return "inf" if x > 0 else "-inf"
    return f"{x:g}"


def build(cls: type[T], value: Any = None, *, where: str | None = None) -> T:
    """Build dataclass ``cls`` from ``None`` (defaults), an instance, or a (nested) mapping.

    Nested fields whose type is itself a dataclass accept a mapping too; tuples given as lists
    (as YAML writes them) are converted. Unknown keys raise ``ValueError`` listing the allowed ones.
    """
    where = where or cls.__name__
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if not isinstance(value, Mapping):
        raise ValueError(f"{where} must be a {cls.__name__} or a mapping of its fields; got {value!r}")
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(value) - set(fields))
    if unknown:
        raise ValueError(f"{where} has no field {', '.join(map(repr, unknown))}; allowed: {', '.join(fields)}")
    hints = typing.get_type_hints(cls)
    kwargs = {name: _convert(hints[name], v, f"{where}.{name}") for name, v in value.items()}
    return cls(**kwargs)


def _convert(hint: Any, value: Any, where: str) -> Any:
    if dataclasses.is_dataclass(hint) and isinstance(hint, type):
        return build(hint, value, where=where)
    origin = typing.get_origin(hint)
    if origin is tuple and isinstance(value, list):
        return tuple(value)
    return value


def replace(config: T, **overrides: Any) -> T:
    """Return a copy of ``config`` with (possibly nested, as mappings) fields overridden."""
    merged = _as_nested_dict(config)
    _deep_update(merged, overrides)
    return build(type(config), merged)


def to_dict(config: Any) -> dict[str, Any]:
    """The config as plain nested dicts and lists (for YAML/JSON and printing)."""
    return _as_nested_dict(config)


def _as_nested_dict(config: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in dataclasses.fields(config):
        v = getattr(config, f.name)
        out[f.name] = _as_nested_dict(v) if dataclasses.is_dataclass(v) else (list(v) if isinstance(v, tuple) else v)
    return out


def _deep_update(base: dict[str, Any], new: Mapping[str, Any]) -> None:
    for k, v in new.items():
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            v = _as_nested_dict(v)
        if isinstance(v, Mapping) and isinstance(base.get(k), dict):
            _deep_update(base[k], v)
        else:
            base[k] = v
