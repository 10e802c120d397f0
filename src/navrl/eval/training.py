"""The evaluation a training run keeps its best model by: what ``navrl train`` hands the trainer.

:func:`navrl.agents.train.train` takes an evaluation callback (``evaluator=``) instead of importing
this layer (``agents`` sits below ``eval``; see the layers contract in ``pyproject.toml``).
:func:`training_evaluator` builds it from a run's config: it resolves ``eval_test_set`` (``"auto"``:
the env's validation set) and refuses a test set unless ``select_on_test``
(:func:`navrl.eval.test_sets.selection_set`), so a bad set fails before any training, and each call
runs the model once over the set's cases with :func:`navrl.eval.evaluate.evaluate`, in the run's
vehicle dynamics (:data:`VEHICLE_OPTIONS`: a ``dynamics=slip`` run is selected under slip).

    from navrl.agents.train import resolve_config, train
    from navrl.eval.training import training_evaluator

    config = resolve_config("navrl/RoughTerrain-v0", "ppo", "zero")
    train(config, "runs/ppo-zero", evaluator=training_evaluator(config))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from navrl.agents.agent_file import AgentPolicy
from navrl.agents.train import TrainConfig
from navrl.eval.evaluate import evaluate
from navrl.eval.test_sets import TestSet, selection_set

VEHICLE_OPTIONS = ("dynamics", "physics")
"""Env options of a run that its evaluations take over: how the vehicle moves (``navrl/RoughTerrain-v0``'s
``dynamics`` and ``physics``, friction included: ``"train"`` draws each case's mu from its seeded
generator, the same draw on every evaluation). The worlds and cases stay the selection set's."""


@dataclass(frozen=True)
class SelectionEvaluator:
    """Success rate of a model in training on one selection set (a :class:`navrl.agents.train.Evaluator`)."""

    test_set: TestSet
    """The set the kept model is selected on (a validation set unless the run selects on a test set on purpose)."""
    sensing: str
    """The run's sensing: the model is evaluated with the observations it trains on."""
    options: dict[str, Any] = field(default_factory=dict)
    """The run's env options that say how the vehicle moves (:data:`VEHICLE_OPTIONS`: ``dynamics``,
    ``physics``), given to every evaluation: a model trained under slip dynamics is selected under them."""

    @property
    def set_name(self) -> str:
        """Recorded as ``selected_on`` in the kept model's agent file."""
        return self.test_set.name

    def __call__(self, model: Any, meta: dict[str, Any]) -> float:
        """The fraction of the set's cases the model (``meta``: its agent-file record) succeeds on."""
        policy = AgentPolicy.from_model(model, meta)
        result = evaluate(policy, self.test_set, sensing=self.sensing, overrides=self.options)
        return float(np.mean([r.success for r in result.records]))


def selection_name(config: TrainConfig) -> str:
    """The name of the set a run's ``best_model.zip`` is selected on (``""``: no evaluation)."""
    evaluator = training_evaluator(config)
    return evaluator.set_name if evaluator is not None else ""


def training_evaluator(config: TrainConfig) -> SelectionEvaluator | None:
    """The evaluator of a run (``None`` when ``config.eval_test_set`` is ``""``); a bad set or a test
    set without ``select_on_test`` raises ``ValueError`` here."""
    if not config.eval_test_set:
        return None
    test_set = selection_set(config.eval_test_set, config.env_id, allow_test=config.select_on_test)
    options = {k: config.env[k] for k in VEHICLE_OPTIONS if k in config.env}
    return SelectionEvaluator(test_set, config.sensing, options)


__all__ = ["VEHICLE_OPTIONS", "SelectionEvaluator", "selection_name", "training_evaluator"]
