"""Precision and recall of found objects (navrl.eval.object_search) on hand-worked cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navrl.eval.object_search import score_objects

VOXEL = (0.7, 0.7, 0.35)


def test_duplicates_count_for_the_code_not_one_to_one() -> None:
    truth = [(0.0, 0.0, 1.0), (5.0, 0.0, 1.0)]
    reported = [
        (0.3, 0.0, 1.1),  # near A, 0.316 m
        (-0.5, 0.2, 0.9),  # near A too (a duplicate), 0.548 m
        (5.0, 0.0, 1.5),  # 0.5 m above B: more than one voxel (0.35 m) in z, a false positive
        (10.0, 10.0, 1.0),  # nothing near
    ]
    s = score_objects(reported, truth, VOXEL)
    assert (s.reported, s.objects) == (4, 2)
    assert s.precision == 0.5 and s.recall == 0.5  # 2 of 4 reports near an object; A of A, B found
    assert s.precision_one_to_one == 0.25 and s.recall_one_to_one == 0.5  # only the nearer report matches A
    assert s.localisation_m == pytest.approx(math.sqrt(0.1))
    assert s.detections_per_object == 2.0


def test_one_to_one_is_a_maximum_matching() -> None:
    """Greedy nearest matching takes r1 for A (0.25 < 0.35) and leaves r2 with nothing; the Hungarian
    matching gives r2 to A and r1 to B: two pairs, error (0.5 + 0.35) / 2."""
    truth = [(0.0, 0.0, 0.0), (0.6, 0.0, 0.0)]
    reported = [(0.25, 0.0, 0.0), (-0.5, 0.0, 0.0)]
    s = score_objects(reported, truth, VOXEL)
    assert s.precision == 1.0 and s.recall == 1.0
    assert s.precision_one_to_one == 1.0 and s.recall_one_to_one == 1.0
    assert s.localisation_m == pytest.approx(0.425)
    assert s.detections_per_object == 1.5  # A has both reports near it, B one


def test_boundaries_and_empty_reports() -> None:
    truth = [(1.0, 1.0, 1.0)]
    on_edge = score_objects([(1.7, 0.3, 0.65)], truth, VOXEL)  # exactly one voxel away on every axis: near
    assert on_edge.precision == 1.0 and on_edge.recall == 1.0
    beyond = score_objects([(1.71, 1.0, 1.0)], truth, VOXEL)
    assert beyond.precision == 0.0 and beyond.recall == 0.0 and math.isnan(beyond.localisation_m)
    none = score_objects(np.zeros((0, 3)), truth, 0.7)
    assert none.reported == 0 and math.isnan(none.precision) and none.recall == 0.0
    assert math.isnan(none.detections_per_object)


@pytest.mark.parametrize(
    ("reported", "truth", "voxel", "match"),
    [([(0.0, 0.0)], [(0.0, 0.0, 0.0)], 0.7, "reported"), ([(0.0, 0.0, 0.0)], [], 0.7, "truth"),
     ([(0.0, 0.0, 0.0)], [(0.0, 0.0, 0.0)], (0.7, 0.0, 0.3), "voxel_m"),
     ([(np.nan, 0.0, 0.0)], [(0.0, 0.0, 0.0)], 0.7, "reported")],
)  # fmt: skip
def test_bad_input(reported: list, truth: list, voxel: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        score_objects(reported, truth, voxel)  # type: ignore[arg-type]
