"""The Maze & values view: the exact values of the random and the optimal policy (eq. 2.13-2.14,
policy iteration), each map with its greedy policy (§2.4), from the view's settings.

``compute(env, settings) -> data`` solves the environment (the app keeps ``data`` in its cache);
``figures(env, settings, data) -> {key: figure}`` draws the page's two maps; ``figure(view, key)``
is the same for a settings document (``rlcore export``).
"""

from __future__ import annotations

from .reading import declared, environment

POLICIES = ("random", "optimal")


def compute(env, settings: dict) -> dict:
    """``{policy: (values, greedy or None)}``: the exact values of both policies and, with the
    view's arrows on, the greedy policy of each (:func:`rlcore.greedy_policy`)."""
    from ..solvers import greedy_policy, state_values

    mdp = env[0]
    arrows = declared(settings, "maze_arrows")
    data = {}
    for policy in POLICIES:
        v = state_values(mdp, policy)
        data[policy] = (v, greedy_policy(mdp, v) if arrows else None)
    return data


def figures(env, settings: dict, data: dict) -> dict:
    """The two value maps on the view's colour scale (:func:`rlcore.plots.value_map`)."""
    from .. import plots
    from ..maze import cell_kinds

    mdp, maze = env
    scale = declared(settings, "maze_value_scale")
    kinds = cell_kinds(maze) if maze is not None else None
    return {f"maze_{policy}": plots.value_map(mdp, v, policy, scale, kinds=kinds, greedy=pi)
            for policy, (v, pi) in data.items()}


def figure(view, key: str):
    env = environment(view)
    return figures(env, view.settings, compute(env, view.settings))[key]
