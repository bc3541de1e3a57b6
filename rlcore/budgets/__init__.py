"""Work estimates before work, all cost models in one place: the seconds a representation takes,
from its inputs alone (this module), a GRPI run's (:mod:`rlcore.budgets.grpi`) and a study's
(:mod:`rlcore.budgets.studies`), and the budgets they are held to (the app's one request, the CLI's
one command).

A request of the app may hold the server for at most :data:`BUDGET_SECONDS` (README,
"Size limits").  :func:`feature_seconds` estimates the CPU seconds (one core, one BLAS
thread, as the app runs) of ``compute_features(mdp, FeatureSpec(method, dim, ...))``
from the number of states, the dimension and the method's hyperparameters, by a cost
model per method: the term that dominates its algorithm, times a constant measured by
``bench/bench_budgets.py`` (which prints each estimate beside the measured time; node2vec's, per
skip-gram engine, by ``bench/bench_estimates.py --only node2vec``).

=========  ==================================================================
method     cost model (``S`` states, ``d`` dimensions)
=========  ==================================================================
pvf        dense ``eigh`` ``S^3`` up to 600 states, then ARPACK shift-invert
           (a sparse LU, ``~S^1.5``, and ``d`` solves per restart)
sr         dense ``Psi`` (``S^3``) up to 2,000 states, then sparse solves
           inside ``svds`` (``d`` of them per restart)
graphwave  dense ``eigh`` ``S^3`` up to 1,500 states, then a Chebyshev heat
           kernel on ``S`` columns (``S^2`` per term)
krylov,    ``d`` sparse products and a Gram-Schmidt (``S d^2``)
bebf
node2vec   walks ``S x num_walks x walk_length`` tokens; engine ``counts``: their
           pair counts (``tokens x window``), then ``steps`` full-batch steps over
           the distinct pairs and ``S x 64`` shared negatives (``x d`` each);
           engine ``gensim``: ``epochs x (window + negative)`` pairs per token
state2vec  ``num_walks x walk_length`` samples, ``samples x epochs`` passes
struc2vec  structural distances between every pair of states per layer
           (``S^2 x layers``) plus node2vec-like walks
vgae       dense decoder: ``S^2 x (d + hidden)`` per epoch
netmf      sparse products of the walk matrix and a truncated SVD, ``~S x d``
           (the window adds little)
=========  ==================================================================

Constants are on the high side of the measurements (so a refusal is never wrong by
much on the generous side), and the models are meant to within a factor of
:data:`ACCURACY` at the sizes measured; past them they extrapolate the dominant term.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping

from ..errors import InputError

#: Longest one request may hold the server (seconds; README, "Size limits").
BUDGET_SECONDS = 10.0
#: Estimates agree with the measured seconds within this factor at the benchmark's sizes
#: (``bench/bench_budgets.py``; tests/test_budgets.py checks it on small mazes).
ACCURACY = 3.0
#: Below this many seconds a computation counts as instant: estimate and measurement are
#: compared from here up (a call's own overhead varies more than its work).
INSTANT = 0.05


def _dense_eigh(S: int) -> float:
    return 7e-10 * S ** 3


def _pvf(S, d, p):
    if S <= 600:
        return 0.002 + _dense_eigh(S)
    return 0.01 + 4e-7 * S ** 1.5 * (1 + d / 10)


def _sr(S, d, p):
    if p.get("estimate", "exact") != "exact":   # from samples: the sampled walks, then the same reduction
        return _sr(S, d, {}) + 2e-6 * p.get("sample_walks", 100) * p.get("sample_steps", 100)
    if S <= 2000:
        return 0.002 + 1.1e-9 * S ** 3
    return 0.05 + 1.2e-6 * S ** 1.5 * (1 + d / 20)


def _graphwave(S, d, p):
    if S <= 1500:
        return 0.005 + 7e-10 * S ** 3
    return 0.1 + 2.5e-7 * S ** 2


def _krylov(S, d, p):
    return 0.002 + 2e-7 * S * d + 5e-9 * S * d * d


def distinct_pairs(S: int, num_walks: int, walk_length: int, window: int) -> float:
    """Distinct ``(i, j)`` of the walks' pair counts, estimated: a node meets at most
    ``2 x reach`` contexts per occurrence (``reach = min(window, walk_length / 2)``) and, on
    the mazes' grids with q = 4 walks, ~7 distinct ones per step of reach (measured on the
    three-room: 20.5 a node at window 3, 32 at window 10 with walks of 10, 71 with walks of 80)."""
    reach = max(min(window, walk_length / 2), 0.5)
    return S * min(2 * reach * num_walks * walk_length, 7 * reach, S)


def _node2vec(S, d, p):
    if p.get("corpus", "graph") == "samples":     # the samples' trajectories: ~sample_walks walks of sample_steps
        p = {**p, "num_walks": p.get("sample_walks", 100) / max(S, 1), "walk_length": p.get("sample_steps", 100) + 1}
    tokens = S * p.get("num_walks", 10) * p.get("walk_length", 10)
    if p.get("engine", "counts") == "counts":
        pairs = distinct_pairs(S, p.get("num_walks", 10), p.get("walk_length", 10), p.get("window", 3))
        # A step: Python's overhead, then gathers and sparse products over the pairs, BLAS over the negatives.
        per_step = 1e-4 + (4e-9 * pairs + 1.2e-9 * 64 * S) * (d + 2)
        return 0.03 + tokens * (5e-8 + 3e-8 * p.get("window", 3)) + p.get("steps", 200) * per_step
    pairs = p.get("epochs", 10) * (p.get("window", 3) + p.get("negative", 5))
    # Per token, the cost grows with S up to ~1,000 states (the embedding table leaves the cache).
    return 0.03 + 5.4e-7 * tokens * pairs * S / (S + 200)


def _state2vec(S, d, p):
    n = p.get("num_walks", 300) * p.get("walk_length", 100)
    passes = p.get("samples", 5) * p.get("epochs", 5)
    # Quiet (15 Dec, load 0.5): 0.09-0.76 s CPU on rooms of 57-104 states, ~0.45 us a sample-pass at d = 10.
    return 0.02 + 5.5e-7 * n * passes * (1 + d / 25) + 2e-6 * S * d


def _struc2vec(S, d, p):
    walks = _node2vec(S, d, {**p, "window": p.get("window", 10), "epochs": p.get("epochs", 5),
                             "walk_length": p.get("walk_length", 80)})
    return 0.2 + 2e-5 * S * S * p.get("layers", 6) + walks


def _vgae(S, d, p):
    return 0.05 + 1.4e-7 * S * S * p.get("epochs", 200) * (d + p.get("hidden", 32)) / 40


def _netmf(S, d, p):
    # Measured on the three-room (4,514 states, one BLAS thread): 0.19 / 0.52 / 1.99 s CPU at
    # d = 10 / 64 / 200 with window 3; window 10 adds ~25%.
    return 0.1 + 3e-6 * S * d * (1 + p.get("window", 3) / 30)


COSTS = {"pvf": _pvf, "netmf": _netmf, "sr": _sr, "graphwave": _graphwave, "krylov": _krylov, "bebf": _krylov,
         "node2vec": _node2vec, "state2vec": _state2vec, "struc2vec": _struc2vec, "vgae": _vgae,
         "onehot": lambda S, d, p: 6e-9 * S * d, "random": lambda S, d, p: 2e-8 * S * d}


def _sampling(S: int, params: Mapping) -> float:
    """An estimated graph (``graph = "estimated"``): its random walks first."""
    if params.get("graph") != "estimated":
        return 0.0
    return 2e-6 * params.get("sample_walks", 100) * params.get("sample_steps", 100)


def feature_seconds(method: str, n_states: int, dim: int, params: Mapping | None = None) -> float:
    """Estimated CPU seconds of one ``compute_features`` call (see the module's table).

    A method without a model here (a plugin) is estimated at ``1 ms x S x d``, generous
    for anything linear in the states.
    """
    params = dict(params or {})
    cost = COSTS.get(method, lambda S, d, p: 1e-3 * S * d)
    return float(cost(int(n_states), int(dim), params) + _sampling(n_states, params))


@dataclass(frozen=True)
class WorkEstimate:
    """Estimated seconds in all (``seconds``) and per method (``by_method``, in order)."""

    seconds: float
    by_method: tuple[tuple[str, float], ...]

    @property
    def within_budget(self) -> bool:
        return self.seconds <= BUDGET_SECONDS

    def describe(self, labels: Mapping[str, str] | None = None) -> str:
        labels = labels or {}
        return ", ".join(f"{labels.get(m, m)} {s:.0f} s" if s >= 1 else f"{labels.get(m, m)} {s:.1g} s"
                         for m, s in self.by_method)


def work_seconds(n_states: int, builds: Iterable[tuple[str, int, Mapping]]) -> WorkEstimate:
    """The estimate of a list of builds ``(method, dim, params)``: the sum over methods and
    dimensions of :func:`feature_seconds` (an MSE curve: one build per point, a nested
    basis one build at its largest dimension)."""
    by_method: dict[str, float] = {}
    for method, dim, params in builds:
        by_method[method] = by_method.get(method, 0.0) + feature_seconds(method, n_states, dim, params)
    return WorkEstimate(sum(by_method.values()), tuple(by_method.items()))


# --- The command line's budget -----------------------------------------------------------
#: The CLI's budget of one command, checked on an estimate before the work starts: the README's
#: 1 GB per request, and 10 minutes (a command is a batch job, not a server worker held for 10 s).
BUDGET_BYTES = 2**30
CLI_BUDGET_SECONDS = 600.0


def check_budget(what: str, seconds: float, memory: float, advice: str) -> None:
    """InputError, with the estimate, when ``seconds`` or ``memory`` (bytes) is over the budget."""
    if seconds <= CLI_BUDGET_SECONDS and memory <= BUDGET_BYTES:
        return
    raise InputError(f"{what} would take about {_seconds(seconds)} and {_bytes(memory)}, over the CLI's budget "
                     f"of {CLI_BUDGET_SECONDS / 60:g} minutes and {_bytes(BUDGET_BYTES)}: {advice}.")


def _seconds(seconds: float) -> str:
    return f"{seconds:,.0f} s" if seconds < 3600 else f"{seconds / 3600:,.0f} hours"


def _bytes(memory: float) -> str:
    return f"{memory / 2**20:,.0f} MB" if memory < 2**30 else f"{memory / 2**30:,.1f} GB"
