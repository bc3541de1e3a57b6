"""One runner for every sweep (methods x dimensions x seeds, hyperparameter grids).

``run_sweep(task, configs)`` evaluates ``task(**config)`` for each config through
``joblib.Parallel``.  The backend is joblib's choice by default (sequential unless a
``joblib.parallel_config`` says otherwise); wrapping a call in
``joblib.parallel_config(backend="dask")`` with a ``dask.distributed.Client`` open (or
``"ray"``, after registering it) sends the same sweep to a cluster without code changes
(tests/test_sweep_dask.py: two worker processes, the same numbers bit for bit).  Tasks
must be module-level functions of plain arguments (picklable) and take their seed as an
argument, so results do not depend on which worker ran them.
"""

from __future__ import annotations

import itertools
from typing import Any, Callable, Iterable

from . import _lazy as lazy

Parallel = lazy.function("joblib", "Parallel")
delayed = lazy.function("joblib", "delayed")


def grid(**axes: Iterable) -> list[dict[str, Any]]:
    """Cartesian product of named axes as a list of dicts, in row-major order."""
    names = list(axes)
    return [dict(zip(names, values)) for values in itertools.product(*(list(axes[n]) for n in names))]


def run_sweep(task: Callable[..., Any], configs: list[dict[str, Any]], n_jobs: int | None = None,
              progress: Callable[[int, int], None] | None = None,
              cost: Callable[[dict[str, Any]], float] | None = None) -> list[Any]:
    """``[task(**c) for c in configs]``, in order, through joblib.

    ``n_jobs=None`` leaves the number of workers to the enclosing ``joblib.parallel_config``
    (one, sequential, outside any).  ``progress(done, total)`` is called as results arrive
    (results are still returned in the order of ``configs``).  ``cost(config)``, when given,
    estimates a task's relative cost: tasks are handed to the workers most expensive first
    (longest-processing-time order), so one long task left for the end does not keep a
    worker busy while the others idle.  The order of the results and the numbers do not
    change (every task takes its own seed).
    """
    total = len(configs)
    order = list(range(total)) if cost is None else sorted(range(total), key=lambda i: -cost(configs[i]))
    results: list[Any] = [None] * total
    parallel = Parallel(n_jobs=n_jobs, return_as="generator")
    for done, (i, result) in enumerate(zip(order, parallel(delayed(task)(**configs[i]) for i in order)), start=1):
        results[i] = result
        if progress is not None:
            progress(done, total)
    return results
