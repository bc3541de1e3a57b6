"""Cached wrappers of the Control page: GRPI (thesis Alg. 1, §4.3), its evaluation
(§4.3.1 step 4), the Fig 4.8 sweep and the multi-task runs of §5.4.

As in :mod:`pages._ui`, every cached function takes only hashable arguments (an
:class:`~pages._ui.EnvChoice`, a :class:`~rlcore.GRPIConfig`, a seed, a start state, a
maze layout and its tasks), so a rerun with the same inputs costs nothing.  The
estimate :func:`estimate_seconds` lets the page refuse, before it starts, a run that
would hold the server longer than :data:`BUDGET_SECONDS` without progress.
"""

from __future__ import annotations

import numpy as np
import streamlit as st

from pages import _cache, _ui
from rlcore import FiniteMDP, InputError
from rlcore.control import HORIZON, GRPIConfig
from rlcore.control import learned, steps_sweep
from rlcore.control.features import resolve_construction
from rlcore.control.learned import Learned, run_grpi

#: Longest a single computation may hold the server without reporting progress (seconds).
BUDGET_SECONDS = 10.0


def unusable(mdp: FiniteMDP) -> str | None:
    """Why GRPI's steps to the goal cannot be shown on ``mdp`` (None when they can)."""
    if mdp.grid_shape is None or not mdp.action_deltas:
        return ("GRPI is shown on mazes: this environment is a graph without a grid, so there is no map to "
                "draw a policy on. Pick a maze preset or draw a maze in the sidebar.")
    if not mdp.terminal.any():
        return "This environment has no goal cell (G): steps to the goal are undefined. Add a G to the maze."
    return None


# ---- the cost model (calibrated on four-room / two-room / three-room, one BLAS thread,
# a loaded 2-core server; deliberately on the high side) ----------------------------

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


def estimate_seconds(mdp: FiniteMDP, config: GRPIConfig, n_samples: int | None = None,
                     embedding: bool = True) -> float:
    """A rough upper estimate of one GRPI run plus its evaluation on this server.

    Collection and the sample table grow with ``N x T``; LSPI's ``max_iterations``
    LSTDQ solves cost ``rows x k^2 + k^3`` (``k = A d`` for block features, ``d`` for
    state2vec's, ``rows`` the distinct transitions); the evaluation is ``3 x 100``
    sparse products plus :func:`solve_seconds` (``steps_to_goal`` solves the MDP for the
    optimal figure); the embedding is per method.  ``n_samples`` overrides the samples
    the embedding learns from (the multi-task exploration walks); ``embedding=False``
    leaves it out (features given, as for each task of §5.4).
    """
    S, A = mdp.n_states, mdp.n_actions
    n = config.num_walks * config.walk_length
    k = config.dim if resolve_construction(config.method, config.construction) == "embedding" else A * config.dim
    if config.method == "onehot":
        k = A * S
    rows = min(n, 3 * S * A)
    lspi = config.max_iterations * (rows * k * k + k ** 3) / 5e9
    params = {**_method_defaults(config.method), **config.kwargs}
    embed = _embedding_seconds(config.method, S, n if n_samples is None else n_samples, config.dim, params) \
        if embedding else 0.0
    return 0.1 + 1.2e-5 * n + lspi + 1e-6 * S * A * 300 + solve_seconds(mdp) + embed


def _method_defaults(method: str) -> dict:
    from rlcore import get_method

    return get_method(method).defaults()


def check_budget(seconds: float, what: str) -> None:
    """InputError when ``seconds`` exceeds the budget, naming what to reduce."""
    if seconds > BUDGET_SECONDS:
        raise InputError(f"This {what} would take about {seconds:.0f} s, more than the page's "
                         f"{BUDGET_SECONDS:.0f} s limit: reduce N x T, d or the method's walk settings, "
                         f"or run it from the command line (python -m rlcore grpi).")


# ---- one GRPI run -------------------------------------------------------------------

def optimal_policy(choice: _ui.EnvChoice) -> np.ndarray:
    """:func:`rlcore.control.optimal_actions` from the app's cached greedy policy of ``V*``."""
    return np.argmax(_ui.greedy(choice, "optimal"), axis=1)


@_cache.bounded(64 * _cache.MB)
def learn(choice: _ui.EnvChoice, config: GRPIConfig, seed: int) -> Learned:
    """:func:`run_grpi` on the chosen environment, with a progress bar while it runs."""
    mdp = _ui.load(choice)[0]
    # Created inside the cached function, so a cache hit replays it and its final
    # empty() together: nothing is left on screen either way.
    bar = st.empty()
    try:
        return run_grpi(mdp, config, seed, optimal_policy(choice),
                        progress=lambda f, msg: bar.progress(min(max(f, 0.0), 1.0), text=msg))
    finally:
        bar.empty()


@_cache.bounded(8 * _cache.MB)
def rollout_path(choice: _ui.EnvChoice, config: GRPIConfig, seed: int, start: int,
                 horizon: int = HORIZON) -> np.ndarray:
    """:func:`rlcore.control.learned.rollout_path` of the learned greedy policy from ``start``."""
    return learned.rollout_path(_ui.load(choice)[0], learn(choice, config, seed).policy, seed, start, horizon)


# ---- Fig 4.8: a sweep over d ------------------------------------------------------

@_cache.bounded(4 * _cache.MB)
def exact_steps(choice: _ui.EnvChoice, config: GRPIConfig, seed: int) -> float:
    """:func:`rlcore.control.steps_sweep.exact_avg_steps` on the sidebar's environment, kept."""
    return steps_sweep.exact_avg_steps(_ui.load(choice)[0], config, seed)


def sweep_point(choice: _ui.EnvChoice, config: GRPIConfig, seed: int) -> float:
    """The task :func:`rlcore.run_sweep` evaluates: one run of one method at one ``d``."""
    return exact_steps(choice, config, seed)


@_cache.bounded(1 * _cache.MB)
def optimal_steps(choice: _ui.EnvChoice) -> float:
    return steps_sweep.avg_steps(_ui.load(choice)[0], optimal_policy(choice))


# ---- §5.4: several tasks, one representation ----------------------------------------

@_cache.bounded(32 * _cache.MB)
def shared_task_features(layout, config: GRPIConfig, n_walks: int, walk_length: int, seed: int) -> np.ndarray:
    """The representation learned once on the exploration MDP of ``layout``, with the
    Generator :func:`rlcore.control.multitask.run_tasks` would use for it (its first spawn)."""
    from rlcore.control.multitask import exploration_mdp, shared_features

    explore_rng = np.random.default_rng(seed).spawn(1)[0]
    return shared_features(exploration_mdp(layout), config.feature_spec(), explore_rng, n_walks, walk_length,
                           config.construction)


@_cache.bounded(64 * _cache.MB)
def run_tasks(layout, tasks: tuple, config: GRPIConfig, n_walks: int, walk_length: int, seed: int):
    """GRPI on every task with the shared features: :func:`rlcore.control.multitask.run_tasks`."""
    from rlcore.control.multitask import run_tasks as run

    bar = st.empty()
    try:
        bar.progress(0.05, text=f"Learning {config.method} on {n_walks} exploration walks of {walk_length} steps")
        features = shared_task_features(layout, config, n_walks, walk_length, seed)
        bar.progress(0.7, text=f"LSPI on each of the {len(tasks)} tasks")
        return run(layout, tasks, config, np.random.default_rng(seed), n_walks=n_walks, walk_length=walk_length,
                   features=features)
    finally:
        bar.empty()
