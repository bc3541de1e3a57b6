"""How many BLAS threads a dense computation gets: one policy for the library, the CLI and the app.

A problem of order ``n`` (the side of the matrix that is factorised or multiplied: the
number of states for features and eigenproblems, the number of features for LSTD's
solves) runs on one BLAS thread when ``n < POOL_FROM`` and on the whole pool otherwise.
Below that size a pool of threads synchronises for longer than it computes, and on a busy
2-core machine far longer (issue 27: the dense eigensolver of a sub-600-state Laplacian
37 ms with OpenBLAS's default pool against 1.8 ms on one thread; an LSPI iteration 16 ms
against 5 ms); above it the arithmetic dominates and more cores shorten it.

Use ``with blas_threads(n): ...`` around the computation; nested uses restore the outer
limit on exit.  ``bench/bench_startup.py`` prints the two eigensolver timings side by side.
"""

from __future__ import annotations

import contextlib
import os
import sys
from functools import lru_cache

#: Order from which a dense problem gets the whole BLAS pool: PVF's dense/sparse eigensolver
#: boundary (rlcore.representations.pvf.DENSE_LIMIT), below which every dense problem the app
#: solves sits.
POOL_FROM = 600


def threads_for(order: int) -> int:
    """BLAS threads for a problem of order ``order``: 1 below :data:`POOL_FROM`, else every core."""
    return 1 if order < POOL_FROM else (os.cpu_count() or 1)


@lru_cache(maxsize=None)
def _controller(scipy_loaded: bool):
    """threadpoolctl's view of the loaded BLAS libraries (SciPy's own OpenBLAS joins once
    SciPy is imported), built once: building it scans the process (~0.4 ms), limiting through it ~6 us."""
    from threadpoolctl import ThreadpoolController
    return ThreadpoolController()


def blas_threads(order: int) -> contextlib.AbstractContextManager:
    """A context in which BLAS uses :func:`threads_for` ``(order)`` threads."""
    controller = _controller("scipy.linalg" in sys.modules)
    return controller.limit(limits=threads_for(order), user_api="blas")
