"""Test sets: fixed, seeded lists of (world, start pose, goal) cases that every method runs.

(A little over ~500 lines with issue 16's exploration sets: the case format, the shipped definitions
and the drawing rule are one contract that the shipped files regenerate byte for byte from.)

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
- ``rough-terrain-1000``: the reporting set of Table I, drawn as ``rough-terrain-100`` is drawn
  but from 100 other unseen worlds x 10 cases: enough cases to tell methods apart (a 95 %
  interval of about +-1.5 points near 95 % success).
- ``indoor-explore-268``: seed 001's 268 start poses (§5.2.2) of ``navrl/IndoorExplore-v0``, 67 in
  each of the scenes A, B, C, D (world ids 0-3: the set pins ``world.scenes``); A and D are the
  training scenes, B and C unseen. Exploration cases have no goal (``goal`` absent).
- ``indoor-explore-procedural-100``: 100 unseen generated plans of both families (their own world
  seed) x 1 start.

Three kinds of case sets are never mixed up (DESIGN.md, "Evaluation protocol"): training worlds
(the pool, ``pool.seed = 0``), **validation** sets (``purpose="validation"``: periodic evaluation
during training selects the kept model on them) and **test** sets (``purpose="test"``: reported,
nothing is chosen on them). Each shipped set draws its worlds from its own world seed, so the
three never share a world:

- ``rough-terrain-val`` (20 worlds x 10 cases), ``moose-val`` (10 x 10) and ``lidar-nav-val``
  (10 x 10): validation sets drawn like their env's test sets from other world and case seeds.
- ``uav-goal-nav-100`` (test) and ``uav-goal-nav-val`` (validation): seed 001's Task 1 randomized,
  one layout (box obstacle, start, goal) per world id of ``navrl/UAVGoalNav-v0``, 100 and 50 cases;
  ``uav-goal-nav-paper`` (test): the seed's one fixed scene (preset ``paper``), one case.
- ``indoor-explore-val``: new starts in the training scenes A and D and starts in 8 generated plans
  of another world seed (10 each); never in B or C, which the tables report.
- ``waypoint-nav-3d-200`` (test) and ``waypoint-nav-3d-val`` (validation): seed 004's local navigation,
  one waypoint per case (``waypoints_per_episode=1``) of ``navrl/WaypointNav3D-v0`` in unseen office
  variants; the test set's case seed is the first from 1000018 up that gives exactly 20 invalid waypoints.

:func:`draw_test_set` draws a set like a shipped one from any seeds and sizes (``navrl testset
generate --like rough-terrain-100 --world-seed S --case-seed C --worlds W --cases-per-world K
--out PATH``): results that hold only on the shipped cases do not count.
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
PURPOSES = ("test", "validation")
MAX_POOL_SIZE = 1024
"""The world pool's largest size (:class:`navrl.worlds.pool.WorldPoolConfig`); a set of more
worlds is still drawn (one world at a time) but runs its cases in several pool generations."""


@dataclass(frozen=True)
class TestCase:
    world: int
    """World id (with the test set's env options, a fixed terrain)."""
    start: tuple[float, float, float]
    """Start pose x [m], y [m], yaw [rad]."""
    goal: tuple[float, float] | None
    """Goal x [m], y [m]; None for a case without a goal (exploration)."""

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
    """Anything else the set's author records (kept verbatim through save and load)."""
    purpose: str = "test"
    """``"test"`` (report only) or ``"validation"`` (select models on it); see the module docstring."""

    __test__ = False  # not a pytest class

    def __post_init__(self) -> None:
        if self.purpose not in PURPOSES:
            raise ValueError(f"TestSet.purpose must be one of {PURPOSES}; got {self.purpose!r}")
        if len({c.goal is None for c in self.cases}) > 1:
            raise ValueError(f"test set {self.name!r} mixes cases with and without a goal")

    @property
    def worlds(self) -> list[int]:
        return sorted({c.world for c in self.cases})

    def options(self) -> dict[str, np.ndarray]:
        """Reset options that place row i on case i (no ``goal`` for cases without one)."""
        options = {
            "world": np.array([c.world for c in self.cases], np.int64),
            "start": np.array([c.start for c in self.cases], np.float64),
        }
        if self.cases and self.cases[0].goal is not None:
            options["goal"] = np.array([c.goal for c in self.cases], np.float64)
        return options

    def to_json(self) -> str:
        data = {
            "format": FORMAT_VERSION,
            "name": self.name,
            "env_id": self.env_id,
            "description": self.description,
            "seed": self.seed,
            "command": self.command,
            "purpose": self.purpose,
            "env_options": self.env_options,
            **({"extra": self.extra} if self.extra else {}),
            "cases": [],
        }
        head = json.dumps(data, indent=1)[: -len("[]\n}")]
        rows = [
            json.dumps({"world": c.world, "start": list(c.start), **({"goal": list(c.goal)} if c.goal else {})})
            for c in self.cases
        ]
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
    purpose: str = "test"
    world_seed_key: tuple[str, ...] = ("pool", "seed")
    """Where in ``env_options`` the world seed lives; ``()``: the set's worlds are fixed scenes (no seed)."""
    pool_size_key: tuple[str, ...] = ("pool", "size")
    """Where in ``env_options`` the number of worlds held at once lives (sized to the set when present)."""
    goals: bool = True
    """Whether cases have a goal (exploration cases do not)."""

    @property
    def world_seed(self) -> int | None:
        return int(_get(self.env_options, self.world_seed_key)) if self.world_seed_key else None


MOOSE_TERRAIN: dict[str, Any] = {
    "kind": "perlin",
    "size_m": 200.0,
    "cell_m": 1.0,
    "perlin": {"amplitude_m": 10.0, "frequency_per_m": 0.04, "octaves": 1},
}
"""Seed 003's terrain (200 m x 200 m, 1 m cells, one Perlin octave), pinned in its test sets."""

INDOOR_PROCEDURAL: dict[str, Any] = {
    "family": "mixed",
    "rooms": [2, 5],
    "room_size_m": [2.8, 6.0],
    "hall_size_m": [8.0, 14.0],
    "corridor_width_m": [1.1, 1.5],
    "door_width_m": [0.8, 1.2],
    "furniture_density": 0.15,
    "tall_share": 0.3,
    "max_size_m": 24.0,
}
"""The generated office plans of the exploration sets (:class:`navrl.worlds.floorplan_scenes.FloorPlanConfig`
without its seed), pinned in their files."""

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
        env_options={"pool": {"seed": 1_000_003, "size": 10}, "terrain": MOOSE_TERRAIN},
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
        world_seed_key=("world", "seed"),
    ),
    "rough-terrain-1000": TestSetDefinition(
        env_id="navrl/RoughTerrain-v0",
        env_options={"pool": {"seed": 3_000_000, "size": 100}},
        worlds=100,
        cases_per_world=10,
        seed=3_000_000,
        description="Table I's reporting set: drawn as rough-terrain-100, from 100 other unseen Gaussian-hill "
        "worlds x 10 start/goal pairs",
    ),
    "rough-terrain-val": TestSetDefinition(
        env_id="navrl/RoughTerrain-v0",
        env_options={"pool": {"seed": 2_000_000, "size": 20}},
        worlds=20,
        cases_per_world=10,
        seed=2_000_000,
        description="validation set of navrl/RoughTerrain-v0 (model selection during training): drawn as "
        "rough-terrain-100 from 20 other worlds x 10 start/goal pairs",
        purpose="validation",
    ),
    "moose-val": TestSetDefinition(
        env_id="navrl/Moose-v0",
        env_options={"pool": {"seed": 2_000_003, "size": 10}, "terrain": MOOSE_TERRAIN},
        worlds=10,
        cases_per_world=10,
        seed=2_000_003,
        description="validation set of navrl/Moose-v0 (model selection during training): drawn as moose-10x10 "
        "from 10 other terrain maps x 10 runs",
        purpose="validation",
    ),
    "indoor-explore-268": TestSetDefinition(
        env_id="navrl/IndoorExplore-v0",
        env_options={"world": {"scenes": ["A", "B", "C", "D"], "procedural_worlds": 0}},
        worlds=4,
        cases_per_world=67,
        seed=1_000_001,
        description="seed 001 (5.2.2): 268 start poses, 67 in each of the scenes A, B, C, D (world ids 0-3); "
        "A and D are the training scenes, B and C unseen in training; no goals",
        sensing="O1",
        world_seed_key=(),
        pool_size_key=(),
        goals=False,
    ),
    "indoor-explore-procedural-100": TestSetDefinition(
        env_id="navrl/IndoorExplore-v0",
        env_options={
            "world": {
                "scenes": [],
                "procedural_worlds": 100,
                "pool_size": 100,
                "procedural": {**INDOOR_PROCEDURAL, "seed": 3_000_001},
            }
        },
        worlds=100,
        cases_per_world=1,
        seed=3_000_001,
        description="100 unseen generated office plans (family mixed: corridor-rooms on even ids, hall-rooms on odd "
        "ones; world seed 3000001) x 1 start; no goals",
        sensing="O1",
        world_seed_key=("world", "procedural", "seed"),
        pool_size_key=("world", "pool_size"),
        goals=False,
    ),
    "indoor-explore-val": TestSetDefinition(
        env_id="navrl/IndoorExplore-v0",
        env_options={
            "world": {
                "scenes": ["A", "D"],
                "procedural_worlds": 8,
                "pool_size": 10,
                "procedural": {**INDOOR_PROCEDURAL, "seed": 2_000_001},
            }
        },
        worlds=10,
        cases_per_world=10,
        seed=2_000_001,
        description="validation set of navrl/IndoorExplore-v0 (model selection during training): 10 new starts in "
        "each training scene, A and D (world ids 0, 1), and 10 in each of 8 generated plans of world seed 2000001 "
        "(ids 2-9); never in the unseen scenes B and C, which the tables report; no goals",
        sensing="O1",
        purpose="validation",
        world_seed_key=("world", "procedural", "seed"),
        pool_size_key=("world", "pool_size"),
        goals=False,
    ),
    "lidar-nav-val": TestSetDefinition(
        env_id="navrl/LidarNav-v0",
        env_options={"world": {"seed": 2_000_002}},
        worlds=10,
        cases_per_world=10,
        seed=2_000_002,
        description="validation set of navrl/LidarNav-v0 (model selection during training): drawn as "
        "lidar-nav-100 from 10 other worlds x 10 starts, goal (0, 0)",
        sensing="range-10",
        purpose="validation",
        world_seed_key=("world", "seed"),
    ),
    "uav-goal-nav-100": TestSetDefinition(
        env_id="navrl/UAVGoalNav-v0",
        env_options={"preset": "randomized", "world": {"seed": 1_000_017}},
        worlds=100,
        cases_per_world=1,
        seed=1_000_017,
        description="seed 001 Task 1 randomized (issue 17): 100 unseen layouts of navrl/UAVGoalNav-v0 (one box "
        "obstacle of 1-2 m per world id, world seed 1000017) x 1 start/goal pair 4-9 m apart, the obstacle between "
        "them in most cases",
        sensing="state",
        world_seed_key=("world", "seed"),
        pool_size_key=(),
    ),
    "uav-goal-nav-val": TestSetDefinition(
        env_id="navrl/UAVGoalNav-v0",
        env_options={"preset": "randomized", "world": {"seed": 2_000_017}},
        worlds=50,
        cases_per_world=1,
        seed=2_000_017,
        description="validation set of navrl/UAVGoalNav-v0 (model selection during training): drawn as "
        "uav-goal-nav-100 from 50 other layouts (world seed 2000017) x 1 start/goal pair",
        sensing="state",
        purpose="validation",
        world_seed_key=("world", "seed"),
        pool_size_key=(),
    ),
    "uav-goal-nav-paper": TestSetDefinition(
        env_id="navrl/UAVGoalNav-v0",
        env_options={"preset": "paper"},
        worlds=1,
        cases_per_world=1,
        seed=17,
        description="seed 001 Task 1 as the seed flew it (issue 17): preset paper, its one fixed scene (start "
        "(0, 0) yaw 0, the 1.5 m cube at (2.5, 2.5), the target at (5, 5)); one case, deterministic",
        sensing="state",
        world_seed_key=(),
        pool_size_key=(),
    ),
    "waypoint-nav-3d-200": TestSetDefinition(
        env_id="navrl/WaypointNav3D-v0",
        env_options={
            "world": {"family": "office", "seed": 1_000_018, "worlds": 20, "pool_size": 20},
            "waypoints_per_episode": 1,
        },
        worlds=20,
        cases_per_world=10,
        seed=1_000_026,
        description="seed 004 local navigation (issue 18): 200 waypoints (20 invalid) of navrl/WaypointNav3D-v0, "
        "10 starts in each of 20 unseen office variants (1000018-1000037); one waypoint per case; the case seed is "
        "the first from 1000018 up whose draw has exactly 20 invalid waypoints",
        sensing="depth",
        world_seed_key=("world", "seed"),
        pool_size_key=("world", "pool_size"),
    ),
    "waypoint-nav-3d-1000": TestSetDefinition(
        env_id="navrl/WaypointNav3D-v0",
        env_options={
            "world": {"family": "office", "seed": 3_000_018, "worlds": 100, "pool_size": 100},
            "waypoints_per_episode": 1,
        },
        worlds=100,
        cases_per_world=10,
        seed=3_000_018,
        description="a larger reporting set of seed 004 local navigation (issue 18): drawn as waypoint-nav-3d-200 "
        "(invalid waypoints as the sampler draws them, not fixed), 10 starts in each of 100 other unseen office "
        "variants (3000018-3000117)",
        sensing="depth",
        world_seed_key=("world", "seed"),
        pool_size_key=("world", "pool_size"),
    ),
    "waypoint-nav-3d-val": TestSetDefinition(
        env_id="navrl/WaypointNav3D-v0",
        env_options={
            "world": {"family": "office", "seed": 2_000_018, "worlds": 10, "pool_size": 10},
            "waypoints_per_episode": 1,
        },
        worlds=10,
        cases_per_world=10,
        seed=2_000_018,
        description="validation set of navrl/WaypointNav3D-v0 (model selection during training): drawn as "
        "waypoint-nav-3d-200 from 10 other office variants (2000018-2000027) x 10 waypoints",
        sensing="depth",
        purpose="validation",
        world_seed_key=("world", "seed"),
        pool_size_key=("world", "pool_size"),
    ),
}

VALIDATION_SETS = {d.env_id: name for name, d in DEFINITIONS.items() if d.purpose == "validation"}
"""The validation set of each env: what training selects its kept model on by default."""


def generate_test_set(name: str) -> TestSet:
    """Draw the cases of shipped test set ``name`` with the env's own episode sampler."""
    return draw_test_set(name, name=name, command=f"navrl testset generate {name} --overwrite-shipped")


def draw_test_set(
    like: str,
    *,
    name: str | None = None,
    world_seed: int | None = None,
    case_seed: int | None = None,
    worlds: int | None = None,
    cases_per_world: int | None = None,
    purpose: str | None = None,
    command: str | None = None,
    out: str | Path = "PATH",
) -> TestSet:
    """A set drawn exactly as shipped set ``like`` is drawn, with other seeds and sizes.

    World ``w`` of the set is world id ``w`` of the env's world generator seeded ``world_seed``;
    its ``cases_per_world`` cases are the first episodes of a batch reset with seed
    ``case_seed + 1000 * w`` on that world. The world pool is sized to the set (at most
    :data:`MAX_POOL_SIZE` worlds at once). Unset arguments take ``like``'s values. ``command``
    defaults to the ``navrl testset generate`` line that redraws the set into ``out``.
    """
    import navrl

    d = _definition(like)
    world_seed = d.world_seed if world_seed is None else world_seed
    case_seed = d.seed if case_seed is None else case_seed
    worlds = d.worlds if worlds is None else worlds
    k = d.cases_per_world if cases_per_world is None else cases_per_world
    purpose = d.purpose if purpose is None else purpose
    for label, value, lo in (("world seed", world_seed, 0), ("case seed", case_seed, 0), ("worlds", worlds, 1),
                             ("cases per world", k, 1)):  # fmt: skip
        if value is None and label == "world seed":
            continue
        if not isinstance(value, int | np.integer) or isinstance(value, bool) or value < lo:
            raise ValueError(f"test set {label} must be an integer >= {lo}; got {value!r}")
    if purpose not in PURPOSES:
        raise ValueError(f"test set purpose must be one of {PURPOSES}; got {purpose!r}")
    if d.world_seed_key:
        options = _set(d.env_options, d.world_seed_key, int(world_seed))  # type: ignore[arg-type]
    elif world_seed is not None:
        raise ValueError(f"test set {like!r} runs fixed scenes: it takes no world seed; got {world_seed!r}")
    else:
        options = dict(d.env_options)
    if d.pool_size_key and d.pool_size_key[0] in options:
        options = _set(options, d.pool_size_key, min(int(worlds), MAX_POOL_SIZE))
    env: Any = navrl.make_vec(d.env_id, num_envs=int(k), sensing=d.sensing, **options)
    cases: list[TestCase] = []
    for world in range(int(worlds)):
        env.reset(seed=int(case_seed) + 1000 * world, options={"world": world})
        for i in range(int(k)):
            x, y, yaw = (round(float(v), 4) for v in env.pose[i])
            gx, gy = (round(float(v), 4) for v in env.goal[i])
            cases.append(TestCase(world=world, start=(x, y, yaw), goal=(gx, gy) if d.goals else None))
    env.close()
    name = name or f"{like}-like-w{world_seed}-c{case_seed}-{worlds}x{k}"
    if command is None:
        command = (
            f"navrl testset generate --like {like} --world-seed {world_seed} --case-seed {case_seed} "
            f"--worlds {worlds} --cases-per-world {k} --purpose {purpose} --set-name {name} --out {out}"
        )
    description = d.description if name == like else f"drawn like {like} ({d.description}) from other seeds"
    return TestSet(
        name=name,
        env_id=d.env_id,
        env_options=options,
        cases=tuple(cases),
        description=description,
        seed=int(case_seed),
        command=command,
        purpose=purpose,
    )


def selection_set(name: str, env_id: str, *, allow_test: bool = False) -> TestSet:
    """The set a training run selects its kept model on: ``"auto"`` is the env's validation set.

    Selecting on a test set is refused unless ``allow_test`` (``TrainConfig.select_on_test``): a
    model chosen by its score on the set it is reported on is optimistic by construction.
    """
    if name == "auto":
        if env_id not in VALIDATION_SETS:
            raise ValueError(f"no validation set is shipped for {env_id}; set eval_test_set to a test-set name or file")
        name = VALIDATION_SETS[env_id]
    test_set = load_test_set(name)
    if test_set.env_id != env_id:
        raise ValueError(f"evaluation set {test_set.name!r} belongs to {test_set.env_id}, not to {env_id}")
    if test_set.purpose != "validation" and not allow_test:
        raise ValueError(
            f"evaluation set {test_set.name!r} is a test set: selecting the kept model on it would report an "
            f"optimistic score. Use its validation set ({VALIDATION_SETS.get(env_id, 'none shipped')!r}, the "
            "default 'auto') or set select_on_test=true to select on it on purpose (recorded in the agent file)"
        )
    return test_set


def is_shipped_file(path: str | Path) -> bool:
    """Whether ``path`` is one of the package's shipped test-set files."""
    target = Path(path).resolve()
    return any(shipped_path(name).resolve() == target for name in DEFINITIONS)


def _definition(name: str) -> TestSetDefinition:
    if name not in DEFINITIONS:
        raise ValueError(f"unknown test set {name!r}; known: {', '.join(sorted(DEFINITIONS))}")
    return DEFINITIONS[name]


def _get(tree: dict[str, Any], key: tuple[str, ...]) -> Any:
    node: Any = tree
    for part in key:
        node = node[part]
    return node


def _set(tree: dict[str, Any], key: tuple[str, ...], value: Any) -> dict[str, Any]:
    """A copy of the nested dict ``tree`` with ``tree[key[0]][key[1]]... = value``."""
    out = dict(tree)
    head, *rest = key
    out[head] = _set(dict(tree.get(head, {})), tuple(rest), value) if rest else value
    return out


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
    import gymnasium as gym

    import navrl  # registers the envs

    if data["env_id"] not in gym.registry:
        raise fail(f"env_id {data['env_id']!r} is not a registered env; navrl's: {', '.join(navrl.ENV_IDS)}")
    cases = []
    for k, c in enumerate(data["cases"]):
        try:
            world = c["world"]
            start = tuple(float(v) for v in c["start"])
            goal = None if c.get("goal") is None else tuple(float(v) for v in c["goal"])
        except (KeyError, TypeError, ValueError, AttributeError):
            raise fail(f"case {k} must have 'world', 'start' [x, y, yaw] and 'goal' [x, y] (or none)") from None
        if not isinstance(world, int) or world < 0 or len(start) != 3 or (goal is not None and len(goal) != 2):
            raise fail(f"case {k} must have an integer world >= 0, a 3-value start and a 2-value goal (or none)")
        if not all(np.isfinite(start + (goal or ()))):
            raise fail(f"case {k} has a non-finite coordinate")
        cases.append(TestCase(world=world, start=start, goal=goal))
    if not cases:
        raise fail("it has no cases")
    if len({c.goal is None for c in cases}) > 1:
        raise fail("some cases have a goal and others none")
    purpose = data.get("purpose", "test")
    if purpose not in PURPOSES:
        raise fail(f"'purpose' must be one of {PURPOSES}; got {purpose!r}")
    if not isinstance(data.get("extra", {}), dict):
        raise fail("'extra' must be an object")
    return TestSet(
        name=data["name"],
        env_id=data["env_id"],
        env_options=data["env_options"],
        cases=tuple(cases),
        description=str(data.get("description", "")),
        seed=int(data.get("seed", 0)),
        command=str(data.get("command", "")),
        extra=dict(data.get("extra", {})),
        purpose=purpose,
    )
