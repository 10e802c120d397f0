"""What every subcommand module shares: the :class:`Command` record ``main`` dispatches on, and the
check that an output folder can be written before any work starts."""

from __future__ import annotations

import argparse
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Command:
    """One subcommand: ``main`` adds its parser from this record and dispatches to ``run``."""

    name: str
    """The subcommand, ``navrl NAME``."""
    help: str
    """The one line ``navrl --help`` lists it with."""
    run: Callable[[argparse.Namespace], int]
    """The handler: the parsed arguments -> the exit status (a ``ValueError`` is bad input: ``main`` prints
    it in one line and exits 2; an ``OSError`` exits 1). It imports what it needs itself, so that the
    command line starts fast."""
    arguments: Callable[[argparse.ArgumentParser], None] | None = None
    """Adds the subcommand's arguments to its parser (default: it takes none)."""
    description: str | None = None
    """The text ``navrl NAME --help`` opens with (default: none)."""


def writable_folder(path: Path, flag: str = "--out") -> None:
    """``ValueError`` unless ``path`` is a folder navrl can write to, or can be created as one (checked
    before any work: a result that cannot be saved is found before hours of training)."""
    if path.exists() and not path.is_dir():
        raise ValueError(f"{flag} {path} is a file, not a folder")
    probe = path
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise ValueError(f"{flag} {path} lies under {probe}, which is a file, not a folder")
    try:
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as err:
        raise ValueError(f"{flag} {path}: cannot write in {probe} ({err.strerror or err})") from None
