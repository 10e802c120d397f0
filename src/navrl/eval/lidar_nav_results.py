"""Issue 7's table: SAC, PPO and DWA on ``lidar-nav-100`` in each of seed 002's four scenarios.

Run (regenerates ``results/lidar-nav-100/``)::

    nice -n 5 .venv/bin/python -m navrl.eval.lidar_nav_results --out results/lidar-nav-100 \\
        [--agent SCENARIO=AGENT ...]

``AGENT`` is an agent file or a shipped agent's name; an agent runs in the scenario it is given
for (its sensing must match the scenario's). DWA runs in every scenario. Per scenario and method:
success, collision, out-of-bounds and timeout rates [%] (a timeout includes seed 003's "stuck"),
mean path length and time to goal over the successful cases, and planning time per decision
(wall clock of ``act`` per robot). Output: ``table.md``, ``table.csv``, ``results.json`` (with
the command) and ``episodes.jsonl`` (one record per case).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from navrl.core.io import atomic_write_json, atomic_write_text
from navrl.envs.lidar_nav import SCENARIOS
from navrl.eval.evaluate import Evaluation, evaluate
from navrl.eval.report import csv_text, markdown
from navrl.eval.test_sets import load_test_set

COLUMNS = {
    "scenario": "scenario",
    "method": "method",
    "success_pct": "success (%)",
    "collision_pct": "collision (%)",
    "out_of_bounds_pct": "out of bounds (%)",
    "timeout_pct": "timeout (%)",
    "path_length_m": "path length (m)",
    "time_to_goal_s": "time to goal (s)",
    "decision_time_ms": "planning time per decision (ms)",
}


def table_row(scenario: str, ev: Evaluation) -> dict[str, Any]:
    """One row of the table from one evaluation."""
    records = ev.records
    outcomes = [r.outcome for r in records]
    successes = [r for r in records if r.success]

    def pct(*names: str) -> float:
        return 100.0 * sum(outcomes.count(n) for n in names) / len(records)

    return {
        "scenario": scenario,
        "method": ev.method,
        "success_pct": pct("success"),
        "collision_pct": pct("collision"),
        "out_of_bounds_pct": pct("out_of_bounds"),
        "timeout_pct": pct("timeout", "stuck"),
        "path_length_m": float(np.mean([r.travelled_distance_m for r in successes])) if successes else float("nan"),
        "time_to_goal_s": float(np.mean([r.time_s for r in successes])) if successes else float("nan"),
        "decision_time_ms": 1e3 * float(np.mean([r.decision_time_s for r in records])),
        "cases": len(records),
    }


def run(agents: dict[str, list[str]], test_set_name: str = "lidar-nav-100") -> tuple[list[dict[str, Any]], list[Any]]:
    """Evaluate DWA in every scenario and each given agent in its scenario; (rows, evaluations)."""
    from navrl.agents.agent_file import AgentPolicy
    from navrl.planners.dwa import DWA

    test_set = load_test_set(test_set_name)
    rows, evaluations = [], []
    for scenario, fields in SCENARIOS.items():
        policies: list[Any] = [AgentPolicy(a) for a in agents.get(scenario, [])]
        for policy in policies:
            if policy.sensing != fields["sensing"]:
                raise ValueError(
                    f"agent {policy.path} senses {policy.sensing!r}; scenario {scenario} needs {fields['sensing']!r}"
                )
        for policy in [*policies, DWA()]:
            ev = evaluate(policy, test_set, sensing=fields["sensing"], overrides={"scenario": scenario})
            rows.append(table_row(scenario, ev))
            if hasattr(policy, "meta"):  # a trained agent: its algorithm, and which file
                rows[-1]["method"] = policy.meta["algo"].upper()
                rows[-1]["agent"] = policy.path.stem
            else:
                rows[-1]["method"] = "DWA"
                rows[-1]["agent"] = ""
            evaluations.append((scenario, ev))
            r = rows[-1]
            print(
                f"{scenario:17s} {ev.method:24s} success {r['success_pct']:5.1f} %"
                f"  collision {r['collision_pct']:5.1f} %  out {r['out_of_bounds_pct']:4.1f} %"
                f"  timeout {r['timeout_pct']:5.1f} %",
                flush=True,
            )
    return rows, evaluations


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("results/lidar-nav-100"))
    parser.add_argument("--agent", action="append", default=[], metavar="SCENARIO=AGENT")
    args = parser.parse_args(argv)
    agents: dict[str, list[str]] = {}
    for item in args.agent:
        scenario, sep, agent = item.partition("=")
        if not sep or scenario not in SCENARIOS:
            parser.error(f"--agent must be SCENARIO=AGENT with SCENARIO one of {', '.join(SCENARIOS)}; got {item!r}")
        agents.setdefault(scenario, []).append(agent)
    rows, evaluations = run(agents)
    command = "python -m navrl.eval.lidar_nav_results " + " ".join(sys.argv[1:] if argv is None else argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    headers = dict(COLUMNS)
    atomic_write_text(out / "table.md", f"Regenerate: `{command}`\n\n" + markdown(rows, headers) + "\n")
    atomic_write_text(out / "table.csv", csv_text(rows))
    lines = [json.dumps({"scenario": s, **r.as_dict()}) for s, ev in evaluations for r in ev.records]
    atomic_write_text(out / "episodes.jsonl", "\n".join(lines) + "\n")
    atomic_write_json(out / "results.json", {"command": command, "test_set": "lidar-nav-100", "rows": rows})
    print(markdown(rows, headers))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
