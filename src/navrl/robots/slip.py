"""A batched slip model of the grid-yaw vehicle (``dynamics="slip"``): traction-limited motion, fast.

The vehicle is a planar rigid body (mass m, yaw inertia I_z: :meth:`VehiclePhysicsConfig.inertia`)
moving over the horizontal plane on four point contacts at the footprint corners, each a wheel
whose surface speed is the action's wheel-speed command (:func:`~navrl.robots.physics.wheel_commands`:
ideal wheel servos). It keeps its velocity (vx, vy, yaw rate) from one action to the next. In each
of ``slip_substeps`` steps of an action period:

- the ground under it is the plane through the terrain heights at the four contacts (the same
  plane the kinematic attitude uses), gradient G, slope theta = atan|G|;
- gravity pulls it downhill with the horizontal acceleration g sin(theta) cos(theta);
- each wheel's contact slips with the body velocity at the contact minus the wheel's surface speed
  (along the heading, projected to the horizontal); Coulomb friction opposes the slip with at most
  mu N cos(theta), N = m g cos(theta) / 4 (the horizontal part of the in-plane friction, so sliding
  starts exactly where tan(theta) = mu);
- the velocity at the end of the substep is implicit Euler's with that friction (a small convex
  problem per row, solved by Newton's method), then the pose is integrated with it.

What follows: progress falls uphill and reverses once the slope beats mu; side slopes make it
drift; low mu limits how fast it reaches the commanded speed and yaw rate (under-rotation); a
braked vehicle (zero wheel speeds) holds below atan(mu) and slides, never up, above. On flat
ground with high mu the wheels track their commands after a short spin-up, which is the kinematic
model's step up to the arc the wheels drive instead of its turn-then-advance (tested).
Attitude and height follow the terrain plane, as in the kinematic model. Checked against the
MuJoCo vehicle (:mod:`navrl.robots.mujoco_vehicle`) by ``benchmarks/vehicle_dynamics.py``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv
from navrl.core.kernels import batch_kernel
from navrl.robots.grid_yaw import GridYawRobot, GridYawVehicleConfig
from navrl.robots.physics import GRAVITY, VehiclePhysicsConfig, wheel_commands
from navrl.worlds.terrain import bilinear_at

_SLIP_EPS = 3e-3
"""Slip speed [m/s] below which Coulomb friction is smoothed (|s| ~ sqrt(s^2 + eps^2)."""
_NEWTON_ITERATIONS = 4
_NEWTON_TOL = 1e-6
"""Newton stops once its step changes the velocity by less than this [m/s]."""


@nb.njit(cache=True, inline="always")
def _dissipation(
    v0: float,
    v1: float,
    v2: float,
    pv0: float,
    pv1: float,
    pv2: float,
    mass: float,
    iz: float,
    dt: float,
    hl: float,
    hw: float,
    ul: float,
    ur: float,
    f_max: float,
    eps: float,
) -> float:
    """The implicit-Euler objective: kinetic distance to the predicted velocity plus dt x friction power."""
    phi = 0.5 * (mass * ((v0 - pv0) ** 2 + (v1 - pv1) ** 2) + iz * (v2 - pv2) ** 2)
    for k in range(4):
        px = hl if k < 2 else -hl
        py = hw if k % 2 == 0 else -hw
        sx = v0 - v2 * py - (ul if py > 0.0 else ur)
        sy = v1 + v2 * px
        phi += dt * f_max * math.sqrt(sx * sx + sy * sy + eps * eps)
    return phi


@batch_kernel(rows_arg="pose")
def slip_advance(
    stack: NDArray[np.float32],
    inv_cell: float,
    ox: float,
    oy: float,
    world: NDArray[np.int64],
    pose: NDArray[np.float64],
    vel: NDArray[np.float64],
    wheel: NDArray[np.float64],
    mu: NDArray[np.float64],
    length: float,
    width: float,
    mass: float,
    iz: float,
    period: float,
    substeps: int,
) -> None:
    """Advance ``pose`` (N, 3: x, y, yaw) and ``vel`` (N, 3: vx, vy world [m/s], yaw rate [rad/s]) in
    place by one action period with wheel surface speeds ``wheel`` (N, 2: left, right [m/s]).

    Each substep solves implicit Euler with Coulomb friction at the four contacts: the body-frame
    velocity minimising 1/2 |v - v_pred|_M^2 + dt sum_k f_max |slip_k(v)| (a convex problem; |.|
    smoothed by ``_SLIP_EPS``), by Newton's method with backtracking.
    """
    dt = period / substeps
    hl = 0.5 * length
    hw = 0.5 * width
    eps = _SLIP_EPS
    for m in nb.prange(pose.shape[0]):
        h = stack[world[m]]
        x, y, yaw = pose[m, 0], pose[m, 1], pose[m, 2]
        vx, vy, r = vel[m, 0], vel[m, 1], vel[m, 2]
        for _ in range(substeps):
            c = math.cos(yaw)
            s = math.sin(yaw)
            zfl = bilinear_at(h, inv_cell, ox, oy, x + c * hl - s * hw, y + s * hl + c * hw)
            zfr = bilinear_at(h, inv_cell, ox, oy, x + c * hl + s * hw, y + s * hl - c * hw)
            zrl = bilinear_at(h, inv_cell, ox, oy, x - c * hl - s * hw, y - s * hl + c * hw)
            zrr = bilinear_at(h, inv_cell, ox, oy, x - c * hl + s * hw, y - s * hl - c * hw)
            gf = 0.5 * (zfl + zfr - zrl - zrr) / length  # rise per metre along the heading
            gl = 0.5 * (zfl + zrl - zfr - zrr) / width  # rise per metre to the left
            cos2 = 1.0 / (1.0 + gf * gf + gl * gl)
            f_max = mu[m] * 0.25 * mass * GRAVITY * cos2  # horizontal Coulomb limit per wheel
            wheel_h = 1.0 / math.sqrt(1.0 + gf * gf)  # horizontal share of a wheel's surface speed
            ul = wheel[m, 0] * wheel_h
            ur = wheel[m, 1] * wheel_h
            # predicted body-frame velocity: the current one plus gravity over the substep
            pv0 = c * vx + s * vy - dt * GRAVITY * gf * cos2
            pv1 = -s * vx + c * vy - dt * GRAVITY * gl * cos2
            pv2 = r
            v0, v1, v2 = pv0, pv1, pv2
            phi = _dissipation(v0, v1, v2, pv0, pv1, pv2, mass, iz, dt, hl, hw, ul, ur, f_max, eps)
            for _it in range(_NEWTON_ITERATIONS):
                g0 = mass * (v0 - pv0)
                g1 = mass * (v1 - pv1)
                g2 = iz * (v2 - pv2)
                h00, h01, h02, h11, h12, h22 = mass, 0.0, 0.0, mass, 0.0, iz
                for k in range(4):
                    px = hl if k < 2 else -hl
                    py = hw if k % 2 == 0 else -hw
                    sx = v0 - v2 * py - (ul if py > 0.0 else ur)
                    sy = v1 + v2 * px
                    n = math.sqrt(sx * sx + sy * sy + eps * eps)
                    w = dt * f_max / n
                    # d slip / d v: sx = v0 - py v2, sy = v1 + px v2
                    qx = w * sx
                    qy = w * sy
                    g0 += qx
                    g1 += qy
                    g2 += -py * qx + px * qy
                    # w (I - s s^T / n^2) in slip space, mapped back
                    axx = w * (1.0 - sx * sx / (n * n))
                    axy = -w * sx * sy / (n * n)
                    ayy = w * (1.0 - sy * sy / (n * n))
                    h00 += axx
                    h01 += axy
                    h11 += ayy
                    h02 += -py * axx + px * axy
                    h12 += -py * axy + px * ayy
                    h22 += py * py * axx - 2.0 * px * py * axy + px * px * ayy
                # solve H d = -g (symmetric 3x3, Cramer)
                c00 = h11 * h22 - h12 * h12
                c01 = h02 * h12 - h01 * h22
                c02 = h01 * h12 - h02 * h11
                det = h00 * c00 + h01 * c01 + h02 * c02
                c11 = h00 * h22 - h02 * h02
                c12 = h01 * h02 - h00 * h12
                c22 = h00 * h11 - h01 * h01
                d0 = -(c00 * g0 + c01 * g1 + c02 * g2) / det
                d1 = -(c01 * g0 + c11 * g1 + c12 * g2) / det
                d2 = -(c02 * g0 + c12 * g1 + c22 * g2) / det
                t = 1.0
                for _ls in range(8):
                    trial = _dissipation(v0 + t * d0, v1 + t * d1, v2 + t * d2, pv0, pv1, pv2,
                                         mass, iz, dt, hl, hw, ul, ur, f_max, eps)  # fmt: skip
                    if trial <= phi:
                        phi = trial
                        break
                    t *= 0.5
                else:
                    break
                v0 += t * d0
                v1 += t * d1
                v2 += t * d2
                if t * (abs(d0) + abs(d1) + abs(d2)) < _NEWTON_TOL:
                    break
            vx = c * v0 - s * v1
            vy = s * v0 + c * v1
            r = v2
            x += dt * vx
            y += dt * vy
            yaw += dt * r
        pose[m, 0] = x
        pose[m, 1] = y
        pose[m, 2] = math.atan2(math.sin(yaw), math.cos(yaw))
        vel[m, 0] = vx
        vel[m, 1] = vy
        vel[m, 2] = r


class SlipVehicle:
    """The slip model of a batch on a stack of heightmaps, without an env (tests and benchmarks use it)."""

    def __init__(self, vehicle: GridYawVehicleConfig, physics: VehiclePhysicsConfig) -> None:
        self.vehicle = vehicle
        self.physics = physics
        dyaw, advance = vehicle.action_table()
        self.commands = wheel_commands(physics, dyaw, advance, vehicle.step_duration_s)
        """(3, 2) left, right wheel surface speeds [m/s] of forward, right, left."""
        self.mass, self.iz = physics.inertia(vehicle.length_m, vehicle.width_m)

    def advance(
        self,
        hm: tuple[NDArray[np.float32], float, float, float],
        world: NDArray[np.int64],
        pose: NDArray[np.float64],
        vel: NDArray[np.float64],
        wheel: NDArray[np.float64],
        mu: NDArray[np.float64],
    ) -> None:
        """One action period for every row, ``pose`` and ``vel`` in place (see :func:`slip_advance`)."""
        v = self.vehicle
        slip_advance(*hm, world, pose, vel, np.ascontiguousarray(wheel, np.float64), mu, v.length_m, v.width_m,
                     self.mass, self.iz, v.step_duration_s, self.physics.slip_substeps)  # fmt: skip


class SlipRobot(GridYawRobot):
    """The grid-yaw vehicle moved by the slip model; observations, look-ahead and attitude as the kinematic one.

    Per row it keeps its velocity (``vel``) and the episode's friction coefficient (``mu``, drawn at
    :meth:`place` from the row's generator when ``physics.friction == "train"``). The look-ahead still
    predicts the *kinematic* next poses (what the vehicle would reach without slip).
    """

    def __init__(
        self, config: GridYawVehicleConfig, physics: VehiclePhysicsConfig, lookahead_tilt_deg: float | None = None
    ) -> None:
        super().__init__(config, lookahead_tilt_deg)
        self.physics = physics
        self.model = SlipVehicle(config, physics)
        self.vel = np.zeros((0, 3))
        self.mu = np.zeros(0)
        """Wheel-ground friction coefficient of every row's episode."""

    def bind(self, env: ComposedEnv) -> None:
        super().bind(env)
        self.vel = np.zeros((env.num_envs, 3))
        self.mu = np.ones(env.num_envs)

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        for i in rows:
            self.mu[i] = self.physics.draw_mu(env.row_rng(int(i)))
        self.vel[rows] = 0.0
        super().place(env, rows)

    def step(self, env: ComposedEnv, actions: NDArray[np.int64]) -> NDArray[np.bool_]:
        st = env.state
        self.last_action[:] = actions
        pose = st.pose.copy()
        hm = env.worlds.pool.heightmaps  # type: ignore[attr-defined]
        self.model.advance(hm, env.world, pose, self.vel, self.model.commands[actions], self.mu)
        st.pose = pose
        st.roll, st.pitch, st.z = self.attitude(env, slice(None), pose[:, 0], pose[:, 1], pose[:, 2])
        return self._after_step(env)

    def planner_info(self, env: ComposedEnv) -> dict[str, object]:
        """The kinematic keys plus ``friction`` (N,) every row's mu (privileged)."""
        return {**super().planner_info(env), "friction": self.mu}
