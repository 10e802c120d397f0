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
import numbers
import os
import types
import typing
from collections.abc import Hashable, Iterable, Mapping
from typing import Any, TypeVar

import numpy as np

T = TypeVar("T")

MAX_REWARD = 1.0e9
"""Largest reward (or penalty) weight a config may set: rewards are float32 and must stay finite."""


def check_range(
    field: str,
    value: Any,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> None:
    """Raise ``ValueError`` naming ``field`` unless ``low <= value <= high`` (bounds open on request).

    ``value`` must be a real number (numpy scalars too; never a bool); an integer too large for a
    float (``10**400``) is refused here, not left to raise ``OverflowError`` later."""
    ok = _is_real(value) and _finite(value)
    if ok:
        ok = (value > low if low_open else value >= low) and (value < high if high_open else value <= high)
    if not ok:
        left = "(" if low_open or low == -math.inf else "["
        right = ")" if high_open or high == math.inf else "]"
        raise ValueError(f"{field} must be in {left}{_fmt(low)}, {_fmt(high)}{right}; got {short_repr(value)}")


def check_int(field: str, value: Any, low: int, high: int | None = None) -> None:
    """Raise ``ValueError`` naming ``field`` unless ``value`` is an integer (numpy's too, never a bool)
    with ``low <= value`` (``<= high`` when given)."""
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool) and value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        allowed = f"in [{low}, {high}]" if high is not None else f">= {low}"
        raise ValueError(f"{field} must be an integer {allowed}; got {short_repr(value)}")


def short_repr(value: Any, limit: int = 80) -> str:
    """``repr(value)`` on one line, cut to about ``limit`` characters (a 400-digit integer, an array)."""
    text = " ".join(repr(value).split())
    return text if len(text) <= limit else f"{text[: limit - 3]}..."


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def _finite(value: Any) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an int beyond any float
        return False


def check_choice(field: str, value: Any, choices: Iterable[Any]) -> None:
    """Raise ``ValueError`` naming ``field`` unless ``value`` is one of ``choices``."""
    choices = tuple(choices)
    try:
        ok = isinstance(value, Hashable) and value in choices
    except (TypeError, ValueError):  # an array compared element-wise
        ok = False
    if not ok:
        raise ValueError(f"{field} must be one of {', '.join(repr(c) for c in choices)}; got {short_repr(value)}")


def check_interval(field: str, value: tuple[float, float], low: float, high: float) -> None:
    """Raise ``ValueError`` unless ``value`` is a pair ``(a, b)`` with ``low <= a <= b <= high``."""
    if (
        not isinstance(value, tuple | list)
        or len(value) != 2
        or not all(_is_real(v) and _finite(v) for v in value)
        or not low <= value[0] <= value[1] <= high
    ):
        raise ValueError(
            f"{field} must be a pair (min, max) with {_fmt(low)} <= min <= max <= {_fmt(high)}; got {short_repr(value)}"
        )


def available_memory_bytes() -> int | None:
    """Memory this process can still get [bytes]: the least of ``MemAvailable`` (``/proc/meminfo``,
    else the free physical pages), the address-space limit (``ulimit -v``) less what the process
    maps, and the cgroup's ``memory.max`` less its use; ``None`` where none can be read."""
    limits = [
        _meminfo("/proc/meminfo", "MemAvailable:"),
        _address_space_left(),
        _cgroup_left(),
    ]
    if limits[0] is None:
        try:
            limits[0] = int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
        except (AttributeError, ValueError, OSError):
            pass
    known = [v for v in limits if v is not None]
    return min(known) if known else None


def _meminfo(path: str, key: str) -> int | None:
    """The ``key`` line of a ``/proc`` file in kB, as bytes."""
    try:
        with open(path) as f:
            for line in f:
                if line.startswith(key):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _address_space_left() -> int | None:
    try:
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
    except (ImportError, OSError, ValueError):
        return None
    if soft == resource.RLIM_INFINITY:
        return None
    return max(0, soft - (_meminfo("/proc/self/status", "VmSize:") or 0))


def _cgroup_left() -> int | None:
    try:
        with open("/sys/fs/cgroup/memory.max") as f:
            limit = f.read().strip()
        if limit == "max":
            return None
        with open("/sys/fs/cgroup/memory.current") as f:
            return max(0, int(limit) - int(f.read().strip()))
    except (OSError, ValueError):
        return None


def check_memory(given: str, nbytes: float, what: str) -> None:
    """Raise ``ValueError`` when ``what`` (its size ``nbytes`` [bytes] estimated from the config values
    ``given``, e.g. ``"WorldPoolConfig.size=1024"``) would not fit in the memory this machine has
    available (:func:`available_memory_bytes`), before anything is allocated."""
    available = available_memory_bytes()
    if available is not None and not nbytes <= available:
        raise ValueError(
            f"{given} need about {format_bytes(nbytes)} for {what}; this machine has "
            f"{format_bytes(available)} available: use smaller values"
        )


def format_bytes(nbytes: float) -> str:
    """``nbytes`` as 1.5 GiB, 23.6 TiB, ... (``inf`` as such)."""
    if not math.isfinite(nbytes):
        return "inf bytes"
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if nbytes < 1024 or unit == "PiB":
            return f"{nbytes:.0f} bytes" if unit == "bytes" else f"{nbytes:.3g} {unit}"
        nbytes /= 1024
    return f"{nbytes:.3g} EiB"  # pragma: no cover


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
    (as YAML writes them) or arrays are converted, numpy scalars become Python numbers. A value of
    the wrong type for its field's annotation (a bool for a number, a number for a pair, an array
    for a string) and unknown keys raise ``ValueError`` naming the field (listing the allowed ones).
    """
    where = where or cls.__name__
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if not isinstance(value, Mapping):
        raise ValueError(f"{where} must be a {cls.__name__} or a mapping of its fields; got {short_repr(value)}")
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted((k for k in value if k not in fields), key=repr)  # keys of any type (1, "a")
    if unknown:
        raise ValueError(f"{where} has no field {', '.join(map(repr, unknown))}; allowed: {', '.join(fields)}")
    hints = typing.get_type_hints(cls)
    kwargs = {name: _convert(hints[name], v, f"{where}.{name}") for name, v in value.items()}
    return cls(**kwargs)


_KIND = {int: "an integer", float: "a number", bool: "a bool (true or false)", str: "a string"}


def _convert(hint: Any, value: Any, where: str) -> Any:
    if dataclasses.is_dataclass(hint) and isinstance(hint, type):
        return build(hint, value, where=where)
    value = _plain(value)
    origin = typing.get_origin(hint)
    if origin is typing.Union or origin is types.UnionType:
        members = typing.get_args(hint)
        if value is None and type(None) in members:
            return None
        for member in members:  # the first member the value fits (str | None, float | None, ...)
            try:
                return _convert(member, value, where)
            except ValueError:
                continue
        if all(m in _KIND or typing.get_origin(m) is tuple or m is type(None) for m in members):
            names = [_expected(m) for m in members]
            raise ValueError(f"{where} must be {' or '.join(names)}; got {short_repr(value)}")
        return value  # a member this check does not know (a path, a callable): the config decides
    if origin is tuple:
        args = typing.get_args(hint)
        if isinstance(value, np.ndarray) and value.ndim == 1:
            value = value.tolist()
        if not isinstance(value, tuple | list):
            raise ValueError(f"{where} must be {_expected(hint)}; got {short_repr(value)}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, f"{where}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ValueError(f"{where} must be {_expected(hint)}; got {short_repr(value)}")
        try:
            return tuple(_convert(a, v, where) for a, v in zip(args, value, strict=True))
        except ValueError:
            raise ValueError(f"{where} must be {_expected(hint)}; got {short_repr(value)}") from None
    if hint in _KIND and not _fits(hint, value):
        raise ValueError(f"{where} must be {_KIND[hint]}; got {short_repr(value)}")
    return value


def _plain(value: Any) -> Any:
    """numpy scalars (and 0-d arrays) as the Python numbers, bools and strings they hold."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _fits(hint: type, value: Any) -> bool:
    if hint is bool or hint is str:
        return isinstance(value, hint)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    if hint is int:
        return isinstance(value, int)
    return _finite(value) or not isinstance(value, int)  # an int beyond any float (10**400) is no number


def _expected(hint: Any) -> str:
    if hint in _KIND:
        return str(_KIND[hint])
    if hint is type(None):
        return "None"
    args = typing.get_args(hint)
    if len(args) == 2 and args[1] is Ellipsis:
        return f"a list of {_plural(args[0])}"
    if len(args) == 2 and args[0] == args[1]:
        return f"a pair of {_plural(args[0])}"
    return f"a list of {len(args)} {_plural(args[0])}" if len(set(args)) == 1 else f"a list of {len(args)} values"


def _plural(hint: Any) -> str:
    return {int: "integers", float: "numbers", bool: "bools", str: "strings"}.get(hint, "values")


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
