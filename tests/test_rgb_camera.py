"""The RGB camera (navrl.sensors.rgb_camera): its geometry against the depth camera, its screens against references."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from navrl.sensors.camera import SURFACE_NONE, CameraConfig, render_columns
from navrl.sensors.rgb_camera import NO_MATERIAL, Appearance, RGBCameraConfig, render_rgb
from navrl.sensors.textures import N_SCREENS, SCREEN_BASE, SCREEN_PX, reference_images, screen_image
from navrl.worlds.floorplan import CEILING, FLOOR, WALL, FloorPlanStack, open_floor_distance, stack_plans
from navrl.worlds.office_monitors import office_monitors
from navrl.worlds.waypoint_scenes import viktoria_office


@pytest.fixture(scope="module")
def office() -> tuple[FloorPlanStack, Appearance, object]:
    plan = viktoria_office(0)
    mons = office_monitors(0)
    st = stack_plans([plan])
    return st, Appearance.build(st, [mons]), mons


def project(cfg: RGBCameraConfig, cam: np.ndarray, yaw: float, p: np.ndarray) -> np.ndarray:
    """Pixel coordinates (x right, y down, pixel centres at + 0.5) of world points ``p`` (K, 3)."""
    d = p - cam
    c, s = np.cos(yaw), np.sin(yaw)
    fwd, left = d[:, 0] * c + d[:, 1] * s, -d[:, 0] * s + d[:, 1] * c
    f = cfg.focal_px
    return np.stack([cfg.width / 2 - f * left / fwd, cfg.height / 2 - f * d[:, 2] / fwd], 1)


def random_stack(rng: np.random.Generator) -> FloorPlanStack:
    """A walled 0.1 m plan with random boxes of random heights and a doorway out of the plan."""
    ny, nx = 80, 100
    h = np.zeros((ny, nx), np.float32)
    lab = np.full((ny, nx), FLOOR, np.uint8)
    for _ in range(30):
        w, d = rng.integers(1, 12, size=2)
        x, y = rng.integers(0, nx - w), rng.integers(0, ny - d)
        h[y : y + d, x : x + w] = rng.choice([rng.uniform(0.1, 1.5), rng.uniform(1.5, 2.9), 3.0])
        lab[y : y + d, x : x + w] = rng.integers(3, 41)
    for s in (np.s_[:2, :], np.s_[-2:, :], np.s_[:, :2], np.s_[:, -2:]):
        h[s], lab[s] = 3.0, WALL
    h[:2, 40:60], lab[:2, 40:60] = 0.0, FLOOR
    return FloorPlanStack(h[None], lab[None], -1.0, 2.0, 0.1, 3.0)


def test_rgb_depth_equals_depth_camera_on_every_pixel(office: tuple) -> None:
    rng = np.random.default_rng(0)
    cases = [(office[0], office[1])]
    for _ in range(3):
        st = random_stack(rng)
        cases.append((st, Appearance.build(st)))
    cfg = RGBCameraConfig(height=96, width=128, hfov_deg=90.0, max_range_m=12.0)
    dc = CameraConfig(height=96, width=128, hfov_deg=90.0, max_range_m=12.0)
    for st, app in cases:
        x0, y0 = st.x0, st.y0
        ny, nx = st.heights.shape[1:]
        n = 24
        pose = np.stack([rng.uniform(x0 + 0.3, x0 + nx * 0.1 - 0.3, n), rng.uniform(y0 + 0.3, y0 + ny * 0.1 - 0.3, n),
                         rng.uniform(-np.pi, np.pi, n)], 1)  # fmt: skip
        z = rng.uniform(0.2, 2.8, n)
        ix = np.floor((pose[:, 0] - x0) / 0.1).astype(int)
        iy = np.floor((pose[:, 1] - y0) / 0.1).astype(int)
        keep = st.heights[0, iy, ix] < z  # cameras in free space
        pose, z = pose[keep], z[keep]
        world = np.zeros(len(z), np.int64)
        frame = render_rgb(st, app, world, pose, z, cfg, open_floor=open_floor_distance(st.heights[0])[None])
        depth = np.zeros((len(z), 96, 128), np.float32)
        label = np.zeros((len(z), 96, 128), np.uint8)
        render_columns(*st, np.zeros((0, 0, 0), np.uint8), world, pose, z, np.arange(len(z)), dc.column_tangents(),
                       dc.row_tangents(), 12.0, 12.0, FLOOR, CEILING, WALL, depth, label)  # fmt: skip
        hit = depth < 12.0
        assert hit.mean() > 0.5
        np.testing.assert_allclose(frame.depth[hit], depth[hit], rtol=1e-5, atol=1e-5)
        assert (frame.surface[hit] != SURFACE_NONE).all() and (frame.material[hit] != NO_MATERIAL).all()
        assert (frame.depth[~hit] >= 12.0 - 1e-4).all()
        assert np.isfinite(frame.uv[hit]).all()


def test_head_on_monitor_renders_its_reference(office: tuple) -> None:
    """Seen head-on, a screen rectified by the homography of its projected corners is its reference image up to
    resampling (the reference taken to the rendered size and back): normalised cross-correlation >= 0.9."""
    st, app, mons = office
    refs = reference_images()
    h, w = SCREEN_PX
    for k in (0, 13, 26, 39):
        c, nrm = mons.centres[k], mons.normals[k]
        left = np.array([nrm[1], -nrm[0], 0.0])  # the viewer's left, looking along -normal
        corners = np.array([c + 0.5 * mons.screen_w_m * left, c - 0.5 * mons.screen_w_m * left] * 2)
        corners = corners[[0, 1, 3, 2]]
        corners[:, 2] = [mons.screen_z_m[1]] * 2 + [mons.screen_z_m[0]] * 2
        for res, dist in ((256, 0.45), (1024, 1.2)):
            cfg = RGBCameraConfig(height=res, width=res)
            cam = c + dist * nrm
            cam[2] = c[2] + (0.1 if dist > 1 else 0.0)  # above the chair
            yaw = float(np.arctan2(-nrm[1], -nrm[0]))
            frame = render_rgb(st, app, np.zeros(1, np.int64), np.array([[cam[0], cam[1], yaw]]), cam[2:], cfg)
            img = frame.rgb[0]
            px = project(cfg, cam, yaw, corners).astype(np.float32)
            dst = np.array([[0, 0], [w, 0], [w, h], [0, h]], np.float32)
            rect = cv2.warpPerspective(img, cv2.getPerspectiveTransform(px, dst), (w, h), flags=cv2.INTER_LINEAR)
            size = round(float(px[1, 0] - px[0, 0]))
            ref = cv2.cvtColor(refs[mons.screen[k]], cv2.COLOR_RGB2GRAY).astype(np.float64)
            if size < w:
                small = cv2.resize(ref, (size, round(size * h / w)), interpolation=cv2.INTER_AREA)
                ref = cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
            a = cv2.cvtColor(rect, cv2.COLOR_RGB2GRAY).astype(np.float64)
            a, ref = a - a.mean(), ref - ref.mean()
            ncc = (a * ref).sum() / np.sqrt((a * a).sum() * (ref * ref).sum())
            assert ncc >= 0.9, (k, res, ncc)
            centre = np.round(project(cfg, cam, yaw, c[None])[0] - 0.5).astype(int)
            assert frame.material[0, centre[1], centre[0]] == SCREEN_BASE + mons.screen[k]


def test_deterministic_noise_blur_and_office_monitors(office: tuple) -> None:
    st, app, mons = office
    assert len(mons) == 40 and sorted(np.bincount(mons.screen, minlength=3)) != [0, 0, 40]
    assert (np.abs(mons.normals).sum(1) == 1).all()
    pose, z = np.array([[9.4, -3.0, np.pi / 2]]), np.array([1.3])
    cfg = RGBCameraConfig(height=64, width=64)
    a = render_rgb(st, app, np.zeros(1, np.int64), pose, z, cfg).rgb
    b = render_rgb(st, app, np.zeros(1, np.int64), pose, z, cfg).rgb
    assert np.array_equal(a, b) and a.std() > 10
    noisy = RGBCameraConfig(height=64, width=64, noise_std=5.0, blur_sigma_px=1.0)
    n1 = render_rgb(st, app, np.zeros(1, np.int64), pose, z, noisy, np.random.default_rng(3)).rgb
    n2 = render_rgb(st, app, np.zeros(1, np.int64), pose, z, noisy, np.random.default_rng(3)).rgb
    assert np.array_equal(n1, n2) and not np.array_equal(n1, a)
    assert 2.0 < np.abs(n1.astype(float) - a).mean() < 20.0
    with pytest.raises(ValueError, match="rng"):
        render_rgb(st, app, np.zeros(1, np.int64), pose, z, noisy)


def test_shipped_references_are_the_generated_screens() -> None:
    """Exactly under the OpenCV that drew them; under another (its text rasterised differently) the same
    screens up to the text: most pixels equal and a high normalised cross-correlation."""
    import cv2

    from navrl.sensors.textures import SCREENS_MADE_WITH

    refs = reference_images()
    assert len(refs) == N_SCREENS == 3
    for k, ref in enumerate(refs):
        assert ref.shape == (*SCREEN_PX, 3) and ref.dtype == np.uint8
        drawn = screen_image(k)
        if cv2.__version__ == SCREENS_MADE_WITH:
            assert np.array_equal(ref, drawn)
        else:
            a, b = ref.astype(float).ravel(), drawn.astype(float).ravel()
            ncc = np.dot(a - a.mean(), b - b.mean()) / (np.std(a) * np.std(b) * a.size)
            assert np.mean(np.all(ref == drawn, axis=2)) > 0.85 and ncc > 0.9, (k, ncc)
    assert not np.array_equal(refs[0], refs[1])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"height": 0}, "height"), ({"width": 4096}, "width"), ({"hfov_deg": 180.0}, "hfov_deg"),
     ({"max_range_m": 0.0}, "max_range_m"), ({"noise_std": -1.0}, "noise_std"), ({"blur_sigma_px": 50}, "blur")],
)  # fmt: skip
def test_rgb_config_rejects_bad_values(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        RGBCameraConfig(**kwargs)


def test_open_floor_stride_terminates_where_it_hung() -> None:
    """Regression: at this office pose a stride landed on the next floor crossing in a cell whose exit rounded
    below it, and jumped there forever. With strides the image equals the cast without them."""
    plan = viktoria_office(0)
    st = stack_plans([plan])
    cam = CameraConfig(height=64, width=64, hfov_deg=90.0, max_range_m=10.0)
    out = []
    for of in (open_floor_distance(plan.heights)[None], np.zeros((0, 0, 0), np.uint8)):
        depth, label = np.zeros((1, 64, 64), np.float32), np.zeros((1, 64, 64), np.uint8)
        render_columns(*st, of, np.zeros(1, np.int64), np.array([[9.4, 1.0, 0.0]]), np.array([1.3]),
                       np.zeros(1, np.int64), cam.column_tangents(), cam.row_tangents(), 10.0, 10.0, FLOOR, CEILING,
                       WALL, depth, label)  # fmt: skip
        out.append(depth)
    np.testing.assert_allclose(out[0], out[1], rtol=1e-5, atol=1e-5)
