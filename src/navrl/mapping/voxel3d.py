"""A 3D voxel map with exact visibility, fed by depth images (seed 004, §3.4 "Internal Map", §3.6), and its crop.

**States** (:data:`STATES`): unknown, visible (the seed's *free*: seen), visited, occupied, target, agent.
Each voxel of a robot's map holds four detection counters, for visible, visited, obstacle and target; a
voxel *has* a state once its counter reaches that state's threshold (``VoxelMapConfig.threshold_*``;
code: office 2 / 1 / 2 / 2, mazes 1), and keeps it for good: counters stop at their threshold and are
never cleared, so a seen voxel never returns to unknown (the seed's thresholds against noise, §3.4).
A voxel can hold several states at once (a seen voxel later found occupied); the one-hot crop shows one,
by precedence **agent > target > occupied > visited > visible > unknown** (the agent is the robot's own
voxel, in the crop only; a target is worth more than the obstacle it sits on; an obstacle stops the
planner, whatever else was recorded there).

**One update** (:meth:`VoxelMap3D.update`, per robot, in the seed code's order): the voxel of the robot's
position gets one *visited* detection; the depth image gets sampled at a ``detect_grid`` x
``detect_grid`` pixel grid (code: 8 x 8; pixel rows ``floor((k + 0.5) H / G)``, the same for columns),
and every sample nearer than ``min(obstacle_range_m, camera max range)`` is unprojected with the pinhole
model and gives its voxel one *obstacle* detection (§3.6); then every voxel the camera sees gets one
*visible* detection. The camera sits ``camera_forward_m`` ahead of the robot (code: 0.46 m), level, along
its yaw. Unprojection follows :mod:`navrl.sensors.camera`: pixel (i, j) looks along ``(1, l_j, t_i)`` in
FLU with ``l_j = (W / 2 - j - 0.5) / f``, ``t_i = (H / 2 - i - 0.5) / f``, ``f = W / (2 tan(hfov / 2))``,
and depth is the distance to the image plane, so the point is ``camera + d R(yaw) (1, l_j, t_i)``; it is
binned 1 mm further along its ray (:data:`~navrl.mapping.voxel3d_kernels.SURFACE_DEPTH_M`), inside the
surface it hit, as the 2D map does. Target detections come from :meth:`VoxelMap3D.add_detections`
(object detection is a later part); the mazes' ground-truth walls enter the same way, as obstacles.

**Visibility, exact** where the seed approximates occlusion by angular cones: a voxel is seen when its
centre lies in the view pyramid (forward distance f > 0, |left| <= f tan(hfov / 2), |up| <= f tan(vfov / 2),
boundaries included) within ``vision_range_m`` of the camera, and the segment from the camera to that
centre crosses no voxel the map believes occupied (obstacle counter at threshold, before this update's
visible detections), found by a 3D Amanatides & Woo traversal per frustum voxel. The camera's own voxel
and the end voxel never block (the drone's voxel may hold the wall beside it; an occupied voxel in view
is seen, its face is what the camera sees). Ties: a centre exactly on a pyramid plane or the range sphere
counts as inside; a segment through a voxel edge or corner exactly takes one of the voxels around it.
Both have measure zero for real poses; the tests allow them (and the reference's own sampling misses).
The candidates are the voxels in the box around the pyramid's horizontal sector (radius ``vision_range_m``,
``yaw +- hfov / 2``) and its height reach (``+- range sin(vfov / 2)``); voxels already seen are skipped, so
a map costs less as it fills. One numba kernel updates every robot.

**Storage.** The seed's map grows as the drone explores; here every robot owns a fixed array of
``extent_xy_m`` x ``z_range_m`` (``cells[i, iz, iy, ix]``, row = y, voxel (ix, iy, iz) covering
``[x0 + ix c, x0 + (ix + 1) c) x [y0 + iy c, ...) x [z0 + iz c_z, ...)``) with a per-robot origin offset
(``origin_m[i]`` = (x0, y0, z0)): centred on the world's bounds when the world source gives them (the
voxels aligned with its corner), else on the robot's start. The seed's map grows when the drone comes
within ``border_m`` (code: 15 m) of its edge; a robot that comes that close to the fixed array's edge, or
leaves ``z_range_m``, would need a larger map than ``extent_xy_m`` and raises ``ValueError``.

**Crop** (:meth:`VoxelMap3D.crop`): uint8 one-hot ``(S * crop_z, crop_xy, crop_xy)``, channel
``s * crop_z + layer`` for state ``s`` of ``crop_states`` and z layer ``layer`` (0 lowest), centred on the
robot's voxel, north up (row 0 is +y, column 0 is -x, the world axes the seed's code slices). Outside the
map reads unknown; the centre voxel reads agent (or, without an agent channel, what the map holds there);
a voxel whose state has no channel is all-zero. The code's crops are even (32 x 32, 24 x 24): with an even
side the robot cannot sit in the middle (the code puts it at index 16 of 32, 16 voxels on its -x / -y side
and 15 on the other), an asymmetry a policy must learn; here the side is odd (33 x 33 x 3, 25 x 25 x 1),
and the code's crop is ``crop[..., 1:, :32]`` of it (voxels -16 .. +15 around the robot; rows run from +y
to -y).

**Counts** (cheap: kept by the kernel as voxels change): :attr:`VoxelMap3D.seen` (N,) voxels visible,
:attr:`VoxelMap3D.newly_seen` (N,) voxels that became visible in the robot's last update (the exploration
reward's "newly seen cells"), ``known`` = voxels in any state times the voxel volume [m^3].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Map
from navrl.core.config import check_range
from navrl.mapping.voxel3d_kernels import (
    KNOWN,
    OBSTACLE,
    TARGET,
    VISIBLE,
    VISITED,
    add_points,
    crop_maps,
    integrate_views,
)
from navrl.sensors.camera import DepthCamera

STATES = ("unknown", "visible", "visited", "occupied", "target", "agent")
"""The states of the crop, in their code order (precedence: agent > target > occupied > visited > visible)."""
DETECTIONS = {"visible": VISIBLE, "visited": VISITED, "obstacle": OBSTACLE, "target": TARGET}
"""Detection kinds and their counter index."""
MAX_THRESHOLD = 15
"""Counters are 4 bits: thresholds lie in [1, 15] (the seed's code caps its counts at 20 and uses 1 or 2)."""
MAX_VOXELS = 1 << 22
"""Voxels per robot at most (4 M: 8 MB per robot)."""


def _odd(name: str, value: Any, high: int) -> None:
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or not 1 <= value <= high or value % 2 == 0:
        raise ValueError(f"{name} must be an odd integer in [1, {high}]; got {value!r}")


@dataclass(frozen=True)
class VoxelMapConfig:
    """Voxels, vision, thresholds, crop and extent of the voxel map (defaults: the seed code's office)."""

    cell_xy_m: float = 0.7
    """Horizontal voxel side [m], in (0, 10] (code: office 0.7, mazes 1)."""
    cell_z_m: float = 0.35
    """Vertical voxel side [m], in (0, 10] (code: office 0.35, mazes 1)."""
    vision_range_m: float = 3.0
    """Distance from the camera within which voxel centres are seen [m], in (0, 50] (code: office 3, mazes 8)."""
    hfov_rad: float = 1.57
    """Horizontal field of view of the vision pyramid [rad], in (0, pi) (code: 1.57)."""
    vfov_rad: float = 1.57
    """Vertical field of view of the vision pyramid [rad], in (0, pi) (code: 1.57, the same angle)."""
    threshold_visible: int = 2
    """Detections before a voxel is visible (seen), in [1, 15] (code: office 2, mazes 1)."""
    threshold_visited: int = 1
    """Updates with the robot in a voxel before it is visited, in [1, 15] (code: 1)."""
    threshold_obstacle: int = 2
    """Depth points in a voxel before it is occupied, in [1, 15] (code: office 2, mazes 1)."""
    threshold_target: int = 2
    """Target detections in a voxel before it is a target, in [1, 15] (code: office 2, mazes 1)."""
    crop_xy: int = 33
    """Horizontal side of the crop [voxels], odd, in [1, 255] (code: 32 x 32, even; module docstring)."""
    crop_z: int = 3
    """Layers of the crop [voxels], odd, in [1, 63] (code: office 3, mazes 1)."""
    crop_states: tuple[str, ...] = STATES
    """States the crop has channels for, a subset of :data:`STATES` in any order (WaypointExplore-v0 observes
    visible, visited, occupied); a voxel in another state is all-zero."""
    border_m: float = 15.0
    """The robot must stay this far inside its map's horizontal edge [m], in [vision_range_m, 1000] (code: the
    15 m buffer at which its map grows); nearer raises ``ValueError`` (the map would outgrow extent_xy_m)."""
    extent_xy_m: tuple[float, float] = (56.0, 42.0)
    """Maximum (x, y) size of every robot's map [m], each at least 2 border_m + one voxel (rounded up to whole
    voxels). Office: 56 x 42 m holds a 26 x 12 m room and the border; mazes: 90 x 90 m holds 60 x 60 m."""
    z_range_m: tuple[float, float] = (-0.35, 3.5)
    """(z_min, z_max) of every robot's map [m] (rounded up to whole voxels); the robot must stay inside. Start
    it one voxel below the floor (z = 0), so floor points, binned just below it, stay in the map."""
    camera_forward_m: float = 0.46
    """The camera sits this far ahead of the robot's position [m], in [0, 5] (code: 0.46 in AirSim; 0 for the
    toy mazes). The depth images must be rendered from there (see :class:`VoxelMap3D`)."""
    detect_grid: int = 8
    """Depth pixels sampled per image side for obstacle detection, in [1, 512] (code: 8 x 8)."""
    obstacle_range_m: float = 10.0
    """Depth samples nearer than this become obstacle detections [m], in (0, 100] (the depth cap, code: 10 m;
    the camera's own range caps it too, since farther pixels are no return)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.cell_xy_m", self.cell_xy_m, 0.0, 10.0, low_open=True)
        check_range(f"{name}.cell_z_m", self.cell_z_m, 0.0, 10.0, low_open=True)
        check_range(f"{name}.vision_range_m", self.vision_range_m, 0.0, 50.0, low_open=True)
        check_range(f"{name}.hfov_rad", self.hfov_rad, 0.0, math.pi, low_open=True, high_open=True)
        check_range(f"{name}.vfov_rad", self.vfov_rad, 0.0, math.pi, low_open=True, high_open=True)
        for field in ("threshold_visible", "threshold_visited", "threshold_obstacle", "threshold_target"):
            v = getattr(self, field)
            if not isinstance(v, int | np.integer) or isinstance(v, bool) or not 1 <= v <= MAX_THRESHOLD:
                raise ValueError(f"{name}.{field} must be an integer in [1, {MAX_THRESHOLD}]; got {v!r}")
        _odd(f"{name}.crop_xy", self.crop_xy, 255)
        _odd(f"{name}.crop_z", self.crop_z, 63)
        s = self.crop_states
        if not isinstance(s, tuple | list) or not s or len(set(s)) != len(s) or not set(s) <= set(STATES):
            raise ValueError(f"{name}.crop_states must be distinct states of {STATES}; got {s!r}")
        check_range(f"{name}.border_m", self.border_m, self.vision_range_m, 1000.0)
        e = self.extent_xy_m
        low = 2.0 * self.border_m + self.cell_xy_m
        if not (isinstance(e, tuple | list) and len(e) == 2 and all(isinstance(v, int | float) for v in e)) or not all(
            math.isfinite(v) and v >= low for v in e
        ):
            raise ValueError(
                f"{name}.extent_xy_m must be a pair (x, y), each >= 2 border_m + cell_xy_m = {low:g}; got {e!r}"
            )
        z = self.z_range_m
        if not (isinstance(z, tuple | list) and len(z) == 2 and all(isinstance(v, int | float) for v in z)) or not (
            math.isfinite(z[0]) and math.isfinite(z[1]) and z[0] < z[1]
        ):
            raise ValueError(f"{name}.z_range_m must be a pair (z_min, z_max) with z_min < z_max; got {z!r}")
        if self.voxels > MAX_VOXELS:
            raise ValueError(
                f"{name}.extent_xy_m {e!r} with z_range_m {z!r} holds {self.voxels:,} voxels per robot; "
                f"at most {MAX_VOXELS:,}"
            )
        check_range(f"{name}.camera_forward_m", self.camera_forward_m, 0.0, 5.0)
        if (
            not isinstance(self.detect_grid, int | np.integer)
            or isinstance(self.detect_grid, bool)
            or not 1 <= self.detect_grid <= 512
        ):
            raise ValueError(f"{name}.detect_grid must be an integer in [1, 512]; got {self.detect_grid!r}")
        check_range(f"{name}.obstacle_range_m", self.obstacle_range_m, 0.0, 100.0, low_open=True)

    @classmethod
    def office(cls, **overrides: Any) -> VoxelMapConfig:
        """The seed code's office (*Viktoria*) settings: 0.7 x 0.7 x 0.35 m, range 3 m, thresholds 2 / 1 / 2 / 2."""
        return replace(cls(), **overrides)

    @classmethod
    def maze(cls, **overrides: Any) -> VoxelMapConfig:
        """The seed code's toy mazes: 1 m voxels, range 8 m, thresholds 1, crop 25 x 25 x 1 (code: 24 x 24 x 1),
        a 90 x 90 m map (60 x 60 m mazes and the 15 m border), layers floor [-1, 0), flight [0, 1), ceiling [1, 2)."""
        base = cls(
            cell_xy_m=1.0,
            cell_z_m=1.0,
            vision_range_m=8.0,
            threshold_visible=1,
            threshold_visited=1,
            threshold_obstacle=1,
            threshold_target=1,
            crop_xy=25,
            crop_z=1,
            extent_xy_m=(90.0, 90.0),
            z_range_m=(-1.0, 2.0),
            camera_forward_m=0.0,
        )
        return replace(base, **overrides)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(Z, Y, X) voxels of one robot's map."""
        nz = math.ceil((self.z_range_m[1] - self.z_range_m[0]) / self.cell_z_m - 1e-9)
        ny = math.ceil(self.extent_xy_m[1] / self.cell_xy_m - 1e-9)
        nx = math.ceil(self.extent_xy_m[0] / self.cell_xy_m - 1e-9)
        return nz, ny, nx

    @property
    def voxels(self) -> int:
        nz, ny, nx = self.shape
        return nz * ny * nx

    @property
    def thresholds(self) -> NDArray[np.int64]:
        """(4,) thresholds of visible, visited, obstacle, target (the counters' order)."""
        return np.array(
            [self.threshold_visible, self.threshold_visited, self.threshold_obstacle, self.threshold_target], np.int64
        )

    @property
    def voxel_m3(self) -> float:
        return self.cell_xy_m * self.cell_xy_m * self.cell_z_m


class VoxelMap3D(Map):
    """The voxel map of every robot, fed by ``camera``'s depth images when given (module docstring).

    ``cells`` (N, Z, Y, X) uint16 holds the four 4-bit detection counters of every voxel (visible in bits
    0-3, visited 4-7, obstacle 8-11, target 12-15); ``origin_m`` (N, 3) the corner of voxel [0, 0, 0].
    Without a camera only visibility and visits are integrated (the toy mazes, whose walls are given as
    obstacle detections at reset). navrl's :class:`~navrl.sensors.camera.DepthCamera` renders at the
    robot's pose: with it, ``camera_forward_m`` must equal its ``config.forward_m`` (0 when it has none),
    so the images are unprojected from where they were rendered.

    The env-free methods (:meth:`allocate`, :meth:`clear`, :meth:`integrate`, :meth:`add_detections`,
    :meth:`crop_rows`) take robot poses (x, y, yaw, z) directly; the :class:`~navrl.core.parts.Map` hooks
    call them with ``env.state``.
    """

    def __init__(self, config: VoxelMapConfig, camera: DepthCamera | None = None, name: str = "voxel_map") -> None:
        self.config = config
        self.camera = camera
        self.name = name
        self.cells = np.zeros((0, *config.shape), np.uint16)
        """(N, Z, Y, X) detection counters of every voxel of every robot's map (class docstring)."""
        self.origin_m = np.zeros((0, 3))
        """(N, 3) world (x, y, z) of the corner of voxel [0, 0, 0] of each robot's map [m]."""
        self.counts = np.zeros((0, 5), np.int64)
        """(N, 5) voxels visible, visited, occupied, target and known (any state) per robot."""
        self.newly_seen = np.zeros(0, np.int64)
        """(N,) voxels that became visible in each robot's last update (reset: its first view)."""
        self._thr = config.thresholds
        self._bounds: tuple[float, float, float, float] | None = None
        self._all = np.zeros(0, np.int64)
        channel_of = np.full(len(STATES), -1, np.int64)
        for ch, state in enumerate(config.crop_states):
            channel_of[STATES.index(state)] = ch
        self._channel_of = channel_of
        self._pixels: tuple[NDArray[Any], ...] | None = None

    # ------------------------------------------------------------------ env-free core
    def allocate(self, n: int, bounds_m: tuple[float, float, float, float] | None = None) -> None:
        """Allocate the maps of ``n`` robots; ``bounds_m`` (x0, y0, x1, y1) of the world centres them (None:
        each map is centred on its robot's start at :meth:`clear`)."""
        c = self.config
        if bounds_m is not None:
            x0, y0, x1, y1 = (float(v) for v in bounds_m)
            if not x1 > x0 or not y1 > y0:
                bounds_m = None  # a source without bounds
            else:
                need = (x1 - x0 + 2.0 * c.border_m, y1 - y0 + 2.0 * c.border_m)
                _, ny, nx = c.shape
                if need[0] > nx * c.cell_xy_m + 1e-9 or need[1] > ny * c.cell_xy_m + 1e-9:
                    raise ValueError(
                        f"VoxelMapConfig.extent_xy_m must hold the world ({x1 - x0:g} x {y1 - y0:g} m) and border_m = "
                        f"{c.border_m:g} m on each side, at least ({need[0]:g}, {need[1]:g}); got {c.extent_xy_m!r}"
                    )
        self._bounds = None if bounds_m is None else tuple(float(v) for v in bounds_m)  # type: ignore[assignment]
        self.cells = np.zeros((n, *c.shape), np.uint16)
        self.origin_m = np.zeros((n, 3))
        self.counts = np.zeros((n, 5), np.int64)
        self.newly_seen = np.zeros(n, np.int64)
        self._all = np.arange(n, dtype=np.int64)

    def clear(self, rows: NDArray[np.int64], pose: NDArray[np.float64]) -> None:
        """Empty the maps of ``rows`` and place their origins (class docstring); ``pose`` (N, 4) x, y, yaw, z."""
        c = self.config
        rows = np.asarray(rows, np.int64)
        _, ny, nx = c.shape
        self.cells[rows] = 0
        self.counts[rows] = 0
        self.newly_seen[rows] = 0
        self.origin_m[rows, 2] = c.z_range_m[0]
        if self._bounds is not None:  # the world's bounds centred, voxels aligned with its corner
            x0, y0, x1, y1 = self._bounds
            kx = math.floor((nx * c.cell_xy_m - (x1 - x0)) / 2.0 / c.cell_xy_m + 1e-9)
            ky = math.floor((ny * c.cell_xy_m - (y1 - y0)) / 2.0 / c.cell_xy_m + 1e-9)
            self.origin_m[rows, 0] = x0 - kx * c.cell_xy_m
            self.origin_m[rows, 1] = y0 - ky * c.cell_xy_m
        else:  # centred on the start, on the world's voxel lattice through (0, 0)
            p = np.asarray(pose, np.float64)[rows]
            self.origin_m[rows, 0] = (np.floor(p[:, 0] / c.cell_xy_m) - nx // 2) * c.cell_xy_m
            self.origin_m[rows, 1] = (np.floor(p[:, 1] / c.cell_xy_m) - ny // 2) * c.cell_xy_m

    def check_inside(self, rows: NDArray[np.int64], pose: NDArray[np.float64]) -> None:
        """Raise ``ValueError`` when a robot of ``rows`` at ``pose`` (x, y, yaw, z) comes within ``border_m`` of
        its map's horizontal edge or leaves ``z_range_m``: the seed's map would grow past ``extent_xy_m``."""
        c = self.config
        nz, ny, nx = c.shape
        p, o = np.asarray(pose, np.float64)[rows], self.origin_m[rows]
        b = c.border_m - 1e-9
        rx, ry, rz = p[:, 0] - o[:, 0], p[:, 1] - o[:, 1], p[:, 3] - o[:, 2]
        bad = (rx < b) | (rx > nx * c.cell_xy_m - b) | (ry < b) | (ry > ny * c.cell_xy_m - b)
        bad |= (rz < 0.0) | (rz >= nz * c.cell_z_m) | ~np.isfinite(p).all(axis=1)
        if bad.any():
            k = int(np.argmax(bad))
            i, (x, y, _, z) = int(rows[k]), p[k]
            lo, hi = o[k, :2], o[k, :2] + (nx * c.cell_xy_m, ny * c.cell_xy_m)
            raise ValueError(
                f"VoxelMapConfig.extent_xy_m = {c.extent_xy_m!r} is too small: robot {i} at "
                f"({x:.3f}, {y:.3f}, {z:.3f}) "
                f"comes within border_m = {c.border_m:g} m of its map [{lo[0]:g}, {hi[0]:g}] x [{lo[1]:g}, {hi[1]:g}] "
                f"or leaves z_range_m = {c.z_range_m!r}, where the seed's map would grow"
            )

    def _camera_pixels(self) -> tuple[NDArray[Any], ...]:
        """The sampled pixels (rows, columns) and their ray tangents (left, up), from the camera's intrinsics."""
        if self._pixels is None:
            assert self.camera is not None
            cc = self.camera.config
            g = self.config.detect_grid
            ri = np.unique(
                np.floor((np.arange(min(g, cc.height)) + 0.5) * cc.height / min(g, cc.height)).astype(np.int64)
            )
            cj = np.unique(np.floor((np.arange(min(g, cc.width)) + 0.5) * cc.width / min(g, cc.width)).astype(np.int64))
            ii, jj = np.meshgrid(ri, cj, indexing="ij")
            f = cc.width / (2.0 * math.tan(0.5 * math.radians(cc.hfov_deg)))  # f = W / (2 tan(FOV / 2)) [px]
            left = (0.5 * cc.width - jj.ravel() - 0.5) / f
            up = (0.5 * cc.height - ii.ravel() - 0.5) / f
            self._pixels = (ii.ravel().copy(), jj.ravel().copy(), left, up)
        return self._pixels

    def integrate(
        self, rows: NDArray[np.int64], pose: NDArray[np.float64], depth: NDArray[np.float32] | None = None
    ) -> None:
        """One update of ``rows`` (module docstring) at robot poses ``pose`` (N, 4: x, y, yaw, z), with the depth
        images ``depth`` (N, H, W) of :attr:`camera` (None: no obstacle detection); sets :attr:`newly_seen`."""
        rows = np.asarray(rows, np.int64)
        if rows.size == 0:
            return
        c = self.config
        pose = np.ascontiguousarray(pose, np.float64)
        self.check_inside(rows, pose)
        before = self.counts[rows, VISIBLE].copy()
        if depth is None or self.camera is None:
            img = np.zeros((0, 0, 0), np.float32)
            pix: tuple[NDArray[Any], ...] = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0), np.zeros(0))
            cap = 0.0
        else:
            img, pix = np.ascontiguousarray(depth, np.float32), self._camera_pixels()
            cap = min(c.obstacle_range_m, self.camera.config.max_range_m)
        tan_h, tan_v = math.tan(0.5 * c.hfov_rad), math.tan(0.5 * c.vfov_rad)
        maps = self.cells, self.origin_m, c.cell_xy_m, c.cell_z_m, self._thr
        view = c.camera_forward_m, tan_h, tan_v, c.vision_range_m
        integrate_views(*maps, rows, pose, *view, img, *pix, cap, self.counts)
        self.newly_seen[rows] = self.counts[rows, VISIBLE] - before

    def add_detections(
        self, kind: str, rows: NDArray[np.int64], points: NDArray[np.float64], valid: NDArray[np.bool_] | None = None
    ) -> None:
        """One detection of ``kind`` ("obstacle", "target", "visible" or "visited") in the voxel of each world
        point ``points[k, m]`` (x, y, z) of robot ``rows[k]`` where ``valid[k, m]`` (None: all); points outside
        the map are dropped. Target detections (object detection, issue 19) and ground-truth walls enter here."""
        if kind not in DETECTIONS:
            raise ValueError(f"VoxelMap3D.add_detections kind must be one of {tuple(DETECTIONS)}; got {kind!r}")
        rows = np.asarray(rows, np.int64)
        pts = np.ascontiguousarray(points, np.float64)
        if pts.ndim != 3 or pts.shape[0] != rows.size or pts.shape[2] != 3:
            raise ValueError(f"VoxelMap3D.add_detections points must be (rows, M, 3); got {pts.shape}")
        ok = (
            np.isfinite(pts).all(axis=2)
            if valid is None
            else np.asarray(valid, np.bool_) & np.isfinite(pts).all(axis=2)
        )
        ok = np.ascontiguousarray(np.broadcast_to(ok, pts.shape[:2]))
        add_points(
            self.cells,
            self.origin_m,
            self.config.cell_xy_m,
            self.config.cell_z_m,
            self._thr,
            rows,
            DETECTIONS[kind],
            pts,
            ok,
            self.counts,
        )

    def crop_rows(self, rows: NDArray[np.int64], pose: NDArray[np.float64]) -> NDArray[np.uint8]:
        """(len(rows), S * crop_z, crop_xy, crop_xy) uint8 one-hot crops around robot poses ``pose`` (N, 4)."""
        c = self.config
        rows = np.asarray(rows, np.int64)
        out = np.empty((len(rows), len(c.crop_states) * c.crop_z, c.crop_xy, c.crop_xy), np.uint8)
        pose = np.ascontiguousarray(pose, np.float64)
        crop_maps(
            self.cells, self.origin_m, c.cell_xy_m, c.cell_z_m, self._thr, rows, pose, self._channel_of, c.crop_z, out
        )
        return out

    def has_state(self, state: str, row: int | np.integer[Any]) -> NDArray[np.bool_]:
        """(Z, Y, X) whether each voxel of robot ``row``'s map has detection state ``state`` (a key of
        :data:`DETECTIONS`; "occupied" names "obstacle"); states overlap, unlike the crop's."""
        k = DETECTIONS["obstacle" if state == "occupied" else state]
        return ((self.cells[row] >> (4 * k)) & 15) == self._thr[k]

    @property
    def seen(self) -> NDArray[np.int64]:
        """(N,) voxels visible (seen) per robot."""
        return self.counts[:, VISIBLE]

    # ------------------------------------------------------------------ the Map part
    def _env_pose(self, env: ComposedEnv) -> NDArray[np.float64]:
        st = env.state
        return np.ascontiguousarray(np.column_stack([st.pose, st.z]), np.float64)

    def bind(self, env: ComposedEnv) -> None:
        if self.camera is not None:
            forward = float(getattr(self.camera.config, "forward_m", 0.0))
            if abs(forward - self.config.camera_forward_m) > 1e-9:
                raise ValueError(
                    f"VoxelMapConfig.camera_forward_m must equal the depth camera's mount offset ({forward:g} m: "
                    f"its images are rendered there); got {self.config.camera_forward_m!r}"
                )
        bounds = getattr(env.worlds, "bounds_m", None)
        self.allocate(env.num_envs, None if bounds is None else tuple(bounds))

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        rows = np.asarray(rows, np.int64)
        pose = self._env_pose(env)
        self.clear(rows, pose)
        self.integrate(rows, pose, None if self.camera is None else self.camera.depth)

    def update(self, env: ComposedEnv) -> None:
        self.integrate(self._all, self._env_pose(env), None if self.camera is None else self.camera.depth)

    def known(self, env: ComposedEnv) -> NDArray[np.float64]:
        """(N,) known volume [m^3]: voxels in any state times the voxel volume."""
        return self.counts[:, KNOWN].astype(np.float64) * self.config.voxel_m3

    def crop_space(self, env: ComposedEnv) -> gym.spaces.Box:
        c = self.config
        return gym.spaces.Box(0, 1, (len(c.crop_states) * c.crop_z, c.crop_xy, c.crop_xy), np.uint8)

    def crop(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.uint8]:
        return self.crop_rows(self._all if rows is None else np.asarray(rows, np.int64), self._env_pose(env))

    def planner_info(self, env: ComposedEnv) -> dict[str, Any]:
        """``{name}_cells`` (N, Z, Y, X) the detection counters (class docstring; what the robot knows, not
        privileged); ``{name}_thresholds`` (4,); ``{name}_origin_m`` (N, 3); ``{name}_cell_m`` (xy, z)."""
        c = self.config
        return {
            f"{self.name}_cells": self.cells,
            f"{self.name}_thresholds": self._thr,
            f"{self.name}_origin_m": self.origin_m,
            f"{self.name}_cell_m": (c.cell_xy_m, c.cell_z_m),
        }
