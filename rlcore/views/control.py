"""The Control view's figures from its settings: a GRPI run's figures (the "Learn" button), the map before
a run, and the Fig 4.8 sweep, refused over the page's budgets as the page refuses them."""

from __future__ import annotations

import numpy as np

from ..budgets import BUDGET_SECONDS, check_budget
from ..budgets.grpi import grpi_seconds, solve_seconds
from ..errors import InputError
from . import MAX_APP_DIM, SETTINGS, default_dim, dimension_top, method_key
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


#: The declared settings the "Learn a policy" tab reads (beside its method's ``ctl_<method>_...``):
#: its data is kept under these alone, so a click elsewhere on the page recomputes nothing.
LEARN_SETTINGS = ("ctl_method", "ctl_graph", "ctl_on_goal", "ctl_lspi_start", "ctl_ties", "ctl_walks", "ctl_length",
                  "ctl_seed")


def learn_settings(settings: dict) -> dict:
    """The settings of ``settings`` the "Learn a policy" tab reads (:data:`LEARN_SETTINGS` and the
    chosen method's hyperparameters and dimension)."""
    name = settings.get("ctl_method", SETTINGS["ctl_method"].default)
    return {k: v for k, v in settings.items()
            if k in LEARN_SETTINGS or (isinstance(name, str) and k.startswith(method_key("ctl", name, "")))}


def compute(env, settings: dict) -> dict:
    """The "Learn a policy" tab before a run: the optimal values and policy (``optimal``: V* and its
    greedy policy, the preview map), the run these settings name (``config``, ``seed``, or the reason
    they name none in ``problem``) and what its samples see of the goal (:func:`sample_diagnosis`)."""
    from ..solvers import greedy_policy, state_values

    mdp = env[0]
    values = state_values(mdp, "optimal")
    data = dict(optimal=(values, greedy_policy(mdp, values)), config=None, seed=None, problem=None,
                goal_entries=None, smallest=None)
    try:
        config, seed = grpi_config(mdp, settings)
    except InputError as err:
        return data | dict(problem=str(err))
    return data | dict(config=config, seed=seed) | sample_diagnosis(mdp, config, seed)


def sample_diagnosis(mdp, config, seed: int) -> dict:
    """``goal_entries``: how many of the run's samples enter the goal (its own collection, replayed:
    :func:`rlcore.control.reach.goal_entries`); ``smallest``: when none does, the smallest ``N x T``
    of the ladder whose walks (same seed and behaviour) do (:func:`~rlcore.control.reach.smallest_reaching`,
    None when none does within its search)."""
    from ..control.reach import goal_entries, smallest_reaching

    entries = goal_entries(mdp, config, seed)
    return dict(goal_entries=entries, smallest=smallest_reaching(mdp, config, seed) if entries == 0 else None)


def default_start(mdp, learned) -> int:
    """Where the rollout starts until a cell is clicked: the maze's start cell S when it has one
    (every walk starts there too), else the cell farthest from the goal under the optimal policy."""
    if mdp.start is not None:
        return int(np.argmax(mdp.start))
    live = np.flatnonzero(~mdp.terminal)
    return int(live[np.argmax(learned.optimal_expected[live])])


def figures(env, settings: dict, data: dict) -> dict:
    """The tab's figures from :func:`compute`'s ``data``: the map before a run (``control_preview``)
    and, once ``data`` also holds a run (``learned``: :func:`rlcore.control.learned.run_grpi` of
    ``learned_config``, the rollout ``path`` from ``start``), the run's figures (:data:`rlcore.plots_control.GRPI_FIGURES`)."""
    from ..control import HORIZON
    from ..maze import cell_kinds
    from ..plots_control import grpi_figures, preview_map

    mdp, maze = env
    kinds = cell_kinds(maze) if maze is not None else None
    values, greedy = data["optimal"]
    out = {"control_preview": preview_map(mdp, values, greedy, kinds=kinds)}
    if data.get("learned") is not None:
        learned = data["learned"]
        out |= grpi_figures(mdp, learned, values, data["learned_config"].dim, data["start"], data["path"],
                            kinds=kinds, horizon=HORIZON)
    return out


def run(env, settings: dict) -> dict:
    """:func:`compute`'s data with the run of these settings (export's "Learn"): the run
    (:func:`rlcore.control.learned.run_grpi`, refused over the budget as :func:`checked_config`),
    the rollout from ``ctl_start`` (default :func:`default_start`)."""
    from ..control import optimal_actions
    from ..control.learned import rollout_path, run_grpi

    mdp = env[0]
    data = compute(env, settings)
    config, seed = checked_config(mdp, settings)
    learned = run_grpi(mdp, config, seed, optimal_actions(mdp))
    live = set(np.flatnonzero(~mdp.terminal).tolist())
    start = setting(settings, "ctl_start", default_start(mdp, learned), int)
    if start not in live:
        raise InputError(f"ctl_start must be a non-goal state of the maze (0..{mdp.n_states - 1}), not {start}.")
    return data | dict(learned=learned, learned_config=config, start=start,
                       path=rollout_path(mdp, learned.policy, seed, start))


def control_maze(view):
    """``(mdp, maze)`` of a Control view, refused where the page shows no figure."""
    mdp, maze = environment(view)
    if mdp.grid_shape is None or not mdp.action_deltas:
        raise InputError("The Control page draws mazes; these settings' environment is a graph without a grid.")
    if not mdp.terminal.any():
        raise InputError("This environment has no goal cell (G): GRPI's steps to the goal are undefined.")
    return mdp, maze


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
    if key == "control_sweep_chart":
        return sweep_figure(view)
    env = control_maze(view)
    if key == "control_preview":
        return figures(env, view.settings, compute(env, view.settings))[key]
    return figures(env, view.settings, run(env, view.settings))[key]
