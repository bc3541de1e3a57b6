"""This machine's speed against the one rlcore's cost models were measured on.

The cost models (rlcore.budgets) hold constants measured on the project's server by
bench/bench_budgets.py and bench/bench_estimates.py, which print each estimate beside the
measured time: the absolute figures are checked there.  A test run on a machine several times
faster (or with a clock that runs slower) than that server would find every estimate several
times pessimistic, which refuses early, never late, and says nothing about the models' shape.
So the timed tests compare each estimate with its measurement *relative to this machine's
speed*: the geometric mean, over the representations' benchmark cases, of measured over
estimated seconds, by the clock the test uses.  A model that is off by more than its stated
factor against the others still fails.
"""

from __future__ import annotations

import math
import time
from functools import lru_cache

from threadpoolctl import threadpool_limits

import rlcore
from rlcore import budgets

# Small enough for the suite; big enough that each of these takes more than budgets.INSTANT.
MEASURED = [("sr", 20, 10, {}), ("graphwave", 24, 10, {}), ("node2vec", 12, 10, {}),
            ("state2vec", 8, 10, {"num_walks": 60}), ("vgae", 12, 10, {}), ("struc2vec", 8, 5, {}),
            ("pvf", 24, 20, {}), ("krylov", 16, 10, {})]
CLOCKS = {"cpu": time.process_time, "wall": time.perf_counter}


def room(side: int) -> rlcore.FiniteMDP:
    rows = (["#" * (side + 2)] + ["#" + "." * side + "#"] * (side - 1) + ["#" + "." * (side - 1) + "G#"]
            + ["#" * (side + 2)])
    return rlcore.maze_to_mdp(rlcore.parse_maze("\n".join(rows)), rlcore.GridDynamics())


@lru_cache(maxsize=None)
def measured_case(k: int, clock: str) -> tuple[float, float]:
    """``(seconds, estimate)`` of MEASURED[k]: one build (one BLAS thread, after a warm-up), best of two."""
    method, side, dim, params = MEASURED[k]
    mdp = room(side)
    spec = rlcore.FeatureSpec.of(method, dim, **params)
    now = CLOCKS[clock]
    with threadpool_limits(limits=1, user_api="blas"):
        rlcore.compute_features(room(4), rlcore.FeatureSpec.of(method, 2))
        runs = []
        for _ in range(2):
            start = now()
            rlcore.compute_features(mdp, spec)
            runs.append(now() - start)
    return min(runs), budgets.feature_seconds(method, mdp.n_states, dim, spec.kwargs)


@lru_cache(maxsize=None)
def speed(clock: str = "cpu") -> float:
    """Measured over estimated seconds, the geometric mean over MEASURED (1 on the models' server)."""
    ratios = [s / e for s, e in (measured_case(k, clock) for k in range(len(MEASURED)))]
    return math.exp(sum(math.log(r) for r in ratios) / len(ratios))
