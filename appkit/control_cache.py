"""Cached wrappers of the Control page: GRPI (thesis Alg. 1, §4.3), its evaluation
(§4.3.1 step 4), the Fig 4.8 sweep and the multi-task runs of §5.4.

As in :mod:`appkit.ui`, every cached function takes only hashable arguments (an
:class:`~appkit.ui.EnvChoice`, a :class:`~rlcore.GRPIConfig`, a seed, a start state, a
maze layout and its tasks), so a rerun with the same inputs costs nothing.  The
estimate :func:`rlcore.budgets.grpi.grpi_seconds` lets the page refuse, before it starts, a
run that would hold the server longer than :data:`BUDGET_SECONDS` without progress.
"""

from __future__ import annotations

import numpy as np
import streamlit as st

from appkit import cache, ui
from rlcore import InputError
from rlcore.budgets import BUDGET_SECONDS
from rlcore.control import HORIZON, GRPIConfig
from rlcore.control import learned, steps_sweep
from rlcore.control.learned import Learned, run_grpi



def check_budget(seconds: float, what: str) -> None:
    """InputError when ``seconds`` exceeds the budget, naming what to reduce."""
    if seconds > BUDGET_SECONDS:
        raise InputError(f"This {what} would take about {seconds:.0f} s, more than the page's "
                         f"{BUDGET_SECONDS:.0f} s limit: reduce N x T, d or the method's walk settings, "
                         f"or run it from the command line (python -m rlcore grpi).")


# ---- one GRPI run -------------------------------------------------------------------

def optimal_policy(choice: ui.EnvChoice) -> np.ndarray:
    """:func:`rlcore.control.optimal_actions` from the app's cached greedy policy of ``V*``."""
    return np.argmax(ui.greedy(choice, "optimal"), axis=1)


@cache.bounded(64 * cache.MB)
def learn(choice: ui.EnvChoice, config: GRPIConfig, seed: int) -> Learned:
    """:func:`run_grpi` on the chosen environment, with a progress bar while it runs."""
    mdp = ui.load(choice)[0]
    # Created inside the cached function, so a cache hit replays it and its final
    # empty() together: nothing is left on screen either way.
    bar = st.empty()
    try:
        return run_grpi(mdp, config, seed, optimal_policy(choice),
                        progress=lambda f, msg: bar.progress(min(max(f, 0.0), 1.0), text=msg))
    finally:
        bar.empty()


@cache.bounded(8 * cache.MB)
def rollout_path(choice: ui.EnvChoice, config: GRPIConfig, seed: int, start: int,
                 horizon: int = HORIZON) -> np.ndarray:
    """:func:`rlcore.control.learned.rollout_path` of the learned greedy policy from ``start``."""
    return learned.rollout_path(ui.load(choice)[0], learn(choice, config, seed).policy, seed, start, horizon)


# ---- Fig 4.8: a sweep over d ------------------------------------------------------

@cache.bounded(4 * cache.MB)
def exact_steps(choice: ui.EnvChoice, config: GRPIConfig, seed: int) -> float:
    """:func:`rlcore.control.steps_sweep.exact_avg_steps` on the sidebar's environment, kept."""
    return steps_sweep.exact_avg_steps(ui.load(choice)[0], config, seed)


def sweep_point(choice: ui.EnvChoice, config: GRPIConfig, seed: int) -> float:
    """The task :func:`rlcore.run_sweep` evaluates: one run of one method at one ``d``."""
    return exact_steps(choice, config, seed)


# ---- §5.4: several tasks, one representation ----------------------------------------

@cache.bounded(32 * cache.MB)
def shared_task_features(layout, config: GRPIConfig, n_walks: int, walk_length: int, seed: int) -> np.ndarray:
    """The representation learned once on the exploration MDP of ``layout``, with the
    Generator :func:`rlcore.control.multitask.run_tasks` would use for it (its first spawn)."""
    from rlcore.control.multitask import exploration_mdp, shared_features

    explore_rng = np.random.default_rng(seed).spawn(1)[0]
    return shared_features(exploration_mdp(layout), config.feature_spec(), explore_rng, n_walks, walk_length,
                           config.construction)


@cache.bounded(64 * cache.MB)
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
