"""The object search (navrl.sensors.object_detection) against scikit-learn, OpenCV and known homographies."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from navrl.sensors.object_detection import (
    DetectorConfig,
    ObjectDetector,
    _exact_in_f32,
    estimate_bandwidth,
    mean_shift,
    ratio_matches,
    squared_norms,
    unproject,
)
from navrl.sensors.rgb_camera import Appearance, RGBCameraConfig, render_rgb
from navrl.sensors.textures import reference_images
from navrl.worlds.floorplan import stack_plans
from navrl.worlds.office_monitors import office_monitors
from navrl.worlds.waypoint_scenes import viktoria_office

sklearn_cluster = pytest.importorskip("sklearn.cluster")
cv2.setNumThreads(1)  # one core, as the detector runs per robot; threads only contend on the 2-core machine


@pytest.fixture(scope="module")
def scene() -> tuple:
    st = stack_plans([viktoria_office(0)])
    mons = office_monitors(0)
    return st, Appearance.build(st, [mons]), Appearance.build(st), mons


def clutter(st: object, bare: Appearance, rng: np.random.Generator, size: int) -> tuple[np.ndarray, np.ndarray]:
    """An office view without monitors (their boxes plain casing) from a random pose in the aisles, and its pose."""
    x = rng.choice([3.8, 9.4, 15.5, 20.5]) if rng.random() < 0.7 else rng.uniform(-1.0, 20.5)
    y = rng.uniform(-4.0, 5.0) if x in (3.8, 9.4, 15.5, 20.5) else 0.0
    pose = np.array([x, y, rng.uniform(-np.pi, np.pi), rng.uniform(1.0, 1.6)])
    cfg = RGBCameraConfig(height=size, width=size)
    img = render_rgb(st, bare, np.zeros(1, np.int64), pose[None, :3], pose[3:], cfg).rgb[0]
    return img, pose


def random_patch(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    """Clutter rich in keypoints: smooth colour blotches under random rectangles, circles and lines."""
    small = rng.uniform(0, 255, (max(2, h // 10), max(2, w // 10), 3)).astype(np.uint8)
    img = np.ascontiguousarray(cv2.resize(small, (w, h), interpolation=cv2.INTER_CUBIC))
    for _ in range(12):
        colour = tuple(int(v) for v in rng.integers(0, 256, 3))
        p, q = (int(rng.integers(0, w)), int(rng.integers(0, h))), (int(rng.integers(0, w)), int(rng.integers(0, h)))
        kind = rng.integers(0, 3)
        if kind == 0:
            cv2.rectangle(img, p, q, colour, -1)
        elif kind == 1:
            cv2.circle(img, p, int(rng.integers(3, 20)), colour, -1)
        else:
            cv2.line(img, p, q, colour, 2)
    return img


def test_mean_shift_labels_equal_scikit_learn(scene: tuple) -> None:
    rng = np.random.default_rng(1)
    for trial in range(10):
        n_blobs = int(rng.integers(1, 6))
        centres = rng.uniform(0, 1000, (n_blobs, 2))
        parts = [c + rng.normal(0, rng.uniform(5, 60), (int(rng.integers(10, 150)), 2)) for c in centres]
        parts.append(rng.uniform(0, 1000, (int(rng.integers(0, 100)), 2)))
        x = np.concatenate(parts)
        if trial == 9:  # real keypoints: a rendered office frame's SIFT positions
            img = render_rgb(scene[0], scene[1], np.zeros(1, np.int64), np.array([[9.4, -3.5, 1.2]]), np.array([1.3]),
                             RGBCameraConfig(height=512, width=512)).rgb[0]  # fmt: skip
            x = np.array([k.pt for k in cv2.SIFT_create().detect(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY))], np.float64)
        bw = sklearn_cluster.estimate_bandwidth(x, quantile=0.2, n_samples=500)
        assert estimate_bandwidth(x, 0.2, 500) == pytest.approx(bw, rel=1e-12)
        ours, centres_ours = mean_shift(x, bw)
        ref = sklearn_cluster.MeanShift(bandwidth=bw, bin_seeding=True).fit(x)
        assert len(centres_ours) == len(ref.cluster_centers_)
        pairs = set(zip(ours.tolist(), ref.labels_.tolist(), strict=True))  # equal up to permutation: a bijection
        assert len(pairs) == len(set(ours.tolist())) == len(set(ref.labels_.tolist())), trial


def test_ratio_matches_equal_opencv_knn(scene: tuple) -> None:
    st, app, _, _ = scene
    img = render_rgb(st, app, np.zeros(1, np.int64), np.array([[9.4, 2.0, 0.0]]), np.array([1.2]),
                     RGBCameraConfig(height=512, width=512)).rgb[0]  # fmt: skip
    sift = cv2.SIFT_create()
    _, q = sift.detectAndCompute(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY), None)
    refs = [sift.detectAndCompute(cv2.cvtColor(r, cv2.COLOR_RGB2GRAY), None)[1] for r in reference_images()]
    segments = np.cumsum([0] + [len(d) for d in refs])
    bf = cv2.BFMatcher(cv2.NORM_L2)
    # SIFT's whole-number descriptors take the float32 product (cached norms or not); halves the float64 one
    for scale, norms, exact in ((1.0, False, True), (1.0, True, True), (0.5, False, False)):
        qs, rs = q * np.float32(scale), [d * np.float32(scale) for d in refs]
        train = np.concatenate(rs)
        assert _exact_in_f32(train, squared_norms(train)) is exact
        qi, ti, ri = ratio_matches(qs, train, segments, 0.8, squared_norms(train) if norms else None)
        for r, d in enumerate(rs):
            expect = {(m.queryIdx, m.trainIdx) for m, n in bf.knnMatch(qs, d, k=2) if m.distance < 0.8 * n.distance}
            got = {(int(a), int(b) - int(segments[r])) for a, b, c in zip(qi, ti, ri, strict=True) if c == r}
            assert got == expect and len(expect) > 0, (scale, norms)


def test_known_homographies_are_recovered(scene: tuple) -> None:
    """A reference warped by a known H (rotation, scale 0.5-2, perspective) onto office clutter: the detected box
    corners lie within 3 px of the true ones. Shrunk references are blurred first (a camera averages over its
    pixels; plain bilinear resampling at half scale aliases the text into other descriptors)."""
    st, _, bare, _ = scene
    rng = np.random.default_rng(5)
    refs = reference_images()
    cfg = RGBCameraConfig(height=640, width=640)
    det = ObjectDetector(refs, cfg, (640, 640))
    for trial, (scale, angle, r) in enumerate([(0.5, 20.0, 2), (1.0, 25.0, 1), (2.0, -10.0, 2), (1.4, 60.0, 0),
                                               (0.8, -35.0, 1), (0.5, -5.0, 0), (0.5, 45.0, 1)]):  # fmt: skip
        ref = refs[r]
        h, w = ref.shape[:2]
        rot = cv2.getRotationMatrix2D((w / 2, h / 2), angle, scale)
        hm = np.vstack([rot, [0.0, 0.0, 1.0]])
        hm[2, :2] = rng.uniform(-4e-4, 4e-4, 2)  # perspective
        corners = np.array([[0, 0], [w - 1, 0], [w - 1, h - 1], [0, h - 1]], np.float64)
        proj = cv2.perspectiveTransform(corners.reshape(-1, 1, 2), hm).reshape(4, 2)
        hm[:2, 2] += 320 - proj.mean(0)  # centre it in the frame
        true = cv2.perspectiveTransform(corners.reshape(-1, 1, 2), hm).reshape(4, 2)
        img, pose = clutter(st, bare, rng, 640)
        src = cv2.GaussianBlur(ref, (0, 0), 0.5 / scale) if scale < 1 else ref  # anti-aliased, as a camera averages
        warped = cv2.warpPerspective(src, hm, (640, 640), flags=cv2.INTER_LINEAR)
        mask = cv2.warpPerspective(np.full((h, w), 255, np.uint8), hm, (640, 640), flags=cv2.INTER_NEAREST) > 0
        img[mask] = warped[mask]
        found = det.detect(img, np.full((640, 640), 3.0, np.float32), pose)
        assert len(found) >= 1, trial
        k = int(np.argmax(found.inliers))
        assert found.reference[k] == r
        assert np.abs(found.corners[k] - true).max() <= 3.0, (trial, found.corners[k] - true)


def test_no_false_detections_on_clutter(scene: tuple) -> None:
    """100 office views without monitors, half with a patch of random shapes and blotches pasted in: at most 2 %
    of the frames hold a detection. (Screenshots that are not references fool it more often: see the benchmark.)"""
    st, _, bare, _ = scene
    rng = np.random.default_rng(7)
    cfg = RGBCameraConfig(height=320, width=320)
    det = ObjectDetector(reference_images(), cfg, (320, 320))
    frames_with = 0
    for i in range(100):
        img, pose = clutter(st, bare, rng, 320)
        if i % 2:
            patch = random_patch(rng, int(rng.integers(60, 160)), int(rng.integers(60, 160)))
            y, x = rng.integers(0, 320 - patch.shape[0]), rng.integers(0, 320 - patch.shape[1])
            img[y : y + patch.shape[0], x : x + patch.shape[1]] = patch
        frames_with += len(det.detect(img, np.full((320, 320), 3.0, np.float32), pose)) > 0
    assert frames_with <= 2


def test_head_on_monitor_is_found_and_placed(scene: tuple) -> None:
    st, app, _, mons = scene
    k = 22
    c, nrm = mons.centres[k], mons.normals[k]
    cam = c + 1.6 * nrm
    pose = np.array([cam[0], cam[1], np.arctan2(-nrm[1], -nrm[0]), 1.3])
    cfg = RGBCameraConfig(height=1024, width=1024)
    img = render_rgb(st, app, np.zeros(1, np.int64), pose[None, :3], pose[3:], cfg).rgb[0]
    depth = render_rgb(st, app, np.zeros(1, np.int64), pose[None, :3], pose[3:], RGBCameraConfig(256, 256)).depth[0]
    found = ObjectDetector(reference_images(), cfg, (256, 256)).detect(img, depth, pose)
    near = np.linalg.norm(found.points[:, None, :] - mons.centres[None], axis=2)  # (found, monitors)
    assert (near.min(1) < 0.1).all()  # every detection is a monitor (the neighbours are in view too)
    k_best = int(np.argmin(near[:, k]))
    assert near[k_best, k] < 0.05 and found.reference[k_best] == mons.screen[k]


def test_unproject_then_project_returns_the_pixel(scene: tuple) -> None:
    st, app, _, _ = scene
    rng = np.random.default_rng(2)
    cfg = RGBCameraConfig(height=200, width=300, hfov_deg=90.0)
    pose = np.array([9.4, -1.0, 0.7, 1.2])
    frame = render_rgb(st, app, np.zeros(1, np.int64), pose[None, :3], pose[3:], cfg)
    rows, cols = rng.integers(0, 200, 500), rng.integers(0, 300, 500)
    pix = np.stack([cols + 0.5, rows + 0.5], 1)
    pts = unproject(pix, frame.depth[0], cfg, pose)
    d = pts - pose[[0, 1, 3]]
    c, s = np.cos(pose[2]), np.sin(pose[2])
    fwd, left = d[:, 0] * c + d[:, 1] * s, -d[:, 0] * s + d[:, 1] * c
    back = np.stack([150 - cfg.focal_px * left / fwd, 100 - cfg.focal_px * d[:, 2] / fwd], 1)
    assert np.abs(back - pix).max() <= 0.5
    np.testing.assert_allclose(fwd, frame.depth[0, rows, cols], rtol=1e-6)  # on the rendered surface
    hit = frame.uv[0, rows, cols]  # side faces: u along the face, v the height of the hit
    side = np.isin(frame.surface[0, rows, cols], (1, 2))
    np.testing.assert_allclose(pts[side, 2], hit[side, 1], atol=1e-4)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"ratio": 1.0}, "ratio"), ({"ratio": 0.0}, "ratio"), ({"min_matches": 3}, "min_matches"),
     ({"ransac_px": 0.0}, "ransac_px"), ({"bandwidth_quantile": 0.0}, "bandwidth_quantile"),
     ({"bandwidth_quantile": 1.5}, "bandwidth_quantile")],
)  # fmt: skip
def test_detector_config_rejects_bad_values(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        DetectorConfig(**kwargs)


def test_detector_rejects_bad_input() -> None:
    cfg = RGBCameraConfig(height=64, width=64)
    refs = reference_images()
    with pytest.raises(ValueError, match="at least one reference"):
        ObjectDetector([], cfg, (64, 64))
    with pytest.raises(ValueError, match="at least 32 px"):
        ObjectDetector([refs[0][:20, :200]], cfg, (64, 64))
    with pytest.raises(ValueError, match=r"fewer than DetectorConfig\.min_matches"):
        ObjectDetector([np.full((64, 64, 3), 128, np.uint8)], cfg, (64, 64))
    det = ObjectDetector(refs, cfg, (32, 32))
    pose = np.array([0.0, 0.0, 0.0, 1.0])
    depth = np.ones((32, 32), np.float32)
    for bad in (np.zeros((64, 64, 3), np.float32), np.zeros((64, 64, 4), np.uint8), np.zeros(64, np.uint8)):
        with pytest.raises(ValueError, match="H x W x 3"):
            det.detect(bad, depth, pose)
    with pytest.raises(ValueError, match="must be 64 x 64"):
        det.detect(np.zeros((32, 64, 3), np.uint8), depth, pose)
    with pytest.raises(ValueError, match="depth must be"):
        det.detect(np.zeros((64, 64, 3), np.uint8), np.ones((64, 64), np.float32), pose)
