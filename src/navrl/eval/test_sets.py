"""Test sets: fixed, seeded lists of (world, start pose, goal) cases that every method runs.

A test set is a small JSON file shipped in ``navrl/eval/test_sets/``. It names the env it belongs
to and the env options that define its worlds (terrain generator, world seed), so a world id
means the same terrain wherever the set is run; sensing and the policy are the caller's choice.
Cases are drawn by the env's own episode sampler from a seed, so ``navrl testset generate NAME``
regenerates the shipped file byte for byte (a test checks it).

Shipped sets (:data:`DEFINITIONS`):

- ``rough-terrain-100``: 100 test positions (seed 000, "evaluated on 100 test positions"),
  10 worlds x 10 cases of ``navrl/RoughTerrain-v0`` at its default terrain.
- ``lidar-nav-100``: seed 002's lidar navigation, 10 unseen ``navrl/LidarNav-v0`` worlds x 10
  starts, goal (0, 0); run per scenario (``scenario="no-obstacles"`` keeps the starts and drops
  the obstacles).
- ``moose-10x10``: seed 003's protocol, 10 terrain maps x 10 runs of ``navrl/Moose-v0`` at its
  default terrain (200 m x 200 m, 1 m cells, one Perlin octave of 10 m amplitude and 0.04
  cycles/m; goals 30 to 190 m away), pinned in the file.

The worlds of a test set come from a world seed that training never uses (training pools use
``pool.seed = 0``), so evaluation terrain is unseen.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from navrl.core.io import atomic_write_text

FORMAT_VERSION = 1


@dataclass(frozen=True)
class TestCase:
    world: int
    """World id (with the test set's env options, a fixed terrain)."""
    start: tuple[float, float, float]
    """Start pose x [m], y [m], yaw [rad]."""
    goal: tuple[float, float]
    """Goal x [m], y [m]."""

    __test__ = False  # not a pytest class


@dataclass(frozen=True)
class TestSet:
    name: str
    env_id: str
    env_options: dict[str, Any]
    """Options that define the worlds and episodes (merged into the env's options when run)."""
    cases: tuple[TestCase, ...]
    description: str = ""
    seed: int = 0
    """Seed the cases were drawn from."""
    command: str = ""
    """The command that regenerates the file."""
    extra: dict[str, Any] = field(default_factory=dict)

    __test__ = False  # not a pytest class

    @property
    def worlds(self) -> list[int]:
        return sorted({c.world for c in self.cases})

    def options(self) -> dict[str, np.ndarray]:
        """Reset options that place row i on case i."""
        return {
            "world": np.array([c.world for c in self.cases], np.int64),
            "start": np.array([c.start for c in self.cases], np.float64),
            "goal": np.array([c.goal for c in self.cases], np.float64),
        }

    def to_json(self) -> str:
        data = {
            "format": FORMAT_VERSION,
            "name": self.name,
            "env_id": self.env_id,
            "description": self.description,
            "seed": self.seed,
            "command": self.command,
            "env_options": self.env_options,
            "cases": [],
        }
        head = json.dumps(data, indent=1)[: -len("[]\n}")]
        rows = [json.dumps({"world": c.world, "start": list(c.start), "goal": list(c.goal)}) for c in self.cases]
        return head + "[\n  " + ",\n  ".join(rows) + "\n ]\n}\n"  # one case per line


@dataclass(frozen=True)
class TestSetDefinition:
    """How a shipped test set is drawn."""

    env_id: str
    env_options: dict[str, Any]
    worlds: int
    cases_per_world: int
    seed: int
    description: str
    sensing: str = "zero"
    """The (cheapest) sensing the env is built with to draw the cases; they do not depend on it."""


DEFINITIONS: dict[str, TestSetDefinition] = {
    "rough-terrain-100": TestSetDefinition(
        env_id="navrl/RoughTerrain-v0",
        env_options={"pool": {"seed": 1_000_000, "size": 10}},
        worlds=10,
        cases_per_world=10,
        seed=2000,
        description="seed 000: 100 test positions, 10 unseen Gaussian-hill worlds x 10 start/goal pairs",
    ),
    "moose-10x10": TestSetDefinition(
        env_id="navrl/Moose-v0",
        env_options={
            "pool": {"seed": 1_000_003, "size": 10},
            "terrain": {
                "kind": "perlin",
                "size_m": 200.0,
                "cell_m": 1.0,
                "perlin": {"amplitude_m": 10.0, "frequency_per_m": 0.04, "octaves": 1},
            },
        },
        worlds=10,
        cases_per_world=10,
        seed=3003,
        description="seed 003 protocol: 10 single-octave Perlin terrain maps x 10 runs",
    ),
    "lidar-nav-100": TestSetDefinition(
        env_id="navrl/LidarNav-v0",
        env_options={"world": {"seed": 1_000_002}},
        worlds=10,
        cases_per_world=10,
        seed=2002,
        description="seed 002: 10 unseen worlds of 15 random rectangles x 10 starts, goal (0, 0); "
        "the scenario (sensing, obstacles) is the caller's",
        sensing="range-10",
    ),
}


def generate_test_set(name: str) -> TestSet:
    """Draw the cases of shipped test set ``name`` with the env's own episode sampler."""
    import navrl

    if name not in DEFINITIONS:
        raise ValueError(f"unknown test set {name!r}; known: {', '.join(sorted(DEFINITIONS))}")
    d = DEFINITIONS[name]
    env: Any = navrl.make_vec(d.env_id, num_envs=d.cases_per_world, sensing=d.sensing, **d.env_options)
    cases: list[TestCase] = []
    for world in range(d.worlds):
        env.reset(seed=d.seed + 1000 * world, options={"world": world})
        for i in range(d.cases_per_world):
            x, y, yaw = (round(float(v), 4) for v in env.pose[i])
            gx, gy = (round(float(v), 4) for v in env.goal[i])
            cases.append(TestCase(world=world, start=(x, y, yaw), goal=(gx, gy)))
    return TestSet(
        name=name,
        env_id=d.env_id,
        env_options=d.env_options,
        cases=tuple(cases),
        description=d.description,
        seed=d.seed,
        command=f"navrl testset generate {name}",
    )


def shipped_path(name: str) -> Path:
    return Path(str(resources.files("navrl.eval").joinpath("test_sets", f"{name}.json")))


def save_test_set(test_set: TestSet, path: str | Path) -> None:
    atomic_write_text(path, test_set.to_json())


def load_test_set(name_or_path: str | Path) -> TestSet:
    """A shipped test set by name (``"rough-terrain-100"``) or any test-set file by path."""
    path = Path(name_or_path)
    if not path.suffix:
        if str(name_or_path) not in DEFINITIONS:
            raise ValueError(f"unknown test set {str(name_or_path)!r}; known: {', '.join(sorted(DEFINITIONS))}")
        path = shipped_path(str(name_or_path))
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"test set file {path} does not exist") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ValueError(f"test set file {path} is not readable JSON: {err}") from None
    return _parse(data, path)


def _parse(data: Any, path: Path) -> TestSet:
    def fail(what: str) -> ValueError:
        return ValueError(f"malformed test set file {path}: {what}")

    if not isinstance(data, dict):
        raise fail("the top level must be an object")
    if data.get("format") != FORMAT_VERSION:
        raise fail(f"format must be {FORMAT_VERSION}; got {data.get('format')!r}")
    for key, kind in (("name", str), ("env_id", str), ("env_options", dict), ("cases", list)):
        if not isinstance(data.get(key), kind):
            raise fail(f"{key!r} must be a {kind.__name__}")
    cases = []
    for k, c in enumerate(data["cases"]):
        try:
            world = c["world"]
            start = tuple(float(v) for v in c["start"])
            goal = tuple(float(v) for v in c["goal"])
        except (KeyError, TypeError, ValueError):
            raise fail(f"case {k} must have 'world', 'start' [x, y, yaw] and 'goal' [x, y]") from None
        if not isinstance(world, int) or world < 0 or len(start) != 3 or len(goal) != 2:
            raise fail(f"case {k} must have an integer world >= 0, a 3-value start and a 2-value goal")
        if not all(np.isfinite(start + goal)):
            raise fail(f"case {k} has a non-finite coordinate")
        cases.append(TestCase(world=world, start=start, goal=goal))
    if not cases:
        raise fail("it has no cases")
    return TestSet(
        name=data["name"],
        env_id=data["env_id"],
        env_options=data["env_options"],
        cases=tuple(cases),
        description=str(data.get("description", "")),
        seed=int(data.get("seed", 0)),
        command=str(data.get("command", "")),
    )
