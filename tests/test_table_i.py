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
    # every agent row carries its paired test against seed 000's matching baseline; baselines none
    pairing = {"zero": "potential-field", "immediate": "ego-graph:1", "local-centered": "ego-graph:5",
               "local-ahead": "ego-graph:5"}  # fmt: skip
    for row in ROWS:
        sensing = row["approach"].split(" (")[1].rstrip(")")
        if row["kind"] == "baseline":
            assert row["paired"] == [] and row["beats"] == ""
        else:
            (test,) = row["paired"]
            assert test["baseline"] == pairing[sensing] and test["wins"] + test["losses"] + test["ties"] == row["cases"]
            baseline = next(r for r in ROWS if r["spec"] == test["baseline"])
            assert row["beats"] == ("yes" if row["success_pct"] > baseline["success_pct"] else "no")
        assert row["success_ci95"][0] <= row["success_pct"] <= row["success_ci95"][1]
    assert "| Success [95 %] |" in (TABLE.parent / "table_i.md").read_text()


@pytest.mark.parametrize("row", ROWS, ids=[row["spec"] for row in ROWS])
def test_each_row_regenerates(row):
    policy, sensing = make_policy(row["spec"])
    fresh = seed000_table([evaluate(policy, load_test_set("rough-terrain-100"), sensing=sensing)])[0]
    assert fresh["approach"] == row["approach"]
    for key in ("success_pct", "tip_over_pct", "off_map_pct", "timeout_pct", "stuck_pct", "success_ci95"):
        assert fresh[key] == row[key], (row["spec"], key)
