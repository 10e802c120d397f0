"""Seed 000's Table I as committed in results/table-i: every row regenerates from the shipped agents."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from navrl.eval.evaluate import evaluate
from navrl.eval.report import seed000_table
from navrl.eval.test_sets import load_test_set
from navrl.policies import make_policy

TABLE = Path(__file__).parents[1] / "results" / "table-i" / "table_i.json"
ROWS = json.loads(TABLE.read_text())["rows"] if TABLE.exists() else []


def test_the_table_is_committed_with_its_command():
    assert TABLE.exists(), "run python benchmarks/table_i.py"
    assert json.loads(TABLE.read_text())["command"] == "python benchmarks/table_i.py"
    kinds = {row["kind"] for row in ROWS}
    assert {"baseline", "Rainbow-LSTM + attention", "Rainbow-LSTM", "PPO"} <= kinds


@pytest.mark.parametrize("row", ROWS, ids=[row["spec"] for row in ROWS])
def test_each_row_regenerates(row):
    policy, sensing = make_policy(row["spec"])
    fresh = seed000_table([evaluate(policy, load_test_set("rough-terrain-100"), sensing=sensing)])[0]
    assert fresh["approach"] == row["approach"]
    for key in ("success_pct", "tip_over_pct", "off_map_pct", "timeout_pct", "stuck_pct"):
        assert fresh[key] == row[key], (row["spec"], key)
