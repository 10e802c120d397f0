"""Batched numba kernels that stay cheap on small batches.

A ``parallel=True`` numba function wakes its thread pool on every call, which costs tens of
microseconds: more than the work itself for a single robot or for the few rows reset in a step.
:func:`batch_kernel` compiles a kernel twice, serial and parallel, and calls the parallel build
only for batches of at least ``min_parallel`` rows. Both builds run the same arithmetic per row,
so a row gets bit-identical results whatever the batch size (the per-row seed rule relies on it).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray


class BatchKernel:
    """A serial and a parallel build of one kernel, chosen by the length of argument ``rows_arg``."""

    def __init__(self, fn: Callable[..., Any], rows_arg: str, min_parallel: int) -> None:
        self.__doc__ = fn.__doc__
        self.__name__ = fn.__name__
        self.__wrapped__ = fn
        self.serial = nb.njit(cache=True)(fn)
        self.parallel = nb.njit(cache=True, parallel=True)(fn)
        self._rows_index = list(inspect.signature(fn).parameters).index(rows_arg)
        self.min_parallel = min_parallel

    def __call__(self, *args: Any) -> Any:
        kernel = self.parallel if len(args[self._rows_index]) >= self.min_parallel else self.serial
        return kernel(*args)


def batch_kernel(rows_arg: str, min_parallel: int = 128) -> Callable[[Callable[..., Any]], BatchKernel]:
    """Decorator: compile ``fn`` (whose loop over rows is an ``nb.prange``) serial and parallel."""

    def wrap(fn: Callable[..., Any]) -> BatchKernel:
        return BatchKernel(fn, rows_arg, min_parallel)

    return wrap


def columns(*values: NDArray[np.float64]) -> NDArray[np.float64]:
    """``np.stack(values, axis=1)`` of equally long float64 vectors, in a new array, without
    ``np.stack``'s few microseconds of overhead (most of a small batch's robot step)."""
    out = np.empty((len(values[0]), len(values)))
    for j, v in enumerate(values):
        out[:, j] = v
    return out


def clip(x: NDArray[np.float64], low: Any, high: Any) -> NDArray[np.float64]:
    """``np.clip(x, low, high)`` (NaN stays NaN, the same numbers) as two ufunc calls, without its wrapper's cost."""
    return np.minimum(np.maximum(x, low), high)
