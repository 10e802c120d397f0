"""Run-to-run spread of Table I's Rainbow-LSTM rows under issue 15's protocol: each training seed's
kept model (selected on its validation set) reported on the unseen reporting set.

Table I (``benchmarks/table_i.py``) evaluates one shipped agent per row, trained on seed 0. This
script takes finished ``navrl train`` run folders (their ``config.yaml``, ``progress.csv`` and
``best_model.zip``; ``runs/`` is not committed) or exported agents (``agent:NAME``: the training
record ``navrl export`` stores) and writes ``--out`` (default ``results/table-i/seeds``): per run the
best periodic evaluation on its selection set (the model kept), the step it came at, the wall time,
the commands that regenerate the run (:func:`navrl.agents.commands.run_commands`: an extended run is
two), and the kept model on ``--report-set`` (default ``rough-terrain-1000``) with its 95 % Wilson
interval and the paired sign test against seed 000's matching baseline, evaluated here on the same
cases; per sensing input and attention setting the mean and range over seeds and how many seeds
clear issue 15's bar (+3 points, p < 0.05). The evaluations are seeded; the training is not bit
for bit (``torch`` on a shared CPU), so runs reproduce in distribution, not digit for digit.

    .venv/bin/python benchmarks/table_i_seeds.py RUN|agent:NAME [...] [--out results/table-i/seeds]
        [--report-set rough-terrain-1000]
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from navrl.agents.agent_file import read_meta, resolve_agent, wall_seconds
from navrl.agents.commands import run_commands
from navrl.core.io import atomic_write_json, atomic_write_text
from navrl.eval.evaluate import evaluate
from navrl.eval.report import p_value
from navrl.eval.stats import paired_test, wilson_interval
from navrl.eval.tables import SEED000_BASELINES as BASELINES
from navrl.eval.test_sets import load_test_set
from navrl.policies import make_policy
from navrl.viz.curves import EVAL_SUCCESS, STEPS, read_progress

REPORT_SET = "rough-terrain-1000"
MARGIN_PCT, ALPHA = 3.0, 0.05
"""Issue 15's bar: this many points above the matching baseline, with a sign-test p below ``ALPHA``."""


def _attention(config: dict[str, Any]) -> bool:
    kwargs = config["hyperparams"].get("policy_kwargs", {}).get("features_extractor_kwargs", {})
    return bool(kwargs.get("attention", False))


def _record(
    name: str, record: dict[str, Any], best: float, best_step: int, steps: int | None, wall_s: float, model: str
) -> dict[str, Any]:
    config = record["config"]
    return {
        "run": name,
        "sensing": config["sensing"],
        "attention": _attention(config),
        "seed": int(config["seed"]),
        "selected_on": record.get("selected_on") or config.get("eval_test_set", ""),
        "best_success_pct": round(100 * best, 1),
        "best_at_steps": best_step,
        "steps": steps,
        "wall_min": round(wall_s / 60, 1),
        "commands": run_commands(record, f"runs/r3/{name}"),
        "model": model,
    }


def read_run(folder: Path) -> dict[str, Any]:
    """One run folder -> its config's identity, best periodic evaluation and pace."""
    config_file, progress_file = folder / "config.yaml", folder / "progress.csv"
    for path in (config_file, progress_file, folder / "final_model.zip", folder / "best_model.zip"):
        if not path.is_file():
            raise SystemExit(f"{folder} is not a finished navrl train run: {path.name} is missing")
    progress = read_progress(progress_file)
    steps, success = progress[STEPS], progress.get(EVAL_SUCCESS, np.array([np.nan]))
    if np.isnan(success).all():
        raise SystemExit(f"{folder}: progress.csv has no eval/success_rate (was eval_every set?)")
    first_best = int(np.nanargmax(success))  # the first best, as the run keeps it
    best, best_step = float(success[first_best]), int(steps[first_best])
    wall = wall_seconds([float(x) for x in progress["time/elapsed_s"] if not np.isnan(x)])
    record = yaml.safe_load(config_file.read_text())
    model = f"agent:{folder / 'best_model.zip'}"
    return _record(folder.name, record, best, best_step, int(np.nanmax(steps)), wall, model)


def read_agent(spec: str) -> dict[str, Any]:
    """``agent:NAME`` -> the same record from the training record an exported agent carries."""
    name = spec.removeprefix("agent:")
    meta = read_meta(resolve_agent(name))
    training = meta.get("training") or {}
    missing = [key for key in ("config", "best_eval_success", "steps", "wall_s") if training.get(key) is None]
    if missing:
        raise SystemExit(f"{spec}: its training record lacks {', '.join(missing)} (not exported from a run?)")
    record = {"config": training["config"], "parts": training.get("parts"), "selected_on": meta.get("selected_on")}
    best, steps, wall = training["best_eval_success"], training["steps"], training["wall_s"]
    return _record(name, record, best, steps, None, wall, spec)


def read(source: str) -> dict[str, Any]:
    return read_agent(source) if source.startswith("agent:") else read_run(Path(source))


def report(runs: list[dict[str, Any]], report_set: str) -> None:
    """Add to each run its kept model's success on ``report_set`` (interval, paired test against its
    matching baseline on the same cases, whether it clears the bar); each baseline is run once."""
    test_set = load_test_set(report_set)

    def outcomes(spec: str) -> dict[int, bool]:
        policy, sensing = make_policy(spec)
        return {r.case: r.success for r in evaluate(policy, test_set, sensing=sensing).records}

    baselines = {spec: outcomes(spec) for spec in sorted({BASELINES[r["sensing"]] for r in runs})}
    for run in runs:
        if run["selected_on"] == report_set:
            raise SystemExit(f"{run['run']} was selected on {report_set}: it cannot be reported on it")
        mine, theirs = outcomes(run["model"]), baselines[BASELINES[run["sensing"]]]
        pct, base = 100 * float(np.mean(list(mine.values()))), 100 * float(np.mean(list(theirs.values())))
        test = paired_test(mine, theirs)
        run.update(
            report_set=report_set,
            report_pct=round(pct, 1),
            report_ci95=[round(x, 1) for x in wilson_interval(sum(mine.values()), len(mine))],
            baseline=BASELINES[run["sensing"]],
            baseline_pct=round(base, 1),
            gap=round(pct - base, 1),
            wins=test["wins"],
            losses=test["losses"],
            p=test["p"],
            meets_bar=bool(pct - base >= MARGIN_PCT and test["p"] < ALPHA),
        )


def summarise(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    groups: dict[tuple[str, bool], list[dict[str, Any]]] = {}
    for run in runs:
        groups.setdefault((run["sensing"], run["attention"]), []).append(run)
    out = []
    for (sensing, attention), members in sorted(groups.items(), key=lambda g: (g[0][0], not g[0][1])):
        members = sorted(members, key=lambda m: m["seed"])
        reported = [m["report_pct"] for m in members if "report_pct" in m]
        out.append(
            {
                "sensing": sensing,
                "attention": attention,
                "seeds": [m["seed"] for m in members],
                "selection_pct": [m["best_success_pct"] for m in members],
                "report_pct": reported,
                "mean": round(statistics.fmean(reported), 1) if reported else None,
                "min": min(reported, default=None),
                "max": max(reported, default=None),
                "baseline": members[0].get("baseline", BASELINES[sensing]),
                "baseline_pct": members[0].get("baseline_pct"),
                "meets_bar": sum(bool(m.get("meets_bar")) for m in members),
            }
        )
    return out


def _num(x: float | None) -> str:
    return "—" if x is None else f"{x:g}"


def _millions(steps: int | None) -> str:
    return "—" if steps is None else f"{steps / 1e6:.1f} M"


def markdown(runs: list[dict[str, Any]], summary: list[dict[str, Any]], command: str) -> str:
    report_set = next((r["report_set"] for r in runs if "report_set" in r), "")
    lines = [
        "Run-to-run spread of the Rainbow-LSTM rows of Table I under issue 15's protocol: each training",
        "seed's kept model (the best periodic evaluation on its selection set, the model `navrl export`",
        f"ships) reported on `{report_set or '(not evaluated)'}`, whose worlds no training or selection saw,",
        "against seed 000's matching baseline on the same cases. Regenerate with:",
        "",
        f"    {command}",
        "",
        "after training each run folder with the commands in its row (in order: an extended run is a run",
        "and its `--resume`); `agent:NAME` rows are shipped agents, read from the training record `navrl",
        "export` stored (steps reached: not recorded). Bar: +3 points over the baseline with sign-test",
        "p < 0.05 (issue 15).",
        "",
        "| Sensing | Attention | Seeds | Selection (%) per seed | Reported (%) per seed | Mean | Range "
        "| Matching baseline (%) | Seeds clearing the bar |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summary:
        lines.append(
            f"| {s['sensing']} | {'yes' if s['attention'] else 'no'} | {', '.join(map(str, s['seeds']))} "
            f"| {' / '.join(f'{x:g}' for x in s['selection_pct'])} | {' / '.join(f'{x:g}' for x in s['report_pct'])} "
            f"| {_num(s['mean'])} | {_num(s['min'])}–{_num(s['max'])} | {s['baseline']} {_num(s['baseline_pct'])} "
            f"| {s['meets_bar']} of {len(s['seeds'])} |"
        )
    lines += [
        "",
        "| Run | Selected on | Best (%) | At step | Steps | Wall (min) | Reported (%) [95 %] "
        "| vs baseline (wins / losses, p) | Commands |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        reported = paired = "—"
        if "report_pct" in r:
            low, high = r["report_ci95"]
            reported = f"{r['report_pct']:g} [{low:g}, {high:g}]"
            paired = f"{r['gap']:+.1f}: {r['wins']} / {r['losses']}, p = {p_value(r['p'])}"
        commands = "<br>".join(f"`{c}`" for c in r["commands"])
        lines.append(
            f"| {r['run']} | {r['selected_on']} | {r['best_success_pct']:g} | {r['best_at_steps'] / 1e6:.1f} M "
            f"| {_millions(r['steps'])} | {r['wall_min']} | {reported} | {paired} | {commands} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", help="run folders of navrl train, or agent:NAME for an exported agent")
    parser.add_argument("--out", type=Path, default=Path("results/table-i/seeds"))
    parser.add_argument("--report-set", default=REPORT_SET, help=f"the unseen reporting set (default {REPORT_SET})")
    args = parser.parse_args(argv)
    runs = sorted((read(source) for source in args.runs), key=lambda r: (r["sensing"], not r["attention"], r["seed"]))
    report(runs, args.report_set)
    summary = summarise(runs)
    command = "python benchmarks/table_i_seeds.py " + " ".join(args.runs)
    if args.report_set != REPORT_SET:
        command += f" --report-set {args.report_set}"
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(args.out / "seeds.json", {"command": command, "summary": summary, "runs": runs})
    atomic_write_text(args.out / "seeds.md", markdown(runs, summary, command))
    print(markdown(runs, summary, command))


if __name__ == "__main__":
    main()
