"""Dynamic Window Approach (Fox, Burgard & Thrun, 1997), seed 002's classical baseline, on lidar returns only.

Each decision, for every robot:

1. **Dynamic window**: the velocities reachable within one control step from the current
   command under the acceleration limits, ``v +- max_accel * dt`` and
   ``omega +- max_angular_accel * dt``, intersected with the robot's limits, sampled on a
   ``v_samples x omega_samples`` grid.
2. **Trajectories**: each pair is held for ``predict_time_s`` and rolled out with the unicycle
   model (eqs. 3.3-3.5) in the robot's frame.
3. **Obstacles** are the lidar returns of this step only (no map, no memory): a beam's hit is a
   point; a min-pooled sector's value (``lidar-100-to-10``) is spread as points over the whole
   sector, since the nearest return may lie anywhere in it. Trajectories that come closer than
   ``radius + safety_margin_m`` to a point are inadmissible.
4. **Objective** (each term in [0, 1]): ``heading_weight * (1 - |angle from the final heading
   to the goal| / pi) + clearance_weight * min(clearance, clearance_cap_m) / clearance_cap_m
   + velocity_weight * v / v_max``; the best admissible pair is commanded. With none admissible
   the robot turns in place towards the goal.

**Knows** (:attr:`DWA.reads`): its pose and last command (observation fields ``pose`` and
``command``: the seed's robot knows its position), the lidar values (field ``lidar``) with their directions
(``info["lidar_angles"]``, ``info["lidar_sector_rad"]``), the goal (``info["goal"]``), its
radius, velocity limits and step (``info["vehicle"]``). Not the occupancy grid.

Tuning: the defaults were chosen once on training worlds (world seed 0, never the test set's)
by ``nice -n 5 .venv/bin/python benchmarks/dwa_tuning.py`` (36 settings x 50 episodes of
``lidar-15``; ``benchmarks/results/dwa_tuning.json``): 94 % success there, 0 % collisions.
Seed 002 saw DWA stop in front of obstacles when badly tuned; the sweep reproduces it: with
``velocity_weight = 0.3`` the robot halts about ``clearance_cap_m`` before an obstacle between
it and the goal (standing still keeps heading and clearance at their best) and 26-50 % of the
episodes time out; ``velocity_weight = 1`` makes moving on worth more than the clearance lost.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import field_of
from navrl.core.config import build, check_range
from navrl.core.geometry import wrap_angle_scalar
from navrl.core.kernels import batch_kernel
from navrl.planners.reads import Reads

_ARC_STEP_RAD = math.radians(4.0)
"""Spacing of the points a min-pooled sector is spread over."""


def _check_int(field: str, value: Any, low: int, high: int) -> None:
    if not isinstance(value, int | np.integer) or isinstance(value, bool) or not low <= value <= high:
        raise ValueError(f"{field} must be an integer in [{low}, {high}]; got {value!r}")


@dataclass(frozen=True)
class DWAConfig:
    """Window, rollout and objective weights of the DWA (tuned on training worlds, see the module doc)."""

    max_accel_mps2: float = 1.0
    """Linear acceleration limit that bounds the window [m/s^2], > 0."""
    max_angular_accel_radps2: float = 3.0
    """Angular acceleration limit that bounds the window [rad/s^2], > 0."""
    v_samples: int = 7
    """Linear velocities sampled across the window, in [1, 100]."""
    omega_samples: int = 15
    """Angular velocities sampled across the window, in [1, 100]."""
    predict_time_s: float = 1.5
    """How long each velocity pair is rolled out [s], in (0, 20]."""
    sim_dt_s: float = 0.2
    """Integration step of the rollout [s], in (0, predict_time_s]."""
    heading_weight: float = 1.0
    """Weight of the heading term (final heading towards the goal), >= 0."""
    clearance_weight: float = 0.5
    """Weight of the clearance term (distance to the nearest return along the trajectory), >= 0."""
    velocity_weight: float = 1.0
    """Weight of the speed term (v / v_max), >= 0."""
    clearance_cap_m: float = 1.0
    """Clearance counts up to this distance [m], > 0."""
    safety_margin_m: float = 0.1
    """Extra distance to keep from returns beyond the robot's radius [m], >= 0."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        check_range(f"{name}.max_accel_mps2", self.max_accel_mps2, 0.0, 100.0, low_open=True)
        check_range(f"{name}.max_angular_accel_radps2", self.max_angular_accel_radps2, 0.0, 100.0, low_open=True)
        _check_int(f"{name}.v_samples", self.v_samples, 1, 100)
        _check_int(f"{name}.omega_samples", self.omega_samples, 1, 100)
        check_range(f"{name}.predict_time_s", self.predict_time_s, 0.0, 20.0, low_open=True)
        check_range(f"{name}.sim_dt_s", self.sim_dt_s, 0.0, self.predict_time_s, low_open=True)
        for w in ("heading_weight", "clearance_weight", "velocity_weight"):
            check_range(f"{name}.{w}", getattr(self, w), 0.0, 1000.0)
        check_range(f"{name}.clearance_cap_m", self.clearance_cap_m, 0.0, 100.0, low_open=True)
        check_range(f"{name}.safety_margin_m", self.safety_margin_m, 0.0, 10.0)


class DWA:
    """Batched Dynamic Window Approach over the lidar of ``navrl/LidarNav-v0`` (see the module docstring)."""

    name = "dwa"
    reads = (
        Reads(
            "navrl/LidarNav-v0",
            obs=("pose", "command", "lidar"),
            info=("goal", "vehicle", "lidar_angles", "lidar_sector_rad"),
        ),
    )
    privileged = False

    def __init__(self, config: DWAConfig | dict[str, Any] | None = None) -> None:
        self.config = build(DWAConfig, config)
        self._points: tuple[Any, ...] | None = None

    def act(self, obs: NDArray[np.float32], info: dict[str, Any] | None = None) -> NDArray[np.float32]:
        if info is None or "lidar_angles" not in info:
            raise ValueError("DWA needs the env's planner_info() (lidar_angles, goal, vehicle) as act()'s info")
        obs = np.asarray(obs, np.float64)
        fields = info["observation_fields"]
        width = int(fields["lidar"].columns.stop)  # the lidar is the last field
        if obs.ndim != 2 or obs.shape[1] != width:
            raise ValueError(f"DWA expects observations of shape (N, {width}); got {obs.shape}")
        c, vehicle = self.config, info["vehicle"]
        offsets, source = self._spread(np.asarray(info["lidar_angles"]), float(info["lidar_sector_rad"]))
        ranges = np.ascontiguousarray(field_of(obs, fields["lidar"])[:, source])
        out = np.empty((obs.shape[0], 2), np.float32)
        dt = vehicle.step_duration_s
        v_lo, v_hi = vehicle.linear_speed_mps
        w_max = vehicle.max_angular_speed_radps
        goal = np.ascontiguousarray(info["goal"], np.float64)
        dwa_decide(
            np.concatenate([field_of(obs, fields["pose"]), field_of(obs, fields["command"])], axis=1),
            goal, ranges, np.cos(offsets), np.sin(offsets),
            v_lo, v_hi, w_max, c.max_accel_mps2 * dt, c.max_angular_accel_radps2 * dt, c.v_samples, c.omega_samples,
            c.predict_time_s, c.sim_dt_s, vehicle.radius_m + c.safety_margin_m, c.heading_weight,
            c.clearance_weight, c.velocity_weight, c.clearance_cap_m, out,
        )  # fmt: skip
        return out

    def _spread(self, angles: NDArray[np.float64], sector: float) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Directions of the obstacle points and which lidar value each one takes its range from."""
        key = (angles.tobytes(), sector)
        if self._points is None or self._points[0] != key:
            k = max(1, math.ceil(sector / _ARC_STEP_RAD)) if sector > 0 else 1
            within = (np.arange(k) + 0.5) / k - 0.5 if k > 1 else np.zeros(1)
            offsets = (angles[:, None] + sector * within[None, :]).ravel()
            source = np.repeat(np.arange(len(angles)), k)
            self._points = (key, offsets, source)
        return self._points[1], self._points[2]


@batch_kernel("state", min_parallel=16)
def dwa_decide(
    state: NDArray[np.float64],
    goal: NDArray[np.float64],
    ranges: NDArray[np.float64],
    cos_point: NDArray[np.float64],
    sin_point: NDArray[np.float64],
    v_min: float,
    v_max: float,
    w_max: float,
    dv: float,
    dw: float,
    v_samples: int,
    w_samples: int,
    predict_time: float,
    sim_dt: float,
    keep_out: float,
    heading_weight: float,
    clearance_weight: float,
    velocity_weight: float,
    clearance_cap: float,
    out: NDArray[np.float32],
) -> None:
    """Best (v, omega) of every robot; ``state`` rows are x, y, theta, v, omega; ranges < 0 are no hit."""
    steps = max(1, round(predict_time / sim_dt))
    for k in nb.prange(state.shape[0]):
        x, y, th, v0, w0 = state[k, 0], state[k, 1], state[k, 2], state[k, 3], state[k, 4]
        c, s = math.cos(th), math.sin(th)
        gx = c * (goal[k, 0] - x) + s * (goal[k, 1] - y)  # goal in the robot frame
        gy = -s * (goal[k, 0] - x) + c * (goal[k, 1] - y)
        m = ranges.shape[1]
        px = np.empty(m)
        py = np.empty(m)
        count = 0
        for j in range(m):
            if ranges[k, j] >= 0.0:
                px[count] = ranges[k, j] * cos_point[j]
                py[count] = ranges[k, j] * sin_point[j]
                count += 1
        v_lo, v_hi = max(v_min, v0 - dv), min(v_max, v0 + dv)
        w_lo, w_hi = max(-w_max, w0 - dw), min(w_max, w0 + dw)
        best, best_v, best_w = -1.0, 0.0, 0.0
        for iv in range(v_samples):
            v = v_lo if v_samples == 1 else v_lo + (v_hi - v_lo) * iv / (v_samples - 1)
            for iw in range(w_samples):
                w = 0.5 * (w_lo + w_hi) if w_samples == 1 else w_lo + (w_hi - w_lo) * iw / (w_samples - 1)
                tx, ty, tth = 0.0, 0.0, 0.0
                clearance = clearance_cap + keep_out
                for _ in range(steps):
                    tth += w * sim_dt
                    tx += v * math.cos(tth) * sim_dt
                    ty += v * math.sin(tth) * sim_dt
                    for j in range(count):
                        d = math.hypot(px[j] - tx, py[j] - ty)
                        if d < clearance:
                            clearance = d
                    if clearance < keep_out:
                        break
                if clearance < keep_out:
                    continue  # inadmissible: it would hit a return
                err = math.atan2(gy - ty, gx - tx) - tth
                err = wrap_angle_scalar(err)
                score = heading_weight * (1.0 - abs(err) / math.pi)
                score += clearance_weight * min(clearance - keep_out, clearance_cap) / clearance_cap
                score += velocity_weight * (v / v_max)
                if score > best:
                    best, best_v, best_w = score, v, w
        if best < 0.0:  # nothing admissible: stop and turn towards the goal
            best_v = max(v_min, min(0.0, v_max))
            best_w = w_hi if math.atan2(gy, gx) >= 0.0 else w_lo
        out[k, 0] = best_v
        out[k, 1] = best_w
