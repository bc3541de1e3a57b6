"""The Control view's figures from its settings: a GRPI run's figures (the "Learn" button), the map before
a run, and the Fig 4.8 sweep, refused over the page's budgets as the page refuses them."""

from __future__ import annotations

import numpy as np

from ..budgets import BUDGET_SECONDS, check_budget
from ..budgets.grpi import grpi_seconds, solve_seconds
from ..errors import InputError
from . import MAX_APP_DIM, default_dim, dimension_top, method_key
from .reading import declared, environment, setting


def grpi_config(mdp, settings: dict):
    """``(config, seed)`` of the Control page's "Learn a policy" settings (``ctl_...``: the page's
    widgets, a link's or a settings file's), with the page's defaults (§4.3.1's
    :class:`rlcore.GRPIConfig` with Alg. 1's readings, d = 30 or the method's largest).  The page
    builds its run from this, ``export`` too (:func:`checked_config`)."""
    from ..control import GRPIConfig
    from ..control.grpi import grpi_method

    default = GRPIConfig()
    name = declared(settings, "ctl_method")
    method = grpi_method(name)      # the page's widgets: GRPI's own settings left out, Alg. 1's defaults
    params = {p.name: settings.get(method_key("ctl", name, p.name), p.default) for p in method.params}
    if name == "onehot":
        dim = mdp.n_states
    else:
        try:
            top = dimension_top(mdp, method, params)
        except InputError:
            top = max(MAX_APP_DIM, method.min_dim)
        dim_key = method_key("ctl", name, "dim")
        dim = setting(settings, dim_key, default_dim(method, top, default.dim), int)
        if not method.min_dim <= dim <= top:
            raise InputError(f"{dim_key} must be in {method.min_dim}..{top} here, not {dim}.")
    seed = declared(settings, "ctl_seed")
    config = GRPIConfig.of(name, dim, params, graph=declared(settings, "ctl_graph"),
                           num_walks=declared(settings, "ctl_walks"),
                           walk_length=declared(settings, "ctl_length"),
                           on_goal=declared(settings, "ctl_on_goal"),
                           lspi_start=declared(settings, "ctl_lspi_start"),
                           ties=declared(settings, "ctl_ties") if name == "pvf" else default.ties)
    return config, seed


def checked_config(mdp, settings: dict):
    """:func:`grpi_config`, refused over the CLI's budget: N x T is bounded by GRPIConfig itself; the run
    is estimated as the page estimates it, and the figures solve the maze twice (the optimal policy and
    V*), which the page has cached."""
    config, seed = grpi_config(mdp, settings)
    check_budget(f"GRPI with {config.method} features of d = {config.dim}",
                 grpi_seconds(mdp, config) + 2 * solve_seconds(mdp), 0,
                 f"reduce d, N x T or the ctl_{config.method}_... hyperparameters")
    return config, seed


def figures(view) -> dict:
    """The Control page's figures of the GRPI run of these settings (its "Learn" button), by key
    (:data:`rlcore.plots_control.GRPI_FIGURES`): :func:`rlcore.control.learned.run_grpi`, the
    rollout from ``ctl_start`` (default: the cell farthest from the goal under the optimal policy)."""
    from ..control import HORIZON, optimal_actions
    from ..control.learned import rollout_path, run_grpi
    from ..maze import cell_kinds
    from ..plots_control import grpi_figures
    from ..solvers import state_values

    mdp, maze = control_maze(view)
    config, seed = checked_config(mdp, view.settings)
    learned = run_grpi(mdp, config, seed, optimal_actions(mdp))
    live = np.flatnonzero(~mdp.terminal)
    start = setting(view.settings, "ctl_start", int(live[np.argmax(learned.optimal_expected[live])]), int)
    if start not in set(live.tolist()):
        raise InputError(f"ctl_start must be a non-goal state of the maze (0..{mdp.n_states - 1}), not {start}.")
    path = rollout_path(mdp, learned.policy, seed, start)
    return grpi_figures(mdp, learned, state_values(mdp, "optimal"), config.dim, start, path,
                        kinds=cell_kinds(maze) if maze is not None else None, horizon=HORIZON)


def control_maze(view):
    """``(mdp, maze)`` of a Control view, refused where the page shows no figure."""
    mdp, maze = environment(view)
    if mdp.grid_shape is None or not mdp.action_deltas:
        raise InputError("The Control page draws mazes; these settings' environment is a graph without a grid.")
    if not mdp.terminal.any():
        raise InputError("This environment has no goal cell (G): GRPI's steps to the goal are undefined.")
    return mdp, maze


def preview(view):
    """The Control page's map before a run: the optimal policy over V* (:func:`rlcore.plots_control.preview_map`)."""
    from ..maze import cell_kinds
    from ..plots_control import preview_map
    from ..solvers import greedy_policy, state_values

    mdp, maze = control_maze(view)
    values = state_values(mdp, "optimal")
    return preview_map(mdp, values, greedy_policy(mdp, values), kinds=cell_kinds(maze) if maze is not None else None)


def sweep_configs(mdp, settings: dict) -> list:
    """Every run of the Fig 4.8 sweep of these settings (``ctl_fig_...``, the page's defaults):
    :func:`rlcore.control.steps_sweep.sweep_runs`, refused (InputError) when a run is estimated over
    the app's budget or the whole sweep over :data:`~rlcore.control.steps_sweep.MAX_SWEEP_SECONDS`
    (each run by :func:`rlcore.budgets.grpi.grpi_seconds`).  The page runs these, ``export`` too."""
    from ..control import GRPIConfig
    from ..control.steps_sweep import MAX_SWEEP_SECONDS, sweep_runs

    methods, dims = declared(settings, "ctl_fig_methods"), declared(settings, "ctl_fig_dims")
    if not methods or not dims:
        raise InputError("Choose at least one representation (ctl_fig_methods) and one dimension (ctl_fig_dims).")
    base = GRPIConfig(num_walks=declared(settings, "ctl_fig_walks"), walk_length=declared(settings, "ctl_fig_length"))
    configs = sweep_runs(list(methods), sorted(dims), declared(settings, "ctl_fig_runs"), base,
                         declared(settings, "ctl_fig_seed"))
    each = [grpi_seconds(mdp, c["config"]) for c in configs]
    if max(each) > BUDGET_SECONDS or sum(each) > MAX_SWEEP_SECONDS:
        raise InputError(f"This sweep would take about {sum(each):.0f} s (its slowest run "
                         f"{max(each):.0f} s), over the Control page's {MAX_SWEEP_SECONDS:.0f} s for a sweep and "
                         f"{BUDGET_SECONDS:.0f} s for a run: fewer runs, dimensions or representations.")
    return configs


def sweep_figure(view):
    """The Control page's Fig 4.8 sweep (its "Steps vs d" tab, ``ctl_fig_...`` with the page's
    defaults): every run of :func:`rlcore.control.steps_sweep.sweep_runs` through
    :func:`rlcore.run_sweep`, drawn by :func:`rlcore.plots_control.sweep_figure`.  Refused, as on
    the page, when a run or the whole sweep is estimated over its budget (each run by the
    page's :func:`rlcore.budgets.grpi.grpi_seconds`, the sweep at most
    :data:`~rlcore.control.steps_sweep.MAX_SWEEP_SECONDS`)."""
    from ..control import HORIZON
    from ..control.steps_sweep import exact_avg_steps, optimal_avg_steps
    from ..plots_control import sweep_figure
    from ..representations import REGISTRY
    from ..sweep import run_sweep

    s = view.settings
    mdp, _ = control_maze(view)
    configs = sweep_configs(mdp, s)
    methods, dims, runs = declared(s, "ctl_fig_methods"), sorted(declared(s, "ctl_fig_dims")), declared(s, "ctl_fig_runs")
    results = run_sweep(exact_avg_steps, [dict(mdp=mdp, **c) for c in configs])
    values = np.array(results, dtype=float).reshape(len(methods), len(dims), runs)
    return sweep_figure([REGISTRY[m].label for m in methods], dims, values, len(results),
                        optimal_avg_steps(mdp), HORIZON, view.env or "maze")


def figure(view, key: str):
    """The Control view's figure ``key``: the map before a run, the Fig 4.8 sweep, or a figure of the run."""
    if key == "control_preview":
        return preview(view)
    if key == "control_sweep_chart":
        return sweep_figure(view)
    return figures(view)[key]
