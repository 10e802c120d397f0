"""The slip model checked against MuJoCo on inclined planes (``benchmarks/vehicle_dynamics.py``, tests).

Two measurements, both on a plane of slope ``theta`` rising along +x:

- :func:`displacement_case`: the vehicle starts at heading ``psi`` (0 = facing uphill), is dropped
  and settled in MuJoCo, and the slip model starts from MuJoCo's settled pose and velocity; both then
  repeat one action ``actions`` times. The score is the per-action displacement error
  ``|d_slip - d_mujoco|`` over ``max(|d_mujoco|, floor_m)``, averaged over the actions.
- :func:`sliding_onset_deg`: the smallest slope (bisection to ``tol_deg``) on which a braked vehicle
  (zero wheel speeds) slides more than ``slide_m`` downhill within ``hold_s`` after settling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from navrl.robots.grid_yaw import GridYawVehicleConfig
from navrl.robots.mujoco_vehicle import MujocoVehicle
from navrl.robots.physics import VehiclePhysicsConfig
from navrl.robots.slip import SlipVehicle
from navrl.worlds.terrain import HeightmapStack, heightmap_stack

PLANE_SIZE_M = 40.0
PLANE_CELL_M = 0.1
START = (20.0, 20.0)


def plane(slope_deg: float, size_m: float = PLANE_SIZE_M, cell_m: float = PLANE_CELL_M) -> HeightmapStack:
    """A one-world stack: a plane through (20 m, 20 m, 0) rising along +x at ``slope_deg``."""
    n = round(size_m / cell_m) + 1
    x = np.arange(n) * cell_m - START[0]
    h = np.broadcast_to(math.tan(math.radians(slope_deg)) * x, (n, n)).astype(np.float32)
    return heightmap_stack(h[None].copy(), cell_m, (0.0, 0.0))


@dataclass
class Engines:
    """One slip model and one single-row MuJoCo vehicle with the same configs."""

    vehicle: GridYawVehicleConfig
    physics: VehiclePhysicsConfig

    def __post_init__(self) -> None:
        self.slip = SlipVehicle(self.vehicle, self.physics)
        self.mujoco = MujocoVehicle(self.vehicle, self.physics, 1, PLANE_CELL_M)


def run_both(
    eng: Engines, hm: HeightmapStack, heading_rad: float, mu: float, wheel: NDArray[np.float64], actions: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-action (dx, dy, dyaw) of slip and MuJoCo, each (actions, 3), with wheel speeds ``wheel`` (2,)."""
    world = np.zeros(1, np.int64)
    mus = np.array([mu])
    eng.mujoco.place(np.array([0]), hm, world, np.array([[*START, heading_rad]]), mus)
    pose_m = eng.mujoco.read()[0]
    pose_s, vel_s = pose_m.copy(), eng.mujoco.velocity()
    out_s, out_m = np.empty((actions, 3)), np.empty((actions, 3))
    w = np.asarray(wheel, np.float64)[None]
    for k in range(actions):
        before = pose_s.copy()
        eng.slip.advance(hm, world, pose_s, vel_s, w, mus)
        out_s[k] = _delta(before[0], pose_s[0])
        before = pose_m
        eng.mujoco.advance(hm, world, w)
        pose_m = eng.mujoco.read()[0]
        out_m[k] = _delta(before[0], pose_m[0])
    return out_s, out_m


def _delta(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    d = b - a
    d[2] = math.atan2(math.sin(d[2]), math.cos(d[2]))
    return d


def displacement_case(
    eng: Engines, slope_deg: float, heading_deg: float, mu: float, action: int, actions: int = 4, floor_m: float = 0.02
) -> dict[str, float]:
    """One grid point (module docstring): the relative displacement error and both engines' mean motion."""
    hm = plane(slope_deg)
    ds, dm = run_both(eng, hm, math.radians(heading_deg), mu, eng.slip.commands[action], actions)
    err = np.linalg.norm(ds[:, :2] - dm[:, :2], axis=1) / np.maximum(np.linalg.norm(dm[:, :2], axis=1), floor_m)
    return {
        "slope_deg": slope_deg,
        "heading_deg": heading_deg,
        "mu": mu,
        "action": action,
        "rel_error": float(err.mean()),
        "slip_step_m": float(np.linalg.norm(ds[:, :2], axis=1).mean()),
        "mujoco_step_m": float(np.linalg.norm(dm[:, :2], axis=1).mean()),
        "slip_uphill_m": float(ds[:, 0].mean()),
        "mujoco_uphill_m": float(dm[:, 0].mean()),
        "slip_yaw_deg": float(np.degrees(ds[:, 2]).mean()),
        "mujoco_yaw_deg": float(np.degrees(dm[:, 2]).mean()),
    }


def slides(
    eng: Engines, engine: str, slope_deg: float, heading_deg: float, mu: float, hold_s: float, slide_m: float
) -> bool:
    """Whether a braked vehicle slides more than ``slide_m`` downhill within ``hold_s`` (after settling)."""
    actions = max(1, round(hold_s / eng.vehicle.step_duration_s))
    ds, dm = run_both(eng, plane(slope_deg), math.radians(heading_deg), mu, np.zeros(2), actions)
    d = ds if engine == "slip" else dm
    return bool(-d[:, 0].sum() > slide_m)


def sliding_onset_deg(
    eng: Engines, engine: str, heading_deg: float, mu: float, *, hold_s: float = 1.0, slide_m: float = 0.02,
    tol_deg: float = 0.5, low: float = 0.0, high: float = 60.0,
) -> float:  # fmt: skip
    """The slope where a braked vehicle starts to slide (module docstring), by bisection."""
    while high - low > tol_deg:
        mid = 0.5 * (low + high)
        if slides(eng, engine, mid, heading_deg, mu, hold_s, slide_m):
            high = mid
        else:
            low = mid
    return 0.5 * (low + high)
