"""Issue 20: the slip model against MuJoCo on inclined planes, and the speed of the dynamic envs.

Run: ``.venv/bin/python benchmarks/vehicle_dynamics.py [--part grid speed] [--out FILE.json]``

``grid`` (:mod:`navrl.robots.dynamics_check`): over slopes x headings (0 = facing uphill) x mu x
the three actions, the per-action displacement error of the slip model relative to MuJoCo's
(goal: < 20 %) and both engines' yaw per action; and, per mu and heading, the slope where a braked
vehicle starts to slide in each engine (goal: within 3 deg of each other; Coulomb: atan(mu)).

``speed``: ``navrl/RoughTerrain-v0`` steps/s with random actions (sensing local-ahead) at N = 1,024
for ``dynamics="slip"`` against ``"kinematic"`` (goal: >= 50 %), and for ``"mujoco"`` at N = 1, 16,
64; the reference is MuJoCo's own ``mj_step`` rate on one model of the same vehicle (a settled
vehicle driving on an env row's hfield crop), measured in the same run: the env's MuJoCo steps per second
(env steps/s x steps per action) over that rate is the share of the time MuJoCo itself gets.
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import platform
import sys
import time
from typing import Any

import numpy as np

from navrl.core.io import atomic_write_json
from navrl.envs.rough_terrain import RoughTerrainEnv
from navrl.robots.dynamics_check import Engines, displacement_case, sliding_onset_deg
from navrl.robots.grid_yaw import ACTION_NAMES, GridYawVehicleConfig
from navrl.robots.physics import VehiclePhysicsConfig

SLOPES = (0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0)
HEADINGS = (0.0, 45.0, 90.0, 135.0, 180.0)
MUS = (0.2, 0.5, 1.0)


def grid(eng: Engines) -> dict[str, Any]:
    cases = [displacement_case(eng, s, h, mu, a) for s, h, mu, a in itertools.product(SLOPES, HEADINGS, MUS, range(3))]
    for c in cases:
        c["action"] = ACTION_NAMES[int(c["action"])]
    onsets = []
    for mu, h in itertools.product(MUS, (0.0, 90.0)):
        ref = math.degrees(math.atan(mu))
        kw = {"low": max(0.0, ref - 12.0), "high": min(60.0, ref + 12.0), "tol_deg": 0.25}
        slip, mj = (sliding_onset_deg(eng, e, h, mu, **kw) for e in ("slip", "mujoco"))
        onsets.append({"mu": mu, "heading_deg": h, "atan_mu_deg": ref, "slip_deg": slip, "mujoco_deg": mj})
    err = np.array([c["rel_error"] for c in cases])
    by_action = {a: float(np.mean([c["rel_error"] < 0.2 for c in cases if c["action"] == a])) for a in ACTION_NAMES}
    return {
        "cases": cases,
        "onsets": onsets,
        "summary": {
            "cases": len(cases),
            "within_20pct": float(np.mean(err < 0.2)),
            "within_20pct_by_action": by_action,
            "median_rel_error": float(np.median(err)),
            "onset_max_gap_deg": float(max(abs(o["slip_deg"] - o["mujoco_deg"]) for o in onsets)),
        },
    }


def env_rate(dynamics: str, n: int, seconds: float, **kw: Any) -> float:
    env = RoughTerrainEnv(num_envs=n, dynamics=dynamics, sensing="local-ahead", **kw)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(3):
        env.step(rng.integers(3, size=n))
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        env.step(rng.integers(3, size=n))
        steps += n
    return steps / (time.perf_counter() - t0)


def mj_step_rate(seconds: float) -> float:
    """mj_step calls per second on the model and state of an env row (a settled vehicle on a hills crop)."""
    import mujoco

    env = RoughTerrainEnv(num_envs=1, dynamics="mujoco", sensing="local-ahead")
    env.reset(seed=0)
    sim = env.robot.sim  # type: ignore[attr-defined]
    m, d = sim.models[0], sim.datas[0]
    d.ctrl[:] = 2.0  # 0.2 m/s: it stays on its crop
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(50):
            mujoco.mj_step(m, d)
        steps += 50
    return steps / (time.perf_counter() - t0)


def speed(eng: Engines, seconds: float) -> dict[str, Any]:
    kin = env_rate("kinematic", 1024, seconds)
    slip = env_rate("slip", 1024, seconds)
    per_action = eng.mujoco.steps_per_action
    ref = mj_step_rate(seconds)
    mj = {}
    for n in (1, 16, 64):
        rate = env_rate("mujoco", n, seconds, max_episode_steps=100_000)
        mj[str(n)] = {
            "env_steps_per_s": rate,
            "mj_steps_per_s": rate * per_action,
            "vs_mj_step": rate * per_action / ref,
        }
    return {
        "kinematic_1024_steps_per_s": kin,
        "slip_1024_steps_per_s": slip,
        "slip_vs_kinematic": slip / kin,
        "mj_step_per_s_single_model": ref,
        "mj_steps_per_action": per_action,
        "mujoco": mj,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--part", nargs="+", choices=("grid", "speed"), default=["grid", "speed"])
    parser.add_argument("--seconds", type=float, default=5.0, help="timed seconds per speed configuration")
    parser.add_argument("--out", default="benchmarks/results/vehicle_dynamics.json")
    args = parser.parse_args()
    eng = Engines(GridYawVehicleConfig(), VehiclePhysicsConfig())
    result: dict[str, Any] = {
        "command": "python " + " ".join(sys.argv),
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "load_average": os.getloadavg()},
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS"),
    }
    if "grid" in args.part:
        t0 = time.perf_counter()
        result["grid"] = grid(eng)
        result["grid"]["seconds"] = time.perf_counter() - t0
        print("grid:", result["grid"]["summary"])
    if "speed" in args.part:
        result["speed"] = speed(eng, args.seconds)
        print("speed:", {k: v for k, v in result["speed"].items() if k != "mujoco"})
        print("mujoco:", result["speed"]["mujoco"])
    result["machine"]["load_average_end"] = os.getloadavg()
    atomic_write_json(args.out, result)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
