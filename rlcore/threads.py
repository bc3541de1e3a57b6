"""How many BLAS threads a dense computation gets: one policy for the library, the CLI and the app.

A problem of order ``n`` (the side of the matrix that is factorised or multiplied: the
number of states for features and eigenproblems, the number of features for LSTD's
solves) runs on one BLAS thread when ``n < POOL_FROM`` and on the whole pool otherwise.
Below that size the pool gains little even on an idle machine, and on a busy one (the app's
server, shared by sessions and by other users' processes) its threads wait for each other far
longer than they compute: one thread is the robust choice.  Above it the arithmetic grows as
``n^3`` and more cores shorten it.  ``bench/bench_startup.py`` prints both thread counts side
by side at several sizes.

Use ``with blas_threads(n): ...`` around the computation, or ``@on_states`` on a function of
an MDP whose dense work is of order ``mdp.n_states``; nested uses restore the outer limit on
exit.
"""

from __future__ import annotations

import contextlib
import os
import sys
from functools import lru_cache, wraps

#: Order from which a dense problem gets the whole BLAS pool: where an eigendecomposition takes
#: about a second on one thread.  Below it the pool's gain on an idle machine is small and its loss
#: on a busy one large (bench/bench_startup.py prints both at several sizes).
POOL_FROM = 2000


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


def on_states(function):
    """``function(mdp, ...)`` run under :func:`blas_threads` ``(mdp.n_states)``: for the dense
    ``S x S`` solves and inverses of an MDP's closed forms."""
    @wraps(function)
    def sized(mdp, *args, **kwargs):
        with blas_threads(mdp.n_states):
            return function(mdp, *args, **kwargs)
    return sized
