"""Run-to-run spread of Table I's Rainbow-LSTM rows: the best periodic evaluation of each training run, per seed.

Table I (``benchmarks/table_i.py``) evaluates one shipped agent per row, trained on seed 0. This
script reads finished ``navrl train`` run folders (their ``config.yaml`` and ``progress.csv``;
``runs/`` is not committed) or exported agents (``agent:NAME``: the training record that
``navrl export`` stores) and writes ``--out`` (default ``results/table-i/seeds``): per run the
best ``eval/success_rate`` on the test set (what ``navrl export`` ships), the step it came at,
the steps reached (run folders only) and the wall time, and per sensing input and attention
setting the mean and range over seeds. Each row names the ``navrl train`` command that regenerates its run; the
evaluations are seeded, the training is not bit-for-bit (``torch`` on a shared CPU), so the runs
reproduce in distribution, not digit for digit.

    .venv/bin/python benchmarks/table_i_seeds.py RUN|agent:NAME [...] [--out results/table-i/seeds]
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from navrl.agents.agent_file import read_meta, resolve_agent
from navrl.core.io import atomic_write_json, atomic_write_text
from navrl.viz.curves import EVAL_SUCCESS, STEPS, read_progress

ATTENTION_OFF = "hyperparams.policy_kwargs.features_extractor_kwargs.attention=false"
TABLE_I = Path(__file__).parents[1] / "results" / "table-i" / "table_i.json"


def matching_baselines(table: Path = TABLE_I) -> dict[str, tuple[str, float]]:
    """Sensing input -> (spec, success %) of its matching baseline in Table I (the baseline row above its agents)."""
    if not table.is_file():
        return {}
    baselines: dict[str, tuple[str, float]] = {}
    last: tuple[str, float] | None = None
    for row in json.loads(table.read_text())["rows"]:
        if row["kind"] == "baseline":
            last = (row["spec"], row["success_pct"])
        elif last is not None:
            baselines[row["approach"].rsplit("(", 1)[-1].rstrip(")")] = last
    return baselines


def _attention(config: dict[str, Any]) -> bool:
    kwargs = config["hyperparams"].get("policy_kwargs", {}).get("features_extractor_kwargs", {})
    return bool(kwargs.get("attention", False))


def _record(
    name: str, config: dict[str, Any], best: float, best_step: int, steps: int | None, wall_s: float
) -> dict[str, Any]:
    attention = _attention(config)
    command = (
        f"navrl train --algo {config['algo']} --sensing {config['sensing']} --seed {config['seed']} "
        f"--timesteps {config['timesteps']} --set max_minutes={config['max_minutes']:g} "
        f"--set eval_every={config['eval_every']}" + ("" if attention else f" --set {ATTENTION_OFF}")
    )
    return {
        "run": name,
        "sensing": config["sensing"],
        "attention": attention,
        "seed": int(config["seed"]),
        "best_success_pct": round(100 * best),
        "best_at_steps": best_step,
        "steps": steps,
        "wall_min": round(wall_s / 60, 1),
        "command": command,
    }


def read_run(folder: Path) -> dict[str, Any]:
    """One run folder -> its config's identity, best periodic evaluation and pace."""
    config_file, progress_file = folder / "config.yaml", folder / "progress.csv"
    for path in (config_file, progress_file, folder / "final_model.zip"):
        if not path.is_file():
            raise SystemExit(f"{folder} is not a finished navrl train run: {path.name} is missing")
    config = yaml.safe_load(config_file.read_text())["config"]
    progress = read_progress(progress_file)
    steps, success = progress[STEPS], progress.get(EVAL_SUCCESS, np.array([np.nan]))
    if np.isnan(success).all():
        raise SystemExit(f"{folder}: progress.csv has no eval/success_rate (was eval_every set?)")
    first_best = int(np.nanargmax(success))  # the first best, as the run keeps it
    best, best_step = float(success[first_best]), int(steps[first_best])
    wall = float(np.nanmax(progress["time/elapsed_s"]))
    return _record(folder.name, config, best, best_step, int(np.nanmax(steps)), wall)


def read_agent(spec: str) -> dict[str, Any]:
    """``agent:NAME`` -> the same record from the training record an exported agent carries."""
    name = spec.removeprefix("agent:")
    training = read_meta(resolve_agent(name)).get("training") or {}
    missing = [key for key in ("config", "best_eval_success", "steps", "wall_s") if training.get(key) is None]
    if missing:
        raise SystemExit(f"{spec}: its training record lacks {', '.join(missing)} (not exported from a run?)")
    return _record(name, training["config"], training["best_eval_success"], training["steps"], None, training["wall_s"])


def read(source: str) -> dict[str, Any]:
    return read_agent(source) if source.startswith("agent:") else read_run(Path(source))


def summarise(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    baselines = matching_baselines()
    groups: dict[tuple[str, bool], list[dict[str, Any]]] = {}
    for run in runs:
        groups.setdefault((run["sensing"], run["attention"]), []).append(run)
    out = []
    for (sensing, attention), members in sorted(groups.items(), key=lambda g: (g[0][0], not g[0][1])):
        best = [m["best_success_pct"] for m in sorted(members, key=lambda m: m["seed"])]
        out.append(
            {
                "sensing": sensing,
                "attention": attention,
                "seeds": sorted(m["seed"] for m in members),
                "best_success_pct": best,
                "mean": round(statistics.fmean(best), 1),
                "min": min(best),
                "max": max(best),
                "baseline": baselines.get(sensing, ("", None))[0],
                "baseline_success_pct": baselines.get(sensing, ("", None))[1],
            }
        )
    return out


def _baseline(group: dict[str, Any]) -> str:
    pct = group["baseline_success_pct"]
    return "—" if pct is None else f"{group['baseline']} {pct:g}"


def _millions(steps: int | None) -> str:
    return "—" if steps is None else f"{steps / 1e6:.1f} M"


def markdown(runs: list[dict[str, Any]], summary: list[dict[str, Any]], command: str) -> str:
    lines = [
        "Run-to-run spread of the Rainbow-LSTM rows of Table I: the best periodic evaluation on",
        "`rough-terrain-100` of each training run (the model `navrl export` ships). Regenerate with:",
        "",
        f"    {command}",
        "",
        "after training each run with the command in its row (`--out runs/r3/RUN`); `agent:NAME` rows are",
        "shipped agents, read from the training record `navrl export` stored (steps reached: not recorded).",
        "",
        "| Sensing | Attention | Seeds | Best success per seed (%) | Mean | Range | Matching baseline (%) |",
        "|---|---|---|---|---|---|---|",
    ]
    for s in summary:
        per_seed = " / ".join(str(b) for b in s["best_success_pct"])
        seeds = ", ".join(str(x) for x in s["seeds"])
        lines.append(
            f"| {s['sensing']} | {'yes' if s['attention'] else 'no'} | {seeds} | {per_seed} | {s['mean']:g} | "
            f"{s['min']}–{s['max']} | {_baseline(s)} |"
        )
    lines += ["", "| Run | Best (%) | At step | Steps | Wall (min) | Command |", "|---|---|---|---|---|---|"]
    for r in runs:
        lines.append(
            f"| {r['run']} | {r['best_success_pct']} | {r['best_at_steps'] / 1e6:.1f} M | {_millions(r['steps'])} | "
            f"{r['wall_min']} | `{r['command']}` |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", help="run folders of navrl train, or agent:NAME for an exported agent")
    parser.add_argument("--out", type=Path, default=Path("results/table-i/seeds"))
    args = parser.parse_args()
    runs = sorted((read(source) for source in args.runs), key=lambda r: (r["sensing"], not r["attention"], r["seed"]))
    summary = summarise(runs)
    command = "python benchmarks/table_i_seeds.py " + " ".join(args.runs)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(args.out / "seeds.json", {"command": command, "summary": summary, "runs": runs})
    atomic_write_text(args.out / "seeds.md", markdown(runs, summary, command))
    print(markdown(runs, summary, command))


if __name__ == "__main__":
    main()
