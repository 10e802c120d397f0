"""An RGB camera on the depth camera's column ray caster (seed 004 §3.7: the images the object search reads).

Geometry is :mod:`navrl.sensors.camera`'s: a level pinhole at (x, y, yaw, z), pixel (i, j) looking along
``(1, l_j, t_i)`` in FLU, square pixels, one focal length ``f = (W / 2) / tan(hfov / 2)``. The image is cast
by the same kernel (:func:`~navrl.sensors.camera.cast_columns`), which also records per pixel the surface
it hit (``SURFACE_*``: a box side across an x or a y cell boundary, a box top, the floor, the ceiling) and
the cell. :func:`shade_pixels` then intersects each pixel's ray with that surface's plane, which gives the
hit point, the distance along the optical axis (:attr:`RGBFrame.depth`, equal to the depth camera's: the
tests check it per pixel), the face's outward normal, and the texture coordinates ``uv`` (u along the face
[m]: y on an x face, x on a y face, x on tops, floor and ceiling; v = height [m] on sides, y on horizontal
faces). Colour is the material's texture at ``uv`` (:mod:`navrl.sensors.textures`: trilinear mip-mapped
lookup at the pixel's footprint ``ray length / (f sqrt|cos incidence|)``) times one flat shade per face
direction (:data:`FACE_SHADE`: a fixed light, so every face of a box reads one brightness); screens are lit
(shade 1). Deterministic: the same pose gives the same image; optional Gaussian noise (drawn from the
caller's generator) and Gaussian blur come after.

Materials (:class:`Appearance`): per render cell from its semantic class (walls and everything outside the
plan "wall", desks "desk", chairs "chair", monitors "casing", any other class "other"), the floor and
ceiling planes their own. A monitor cell holds two materials split at a height: on its front face (the
:class:`~navrl.worlds.office_monitors.Monitors` ``axis`` / ``facing``), inside the screen rectangle
(``screen_z_m``, ``screen_w_m`` centred), the screen's image, clamped, oriented as a viewer in front of it
reads it (column 0 on the viewer's left, row 0 at the top); casing elsewhere.

In a composed env (:class:`RGBCamera`): Dict entry ``rgb``, ``Box(0, 255, (3, H, W), uint8)`` (channels
first, as the depth image), rendered with :func:`render_rgb` from ``env.state`` on the world's stack; the
monitors of each world come from the recipe (``monitors_of(world_id)``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv, Sensor
from navrl.core.config import build, check_int, check_range, short_repr
from navrl.core.kernels import batch_kernel
from navrl.sensors.camera import (
    _NO_STRIDES,
    SURFACE_CEILING,
    SURFACE_FLOOR,
    SURFACE_NONE,
    SURFACE_SIDE_X,
    SURFACE_SIDE_Y,
    SURFACE_TOP,
    cast_columns,
    plan_stack,
)
from navrl.sensors.textures import (
    CASING_M,
    CEILING_M,
    CHAIR_M,
    DESK_M,
    FLOOR_M,
    OTHER_M,
    SCREEN_BASE,
    WALL_M,
    TextureAtlas,
    reference_images,
)
from navrl.worlds.floorplan import WALL, FloorPlanStack, class_index
from navrl.worlds.office_monitors import Monitors

FACE_SHADE = np.array([0.0, 0.82, 0.66, 1.0, 0.9, 0.75], np.float32)
"""Flat shade per ``SURFACE_*`` code (none, x side, y side, top, floor, ceiling): a light from above, x sides
brighter than y sides."""
NO_MATERIAL = 255
"""``RGBFrame.material`` of a pixel that sees nothing within range."""


@dataclass(frozen=True)
class RGBCameraConfig:
    """Image size, field of view, range and image noise of the RGB camera (code: 256 x 256 in the env, 1024 x
    1024 in the verification and full-system runs, 90 deg)."""

    height: int = 256
    """Image rows [px], in [1, 2048]."""
    width: int = 256
    """Image columns [px], in [1, 2048]."""
    hfov_deg: float = 90.0
    """Horizontal field of view [deg], in [1, 170] (code: 90); the vertical one follows (square pixels)."""
    max_range_m: float = 30.0
    """Farthest surface rendered [m], in (0, 1000]; pixels beyond see black."""
    noise_std: float = 0.0
    """Standard deviation of additive Gaussian pixel noise [intensity, 0-255], in [0, 100] (0: none)."""
    blur_sigma_px: float = 0.0
    """Gaussian blur of the image [px], in [0, 20] (0: none)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_int(f"{name}.height", self.height, 1, 2048)
        check_int(f"{name}.width", self.width, 1, 2048)
        check_range(f"{name}.hfov_deg", self.hfov_deg, 1.0, 170.0)
        check_range(f"{name}.max_range_m", self.max_range_m, 0.0, 1000.0, low_open=True)
        check_range(f"{name}.noise_std", self.noise_std, 0.0, 100.0)
        check_range(f"{name}.blur_sigma_px", self.blur_sigma_px, 0.0, 20.0)

    @property
    def focal_px(self) -> float:
        """Focal length [px]."""
        return 0.5 * self.width / math.tan(0.5 * math.radians(self.hfov_deg))

    def column_tangents(self) -> NDArray[np.float64]:
        """(width,) leftward offset per metre of depth of each column's rays."""
        return (0.5 * self.width - np.arange(self.width, dtype=np.float64) - 0.5) / self.focal_px

    def row_tangents(self) -> NDArray[np.float64]:
        """(height,) rise per metre of depth of each row's rays."""
        return (0.5 * self.height - np.arange(self.height, dtype=np.float64) - 0.5) / self.focal_px


def check_rgb_camera(field_name: str, value: Any) -> None:
    """Raise ``ValueError`` naming ``field_name`` (and the bad field inside) unless ``value`` is an
    :class:`RGBCameraConfig` or None (a config field typed ``RGBCameraConfig | None`` keeps a mapping it could not
    build)."""
    if value is None or isinstance(value, RGBCameraConfig):
        return
    build(RGBCameraConfig, value, where=field_name)  # raises with the bad inner field
    raise ValueError(
        f"{field_name} must be an RGBCameraConfig, a mapping of its fields or None; got {short_repr(value)}"
    )


@dataclass(frozen=True, eq=False)
class Appearance:
    """What every cell of a world stack looks like: materials, monitors and the texture atlas (module docstring).

    ``material`` and ``monitor`` are padded by one cell on every side (the first cell outside a plan), indexed
    like :func:`~navrl.sensors.camera.cast_columns`' ``hit_cell``.
    """

    material: NDArray[np.uint8]
    """(P, (H + 2) (W + 2)) material of every cell's box, flattened."""
    monitor: NDArray[np.int32]
    """(P, (H + 2) (W + 2)) index into ``monitors`` of the monitor in each cell (-1: none), flattened."""
    monitors: NDArray[np.float64]
    """(K, 9) per monitor: x0, y0, x1, y1, axis, facing, screen material, screen bottom, screen top [m]."""
    screen_w_m: float
    """Screen width [m]."""
    atlas: TextureAtlas
    """The textures."""

    @classmethod
    def build(
        cls, stack: Any, monitors: list[Monitors | None] | None = None, screens: list[Any] | None = None
    ) -> Appearance:
        """The appearance of ``stack`` (a :class:`~navrl.worlds.floorplan.FloorPlanStack`) with plan p's
        ``monitors[p]`` (None: none) showing ``screens`` (None: the shipped reference images)."""
        st = plan_stack(stack)
        screens = reference_images() if screens is None else screens
        p, ny, nx = st.labels.shape
        lab = np.full((p, ny + 2, nx + 2), WALL, np.uint8)
        lab[:, 1:-1, 1:-1] = st.labels
        lut = np.full(256, OTHER_M, np.uint8)
        lut[WALL], lut[class_index("desk")], lut[class_index("chair")] = WALL_M, DESK_M, CHAIR_M
        lut[class_index("television")] = CASING_M
        material = lut[lab].reshape(p, -1)
        monitor = np.full((p, ny + 2, nx + 2), -1, np.int32)
        rows: list[list[float]] = []
        w_m = 0.46
        for k, mons in enumerate(monitors or []):
            if mons is None:
                continue
            if len(mons) and int(mons.screen.max()) >= len(screens):
                raise ValueError(f"Appearance: monitors show screen {int(mons.screen.max())}; {len(screens)} given")
            w_m = mons.screen_w_m
            for b, ax, fc, sc in zip(mons.boxes, mons.axis, mons.facing, mons.screen, strict=True):
                ix0, ix1 = (round((v - st.x0) / st.cell_m) for v in (b[0], b[2]))
                iy0, iy1 = (round((v - st.y0) / st.cell_m) for v in (b[1], b[3]))
                monitor[k, iy0 + 1 : iy1 + 1, ix0 + 1 : ix1 + 1] = len(rows)
                rows.append([*b, ax, fc, SCREEN_BASE + sc, *mons.screen_z_m])
        table = np.array(rows, np.float64).reshape(-1, 9)
        return cls(material, monitor.reshape(p, -1), table, float(w_m), TextureAtlas.build(list(screens)))


@nb.njit(cache=True)
def _sample(atlas: NDArray[np.float32], off: NDArray[np.int64], shp: NDArray[np.int64], m: int, lvl: int,
            fu: float, fv: float, wrap: bool, out: NDArray[np.float64], weight: float) -> None:  # fmt: skip
    """Add ``weight`` x the bilinear sample of material ``m``'s level ``lvl`` at fractions (fu, fv) to ``out``."""
    h, w = shp[m, lvl, 0], shp[m, lvl, 1]
    x, y = fu * w - 0.5, fv * h - 0.5
    x0, y0 = math.floor(x), math.floor(y)
    ax, ay = x - x0, y - y0
    base = off[m, lvl]
    for dy in range(2):
        yy = y0 + dy
        yy = yy % h if wrap else min(max(yy, 0), h - 1)
        wy = ay if dy else 1.0 - ay
        for dx in range(2):
            xx = x0 + dx
            xx = xx % w if wrap else min(max(xx, 0), w - 1)
            wgt = weight * wy * (ax if dx else 1.0 - ax)
            t = base + yy * w + xx
            for c in range(3):
                out[c] += wgt * atlas[t, c]


@batch_kernel("rows", min_parallel=2)
def shade_pixels(
    heights: NDArray[np.float32],
    x0: float,
    y0: float,
    cell: float,
    ceiling: float,
    world: NDArray[np.int64],
    pose: NDArray[np.float64],
    z: NDArray[np.float64],
    rows: NDArray[np.int64],
    col_tan: NDArray[np.float64],
    row_tan: NDArray[np.float64],
    focal: float,
    surface: NDArray[np.uint8],
    hit_cell: NDArray[np.int32],
    material_map: NDArray[np.uint8],
    monitor_map: NDArray[np.int32],
    monitors: NDArray[np.float64],
    screen_w: float,
    atlas: NDArray[np.float32],
    offset: NDArray[np.int64],
    shape: NDArray[np.int64],
    levels: NDArray[np.int64],
    size_m: NDArray[np.float64],
    wrap: NDArray[np.bool_],
    shade: NDArray[np.float32],
    rgb: NDArray[np.uint8],
    depth: NDArray[np.float32],
    material: NDArray[np.uint8],
    uv: NDArray[np.float32],
) -> None:
    """Colour, depth, material and texture coordinates of robot ``rows[k]``'s pixels from its surface record
    (module docstring); ``rgb`` (N, H, W, 3), ``depth`` (N, H, W), ``material`` (N, H, W), ``uv`` (N, H, W, 2)."""
    ny, nx = heights.shape[1], heights.shape[2]
    col = np.zeros(3)
    for k in nb.prange(rows.shape[0]):
        i = rows[k]
        w = world[i]
        px, py, cz = pose[i, 0], pose[i, 1], z[i]
        cos_yaw, sin_yaw = math.cos(pose[i, 2]), math.sin(pose[i, 2])
        col = np.zeros(3)
        for j in range(col_tan.shape[0]):
            norm = math.sqrt(1.0 + col_tan[j] * col_tan[j])
            dxw = (cos_yaw - sin_yaw * col_tan[j]) / norm  # horizontal unit direction
            dyw = (sin_yaw + cos_yaw * col_tan[j]) / norm
            for r_ in range(row_tan.shape[0]):
                s = surface[i, r_, j]
                if s == SURFACE_NONE:
                    rgb[i, r_, j] = 0
                    depth[i, r_, j] = np.inf
                    material[i, r_, j] = NO_MATERIAL
                    uv[i, r_, j] = 0.0
                    continue
                m = row_tan[r_] / norm  # rise per horizontal metre
                hc = hit_cell[i, r_, j]
                cx, cy = hc % (nx + 2) - 1, hc // (nx + 2) - 1
                if s == SURFACE_SIDE_X:
                    r = (x0 + (cx + (1 if dxw < 0.0 else 0)) * cell - px) / dxw
                    nrm_x, nrm_y, nrm_z = (-1.0 if dxw > 0.0 else 1.0), 0.0, 0.0
                elif s == SURFACE_SIDE_Y:
                    r = (y0 + (cy + (1 if dyw < 0.0 else 0)) * cell - py) / dyw
                    nrm_x, nrm_y, nrm_z = 0.0, (-1.0 if dyw > 0.0 else 1.0), 0.0
                elif s == SURFACE_TOP:
                    top = float(heights[w, cy, cx]) if 0 <= cx < nx and 0 <= cy < ny else ceiling
                    r = (min(top, ceiling) - cz) / m
                    nrm_x, nrm_y, nrm_z = 0.0, 0.0, 1.0
                elif s == SURFACE_FLOOR:
                    r = -cz / m
                    nrm_x, nrm_y, nrm_z = 0.0, 0.0, 1.0
                else:
                    r = (ceiling - cz) / m
                    nrm_x, nrm_y, nrm_z = 0.0, 0.0, -1.0
                r = max(r, 0.0)
                hx, hy, hz = px + r * dxw, py + r * dyw, cz + m * r
                depth[i, r_, j] = r / norm
                if s == SURFACE_SIDE_X:
                    u, v = hy, hz
                elif s == SURFACE_SIDE_Y:
                    u, v = hx, hz
                else:
                    u, v = hx, hy
                mat = FLOOR_M if s == SURFACE_FLOOR else CEILING_M if s == SURFACE_CEILING else material_map[w, hc]
                gain = shade[s]
                fu, fv = u / size_m[mat, 0], -v / size_m[mat, 1]  # image rows run down
                mk = monitor_map[w, hc] if hc >= 0 else -1
                if mk >= 0 and (s == SURFACE_SIDE_X or s == SURFACE_SIDE_Y):
                    mon = monitors[mk]
                    ax, fc = int(mon[4]), int(mon[5])
                    if ax == s - SURFACE_SIDE_X and (nrm_x if ax == 0 else nrm_y) == fc:
                        lo_u, hi_u = (mon[1], mon[3]) if ax == 0 else (mon[0], mon[2])
                        bezel = 0.5 * (hi_u - lo_u - screen_w)
                        # the viewer's left: high y when facing -x, low y facing +x; low x facing +y, high facing -y
                        su = (hi_u - bezel - u) if (fc < 0) == (ax == 0) else (u - lo_u - bezel)
                        sv = mon[8] - hz
                        if 0.0 <= su <= screen_w and mon[7] <= hz <= mon[8]:
                            mat = int(mon[6])
                            gain = 1.0  # a lit screen
                            fu, fv = su / size_m[mat, 0], sv / size_m[mat, 1]
                ray_len = r * math.sqrt(1.0 + m * m)
                cos_inc = abs(nrm_x * dxw + nrm_y * dyw + nrm_z * m) / math.sqrt(1.0 + m * m)
                footprint = ray_len / (focal * math.sqrt(max(cos_inc, 1.0 / 64.0)))  # [m per pixel]
                level = math.log2(max(footprint * shape[mat, 0, 1] / size_m[mat, 0], 1e-9))
                level = min(max(level, 0.0), levels[mat] - 1.0)
                l0 = int(level)
                a = level - l0
                col[:] = 0.0
                _sample(atlas, offset, shape, mat, l0, fu, fv, wrap[mat], col, 1.0 - a)
                if a > 0.0:
                    _sample(atlas, offset, shape, mat, min(l0 + 1, levels[mat] - 1), fu, fv, wrap[mat], col, a)
                for c in range(3):
                    rgb[i, r_, j, c] = min(max(round(col[c] * gain), 0), 255)
                material[i, r_, j] = mat
                uv[i, r_, j, 0] = u
                uv[i, r_, j, 1] = v


@dataclass
class RGBFrame:
    """The images of one render of robots ``rows`` (first axis: ``rows``' order)."""

    rgb: NDArray[np.uint8]
    """(R, H, W, 3) colour."""
    depth: NDArray[np.float32]
    """(R, H, W) distance of the hit to the image plane [m], from the plane intersection (inf: no hit)."""
    surface: NDArray[np.uint8]
    """(R, H, W) ``SURFACE_*`` code of what each pixel hit."""
    material: NDArray[np.uint8]
    """(R, H, W) material index (:mod:`navrl.sensors.textures`; :data:`NO_MATERIAL`: nothing)."""
    uv: NDArray[np.float32]
    """(R, H, W, 2) texture coordinates on the hit face [m] (module docstring)."""


def render_rgb(
    stack: Any,
    appearance: Appearance,
    world: NDArray[np.int64],
    pose: NDArray[np.float64],
    z: NDArray[np.float64],
    config: RGBCameraConfig,
    rng: np.random.Generator | None = None,
    open_floor: NDArray[np.uint8] | None = None,
) -> RGBFrame:
    """Render the RGB images of cameras at ``pose`` (R, 3: x, y, yaw) and height ``z`` (R,) on plans ``world``
    (R,) of ``stack`` (module docstring); noise, when ``config.noise_std`` > 0, is drawn from ``rng``."""
    st: FloorPlanStack = plan_stack(stack)
    pose = np.ascontiguousarray(np.atleast_2d(pose), np.float64)
    n = pose.shape[0]
    z = np.ascontiguousarray(np.broadcast_to(np.asarray(z, np.float64), (n,)))
    world = np.ascontiguousarray(np.broadcast_to(np.asarray(world, np.int64), (n,)))
    if pose.shape != (n, 3) or not np.isfinite(pose).all() or not np.isfinite(z).all():
        raise ValueError(f"render_rgb pose must be finite (R, 3) x, y, yaw with finite z; got shape {pose.shape}")
    if config.noise_std > 0 and rng is None:
        raise ValueError("render_rgb needs an rng when RGBCameraConfig.noise_std > 0")
    h, w = config.height, config.width
    rows = np.arange(n, dtype=np.int64)
    col_tan, row_tan = config.column_tangents(), config.row_tangents()
    d0 = np.empty((n, h, w), np.float32)
    lab = np.empty((n, h, w), np.uint8)
    surface = np.empty((n, h, w), np.uint8)
    cell = np.empty((n, h, w), np.int32)
    of = _NO_STRIDES if open_floor is None else open_floor
    r = config.max_range_m
    cast_columns(*st, of, world, pose, z, rows, col_tan, row_tan, r, r, 0, 0, WALL, d0, lab, surface, cell)
    frame = RGBFrame(
        np.empty((n, h, w, 3), np.uint8), d0, surface, np.empty((n, h, w), np.uint8), np.empty((n, h, w, 2), np.float32)
    )
    a, at = appearance, appearance.atlas
    shade_pixels(
        st.heights, st.x0, st.y0, st.cell_m, st.ceiling_m, world, pose, z, rows, col_tan, row_tan, config.focal_px,
        surface, cell, a.material, a.monitor, a.monitors, a.screen_w_m, at.texels, at.offset, at.shape, at.levels,
        at.size_m, at.wrap, FACE_SHADE, frame.rgb, frame.depth, frame.material, frame.uv,
    )  # fmt: skip
    if config.blur_sigma_px > 0 or config.noise_std > 0:
        import cv2

        for k in range(n):
            img = frame.rgb[k].astype(np.float32)
            if config.blur_sigma_px > 0:
                img = cv2.GaussianBlur(img, (0, 0), config.blur_sigma_px)
            if config.noise_std > 0:
                assert rng is not None
                img += rng.normal(0.0, config.noise_std, img.shape).astype(np.float32)
            frame.rgb[k] = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    return frame


class RGBCamera(Sensor):
    """The RGB image as Dict entry ``key`` (``Box(0, 255, (3, H, W), uint8)``, channels first), rendered with
    :func:`render_rgb` on the world's stack (``env.worlds.stack``) from ``env.state`` (x, y, yaw, z).

    ``monitors_of(world_id)`` gives the :class:`~navrl.worlds.office_monitors.Monitors` a world shows (None:
    none; ``monitors_of`` None: no world has any). The :class:`Appearance` is rebuilt when a rendered row's slot
    holds another world than it was built for. Renders the rows of new episodes on reset and every row on
    update; keeps the last images (``rgb``, (N, H, W, 3)) and the pose each was rendered from (``pose``: x, y,
    yaw, z). Noise (``config.noise_std`` > 0) is drawn from each row's own generator (``env.row_rng``).
    """

    def __init__(
        self, config: RGBCameraConfig, monitors_of: Callable[[int], Monitors | None] | None = None, key: str = "rgb"
    ) -> None:
        self.config = config
        self.monitors_of = monitors_of
        self.key = key
        self.rgb = np.zeros((0, config.height, config.width, 3), np.uint8)
        """(N, H, W, 3) last image of every robot."""
        self.pose = np.zeros((0, 4))
        """(N, 4) x, y, yaw, z each image was rendered from."""
        self._all = np.zeros(0, np.int64)
        self._slot_world: list[int] = []
        self._appearance: Appearance | None = None

    def bind(self, env: ComposedEnv) -> None:
        c, n = self.config, env.num_envs
        self.rgb = np.zeros((n, c.height, c.width, 3), np.uint8)
        self.pose = np.zeros((n, 4))
        self._all = np.arange(n, dtype=np.int64)

    def space(self, env: ComposedEnv) -> gym.spaces.Box:
        c = self.config
        return gym.spaces.Box(0, 255, (3, c.height, c.width), np.uint8)

    def reset(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        self.render(env, np.asarray(rows, np.int64))

    def update(self, env: ComposedEnv) -> None:
        self.render(env, self._all)

    def appearance(self, env: ComposedEnv, rows: NDArray[np.int64]) -> Appearance:
        """The appearance of the world stack, rebuilt when a slot of ``rows`` holds a new world."""
        stack = plan_stack(env.worlds.stack)  # type: ignore[attr-defined]
        slots = len(stack.heights)
        known = self._slot_world + [-1] * (slots - len(self._slot_world))
        fresh = self._appearance is None or len(self._slot_world) != slots
        for i in rows.tolist():
            wid = int(env.worlds.world_id(env, i))
            slot = int(env.world[i])
            fresh |= known[slot] != wid
            known[slot] = wid
        if fresh or self._appearance is None:
            of = self.monitors_of
            mons = [None if of is None or w < 0 else of(w) for w in known]
            self._appearance = Appearance.build(stack, mons)
            self._slot_world = known
        return self._appearance

    def render(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        """Render ``rows`` from their current state into ``rgb``."""
        if rows.size == 0:
            return
        st = env.state
        pose = np.ascontiguousarray(np.asarray(st.pose, np.float64)[rows])
        z = np.ascontiguousarray(np.asarray(st.z, np.float64)[rows])
        app = self.appearance(env, rows)
        stack = env.worlds.stack  # type: ignore[attr-defined]
        open_floor = getattr(env.worlds, "open_floor", None)
        world = np.asarray(env.world, np.int64)[rows]
        if self.config.noise_std > 0:
            for k, i in enumerate(rows.tolist()):
                one = slice(k, k + 1)
                f = render_rgb(stack, app, world[one], pose[one], z[one], self.config, env.row_rng(i), open_floor)
                self.rgb[i] = f.rgb[0]
        else:
            self.rgb[rows] = render_rgb(stack, app, world, pose, z, self.config, open_floor=open_floor).rgb
        self.pose[rows, :3] = pose
        self.pose[rows, 3] = z

    def read(self, env: ComposedEnv, rows: NDArray[np.int64] | None) -> NDArray[np.uint8]:
        img = self.rgb if rows is None else self.rgb[rows]
        return np.ascontiguousarray(img.transpose(0, 3, 1, 2))
