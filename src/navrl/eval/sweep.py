"""``navrl sweep CONFIG.yaml``: a hyperparameter search over ``navrl train`` with Ray Tune (``navrl[sweep]``).

Every trial is one ``navrl train`` run (the preset of ``env`` / ``algo`` / ``sensing``, then ``set``, then
the trial's sampled ``search`` values) in ``OUT/trials/<trial>/``; each periodic evaluation on the run's
validation set (``eval_every`` steps, ``eval_test_set``: ``auto`` is the env's validation set, a test set
is refused) is reported to Ray Tune as ``val_success``, and ASHA stops the trials that trail at each rung.
Ray runs locally by default (``ray.init()`` on this machine's cores); ``--address`` (or ``address:``) joins
a running cluster (``ray start --head`` on one machine, ``ray start --address HEAD:6379`` on the others,
navrl installed on each).

CONFIG.yaml::

    env: navrl/RoughTerrain-v0
    algo: ppo
    sensing: zero
    timesteps: 500000
    set: {num_envs: 64, eval_every: 100000}          # fixed overrides, as navrl train --set
    search:                                           # dotted key -> a distribution
      hyperparams.learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
      hyperparams.n_epochs: {choice: [2, 4]}
      hyperparams.ent_coef: {uniform: [0.0, 0.02]}
    num_samples: 8                                    # trials
    max_concurrent: 2                                 # trials at once (one CPU each)
    asha: {grace_period: 1, reduction_factor: 2}      # in evaluations

Written to ``OUT`` (default ``runs/sweep-<CONFIG stem>``): ``results.csv`` and ``results.md`` (one row per
trial: its sampled values, best and last ``val_success``, steps, status, folder; best first), and
``best_config.yaml`` (the best trial's resolved ``navrl train`` config and the command that retrains it).
"""

from __future__ import annotations

import copy
import csv
import io
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from navrl.core.config import check_range
from navrl.core.io import atomic_write_text

DISTRIBUTIONS = ("choice", "uniform", "loguniform", "randint")
METRIC = "val_success"


@dataclass(frozen=True)
class SweepConfig:
    """A sweep as ``CONFIG.yaml`` gives it (see the module docstring)."""

    env: str = "navrl/RoughTerrain-v0"
    """Env id of every trial (``navrl train --env``)."""
    algo: str = "ppo"
    """Algorithm of every trial (``navrl train --algo``)."""
    sensing: str | None = None
    """Sensing of every trial (None: the env's own)."""
    timesteps: int = 1_000_000
    """Env steps of a trial that ASHA does not stop."""
    seed: int = 0
    """Seed of every trial (the search compares settings, not seeds)."""
    set: dict[str, Any] = field(default_factory=dict)
    """Fixed overrides of every trial (``navrl train --set``; dotted keys or nested mappings)."""
    search: dict[str, dict[str, list[Any]]] = field(default_factory=dict)
    """Dotted override key -> ``{choice: [..]}`` | ``{uniform: [lo, hi]}`` | ``{loguniform: [lo, hi]}`` |
    ``{randint: [lo, hi]}`` (Ray Tune's distributions of the same names)."""
    num_samples: int = 4
    """Trials drawn."""
    max_concurrent: int = 1
    """Trials run at once (each takes ``cpus_per_trial``)."""
    cpus_per_trial: float = 1.0
    """CPUs Ray reserves for a trial."""
    asha: dict[str, Any] = field(default_factory=lambda: {"grace_period": 1, "reduction_factor": 2})
    """``ASHAScheduler`` options; ``grace_period`` and ``max_t`` count evaluations (``max_t`` defaults to one
    more than a full trial's, ``ceil(timesteps / eval_every)``)."""
    address: str | None = None
    """Ray cluster to join (``--address`` overrides it); None: a local Ray on this machine."""

    def __post_init__(self) -> None:
        for name in ("timesteps", "num_samples", "max_concurrent"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"SweepConfig.{name} must be an integer >= 1; got {value!r}")
        check_range("SweepConfig.cpus_per_trial", self.cpus_per_trial, 0.0, low_open=True)
        for name in ("set", "search", "asha"):
            if not isinstance(getattr(self, name), dict):
                raise ValueError(f"SweepConfig.{name} must be a mapping; got {getattr(self, name)!r}")
        if not self.search:
            raise ValueError("SweepConfig.search is empty: name at least one key to search, e.g. hyperparams.gamma")
        for key, spec in self.search.items():
            if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
                kinds = " | ".join(f"{{{d}: [...]}}" for d in DISTRIBUTIONS)
                raise ValueError(f"SweepConfig.search.{key} must be one of {kinds}; got {spec!r}")
            ((kind, values),) = spec.items()
            if not isinstance(values, list) or not values or (kind != "choice" and len(values) != 2):
                need = "a list of values" if kind == "choice" else "[low, high]"
                raise ValueError(f"SweepConfig.search.{key}.{kind} needs {need}; got {values!r}")
            if kind == "loguniform" and not 0 < values[0] < values[1]:
                raise ValueError(f"SweepConfig.search.{key}.loguniform needs 0 < low < high; got {values!r}")


def load_sweep_config(path: str | Path) -> SweepConfig:
    """The sweep of a YAML file; ``ValueError`` naming the file or the field that is wrong."""
    path = Path(path)
    try:
        record = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f"sweep config {path}: {' '.join(str(err).split())}") from None
    if not isinstance(record, dict):
        raise ValueError(f"sweep config {path} must be a mapping of SweepConfig fields; got {record!r}")
    unknown = sorted(set(record) - set(SweepConfig.__dataclass_fields__))
    if unknown:
        allowed = ", ".join(SweepConfig.__dataclass_fields__)
        raise ValueError(f"sweep config {path}: unknown field(s) {unknown}; allowed: {allowed}")
    return SweepConfig(**record)


def _overrides(sweep: SweepConfig, sampled: dict[str, Any]) -> dict[str, Any]:
    from navrl.agents.train import _merge

    out = _merge(_nested(sweep.set), _nested(sampled))
    out.update(timesteps=sweep.timesteps, seed=sweep.seed)
    return out


def _nested(flat: dict[str, Any]) -> dict[str, Any]:
    """``{"a.b": 1, "c": {"d": 2}}`` -> ``{"a": {"b": 1}, "c": {"d": 2}}``."""
    from navrl.agents.train import _merge

    out: dict[str, Any] = {}
    for key, value in flat.items():
        *parents, leaf = str(key).split(".")
        node: dict[str, Any] = {leaf: value}
        for part in reversed(parents):
            node = {part: node}
        out = _merge(out, node)
    return out


def resolve_trial(sweep: SweepConfig, sampled: dict[str, Any]) -> Any:
    """The ``TrainConfig`` of a trial: the preset, then ``set``, then the sampled values (checked); without
    ``sensing`` the env's own under the trial's env options (as ``navrl train`` picks it)."""
    import navrl
    from navrl.agents.train import resolve_config

    overrides = _overrides(sweep, sampled)
    sensing = sweep.sensing
    if sensing is None:
        if sweep.env not in navrl.ENV_IDS:
            raise ValueError(f"SweepConfig.env must be one of {', '.join(navrl.ENV_IDS)}; got {sweep.env!r}")
        env: Any = navrl.make_vec(sweep.env, num_envs=1, **overrides.get("env", {}))  # spaces only
        sensing = str(env.config.sensing)
    return resolve_config(sweep.env, sweep.algo, sensing, overrides)


def _space(sweep: SweepConfig) -> dict[str, Any]:
    from ray import tune

    space = {}
    for key, spec in sweep.search.items():
        ((kind, values),) = spec.items()
        space[key] = tune.choice(values) if kind == "choice" else getattr(tune, kind)(*values)
    return space


class _ReportingEvaluator:
    """A run's selection evaluator that also reports its scores to Ray Tune (ASHA decides on them).

    Each score is reported one evaluation late (at the next evaluation, the last one after the run
    returns): ASHA may end a trial inside ``tune.report``, and by then the run has logged the reported
    score to its ``progress.csv`` (which happens after the evaluator returns). A stopped trial loses only
    the score it had not reported yet; ASHA decides one evaluation period later than it could."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.pending: dict[str, Any] | None = None

    @property
    def set_name(self) -> str:
        return str(self.inner.set_name)

    def __call__(self, model: Any, meta: dict[str, Any]) -> float:
        score = float(self.inner(model, meta))
        self.flush()
        self.pending = {METRIC: score, "timesteps": int(meta["timesteps"])}
        return score

    def flush(self) -> None:
        """Report the score held back, if any."""
        from ray import tune

        if self.pending is not None:
            pending, self.pending = self.pending, None
            tune.report(pending)


def _trainable(params: dict[str, Any], sweep: SweepConfig, out: Path) -> None:
    from ray import tune

    from navrl.agents.train import train
    from navrl.eval.training import training_evaluator

    config = resolve_trial(sweep, params)
    evaluator = training_evaluator(config)
    if evaluator is None:
        raise ValueError("a sweep needs evaluations: eval_test_set must not be ''")
    run = out / "trials" / tune.get_context().get_trial_id()
    reporting = _ReportingEvaluator(evaluator)
    train(config, run, progress=False, evaluator=reporting)
    reporting.flush()  # the final evaluation's score, logged by now


def run_sweep(sweep: SweepConfig, out: str | Path, *, address: str | None = None) -> dict[str, Any]:
    """Run the sweep (see the module docstring); returns ``{"rows": [...], "best": {...}}`` as written."""
    import ray
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler

    out = Path(out).resolve()
    probe = resolve_trial(sweep, {k: _first(v) for k, v in sweep.search.items()})  # fails before Ray starts
    if not probe.eval_every or not probe.eval_test_set:
        raise ValueError(
            "ASHA needs periodic evaluations: set eval_every > 0 (set: {eval_every: N}) and an eval_test_set"
        )
    from navrl.eval.training import training_evaluator

    training_evaluator(probe)  # a test set or a bad set name fails here
    rungs = -(-sweep.timesteps // probe.eval_every)  # reports of a finished trial: the periodic ones and the final one
    # max_t one past a finished trial's last report, so that ASHA itself ends no trial for reaching it
    asha = {"max_t": rungs + 1, **sweep.asha}
    address = address if address is not None else sweep.address
    if not ray.is_initialized():
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            cpus = max(1, math.ceil(sweep.cpus_per_trial * sweep.max_concurrent))
            ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False)
    trainable = tune.with_resources(
        tune.with_parameters(_trainable, sweep=sweep, out=out), {"cpu": sweep.cpus_per_trial}
    )
    tuner = tune.Tuner(
        trainable,
        param_space=_space(sweep),
        tune_config=tune.TuneConfig(
            metric=METRIC,
            mode="max",
            num_samples=sweep.num_samples,
            max_concurrent_trials=sweep.max_concurrent,
            scheduler=ASHAScheduler(time_attr="training_iteration", **asha),
        ),
        run_config=tune.RunConfig(name="tune", storage_path=str(out / "ray"), verbose=0),
    )
    grid = tuner.fit()
    rows: list[dict[str, Any]] = []
    results = [grid[i] for i in range(len(grid))]
    for result in results:
        history = result.metrics_dataframe
        scores = [] if history is None or METRIC not in history else [float(s) for s in history[METRIC].dropna()]
        trial_id = str(result.metrics.get("trial_id", "")) if result.metrics else ""
        rows.append(
            {
                **{k: (result.config or {}).get(k) for k in sweep.search},
                "best_val_success": max(scores) if scores else float("nan"),
                "last_val_success": scores[-1] if scores else float("nan"),
                "evaluations": len(scores),
                "timesteps": int(result.metrics.get("timesteps", 0)) if result.metrics else 0,
                "status": "error" if result.error else ("stopped" if len(scores) < rungs else "finished"),
                "trial_id": trial_id,
                "folder": str(out / "trials" / trial_id),
            }
        )
    rows.sort(key=lambda r: -r["best_val_success"] if math.isfinite(r["best_val_success"]) else math.inf)
    scored = [r for r in rows if math.isfinite(r["best_val_success"])]
    if not scored:
        errors = [str(r.error) for r in results if r.error]
        raise ValueError(f"no trial reported a validation score ({len(rows)} trials; first error: {errors[:1]})")
    best = scored[0]
    config = resolve_trial(sweep, {k: best[k] for k in sweep.search})
    flat = _flat(_overrides(sweep, {k: best[k] for k in sweep.search}))
    sets = " ".join(f"--set {k}={v}" for k, v in flat.items() if k not in ("timesteps", "seed"))
    command = (
        f"navrl train --env {config.env_id} --algo {config.algo} --sensing {config.sensing} "
        f"--timesteps {config.timesteps} --seed {config.seed} {sets} --out RUN"
    )
    kept = (*sweep.search, "best_val_success", "trial_id", "folder")
    record = {"best": {k: best[k] for k in kept}, "command": command, "config": asdict(config)}
    _write(out, rows, record, sweep)
    return {"rows": rows, "best": record}


def _first(spec: dict[str, list[Any]]) -> Any:
    ((kind, values),) = spec.items()
    return values[0] if kind != "randint" else int(values[0])


def _flat(nested: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in nested.items():
        if isinstance(value, dict) and value:
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def _write(out: Path, rows: list[dict[str, Any]], best: dict[str, Any], sweep: SweepConfig) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(out / "results.csv", buffer.getvalue())
    headers = list(rows[0])
    title = f"Sweep of {sweep.algo} on {sweep.env}: {sweep.num_samples} trials, ASHA on {METRIC}"
    lines = [f"{title}. Regenerate with: navrl sweep CONFIG.yaml", ""]
    lines += ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += [
        "| " + " | ".join(f"{r[h]:.3g}" if isinstance(r[h], float) else str(r[h]) for h in headers) + " |" for r in rows
    ]
    atomic_write_text(out / "results.md", "\n".join(lines) + "\n")
    atomic_write_text(out / "best_config.yaml", yaml.safe_dump(copy.deepcopy(best), sort_keys=False))


__all__ = ["SweepConfig", "load_sweep_config", "resolve_trial", "run_sweep"]
