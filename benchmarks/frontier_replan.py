"""The frontier explorer's two re-planning rules on the IndoorExplore validation set (issue 16).

The DAgger preset's teacher (``agents/presets/indoor_explore.yaml``) re-plans every step, a choice
made here, on ``indoor-explore-val`` (never on the test sets): success, collisions, coverage and
steps per rule, written to ``--out`` as JSON. Seeded: rerunning gives the same figures.

    .venv/bin/python benchmarks/frontier_replan.py [--out benchmarks/results/frontier_replan.json]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from navrl.core.io import atomic_write_json
from navrl.eval.evaluate import evaluate
from navrl.eval.test_sets import load_test_set
from navrl.planners.frontier import REPLAN_RULES, FrontierExplorer


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/frontier_replan.json"))
    args = parser.parse_args()
    test_set = load_test_set("indoor-explore-val")
    rows = {}
    for rule in REPLAN_RULES:
        records = evaluate(FrontierExplorer({"replan": rule}), test_set, sensing="O1").records
        rows[rule] = {
            "success_pct": 100 * float(np.mean([r.success for r in records])),
            "collision_pct": 100 * float(np.mean([r.outcome == "collision" for r in records])),
            "coverage_pct": 100 * float(np.mean([r.metrics["coverage"] for r in records])),
            "mean_steps": float(np.mean([r.steps for r in records])),
        }
        print(rule, rows[rule])
    atomic_write_json(args.out, {"test_set": test_set.name, "cases": len(test_set.cases), "rules": rows})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
