"""Geometric (Lee / Mellinger-Kumar) controller with an integral term (seed 001, section 3.4, eqs. 3.5-3.8).

The policy's action ``(v_x, v_y, w_z)`` in [-1, 1]^3 (body frame, FLU) becomes references (section 3.4.2)::

    v_cmd = M_lv R_z(psi) [v_x, v_y, 0]^T      r_cmd = M_av w_z

with ``psi`` the drone's measured yaw (the seed rotates by the full attitude and then forces the z
component to 0; the yaw rotation gives the same ground-plane direction without the tilt). Without
smoothing the velocity reference is ``v_cmd`` itself; with ``smoothing_time_s = tau > 0`` it follows
``v_cmd`` through a first-order filter (the seed's own proposal against the sway of section 5.1),
and the filter's acceleration ``a_d = (v_cmd - v_d) / tau`` and jerk ``j_d = -a_d / tau`` feed forward.
The same filter shapes the yaw rate. ``p_d`` and ``psi_d`` integrate the references (exactly, for a command
held over the substep); ``p_d,z = H`` and ``v_d,z = 0`` hold the flight height.

The control law, at every physics substep (the seed runs position and attitude loops at 250 Hz)::

    F_d   = -K_p e_p - K_v e_v - K_i int(e_p) dt + m g z_w + m a_d          (3.5)  f = F_d . z_B
    z_d   = F_d / |F_d|;  y_d = z_d x x_c / |.|, x_c = (cos psi_d, sin psi_d, 0);  x_d = y_d x z_d   (3.6)
    m_B   = -K_r e_R - K_w e_w,  e_R = 1/2 (R_d^T R - R^T R_d)^v,  e_w = omega - omega_d        (3.7)
    omega_d = (-h . y_d, h . x_d, psi_d' z_d,z),  h = (m / f) (j_d - (z_d . j_d) z_d)               (3.8)

as the issue corrects the seed: the transposes in ``e_R`` (the seed's text drops them), the jerk in
``h`` (the seed writes the acceleration; Mellinger-Kumar and Pegasus use the jerk) and the scalar
``z_d,z`` in the third entry of ``omega_d``. ``e_w`` compares omega with omega_d directly, as the seed and
Pegasus do (Lee et al. first map omega_d by ``R^T R_d``; the two agree at ``R = R_d``). ``e_p = p - p_d``,
``e_v = v - v_d``; the integral is clamped per axis to ``integral_limit_ms`` and grows only while that
axis' error is within ``integral_band_m``.

Gains (the seed gives none) default to the Pegasus simulator's non-linear controller, the seed's
ref. [61]: K_p = 10 N/m, K_v = 8.5 N s/m, K_i = 1.5 N/(m s), K_r = 3.5 N m/rad, K_w = 0.5 N m s/rad,
diagonal. For the Iris (m = 1.5 kg) that is a translational loop at 2.6 rad/s, damping 1.1, and an
attitude loop at 11 rad/s (roll / pitch), damping 0.78.

:class:`ControlledMultirotor` is what an env uses: state + references for N robots, ``reset(rows, pose)``
and ``step(actions) -> poses``; one call runs ``decimation`` substeps of controller + dynamics in one
numba kernel (:func:`fly`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.config import check_range
from navrl.core.geometry import wrap_angle, wrap_angle_scalar
from navrl.core.kernels import batch_kernel
from navrl.robots.multirotor import (
    MultirotorConfig,
    MultirotorModel,
    MultirotorState,
    _cross,
    applied_wrench,
    so3_exp,
    substep,
)

Triple = tuple[float, float, float]


@dataclass(frozen=True)
class GeometricControllerConfig:
    """Gains, reference shaping, velocity limits, flight height and rate of the controller (eqs. 3.5-3.8)."""

    k_p: Triple = (10.0, 10.0, 10.0)
    """K_p, position gain per world axis [N/m], each >= 0 (Pegasus)."""
    k_v: Triple = (8.5, 8.5, 8.5)
    """K_v, velocity gain per world axis [N s/m], each >= 0 (Pegasus)."""
    k_i: Triple = (1.5, 1.5, 1.5)
    """K_i, integral gain per world axis [N/(m s)], each >= 0 (Pegasus)."""
    k_r: Triple = (3.5, 3.5, 3.5)
    """K_r, attitude gain per body axis [N m/rad], each >= 0 (Pegasus)."""
    k_w: Triple = (0.5, 0.5, 0.5)
    """K_w, body-rate gain per body axis [N m s/rad], each >= 0 (Pegasus)."""
    integral_limit_ms: float = 1.0
    """Clamp on each axis of int(e_p) dt [m s], in [0, 100] (at most K_i x 1 = 1.5 N of integral force)."""
    integral_band_m: float = 0.1
    """Anti-windup: an axis integrates e_p only while |e_p| < this [m], in (0, 100]. With the integral on
    through a 0.5 m altitude step, the Pegasus gains overshoot by 9.5 % and leave a 5 cm tail after 3 s
    (a slow pole at -K_i / K_p); within 0.1 m they keep the integral for steady state without either."""
    smoothing_time_s: float = 0.4
    """tau of the first-order reference filter [s], in [0, 10]; 0 turns smoothing off (the seed). On by
    default, from benchmarks/controller_validation.py on the seed's manoeuvre: step references (tau = 0)
    overshoot the commanded 1.5 m/s by 49 % (the position reference runs ahead of the drone and the
    position loop catches up), peak 3.6 cm off the flight height and 3.7 deg off in yaw (goal 2); tau = 0.15
    / 0.3 / 0.4 / 0.5 s overshoot by 36 / 10 / 1.3 / 0 %. 0.4 s is the shortest that meets the 10 % goal
    with a margin (yaw error 1.6 deg, altitude within 1.2 cm); it costs rise time (95 % of a speed step in 1.2 s)."""
    max_speed_mps: float = 1.5
    """M_lv: speed of |v_x| = 1 [m/s], in (0, 20]."""
    max_yaw_rate_radps: float = 1.0
    """M_av: yaw rate of |w_z| = 1 [rad/s], in (0, 10]."""
    flight_height_m: float = 1.8
    """H: the height reference [m], in (0, 100]."""
    decimation: int = 4
    """Physics substeps per policy step, in [1, 10,000]: 4 (62.5 Hz, seed 001's navigation task), 62 (about
    0.25 s, the exploration step)."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        for gain in ("k_p", "k_v", "k_i", "k_r", "k_w"):
            value = getattr(self, gain)
            if not (
                isinstance(value, tuple | list)
                and len(value) == 3
                and all(isinstance(g, int | float) and math.isfinite(g) and 0.0 <= g <= 1e4 for g in value)
            ):
                raise ValueError(f"{name}.{gain} must be three gains in [0, 10000]; got {value!r}")
        check_range(f"{name}.integral_limit_ms", self.integral_limit_ms, 0.0, 100.0)
        check_range(f"{name}.integral_band_m", self.integral_band_m, 0.0, 100.0, low_open=True)
        check_range(f"{name}.smoothing_time_s", self.smoothing_time_s, 0.0, 10.0)
        check_range(f"{name}.max_speed_mps", self.max_speed_mps, 0.0, 20.0, low_open=True)
        check_range(f"{name}.max_yaw_rate_radps", self.max_yaw_rate_radps, 0.0, 10.0, low_open=True)
        check_range(f"{name}.flight_height_m", self.flight_height_m, 0.0, 100.0, low_open=True)
        if (
            not isinstance(self.decimation, int)
            or isinstance(self.decimation, bool)
            or not 1 <= self.decimation <= 10000
        ):
            raise ValueError(f"{name}.decimation must be an integer in [1, 10000]; got {self.decimation!r}")

    def params(self, dt_s: float) -> ControllerParams:
        """The config as the kernels take it, for physics substeps of ``dt_s``."""
        tau = float(self.smoothing_time_s)
        return ControllerParams(
            np.array(self.k_p, np.float64), np.array(self.k_v, np.float64), np.array(self.k_i, np.float64),
            np.array(self.k_r, np.float64), np.array(self.k_w, np.float64),
            float(self.integral_limit_ms), float(self.integral_band_m), tau, math.exp(-dt_s / tau) if tau > 0 else 0.0,
            float(self.max_speed_mps), float(self.max_yaw_rate_radps), float(self.flight_height_m),
        )  # fmt: skip


class ControllerParams(NamedTuple):
    """:class:`GeometricControllerConfig` resolved for the kernels."""

    k_p: NDArray[np.float64]
    k_v: NDArray[np.float64]
    k_i: NDArray[np.float64]
    k_r: NDArray[np.float64]
    k_w: NDArray[np.float64]
    i_max: float
    i_band: float
    tau: float
    decay: float
    """exp(-dt / tau): the filter's factor over one substep (0 without smoothing)."""
    v_max: float
    r_max: float
    height: float


@dataclass
class ControllerState:
    """Per-robot references and integral, first axis the robot (world frame)."""

    p_d: NDArray[np.float64]
    """(N, 3) position reference [m]; z is the flight height."""
    v_d: NDArray[np.float64]
    """(N, 2) horizontal velocity reference [m/s] (the filter's state)."""
    yaw_d: NDArray[np.float64]
    """(N,) yaw reference [rad], wrapped to [-pi, pi)."""
    yaw_rate_d: NDArray[np.float64]
    """(N,) yaw-rate reference [rad/s] (the filter's state)."""
    e_i: NDArray[np.float64]
    """(N, 3) clamped integral of the position error [m s]."""

    @classmethod
    def zeros(cls, n: int) -> ControllerState:
        return cls(np.zeros((n, 3)), np.zeros((n, 2)), np.zeros(n), np.zeros(n), np.zeros((n, 3)))


@nb.njit(cache=True)
def _control(
    p: NDArray[np.float64],
    v: NDArray[np.float64],
    R: NDArray[np.float64],
    omega: NDArray[np.float64],
    i: int,
    ref: NDArray[np.float64],
    rd: NDArray[np.float64],
    eix: float,
    eiy: float,
    eiz: float,
    c: ControllerParams,
    mass: float,
    g: float,
) -> tuple[float, float, float, float, float, float, float]:
    """Eqs. 3.5-3.8 for robot ``i``; ``ref`` (14,) = p_d, v_d, a_d, j_d (3 each), psi_d, psi_d'.
    Returns (f, m_x, m_y, m_z, e_R) and writes R_d row-major into ``rd`` (9,)."""
    kp, kv, ki = c.k_p, c.k_v, c.k_i
    fx = -kp[0] * (p[i, 0] - ref[0]) - kv[0] * (v[i, 0] - ref[3]) - ki[0] * eix + mass * ref[6]
    fy = -kp[1] * (p[i, 1] - ref[1]) - kv[1] * (v[i, 1] - ref[4]) - ki[1] * eiy + mass * ref[7]
    fz = -kp[2] * (p[i, 2] - ref[2]) - kv[2] * (v[i, 2] - ref[5]) - ki[2] * eiz + mass * (g + ref[8])
    f = fx * R[i, 0, 2] + fy * R[i, 1, 2] + fz * R[i, 2, 2]
    n = math.sqrt(fx * fx + fy * fy + fz * fz)
    inv = 1.0 / n if n > 1e-9 else 0.0
    zx, zy, zz = (fx * inv, fy * inv, fz * inv) if n > 1e-9 else (0.0, 0.0, 1.0)
    jx, jy, jz, yaw_d, yaw_rate = ref[9], ref[10], ref[11], ref[12], ref[13]
    yx, yy, yz = _cross(zx, zy, zz, math.cos(yaw_d), math.sin(yaw_d), 0.0)
    n = math.sqrt(yx * yx + yy * yy + yz * yz)
    if n < 1e-9:  # thrust horizontal along the heading: any y_d orthogonal to z_d
        yx, yy, yz, n = -zy, zx, 0.0, math.hypot(zx, zy)
    inv = 1.0 / n
    yx, yy, yz = yx * inv, yy * inv, yz * inv
    xx, xy, xz = _cross(yx, yy, yz, zx, zy, zz)
    # e_R = 1/2 vee(M - M^T), M = R_d^T R
    m01 = xx * R[i, 0, 1] + xy * R[i, 1, 1] + xz * R[i, 2, 1]
    m02 = xx * R[i, 0, 2] + xy * R[i, 1, 2] + xz * R[i, 2, 2]
    m10 = yx * R[i, 0, 0] + yy * R[i, 1, 0] + yz * R[i, 2, 0]
    m12 = yx * R[i, 0, 2] + yy * R[i, 1, 2] + yz * R[i, 2, 2]
    m20 = zx * R[i, 0, 0] + zy * R[i, 1, 0] + zz * R[i, 2, 0]
    m21 = zx * R[i, 0, 1] + zy * R[i, 1, 1] + zz * R[i, 2, 1]
    erx, ery, erz = 0.5 * (m21 - m12), 0.5 * (m02 - m20), 0.5 * (m10 - m01)
    hx = hy = hz = 0.0
    if f > 1e-6:  # eq. 3.8 with the jerk
        zj = zx * jx + zy * jy + zz * jz
        s = mass / f
        hx, hy, hz = s * (jx - zj * zx), s * (jy - zj * zy), s * (jz - zj * zz)
    wdx, wdy, wdz = -(hx * yx + hy * yy + hz * yz), hx * xx + hy * xy + hz * xz, yaw_rate * zz
    kr, kw = c.k_r, c.k_w
    mx = -kr[0] * erx - kw[0] * (omega[i, 0] - wdx)
    my = -kr[1] * ery - kw[1] * (omega[i, 1] - wdy)
    mz = -kr[2] * erz - kw[2] * (omega[i, 2] - wdz)
    rd[0], rd[1], rd[2], rd[3], rd[4], rd[5], rd[6], rd[7], rd[8] = xx, yx, zx, xy, yy, zy, xz, yz, zz
    return f, mx, my, mz, erx, ery, erz


@batch_kernel("p", min_parallel=64)
def control_wrench(
    p: NDArray[np.float64],
    v: NDArray[np.float64],
    R: NDArray[np.float64],
    omega: NDArray[np.float64],
    refs: NDArray[np.float64],
    e_i: NDArray[np.float64],
    c: ControllerParams,
    mass: float,
    g: float,
    wrench: NDArray[np.float64],
    e_R: NDArray[np.float64],
    R_d: NDArray[np.float64],
) -> None:
    """Eqs. 3.5-3.8 for explicit references ``refs`` (N, 14) = p_d, v_d, a_d, j_d, psi_d, psi_d'; writes the
    wrench (N, 4) = (f, m_B), ``e_R`` (N, 3) and ``R_d`` (N, 3, 3). Used by tests and analyses; envs use :func:`fly`."""
    for i in nb.prange(p.shape[0]):
        rd = np.empty(9)
        f, mx, my, mz, erx, ery, erz = _control(
            p, v, R, omega, i, refs[i], rd, e_i[i, 0], e_i[i, 1], e_i[i, 2], c, mass, g
        )
        wrench[i, 0], wrench[i, 1], wrench[i, 2], wrench[i, 3] = f, mx, my, mz
        e_R[i, 0], e_R[i, 1], e_R[i, 2] = erx, ery, erz
        for k in range(9):
            R_d[i, k // 3, k % 3] = rd[k]


@nb.njit(cache=True, inline="always")
def _wrap(a: float) -> float:
    """wrap_angle_scalar, skipping its float modulo for the angles already in [-pi, pi) (nearly all)."""
    return a if -math.pi <= a < math.pi else wrap_angle_scalar(a)


@batch_kernel("p", min_parallel=64)
def fly(
    p: NDArray[np.float64],
    v: NDArray[np.float64],
    R: NDArray[np.float64],
    omega: NDArray[np.float64],
    p_d: NDArray[np.float64],
    v_d: NDArray[np.float64],
    yaw_d: NDArray[np.float64],
    yaw_rate_d: NDArray[np.float64],
    e_i: NDArray[np.float64],
    actions: NDArray[np.float64],
    decimation: int,
    c: ControllerParams,
    model: MultirotorModel,
    wrench: NDArray[np.float64],
) -> None:
    """One policy step for every robot, in place: ``decimation`` substeps of references from ``actions``
    (N, 3) (clipped to [-1, 1]), controller (eqs. 3.5-3.8) and dynamics; ``wrench`` (N, 4) gets the last
    applied wrench. References, filter and integral live in ``p_d, v_d, yaw_d, yaw_rate_d, e_i``."""
    dt, tau, decay, mass, g = model.dt, c.tau, c.decay, model.mass, model.gravity
    grow = tau * (1.0 - decay)  # integral of the filter's decay over a substep, / (v_d - v_cmd)
    for i in nb.prange(p.shape[0]):
        ref, rd = np.zeros(14), np.empty(9)
        ax = min(max(actions[i, 0], -1.0), 1.0)
        ay = min(max(actions[i, 1], -1.0), 1.0)
        az = min(max(actions[i, 2], -1.0), 1.0)
        f = mx = my = mz = 0.0
        for _ in range(decimation):
            hx = math.hypot(R[i, 0, 0], R[i, 1, 0])  # cos, sin of the measured yaw without atan2
            cs, sn = (R[i, 0, 0] / hx, R[i, 1, 0] / hx) if hx > 1e-12 else (1.0, 0.0)
            cx, cy, cr = c.v_max * (cs * ax - sn * ay), c.v_max * (sn * ax + cs * ay), c.r_max * az
            if tau > 0.0:
                vx, vy, r = v_d[i, 0], v_d[i, 1], yaw_rate_d[i]
                adx, ady = (cx - vx) / tau, (cy - vy) / tau
            else:
                vx, vy, r, adx, ady = cx, cy, cr, 0.0, 0.0
            ref[0], ref[1], ref[2] = p_d[i, 0], p_d[i, 1], c.height
            ref[3], ref[4], ref[5], ref[6], ref[7], ref[8] = vx, vy, 0.0, adx, ady, 0.0
            jdx, jdy = (-adx / tau, -ady / tau) if tau > 0.0 else (0.0, 0.0)
            ref[9], ref[10], ref[11], ref[12], ref[13] = jdx, jdy, 0.0, yaw_d[i], r
            epx, epy, epz = p[i, 0] - ref[0], p[i, 1] - ref[1], p[i, 2] - ref[2]
            f, mx, my, mz, _, _, _ = _control(p, v, R, omega, i, ref, rd, e_i[i, 0], e_i[i, 1], e_i[i, 2], c, mass, g)
            f, mx, my, mz = applied_wrench(f, mx, my, mz, model)
            substep(p, v, R, omega, i, f, mx, my, mz, model)
            if abs(epx) < c.i_band:
                e_i[i, 0] = min(max(e_i[i, 0] + dt * epx, -c.i_max), c.i_max)
            if abs(epy) < c.i_band:
                e_i[i, 1] = min(max(e_i[i, 1] + dt * epy, -c.i_max), c.i_max)
            if abs(epz) < c.i_band:
                e_i[i, 2] = min(max(e_i[i, 2] + dt * epz, -c.i_max), c.i_max)
            if tau > 0.0:  # exact over the substep for a held command
                p_d[i, 0] += cx * dt + (vx - cx) * grow
                p_d[i, 1] += cy * dt + (vy - cy) * grow
                yaw_d[i] = _wrap(yaw_d[i] + cr * dt + (r - cr) * grow)
                v_d[i, 0], v_d[i, 1] = cx + (vx - cx) * decay, cy + (vy - cy) * decay
                yaw_rate_d[i] = cr + (r - cr) * decay
            else:
                p_d[i, 0] += cx * dt
                p_d[i, 1] += cy * dt
                yaw_d[i] = _wrap(yaw_d[i] + cr * dt)
                v_d[i, 0], v_d[i, 1], yaw_rate_d[i] = cx, cy, cr
            p_d[i, 2] = c.height
        wrench[i, 0], wrench[i, 1], wrench[i, 2], wrench[i, 3] = f, mx, my, mz


@dataclass
class ControlledMultirotor:
    """N quadrotors flown by the geometric controller: what an env's Robot part wraps.

    - ``reset(rows, pose, z=None)``: put ``rows`` level and at rest at ``pose`` (M, 3) = (x, y, yaw), at height
      ``z`` (M,) (default the flight height), with references at the pose and the flight height.
    - ``step(actions)``: ``actions`` (N, 3) = (v_x, v_y, w_z) in [-1, 1] (clipped), held for ``decimation``
      substeps of ``dt_s``; returns the poses (N, 3) = (x, y, yaw) (a fresh array).
    - Read-outs for observations and terms: ``state`` (:class:`MultirotorState`: ``p``, ``v``, ``R``,
      ``omega``), ``ref`` (:class:`ControllerState`), ``z``, ``roll_pitch``, ``body_velocity``, ``wrench``
      (N, 4) the last applied wrench, ``step_duration_s``.

    A step that leaves the state non-finite (it should not) is the caller's crash to detect: ``z`` is NaN there.
    """

    num_robots: int
    model_config: MultirotorConfig = field(default_factory=MultirotorConfig)
    config: GeometricControllerConfig = field(default_factory=GeometricControllerConfig)

    def __post_init__(self) -> None:
        if not isinstance(self.num_robots, int) or self.num_robots < 1:
            raise ValueError(f"ControlledMultirotor.num_robots must be a positive integer; got {self.num_robots!r}")
        n = self.num_robots
        self.model = self.model_config.model()
        self.params = self.config.params(self.model_config.dt_s)
        self.state = MultirotorState.at_rest(n)
        self.ref = ControllerState.zeros(n)
        self.wrench = np.zeros((n, 4))
        self.reset(np.arange(n), np.zeros((n, 3)))

    @property
    def step_duration_s(self) -> float:
        """One policy step [s]: decimation x dt."""
        return self.config.decimation * self.model_config.dt_s

    def reset(self, rows: NDArray[np.int64], pose: NDArray[np.float64], z: NDArray[np.float64] | None = None) -> None:
        rows = np.asarray(rows, np.int64).reshape(-1)
        pose = np.asarray(pose, np.float64)
        height = self.config.flight_height_m
        zz = np.full(len(rows), height) if z is None else np.asarray(z, np.float64).reshape(-1)
        if rows.size and (rows.min() < 0 or rows.max() >= self.num_robots):
            raise ValueError(f"ControlledMultirotor.reset rows must be in [0, {self.num_robots}); got {rows!r}")
        if pose.shape != (len(rows), 3) or not np.isfinite(pose).all():
            raise ValueError(f"ControlledMultirotor.reset pose must be finite, shape ({len(rows)}, 3); got {pose!r}")
        if zz.shape != (len(rows),) or not np.isfinite(zz).all():
            raise ValueError(f"ControlledMultirotor.reset z must be finite, shape ({len(rows)},); got {z!r}")
        s, r = self.state, self.ref
        s.p[rows] = np.stack([pose[:, 0], pose[:, 1], zz], axis=1)
        s.v[rows], s.omega[rows] = 0.0, 0.0
        s.R[rows] = so3_exp(np.stack([np.zeros(len(rows)), np.zeros(len(rows)), pose[:, 2]], axis=1))
        r.p_d[rows] = np.stack([pose[:, 0], pose[:, 1], np.full(len(rows), height)], axis=1)
        r.v_d[rows], r.yaw_rate_d[rows], r.e_i[rows] = 0.0, 0.0, 0.0
        r.yaw_d[rows] = wrap_angle(pose[:, 2])
        self.wrench[rows] = (self.model_config.mass_kg * self.model_config.gravity_mps2, 0.0, 0.0, 0.0)

    def step(self, actions: NDArray[np.floating]) -> NDArray[np.float64]:
        a = np.ascontiguousarray(actions, np.float64)
        if a.shape != (self.num_robots, 3) or not np.isfinite(a).all():
            raise ValueError(
                f"ControlledMultirotor.step actions must be finite, shape ({self.num_robots}, 3); got {a!r}"
            )
        s, r = self.state, self.ref
        fly(s.p, s.v, s.R, s.omega, r.p_d, r.v_d, r.yaw_d, r.yaw_rate_d, r.e_i, a,
            self.config.decimation, self.params, self.model, self.wrench)  # fmt: skip
        return self.poses

    @property
    def poses(self) -> NDArray[np.float64]:
        """(N, 3) x, y [m], yaw [rad] in [-pi, pi]."""
        return np.stack([self.state.p[:, 0], self.state.p[:, 1], self.state.yaw], axis=1)

    @property
    def z(self) -> NDArray[np.float64]:
        """(N,) height [m]."""
        return self.state.p[:, 2].copy()

    @property
    def roll_pitch(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(roll, pitch) [rad] of the ZYX Euler angles (roll positive left side up, pitch positive nose down)."""
        R = self.state.R
        return np.arctan2(R[:, 2, 1], R[:, 2, 2]), np.arcsin(np.clip(-R[:, 2, 0], -1.0, 1.0))

    @property
    def body_velocity(self) -> NDArray[np.float64]:
        """(N, 3) velocity in the body frame [m/s]."""
        return self.state.body_velocity
