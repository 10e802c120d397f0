"""A pinhole depth + semantic camera ray-cast against 2.5D floor plans (seed 001, §3.3.2 and §4.2.2).

The camera is level at the drone's pose (x, y, yaw) and height z, looking along the heading.
Pixel (i, j) of an ``height x width`` image (row 0 at the top, column 0 on the left) looks along
``(1, l_j, t_i)`` in the body frame (FLU), with ``l_j = (width / 2 - j - 0.5) / f`` and
``t_i = (height / 2 - i - 0.5) / f``: square pixels, one focal length ``f = (width / 2) /
tan(hfov / 2)`` [px], the vertical field of view following from the aspect. Its **depth** is the
distance from the image plane along the optical axis (what Isaac Lab's ``distance_to_image_plane``
gives), so a wall facing the camera at distance d reads d on every pixel; hits farther than
``max_range_m`` (and pixels that see nothing) read ``max_range_m`` and count as no return
(:attr:`DepthCamera.valid`). Its **label** is the semantic class of what the pixel sees: the
label of the plan cell it hits, the floor or ceiling class where it ends on z = 0 or
z = ceiling, and :data:`NO_LABEL` where nothing lies within range.

World model (the floor-plan contract of :mod:`navrl.worlds`): a stack of 2.5D plans on a render
grid, ``heights[p, iy, ix]`` the top [m] of a solid box from z = 0 standing in cell (ix, iy)
(0 = bare floor, walls reach the ceiling), ``labels[p, iy, ix]`` its class; cells outside the
grid are walls. :class:`PlanStack` groups these arrays in the order the kernel takes them.

**Column casting.** All pixels of one image column share one vertical plane, so one 2D grid
traversal (Amanatides & Woo, 1987) per column resolves every row along it. Inside a cell
entered at horizontal distance r_in and left at r_out, a ray of slope m (rise per horizontal
metre) with height z(r) = z + m r hits the box of height h on its side face at r_in when
z(r_in) < h, else on its top face where z(r) = h when it descends below h before r_out (a
test at cell entry alone misses these top-face hits); h = 0 is the floor. It hits the ceiling
where z(r) = ceiling. The rows a cell resolves are always a run from the bottom of the
unresolved rows (the box and floor tests hold for all slopes below a threshold) and a run from
the top (the ceiling test holds for all slopes above one), so the unresolved rows stay one
contiguous interval and each cell costs O(1) plus the rows it resolves; a bare-floor cell before
the next floor or ceiling crossing of those rows costs one comparison. Open floor is strided over:
with the world's :func:`~navrl.worlds.floorplan.open_floor_distance` D of a bare-floor cell (every
cell within D - 1 of it is floor too, ``FloorPlanWorlds.open_floor``), the traversal jumps D - 2
cells, or to that next crossing if it comes first, and restarts there. One numba kernel
renders every robot (``prange`` over robots): hand-written because no ray-casting library
renders a batch of 2.5D grids on a CPU, and a per-pixel numpy march is ~100x slower.

Semantics (:class:`SemanticView`, a companion sensor reading the camera's label images): one-hot
uint8 (K, H, W), ``"full"`` with one channel per class (K = ``SemanticClasses.num_classes``,
41 for the floor plans) or ``"filtered"`` with the seed's four channels wall, floor, ceiling,
door (§4.2.2). Pixels of any other class, and pixels that see nothing, are all-zero: the seed
keeps four classes and says no more, and an all-zero pixel is how a one-hot image says "none
of these" without a fifth channel the seed does not have.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Sensor
from navrl.core.config import check_choice, check_range
from navrl.core.kernels import batch_kernel
from navrl.worlds.floorplan import FloorPlanStack

NO_LABEL = 255
"""Label of a pixel that sees nothing within range (no class has it: one-hot images leave it all-zero)."""
ISAAC_HFOV_DEG = math.degrees(2.0 * math.atan(20.955 / (2.0 * 24.0)))
"""Horizontal field of view of Isaac Lab's default pinhole camera (focal 24, horizontal aperture 20.955): 47.2 deg."""
SEMANTICS = ("full", "filtered")
"""Semantic image modes of :class:`SemanticView`."""


@dataclass(frozen=True)
class CameraConfig:
    """Image size, field of view and range of the depth camera (seed 001: 48 x 64, depth truncated at 4 m)."""

    height: int = 48
    """Image rows [px], in [1, 512] (seed 001: 48)."""
    width: int = 64
    """Image columns [px], in [1, 512] (seed 001: 64)."""
    hfov_deg: float = ISAAC_HFOV_DEG
    """Horizontal field of view [deg], in [1, 170]. The seed gives none: Isaac Lab's pinhole default
    (47.2 deg) here, 90 as the wide option; the vertical one follows from the aspect (square pixels)."""
    max_range_m: float = 4.0
    """Depth truncation [m], > 0 (at most 100): farther pixels read this and count as no return (seed 001: 4)."""
    label_range_m: float | None = None
    """How far labels are resolved [m], >= ``max_range_m`` (None: to ``max_range_m``). A real semantic camera
    labels everything in view; resolving labels farther costs a longer cast per column."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        for field in ("height", "width"):
            v = getattr(self, field)
            if not isinstance(v, int | np.integer) or isinstance(v, bool) or not 1 <= v <= 512:
                raise ValueError(f"{name}.{field} must be an integer in [1, 512]; got {v!r}")
        check_range(f"{name}.hfov_deg", self.hfov_deg, 1.0, 170.0)  # 5e-324: an infinite focal length
        check_range(f"{name}.max_range_m", self.max_range_m, 0.0, 100.0, low_open=True)
        if self.label_range_m is not None:
            check_range(f"{name}.label_range_m", self.label_range_m, self.max_range_m, 1000.0)

    @property
    def focal_px(self) -> float:
        """Focal length [px] (the same for both axes: square pixels)."""
        return 0.5 * self.width / math.tan(0.5 * math.radians(self.hfov_deg))

    @property
    def vfov_deg(self) -> float:
        """Vertical field of view [deg] (36.3 deg for the defaults)."""
        return math.degrees(2.0 * math.atan(0.5 * self.height / self.focal_px))

    @property
    def intrinsics(self) -> NDArray[np.float64]:
        """The 3 x 3 intrinsic matrix K (optical frame x right, y down, z forward; pixel centres at + 0.5)."""
        f = self.focal_px
        return np.array([[f, 0.0, 0.5 * self.width], [0.0, f, 0.5 * self.height], [0.0, 0.0, 1.0]])

    def column_tangents(self) -> NDArray[np.float64]:
        """(width,) ``l_j``: leftward offset per metre of depth of column j's rays (positive on the left)."""
        return (0.5 * self.width - np.arange(self.width, dtype=np.float64) - 0.5) / self.focal_px

    def row_tangents(self) -> NDArray[np.float64]:
        """(height,) ``t_i``: rise per metre of depth of row i's rays (positive at the top)."""
        return (0.5 * self.height - np.arange(self.height, dtype=np.float64) - 0.5) / self.focal_px


@dataclass(frozen=True)
class SemanticClasses:
    """Where the camera's classes sit in the world's label set (the floor plans' ``FLOOR``, ``CEILING``, ...)."""

    num_classes: int
    """Number of classes, in [1, 254] (labels are 0 .. num_classes - 1; 41 for the floor plans)."""
    wall: int
    """Class of walls, also given to cells outside the plan."""
    floor: int
    """Class of a ray that ends on the floor plane z = 0."""
    ceiling: int
    """Class of a ray that ends on the ceiling."""
    door: int
    """Class of doors (the fourth of the seed's filtered classes)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        n = self.num_classes
        if not isinstance(n, int | np.integer) or isinstance(n, bool) or not 1 <= n <= NO_LABEL - 1:
            raise ValueError(f"{name}.num_classes must be an integer in [1, {NO_LABEL - 1}]; got {n!r}")
        for field in ("wall", "floor", "ceiling", "door"):
            v = getattr(self, field)
            if not isinstance(v, int | np.integer) or isinstance(v, bool) or not 0 <= v < n:
                raise ValueError(f"{name}.{field} must be a class index in [0, {n - 1}]; got {v!r}")
        if len({self.wall, self.floor, self.ceiling, self.door}) != 4:
            raise ValueError(f"{name}: wall, floor, ceiling and door must be distinct classes; got {self}")

    def channels(self, semantics: str) -> NDArray[np.int64]:
        """The class of each one-hot channel: every class (``"full"``) or wall, floor, ceiling, door."""
        check_choice("semantics", semantics, SEMANTICS)
        if semantics == "full":
            return np.arange(self.num_classes, dtype=np.int64)
        return np.array([self.wall, self.floor, self.ceiling, self.door], np.int64)


PlanStack = FloorPlanStack
"""Equally shaped 2.5D plans and their grid in the order the camera kernel takes them (``*stack``): the
world layer's :class:`~navrl.worlds.floorplan.FloorPlanStack` (numba's parallel kernels mishandle tuple
arguments, so the tuple is unpacked at the call)."""


def plan_stack(stack: Any) -> FloorPlanStack:
    """The :class:`PlanStack` of a world's ``stack`` (attributes ``heights``, ``labels``, ``origin_m``,
    ``cell_m``, ``ceiling_m``, as the floor plans name them); a :class:`PlanStack` is returned as it is."""
    if isinstance(stack, FloorPlanStack):
        return stack
    x0, y0 = stack.origin_m
    return FloorPlanStack(
        stack.heights, stack.labels, float(x0), float(y0), float(stack.cell_m), float(stack.ceiling_m)
    )


_NO_STRIDES = np.zeros((0, 0, 0), np.uint8)
"""``open_floor`` for world sources without one: every cell is visited."""


SURFACE_NONE, SURFACE_SIDE_X, SURFACE_SIDE_Y, SURFACE_TOP, SURFACE_FLOOR, SURFACE_CEILING = 0, 1, 2, 3, 4, 5
"""Codes of the surface a pixel hits (:func:`cast_columns` ``surface``): nothing within range, the side face of a
box entered across an x = const (``SIDE_X``) or a y = const (``SIDE_Y``) cell boundary, a box top, the floor
plane, the ceiling. A camera standing inside a box sees a side at distance 0 whose axis reads ``SIDE_X``."""


@batch_kernel("rows", min_parallel=8)
def cast_columns(
    heights: NDArray[np.float32],
    labels: NDArray[np.uint8],
    x0: float,
    y0: float,
    cell: float,
    ceiling: float,
    open_floor: NDArray[np.uint8],
    world: NDArray[np.int64],
    pose: NDArray[np.float64],
    z: NDArray[np.float64],
    rows: NDArray[np.int64],
    col_tan: NDArray[np.float64],
    row_tan: NDArray[np.float64],
    max_range: float,
    cast_range: float,
    floor_label: int,
    ceiling_label: int,
    wall_label: int,
    depth: NDArray[np.float32],
    label: NDArray[np.uint8],
    surface: NDArray[np.uint8],
    hit_cell: NDArray[np.int32],
) -> None:
    """Render robot ``rows[k]``'s depth and label images into ``depth[rows[k]]``, ``label[rows[k]]`` (module
    docstring), and where ``surface`` is (N, H, W) rather than empty (0, 0, 0), what each pixel hit: its
    ``SURFACE_*`` code and, in ``hit_cell``, the cell (ix, iy) whose box it hit as ``(iy + 1) (W + 2) + ix + 1``
    (the first cell outside the plan is at most one beyond its edge; -1 on floor, ceiling and no hit).

    Robot i stands at ``pose[i]`` = (x, y, yaw), height ``z[i]``, on plan ``world[i]``. Labels are resolved
    to ``cast_range`` (>= ``max_range``) along the optical axis, depths truncated at ``max_range``.
    ``open_floor`` is (P, H, W) :func:`~navrl.worlds.floorplan.open_floor_distance` of the plans, or empty
    (0, 0, 0): then every cell is visited.
    """
    ny, nx = heights.shape[1], heights.shape[2]
    strides = open_floor.shape[0] > 0
    record = surface.shape[0] > 0
    n_rows = row_tan.shape[0]
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        w = world[i]
        px = (pose[i, 0] - x0) / cell  # [cells]
        py = (pose[i, 1] - y0) / cell
        cz = z[i]
        cos_yaw, sin_yaw = math.cos(pose[i, 2]), math.sin(pose[i, 2])
        for j in range(col_tan.shape[0]):
            norm = math.sqrt(1.0 + col_tan[j] * col_tan[j])  # horizontal metres per metre of depth
            inv_norm = 1.0 / norm
            dx = (cos_yaw - sin_yaw * col_tan[j]) * inv_norm
            dy = (sin_yaw + cos_yaw * col_tan[j]) * inv_norm
            reach = cast_range * norm / cell  # horizontal reach [cells]
            ix, iy = math.floor(px), math.floor(py)
            if dx > 0.0:
                step_x, t_max_x, t_delta_x = 1, (ix + 1 - px) / dx, 1.0 / dx
            elif dx < 0.0:
                step_x, t_max_x, t_delta_x = -1, (ix - px) / dx, -1.0 / dx
            else:
                step_x, t_max_x, t_delta_x = 0, math.inf, math.inf
            if dy > 0.0:
                step_y, t_max_y, t_delta_y = 1, (iy + 1 - py) / dy, 1.0 / dy
            elif dy < 0.0:
                step_y, t_max_y, t_delta_y = -1, (iy - py) / dy, -1.0 / dy
            else:
                step_y, t_max_y, t_delta_y = 0, math.inf, math.inf
            lo, hi = 0, n_rows - 1  # the unresolved rows
            m_lo, m_hi = row_tan[lo] * inv_norm, row_tan[hi] * inv_norm  # their slopes [m/m]
            t_in = 0.0
            axis = SURFACE_SIDE_X  # the boundary the traversal entered the current cell across
            t_event = 0.0  # before this [cells], a bare-floor cell resolves no row
            while lo <= hi:
                t_out = min(t_max_x, t_max_y, reach)
                inside = 0 <= ix < nx and 0 <= iy < ny
                h = min(float(heights[w, iy, ix]), ceiling) if inside else ceiling  # outside the plan: a wall
                if h > 0.0 or t_out >= t_event:
                    r_in, r_out = t_in * cell, t_out * cell  # [m]
                    while True:  # box side and top faces, floor: a run of the lowest rows
                        if cz + m_hi * r_in < h:
                            r = r_in
                            face = axis
                        elif m_hi < 0.0 and cz + m_hi * r_out < h:
                            r = (h - cz) / m_hi
                            face = SURFACE_TOP
                            if r <= r_in:
                                r, face = r_in, axis
                        else:
                            break
                        d = r * inv_norm
                        depth[i, hi, j] = d if d < max_range else max_range
                        label[i, hi, j] = (labels[w, iy, ix] if h > 0.0 else floor_label) if inside else wall_label
                        if record:
                            if h > 0.0 or not inside:
                                surface[i, hi, j] = face
                                hit_cell[i, hi, j] = (iy + 1) * (nx + 2) + ix + 1
                            else:
                                surface[i, hi, j] = SURFACE_FLOOR
                                hit_cell[i, hi, j] = -1
                        hi -= 1
                        if hi < lo:
                            break
                        m_hi = row_tan[hi] * inv_norm
                    while lo <= hi and m_lo > 0.0 and cz + m_lo * r_out >= ceiling:  # the ceiling: the highest rows
                        d = max((ceiling - cz) / m_lo, r_in) * inv_norm
                        depth[i, lo, j] = d if d < max_range else max_range
                        label[i, lo, j] = ceiling_label
                        if record:
                            surface[i, lo, j] = SURFACE_CEILING
                            hit_cell[i, lo, j] = -1
                        lo += 1
                        m_lo = row_tan[lo] * inv_norm if lo < n_rows else 0.0
                    # where the floor or the ceiling next resolves a row
                    t_floor = -cz / m_hi / cell if m_hi < 0.0 else math.inf
                    t_ceil = (ceiling - cz) / m_lo / cell if m_lo > 0.0 else math.inf
                    t_event = min(t_floor, t_ceil)
                elif strides and inside and open_floor[w, iy, ix] >= 4:
                    # bare floor within D - 1 cells (open_floor D): no row resolves before the next floor or
                    # ceiling event, so stride D - 2 cells (one spare for rounding) and restart the traversal
                    t_next = min(t_in + (open_floor[w, iy, ix] - 2.0), t_event, reach)
                    # t_next > t_in too: a jump that lands on t_event in a cell whose exit rounds below it would
                    # land there again and again (it hung in the seed-004 office); then step on instead
                    if t_next > t_out and t_next > t_in:
                        t_in = t_next
                        ix, iy = math.floor(px + t_in * dx), math.floor(py + t_in * dy)
                        if dx != 0.0:
                            t_max_x = (ix + (1 if dx > 0.0 else 0) - px) / dx
                        if dy != 0.0:
                            t_max_y = (iy + (1 if dy > 0.0 else 0) - py) / dy
                        continue
                if t_out >= reach:
                    break
                t_in = t_out
                if t_max_x < t_max_y:
                    ix += step_x
                    t_max_x += t_delta_x
                    axis = SURFACE_SIDE_X
                else:
                    iy += step_y
                    t_max_y += t_delta_y
                    axis = SURFACE_SIDE_Y
            for r_ in range(lo, hi + 1):  # nothing within range
                depth[i, r_, j] = max_range
                label[i, r_, j] = NO_LABEL
                if record:
                    surface[i, r_, j] = SURFACE_NONE
                    hit_cell[i, r_, j] = -1


_NO_SURFACE = np.zeros((0, 0, 0), np.uint8)
_NO_CELL = np.zeros((0, 0, 0), np.int32)


def render_columns(*args: Any) -> None:
    """:func:`cast_columns` without the surface record: the depth camera's kernel, called with the arguments of
    :func:`cast_columns` up to ``label`` (``render_columns(*stack, open_floor, world, ..., depth, label)``)."""
    cast_columns(*args, _NO_SURFACE, _NO_CELL)


@batch_kernel("rows", min_parallel=64)
def one_hot(
    label: NDArray[np.uint8], rows: NDArray[np.int64], channel_of: NDArray[np.int64], out: NDArray[np.uint8]
) -> None:
    """``out[k, c, y, x] = 1`` where ``channel_of[label[rows[k], y, x]] == c`` (``channel_of`` -1: no channel)."""
    for k in nb.prange(rows.shape[0]):
        img = label[rows[k]]
        out[k] = 0
        for y in range(img.shape[0]):
            for x in range(img.shape[1]):
                c = channel_of[img[y, x]]
                if c >= 0:
                    out[k, c, y, x] = 1


class DepthCamera(Sensor):
    """The depth image as Dict entry ``key`` (``Box(0, max_range_m, (1, H, W), float32)``), rendered on the
    world's :class:`PlanStack` (``env.worlds.stack``, see :func:`plan_stack`) from ``env.state``.

    Renders the rows of new episodes on reset and every row on update; keeps the last images
    (``depth``, ``labels``), the pose each was rendered from (``pose``: x, y, yaw, z) and the
    intrinsics (``config``: ``column_tangents``, ``row_tangents``, ``intrinsics``) for maps.
    """

    def __init__(self, config: CameraConfig, classes: SemanticClasses, key: str = "depth") -> None:
        self.config = config
        self.classes = classes
        self.key = key
        self._col_tan = config.column_tangents()
        self._row_tan = config.row_tangents()
        self._cast_range = config.max_range_m if config.label_range_m is None else config.label_range_m
        shape = (0, config.height, config.width)
        self.depth = np.zeros(shape, np.float32)
        """(N, H, W) last depth image of every robot [m] (``max_range_m``: no return)."""
        self.labels = np.zeros(shape, np.uint8)
        """(N, H, W) last label image of every robot (:data:`NO_LABEL`: nothing within range)."""
        self.pose = np.zeros((0, 4))
        """(N, 4) x, y, yaw, z each image was rendered from."""
        self._all = np.zeros(0, np.int64)

    def bind(self, env: ComposedEnv) -> None:
        c, n = self.config, env.num_envs
        self.depth = np.full((n, c.height, c.width), c.max_range_m, np.float32)
        self.labels = np.full((n, c.height, c.width), NO_LABEL, np.uint8)
        self.pose = np.zeros((n, 4))
        self._all = np.arange(n, dtype=np.int64)

    def space(self, env: ComposedEnv) -> gym.spaces.Box:
        c = self.config
        return gym.spaces.Box(0.0, c.max_range_m, (1, c.height, c.width), np.float32)

    @property
    def valid(self) -> NDArray[np.bool_]:
        """(N, H, W) pixels with a return within ``max_range_m``."""
        return self.depth < self.config.max_range_m

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        self.render(env, np.asarray(rows, np.int64))

    def update(self, env: ComposedEnv) -> None:
        self.render(env, self._all)

    def render(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        """Render ``rows`` from their current state into ``depth`` and ``labels``."""
        if rows.size == 0:
            return
        st, c, cl = env.state, self.config, self.classes
        pose = np.ascontiguousarray(st.pose, np.float64)
        z = np.ascontiguousarray(st.z, np.float64)
        stack = plan_stack(env.worlds.stack)  # type: ignore[attr-defined]
        open_floor = getattr(env.worlds, "open_floor", _NO_STRIDES)
        camera = self._col_tan, self._row_tan, c.max_range_m, self._cast_range
        labels = cl.floor, cl.ceiling, cl.wall
        render_columns(*stack, open_floor, env.world, pose, z, rows, *camera, *labels, self.depth, self.labels)
        self.pose[rows, :3] = pose[rows]
        self.pose[rows, 3] = z[rows]

    def read(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.float32]:
        return (self.depth if rows is None else self.depth[rows])[:, None].copy()


class SemanticView(Sensor):
    """The camera's label image one-hot, as Dict entry ``key``: ``Box(0, 1, (K, H, W), uint8)`` (module
    docstring: K = ``num_classes`` for ``"full"``, 4 for ``"filtered"``: wall, floor, ceiling, door).

    It renders nothing itself: list it after its :class:`DepthCamera`, whose label images it reads.
    """

    def __init__(self, camera: DepthCamera, semantics: str = "full", key: str = "semantics") -> None:
        check_choice("SemanticView.semantics", semantics, SEMANTICS)
        self.camera = camera
        self.semantics = semantics
        self.key = key
        self.channels = camera.classes.channels(semantics)
        """The class of each channel."""
        self._channel_of = np.full(NO_LABEL + 1, -1, np.int64)
        self._channel_of[self.channels] = np.arange(len(self.channels))

    def space(self, env: ComposedEnv) -> gym.spaces.Box:
        c = self.camera.config
        return gym.spaces.Box(0, 1, (len(self.channels), c.height, c.width), np.uint8)

    def read(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.uint8]:
        sel = self.camera._all if rows is None else np.asarray(rows, np.int64)
        c = self.camera.config
        out = np.empty((len(sel), len(self.channels), c.height, c.width), np.uint8)
        one_hot(self.camera.labels, sel, self._channel_of, out)
        return out
