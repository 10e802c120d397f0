"""SIFT object detection with mean-shift clustering and RANSAC homographies (seed 004 §2.2.5, §3.6, §3.7).

Per frame, as §3.7 and the authors' code do (:meth:`ObjectDetector.detect`):

1. **Keypoints**: grayscale; SIFT keypoints and descriptors (OpenCV's ``cv2.SIFT_create``, default
   parameters; the seed used opencv-contrib 3.4.2.16, where SIFT lived in ``xfeatures2d``).
2. **Clusters**: mean-shift on the keypoints' pixel positions (:func:`mean_shift`), so one image can hold
   several objects: flat kernel, bandwidth estimated at quantile ``bandwidth_quantile`` (code: 0.2) from at
   most ``bandwidth_samples`` (code: 500) keypoints (:func:`estimate_bandwidth`), bin seeding, every point
   assigned to its nearest centre; no clusters (and no detection) when the bandwidth is below
   ``min_bandwidth_px`` (code: 0.1 px). The same rules as scikit-learn's ``MeanShift(bin_seeding=True)``
   (its labels are the tests' oracle), in numba: scikit-learn took 30-380 ms per frame here, more than SIFT.
3. **Matching**: brute-force L2 2-nearest-neighbour matching of every keypoint against every reference at
   once (:func:`ratio_matches`, one matrix product: SIFT descriptors are whole numbers, so the distances
   are exact and equal OpenCV's ``BFMatcher.knnMatch(k=2)``), Lowe's ratio test ``d1 < ratio d2``
   (§2.2.5: 0.8); per cluster and reference, with more than ``min_matches`` (code: 10) good matches, a
   RANSAC homography (``cv2.findHomography``, reprojection threshold ``ransac_px``, code: 5 px) from the
   reference to the frame; accepted only if every inlier lies inside the projected reference box (code);
   per cluster the reference with the most inliers is kept.
4. **Placement**: the object's pixel is the centre (the corners' mean) of the projected box, scaled to the
   depth image and unprojected with its depth as §3.6 does (:func:`unproject`): pixel (u, v) in continuous
   coordinates (pixel centres at + 0.5) looks along ``(1, (W / 2 - u) / f, (H / 2 - v) / f)`` in FLU and the
   depth is the distance to the image plane. The world point is what the voxel map counts as a target
   detection (``VoxelMap3D.add_detections("target", ...)``; code: threshold 2).

Pixel coordinates of keypoints and boxes are OpenCV's (centre of pixel 0 at 0); :class:`Detections` gives
the centre in continuous coordinates too.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import cv2
import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_int, check_range
from navrl.sensors.rgb_camera import RGBCameraConfig

MIN_REFERENCE_PX = 32
"""Smallest side of a reference image [px]."""
STAGES = ("sift", "mean_shift", "matching", "unprojection")
"""The timed stages of :meth:`ObjectDetector.detect` (``matching`` includes the RANSAC fits)."""


@dataclass(frozen=True)
class DetectorConfig:
    """Parameters of the object search (module docstring; defaults: §2.2.5 and the authors' code)."""

    ratio: float = 0.8
    """Lowe's ratio: a match is good when its distance is below ``ratio`` x the second best's, in (0, 1)."""
    min_matches: int = 10
    """A homography is fitted with more than this many good matches, >= 4 (code: 10; a homography needs 4)."""
    ransac_px: float = 5.0
    """RANSAC reprojection threshold [px], > 0 (code: 5)."""
    bandwidth_quantile: float = 0.2
    """Quantile of the keypoint distances that sets the mean-shift bandwidth, in (0, 1] (code: 0.2)."""
    bandwidth_samples: int = 500
    """Keypoints sampled to estimate the bandwidth, >= 1 (code: 500)."""
    min_bandwidth_px: float = 0.1
    """Below this bandwidth [px] a frame has no clusters, >= 0 (code: 0.1)."""
    max_iter: int = 300
    """Mean-shift iterations per seed, >= 1 (scikit-learn's default)."""
    refine: bool = True
    """navrl's addition: refit an accepted box by least squares over every good match of its reference in the
    frame within ``ransac_px`` of its homography (a cluster often holds only part of a large object, and a box
    extrapolated from a part is off by pixels). False: the code's box, from the cluster's RANSAC fit."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.ratio", self.ratio, 0.0, 1.0, low_open=True, high_open=True)
        check_int(f"{name}.min_matches", self.min_matches, 4)
        check_range(f"{name}.ransac_px", self.ransac_px, 0.0, 1000.0, low_open=True)
        check_range(f"{name}.bandwidth_quantile", self.bandwidth_quantile, 0.0, 1.0, low_open=True)
        check_int(f"{name}.bandwidth_samples", self.bandwidth_samples, 1)
        check_range(f"{name}.min_bandwidth_px", self.min_bandwidth_px, 0.0, 1e6)
        check_int(f"{name}.max_iter", self.max_iter, 1)


# ----------------------------------------------------------------------------- mean-shift
def estimate_bandwidth(points: NDArray[np.float64], quantile: float = 0.2, n_samples: int | None = 500) -> float:
    """scikit-learn's ``estimate_bandwidth(X, quantile, n_samples, random_state=0)``: the mean over (at most
    ``n_samples``, drawn by ``RandomState(0).permutation``) points of the distance to their k-th nearest
    sample, itself included, k = max(1, int(samples x quantile))."""
    x = np.asarray(points, np.float64)
    if n_samples is not None:
        x = x[np.random.RandomState(0).permutation(x.shape[0])[:n_samples]]
    m = x.shape[0]
    if m == 0:
        return 0.0
    k = max(1, int(m * quantile))
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(-1)
    kth = np.sqrt(np.partition(d2, k - 1, axis=1)[:, k - 1])
    return float(kth.sum() / m)


@nb.njit(cache=True)
def _climb(x: NDArray[np.float64], seeds: NDArray[np.float64], bw: float, max_iter: int,
           centres: NDArray[np.float64], counts: NDArray[np.int64]) -> None:  # fmt: skip
    """scikit-learn's ``_mean_shift_single_seed`` for every seed: flat-kernel means until they move <= 1e-3 bw;
    ``counts`` the points within bw of the last mean before the final step (0: no point near the seed)."""
    n, dim = x.shape
    bw2 = bw * bw
    stop = 1e-3 * bw
    mean = np.empty(dim)
    acc = np.empty(dim)
    for s in range(seeds.shape[0]):
        mean[:] = seeds[s]
        it = 0
        count = 0
        while True:
            count = 0
            acc[:] = 0.0
            for p in range(n):
                d2 = 0.0
                for c in range(dim):
                    d2 += (x[p, c] - mean[c]) ** 2
                if d2 <= bw2:
                    count += 1
                    for c in range(dim):
                        acc[c] += x[p, c]
            if count == 0:
                break
            shift2 = 0.0
            for c in range(dim):
                v = acc[c] / count
                shift2 += (v - mean[c]) ** 2
                mean[c] = v
            if math.sqrt(shift2) <= stop or it == max_iter:
                break
            it += 1
        centres[s] = mean
        counts[s] = count


def mean_shift(
    points: NDArray[np.floating[Any]], bandwidth: float, max_iter: int = 300
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Labels (n,) and centres (K, D) of scikit-learn's ``MeanShift(bandwidth, bin_seeding=True).fit(points)``
    (flat kernel; seeds at the occupied bins of side ``bandwidth``, or the points when every point has its own
    bin; near-duplicate modes merged, the stronger kept; every point labelled with its nearest centre)."""
    x = np.ascontiguousarray(points, np.float64)
    if x.ndim != 2 or x.shape[0] == 0:
        raise ValueError(f"mean_shift points must be a non-empty (n, D) array; got shape {x.shape}")
    check_range("mean_shift bandwidth", bandwidth, 0.0, math.inf, low_open=True)
    bins = np.unique(np.round(x / bandwidth), axis=0)
    # scikit-learn stores bin seeds as float32 and scales them by its (float64) bandwidth
    seeds = x if len(bins) == len(x) else bins.astype(np.float32) * np.float64(bandwidth)
    centres = np.empty((len(seeds), x.shape[1]))
    counts = np.empty(len(seeds), np.int64)
    _climb(x, np.ascontiguousarray(seeds, np.float64), float(bandwidth), int(max_iter), centres, counts)
    modes = {tuple(c): int(n) for c, n in zip(centres.tolist(), counts.tolist(), strict=True) if n > 0}
    if not modes:
        raise ValueError(f"mean_shift: no point within bandwidth {bandwidth} of any seed")
    ordered = sorted(modes.items(), key=lambda t: (t[1], t[0]), reverse=True)
    cand = np.array([c for c, _ in ordered], np.float64)
    unique = np.ones(len(cand), np.bool_)
    for i in range(len(cand)):
        if unique[i]:
            unique[np.sqrt(((cand - cand[i]) ** 2).sum(1)) <= bandwidth] = False
            unique[i] = True
    kept = cand[unique]
    labels = np.argmin(((x[:, None, :] - kept[None]) ** 2).sum(-1), axis=1).astype(np.int64)
    return labels, kept


# ----------------------------------------------------------------------------- matching
EXACT_F32_NORM2 = float(2**22)
"""Largest squared descriptor norm for which whole-number descriptors' squared distances are exact in float32
(every partial sum a whole number below 2^24; OpenCV's SIFT descriptors have norm ~512, squared ~2.6e5)."""


def squared_norms(descriptors: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
    """(n,) squared L2 norms of ``descriptors`` (n, D), in float64."""
    d = np.asarray(descriptors, np.float64)
    return (d * d).sum(1)


_BLAS: list[Any] = []


def one_blas_thread() -> Any:
    """A context in which numpy's BLAS runs on one thread (threadpoolctl). The frame's product is small (~100 x
    ~600 x 128): BLAS's own threads only add synchronisation, which on a loaded machine cost 10-30 x the product's
    CPU time (the speed benchmark's first "before"); the detector is meant for one core."""
    if not _BLAS:
        from threadpoolctl import ThreadpoolController

        _BLAS.append(ThreadpoolController())
    return _BLAS[0].limit(limits=1, user_api="blas")


def _exact_in_f32(d: NDArray[np.float32], norm2: NDArray[np.float64]) -> bool:
    return bool(len(d) == 0 or (norm2.max() <= EXACT_F32_NORM2 and d.min() >= 0 and np.array_equal(d, np.rint(d))))


def ratio_matches(
    query: NDArray[np.float32],
    train: NDArray[np.float32],
    segments: NDArray[np.int64],
    ratio: float,
    train_norm2: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Lowe's ratio test for every query descriptor against every train segment at once.

    ``train`` (T, 128) stacks the references' descriptors, reference r owning rows ``segments[r]:segments[r+1]``
    (each at least 2); ``train_norm2`` its :func:`squared_norms` (cached by the caller; None: computed). Returns
    (query index, train index, reference) of every good match: the nearest train descriptor of that reference at
    L2 distance below ``ratio`` x the second nearest's, distances rounded to float32 as OpenCV's
    ``BFMatcher(NORM_L2).knnMatch(k=2)`` gives them (exact for whole-number descriptors). Whole, non-negative
    descriptors of squared norm <= :data:`EXACT_F32_NORM2` (SIFT's) take one float32 matrix product, whose
    squared distances are then exact and equal the float64 ones; others one float64 product."""
    q = np.asarray(query, np.float32)
    t = np.asarray(train, np.float32)
    if len(q) == 0:
        e = np.zeros(0, np.int64)
        return e, e, e
    tn = squared_norms(t) if train_norm2 is None else np.asarray(train_norm2, np.float64)
    qn = squared_norms(q)
    with one_blas_thread():
        if _exact_in_f32(q, qn) and _exact_in_f32(t, tn):
            d2 = q @ t.T
            d2 *= np.float32(-2.0)
            d2 += qn.astype(np.float32)[:, None]
            d2 += tn.astype(np.float32)[None, :]
        else:
            q64, t64 = q.astype(np.float64), t.astype(np.float64)
            d2 = qn[:, None] + tn[None, :] - 2.0 * (q64 @ t64.T)
    np.maximum(d2, 0.0, out=d2)
    rows = np.arange(len(q))
    qi, ti, ri = [], [], []
    for r in range(len(segments) - 1):
        block = d2[:, segments[r] : segments[r + 1]]
        two = np.argpartition(block, 1, axis=1)[:, :2]
        pair = np.take_along_axis(block, two, axis=1)
        first = np.argmin(pair, axis=1)
        best = two[rows, first]
        d1 = np.sqrt(pair[rows, first].astype(np.float32)).astype(np.float64)
        dn = np.sqrt(pair[rows, 1 - first].astype(np.float32)).astype(np.float64)
        good = np.flatnonzero(d1 < ratio * dn)
        qi.append(good)
        ti.append(best[good] + segments[r])
        ri.append(np.full(len(good), r, np.int64))
    return np.concatenate(qi), np.concatenate(ti), np.concatenate(ri)


# ----------------------------------------------------------------------------- placement
def unproject(
    pixels: NDArray[np.float64], depth: NDArray[np.float32], camera: RGBCameraConfig, pose: NDArray[np.float64]
) -> NDArray[np.float64]:
    """World points (K, 3) of continuous RGB pixel coordinates ``pixels`` (K, 2: u right, v down) through the
    depth image ``depth`` (h, w) of the same camera (any resolution: the depth pixel holding the scaled point),
    for a camera at ``pose`` (x, y, yaw, z) (module docstring)."""
    px = np.asarray(pixels, np.float64).reshape(-1, 2)
    dh, dw = depth.shape
    col = np.clip(np.floor(px[:, 0] * dw / camera.width).astype(np.int64), 0, dw - 1)
    row = np.clip(np.floor(px[:, 1] * dh / camera.height).astype(np.int64), 0, dh - 1)
    d = depth[row, col].astype(np.float64)
    f = camera.focal_px
    left = (0.5 * camera.width - px[:, 0]) / f * d
    up = (0.5 * camera.height - px[:, 1]) / f * d
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.stack([pose[0] + c * d - s * left, pose[1] + s * d + c * left, pose[3] + up], axis=1)


@dataclass
class Detections:
    """The objects found in one frame (one row per accepted cluster)."""

    corners: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 4, 2)))
    """(K, 4, 2) the projected reference box (OpenCV pixel coordinates: top-left, top-right, bottom-right,
    bottom-left of the reference)."""
    pixel: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    """(K, 2) the box centre in continuous pixel coordinates (u, v)."""
    points: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    """(K, 3) the unprojected world points [m]."""
    reference: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    """(K,) index of the matched reference image."""
    inliers: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    """(K,) RANSAC inliers of the kept homography."""
    keypoints: int = 0
    """SIFT keypoints in the frame."""
    clusters: int = 0
    """Mean-shift clusters in the frame."""

    def __len__(self) -> int:
        return len(self.reference)


def _gray(image: Any, field_name: str) -> NDArray[np.uint8]:
    img = np.asarray(image)
    if img.dtype != np.uint8 or not (img.ndim == 2 or (img.ndim == 3 and img.shape[2] == 3)) or min(img.shape[:2]) < 1:
        raise ValueError(f"{field_name} must be an H x W x 3 (RGB) or H x W uint8 image; got {img.dtype} {img.shape}")
    return np.ascontiguousarray(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY) if img.ndim == 3 else img)


class ObjectDetector:
    """The per-frame object search of §3.7 against ``references`` (module docstring).

    ``camera`` gives the RGB images' size and field of view; ``depth_shape`` the (rows, columns) of the depth
    images frames come with (same pose and field of view). Raises ``ValueError`` on no references, a reference
    smaller than :data:`MIN_REFERENCE_PX` or with fewer SIFT keypoints than ``config.min_matches``.
    """

    def __init__(
        self,
        references: list[Any],
        camera: RGBCameraConfig,
        depth_shape: tuple[int, int],
        config: DetectorConfig | None = None,
    ) -> None:
        self.config = config or DetectorConfig()
        self.camera = camera
        if not references:
            raise ValueError("ObjectDetector.references must hold at least one reference image; got none")
        if len(depth_shape) != 2 or not all(isinstance(v, int | np.integer) and v >= 1 for v in depth_shape):
            raise ValueError(f"ObjectDetector.depth_shape must be (rows, columns) >= 1; got {depth_shape!r}")
        self.depth_shape = (int(depth_shape[0]), int(depth_shape[1]))
        self.sift = cv2.SIFT_create()  # type: ignore[attr-defined]
        descs, sizes = [], []
        for k, ref in enumerate(references):
            g = _gray(ref, f"ObjectDetector.references[{k}]")
            if min(g.shape) < MIN_REFERENCE_PX:
                raise ValueError(
                    f"ObjectDetector.references[{k}] must be at least {MIN_REFERENCE_PX} px on each side; got {g.shape}"
                )
            kp, d = self.sift.detectAndCompute(g, None)
            if d is None or len(kp) < max(self.config.min_matches, 2):
                raise ValueError(
                    f"ObjectDetector.references[{k}] has {len(kp)} SIFT keypoints, fewer than "
                    f"DetectorConfig.min_matches = {self.config.min_matches}"
                )
            descs.append((np.array([p.pt for p in kp], np.float32), d))
            sizes.append(g.shape)
        self.ref_points = [p for p, _ in descs]
        """Keypoint positions of each reference (OpenCV pixel coordinates)."""
        self.train = np.ascontiguousarray(np.concatenate([d for _, d in descs]), np.float32)
        self.segments = np.cumsum([0] + [len(d) for _, d in descs]).astype(np.int64)
        self.train_norm2 = squared_norms(self.train)
        """Squared norms of ``train`` (cached for :func:`ratio_matches`)."""
        h_w = np.array(sizes, np.float64)
        self.ref_corners = [
            np.array([[0, 0], [w - 1, 0], [w - 1, h - 1], [0, h - 1]], np.float32).reshape(-1, 1, 2) for h, w in h_w
        ]

    def match(self, descriptors: NDArray[np.float32]) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
        """:func:`ratio_matches` of a frame's descriptors against every reference (cached train norms)."""
        return ratio_matches(descriptors, self.train, self.segments, self.config.ratio, self.train_norm2)

    def _refine(
        self,
        h: NDArray[np.float64],
        r: int,
        qi: NDArray[np.int64],
        ti: NDArray[np.int64],
        frame_pts: NDArray[np.float32],
        box: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """The box of the least-squares homography over reference ``r``'s good matches within ``ransac_px`` of ``h``
        (``box`` when fewer than 4 agree, or the fit fails)."""
        src = self.ref_points[r][ti - self.segments[r]]
        dst = frame_pts[qi]
        err = np.linalg.norm(cv2.perspectiveTransform(src.reshape(-1, 1, 2), h).reshape(-1, 2) - dst, axis=1)
        ok = err <= self.config.ransac_px
        if ok.sum() < 4:
            return box
        h2, _ = cv2.findHomography(src[ok], dst[ok], 0)
        if h2 is None:
            return box
        new = cv2.perspectiveTransform(self.ref_corners[r], h2).reshape(4, 2)
        return new.astype(np.float64) if np.isfinite(new).all() else box

    def detect(
        self,
        image: Any,
        depth: Any,
        pose: Any,
        timings: dict[str, float] | None = None,
        clock: Callable[[], float] = time.perf_counter,
    ) -> Detections:
        """The objects in ``image`` (camera-sized RGB or grayscale uint8) with ``depth`` (``depth_shape``, the
        distance to the image plane [m]) from a camera at ``pose`` (x, y, yaw, z); ``timings`` accumulates
        seconds of ``clock`` (wall time; ``time.thread_time`` for CPU time) per :data:`STAGES`."""
        c, cam = self.config, self.camera
        t0 = clock()
        gray = _gray(image, "ObjectDetector.detect image")
        if gray.shape != (cam.height, cam.width):
            raise ValueError(f"ObjectDetector.detect image must be {cam.height} x {cam.width}; got {gray.shape}")
        dep = np.asarray(depth, np.float32)
        if dep.shape != self.depth_shape:
            raise ValueError(f"ObjectDetector.detect depth must be {self.depth_shape}; got {dep.shape}")
        pose = np.asarray(pose, np.float64)
        if pose.shape != (4,) or not np.isfinite(pose).all():
            raise ValueError(f"ObjectDetector.detect pose must be a finite (x, y, yaw, z); got {pose!r}")
        kp, desc = self.sift.detectAndCompute(gray, None)
        t1 = clock()
        out = Detections(keypoints=len(kp))
        labels = np.zeros(0, np.int64)
        if len(kp) > 0:
            pts = np.array([p.pt for p in kp], np.float64)
            bw = estimate_bandwidth(pts, c.bandwidth_quantile, c.bandwidth_samples)
            if bw >= c.min_bandwidth_px and bw > 0.0:
                labels, centres = mean_shift(pts, bw, c.max_iter)
                out.clusters = len(centres)
        t2 = clock()
        found: list[tuple[NDArray[np.float64], int, int]] = []
        if out.clusters:
            qi, ti, ri = self.match(desc)
            frame_pts = pts.astype(np.float32)
            for k in range(out.clusters):
                in_k = labels[qi] == k
                best: tuple[NDArray[np.float64], int, int, NDArray[np.float64]] | None = None
                for r in range(len(self.ref_points)):
                    sel = np.flatnonzero(in_k & (ri == r))
                    if len(sel) <= c.min_matches:
                        continue
                    src = self.ref_points[r][ti[sel] - self.segments[r]]
                    dst = frame_pts[qi[sel]]
                    h, mask = cv2.findHomography(src, dst, cv2.RANSAC, c.ransac_px)
                    if h is None:
                        continue
                    box = cv2.perspectiveTransform(self.ref_corners[r], h).reshape(4, 2)
                    if not np.isfinite(box).all():
                        continue
                    inl = dst[mask.ravel() > 0]
                    contour = box.astype(np.float32).reshape(-1, 1, 2)
                    inside = all(cv2.pointPolygonTest(contour, (float(p[0]), float(p[1])), False) >= 0 for p in inl)
                    if inside and len(inl) > 0 and (best is None or len(inl) > best[2]):
                        best = (box.astype(np.float64), r, len(inl), np.asarray(h, np.float64))
                if best is not None:
                    box, r, n_in, h = best
                    if c.refine:
                        box = self._refine(h, r, qi[ri == r], ti[ri == r], frame_pts, box)
                    found.append((box, r, n_in))
        t3 = clock()
        if found:
            out.corners = np.stack([b for b, _, _ in found])
            out.reference = np.array([r for _, r, _ in found], np.int64)
            out.inliers = np.array([n for _, _, n in found], np.int64)
            out.pixel = out.corners.mean(axis=1) + 0.5  # OpenCV's pixel centres at 0; continuous at + 0.5
            out.points = unproject(out.pixel, dep, cam, pose)
        t4 = clock()
        if timings is not None:
            for name, dt in zip(STAGES, (t1 - t0, t2 - t1, t3 - t2, t4 - t3), strict=True):
                timings[name] = timings.get(name, 0.0) + dt
        return out
