"""What a planner knows: the observation fields and ``planner_info`` keys it reads, per env, by name.

Every planner class declares

- ``reads``: one :class:`Reads` per env it is made for, naming the observation fields (the env's
  ``observation_fields``) and the :meth:`~navrl.core.composed.ComposedEnv.planner_info` keys it
  uses there (``observation_fields`` itself, the layout, is not knowledge and is not listed);
- ``privileged``: True when it sees the whole map (evaluation marks its rows "(full map)").

``tests/test_planner_reads.py`` holds every registered planner to its declaration: what it reads
must be declared, and what it declares must exist in the env.

Planners read observation entries by name through :func:`observed`, which takes the layout from
``info["observation_fields"]`` and, for callers that pass no env info, falls back to
``navrl/RoughTerrain-v0``'s layout (:data:`ROUGH_TERRAIN_FIELDS`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ObsField, field_of


@dataclass(frozen=True)
class Reads:
    """What a planner reads in one env."""

    env_id: str
    """The env it is made for (``navrl/RoughTerrain-v0``, ...)."""
    obs: tuple[str, ...] = ()
    """Observation fields it reads (names of the env's ``observation_fields``)."""
    info: tuple[str, ...] = ()
    """``planner_info()`` keys it reads."""
    note: str = ""
    """How much of a key it reads where that is less than all of it (the terrain near the robot)."""


ROUGH_TERRAIN_FIELDS: dict[str, ObsField] = {
    "roll": ObsField("state", slice(0, 1)),
    "pitch": ObsField("state", slice(1, 2)),
    "goal_bearing": ObsField("state", slice(2, 3)),
}
"""Where ``navrl/RoughTerrain-v0`` keeps its first fields (in its flat ``Box`` or its Dict's ``"state"``),
for callers that pass no env info."""


def fields_of(info: Any) -> Mapping[str, ObsField]:
    """The observation layout in ``info`` (``info["observation_fields"]``), else RoughTerrain's."""
    if isinstance(info, dict) and "observation_fields" in info:
        fields: Mapping[str, ObsField] = info["observation_fields"]
        return fields
    return ROUGH_TERRAIN_FIELDS


def observed(obs: Any, fields: Mapping[str, ObsField], name: str, who: str) -> NDArray[Any]:
    """Field ``name`` of a batched observation (a ``Box`` array or a Dict), ``(N, width)``.

    A flat array given where the layout names a Dict key is taken as that key's entry (the
    fallback layout serves both RoughTerrain forms). Raises ``ValueError`` naming ``who`` when the
    env has no such field or the observation is too narrow for it.
    """
    if name not in fields:
        raise ValueError(f"{who}.act reads the observation field {name!r}; this env has {sorted(fields)}")
    where = fields[name]
    if where.key is not None and not isinstance(obs, dict):
        where = ObsField(None, where.columns)
    part = obs if where.key is None else obs[where.key]
    width = np.shape(part)[-1] if np.ndim(part) else 0
    stop = where.columns.stop
    if stop is not None and width < stop:
        raise ValueError(
            f"{who}.act needs observations with field {name!r} in columns {where.columns.start}..{stop - 1}; "
            f"got shape {np.shape(part)}"
        )
    return field_of(obs, where)
