"""Decision time per observation of shipped agents: onnxruntime on the exported model vs torch (SB3 ``predict``).

Run: ``.venv/bin/python benchmarks/onnx_decision_time.py [--agents ppo-zero ...] [--batches 1 256] [--repeats 200]``
(writes ``benchmarks/results/onnx_decision_time.json``; ``--out`` elsewhere).

Per agent and batch size: the agent's own env gives the observations (one reset of ``batch`` robots);
torch runs ``model.predict(obs, deterministic=True)`` (recurrent agents with their state), onnxruntime
``session.run`` on the model of ``navrl export --agent NAME --onnx`` with the same inputs. Both on one
thread (torch.set_num_threads(1), onnxruntime intra_op_num_threads=1), as navrl evaluates; the
median over ``repeats`` calls, divided by the batch, is the time per observation [us].
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import onnxruntime as ort
import torch

import navrl
from navrl.agents.agent_file import load_model, resolve_agent
from navrl.agents.onnx_export import export_onnx, onnx_meta, zero_state
from navrl.core.io import atomic_write_json

AGENTS = ("ppo-zero", "ppo-local-ahead", "lidar-nav-sac-lidar-15", "rainbow-lstm-zero", "rainbow-lstm-local-ahead")


def _median_us(call: Any, repeats: int, batch: int) -> float:
    call()  # warm up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(times) / batch


def measure(name: str, batch: int, repeats: int, folder: Path) -> dict[str, Any]:
    model, meta = load_model(resolve_agent(name))
    path = export_onnx(model, meta, folder / f"{name}.onnx")
    info = onnx_meta(path)
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
    env = navrl.make_vec(meta["env_id"], num_envs=batch, sensing=meta["sensing"], **meta.get("env", {}))
    obs, _ = env.reset(seed=0)
    feed = {f"obs.{k}": v for k, v in obs.items()} if isinstance(obs, dict) else {"obs": obs}
    starts = np.zeros(batch, np.float32)
    if info["state"]:
        feed |= zero_state(info, batch) | {"episode_start": starts}
        state = model.predict(obs, episode_start=starts, deterministic=True)[1]

        def torch_call() -> Any:
            return model.predict(obs, state=state, episode_start=starts, deterministic=True)
    else:

        def torch_call() -> Any:
            return model.predict(obs, deterministic=True)

    return {
        "agent": name,
        "algo": meta["algo"],
        "batch": batch,
        "torch_us_per_obs": round(_median_us(torch_call, repeats, batch), 2),
        "onnxruntime_us_per_obs": round(_median_us(lambda: session.run(None, feed), repeats, batch), 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", nargs="+", default=list(AGENTS))
    parser.add_argument("--batches", nargs="+", type=int, default=[1, 256])
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "onnx_decision_time.json")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for name in args.agents:
            for batch in args.batches:
                row = measure(name, batch, args.repeats, Path(folder))
                row["speed-up"] = round(row["torch_us_per_obs"] / row["onnxruntime_us_per_obs"], 2)
                print(row)
                rows.append(row)
    atomic_write_json(
        args.out,
        {
            "command": "python benchmarks/onnx_decision_time.py " + " ".join(sys.argv[1:]),
            "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform()},
            "versions": {"torch": torch.__version__, "onnxruntime": ort.__version__, "navrl": navrl.__version__},
            "rows": rows,
        },
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
