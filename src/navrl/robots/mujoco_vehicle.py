"""The grid-yaw vehicle in MuJoCo (``dynamics="mujoco"``): the reference dynamics of seed 000's validation.

Seed 000 validated its agents in Gazebo with a Clearpath Jackal; navrl uses MuJoCo (``pip install
'navrl[physics]'``, ``mujoco==4.0.0``), the engine a robotics user would pick, imported only when this
mode is used. The model (:func:`vehicle_xml`):

- the terrain as an ``hfield``: a 200 m map in 0.1 m cells is 4 M points, too many to copy per
  row, so each row's model holds the ``hfield_crop_m`` square (12 m: 121 x 121 points) of its
  world around the vehicle, in a local frame centred on the crop; when the vehicle is more than a
  quarter of the crop from the centre the crop moves (whole cells) and the vehicle's coordinates
  shift with it, velocities untouched. Heights are stored relative to the crop's lowest point
  over ``hfield_height_span_m`` (MuJoCo triangulates each cell; navrl's kinematic model reads the
  bilinear surface);
- a free-floating chassis box (0.5 x 0.4 x 0.12 m, 15/17 of ``mass_kg``), a belly sphere so it
  can run aground (6.5 cm clearance), and four sphere wheels of ``wheel_radius_m`` on hinges at the
  footprint corners (0.5 x 0.4 m), each 1/17 of the mass with 0.2 kg m^2 of armature (the
  gearbox's reflected inertia; lighter wheels chatter on MuJoCo's soft contacts);
- a velocity servo per wheel (gain 100 N m s, torque limit 20 N m), set to the action's wheel
  surface speed / radius for the whole action period (:func:`~navrl.robots.physics.wheel_commands`);
- elliptic friction cones, ``impratio`` 10, implicit-fast integration, ``timestep_s`` (0.01 s);
  the episode's mu is the wheels' and belly's sliding friction (the ground's is 0; MuJoCo takes
  the larger).

Rows: one ``MjModel`` and ``MjData`` per row (each its own crop and friction). A step rolls every
row out over one action period with ``mujoco.rollout`` (``threads`` threads); rows never interact
and the thread count does not change any result. Pose (x, y, yaw), roll, pitch are read from the
chassis; ``z`` is the chassis origin minus the wheel radius (the ground under the wheels' centre).
A new episode drops the vehicle at its start, aligned with the terrain plane, and lets it settle
``settle_s`` with braked wheels. Should MuJoCo's simulation of a row diverge (it warns and resets
itself; seen once in 20,000 random steps), the row keeps its state from before the step and the
episode ends as ``off_map`` (``MujocoVehicle.diverged_steps`` counts them).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from navrl.core.composed import ComposedEnv
from navrl.robots.grid_yaw import GridYawRobot, GridYawVehicleConfig, attitude
from navrl.robots.physics import (
    CHASSIS_FRACTION,
    CHASSIS_SIZE_M,
    VehiclePhysicsConfig,
    euler_from_quat,
    quat_from_euler,
    wheel_commands,
)

WHEEL_ARMATURE = 0.2
"""[kg m^2] reflected gearbox inertia per wheel."""
WHEEL_GAIN = 100.0
"""[N m s / rad] velocity-servo gain."""
WHEEL_TORQUE = 20.0
"""[N m] torque limit per wheel."""
CLEARANCE_M = 0.065
"""Belly clearance over flat ground [m]."""


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as err:  # pragma: no cover - the dev extra installs it
        raise ImportError("dynamics='mujoco' needs MuJoCo: pip install 'navrl[physics]'") from err
    return mujoco


def crop_points(physics: VehiclePhysicsConfig, cell_m: float) -> int:
    """Grid points per side of the hfield crop (odd, so the crop has a centre point)."""
    n = round(physics.hfield_crop_m / cell_m) + 1
    return n if n % 2 else n + 1


def vehicle_xml(vehicle: GridYawVehicleConfig, physics: VehiclePhysicsConfig, points: int, cell_m: float) -> str:
    """The MJCF of one row: a ``points`` x ``points`` hfield of spacing ``cell_m`` and the vehicle."""
    half = 0.5 * (points - 1) * cell_m
    m = physics.mass_kg
    r = physics.wheel_radius_m
    lx, ly, lz = CHASSIS_SIZE_M
    wheel_mass = (1.0 - CHASSIS_FRACTION) * m / 4.0
    belly = 0.05
    belly_z = -(r - CLEARANCE_M) + belly  # belly sphere bottom CLEARANCE_M above the ground
    wheels = []
    for name, x, y in (("fl", 1, 1), ("fr", 1, -1), ("rl", -1, 1), ("rr", -1, -1)):
        wheels.append(
            f'<body name="{name}" pos="{x * 0.5 * vehicle.length_m} {y * 0.5 * vehicle.width_m} 0">'
            f'<joint name="{name}" type="hinge" axis="0 1 0" armature="{WHEEL_ARMATURE}"/>'
            f'<geom name="wheel_{name}" type="sphere" size="{r}" mass="{wheel_mass}"/></body>'
        )
    servos = "".join(
        f'<velocity joint="{n}" kv="{WHEEL_GAIN}" forcerange="{-WHEEL_TORQUE} {WHEEL_TORQUE}"/>'
        for n in ("fl", "fr", "rl", "rr")
    )
    return f"""<mujoco model="navrl-jackal">
  <option timestep="{physics.timestep_s}" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <asset><hfield name="ground" nrow="{points}" ncol="{points}"
    size="{half} {half} {physics.hfield_height_span_m} 0.5"/></asset>
  <default><geom condim="3" friction="1 0 0"/></default>
  <worldbody>
    <geom name="ground" type="hfield" hfield="ground" friction="0 0 0"/>
    <body name="chassis" pos="0 0 {r + 0.2}">
      <freejoint/>
      <geom name="chassis" type="box" size="{0.5 * lx} {0.5 * ly} {0.5 * lz}" pos="0 0 {belly_z + 0.5 * lz}"
        mass="{CHASSIS_FRACTION * m}" contype="0" conaffinity="0"/>
      <geom name="belly" type="sphere" size="{belly}" pos="0 0 {belly_z}" mass="0"/>
      {"".join(wheels)}
    </body>
  </worldbody>
  <actuator>{servos}</actuator>
</mujoco>"""


class MujocoVehicle:
    """A batch of MuJoCo vehicles on a stack of heightmaps, without an env (tests and benchmarks use it).

    ``hm`` is a :class:`~navrl.worlds.terrain.HeightmapStack` (heights (P, H, W), inv_cell, ox, oy).
    """

    def __init__(self, vehicle: GridYawVehicleConfig, physics: VehiclePhysicsConfig, num: int, cell_m: float) -> None:
        mj = _mujoco()
        self.vehicle = vehicle
        self.physics = physics
        self.cell_m = float(cell_m)
        self.points = crop_points(physics, cell_m)
        dyaw, advance = vehicle.action_table()
        self.commands = wheel_commands(physics, dyaw, advance, vehicle.step_duration_s)
        """(3, 2) left, right wheel surface speeds [m/s] of forward, right, left."""
        self.xml = vehicle_xml(vehicle, physics, self.points, cell_m)
        base = mj.MjModel.from_xml_string(self.xml)
        self.models = [mj.MjModel.from_xml_string(self.xml) for _ in range(num)] if num else []
        self.datas = [mj.MjData(m) for m in self.models]
        self._friction_geoms = [
            mj.mj_name2id(base, mj.mjtObj.mjOBJ_GEOM, f"wheel_{n}") for n in ("fl", "fr", "rl", "rr")
        ]
        self._friction_geoms.append(mj.mj_name2id(base, mj.mjtObj.mjOBJ_GEOM, "belly"))
        self.steps_per_action = max(1, round(vehicle.step_duration_s / physics.timestep_s))
        self.crop = np.zeros((num, 2), np.int64)
        """Grid index (ix0, iy0) of every row's crop corner in its world."""
        self.offset = np.zeros((num, 3))
        """World coordinates of every row's local origin (x, y, z) [m]."""
        self.mu = np.ones(num)
        self.diverged = np.zeros(num, bool)
        """Rows whose simulation diverged in the last :meth:`advance` (they kept their state from before it)."""
        self.diverged_steps = 0
        """How many row-steps diverged since construction."""
        self._scratch: list[Any] = []

    # -------------------------------------------------------------- state
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_scratch"] = []
        return state

    def _write_crop(self, row: int, hm: Any, world: int, x: float, y: float) -> None:
        heights, inv_cell, ox, oy = hm
        grid_h, grid_w = heights.shape[1:]
        n = self.points
        if n > min(grid_h, grid_w):
            raise ValueError(f"VehiclePhysicsConfig.hfield_crop_m ({self.physics.hfield_crop_m}) exceeds the map")
        half = (n - 1) // 2
        ix0 = min(max(round((x - ox) * inv_cell) - half, 0), grid_w - n)
        iy0 = min(max(round((y - oy) * inv_cell) - half, 0), grid_h - n)
        patch = heights[world, iy0 : iy0 + n, ix0 : ix0 + n].astype(np.float64)
        z0 = float(patch.min())
        span = self.physics.hfield_height_span_m
        self.models[row].hfield_data[:] = np.clip((patch - z0) / span, 0.0, 1.0).ravel()
        self.crop[row] = (ix0, iy0)
        self.offset[row] = (ox + (ix0 + half) * self.cell_m, oy + (iy0 + half) * self.cell_m, z0)

    def place(
        self,
        rows: NDArray[np.int64],
        hm: Any,
        world: NDArray[np.int64],
        pose: NDArray[np.float64],
        mu: NDArray[np.float64],
    ) -> None:
        """Drop the vehicles of ``rows`` at ``pose`` (len(rows), 3) on their worlds and let them settle."""
        mj = _mujoco()
        length, width = self.vehicle.footprint
        r = self.physics.wheel_radius_m
        for k, i in enumerate(rows):
            x, y, yaw = (float(v) for v in pose[k])
            self._write_crop(int(i), hm, int(world[k]), x, y)
            roll, pitch, z = (np.empty(1) for _ in range(3))
            attitude(*hm, world[k : k + 1], pose[k : k + 1, 0].copy(), pose[k : k + 1, 1].copy(),
                     pose[k : k + 1, 2].copy(), length, width, roll, pitch, z)  # fmt: skip
            model, data = self.models[i], self.datas[i]
            self.mu[i] = mu[k]
            model.geom_friction[self._friction_geoms, 0] = mu[k]
            mj.mj_resetData(model, data)
            off = self.offset[i]
            tilt = math.hypot(float(roll[0]), float(pitch[0]))
            data.qpos[:3] = (x - off[0], y - off[1], float(z[0]) - off[2] + r / max(math.cos(tilt), 0.2) + 0.01)
            data.qpos[3:7] = quat_from_euler(float(roll[0]), float(pitch[0]), yaw)
            data.ctrl[:] = 0.0
            for _ in range(round(self.physics.settle_s / self.physics.timestep_s)):
                mj.mj_step(model, data)

    def advance(self, hm: Any, world: NDArray[np.int64], wheel: NDArray[np.float64]) -> None:
        """One action period for every row with wheel surface speeds ``wheel`` (N, 2: left, right [m/s])."""
        mj = _mujoco()
        from mujoco import rollout

        n = len(self.models)
        ctrl = (wheel / self.physics.wheel_radius_m)[:, [0, 1, 0, 1]]  # fl, fr, rl, rr
        spec = mj.mjtState.mjSTATE_FULLPHYSICS
        size = mj.mj_stateSize(self.models[0], spec)
        state0 = np.empty((n, size))
        for i, (m, d) in enumerate(zip(self.models, self.datas, strict=True)):
            mj.mj_getState(m, d, state0[i], spec)
        threads = min(self.physics.threads, n)
        if len(self._scratch) != threads:
            self._scratch = [mj.MjData(self.models[0]) for _ in range(threads)]
        states, _ = rollout.rollout(self.models, self._scratch, state0, ctrl[:, None, :],
                                    nstep=self.steps_per_action)  # fmt: skip
        # MuJoCo resets a diverging simulation (its time restarts): such a row keeps its state from before the step
        self.diverged = states[:, -1, 0] < state0[:, 0] + 0.5 * self.steps_per_action * self.physics.timestep_s
        self.diverged |= ~np.isfinite(states[:, -1]).all(axis=1)
        self.diverged_steps += int(self.diverged.sum())
        for i, (m, d) in enumerate(zip(self.models, self.datas, strict=True)):
            mj.mj_setState(m, d, state0[i] if self.diverged[i] else states[i, -1], spec)
            d.ctrl[:] = ctrl[i]
        self._recrop(hm, world)

    def _recrop(self, hm: Any, world: NDArray[np.int64]) -> None:
        limit = 0.25 * (self.points - 1) * self.cell_m
        for i, d in enumerate(self.datas):
            if max(abs(d.qpos[0]), abs(d.qpos[1])) <= limit:
                continue
            before = self.offset[i].copy()
            self._write_crop(i, hm, int(world[i]), d.qpos[0] + before[0], d.qpos[1] + before[1])
            d.qpos[:3] -= self.offset[i] - before

    def read(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(pose (N, 3) x, y, yaw; roll; pitch; z) of every row in world coordinates."""
        qpos = np.array([d.qpos[:7] for d in self.datas]).reshape(-1, 7)
        roll, pitch, yaw = euler_from_quat(qpos[:, 3:7])
        world = qpos[:, :3] + self.offset
        pose = np.stack([world[:, 0], world[:, 1], yaw], axis=1)
        return pose, roll, pitch, world[:, 2] - self.physics.wheel_radius_m

    def velocity(self) -> NDArray[np.float64]:
        """(N, 3) world vx, vy [m/s] and yaw rate [rad/s] of every chassis."""
        return np.array([[d.qvel[0], d.qvel[1], d.qvel[5]] for d in self.datas]).reshape(-1, 3)


class MujocoRobot(GridYawRobot):
    """The grid-yaw vehicle simulated by MuJoCo (module docstring); look-ahead and spawn checks stay kinematic.

    ``mu`` (N,) is every row's friction coefficient, drawn at :meth:`place` from the row's
    generator when ``physics.friction == "train"``.
    """

    def __init__(
        self, config: GridYawVehicleConfig, physics: VehiclePhysicsConfig, lookahead_tilt_deg: float | None = None
    ) -> None:
        super().__init__(config, lookahead_tilt_deg)
        _mujoco()  # fail at construction, not at the first reset, when MuJoCo is missing
        self.physics = physics
        self.sim: MujocoVehicle | None = None
        self.mu = np.zeros(0)

    def bind(self, env: ComposedEnv) -> None:
        super().bind(env)
        self.sim = MujocoVehicle(self.config, self.physics, env.num_envs, env.worlds.pool.cell_m)  # type: ignore[attr-defined]
        self.mu = self.sim.mu

    def place(self, env: ComposedEnv, rows: NDArray[np.int64]) -> None:
        assert self.sim is not None
        mu = np.array([self.physics.draw_mu(env.row_rng(int(i))) for i in rows])
        hm = env.worlds.pool.heightmaps  # type: ignore[attr-defined]
        self.sim.place(rows, hm, env.world[rows], env.state.pose[rows], mu)
        self._read(env, rows)
        if self.lookahead:
            self._predict(env, rows)

    def _read(self, env: ComposedEnv, rows: NDArray[np.int64] | slice) -> None:
        assert self.sim is not None
        pose, roll, pitch, z = self.sim.read()
        st = env.state
        st.pose[rows], st.roll[rows], st.pitch[rows], st.z[rows] = pose[rows], roll[rows], pitch[rows], z[rows]

    def step(self, env: ComposedEnv, actions: NDArray[np.int64]) -> NDArray[np.bool_]:
        assert self.sim is not None
        self.last_action[:] = actions
        st = env.state
        st.pose, st.roll, st.pitch, st.z = st.pose.copy(), st.roll.copy(), st.pitch.copy(), st.z.copy()
        self.sim.advance(env.worlds.pool.heightmaps, env.world, self.sim.commands[actions])  # type: ignore[attr-defined]
        self._read(env, slice(None))
        return self._after_step(env) & ~self.sim.diverged

    def planner_info(self, env: ComposedEnv) -> dict[str, object]:
        """The kinematic keys plus ``friction`` (N,) every row's mu (privileged)."""
        return {**super().planner_info(env), "friction": self.mu}
