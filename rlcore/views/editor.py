"""The Maze editor view's figure from its settings: the drawn maze's values of the chosen policy."""

from __future__ import annotations

from .reading import declared, environment


def figure(view, key: str):
    from .. import plots
    from ..maze import cell_kinds
    from ..solvers import state_values

    mdp, maze = environment(view)
    scale = declared(view.settings, "maze_value_scale")
    policy = declared(view.settings, "edit_policy")
    return plots.editor_value_map(mdp, state_values(mdp, policy), policy, scale,
                                  kinds=cell_kinds(maze) if maze is not None else None)
