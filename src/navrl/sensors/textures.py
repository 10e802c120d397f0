"""Materials and textures of the RGB camera (:mod:`navrl.sensors.rgb_camera`, seed 004 §3.7).

Every surface has a material; every material a texture, an RGB image laid on the surface with a size in
metres: tiling materials (walls, floor, ceiling, desk, chair, casing, other) repeat a periodic 256 x 256
tile (coloured noise filtered in the Fourier domain, so the tile wraps without seams), and the screens
clamp a ``SCREEN_PX`` image that covers the screen once. Screens are synthetic desktop screenshots
(windows with title bars, lines of text, charts, photos of blurred noise, icons) drawn with OpenCV from a
seed: rich and non-repeating, as SIFT needs, and distinct from each other. Their images ship as PNGs
(:func:`reference_images`, ``sensors/screens/screen_K.png``) and are both what the camera renders on the
screens and the detector's reference images; :func:`screen_image` regenerates them (the PNGs hold what
it drew with OpenCV :data:`SCREENS_MADE_WITH`; another OpenCV rasterises the text slightly differently, so
the PNGs, not the generator, are what every render and detection reads).

:class:`TextureAtlas` packs every material's mip pyramid (each level half the last, by area averaging) into
one flat array, the form the camera's numba kernel samples (trilinear: bilinear within the two levels
around the pixel's footprint, blended).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from importlib import resources

import cv2
import numpy as np
from numpy.typing import NDArray

from navrl.worlds.office_monitors import SCREEN_W_M, SCREEN_Z_M

MATERIALS = ("wall", "floor", "ceiling", "desk", "chair", "casing", "other")
"""The tiling materials, in their index order; screen k is material ``len(MATERIALS) + k``."""
WALL_M, FLOOR_M, CEILING_M, DESK_M, CHAIR_M, CASING_M, OTHER_M = range(len(MATERIALS))
SCREEN_BASE = len(MATERIALS)
"""Material index of screen 0."""
SCREENS_MADE_WITH = "5.0.0"
"""The OpenCV version that drew the shipped screen PNGs (:func:`screen_image` equals them exactly under it)."""
N_SCREENS = 3
"""Reference images shipped (the seed searched for three screenshots)."""
SCREEN_PX = (234, 276)
"""(rows, columns) of a screen image: 0.39 m x 0.46 m at 600 px/m."""
_TILE = 256
_TILE_M = {"wall": 1.0, "floor": 0.8, "ceiling": 1.2, "desk": 0.6, "chair": 0.5, "casing": 0.5, "other": 1.0}
_WORDS = ("report", "budget", "meeting", "drone", "search", "voxel", "mapping", "planner", "review", "notes",
          "inbox", "sprint", "design", "results", "table", "figure", "python", "build", "deploy", "office")  # fmt: skip


def _periodic_noise(rng: np.random.Generator, size: int, scale_px: float, aspect: float = 1.0) -> NDArray[np.float64]:
    """(size, size) periodic Gaussian noise with a Gaussian spectrum of correlation ``scale_px`` (``aspect``:
    stretch along columns), normalised to zero mean and unit deviation."""
    white = rng.standard_normal((size, size))
    fy = np.fft.fftfreq(size)[:, None]
    fx = np.fft.fftfreq(size)[None, :]
    spectrum = np.exp(-2.0 * (np.pi * scale_px) ** 2 * ((fx / aspect) ** 2 + fy**2))
    out = np.real(np.fft.ifft2(np.fft.fft2(white) * spectrum))
    return (out - out.mean()) / (out.std() + 1e-12)


def tile_texture(material: str) -> NDArray[np.uint8]:
    """The periodic (256, 256, 3) RGB tile of a tiling ``material`` (module docstring)."""
    if material not in MATERIALS:
        raise ValueError(f"tile_texture material must be one of {MATERIALS}; got {material!r}")
    rng = np.random.default_rng([20200419, MATERIALS.index(material)])
    n = _TILE
    base = {
        "wall": (205, 200, 188), "floor": (92, 98, 112), "ceiling": (232, 232, 228), "desk": (150, 110, 72),
        "chair": (48, 52, 70), "casing": (38, 38, 42), "other": (128, 128, 128),
    }[material]  # fmt: skip
    if material == "desk":  # wood grain: noise stretched along the grain
        v = 14.0 * _periodic_noise(rng, n, 2.0, aspect=12.0) + 5.0 * _periodic_noise(rng, n, 0.7)
    elif material == "floor":  # carpet: fine fibres over coarse blotches
        v = 10.0 * _periodic_noise(rng, n, 0.6) + 8.0 * _periodic_noise(rng, n, 6.0)
    elif material == "ceiling":  # tiles with seams every half tile
        v = 3.0 * _periodic_noise(rng, n, 1.0)
        v[:: n // 2, :] -= 60.0
        v[:, :: n // 2] -= 60.0
    elif material == "wall":  # paint: faint mottling
        v = 4.0 * _periodic_noise(rng, n, 8.0) + 2.0 * _periodic_noise(rng, n, 0.8)
    else:
        v = 6.0 * _periodic_noise(rng, n, 1.0)
    rgb = np.asarray(base, np.float64)[None, None, :] + v[:, :, None]
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)


def screen_image(k: int) -> NDArray[np.uint8]:
    """Screen ``k``'s synthetic screenshot, ``SCREEN_PX`` RGB (module docstring), drawn from seed ``k``."""
    if not isinstance(k, int | np.integer) or isinstance(k, bool) or k < 0:
        raise ValueError(f"screen_image k must be an integer >= 0; got {k!r}")
    rng = np.random.default_rng([20200419, 1000 + int(k)])
    h, w = SCREEN_PX
    c0, c1 = rng.integers(30, 226, 3), rng.integers(30, 226, 3)
    ramp = np.linspace(0.0, 1.0, h)[:, None, None]
    img = np.ascontiguousarray((c0 * (1 - ramp) + c1 * ramp + np.zeros((h, w, 3))).astype(np.uint8))
    font = cv2.FONT_HERSHEY_SIMPLEX
    for _ in range(int(rng.integers(3, 5))):  # windows
        x0, y0 = int(rng.integers(0, w - 90)), int(rng.integers(0, h - 70))
        x1, y1 = min(w - 1, x0 + int(rng.integers(80, 170))), min(h - 1, y0 + int(rng.integers(60, 130)))
        fill = tuple(int(v) for v in rng.integers(150, 256, 3))
        cv2.rectangle(img, (x0, y0), (x1, y1), fill, -1)
        cv2.rectangle(img, (x0, y0), (x1, y0 + 12), tuple(int(v) for v in rng.integers(0, 120, 3)), -1)
        cv2.rectangle(img, (x0, y0), (x1, y1), (20, 20, 20), 1)
        kind = int(rng.integers(0, 3))
        if kind == 0:  # text
            for ty in range(y0 + 24, y1 - 4, 11):
                words = " ".join(rng.choice(_WORDS, 3))
                cv2.putText(img, str(words), (x0 + 4, ty), font, 0.32, (10, 10, 10), 1, cv2.LINE_AA)
        elif kind == 1:  # a chart
            xs = np.linspace(x0 + 6, x1 - 6, 12)
            ys = y1 - 6 - np.cumsum(rng.uniform(0, 1, 12)) / 12 * (y1 - y0 - 30)
            pts = np.stack([xs, ys], 1).astype(np.int32)
            cv2.polylines(img, [pts], False, tuple(int(v) for v in rng.integers(0, 200, 3)), 2, cv2.LINE_AA)
            for bx in range(x0 + 8, x1 - 10, 14):
                bh = int(rng.integers(5, max(6, (y1 - y0) // 3)))
                cv2.rectangle(
                    img, (bx, y1 - 4 - bh), (bx + 8, y1 - 4), tuple(int(v) for v in rng.integers(0, 256, 3)), -1
                )
        else:  # a photo: smooth colour blotches
            pw, ph = x1 - x0 - 6, y1 - y0 - 18
            if pw > 4 and ph > 4:
                photo = rng.uniform(0, 255, (max(2, ph // 8), max(2, pw // 8), 3)).astype(np.uint8)
                img[y0 + 15 : y0 + 15 + ph, x0 + 3 : x0 + 3 + pw] = cv2.resize(
                    photo, (pw, ph), interpolation=cv2.INTER_CUBIC
                )
    for _ in range(6):  # desktop icons and labels
        x, y = int(rng.integers(4, w - 30)), int(rng.integers(4, h - 20))
        cv2.circle(img, (x + 8, y + 8), 7, tuple(int(v) for v in rng.integers(0, 256, 3)), -1, cv2.LINE_AA)
        cv2.putText(img, str(rng.choice(_WORDS)), (x, y + 26), font, 0.3, (250, 250, 250), 1, cv2.LINE_AA)
    cv2.rectangle(img, (0, h - 14), (w - 1, h - 1), (30, 30, 40), -1)  # a task bar
    cv2.putText(img, f"{int(rng.integers(0, 24)):02d}:{int(rng.integers(0, 60)):02d}", (w - 40, h - 3), font, 0.35,
                (240, 240, 240), 1, cv2.LINE_AA)  # fmt: skip
    return img


@cache
def _shipped(k: int) -> NDArray[np.uint8]:
    data = resources.files("navrl.sensors").joinpath(f"screens/screen_{k}.png").read_bytes()
    bgr = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ValueError(f"the shipped reference image screens/screen_{k}.png cannot be read")
    return np.ascontiguousarray(bgr[:, :, ::-1])


def reference_images(n: int = N_SCREENS) -> list[NDArray[np.uint8]]:
    """The shipped RGB reference images of screens 0 .. n - 1 (``sensors/screens/screen_K.png``), read-only copies."""
    if not isinstance(n, int | np.integer) or isinstance(n, bool) or not 1 <= n <= N_SCREENS:
        raise ValueError(f"reference_images n must be an integer in [1, {N_SCREENS}]; got {n!r}")
    return [_shipped(k).copy() for k in range(int(n))]


@dataclass(frozen=True, eq=False)
class TextureAtlas:
    """Mip pyramids of every material packed for the camera kernel (module docstring)."""

    texels: NDArray[np.float32]
    """(T, 3) every level of every material, row-major, one after another."""
    offset: NDArray[np.int64]
    """(M, L) index of each level's first texel in ``texels``."""
    shape: NDArray[np.int64]
    """(M, L, 2) rows and columns of each level."""
    levels: NDArray[np.int64]
    """(M,) levels of each material."""
    size_m: NDArray[np.float64]
    """(M, 2) width and height [m] the level-0 image spans on its surface."""
    wrap: NDArray[np.bool_]
    """(M,) tiling (wrap) or clamped (screens)."""

    @classmethod
    def build(cls, screens: list[NDArray[np.uint8]]) -> TextureAtlas:
        """The atlas of the tiling materials and the ``screens`` (screen k: material ``SCREEN_BASE + k``)."""
        images = [tile_texture(m) for m in MATERIALS] + [np.asarray(s, np.uint8) for s in screens]
        sizes = [(_TILE_M[m], _TILE_M[m]) for m in MATERIALS] + [(SCREEN_W_M, SCREEN_Z_M[1] - SCREEN_Z_M[0])] * len(
            screens
        )
        pyramids = []
        for img in images:
            lv: list[NDArray[np.float32]] = [img.astype(np.float32)]
            while min(lv[-1].shape[:2]) >= 4:
                h, w = lv[-1].shape[:2]
                half = cv2.resize(lv[-1], (max(1, w // 2), max(1, h // 2)), interpolation=cv2.INTER_AREA)
                lv.append(np.asarray(half, np.float32))
            pyramids.append(lv)
        n_lv = max(len(p) for p in pyramids)
        offset = np.zeros((len(images), n_lv), np.int64)
        shape = np.ones((len(images), n_lv, 2), np.int64)
        chunks, at = [], 0
        for m, lv in enumerate(pyramids):
            for li, a in enumerate(lv):
                offset[m, li], shape[m, li] = at, a.shape[:2]
                chunks.append(a.reshape(-1, 3))
                at += a.shape[0] * a.shape[1]
        return cls(
            np.ascontiguousarray(np.concatenate(chunks), np.float32),
            offset,
            shape,
            np.array([len(p) for p in pyramids], np.int64),
            np.array(sizes, np.float64),
            np.array([True] * len(MATERIALS) + [False] * len(screens)),
        )
