"""Seed 000's Table I regenerated with navrl in it: baselines, PPO and Rainbow-LSTM on rough-terrain-1000.

Evaluates the shipped agents and the matching baselines (seed 000's pairing: zero range vs
Baseline-1 = potential field, immediate range vs Baseline-2 depth 1, local range vs Baseline-2
depth 5) on the fixed test set, and writes into ``--out`` (default ``results/table-i``) the full
report of ``navrl eval`` (episodes, both seeds' summaries, plots) plus ``table_i.md``: per row the
success rate with its 95 % Wilson interval, the planning time per decision, the seed's figure,
whether the agent beats its matching baseline and the paired sign test against it on the same
cases (wins, losses, p), and the training record stored in the agent file (steps, wall time).
Success and outcomes are seeded: rerunning gives the same table (planning times are wall clock).

The reporting set is ``rough-terrain-1000`` (100 unseen worlds x 10 cases, drawn as seed 000's
``rough-terrain-100`` is drawn): each row says which set its model was selected on, and no row
is reported on the set it was selected on. Each agent row also says whether it meets issue 15's
bar: at least 3 points above its matching baseline with a sign-test p below 0.05.

    .venv/bin/python benchmarks/table_i.py [--out results/table-i] [--test-set rough-terrain-1000]
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from navrl.agents.agent_file import read_meta, resolve_agent
from navrl.core.io import atomic_write_json, atomic_write_text
from navrl.eval.evaluate import evaluate
from navrl.eval.report import p_value, seed000_table, write_report
from navrl.eval.test_sets import load_test_set
from navrl.policies import make_policy

COMMAND = "python benchmarks/table_i.py"
TEST_SET = "rough-terrain-1000"
MARGIN_PCT = 3.0
"""Issue 15's bar for a learned row: this many points above its matching baseline, and p < ``ALPHA``."""
ALPHA = 0.05
"""The reporting set by default (``--test-set`` names another, e.g. a larger unseen one)."""
GROUPS: tuple[tuple[str, str | None, int, tuple[tuple[str, str, int | None], ...]], ...] = (
    # (sensing, baseline, seed's baseline %, ((agent, label, seed's DRL %), ...))
    (
        "zero",
        "potential-field",
        26,
        (
            ("rainbow-lstm-zero", "Rainbow-LSTM + attention", 48),
            ("rainbow-lstm-zero-no-attention", "Rainbow-LSTM", None),
            ("ppo-zero", "PPO", None),
        ),
    ),
    (
        "immediate",
        "ego-graph:1",
        61,
        (
            ("rainbow-lstm-immediate", "Rainbow-LSTM + attention", 69),
            ("rainbow-lstm-immediate-no-attention", "Rainbow-LSTM", None),
            ("ppo-immediate", "PPO", None),
        ),
    ),
    (
        "local-centered",
        "ego-graph:5",
        69,
        (
            ("rainbow-lstm-local-centered", "Rainbow-LSTM + attention", 77),
            ("rainbow-lstm-local-centered-no-attention", "Rainbow-LSTM", None),
            ("ppo-local-centered", "PPO", None),
        ),
    ),
    (
        "local-ahead",
        None,  # the same ego-graph depth 5 row serves both local-range inputs
        69,
        (
            ("rainbow-lstm-local-ahead", "Rainbow-LSTM + attention", 82),
            ("rainbow-lstm-local-ahead-no-attention", "Rainbow-LSTM", None),
            ("ppo-local-ahead", "PPO", None),
        ),
    ),
)


def _training(agent: str) -> dict[str, Any]:
    meta = read_meta(resolve_agent(agent))
    record = meta.get("training", {})
    # agent files before `selected_on` was recorded were kept as the best evaluation on rough-terrain-100
    selected = meta.get("selected_on", "rough-terrain-100")
    steps = record.get("steps", meta.get("timesteps"))
    score = meta.get("selection_success")
    return {
        "steps": steps,
        "wall_s": record.get("wall_s"),
        "selected_on": selected,
        "selection_pct": None if score is None else 100.0 * score,
    }


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).parents[1] / "results" / "table-i")
    parser.add_argument("--test-set", default=TEST_SET, help=f"the reporting set (default {TEST_SET})")
    args = parser.parse_args(argv)
    test_set = load_test_set(args.test_set)
    command = COMMAND + ("" if args.test_set == TEST_SET else f" --test-set {args.test_set}")
    evaluations, rows = [], []
    for _sensing, baseline, seed_baseline, agents in GROUPS:
        if baseline is not None:
            policy, own = make_policy(baseline)
            evaluations.append(evaluate(policy, test_set, sensing=own))
            rows.append({"spec": baseline, "kind": "baseline", "seed_pct": seed_baseline})
        for agent, name, seed_pct in agents:
            policy, own = make_policy(f"agent:{agent}")
            assert own == _sensing, (agent, own, _sensing)
            evaluations.append(evaluate(policy, test_set, sensing=own))
            training = _training(agent)
            if training["selected_on"] == test_set.name:
                raise ValueError(f"agent:{agent} was selected on {test_set.name}: it cannot be reported on it")
            rows.append({"spec": f"agent:{agent}", "kind": name, "seed_pct": seed_pct, **training})
    # every row's outcomes, intervals and, for an agent, the paired test against its matching baseline
    # (seed 000's pairing; local-ahead reuses local-centred's ego-graph depth 5 row)
    table = seed000_table(evaluations, test_set.env_id)
    success = {row["approach"].split(" (")[0]: row["success_pct"] for row in table}
    for i, summary in enumerate(table):
        paired = summary["paired"][0] if summary["paired"] else None
        beats = margin = ""
        if paired is not None:
            gap = summary["success_pct"] - success[paired["baseline"]]
            beats = "yes" if gap > 0 else "no"
            margin = "yes" if gap >= MARGIN_PCT and paired["p"] < ALPHA else "no"
        rows[i] = {**summary, **rows[i], "beats": beats, "meets_margin": margin}
    write_report(args.out, evaluations, test_set=test_set, command=command)
    atomic_write_text(args.out / "table_i.md", _markdown(rows, test_set, command))
    atomic_write_json(args.out / "table_i.json", {"command": command, "test_set": test_set.name, "rows": rows})
    print(_markdown(rows, test_set, command))
    return args.out


def _markdown(rows: list[dict[str, Any]], test_set: Any, command: str) -> str:
    lines = [
        f"Seed 000's Table I on navrl's `{test_set.name}` ({len(test_set.cases)} fixed cases). Regenerate with:",
        "",
        f"    {command}",
        "",
        "Success is seeded (the same on every run); planning time is the wall clock of one batched",
        "`act()` over the unfinished cases divided by their number (seed 000: per decision, one robot).",
        "Success [95 %]: the Wilson interval. Seed % is the paper's figure for the same row. Beats baseline:",
        "success above the row's matching baseline (seed 000's pairing: zero range vs potential field,",
        "immediate vs ego-graph depth 1, local vs ego-graph depth 5); wins / losses: the cases only the",
        "agent / only the baseline solved, p: the two-sided exact sign test on them. +3, p<.05: at least",
        f"{MARGIN_PCT:g} points above the matching baseline with p < {ALPHA:g} (issue 15's bar). Selected on: the",
        "set whose periodic evaluations chose the kept model (never the reporting set); Val: the kept model's",
        "score there. Steps: env steps of the kept model; wall: the whole training run on this 2-core CPU",
        "(evaluations included; a resumed run's parts summed).",
        "",
        "| Approach | Sensing | Success (%) | Success [95 %] | Seed (%) | Beats baseline | +3, p<.05 "
        "| Wins / losses | p (sign test) | Selected on | Val (%) | Avg planning time (s) | Steps | Wall (min) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        seed = "" if r["seed_pct"] is None else f"{r['seed_pct']}"
        steps = f"{r['steps'] / 1e6:.2f} M" if r.get("steps") else ""
        wall = f"{r['wall_s'] / 60:.1f}" if r.get("wall_s") else ""
        name = r["approach"].split(" (")[0]
        approach = name if r["kind"] == "baseline" else f"{r['kind']} (`{name}`)"
        sensing = r["approach"].split(" (")[1].rstrip(")")
        low, high = r["success_ci95"]
        paired = r["paired"][0] if r["paired"] else None
        wins = f"{paired['wins']} / {paired['losses']}" if paired else ""
        p = "" if paired is None else p_value(paired["p"])
        digits = 0 if len(test_set.cases) <= 100 else 1
        val = "" if r.get("selection_pct") is None else f"{r['selection_pct']:.1f}"
        lines.append(
            f"| {approach} | {sensing} | {r['success_pct']:.{digits}f} | {low:.{digits}f}-{high:.{digits}f} | {seed} "
            f"| {r['beats']} | {r['meets_margin']} | {wins} | {p} | {r.get('selected_on', '')} | {val} "
            f"| {r['avg_planning_time_s']:.2e} | {steps} | {wall} |"
        )
    return "\n".join([*lines, "", _bar(rows)]) + "\n"


def _bar(rows: list[dict[str, Any]]) -> str:
    """One sentence: for which Rainbow-LSTM rows issue 15's bar holds, with each row's gap and p."""
    success = {r["approach"].split(" (")[0]: r["success_pct"] for r in rows}

    def gap(r: dict[str, Any]) -> str:
        paired = r["paired"][0]
        points = r["success_pct"] - success[paired["baseline"]]
        return f"`{r['approach'].split(' (')[0]}` {points:+.1f} vs {paired['baseline']} (p = {p_value(paired['p'])})"

    learned = [r for r in rows if r["kind"].startswith("Rainbow-LSTM")]
    held = [gap(r) for r in learned if r["meets_margin"] == "yes"]
    missed = [gap(r) for r in learned if r["meets_margin"] != "yes"]
    return (
        f"Issue 15's bar (+{MARGIN_PCT:g} points, p < {ALPHA:g}) holds for {len(held)} of {len(learned)} "
        f"Rainbow-LSTM rows: {'; '.join(held) or 'none'}. Not for: {'; '.join(missed) or 'none'}."
    )


if __name__ == "__main__":
    main()
