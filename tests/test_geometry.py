"""core/geometry.py: the one place angle wrapping, bearings and frames are written."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from navrl.core.geometry import (
    bearing_to,
    body_to_world,
    heading_to,
    rotation_matrix,
    world_to_body,
    wrap_angle,
    wrap_angle_scalar,
)

angles = st.floats(-1e4, 1e4, allow_nan=False)
coords = st.floats(-1e3, 1e3, allow_nan=False)


@settings(deadline=None)  # the first call compiles the numba function
@given(angles)
def test_wrap_is_in_range_equivalent_and_the_kernel_version_agrees_bit_for_bit(a):
    w = float(wrap_angle(a))
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9) and math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)
    assert wrap_angle_scalar(a) == w


def test_wrap_is_batched_and_keeps_angles_inside_the_range():
    a = np.array([-math.pi, 0.0, 1.0, math.pi, 3 * math.pi])
    np.testing.assert_allclose(wrap_angle(a), [-math.pi, 0.0, 1.0, -math.pi, -math.pi])


@given(coords, coords, angles, coords, coords)
def test_bearing_is_the_heading_to_the_target_seen_from_the_body(x, y, yaw, tx, ty):
    b = float(bearing_to(x, y, yaw, tx, ty))
    assert -math.pi <= b < math.pi
    rel = float(heading_to(x, y, tx, ty)) - yaw
    assert math.isclose(math.cos(b), math.cos(rel), abs_tol=1e-9) and math.isclose(
        math.sin(b), math.sin(rel), abs_tol=1e-9
    )
    u, v = world_to_body(x, y, yaw, tx, ty)
    d = math.hypot(u, v)
    if d > 1e-3:  # the target in the body frame lies along the bearing
        assert math.isclose(u / d, math.cos(b), abs_tol=1e-6) and math.isclose(v / d, math.sin(b), abs_tol=1e-6)


@given(coords, coords, angles, coords, coords)
def test_body_and_world_frames_are_inverse(x, y, yaw, u, v):
    px, py = body_to_world(x, y, yaw, u, v)
    bu, bv = world_to_body(x, y, yaw, px, py)
    np.testing.assert_allclose([bu, bv], [u, v], atol=1e-6)


def test_rotation_is_z_y_x_and_orthonormal():
    rng = np.random.default_rng(0)
    r, p, y = rng.uniform(-3, 3, (3, 5))
    rot = rotation_matrix(r, p, y)
    assert rot.shape == (5, 3, 3)
    np.testing.assert_allclose(rot @ np.swapaxes(rot, 1, 2), np.broadcast_to(np.eye(3), (5, 3, 3)), atol=1e-12)
    # yaw alone turns +x towards +y (counter-clockwise); pitch alone turns +x down (nose down, FLU)
    np.testing.assert_allclose(rotation_matrix(0.0, 0.0, math.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(rotation_matrix(0.0, math.pi / 2, 0.0) @ [1, 0, 0], [0, 0, -1], atol=1e-12)
