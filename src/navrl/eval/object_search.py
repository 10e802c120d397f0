"""Precision and recall of found objects (seed 004 §3.8, §4.4, §4.6): the code's definition and a one-to-one one.

A *reported object* is a point (a ``target`` voxel's centre, or a raw detection); it is *near* a ground-truth
object when it lies within one voxel size of it on every axis (``|dx| <= v_x``, ``|dy| <= v_y``, ``|dz| <=
v_z``). The authors' code counts:

- precision = reported objects near some ground-truth object / reported objects;
- recall = ground-truth objects with some reported object near them / ground-truth objects.

Several reports around one object all count as true positives there (the seed saw several detections
around most objects, §4.4), so :func:`score_objects` also gives the **one-to-one** figures: a maximum
matching of reports to objects among near pairs with the least total distance (Hungarian, scipy's
``linear_sum_assignment``), precision = matched / reported, recall = matched / objects; the **localisation
error** (mean distance of the matched pairs [m]) and the **detections per found object** (mean number of
reports near each object that has one). A precision over no report is undefined (nan).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment


@dataclass(frozen=True)
class ObjectSearchScore:
    """The figures of one search (module docstring)."""

    reported: int
    """Reported objects."""
    objects: int
    """Ground-truth objects."""
    precision: float
    """The code's precision: reports near some object / reports (nan without reports)."""
    recall: float
    """The code's recall: objects with a report near them / objects."""
    precision_one_to_one: float
    """Matched reports / reports (one-to-one matching; nan without reports)."""
    recall_one_to_one: float
    """Matched objects / objects."""
    localisation_m: float
    """Mean distance of the one-to-one matched pairs [m] (nan without a match)."""
    detections_per_object: float
    """Mean number of reports near each found object (nan when none is found)."""

    def as_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (for JSON)."""
        return asdict(self)


def _points(name: str, value: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(value, np.float64)
    if a.size == 0:
        return np.zeros((0, 3))
    if a.ndim != 2 or a.shape[1] != 3 or not np.isfinite(a).all():
        raise ValueError(f"score_objects {name} must be finite (K, 3) points; got shape {a.shape}")
    return a


def score_objects(reported: ArrayLike, truth: ArrayLike, voxel_m: ArrayLike) -> ObjectSearchScore:
    """Score ``reported`` (K, 3) points against ``truth`` (M, 3) objects with voxel size ``voxel_m`` (a number or
    (v_x, v_y, v_z) [m], each > 0) (module docstring)."""
    rep, tru = _points("reported", reported), _points("truth", truth)
    vox = np.broadcast_to(np.asarray(voxel_m, np.float64), (3,))
    if not (np.isfinite(vox).all() and (vox > 0).all()):
        raise ValueError(f"score_objects voxel_m must be > 0 on every axis; got {voxel_m!r}")
    if len(tru) == 0:
        raise ValueError("score_objects truth must hold at least one object")
    near: NDArray[np.bool_] = np.asarray((np.abs(rep[:, None, :] - tru[None, :, :]) <= vox).all(axis=2))  # (K, M)
    dist = np.linalg.norm(rep[:, None, :] - tru[None, :, :], axis=2)
    k, m = len(rep), len(tru)
    matched, loc = 0, float("nan")
    if k and near.any():
        big = 1e6 + dist[near].sum()  # above any sum of near pairs: the matching is maximum first
        rows, cols = linear_sum_assignment(np.where(near, dist, big))
        ok = near[rows, cols]
        matched = int(ok.sum())
        loc = float(dist[rows[ok], cols[ok]].mean())
    found = near.any(axis=0)
    return ObjectSearchScore(
        reported=k,
        objects=m,
        precision=float(near.any(axis=1).mean()) if k else float("nan"),
        recall=float(found.mean()),
        precision_one_to_one=matched / k if k else float("nan"),
        recall_one_to_one=matched / m,
        localisation_m=loc,
        detections_per_object=float(near[:, found].sum(axis=0).mean()) if found.any() else float("nan"),
    )
