"""Quadrotor rigid-body model: integrators against solve_ivp, invariants, allocation, bad input."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from navrl.robots.multirotor import (
    MultirotorConfig,
    MultirotorState,
    applied_wrench,
    hat,
    integrate,
    rotors_to_wrench,
    so3_exp,
    vee,
    wrench_to_rotors,
)

HOLD_S = 0.2  # each random wrench is held this long (a multiple of every dt below)


def _random_wrenches(rng, n, config):
    w = np.empty((n, 4))
    w[:, 0] = config.mass_kg * config.gravity_mps2 * rng.uniform(0.7, 1.3, n)
    w[:, 1:3] = rng.uniform(-0.04, 0.04, (n, 2))
    w[:, 3] = rng.uniform(-0.02, 0.02, n)
    return w


def _start(n_robots=1):
    s = MultirotorState.at_rest(n_robots)
    s.p[:] = (0.5, -1.0, 1.8)
    s.v[:] = (0.3, 0.1, -0.2)
    s.R[:] = so3_exp(np.array([0.1, -0.2, 0.7]))
    s.omega[:] = (0.5, -0.3, 1.0)
    return s


def _reference(s, wrenches, config):
    """solve_ivp (RK45, rtol 1e-10) of eq. 3.4 with R' = R hat(omega), wrench held per interval."""
    m, g, j = config.mass_kg, config.gravity_mps2, config.inertia
    ji = np.linalg.inv(j)
    y = np.concatenate([s.p[0], s.v[0], s.R[0].ravel(), s.omega[0]])
    for f, *mb in wrenches:
        mb = np.array(mb)

        def rhs(_t, y, f=f, mb=mb):
            r, w = y[6:15].reshape(3, 3), y[15:]
            return np.concatenate(
                [y[3:6], f / m * r[:, 2] - [0, 0, g], (r @ hat(w)).ravel(), ji @ (mb - np.cross(w, j @ w))]
            )

        y = solve_ivp(rhs, (0.0, HOLD_S), y, method="RK45", rtol=1e-10, atol=1e-12).y[:, -1]
    return y[:3], y[6:15].reshape(3, 3), y[15:]


def _simulate(s, wrenches, config):
    model, steps = config.model(), round(HOLD_S / config.dt_s)
    for w in wrenches:
        integrate(s.p, s.v, s.R, s.omega, w[None].copy(), steps, model)
    return s


@pytest.mark.parametrize(("integrator", "dts", "order"), [("rk4", (0.02, 0.01), 4), ("euler", (0.004, 0.002), 1)])
def test_error_against_solve_ivp_shrinks_at_the_integrators_order(integrator, dts, order):
    rng = np.random.default_rng(0)
    config = MultirotorConfig(integrator=integrator)
    wrenches = _random_wrenches(rng, 10, config)  # 2 s
    p_ref, r_ref, w_ref = _reference(_start(), wrenches, config)
    errors = []
    for dt in dts:
        s = _simulate(_start(), wrenches, MultirotorConfig(integrator=integrator, dt_s=dt))
        errors.append(
            np.linalg.norm(s.p[0] - p_ref) + np.linalg.norm(s.R[0] - r_ref) + np.linalg.norm(s.omega[0] - w_ref)
        )
    ratio = errors[0] / errors[1]
    assert 2**order * 0.7 < ratio < 2**order * 1.4, (errors, ratio)


def test_rk4_at_the_seeds_step_is_within_1e_4_m_of_solve_ivp_after_2_s():
    rng = np.random.default_rng(1)
    config = MultirotorConfig()
    wrenches = _random_wrenches(rng, 10, config)
    p_ref, r_ref, _ = _reference(_start(), wrenches, config)
    s = _simulate(_start(), wrenches, config)
    assert np.linalg.norm(s.p[0] - p_ref) < 1e-4 and np.abs(s.R[0] - r_ref).max() < 1e-6


def test_torque_free_tumbling_conserves_world_angular_momentum_and_energy():
    config = MultirotorConfig(inertia_kgm2=(0.03, 0.05, 0.08), inertia_products_kgm2=(0.004, -0.002, 0.003))
    s = _start()
    s.omega[:] = (3.0, -1.0, 2.0)  # not about a principal axis: the body tumbles
    j = config.inertia

    def momentum_energy():
        return s.R[0] @ j @ s.omega[0], 0.5 * s.omega[0] @ j @ s.omega[0]

    l0, e0 = momentum_energy()
    w0 = s.omega[0].copy()
    integrate(s.p, s.v, s.R, s.omega, np.zeros((1, 4)), 2500, config.model())  # 10 s
    l1, e1 = momentum_energy()
    assert np.linalg.norm(s.omega[0] - w0) > 0.5  # it did tumble
    assert np.linalg.norm(l1 - l0) / np.linalg.norm(l0) < 1e-7 and abs(e1 - e0) / e0 < 1e-7


@pytest.mark.parametrize("integrator", ["rk4", "euler"])
def test_rotation_stays_orthonormal_after_1e5_steps(integrator):
    config = MultirotorConfig(integrator=integrator)
    s = _start(4)
    if integrator == "rk4":
        s.omega[:] = [[2.0, -1.0, 3.0], [0.1, 0.2, -5.0], [8.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
        wrench = np.array([[0.0, 0, 0, 0], [15.0, 0.001, -0.002, 0.003], [0.0, 0, 0, 0], [0.0, 0, 0, 0.01]])
    else:  # explicit in omega, Euler gains energy in a tumble (module docstring): slow or principal-axis spins
        s.omega[:] = [[0.2, 0.1, 0.0], [0.0, 0.0, -5.0], [8.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
        wrench = np.array([[0.0, 0, 0, 0], [15.0, 0, 0, 0.003], [0.0, 0, 0, 0], [0.0, 0, 0, 0.01]])
    integrate(s.p, s.v, s.R, s.omega, wrench, 100_000, config.model())
    err = np.abs(np.einsum("nji,njk->nik", s.R, s.R) - np.eye(3)).max()
    assert err < 1e-6 and np.allclose(np.linalg.det(s.R), 1.0)


def test_hover_wrench_holds_still_in_both_modes():
    for mode in ("wrench", "rotors"):
        config = MultirotorConfig(mode=mode)
        s = _start()
        s.v[:], s.omega[:], s.R[:] = 0.0, 0.0, np.eye(3)
        integrate(
            s.p, s.v, s.R, s.omega, np.array([[config.mass_kg * config.gravity_mps2, 0, 0, 0]]), 250, config.model()
        )
        np.testing.assert_allclose(s.p[0], (0.5, -1.0, 1.8), atol=1e-9)
        np.testing.assert_allclose(s.R[0], np.eye(3), atol=1e-12)


def test_hat_vee_round_trip_and_cross_product():
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    np.testing.assert_allclose(vee(hat(a)), a)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", hat(a), b), np.cross(a, b), atol=1e-12)
    np.testing.assert_allclose(hat(a) + np.swapaxes(hat(a), 1, 2), 0.0)


def test_so3_exp_is_a_rotation_about_its_axis():
    r = so3_exp(np.array([0.0, 0.0, np.pi / 2]))
    np.testing.assert_allclose(r @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(so3_exp(np.zeros(3)), np.eye(3))


def test_allocation_times_its_inverse_is_identity_and_yaw_row_is_corrected():
    config = MultirotorConfig()
    a = config.allocation_matrix
    np.testing.assert_allclose(a @ np.linalg.inv(a), np.eye(4), atol=1e-9)
    np.testing.assert_allclose(np.sign(a[3]), [-1, -1, 1, 1])
    np.testing.assert_allclose(a[3], 0.06 * 5.84e-6 * np.array([-1, -1, 1, 1]))
    # each diagonal pair spins one way: R0 front-right with R1 rear-left, R2 front-left with R3 rear-right
    xy = np.array(config.rotor_positions_m)
    assert np.all(np.sign(xy[0]) == -np.sign(xy[1])) and np.all(np.sign(xy[2]) == -np.sign(xy[3]))


def test_rotor_mapping_round_trip_hover_speed_and_limits():
    config = MultirotorConfig(mode="rotors")
    mg = config.mass_kg * config.gravity_mps2
    hover = wrench_to_rotors(np.array([mg, 0, 0, 0]), config)
    np.testing.assert_allclose(hover, np.sqrt(mg / (4 * 5.84e-6)))  # 793.7 rad/s each
    wrench = np.array([16.0, 0.3, -0.2, 0.05])
    np.testing.assert_allclose(rotors_to_wrench(wrench_to_rotors(wrench, config), config), wrench, rtol=1e-12)
    model = config.model()
    np.testing.assert_allclose(applied_wrench(*wrench, model), wrench, rtol=1e-12)
    f, *_ = applied_wrench(1000.0, 0.0, 0.0, 0.0, model)  # saturated: all rotors at 1,100 rad/s
    assert f == pytest.approx(4 * 5.84e-6 * 1100.0**2)
    f, *_ = applied_wrench(-5.0, 0.0, 0.0, 0.0, model)  # rotors cannot reverse
    assert f == 0.0


def test_state_helpers():
    s = MultirotorState.at_rest(2)
    s.R[1] = so3_exp(np.array([0.0, 0.0, 2.0]))
    s.v[1] = (0.0, 1.0, 0.0)
    np.testing.assert_allclose(s.yaw, [0.0, 2.0])
    np.testing.assert_allclose(s.body_velocity[1], [np.sin(2.0), np.cos(2.0), 0.0], atol=1e-15)


@pytest.mark.parametrize(
    ("field", "value"),
    [("mass_kg", 0.0), ("mass_kg", -1.0), ("inertia_kgm2", (0.03, 0.0, 0.05)), ("inertia_kgm2", (0.03, 0.03)),
     ("inertia_products_kgm2", (0.05, 0.0, 0.0)), ("dt_s", 0.0), ("dt_s", 0.06), ("rotor_speed_radps", (1100.0, 0.0)),
     ("rotor_speed_radps", (500.0, 500.0)), ("mode", "torque"), ("integrator", "rk45"), ("thrust_coefficient", -1e-6),
     ("rotor_positions_m", ((0.1, 0.1),) * 4), ("gravity_mps2", float("nan"))],
)  # fmt: skip
def test_bad_config_names_the_field(field, value):
    with pytest.raises(ValueError, match=rf"MultirotorConfig\.{field} must"):
        MultirotorConfig(**{field: value})
