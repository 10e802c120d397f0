"""Geometric controller (seed 001 eqs. 3.5-3.8): the control law's fixed points, the closed loop, the env API."""

import math

import numpy as np
import pytest

from navrl.robots.geometric_controller import (
    ControlledMultirotor,
    GeometricControllerConfig,
    control_wrench,
    fly,
)
from navrl.robots.multirotor import MultirotorConfig, MultirotorState, hat, so3_exp

MODEL = MultirotorConfig()
MG = MODEL.mass_kg * MODEL.gravity_mps2


def _wrench(state, refs, e_i=None, config=None):
    n = len(state.p)
    c = (config or GeometricControllerConfig()).params(MODEL.dt_s)
    wrench, e_r, r_d = np.empty((n, 4)), np.empty((n, 3)), np.empty((n, 3, 3))
    e_i = np.zeros((n, 3)) if e_i is None else e_i
    control_wrench(
        state.p, state.v, state.R, state.omega, refs, e_i, c, MODEL.mass_kg, MODEL.gravity_mps2, wrench, e_r, r_d
    )
    return wrench, e_r, r_d


def _refs(n, p_d=(0.0, 0.0, 1.8), v_d=(0, 0, 0), a_d=(0, 0, 0), j_d=(0, 0, 0), yaw_d=0.0, yaw_rate=0.0):
    return np.tile(np.concatenate([p_d, v_d, a_d, j_d, [yaw_d, yaw_rate]]).astype(float), (n, 1))


def _random_state(rng, n):
    s = MultirotorState.at_rest(n)
    s.p[:] = rng.normal(0, 0.3, (n, 3)) + np.array([0.0, 0.0, 1.8])
    s.v[:] = rng.normal(0, 0.5, (n, 3))
    s.R[:] = so3_exp(rng.normal(0, 0.4, (n, 3)))
    s.omega[:] = rng.normal(0, 0.5, (n, 3))
    return s


@pytest.mark.parametrize("yaw", [0.0, 1.0, -2.5])
def test_hover_at_the_reference_gives_m_g_and_zero_torque(yaw):
    s = MultirotorState.at_rest(1)
    s.p[:] = (0.0, 0.0, 1.8)
    s.R[:] = so3_exp(np.array([0.0, 0.0, yaw]))
    wrench, e_r, r_d = _wrench(s, _refs(1, yaw_d=yaw))
    assert wrench[0, 0] == pytest.approx(MG, rel=1e-12)
    np.testing.assert_allclose(wrench[0, 1:], 0.0, atol=1e-12)
    np.testing.assert_allclose(e_r, 0.0, atol=1e-12)
    np.testing.assert_allclose(r_d[0], s.R[0], atol=1e-12)


def test_e_r_vanishes_at_r_d_and_is_the_rotation_vector_near_it():
    rng = np.random.default_rng(0)
    s = _random_state(rng, 32)
    refs = _refs(32, yaw_d=0.7)
    refs[:, 12] = rng.uniform(-3, 3, 32)
    _, _, r_d = _wrench(s, refs)
    np.testing.assert_allclose(np.einsum("nki,nkj->nij", r_d, r_d), np.tile(np.eye(3), (32, 1, 1)), atol=1e-12)
    x_c = np.column_stack([np.cos(refs[:, 12]), np.sin(refs[:, 12]), np.zeros(32)])  # eq. 3.6: y_d is normal to x_c
    np.testing.assert_allclose(np.einsum("ni,ni->n", r_d[:, :, 1], x_c), 0.0, atol=1e-12)
    assert (np.einsum("ni,ni->n", r_d[:, :, 0], x_c) > 0).all()
    s.R[:] = r_d  # F_d, hence R_d, does not depend on R
    _, e_r, r_d2 = _wrench(s, refs)
    np.testing.assert_allclose(r_d2, r_d, atol=1e-12)
    np.testing.assert_allclose(e_r, 0.0, atol=1e-12)
    # R = R_d exp(hat(phi)): e_R = phi to first order (with the transposes; the seed's text would not give this)
    phi = rng.normal(0, 1e-4, (32, 3))
    s.R[:] = r_d @ so3_exp(phi)
    _, e_r, _ = _wrench(s, refs)
    np.testing.assert_allclose(e_r, phi, atol=1e-8)


def test_thrust_is_f_d_projected_on_the_body_z_axis():
    rng = np.random.default_rng(1)
    s = _random_state(rng, 16)
    c = GeometricControllerConfig()
    refs = _refs(16, a_d=(0.3, -0.2, 0.1))
    e_i = rng.normal(0, 0.1, (16, 3))
    wrench, _, r_d = _wrench(s, refs, e_i)
    f_d = (-np.array(c.k_p) * (s.p - refs[:, :3]) - np.array(c.k_v) * (s.v - refs[:, 3:6]) - np.array(c.k_i) * e_i
           + MODEL.mass_kg * (refs[:, 6:9] + [0.0, 0.0, MODEL.gravity_mps2]))  # fmt: skip
    np.testing.assert_allclose(wrench[:, 0], np.einsum("ni,ni->n", f_d, s.R[:, :, 2]), rtol=1e-12)
    np.testing.assert_allclose(r_d[:, :, 2], f_d / np.linalg.norm(f_d, axis=1, keepdims=True), atol=1e-12)


def test_omega_d_uses_the_jerk_and_the_scalar_yaw_rate_term():
    s = MultirotorState.at_rest(1)
    s.p[:] = (0.0, 0.0, 1.8)
    jerk, yaw_rate = np.array([0.4, -0.3, 0.2]), 0.6
    refs = _refs(1, j_d=jerk, yaw_rate=yaw_rate)
    _, _, r_d = _wrench(s, refs)
    s.R[:] = r_d  # attitude error 0: the torque is -K_w (omega - omega_d)
    wrench, _, _ = _wrench(s, refs)
    x_d, y_d, z_d = r_d[0].T
    h = MODEL.mass_kg / wrench[0, 0] * (jerk - (z_d @ jerk) * z_d)
    omega_d = np.array([-h @ y_d, h @ x_d, yaw_rate * z_d[2]])
    np.testing.assert_allclose(wrench[0, 1:], 0.5 * omega_d, rtol=1e-10)  # K_w = 0.5, omega = 0


@pytest.mark.parametrize(("z0", "mode"), [(1.3, "wrench"), (2.3, "wrench"), (1.3, "rotors")])
def test_closed_loop_holds_1_8_m_from_a_half_metre_offset_within_3_s(z0, mode):
    q = ControlledMultirotor(1, MultirotorConfig(mode=mode))
    q.reset(np.array([0]), np.array([[1.0, -2.0, 0.4]]), z=np.array([z0]))
    z = np.array([q.step(np.zeros((1, 3))) is not None and q.z[0] for _ in range(round(6.0 / q.step_duration_s))])
    t = np.arange(1, len(z) + 1) * q.step_duration_s
    overshoot = max((z - 1.8).max() if z0 < 1.8 else (1.8 - z).max(), 0.0) / 0.5
    assert overshoot < 0.10
    assert np.abs(z[t >= 3.0] - 1.8).max() < 0.01
    np.testing.assert_allclose(q.poses[0], [1.0, -2.0, 0.4], atol=1e-3)


def test_recovers_level_hover_from_a_tilted_spinning_start():
    q = ControlledMultirotor(1)
    q.reset(np.array([0]), np.zeros((1, 3)))
    q.state.R[0] = so3_exp(np.array([0.6, -0.4, 0.0]))  # ~41 deg of tilt
    q.state.omega[0] = (2.0, -1.0, 1.5)
    for _ in range(round(5.0 / q.step_duration_s)):
        q.step(np.zeros((1, 3)))
    roll, pitch = q.roll_pitch
    assert abs(q.z[0] - 1.8) < 0.02 and abs(roll[0]) < 1e-3 and abs(pitch[0]) < 1e-3
    assert np.abs(q.state.omega[0]).max() < 1e-2


def test_actions_fly_in_the_body_frame_at_the_velocity_limits():
    q = ControlledMultirotor(3)
    q.reset(np.arange(3), np.array([[0.0, 0.0, math.pi / 2], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]))
    actions = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 5.0]])  # the last is clipped to 1
    for _ in range(round(4.0 / q.step_duration_s)):
        poses = q.step(actions)
    v = q.state.v
    np.testing.assert_allclose(v[0], [0.0, 1.5, 0.0], atol=2e-3)  # forward at yaw 90 deg: world +y
    np.testing.assert_allclose(v[1], [0.0, 1.5, 0.0], atol=2e-3)  # left at yaw 0: world +y
    np.testing.assert_allclose(q.body_velocity[1], [0.0, 1.5, 0.0], atol=2e-3)
    assert q.state.omega[2, 2] == pytest.approx(1.0, abs=2e-3)
    assert np.abs(q.z - 1.8).max() < 0.02 and poses.shape == (3, 3)


def test_one_long_step_equals_two_short_ones_and_batches_agree_bit_for_bit():
    rng = np.random.default_rng(3)
    n = 96  # >= 64: the parallel build
    poses = np.column_stack([rng.uniform(-3, 3, (n, 2)), rng.uniform(-3, 3, n)])
    actions, z0 = rng.uniform(-1, 1, (n, 3)), rng.uniform(1.5, 2.1, n)
    long = ControlledMultirotor(n, config=GeometricControllerConfig(decimation=8))
    short = ControlledMultirotor(n, config=GeometricControllerConfig(decimation=4))
    for q in (long, short):
        q.reset(np.arange(n), poses, z0)
    long.step(actions)
    short.step(actions)
    short.step(actions)
    for a, b in ((long.state.p, short.state.p), (long.state.R, short.state.R), (long.ref.e_i, short.ref.e_i)):
        np.testing.assert_array_equal(a, b)
    one = ControlledMultirotor(1, config=GeometricControllerConfig(decimation=8))  # the serial build
    one.reset(np.array([0]), poses[5:6], z0[5:6])
    one.step(actions[5:6])
    np.testing.assert_array_equal(one.state.p[0], long.state.p[5])
    assert fly.parallel is not fly.serial


def test_integral_is_clamped_and_reset_clears_the_row():
    c = GeometricControllerConfig(integral_limit_ms=0.05, integral_band_m=10.0)
    q = ControlledMultirotor(2, config=c)
    q.reset(np.arange(2), np.zeros((2, 3)), z=np.array([1.0, 1.8]))
    for _ in range(50):
        q.step(np.zeros((2, 3)))
    assert q.ref.e_i[0, 2] == pytest.approx(-0.05) and abs(q.ref.e_i[1, 2]) < 1e-12
    q.reset(np.array([0]), np.array([[2.0, 3.0, -1.0]]))
    assert q.ref.e_i[0].tolist() == [0.0, 0.0, 0.0] and q.ref.p_d[0].tolist() == [2.0, 3.0, 1.8]
    np.testing.assert_allclose(q.poses[0], [2.0, 3.0, -1.0], atol=1e-15)


def test_smoothing_filters_the_velocity_reference_with_its_time_constant():
    q = ControlledMultirotor(1, config=GeometricControllerConfig(smoothing_time_s=0.4, decimation=25))  # 0.1 s
    q.reset(np.array([0]), np.zeros((1, 3)))
    q.step(np.array([[1.0, 0.0, 1.0]]))
    # after 0.1 s: v_d = 1.5 (1 - exp(-0.1 / 0.4)) along the (measured, still ~0) heading
    assert q.ref.v_d[0, 0] == pytest.approx(1.5 * (1 - math.exp(-0.25)), rel=1e-3)
    assert q.ref.yaw_rate_d[0] == pytest.approx(1.0 - math.exp(-0.25), rel=1e-12)


def test_hat_agrees_with_the_controllers_cross_products():  # the kernels' inline cross vs numpy's
    a, b = np.array([0.3, -1.2, 2.0]), np.array([1.0, 0.5, -0.7])
    np.testing.assert_allclose(hat(a) @ b, np.cross(a, b))


@pytest.mark.parametrize(
    ("field", "value"),
    [("k_p", (-1.0, 10.0, 10.0)), ("k_v", (8.5, 8.5)), ("k_i", (1.5, float("nan"), 1.5)), ("k_r", (3.5, -0.1, 3.5)),
     ("k_w", "0.5"), ("decimation", 0), ("decimation", 2.5), ("smoothing_time_s", -0.1), ("integral_limit_ms", -1.0),
     ("integral_band_m", 0.0), ("max_speed_mps", 0.0), ("max_yaw_rate_radps", float("inf")), ("flight_height_m", -1.8)],
)  # fmt: skip
def test_bad_config_names_the_field(field, value):
    with pytest.raises(ValueError, match=rf"GeometricControllerConfig\.{field} must"):
        GeometricControllerConfig(**{field: value})


def test_bad_actions_and_reset_state_raise_naming_the_argument():
    q = ControlledMultirotor(2)
    with pytest.raises(ValueError, match="actions must be finite"):
        q.step(np.array([[0.0, np.nan, 0.0], [0.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="actions must be finite"):
        q.step(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="pose must be finite"):
        q.reset(np.array([0]), np.array([[0.0, np.inf, 0.0]]))
    with pytest.raises(ValueError, match="z must be finite"):
        q.reset(np.array([0]), np.zeros((1, 3)), z=np.array([np.nan]))
    with pytest.raises(ValueError, match="rows must be in"):
        q.reset(np.array([2]), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="num_robots must be"):
        ControlledMultirotor(0)
