"""The files of a ``navrl train`` run folder: checkpoints, ``progress.csv``, stale temporaries, the lock.

A checkpoint is one atomic unit: a directory ``checkpoints/step-<STEPS>[-<N>]/`` holding

- ``model.zip``: the model (an agent file, :func:`navrl.agents.agent_file.save_agent`);
- ``replay_buffer.pkl``: the replay buffer (off-policy algorithms);
- ``checkpoint.json``: written last, the manifest: format, steps, the best selection score so
  far and every file above with its size and SHA-256.

It is written under a temporary name (``checkpoints/.tmp-*``), each file and the directory synced,
then renamed in one step; only then is the previous checkpoint removed (renamed to
``checkpoints/.trash-*`` first, then deleted), so a kill at any moment leaves the previous
checkpoint or the new one, complete. ``-<N>`` tells apart two checkpoints at the same step (the
one a run ends with after one written inside its last rollout). Resume takes the newest whose
manifest and files check out (:func:`latest_checkpoint`).

Run folders of navrl before this layout (``checkpoints/last.zip`` + ``last.json`` +
``last_replay_buffer.pkl``) still resume: their step is the one the model zip records (a kill
between the two writes of such a checkpoint left ``last.json`` one checkpoint behind, or absent).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import math
import os
import re
import shutil
import tempfile
import warnings
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from stable_baselines3.common.logger import KVWriter

from navrl.core.io import atomic_write_text

CHECKPOINTS = "checkpoints"
MANIFEST = "checkpoint.json"
MODEL = "model.zip"
REPLAY = "replay_buffer.pkl"
FORMAT = 2
"""Checkpoint format: 2 is the directory per checkpoint; 1 (implicit) was ``last.zip`` + ``last.json``."""
LEGACY = ("last.zip", "last.json", "last_replay_buffer.pkl")
RUN_FILES = ("config.yaml", "progress.csv", "best_model.zip", "final_model.zip", "tb", CHECKPOINTS)
"""What ``navrl train`` writes into a run folder (a restart of a run killed before its first checkpoint
removes them; nothing else in the folder is touched)."""
LOCK = "train.lock"
_DIR = re.compile(r"step-(\d+)(?:-(\d+))?")
_STALE = (
    (".", (".config.yaml.*", ".progress.csv.*", ".best_model.zip.*", ".final_model.zip.*")),
    (CHECKPOINTS, (".tmp-*", ".trash-*", ".last.zip.*", ".last.json.*", ".last_replay_buffer.tmp.pkl")),
)


@dataclass(frozen=True)
class Checkpoint:
    """One complete checkpoint of a run."""

    path: Path
    """Its directory (a legacy checkpoint: the ``checkpoints`` folder)."""
    steps: int
    """Environment steps of the model it holds."""
    model: Path
    replay: Path | None
    """The replay buffer, where one was saved."""
    best: float = -math.inf
    """The best selection score of the run when it was written (-inf: none or not recorded)."""
    legacy: bool = False


def _sha256(path: Path) -> str:
    with path.open("rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_checkpoint(
    folder: Path, steps: int, files: Mapping[str, Callable[[Path], object]], record: dict[str, Any]
) -> Checkpoint:
    """Write one checkpoint into ``folder`` (a run's ``checkpoints``): ``files`` maps each file name to
    the function writing it to a path; ``record`` (JSON data) goes into the manifest. The previous
    checkpoints are removed once the new one is complete."""
    folder.mkdir(parents=True, exist_ok=True)
    name, n = f"step-{steps:012d}", 1
    while (folder / name).exists():
        n += 1
        name = f"step-{steps:012d}-{n}"
    tmp = Path(tempfile.mkdtemp(dir=folder, prefix=".tmp-"))
    try:
        listing = {}
        for file, write in files.items():
            write(tmp / file)
            _fsync(tmp / file)
            listing[file] = {"bytes": (tmp / file).stat().st_size, "sha256": _sha256(tmp / file)}
        manifest = {"format": FORMAT, "steps": int(steps), **record, "files": listing}
        with (tmp / MANIFEST).open("w") as f:
            f.write(json.dumps(manifest, indent=1) + "\n")
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o755)  # mkdtemp makes it private
        _fsync(tmp)
        os.rename(tmp, folder / name)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _fsync(folder)
    new = _read(folder / name)
    for old in _candidates(folder):
        if old.path != new.path:
            _discard(old)
    return new


def _discard(checkpoint: Checkpoint) -> None:
    if checkpoint.legacy:
        for file in LEGACY:
            (checkpoint.path / file).unlink(missing_ok=True)
        return
    trash = checkpoint.path.with_name(f".trash-{checkpoint.path.name}")
    os.rename(checkpoint.path, trash)  # one step: no half-deleted step-* directory is ever seen
    shutil.rmtree(trash)


def _read(path: Path, *, verify: bool = False) -> Checkpoint:
    """The checkpoint in directory ``path``; ``ValueError`` (naming the file) if it is damaged
    (``verify``: the hashes too)."""
    manifest = path / MANIFEST
    try:
        data = json.loads(manifest.read_text())
    except FileNotFoundError:
        raise ValueError(f"checkpoint {path} has no {MANIFEST}") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ValueError(f"checkpoint manifest {manifest} is not readable JSON: {err}") from None
    if not isinstance(data, dict) or not isinstance(data.get("steps"), int) or not isinstance(data.get("files"), dict):
        raise ValueError(f"checkpoint manifest {manifest} lacks an integer 'steps' or a 'files' table")
    if data.get("format") != FORMAT:
        raise ValueError(f"checkpoint manifest {manifest} has format {data.get('format')!r}; this navrl reads {FORMAT}")
    for file, entry in data["files"].items():
        target = path / file
        if not target.is_file():
            raise ValueError(f"checkpoint file {target} is missing")
        if not isinstance(entry, dict) or target.stat().st_size != entry.get("bytes"):
            raise ValueError(f"checkpoint file {target} has {target.stat().st_size} bytes; its manifest says {entry}")
        if verify and _sha256(target) != entry.get("sha256"):
            raise ValueError(f"checkpoint file {target} does not match the SHA-256 in {manifest} (damaged)")
    if MODEL not in data["files"]:
        raise ValueError(f"checkpoint manifest {manifest} names no {MODEL}")
    best = data.get("best")
    return Checkpoint(
        path,
        data["steps"],
        path / MODEL,
        path / REPLAY if REPLAY in data["files"] else None,
        float(best) if isinstance(best, int | float) else -math.inf,
    )


def _legacy(folder: Path) -> Checkpoint | None:
    """A checkpoint in the layout before :data:`FORMAT` 2 (``last.zip``, ``last.json``, ``last_replay_buffer.pkl``)."""
    from navrl.agents.agent_file import read_meta

    model = folder / "last.zip"
    if not model.is_file():
        return None
    steps = read_meta(model).get("timesteps")
    if not isinstance(steps, int):
        raise ValueError(f"checkpoint {model} records no integer 'timesteps' in its navrl.json")
    record = folder / "last.json"
    replay = folder / "last_replay_buffer.pkl"
    try:
        recorded = json.loads(record.read_text()).get("steps")
    except (OSError, ValueError, AttributeError):
        recorded = None
    if recorded != steps and replay.is_file():
        warnings.warn(
            f"{record} says {recorded!r} steps, the model in {model} has {steps} (a kill between the writes of "
            f"that checkpoint): resuming at {steps} steps with {replay.name}, which may be one checkpoint older",
            UserWarning,
            stacklevel=3,
        )
    return Checkpoint(folder, steps, model, replay if replay.is_file() else None, legacy=True)


def _candidates(folder: Path) -> list[Checkpoint]:
    """The complete checkpoints in ``folder``, oldest first (damaged ones are left out)."""
    found: list[tuple[tuple[int, int], Checkpoint]] = []
    if folder.is_dir():
        for path in folder.iterdir():
            match = _DIR.fullmatch(path.name)
            if match and path.is_dir():
                with contextlib.suppress(ValueError):
                    found.append(((int(match[1]), int(match[2] or 1)), _read(path)))
        with contextlib.suppress(ValueError):
            legacy = _legacy(folder)
            if legacy is not None:
                found.append(((legacy.steps, 0), legacy))
    return [checkpoint for _, checkpoint in sorted(found, key=lambda item: item[0])]


def latest_checkpoint(out: str | Path, *, verify: bool = True) -> Checkpoint | None:
    """The newest complete checkpoint of run folder ``out`` (``None``: it has none).

    A damaged newest checkpoint (files missing, sizes or, with ``verify``, hashes not those of its
    manifest) is skipped with a warning for the one before it; ``ValueError`` naming the damage if
    there are checkpoints and none is usable.
    """
    folder = Path(out) / CHECKPOINTS
    if not folder.is_dir():
        return None
    problems: list[str] = []
    named = sorted((p for p in folder.iterdir() if _DIR.fullmatch(p.name) and p.is_dir()), key=_order, reverse=True)
    for path in named:
        try:
            checkpoint = _read(path, verify=verify)
        except ValueError as err:
            problems.append(str(err))
            continue
        if problems:
            warnings.warn(f"skipped damaged checkpoint(s): {'; '.join(problems)}", UserWarning, stacklevel=2)
        return checkpoint
    try:
        legacy = _legacy(folder)
    except ValueError as err:
        problems.append(str(err))
        legacy = None
    if legacy is not None:
        return legacy
    if problems:
        raise ValueError(f"no usable checkpoint in {folder}: {'; '.join(problems)}")
    return None


def _order(path: Path) -> tuple[int, int]:
    match = _DIR.fullmatch(path.name)
    assert match is not None
    return int(match[1]), int(match[2] or 1)


def remove_stale(out: Path) -> list[Path]:
    """Delete the temporaries that killed writes leave in a run folder; returns what was removed."""
    removed = []
    for sub, patterns in _STALE:
        folder = out / sub
        if not folder.is_dir():
            continue
        for pattern in patterns:
            for path in folder.glob(pattern):
                if path.is_dir():
                    shutil.rmtree(path, ignore_errors=True)
                else:
                    path.unlink(missing_ok=True)
                removed.append(path)
    return removed


def clean_run(out: Path) -> list[str]:
    """Remove the files of a run (:data:`RUN_FILES`) from ``out``; returns the names removed."""
    removed = []
    for name in RUN_FILES:
        path = out / name
        if path.is_dir():
            shutil.rmtree(path)
        elif path.exists():
            path.unlink()
        else:
            continue
        removed.append(name)
    return removed


@contextlib.contextmanager
def run_lock(out: Path) -> Iterator[None]:
    """Hold ``out/train.lock`` (one ``navrl train`` per run folder); ``ValueError`` if another holds it."""
    try:
        import fcntl
    except ImportError:  # no advisory locks on this platform
        yield
        return
    out.mkdir(parents=True, exist_ok=True)
    with (out / LOCK).open("a") as f:
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise ValueError(f"another navrl train is running in {out} (it holds {out / LOCK})") from None
        try:
            yield
        finally:
            fcntl.flock(f.fileno(), fcntl.LOCK_UN)


def _step_of(path: Path, line: int, row: list[str]) -> float:
    try:
        value = float(row[0])
    except (IndexError, ValueError):
        raise ValueError(f"{path} line {line}: {','.join(row)[:80]!r} does not start with a step count") from None
    if not math.isfinite(value):
        raise ValueError(f"{path} line {line}: step count {row[0]!r} is not finite")
    return value


def read_progress(path: Path) -> list[list[str]]:
    """The rows of a ``progress.csv`` (header first; ``[]`` if it is missing or empty); a torn last line
    (a kill in the middle of its write) is dropped, other junk is a ``ValueError`` naming the file and line."""
    if not path.exists():
        return []
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise ValueError(f"{path} is not a readable progress.csv: {err}") from None
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]  # the torn row of a killed write
    rows = [row for row in csv.reader(io.StringIO(text)) if row]
    if rows and rows[0][:1] != ["time/total_timesteps"]:
        raise ValueError(f"{path} line 1: not a navrl progress.csv header (it starts with {rows[0][:1]})")
    for line, row in enumerate(rows[1:], start=2):
        if row[0]:
            _step_of(path, line, row)
    return rows


def truncate_progress(path: Path, steps: int) -> None:
    """Drop the rows logged after the checkpoint a run resumes from (they belong to lost steps)."""
    rows = read_progress(path)
    if not rows:
        return
    keep = [rows[0]] + [r for r in rows[1:] if r[0] and float(r[0]) <= steps]
    atomic_write_text(path, _csv_text(keep))


class ProgressWriter(KVWriter):
    """Appends fixed columns to ``progress.csv`` (SB3's own CSV writer rewrites the whole file).

    Steps strictly increase down the file: a row at the step of the last one (the final evaluation,
    logged at the last rollout's step) is merged into it (its non-empty values win)."""

    def __init__(self, path: Path, columns: tuple[str, ...]) -> None:
        self.path, self.columns = path, columns
        rows = read_progress(path)
        if rows and rows[0] != list(columns):
            raise ValueError(f"{path} has the columns {rows[0]}, not navrl train's {list(columns)}")
        if not rows or path.read_bytes() != _csv_text(rows).encode():  # new, or a torn last row to drop
            atomic_write_text(path, _csv_text(rows or [list(columns)]))
        self.last = rows[-1] if len(rows) > 1 else None
        self.file = path.open("a", newline="")
        self.writer = csv.writer(self.file, lineterminator="\n")

    def write(self, key_values: dict[str, Any], key_excluded: dict[str, Any], step: int = 0) -> None:
        row = []
        for key in self.columns:
            value = key_values.get(key, "")
            row.append(f"{value:.6g}" if isinstance(value, float) else str(value))
        if self.last is not None and row[0] and _same_step(row[0], self.last[0]):
            merged = [new or old for new, old in zip(row, self.last, strict=True)]
            self.file.close()
            rows = read_progress(self.path)
            atomic_write_text(self.path, _csv_text([*rows[:-1], merged]))
            self.file = self.path.open("a", newline="")
            self.writer = csv.writer(self.file, lineterminator="\n")
            self.last = merged
            return
        self.writer.writerow(row)
        self.file.flush()
        self.last = row

    def close(self) -> None:
        self.file.close()


def _same_step(a: str, b: str) -> bool:
    try:
        return float(a) == float(b)
    except ValueError:
        return False


def _csv_text(rows: list[list[str]]) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows(rows)
    return buffer.getvalue()


def tensorboard_writer(folder: Path, steps: int) -> Any:
    """SB3's TensorBoard writer for ``folder``; a run resumed at ``steps`` purges what its earlier event
    files logged after that step (a kill after the checkpoint left them: their steps come again), so
    every tag's steps run on from the checkpoint, each once (TensorBoard's ``purge_step``)."""
    from stable_baselines3.common.logger import TensorBoardOutputFormat
    from torch.utils.tensorboard import SummaryWriter

    writer = TensorBoardOutputFormat(str(folder))
    if steps > 0:
        writer.writer.close()
        writer.writer = SummaryWriter(log_dir=str(folder), purge_step=steps + 1)
    return writer


def once_in_tensorboard(logger: Any) -> None:
    """The final dump shares the last rollout's step: TensorBoard gets only its evaluation, not the step
    count or the last update's ``train/`` values a second time at that step (progress.csv merges them)."""
    for key in logger.name_to_value:
        if key != "eval/success_rate":
            excluded = logger.name_to_excluded.get(key) or ()
            logger.name_to_excluded[key] = (*excluded, "tensorboard")


__all__ = [
    "CHECKPOINTS",
    "FORMAT",
    "Checkpoint",
    "ProgressWriter",
    "clean_run",
    "latest_checkpoint",
    "once_in_tensorboard",
    "read_progress",
    "remove_stale",
    "run_lock",
    "tensorboard_writer",
    "truncate_progress",
    "write_checkpoint",
]
