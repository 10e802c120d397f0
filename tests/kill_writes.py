"""Kills a tiny training run just before its k-th write to the run folder (test_run_folder.py's helper).

``python tests/kill_writes.py SPEC.json``
(SPEC: ``{"config": {...}, "root": DIR, "kills": "all" | "default" | "replay"}``) trains once with
every write counted (the census, in ``DIR/census``), then for each k forks a child that trains the
same run in ``DIR/kill-K`` and ``os._exit``s (no cleanup handler runs, no buffer is flushed: as
SIGKILL) just before its k-th write: an ``fsync``, ``rename``, ``replace``, ``unlink``, ``rmtree``
or a ``progress.csv`` row under the run folder (TensorBoard's writer thread aside). It prints a
JSON line: the census (op, path, the step the run was at) and each child's exit code.

It runs in a process of its own because numba's GNU OpenMP layer refuses ``fork``: this one takes
the ``workqueue`` layer (set before numba loads).
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import warnings
from pathlib import Path
from typing import Any

ROLLOUT = 16 * 16
"""Steps of one rollout of :data:`TINY` (num_envs x n_steps)."""
TINY: dict[str, Any] = {
    "num_envs": 16,
    "checkpoint_every": 2 * ROLLOUT,
    "eval_every": ROLLOUT,
    "timesteps": 6 * ROLLOUT,
    "env": {"terrain": {"size_m": 40.0}, "pool": {"size": 2, "refresh_every_steps": 0}},
    "hyperparams": {"n_steps": 16, "batch_size": 256, "n_epochs": 1},
}


class Scores:
    """A deterministic evaluator (a score per step): scores go down and up, so best_model.zip must
    keep the best one, not follow the last."""

    set_name = "scripted"

    def __call__(self, model: Any, meta: dict[str, Any]) -> float:
        return (0.5, 0.25, 0.75, 0.1, 0.6, 0.3, 0.2, 0.9)[(model.num_timesteps // ROLLOUT) % 8]


class Writes:
    """Counts the writes under ``root``; with ``kill_at``, exits just before that one."""

    def __init__(self, root: Path, kill_at: int | None = None) -> None:
        self.root, self.kill_at = str(root), kill_at
        self.ops: list[tuple[str, str, int]] = []
        self.steps = 0

    def hit(self, op: str, path: Any) -> None:
        path = os.fsdecode(path)
        relative = os.path.relpath(path, self.root)
        if not path.startswith(self.root) or relative.split(os.sep)[:1] == ["tb"]:
            return
        if self.kill_at is not None and len(self.ops) == self.kill_at:
            os._exit(0)  # the kill
        self.ops.append((op, relative, self.steps))

    def install(self) -> None:
        from navrl.agents import run_folder
        from navrl.agents.train import _RunCallback

        real = {name: getattr(os, name) for name in ("fsync", "rename", "replace", "unlink")}
        real_rmtree, real_write, real_step = shutil.rmtree, run_folder.ProgressWriter.write, _RunCallback.step
        me = self

        def fsync(fd: int) -> None:
            me.hit("fsync", os.readlink(f"/proc/self/fd/{fd}"))
            real["fsync"](fd)

        def two(name: str) -> Any:
            def op(src: Any, dst: Any, *args: Any, **kwargs: Any) -> None:
                me.hit(name, dst)
                real[name](src, dst, *args, **kwargs)

            return op

        def unlink(path: Any, *args: Any, **kwargs: Any) -> None:
            me.hit("unlink", path)
            real["unlink"](path, *args, **kwargs)

        def rmtree(path: Any, *args: Any, **kwargs: Any) -> None:
            me.hit("rmtree", path)
            real_rmtree(path, *args, **kwargs)

        def write(self: Any, key_values: Any, key_excluded: Any, step: int = 0) -> None:
            me.hit("row", self.path)
            real_write(self, key_values, key_excluded, step)

        def on_step(self: Any, model: Any) -> None:
            me.steps = int(model.num_timesteps)
            real_step(self, model)

        os.fsync, os.rename, os.replace, os.unlink = fsync, two("rename"), two("replace"), unlink  # type: ignore[assignment]
        shutil.rmtree = rmtree  # type: ignore[assignment]
        run_folder.ProgressWriter.write = write
        _RunCallback.step = on_step  # type: ignore[method-assign]


def _train(config: Any, run: Path) -> None:
    from navrl.agents.train import train

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        train(config, run, progress=False, evaluator=Scores() if config.eval_test_set else None)


def boundaries(ops: list[tuple[str, str, int]]) -> list[int]:
    """The writes of the first two checkpoints (the first one is special: nothing before it) and of
    the run's end (last checkpoint, final model, final evaluation)."""
    manifests = [i for i, (op, path, _) in enumerate(ops) if op == "fsync" and path.endswith("checkpoint.json")]
    second_done = next(i for i, (op, _, _) in enumerate(ops) if op == "rmtree" and i > manifests[1])
    return sorted(set(range(second_done + 1)) | set(range(manifests[-1] - 6, len(ops))))


def main(spec_path: str) -> None:
    from navrl.agents.train import TrainConfig

    spec = json.loads(Path(spec_path).read_text())
    root, config = Path(spec["root"]), TrainConfig(**spec["config"])
    writes = Writes(root / "census")
    writes.install()
    _train(config, root / "census")  # the census, which also compiles and imports all a child needs
    ops = list(writes.ops)
    if spec["kills"] == "all":
        kills = list(range(len(ops)))
    elif spec["kills"] == "replay":  # around the replay buffer's writes in the first two checkpoints
        replays = [i for i, (op, path, _) in enumerate(ops) if op == "fsync" and path.endswith("replay_buffer.pkl")]
        kills = sorted({k for i in replays[:2] for k in range(i - 2, i + 4)})
    else:
        kills = boundaries(ops)
    codes = {}
    for k in kills:
        pid = os.fork()
        if pid == 0:
            writes.root, writes.kill_at, writes.ops, writes.steps = str(root / f"kill-{k}"), k, [], 0
            _train(config, root / f"kill-{k}")
            os._exit(3)  # the run ended before write k: it differs from the census
        _, status = os.waitpid(pid, 0)
        codes[k] = os.waitstatus_to_exitcode(status)
    print(json.dumps({"ops": ops, "codes": codes}))


if __name__ == "__main__":
    os.environ["NUMBA_THREADING_LAYER"] = "workqueue"
    main(sys.argv[1])
