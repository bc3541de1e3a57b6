"""How long one GRPI run and its evaluation take on this server (thesis Alg. 1, §4.3.1).

The Control page refuses, before it starts, a run estimated over its budget of
:data:`rlcore.budgets.BUDGET_SECONDS`, and ``rlcore export`` refuses the page's views by
the same estimate (its sweep against the page's budgets, a single run against the
CLI's).  Calibrated on four-room / two-room / three-room with one BLAS thread on a loaded
2-core server and deliberately on the high side; ``bench/bench_control_page.py`` prints
the estimate beside measured runs.
"""

from __future__ import annotations

from ..mdp import FiniteMDP
from .features import resolve_construction
from .grpi import GRPIConfig


def solve_seconds(mdp: FiniteMDP) -> float:
    """The exact optimal policy (policy iteration, :func:`rlcore.optimal_values`) that the
    page compares against: about 36 s on the 4,514-state three-room here, under a second
    on open grids of 1,800 cells; quadratic in the states from the three-room, so on the
    high side for open mazes."""
    return 1.8e-6 * mdp.n_states ** 2


def _dense(S: int) -> float:
    """A dense eigendecomposition of the S x S Laplacian (used up to 1,500 states)."""
    return 2e-9 * min(S, 1500) ** 3


def _embedding_seconds(method: str, S: int, n: int, dim: int, params: dict) -> float:
    """Seconds to learn ``method``'s features on ``S`` states from ``n`` samples."""
    if method in ("onehot", "random"):
        return 0.0
    if method in ("krylov", "bebf"):
        return 1e-4 * S * dim
    if method == "pvf":
        return _dense(S) + 2e-4 * S
    if method == "sr":
        return _dense(S) + 3e-4 * S
    if method == "graphwave":  # dense below 1,500 states, a Chebyshev expansion (S^2 terms) above
        return 0.05 + _dense(S) + (1.5e-5 * S * S if S > 1500 else 0.0)
    if method == "node2vec":   # gensim's skip-gram over S x num_walks walks of walk_length
        return 1.0 + 1e-5 * S * params["num_walks"] * params["walk_length"] * params["epochs"]
    if method == "state2vec":  # skip-gram on the samples' state-action pairs
        return 1.5 + 1.5e-4 * n * params["samples"] * params["epochs"] / 25
    if method == "struc2vec":  # structural distances between every pair of states, per layer
        return 2.0 + 2.5e-4 * S * S * params["layers"] / 6
    if method == "vgae":       # dense S x S decoder, every epoch
        return 0.3 + 5e-7 * S * S * params["epochs"]
    return 1e-3 * S * dim      # a method registered later: a generous guess


def grpi_seconds(mdp: FiniteMDP, config: GRPIConfig, embedding: bool = True) -> float:
    """A rough upper estimate of one GRPI run plus its evaluation on this server.

    Collection and the sample table grow with ``N x T``; LSPI's ``max_iterations``
    LSTDQ solves cost ``rows x k^2 + k^3`` (``k = A d`` for block features, ``d`` for
    state2vec's, ``rows`` the distinct transitions); the evaluation is ``3 x 100``
    sparse products plus :func:`solve_seconds` (``steps_to_goal`` solves the MDP for the
    optimal figure); the embedding is per method.  ``embedding=False`` leaves it out
    (features given, as for each task of §5.4).
    """
    S, A = mdp.n_states, mdp.n_actions
    n = config.num_walks * config.walk_length
    k = config.dim if resolve_construction(config.method, config.construction) == "embedding" else A * config.dim
    if config.method == "onehot":
        k = A * S
    rows = min(n, 3 * S * A)
    lspi = config.max_iterations * (rows * k * k + k ** 3) / 5e9
    params = {**_method_defaults(config.method), **config.kwargs}
    embed = _embedding_seconds(config.method, S, n, config.dim, params) if embedding else 0.0
    return 0.1 + 1.2e-5 * n + lspi + 1e-6 * S * A * 300 + solve_seconds(mdp) + embed


def _method_defaults(method: str) -> dict:
    from ..representations import get_method

    return get_method(method).defaults()
