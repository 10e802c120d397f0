"""Quadrotor rigid-body model (seed 001, section 3.3.2, eqs. 3.2-3.4), batched in numba.

Frames: world z up; body FLU (x forward, y left, z up). The state of robot i is

- ``p[i]``, ``v[i]`` (3,): position and velocity of the centre of mass in the world frame [m, m/s];
- ``R[i]`` (3, 3): the body-to-world rotation (a column is a body axis in world coordinates), kept as a
  matrix rather than a quaternion because the controller (eqs. 3.6-3.7) works with matrices;
- ``omega[i]`` (3,): the body angular velocity in the body frame [rad/s].

Dynamics (eq. 3.4) under the body wrench ``(f, m_B)`` (thrust along body z [N], moment [N m])::

    m p'' = -m g z_w + R [0, 0, f]^T        J omega' = -omega x J omega + m_B        R' = R hat(omega)

The wrench is held constant over a substep of ``dt_s`` (zero-order hold, as a controller sampled at
the physics rate applies it). Integrators, both keeping ``R`` on SO(3) through the exponential map:

- ``rk4`` (default): Runge-Kutta-Munthe-Kaas of order 4. The rotation is written ``R = R0 exp(hat(theta))``
  and RK4 integrates ``theta' = dexp^-1(omega) = omega + theta x omega / 2 + theta x (theta x omega) / 12``
  (truncated where order 4 allows) together with p, v and omega; the step ends with ``R0 exp(hat(theta))``.
- ``euler``: semi-implicit Euler, first order: ``v += dt a; p += dt v; omega += dt omega'; R = R exp(hat(dt omega))``.
  It is explicit in omega, so a free body tumbling off its principal axes gains energy (about
  ``(dt |omega|)^2`` a step): fine under a controller, not for long free tumbling (use ``rk4``).

Modes: ``wrench`` (the seed's default, section 3.4.2) applies the commanded wrench as it is; ``rotors``
maps it to rotor speeds through the allocation matrix of eq. 3.2, ``w_i = sign(u_i) sqrt(|u_i|)``,
clips them to the rotor limits and applies the wrench those speeds make (``u_i = w_i |w_i|``).

Allocation (eq. 3.2): ``(f, m_x, m_y, m_z) = A (u_0, .., u_3)`` with rows ``c_f``, ``c_f p_y,i``,
``-c_f p_x,i`` and ``s_i c_tau``. The seed prints the yaw row as ``(-, -, +, -)``, which cannot hold for
two CW and two CCW rotors; navrl uses ``s = (-1, -1, +1, +1)``: R0, R1 (descending chord, the diagonal
front-right / rear-left pair) against R2, R3 (ascending chord), as PX4's and Pegasus' Iris models do.

Parameters default to PX4's Iris model (the seed gives none): m = 1.5 kg, J = diag(0.029125, 0.029125,
0.055225) kg m^2, c_f = 5.84e-6 N/(rad/s)^2, c_tau = 0.06 c_f, rotors at most 1,100 rad/s (28.3 N of thrust,
1.9 times the weight), R0 (0.13, -0.22), R1 (-0.13, 0.20), R2 (0.13, 0.22), R3 (-0.13, -0.20) m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_choice, check_interval, check_range
from navrl.core.kernels import batch_kernel

YAW_ROW_SIGNS = (-1.0, -1.0, 1.0, 1.0)
"""Sign of ``c_tau`` per rotor in the yaw row of the allocation matrix (module docstring)."""
MODES = ("wrench", "rotors")
INTEGRATORS = ("rk4", "euler")


@dataclass(frozen=True)
class MultirotorConfig:
    """Mass, inertia, rotors, time step, mode and integrator of the quadrotor (PX4 Iris defaults)."""

    mode: str = "wrench"
    """'wrench' applies the controller's body wrench directly (seed 001 section 3.4.2); 'rotors' goes
    through the allocation matrix and the rotor limits (module docstring)."""
    integrator: str = "rk4"
    """'rk4' (Runge-Kutta-Munthe-Kaas, order 4) or 'euler' (semi-implicit, order 1)."""
    dt_s: float = 0.004
    """Physics substep [s], in [0.0001, 0.05] (seed 001: 250 Hz)."""
    mass_kg: float = 1.5
    """m [kg], in (0, 1000]."""
    inertia_kgm2: tuple[float, float, float] = (0.029125, 0.029125, 0.055225)
    """Diagonal of J in the body frame (J_xx, J_yy, J_zz) [kg m^2]; each > 0."""
    inertia_products_kgm2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Off-diagonal entries (J_xy, J_xz, J_yz) [kg m^2]; J must stay positive-definite."""
    gravity_mps2: float = 9.81
    """g [m/s^2], in [0, 100]."""
    thrust_coefficient: float = 5.84e-6
    """c_f: thrust of one rotor per u = w |w| [N / (rad/s)^2], in (0, 1]."""
    moment_constant_m: float = 0.06
    """c_tau / c_f [m]: rotor drag moment per unit thrust (PX4's momentConstant), in (0, 1]."""
    rotor_speed_radps: tuple[float, float] = (0.0, 1100.0)
    """(min, max) rotor speed [rad/s] in 'rotors' mode, 0 <= min < max <= 10,000."""
    rotor_positions_m: tuple[tuple[float, float], ...] = ((0.13, -0.22), (-0.13, 0.20), (0.13, 0.22), (-0.13, -0.20))
    """(x, y) of rotors R0..R3 in the body frame [m], |x|, |y| <= 5; the allocation matrix must be invertible."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_choice(f"{name}.mode", self.mode, MODES)
        check_choice(f"{name}.integrator", self.integrator, INTEGRATORS)
        check_range(f"{name}.dt_s", self.dt_s, 1e-4, 0.05)  # 5e-324 s: infinitely many substeps
        check_range(f"{name}.mass_kg", self.mass_kg, 0.0, 1000.0, low_open=True)
        _check_triple(f"{name}.inertia_kgm2", self.inertia_kgm2, 0.0, True)
        _check_triple(f"{name}.inertia_products_kgm2", self.inertia_products_kgm2, -math.inf, False)
        eig = np.linalg.eigvalsh(self.inertia)
        if not eig.min() > 0:
            raise ValueError(
                f"{name}.inertia_products_kgm2 must keep J positive-definite; got {self.inertia_products_kgm2!r} "
                f"(eigenvalues {eig.round(6).tolist()})"
            )
        check_range(f"{name}.gravity_mps2", self.gravity_mps2, 0.0, 100.0)
        check_range(f"{name}.thrust_coefficient", self.thrust_coefficient, 0.0, 1.0, low_open=True)
        check_range(f"{name}.moment_constant_m", self.moment_constant_m, 0.0, 1.0, low_open=True)
        check_interval(f"{name}.rotor_speed_radps", self.rotor_speed_radps, 0.0, 10000.0)
        if not self.rotor_speed_radps[0] < self.rotor_speed_radps[1]:
            raise ValueError(f"{name}.rotor_speed_radps must have min < max; got {self.rotor_speed_radps!r}")
        pos = self.rotor_positions_m
        if (
            not isinstance(pos, tuple | list)
            or len(pos) != 4
            or not all(isinstance(r, tuple | list) and len(r) == 2 for r in pos)
            or not all(math.isfinite(c) and abs(c) <= 5.0 for r in pos for c in r)
        ):
            raise ValueError(f"{name}.rotor_positions_m must be four (x, y) pairs within 5 m; got {pos!r}")
        if abs(np.linalg.det(self.allocation_matrix / self.thrust_coefficient)) < 1e-9:
            raise ValueError(f"{name}.rotor_positions_m must give an invertible allocation matrix; got {pos!r}")

    @property
    def inertia(self) -> NDArray[np.float64]:
        """J (3, 3) [kg m^2] in the body frame."""
        (jxx, jyy, jzz), (jxy, jxz, jyz) = self.inertia_kgm2, self.inertia_products_kgm2
        return np.array([[jxx, jxy, jxz], [jxy, jyy, jyz], [jxz, jyz, jzz]], np.float64)

    @property
    def allocation_matrix(self) -> NDArray[np.float64]:
        """A-bar (4, 4) of eq. 3.2 (yaw row corrected): ``(f, m_x, m_y, m_z) = A u``, ``u_i = w_i |w_i|``."""
        cf, ct = self.thrust_coefficient, self.moment_constant_m * self.thrust_coefficient
        xy = np.array(self.rotor_positions_m, np.float64)
        return np.stack([np.full(4, cf), cf * xy[:, 1], -cf * xy[:, 0], ct * np.array(YAW_ROW_SIGNS)])

    def model(self) -> MultirotorModel:
        """The parameters as the kernels take them."""
        j, a = self.inertia, self.allocation_matrix
        j_inv, a_inv = np.linalg.inv(j).astype(np.float64), np.linalg.inv(a).astype(np.float64)
        return MultirotorModel(
            float(self.mass_kg), float(self.gravity_mps2), float(self.dt_s), j, j_inv, a, a_inv,
            float(self.rotor_speed_radps[0]), float(self.rotor_speed_radps[1]),
            self.mode == "rotors", self.integrator == "rk4",
        )  # fmt: skip


def _check_triple(field: str, value: tuple[float, ...], low: float, low_open: bool) -> None:
    ok = isinstance(value, tuple | list) and len(value) == 3
    ok = ok and all(
        isinstance(c, int | float) and math.isfinite(c) and (c > low if low_open else c >= low) for c in value
    )
    if not ok:
        bound = f" each > {low:g}" if low_open else ""
        raise ValueError(f"{field} must be three finite numbers{bound}; got {value!r}")


class MultirotorModel(NamedTuple):
    """:class:`MultirotorConfig` resolved for the kernels (numba takes a NamedTuple as one argument)."""

    mass: float
    gravity: float
    dt: float
    J: NDArray[np.float64]
    J_inv: NDArray[np.float64]
    alloc: NDArray[np.float64]
    alloc_inv: NDArray[np.float64]
    rotor_min: float
    rotor_max: float
    rotors: bool
    rk4: bool


@dataclass
class MultirotorState:
    """Batched rigid-body state, first axis the robot (module docstring for frames)."""

    p: NDArray[np.float64]
    """(N, 3) position [m], world frame."""
    v: NDArray[np.float64]
    """(N, 3) velocity [m/s], world frame."""
    R: NDArray[np.float64]
    """(N, 3, 3) body-to-world rotation."""
    omega: NDArray[np.float64]
    """(N, 3) angular velocity [rad/s], body frame (FLU)."""

    @classmethod
    def at_rest(cls, n: int) -> MultirotorState:
        """``n`` robots at the origin, level, at rest."""
        return cls(np.zeros((n, 3)), np.zeros((n, 3)), np.tile(np.eye(3), (n, 1, 1)), np.zeros((n, 3)))

    @property
    def yaw(self) -> NDArray[np.float64]:
        """(N,) heading of the body x-axis projected on the ground [rad], in [-pi, pi]."""
        return np.arctan2(self.R[:, 1, 0], self.R[:, 0, 0])

    @property
    def body_velocity(self) -> NDArray[np.float64]:
        """(N, 3) velocity in the body frame [m/s] (``R^T v``)."""
        return np.einsum("nji,nj->ni", self.R, self.v)


def hat(w: NDArray[np.float64]) -> NDArray[np.float64]:
    """(..., 3) -> (..., 3, 3) skew matrices: ``hat(a) @ b = a x b``."""
    w = np.asarray(w, np.float64)
    out = np.zeros((*w.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -w[..., 2], w[..., 1], -w[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = w[..., 2], -w[..., 1], w[..., 0]
    return out


def vee(m: NDArray[np.float64]) -> NDArray[np.float64]:
    """(..., 3, 3) -> (..., 3): inverse of :func:`hat` on skew matrices (the skew part of others)."""
    m = np.asarray(m, np.float64)
    return 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1)


def so3_exp(phi: NDArray[np.float64]) -> NDArray[np.float64]:
    """(..., 3) rotation vectors -> (..., 3, 3) rotations (Rodrigues' formula)."""
    phi = np.asarray(phi, np.float64)
    t = np.linalg.norm(phi, axis=-1)[..., None, None]
    k = hat(phi)
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(t > 1e-8, np.sin(t) / t, 1.0)
        b = np.where(t > 1e-8, 2.0 * np.sin(0.5 * t) ** 2 / t**2, 0.5)
    return np.eye(3) + a * k + b * (k @ k)


def rotors_to_wrench(rotor_speed: NDArray[np.float64], config: MultirotorConfig) -> NDArray[np.float64]:
    """(..., 4) rotor speeds w [rad/s] -> (..., 4) wrench (f, m_x, m_y, m_z): ``A (w |w|)``."""
    w = np.asarray(rotor_speed, np.float64)
    return (w * np.abs(w)) @ config.allocation_matrix.T


def wrench_to_rotors(wrench: NDArray[np.float64], config: MultirotorConfig) -> NDArray[np.float64]:
    """(..., 4) wrench -> (..., 4) rotor speeds ``sign(u) sqrt(|u|)``, ``u = A^-1 wrench``, clipped to the limits."""
    u = np.asarray(wrench, np.float64) @ np.linalg.inv(config.allocation_matrix).T
    return np.clip(np.sign(u) * np.sqrt(np.abs(u)), *config.rotor_speed_radps)


@nb.njit(cache=True, inline="always")
def _cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> tuple[float, float, float]:
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@nb.njit(cache=True, inline="always")
def _exp_coeffs(tx: float, ty: float, tz: float) -> tuple[float, float]:
    """(sin t / t, (1 - cos t) / t^2) for t = |theta|: exp(hat(theta)) = I + a hat(theta) + b hat(theta)^2.
    Taylor series below t = 0.05 (next term < 1e-16), so a substep's rotation costs no sin / cos."""
    t2 = tx * tx + ty * ty + tz * tz
    if t2 < 0.0025:
        # multiplications by the reciprocals: a division costs several times more in this hot path
        return (1.0 - t2 * (1.0 / 6.0) * (1.0 - t2 * (1.0 / 20.0) * (1.0 - t2 * (1.0 / 42.0))),
                0.5 - t2 * (1.0 / 24.0) * (1.0 - t2 * (1.0 / 30.0) * (1.0 - t2 * (1.0 / 56.0))))  # fmt: skip
    t = math.sqrt(t2)
    s = math.sin(0.5 * t)
    return math.sin(t) / t, 2.0 * s * s / t2


@nb.njit(cache=True, inline="always")
def _thrust_axis(R: NDArray[np.float64], i: int, tx: float, ty: float, tz: float) -> tuple[float, float, float]:
    """World z-axis of ``R[i] exp(hat(theta))`` (the thrust direction at an RK stage)."""
    a, b = _exp_coeffs(tx, ty, tz)
    t2 = tx * tx + ty * ty + tz * tz
    ex, ey, ez = a * ty + b * tx * tz, -a * tx + b * ty * tz, 1.0 + b * (tz * tz - t2)
    return (R[i, 0, 0] * ex + R[i, 0, 1] * ey + R[i, 0, 2] * ez,
            R[i, 1, 0] * ex + R[i, 1, 1] * ey + R[i, 1, 2] * ez,
            R[i, 2, 0] * ex + R[i, 2, 1] * ey + R[i, 2, 2] * ez)  # fmt: skip


@nb.njit(cache=True, inline="always")
def _omega_dot(
    J: NDArray[np.float64], Ji: NDArray[np.float64], wx: float, wy: float, wz: float, mx: float, my: float, mz: float
) -> tuple[float, float, float]:
    """J^-1 (m_B - omega x J omega)."""
    hx = J[0, 0] * wx + J[0, 1] * wy + J[0, 2] * wz
    hy = J[1, 0] * wx + J[1, 1] * wy + J[1, 2] * wz
    hz = J[2, 0] * wx + J[2, 1] * wy + J[2, 2] * wz
    cx, cy, cz = _cross(wx, wy, wz, hx, hy, hz)
    tx, ty, tz = mx - cx, my - cy, mz - cz
    return (Ji[0, 0] * tx + Ji[0, 1] * ty + Ji[0, 2] * tz,
            Ji[1, 0] * tx + Ji[1, 1] * ty + Ji[1, 2] * tz,
            Ji[2, 0] * tx + Ji[2, 1] * ty + Ji[2, 2] * tz)  # fmt: skip


@nb.njit(cache=True, inline="always")
def _theta_dot(tx: float, ty: float, tz: float, wx: float, wy: float, wz: float) -> tuple[float, float, float]:
    """dexp^-1 of the body rate for R = R0 exp(hat(theta)), truncated after the theta^2 term (RKMK4)."""
    cx, cy, cz = _cross(tx, ty, tz, wx, wy, wz)
    dx, dy, dz = _cross(tx, ty, tz, cx, cy, cz)
    k = 1.0 / 12.0
    return wx + 0.5 * cx + k * dx, wy + 0.5 * cy + k * dy, wz + 0.5 * cz + k * dz


@nb.njit(cache=True, inline="always")
def _rotate_by_exp(R: NDArray[np.float64], i: int, tx: float, ty: float, tz: float) -> None:
    """R[i] <- R[i] exp(hat(theta))."""
    a, b = _exp_coeffs(tx, ty, tz)
    # E = I + a K + b K^2 with K = hat(theta), K^2 = theta theta^T - |theta|^2 I
    t2 = tx * tx + ty * ty + tz * tz
    e00, e11, e22 = 1.0 + b * (tx * tx - t2), 1.0 + b * (ty * ty - t2), 1.0 + b * (tz * tz - t2)
    e01, e10 = b * tx * ty - a * tz, b * tx * ty + a * tz
    e02, e20 = b * tx * tz + a * ty, b * tx * tz - a * ty
    e12, e21 = b * ty * tz - a * tx, b * ty * tz + a * tx
    for r in range(3):
        r0, r1, r2 = R[i, r, 0], R[i, r, 1], R[i, r, 2]
        R[i, r, 0] = r0 * e00 + r1 * e10 + r2 * e20
        R[i, r, 1] = r0 * e01 + r1 * e11 + r2 * e21
        R[i, r, 2] = r0 * e02 + r1 * e12 + r2 * e22


@nb.njit(cache=True)
def applied_wrench(
    f: float, mx: float, my: float, mz: float, model: MultirotorModel
) -> tuple[float, float, float, float]:
    """The wrench the model applies for a commanded one: itself in 'wrench' mode; in 'rotors' mode the
    wrench of the rotor speeds ``A^-1`` gives, clipped to the rotor limits."""
    if not model.rotors:
        return f, mx, my, mz
    Ai, A = model.alloc_inv, model.alloc
    out0 = out1 = out2 = out3 = 0.0
    for k in range(4):
        u = Ai[k, 0] * f + Ai[k, 1] * mx + Ai[k, 2] * my + Ai[k, 3] * mz
        w = min(max(math.copysign(math.sqrt(abs(u)), u), model.rotor_min), model.rotor_max)
        u = w * abs(w)
        out0 += A[0, k] * u
        out1 += A[1, k] * u
        out2 += A[2, k] * u
        out3 += A[3, k] * u
    return out0, out1, out2, out3


@nb.njit(cache=True)
def substep(
    p: NDArray[np.float64],
    v: NDArray[np.float64],
    R: NDArray[np.float64],
    omega: NDArray[np.float64],
    i: int,
    f: float,
    mx: float,
    my: float,
    mz: float,
    model: MultirotorModel,
) -> None:
    """Advance robot ``i`` by one substep of ``model.dt`` under the body wrench (f, m_B) (already through
    :func:`applied_wrench`), in place, with the model's integrator (module docstring)."""
    dt, J, Ji, g, fm = model.dt, model.J, model.J_inv, model.gravity, f / model.mass
    px, py, pz, vx, vy, vz = p[i, 0], p[i, 1], p[i, 2], v[i, 0], v[i, 1], v[i, 2]
    wx, wy, wz = omega[i, 0], omega[i, 1], omega[i, 2]
    if not model.rk4:  # semi-implicit Euler
        zx, zy, zz = R[i, 0, 2], R[i, 1, 2], R[i, 2, 2]
        vx, vy, vz = vx + dt * fm * zx, vy + dt * fm * zy, vz + dt * (fm * zz - g)
        ax, ay, az = _omega_dot(J, Ji, wx, wy, wz, mx, my, mz)
        wx, wy, wz = wx + dt * ax, wy + dt * ay, wz + dt * az
        p[i, 0], p[i, 1], p[i, 2] = px + dt * vx, py + dt * vy, pz + dt * vz
        v[i, 0], v[i, 1], v[i, 2] = vx, vy, vz
        omega[i, 0], omega[i, 1], omega[i, 2] = wx, wy, wz
        _rotate_by_exp(R, i, dt * wx, dt * wy, dt * wz)
        return
    h = 0.5 * dt
    # stage 1 (theta = 0)
    zx, zy, zz = R[i, 0, 2], R[i, 1, 2], R[i, 2, 2]
    a1x, a1y, a1z = fm * zx, fm * zy, fm * zz - g
    b1x, b1y, b1z = _omega_dot(J, Ji, wx, wy, wz, mx, my, mz)
    t1x, t1y, t1z = wx, wy, wz
    # stage 2
    v2x, v2y, v2z = vx + h * a1x, vy + h * a1y, vz + h * a1z
    w2x, w2y, w2z = wx + h * b1x, wy + h * b1y, wz + h * b1z
    q2x, q2y, q2z = h * t1x, h * t1y, h * t1z
    zx, zy, zz = _thrust_axis(R, i, q2x, q2y, q2z)
    a2x, a2y, a2z = fm * zx, fm * zy, fm * zz - g
    b2x, b2y, b2z = _omega_dot(J, Ji, w2x, w2y, w2z, mx, my, mz)
    t2x, t2y, t2z = _theta_dot(q2x, q2y, q2z, w2x, w2y, w2z)
    # stage 3
    v3x, v3y, v3z = vx + h * a2x, vy + h * a2y, vz + h * a2z
    w3x, w3y, w3z = wx + h * b2x, wy + h * b2y, wz + h * b2z
    q3x, q3y, q3z = h * t2x, h * t2y, h * t2z
    zx, zy, zz = _thrust_axis(R, i, q3x, q3y, q3z)
    a3x, a3y, a3z = fm * zx, fm * zy, fm * zz - g
    b3x, b3y, b3z = _omega_dot(J, Ji, w3x, w3y, w3z, mx, my, mz)
    t3x, t3y, t3z = _theta_dot(q3x, q3y, q3z, w3x, w3y, w3z)
    # stage 4
    v4x, v4y, v4z = vx + dt * a3x, vy + dt * a3y, vz + dt * a3z
    w4x, w4y, w4z = wx + dt * b3x, wy + dt * b3y, wz + dt * b3z
    q4x, q4y, q4z = dt * t3x, dt * t3y, dt * t3z
    zx, zy, zz = _thrust_axis(R, i, q4x, q4y, q4z)
    a4x, a4y, a4z = fm * zx, fm * zy, fm * zz - g
    b4x, b4y, b4z = _omega_dot(J, Ji, w4x, w4y, w4z, mx, my, mz)
    t4x, t4y, t4z = _theta_dot(q4x, q4y, q4z, w4x, w4y, w4z)
    c = dt / 6.0
    p[i, 0] = px + c * (vx + 2.0 * v2x + 2.0 * v3x + v4x)
    p[i, 1] = py + c * (vy + 2.0 * v2y + 2.0 * v3y + v4y)
    p[i, 2] = pz + c * (vz + 2.0 * v2z + 2.0 * v3z + v4z)
    v[i, 0] = vx + c * (a1x + 2.0 * a2x + 2.0 * a3x + a4x)
    v[i, 1] = vy + c * (a1y + 2.0 * a2y + 2.0 * a3y + a4y)
    v[i, 2] = vz + c * (a1z + 2.0 * a2z + 2.0 * a3z + a4z)
    omega[i, 0] = wx + c * (b1x + 2.0 * b2x + 2.0 * b3x + b4x)
    omega[i, 1] = wy + c * (b1y + 2.0 * b2y + 2.0 * b3y + b4y)
    omega[i, 2] = wz + c * (b1z + 2.0 * b2z + 2.0 * b3z + b4z)
    _rotate_by_exp(
        R, i,
        c * (t1x + 2.0 * t2x + 2.0 * t3x + t4x),
        c * (t1y + 2.0 * t2y + 2.0 * t3y + t4y),
        c * (t1z + 2.0 * t2z + 2.0 * t3z + t4z),
    )  # fmt: skip


@batch_kernel("p", min_parallel=64)
def integrate(
    p: NDArray[np.float64],
    v: NDArray[np.float64],
    R: NDArray[np.float64],
    omega: NDArray[np.float64],
    wrench: NDArray[np.float64],
    steps: int,
    model: MultirotorModel,
) -> None:
    """Advance every robot by ``steps`` substeps, in place, each holding its commanded body wrench
    ``wrench[i] = (f, m_x, m_y, m_z)`` (through the rotors in 'rotors' mode)."""
    for i in nb.prange(p.shape[0]):
        f, mx, my, mz = applied_wrench(wrench[i, 0], wrench[i, 1], wrench[i, 2], wrench[i, 3], model)
        for _ in range(steps):
            substep(p, v, R, omega, i, f, mx, my, mz, model)
