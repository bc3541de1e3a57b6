"""One runner for every sweep (methods x dimensions x seeds, hyperparameter grids, deep runs).

``run_sweep(task, configs)`` evaluates ``task(**config)`` for each config through
``joblib.Parallel``.  The backend is joblib's choice by default (sequential unless a
``joblib.parallel_config`` says otherwise); wrapping a call in
``joblib.parallel_config(backend="dask")`` with a ``dask.distributed.Client`` open (or
``"ray"``, after registering it) sends the same sweep to a cluster without code changes
(tests/test_sweep_dask.py: two worker processes, the same numbers bit for bit).  Tasks
must be module-level functions of plain arguments (picklable) and take their seed as an
argument, so results do not depend on which worker ran them.

:func:`workers` is the command line's way in (``rlcore reproduce --jobs N`` / ``--dask
ADDRESS``): inside it every ``run_sweep`` of a study runs on the chosen workers, whatever
``n_jobs`` the study asks for, and draws a progress bar on stderr when asked.
"""

from __future__ import annotations

import contextlib
import contextvars
import itertools
import os
import sys
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Iterator

from . import _lazy as lazy
from .errors import InputError

Parallel = lazy.function("joblib", "Parallel")
delayed = lazy.function("joblib", "delayed")
parallel_config = lazy.function("joblib", "parallel_config")


@dataclass(frozen=True)
class Workers:
    """Where the sweeps of one command run: ``jobs`` local processes, or the workers of the
    ``dask.distributed`` scheduler at ``dask``; ``progress``: a bar on stderr for each sweep."""

    jobs: int | None = None
    dask: str | None = None
    progress: bool = False

    def __post_init__(self):
        if self.jobs is not None and self.dask is not None:
            raise InputError("Give --jobs or --dask, not both.")
        if self.jobs is not None and not 1 <= self.jobs <= 1024:
            raise InputError(f"--jobs must be between 1 and 1024, got {self.jobs}.")
        if self.dask is not None and not self.dask.strip():
            raise InputError("--dask needs the scheduler's address, e.g. tcp://127.0.0.1:8786.")

    @property
    def n_jobs(self) -> int:
        return -1 if self.dask is not None else (self.jobs or 1)    # -1 on Dask: all its workers


_ACTIVE: contextvars.ContextVar[Workers | None] = contextvars.ContextVar("rlcore_sweep_workers", default=None)


def _dask_client(address: str, timeout: float):
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--dask needs dask.distributed: pip install 'rlcore[cluster]'.") from None
    try:
        return Client(address, timeout=timeout, set_as_default=True)
    except (OSError, TimeoutError, ValueError, TypeError) as err:
        raise InputError(f"Cannot reach the Dask scheduler at {address}: {err}".rstrip(".") + ".") from None


@contextlib.contextmanager
def workers(settings: Workers, connect_timeout: float = 10.0) -> Iterator[Workers]:
    """Every :func:`run_sweep` inside runs on ``settings``'s workers (a Dask client is opened
    for the block and closed after it).  A task's error reaches the caller as it was raised."""
    with contextlib.ExitStack() as stack:
        if settings.dask is not None:
            stack.enter_context(_dask_client(settings.dask, connect_timeout))
            stack.enter_context(parallel_config(backend="dask"))
        elif settings.n_jobs > 1:
            stack.enter_context(parallel_config(backend="loky", n_jobs=settings.n_jobs))
        token = _ACTIVE.set(settings)
        stack.callback(_ACTIVE.reset, token)
        try:
            yield settings
        except Exception as err:
            if settings.dask is None or not _from_dask(err):
                raise
            raise InputError(f"The Dask cluster at {settings.dask} failed the run ({type(err).__name__}: "
                             f"{str(err).splitlines()[0] if str(err) else 'no message'}); nothing was written.") from None


def _from_dask(err: BaseException) -> bool:
    """An error of the cluster (a task lost with its workers too often, the scheduler gone), not of a task."""
    import concurrent.futures
    return type(err).__module__.split(".")[0] in ("distributed", "dask", "tornado") or isinstance(
        err, (concurrent.futures.CancelledError, TimeoutError, ConnectionError))


def _progress_bar(task: Callable, total: int):
    """tqdm's bar on stderr (counts, elapsed, ETA), named after the task, as wide as the terminal
    (80 x 24 where it gives no size, as a fresh pseudo-terminal does: tqdm would draw nothing)."""
    from tqdm import tqdm
    try:
        size = os.get_terminal_size(sys.stderr.fileno())
    except (OSError, ValueError):
        size = os.terminal_size((0, 0))
    return tqdm(total=total, desc=getattr(task, "__name__", "sweep"), file=sys.stderr, unit="run",
                ncols=size.columns or 80, nrows=size.lines or 24, mininterval=0.2)


def grid(**axes: Iterable) -> list[dict[str, Any]]:
    """Cartesian product of named axes as a list of dicts, in row-major order."""
    names = list(axes)
    return [dict(zip(names, values)) for values in itertools.product(*(list(axes[n]) for n in names))]


def run_sweep(task: Callable[..., Any], configs: list[dict[str, Any]], n_jobs: int | None = None,
              progress: Callable[[int, int], None] | None = None,
              cost: Callable[[dict[str, Any]], float] | None = None) -> list[Any]:
    """``[task(**c) for c in configs]``, in order, through joblib.

    ``n_jobs=None`` leaves the number of workers to the enclosing ``joblib.parallel_config``
    (one, sequential, outside any); inside :func:`workers` the command line's choice replaces
    ``n_jobs``.  ``progress(done, total)`` is called as results arrive
    (results are still returned in the order of ``configs``).  ``cost(config)``, when given,
    estimates a task's relative cost: tasks are handed to the workers most expensive first
    (longest-processing-time order), so one long task left for the end does not keep a
    worker busy while the others idle.  The order of the results and the numbers do not
    change (every task takes its own seed).
    """
    total = len(configs)
    order = list(range(total)) if cost is None else sorted(range(total), key=lambda i: -cost(configs[i]))
    results: list[Any] = [None] * total
    active = _ACTIVE.get()
    if active is not None:
        n_jobs = active.n_jobs
    with contextlib.ExitStack() as stack:
        bar = stack.enter_context(_progress_bar(task, total)) if active is not None and active.progress else None
        parallel = Parallel(n_jobs=n_jobs, return_as="generator")
        for done, (i, result) in enumerate(zip(order, parallel(delayed(task)(**configs[i]) for i in order)), start=1):
            results[i] = result
            if bar is not None:
                bar.update(1)
            if progress is not None:
                progress(done, total)
    return results
