"""A pool of terrain worlds shared by a batch of robots (DESIGN.md, "The batched core").

The pool has ``size`` *slots*. A robot starting an episode picks a slot (from its own random
generator); the world in a slot is a deterministic function of the config and the batch step
counter, never of other robots, so every row of a batch sees the same worlds a single env would.

World ids: generation ``g`` of slot ``k`` holds world ``k + size * g``; world ``w`` is generated
from ``SeedSequence([seed, w])``. With ``refresh_every_steps = R`` the generation of slot ``k`` at
batch step ``t`` is ``floor((t + k * R / size) / R)``: the slots are refreshed in turn, one every
``R / size`` steps, so the pool changes gradually. Robots keep the world they started on: each slot
owns two physical heightmaps and alternates between them, which is safe because ``R`` must be at
least the episode length. Worlds asked for by id (test sets) live in ``size`` further heightmaps
that are recycled least recently used first. Heightmaps are allocated once (lazily, by the OS)
and generated on first use, so memory is bounded by ``3 * size`` maps whatever the batch size.
"""

from __future__ import annotations

import mmap
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_int, check_memory, check_range
from navrl.worlds.generators import TerrainConfig, generate_terrain
from navrl.worlds.terrain import HeightmapStack, Terrain


@dataclass(frozen=True)
class WorldPoolConfig:
    """How many worlds a batch shares and how often they change."""

    size: int = 4
    """Number of slots (distinct worlds in use at once)."""
    refresh_every_steps: int = 0
    """Each slot gets a new world every this many batch steps; 0 never refreshes."""
    seed: int = 0
    """Seed of the worlds (independent of the episode seed, so test sets can name worlds)."""

    def __post_init__(self) -> None:
        check_int("WorldPoolConfig.size", self.size, 1, 1024)  # a bool or 10**400 named in one short line
        check_int("WorldPoolConfig.refresh_every_steps", self.refresh_every_steps, 0)
        check_range("WorldPoolConfig.seed", self.seed, 0, 2**63 - 1)


class WorldPool:
    """Physical storage and the slot schedule; see the module docstring."""

    def __init__(self, terrain: TerrainConfig, config: WorldPoolConfig, max_episode_steps: int) -> None:
        if config.refresh_every_steps and config.refresh_every_steps < max_episode_steps:
            raise ValueError(
                "WorldPoolConfig.refresh_every_steps must be 0 or at least max_episode_steps "
                f"({max_episode_steps}) so that no world changes under a running episode; "
                f"got {config.refresh_every_steps}"
            )
        self.terrain_config = terrain
        self.config = config
        n = terrain.grid_points
        check_memory(
            f"WorldPoolConfig.size={config.size} and TerrainConfig.size_m={terrain.size_m!r}, "
            f"cell_m={terrain.cell_m!r} ({n} x {n} points)",
            3 * config.size * terrain.memory_bytes,
            f"the pool's 3 x {config.size} heightmaps",
        )
        self.cell_m = terrain.cell_m
        self.inv_cell = 1.0 / terrain.cell_m
        self.origin = (0.0, 0.0)
        self.size_m = (n - 1) * terrain.cell_m
        self.stack = _allocate_stack((3 * config.size, n, n))
        self._world_of = np.full(3 * config.size, -1, np.int64)
        self._explicit: OrderedDict[int, int] = OrderedDict()  # world id -> physical index

    def generation(self, slot: int, step: int) -> int:
        r = self.config.refresh_every_steps
        return 0 if r == 0 else (step + slot * r // self.config.size) // r

    def world_id(self, slot: int, step: int) -> int:
        return slot + self.config.size * self.generation(slot, step)

    def acquire_slot(self, slot: int, step: int) -> int:
        """Physical index of the world in ``slot`` at batch ``step``, generated if needed."""
        if not 0 <= slot < self.config.size:
            raise ValueError(f"world slot must be in [0, {self.config.size}); got {slot}")
        g = self.generation(slot, step)
        phys = 2 * slot + g % 2
        self._ensure(phys, slot + self.config.size * g)
        return phys

    def acquire_world(self, world_id: int, in_use: NDArray[np.int64]) -> int:
        """Physical index of world ``world_id`` (any id >= 0), kept among the explicit worlds.

        ``in_use`` holds the physical indices robots stand on; those are never recycled.
        """
        if not isinstance(world_id, int | np.integer) or world_id < 0:
            raise ValueError(f"world id must be an integer >= 0; got {world_id!r}")
        world_id = int(world_id)
        if world_id in self._explicit:
            self._explicit.move_to_end(world_id)
            return self._explicit[world_id]
        base = 2 * self.config.size
        free = [p for p in range(base, base + self.config.size) if p not in self._explicit.values()]
        if not free:
            busy = set(in_use.tolist())
            victims = [w for w, p in self._explicit.items() if p not in busy]
            if not victims:
                raise RuntimeError(
                    f"more than {self.config.size} explicit worlds in use at once; raise WorldPoolConfig.size"
                )
            free = [self._explicit.pop(victims[0])]
        phys = free[0]
        self._ensure(phys, world_id)
        self._explicit[world_id] = phys
        return phys

    def world_id_at(self, phys: int) -> int:
        return int(self._world_of[phys])

    @property
    def heightmaps(self) -> HeightmapStack:
        """The stack and its grid, the first arguments of every terrain kernel (``kernel(*pool.heightmaps, ...)``)."""
        return HeightmapStack(self.stack, self.inv_cell, self.origin[0], self.origin[1])

    def terrain(self, phys: int) -> Terrain:
        """The world at physical index ``phys`` as a :class:`Terrain` (a view, no copy)."""
        return Terrain(self.stack[phys], self.cell_m, self.origin)

    def __getstate__(self) -> dict[str, object]:
        # Worlds are a pure function of their id: pickle the ids, not hundreds of MB of heights.
        state = self.__dict__.copy()
        state["stack"] = None
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        n = self.terrain_config.grid_points
        self.stack = _allocate_stack((3 * self.config.size, n, n))
        ids = self._world_of.copy()
        self._world_of[:] = -1
        for phys, world_id in enumerate(ids):
            if world_id >= 0:
                self._ensure(phys, int(world_id))

    def _ensure(self, phys: int, world_id: int) -> None:
        if self._world_of[phys] != world_id:
            rng = np.random.default_rng(np.random.SeedSequence([self.config.seed, world_id]))
            self.stack[phys] = generate_terrain(self.terrain_config, rng).heights
            self._world_of[phys] = world_id


def _allocate_stack(shape: tuple[int, int, int]) -> NDArray[np.float32]:
    """Zeroed float32 storage whose pages the OS maps only when a world is written into them.

    On Linux the mapping asks for transparent huge pages: robots sample their worlds at random
    places, and 2 MB pages cut the TLB misses of the elevation patch (about 10 to 30 % faster).
    """
    nbytes = int(np.prod(shape)) * 4
    if nbytes == 0 or not hasattr(mmap, "MADV_HUGEPAGE"):
        return np.zeros(shape, np.float32)
    buffer = mmap.mmap(-1, nbytes, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)
    try:
        buffer.madvise(mmap.MADV_HUGEPAGE)
    except OSError:  # kernels without transparent huge pages
        pass
    return np.frombuffer(buffer, np.float32).reshape(shape)
