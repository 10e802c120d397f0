"""Controller validation (seed 001 sections 4.1 / 5.1) and robot-substeps per second of controller + dynamics.

Run: ``.venv/bin/python benchmarks/controller_validation.py [--seconds 2] [--num-envs 1024]``
(writes ``benchmarks/results/controller_validation.json`` and ``.png``; ``--out`` / ``--png`` elsewhere).

The manoeuvre is the seed's keyboard sequence, scripted: hover, forward, backward, right, left (3 s each at
full command, 1.5 m/s), then a full turn right and a full turn left (2 pi s each at 1 rad/s), with 3 s of
hover between segments. One Iris (PX4 parameters, 'wrench' mode, RK4 at 250 Hz, Pegasus gains) flies it
with the reference smoothing on (the default, tau = 0.4 s) and off (the seed's step references).

Metrics, per run: per-axis RMSE of position and velocity against the controller's references (the
velocity also against the raw command); steady-state altitude error (largest |mean(z - H)| over the last
second of each hover); altitude peak deviation (max |z - H| over the run); yaw error (max and RMSE of
wrap(psi - psi_d)) and yaw-rate error (omega_z against psi_d'); overshoot after each reference step:
the speed along the commanded direction above 1.5 m/s after a start and below 0 after a stop, in % of
the 1.5 m/s step (``lateral_overshoot_pct``, the max over the four translations), the position beyond the
stopping reference [m], the sideways sway [m], and the yaw-rate overshoot in % of the 1 rad/s step.

Speed: ``ControlledMultirotor.step`` at N robots, decimation 4, random actions, as robot-substeps per wall
second (median of windows), against a plain numpy version of the same controller and RK4 dynamics
(vectorised over robots, one substep per call) timed in the same run; ``numba_threads`` says how many
threads numba used. The numpy version also checks the kernel: both fly the same robots for 50 substeps.
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numba
import numpy as np

from navrl.core.geometry import wrap_angle
from navrl.core.io import atomic_write_json
from navrl.robots.geometric_controller import ControlledMultirotor, GeometricControllerConfig
from navrl.robots.multirotor import MultirotorConfig, so3_exp

SPEED, YAW_RATE, H = 1.5, 1.0, 1.8
GOALS = {
    "altitude_steady_state_error_m": ("<=", 0.01),
    "altitude_peak_deviation_m": ("<=", 0.05),
    "yaw_error_max_deg": ("<=", 2.0),
    "lateral_overshoot_pct": ("<=", 10.0),
    "robot_substeps_per_s": (">=", 2e6),
}


def manoeuvre(hold_s: float = 3.0) -> list[tuple[str, tuple[float, float, float], float]]:
    """(name, action (v_x, v_y, w_z), duration [s]) of the seed's sequence, hovers between moves."""
    moves = [("forward", (1.0, 0.0, 0.0), 3.0), ("backward", (-1.0, 0.0, 0.0), 3.0), ("right", (0.0, -1.0, 0.0), 3.0),
             ("left", (0.0, 1.0, 0.0), 3.0), ("turn right", (0.0, 0.0, -1.0), 2 * math.pi),
             ("turn left", (0.0, 0.0, 1.0), 2 * math.pi)]  # fmt: skip
    out = [("hover", (0.0, 0.0, 0.0), hold_s)]
    for m in moves:
        out += [m, ("hover", (0.0, 0.0, 0.0), hold_s)]
    return out


def fly_manoeuvre(tau: float) -> dict[str, np.ndarray]:
    """Traces of one robot flying :func:`manoeuvre`, every substep (decimation 1: the same flight as 4)."""
    q = ControlledMultirotor(1, config=GeometricControllerConfig(smoothing_time_s=tau, decimation=1))
    dt = q.step_duration_s
    rows: dict[str, list[Any]] = {
        k: [] for k in ("t", "seg", "p", "v", "yaw", "wz", "p_d", "v_d", "yaw_d", "r_d", "cmd")
    }
    t = 0.0
    for k, (_, action, duration) in enumerate(manoeuvre()):
        a = np.array([action])
        for _ in range(round(duration / dt)):
            cy, sy = math.cos(q.state.yaw[0]), math.sin(q.state.yaw[0])
            cmd = np.array([SPEED * (cy * a[0, 0] - sy * a[0, 1]), SPEED * (sy * a[0, 0] + cy * a[0, 1]), 0.0, a[0, 2]])
            q.step(a)
            t += dt
            r = q.ref
            for key, val in (("t", t), ("seg", k), ("p", q.state.p[0].copy()), ("v", q.state.v[0].copy()),
                             ("yaw", q.state.yaw[0]), ("wz", q.state.omega[0, 2]), ("p_d", r.p_d[0].copy()),
                             ("v_d", np.append(r.v_d[0], 0.0)), ("yaw_d", r.yaw_d[0]), ("r_d", r.yaw_rate_d[0]),
                             ("cmd", cmd)):  # fmt: skip
                rows[key].append(val)
    return {k: np.array(v) for k, v in rows.items()}


def metrics(tr: dict[str, np.ndarray]) -> dict[str, Any]:
    segs = manoeuvre()
    ep, ev = tr["p"] - tr["p_d"], tr["v"] - tr["v_d"]
    ez = tr["p"][:, 2] - H
    hover_tails = [
        abs(ez[(tr["seg"] == k) & (tr["t"] > tr["t"][tr["seg"] == k].max() - 1.0)].mean())
        for k, s in enumerate(segs)
        if s[0] == "hover"
    ]
    yaw_err = np.degrees(wrap_angle(tr["yaw"] - tr["yaw_d"]))
    out: dict[str, Any] = {
        "position_rmse_m": np.sqrt((ep**2).mean(0)).round(5).tolist(),
        "velocity_rmse_mps": np.sqrt((ev**2).mean(0)).round(5).tolist(),
        "velocity_rmse_vs_command_mps": np.sqrt(((tr["v"] - tr["cmd"][:, :3]) ** 2).mean(0)).round(5).tolist(),
        "altitude_steady_state_error_m": round(float(max(hover_tails)), 6),
        "altitude_peak_deviation_m": round(float(np.abs(ez).max()), 6),
        "yaw_error_max_deg": round(float(np.abs(yaw_err).max()), 4),
        "yaw_error_rmse_deg": round(float(np.sqrt((yaw_err**2).mean())), 4),
        "yaw_rate_error_rmse_radps": round(float(np.sqrt(((tr["wz"] - tr["r_d"]) ** 2).mean())), 5),
        "yaw_rate_error_vs_command_rmse_radps": round(float(np.sqrt(((tr["wz"] - tr["cmd"][:, 3]) ** 2).mean())), 5),
        "steps": {},
    }
    for k, (name, action, _) in enumerate(segs):
        after = tr["seg"] == k + 1
        if action[2] != 0.0:
            during = tr["seg"] == k
            peak = np.abs(tr["wz"][during]).max()
            out["steps"][name] = {
                "yaw_rate_overshoot_pct": round(100 * max(peak - YAW_RATE, 0.0) / YAW_RATE, 3),
                "yaw_error_after_stop_deg": round(float(np.abs(yaw_err[after]).max()), 4),
            }
            continue
        if name == "hover":
            continue
        d = np.array([action[0], action[1], 0.0])  # yaw is 0 through the translations: body = world axes
        side = np.array([-d[1], d[0], 0.0])
        during = tr["seg"] == k
        along = tr["v"] @ d
        start = max(along[during].max() - SPEED, 0.0)
        stop = max(-along[after].min(), 0.0)
        p_stop = tr["p_d"][after][-1]
        out["steps"][name] = {
            "start_overshoot_pct": round(100 * start / SPEED, 3),
            "stop_overshoot_pct": round(100 * stop / SPEED, 3),
            "position_beyond_stop_m": round(float(max(((tr["p"][after] - p_stop) @ d).max(), 0.0)), 5),
            "sway_m": round(float(np.abs((tr["p"][during | after] - tr["p_d"][during | after]) @ side).max()), 5),
        }
    out["lateral_overshoot_pct"] = max(
        max(s.get("start_overshoot_pct", 0.0), s.get("stop_overshoot_pct", 0.0)) for s in out["steps"].values()
    )
    return out


def numpy_step(st: dict[str, np.ndarray], a: np.ndarray, m: MultirotorConfig, c: GeometricControllerConfig) -> None:
    """One substep of references (smoothing on), eqs. 3.5-3.8 and RKMK4 for all robots, in numpy, in place."""
    dt, mass, g, tau = m.dt_s, m.mass_kg, m.gravity_mps2, c.smoothing_time_s
    J = m.inertia
    Ji = np.linalg.inv(J)
    p, v, R, w = st["p"], st["v"], st["R"], st["w"]
    yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    cs, sn = np.cos(yaw), np.sin(yaw)
    cmd = np.stack(
        [c.max_speed_mps * (cs * a[:, 0] - sn * a[:, 1]), c.max_speed_mps * (sn * a[:, 0] + cs * a[:, 1])], 1
    )
    cr = c.max_yaw_rate_radps * a[:, 2]
    z0 = np.zeros((len(p), 1))
    vd, ad = np.hstack([st["v_d"], z0]), np.hstack([(cmd - st["v_d"]) / tau, z0])
    jd = -ad / tau
    pd = np.hstack([st["p_d"][:, :2], np.full((len(p), 1), c.flight_height_m)])
    ep = p - pd
    F = -np.array(c.k_p) * ep - np.array(c.k_v) * (v - vd) - np.array(c.k_i) * st["e_i"] + mass * ad
    F[:, 2] += mass * g
    f = np.einsum("ni,ni->n", F, R[:, :, 2])
    zd = F / np.linalg.norm(F, axis=1, keepdims=True)
    xc = np.stack([np.cos(st["yaw_d"]), np.sin(st["yaw_d"]), np.zeros(len(p))], 1)
    yd = np.cross(zd, xc)
    yd /= np.linalg.norm(yd, axis=1, keepdims=True)
    xd = np.cross(yd, zd)
    Rd = np.stack([xd, yd, zd], axis=2)
    M = np.einsum("nki,nkj->nij", Rd, R)
    eR = 0.5 * np.stack([M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0], M[:, 1, 0] - M[:, 0, 1]], 1)
    h = (mass / f)[:, None] * (jd - np.einsum("ni,ni->n", zd, jd)[:, None] * zd)
    wd = np.stack([-np.einsum("ni,ni->n", h, yd), np.einsum("ni,ni->n", h, xd), st["r_d"] * zd[:, 2]], 1)
    mb = -np.array(c.k_r) * eR - np.array(c.k_w) * (w - wd)

    def deriv(vv, th, ww):
        zb = np.einsum("nij,nj->ni", R @ so3_exp(th), np.tile([0.0, 0.0, 1.0], (len(p), 1)))
        acc = (f / mass)[:, None] * zb - [0.0, 0.0, g]
        wdot = (mb - np.cross(ww, ww @ J.T)) @ Ji.T
        c1 = np.cross(th, ww)
        return vv, acc, ww + 0.5 * c1 + np.cross(th, c1) / 12.0, wdot

    th0 = np.zeros_like(p)
    k1 = deriv(v, th0, w)
    k2 = deriv(v + 0.5 * dt * k1[1], 0.5 * dt * k1[2], w + 0.5 * dt * k1[3])
    k3 = deriv(v + 0.5 * dt * k2[1], 0.5 * dt * k2[2], w + 0.5 * dt * k2[3])
    k4 = deriv(v + dt * k3[1], dt * k3[2], w + dt * k3[3])
    inc = [dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4) for a1, a2, a3, a4 in zip(k1, k2, k3, k4, strict=True)]
    st["p"], st["v"], st["w"] = p + inc[0], v + inc[1], w + inc[3]
    st["R"] = R @ so3_exp(inc[2])
    band = np.abs(ep) < c.integral_band_m
    st["e_i"] = np.clip(st["e_i"] + np.where(band, dt * ep, 0.0), -c.integral_limit_ms, c.integral_limit_ms)
    decay, grow = math.exp(-dt / tau), tau * (1.0 - math.exp(-dt / tau))
    st["p_d"][:, :2] += cmd * dt + (st["v_d"] - cmd) * grow
    st["yaw_d"] = wrap_angle(st["yaw_d"] + cr * dt + (st["r_d"] - cr) * grow)
    st["v_d"], st["r_d"] = cmd + (st["v_d"] - cmd) * decay, cr + (st["r_d"] - cr) * decay


def timed(fn: Any, seconds: float, work: float) -> float:
    """Median rate (work per wall second) over windows of ``seconds / 3``."""
    rates = []
    for _ in range(3):
        n, t0 = 0, time.perf_counter()
        while (el := time.perf_counter() - t0) < seconds / 3 or n == 0:
            fn()
            n += 1
        rates.append(n * work / el)
    return float(np.median(rates))


def speed(n: int, seconds: float) -> dict[str, Any]:
    rng = np.random.default_rng(0)
    m, c = MultirotorConfig(), GeometricControllerConfig(decimation=4)
    q = ControlledMultirotor(n, m, c)
    q.reset(np.arange(n), np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-3, 3, n)]))
    actions = rng.uniform(-1, 1, (64, n, 3))
    k = iter(range(10**12))
    numba_rate = timed(lambda: q.step(actions[next(k) % 64]), seconds, n * c.decimation)
    st = {"p": q.state.p.copy(), "v": q.state.v.copy(), "R": q.state.R.copy(), "w": q.state.omega.copy(),
          "p_d": q.ref.p_d.copy(), "v_d": q.ref.v_d.copy(), "yaw_d": q.ref.yaw_d.copy(), "r_d": q.ref.yaw_rate_d.copy(),
          "e_i": q.ref.e_i.copy()}  # fmt: skip
    numpy_rate = timed(lambda: numpy_step(st, actions[next(k) % 64], m, c), seconds, n)
    # agreement: both fly the same robots from the same state for 50 substeps
    q1 = ControlledMultirotor(n, m, GeometricControllerConfig(decimation=50))
    q1.reset(
        np.arange(n), np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-3, 3, n)]), rng.uniform(1.3, 2.3, n)
    )
    st = {"p": q1.state.p.copy(), "v": q1.state.v.copy(), "R": q1.state.R.copy(), "w": q1.state.omega.copy(),
          "p_d": q1.ref.p_d.copy(), "v_d": q1.ref.v_d.copy(), "yaw_d": q1.ref.yaw_d.copy(),
          "r_d": q1.ref.yaw_rate_d.copy(), "e_i": q1.ref.e_i.copy()}  # fmt: skip
    q1.step(actions[0])
    for _ in range(50):
        numpy_step(st, actions[0], m, c)
    return {
        "num_robots": n, "decimation": c.decimation, "numba_threads": numba.get_num_threads(),
        "robot_substeps_per_s": round(numba_rate), "numpy_reference_robot_substeps_per_s": round(numpy_rate),
        "speedup_vs_numpy": round(numba_rate / numpy_rate, 1),
        "numpy_agreement_max_abs_position_m": float(np.abs(st["p"] - q1.state.p).max()),
    }  # fmt: skip


def plot(runs: dict[str, dict[str, np.ndarray]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, 3, figsize=(15, 9), sharex=True)
    on, off = runs["smoothing_on"], runs["smoothing_off"]
    t = on["t"]
    for j, name in enumerate("xyz"):
        ax[j, 0].plot(t, on["p_d"][:, j], "k--", lw=1, label="reference (smoothed)")
        ax[j, 0].plot(t, on["p"][:, j], "C0", label="state, smoothing on")
        ax[j, 0].plot(t, off["p"][:, j], "C3", alpha=0.6, lw=0.8, label="state, smoothing off")
        ax[j, 0].set_ylabel(f"p_{name} [m]")
        ax[j, 1].plot(t, on["cmd"][:, j], "0.6", lw=1, label="command")
        ax[j, 1].plot(t, on["v_d"][:, j], "k--", lw=1, label="reference (smoothed)")
        ax[j, 1].plot(t, on["v"][:, j], "C0", label="smoothing on")
        ax[j, 1].plot(t, off["v"][:, j], "C3", alpha=0.6, lw=0.8, label="smoothing off")
        ax[j, 1].set_ylabel(f"v_{name} [m/s]")
    ax[0, 2].plot(t, np.degrees(on["yaw_d"]), "k--", lw=1, label="psi_d")
    ax[0, 2].plot(t, np.degrees(on["yaw"]), "C0", label="psi, smoothing on")
    ax[0, 2].plot(t, np.degrees(off["yaw"]), "C3", alpha=0.6, lw=0.8, label="psi, smoothing off")
    ax[0, 2].set_ylabel("yaw [deg]")
    ax[1, 2].plot(t, on["r_d"], "k--", lw=1, label="psi_d'")
    ax[1, 2].plot(t, on["wz"], "C0", label="omega_z, on")
    ax[1, 2].plot(t, off["wz"], "C3", alpha=0.6, lw=0.8, label="omega_z, off")
    ax[1, 2].set_ylabel("yaw rate [rad/s]")
    ax[2, 2].plot(t, 100 * (on["p"][:, 2] - H), "C0", label="smoothing on")
    ax[2, 2].plot(t, 100 * (off["p"][:, 2] - H), "C3", alpha=0.6, lw=0.8, label="smoothing off")
    ax[2, 2].axhspan(-5, 5, color="0.9", zorder=0)
    ax[2, 2].set_ylabel("z - 1.8 m [cm] (goal band +-5)")
    for a in (ax[0, 0], ax[0, 1], ax[0, 2], ax[1, 2], ax[2, 2]):
        a.legend(fontsize=7, loc="best")
    for a in ax[2]:
        a.set_xlabel("t [s]")
    fig.suptitle("Geometric controller, seed 001 manoeuvre (cf. Figs. 5.1-5.2): Iris, 250 Hz, Pegasus gains")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="timing budget per speed measurement [s]")
    ap.add_argument("--num-envs", type=int, default=1024)
    here = Path(__file__).parent / "results"
    ap.add_argument("--out", type=Path, default=here / "controller_validation.json")
    ap.add_argument("--png", type=Path, default=here / "controller_validation.png")
    args = ap.parse_args(argv)
    tau_on = GeometricControllerConfig().smoothing_time_s
    runs = {"smoothing_on": fly_manoeuvre(tau_on), "smoothing_off": fly_manoeuvre(0.0)}
    result: dict[str, Any] = {
        "benchmark": "controller_validation", "python": sys.version.split()[0], "machine": platform.machine(),
        "manoeuvre": [(n, a, round(d, 3)) for n, a, d in manoeuvre()], "smoothing_time_s": tau_on,
        "smoothing_on": metrics(runs["smoothing_on"]), "smoothing_off": metrics(runs["smoothing_off"]),
        "speed": speed(args.num_envs, args.seconds),
    }  # fmt: skip
    values = {**result["smoothing_on"], **result["speed"]}
    result["goals"] = {}
    for key, (op, bound) in GOALS.items():
        met = values[key] <= bound if op == "<=" else values[key] >= bound
        result["goals"][key] = {"goal": f"{op} {bound:g}", "value": values[key], "met": bool(met)}
        print(f"{key:34s} {values[key]!s:>12} goal {op} {bound:g}: {'met' if met else 'NOT met'}")
    off = result["smoothing_off"]
    print(f"smoothing off: lateral overshoot {off['lateral_overshoot_pct']} %, altitude peak "
          f"{off['altitude_peak_deviation_m']} m, yaw error {off['yaw_error_max_deg']} deg")  # fmt: skip
    sp = result["speed"]
    agree = sp["numpy_agreement_max_abs_position_m"]
    print(f"numpy reference {sp['numpy_reference_robot_substeps_per_s']:,}/s, x{sp['speedup_vs_numpy']} "
          f"({sp['numba_threads']} numba threads); numba vs numpy {agree:.1e} m")  # fmt: skip
    atomic_write_json(args.out, result)
    plot(runs, args.png)
    return result


if __name__ == "__main__":
    main()
