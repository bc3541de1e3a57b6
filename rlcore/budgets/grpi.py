"""How long one GRPI run and its evaluation take on this server (thesis Alg. 1, §4.3.1).

The Control page refuses, before it starts, a run estimated over its budget of
:data:`rlcore.budgets.BUDGET_SECONDS`, and ``rlcore export`` refuses the page's views by
the same estimate (its sweep against the page's budgets, a single run against the
CLI's).  The representation's part is :func:`rlcore.budgets.feature_seconds`, the model the
Representations page uses (within 3x of measured CPU time, ``bench/bench_budgets.py``).
The rest was measured part by part with one BLAS thread on this 2-core server (four-room
and an open 40 x 40 grid, 10^4 to 10^6 samples): collecting 0.2-0.45 us a sample, the
sample table (distinct transitions, ``np.unique`` over all samples) 0.7-1.3 us, an LSTDQ
solve ``rows x k^2 + k^3`` at 1.4-2.7e10 a second for k >= 120, the evaluation ~0.02-0.04 s.
Each term here is 1.3-4x that (the evaluation's up to 10x on an open grid); the whole
estimate 1.7-10x the measured runs, and 1.0x on one struc2vec run, whose embedding is
:func:`~rlcore.budgets.feature_seconds`'s.  The exact optimal policy (:func:`solve_seconds`) is
not part of a run: the page solves each maze once (and refuses mazes where that is too slow)
and passes it to :func:`rlcore.control.learned.run_grpi`.
``bench/bench_control_page.py`` prints the estimate beside measured runs.
"""

from __future__ import annotations

from ..mdp import FiniteMDP
from ..control.features import resolve_construction
from ..control.grpi import GRPIConfig


def solve_seconds(mdp: FiniteMDP) -> float:
    """The exact optimal policy (policy iteration, :func:`rlcore.optimal_values`) that the
    page compares against: about 36 s on the 4,514-state three-room here, under a second
    on open grids of 1,800 cells; quadratic in the states from the three-room, so on the
    high side for open mazes."""
    return 1.8e-6 * mdp.n_states ** 2


#: Seconds of a run whatever its size; per sample (collection, the sample table, the visit
#: counts); an LSTDQ solve's flops a second, and its overhead; the evaluation per state-action
#: (``3 x HORIZON`` sparse products and the rollouts).
BASE_SECONDS, SAMPLE_SECONDS = 0.05, 4e-6
SOLVE_FLOPS, SOLVE_OVERHEAD = 1e10, 2e-3
EVALUATION_SECONDS = 2e-7 * 300


def grpi_seconds(mdp: FiniteMDP, config: GRPIConfig, embedding: bool = True) -> float:
    """An upper estimate of one GRPI run plus its evaluation on this server, given the
    optimal policy (module docstring).

    Collection and the sample table grow with ``N x T``; LSPI's ``max_iterations``
    LSTDQ solves cost ``rows x k^2 + k^3`` (``k = A d`` for block features, ``d`` for
    state2vec's, ``rows`` the distinct transitions, at most ``min(N x T, 3 S A)``); the
    evaluation grows with ``S A``; the embedding is :func:`rlcore.budgets.feature_seconds`
    on the graph GRPI gives it (estimated from the ``N x T`` samples, or the true one) and,
    for a method that learns from the samples themselves (state2vec), on those samples.
    ``embedding=False`` leaves it out (features given, as for each task of §5.4).
    """
    S, A = mdp.n_states, mdp.n_actions
    n = config.num_walks * config.walk_length
    k = config.dim if resolve_construction(config.method, config.construction) == "embedding" else A * config.dim
    if config.method == "onehot":
        k = A * S
    rows = min(n, 3 * S * A)
    lspi = config.max_iterations * ((rows * k * k + k ** 3) / SOLVE_FLOPS + SOLVE_OVERHEAD)
    embed = _embedding_seconds(config, S) if embedding else 0.0
    return BASE_SECONDS + SAMPLE_SECONDS * n + lspi + EVALUATION_SECONDS * S * A + embed


def _embedding_seconds(config: GRPIConfig, S: int) -> float:
    from . import feature_seconds
    from ..representations import get_method

    method = get_method(config.method)
    params = {**method.defaults(), **config.kwargs, "graph": config.graph, "sample_walks": config.num_walks,
              "sample_steps": config.walk_length}
    if method.uses_data:              # it trains on GRPI's own samples, not on walks of its own
        params.update(num_walks=config.num_walks, walk_length=config.walk_length)
    return feature_seconds(config.method, S, config.dim, params)
