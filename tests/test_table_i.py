"""Seed 000's Table I as committed in results/table-i: every row regenerates from the shipped agents."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from navrl.eval.evaluate import evaluate
from navrl.eval.test_sets import load_test_set
from navrl.policies import make_policy

TABLE = Path(__file__).parents[1] / "results" / "table-i" / "table_i.json"
ROWS = json.loads(TABLE.read_text())["rows"] if TABLE.exists() else []
REPORTED_ON = json.loads(TABLE.read_text())["test_set"] if TABLE.exists() else ""
RERUN_CASES = 100
"""Cases of the reporting set each row re-runs here (the first 10 worlds of rough-terrain-1000): the
whole set takes ~15 minutes over all rows; each case is its own seeded row, so a prefix reproduces."""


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
    assert REPORTED_ON == "rough-terrain-1000"
    for row in ROWS:  # issue 15: no row is reported on the set its model was selected on
        if row["kind"] != "baseline":
            assert row["selected_on"] and row["selected_on"] != REPORTED_ON
            paired = row["paired"][0]
            baseline = next(r for r in ROWS if r["spec"] == paired["baseline"])
            bar = row["success_pct"] - baseline["success_pct"] >= 3.0 and paired["p"] < 0.05
            assert row["meets_margin"] == ("yes" if bar else "no")


def _committed_outcomes() -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for line in (TABLE.parent / "episodes.jsonl").read_text().splitlines():
        record = json.loads(line)
        out.setdefault(record["method"], []).append(record["outcome"])
    return out


@pytest.mark.parametrize("row", ROWS, ids=[row["spec"] for row in ROWS])
def test_each_row_regenerates(row):
    policy, sensing = make_policy(row["spec"])
    full = load_test_set(REPORTED_ON)
    subset = replace(full, cases=full.cases[:RERUN_CASES])
    evaluation = evaluate(policy, subset, sensing=sensing)
    committed = _committed_outcomes()[evaluation.method]
    assert len(committed) == len(full.cases)
    assert [r.outcome for r in evaluation.records] == committed[:RERUN_CASES]
    assert round(100.0 * committed.count("success") / len(committed), 6) == round(row["success_pct"], 6)
