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
    greedy policy, the preview map; ``optimal_steps``: its average steps to the goal, Fig 4.8's
    line), the run these settings name (``config``, ``seed``, or the reason they name none in
    ``problem``) and what its samples see of the goal (:func:`sample_diagnosis`)."""
    from ..control.steps_sweep import avg_steps
    from ..solvers import greedy_policy, state_values

    mdp = env[0]
    values = state_values(mdp, "optimal")
    greedy = greedy_policy(mdp, values)
    data = dict(optimal=(values, greedy), optimal_steps=avg_steps(mdp, np.argmax(greedy, axis=1)), config=None,
                seed=None, problem=None, goal_entries=None, smallest=None)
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


def goal_entries_text(entries: int, n_samples: int) -> str:
    """After a run: how often its samples entered the goal, and what that means for LSPI."""
    return (f"**Samples at the goal:** {entries} of the {n_samples:,} transitions enter the goal, so LSPI saw the "
            f"goal's reward {_times(entries)}. All it knows of where the goal is comes from these; with few of them "
            "Q is fitted from a handful of rewards (more walks N or longer walks T give more).")


def sample_diagnosis_text(data: dict, from_start: bool) -> tuple[str, str]:
    """Before a run (:func:`compute`'s ``data``): ``("caption", text)`` when the samples enter the goal,
    ``("warning", text)`` when none does: no reward seen, so LSPI cannot learn the goal, and the smallest
    ``N x T`` whose walks reach it (same seed), or that none up to the search's largest does.
    ``from_start``: the walks start at the maze's S (else at random cells)."""
    from ..control.reach import searched_samples

    config, seed, entries, smallest = data["config"], data["seed"], data["goal_entries"], data["smallest"]
    where = "from the maze's start S" if from_start else "from random cells"
    if entries > 0:
        return "caption", (f"Samples at the goal: the {config.num_walks} × {config.walk_length} walks ({where}, seed "
                           f"{seed}) enter the goal {_times(entries)}: LSPI learns where the goal is from these "
                           f"{entries} rewarded transitions alone (the fewer, the rougher its Q away from the goal).")
    text = (f"**No sample reaches the goal.** The {config.num_walks} walks of at most {config.walk_length} steps "
            f"({where}, seed {seed}) never enter it, so no reward is seen: LSPI has nothing to learn the goal from "
            "(its weights stay 0 and the policy is one action everywhere), and **Learn** will refuse.")
    if smallest is None:
        return "warning", text + (f" No N × T up to {searched_samples():,} samples reaches it with this seed either: "
                                  "a longer T (the goal is far from the start) or another seed.")
    return "warning", text + (f" The smallest N × T that reaches it here (the walks replayed with this seed): "
                              f"**{smallest.num_walks} × {smallest.walk_length}** "
                              f"({smallest.goal_entries} entr{'ies' if smallest.goal_entries != 1 else 'y'}).")


def _times(n: int) -> str:
    return f"{n} time{'s' if n != 1 else ''}"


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
    ``learned_config``, the rollout ``path`` from ``start``), the run's figures
    (:data:`rlcore.plots_control.GRPI_FIGURES`)."""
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


def unusable(mdp) -> str | None:
    """Why GRPI's steps to the goal cannot be shown on ``mdp`` (None when they can)."""
    if mdp.grid_shape is None or not mdp.action_deltas:
        return ("GRPI is shown on mazes: this environment is a graph without a grid, so there is no map to "
                "draw a policy on. Pick a maze preset or draw a maze in the sidebar.")
    if not mdp.terminal.any():
        return "This environment has no goal cell (G): steps to the goal are undefined. Add a G to the maze."
    return None


def control_maze(view):
    """``(mdp, maze)`` of a Control view, refused where the page shows no figure (:func:`unusable`)."""
    mdp, maze = environment(view)
    problem = unusable(mdp)
    if problem is not None:
        raise InputError(problem)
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


def sweep_chart(spec: tuple, results: list, optimal: float, env_label: str):
    """Fig 4.8 of the runs finished so far (``results`` in :func:`sweep_configs`' order, None for a run
    not finished): ``spec = (methods, dims, runs)``, each method's mean ± s.e. over its finished runs
    (:func:`rlcore.plots_control.sweep_figure`), ``optimal`` the optimal policy's average steps."""
    from ..control import HORIZON
    from ..plots_control import sweep_figure
    from ..representations import REGISTRY

    methods, dims, runs = spec
    values = np.array([np.nan if v is None else v for v in results], dtype=float).reshape(len(methods), len(dims), runs)
    return sweep_figure([REGISTRY[m].label for m in methods], dims, values, sum(v is not None for v in results),
                        optimal, HORIZON, env_label)


def sweep_spec(settings: dict) -> tuple:
    """``(methods, sorted dims, runs)`` of the Fig 4.8 settings."""
    return (tuple(declared(settings, "ctl_fig_methods")), tuple(sorted(declared(settings, "ctl_fig_dims"))),
            declared(settings, "ctl_fig_runs"))


def sweep_figure(view):
    """The Control page's Fig 4.8 sweep (its "Steps vs d" tab, ``ctl_fig_...`` with the page's
    defaults): every run of :func:`sweep_configs` through :func:`rlcore.run_sweep`, drawn by
    :func:`sweep_chart`.  Refused, as on the page, when a run or the whole sweep is estimated
    over its budget."""
    from ..control.steps_sweep import exact_avg_steps, optimal_avg_steps
    from ..sweep import run_sweep

    mdp, _ = control_maze(view)
    configs = sweep_configs(mdp, view.settings)
    results = run_sweep(exact_avg_steps, [dict(mdp=mdp, **c) for c in configs])
    return sweep_chart(sweep_spec(view.settings), results, optimal_avg_steps(mdp), view.env or "maze")


def figure(view, key: str):
    """The Control view's figure ``key``: the map before a run, the Fig 4.8 sweep, or a figure of the run."""
    if key == "control_sweep_chart":
        return sweep_figure(view)
    env = control_maze(view)
    if key == "control_preview":
        return figures(env, view.settings, compute(env, view.settings))[key]
    return figures(env, view.settings, run(env, view.settings))[key]


# ---- §5.4: several tasks on one maze (the "Several tasks" tab) -----------------------------

#: The task map's colours: red danger (-1), light free (0), green goal (+1), as the editor paints them.
TASK_COLOURS = [[0.0, "#e4572e"], [0.5, "#f4f4f4"], [1.0, "#2ca02c"]]


def default_tasks(mdp, maze) -> list[dict]:
    """The tab's tasks to start from: §5.4's four-room tasks on the four-room layout, else one task
    with the maze's own G and X cells (``{"name", "goals", "dangers"}``, cells as ``(row, col)``)."""
    from ..control.multitask import FOUR_ROOM_TASKS, neutral_layout
    from ..environments import load_maze
    from ..maze import cell_kinds

    if neutral_layout(maze) == neutral_layout(load_maze("four-room")):
        return [dict(name=t.name, goals=list(t.goals), dangers=list(t.dangers)) for t in FOUR_ROOM_TASKS]
    kind = cell_kinds(maze)
    cells = [tuple(int(x) for x in rc) for rc in mdp.coords]
    return [dict(name="a", goals=[c for c, k in zip(cells, kind) if k == "G"],
                 dangers=[c for c, k in zip(cells, kind) if k == "X"])]


def task_map(mdp, task: dict):
    """The clickable map of one task: +1 on its goals, -1 on its danger cells, 0 elsewhere."""
    from ..plots import state_map

    cell = {tuple(int(x) for x in rc): s for s, rc in enumerate(mdp.coords)}
    values = np.zeros(mdp.n_states)
    values[[cell[c] for c in task["goals"] if c in cell]] = 1.0
    values[[cell[c] for c in task["dangers"] if c in cell]] = -1.0
    return state_map(mdp, values, f"task {task['name']}: green goal, red danger", colourscale=TASK_COLOURS,
                     zrange=(-1.0, 1.0), showscale=False, clickable=True, height=380)


def task_figures(layout, outcomes) -> dict:
    """The figures of the tasks learned on ``layout`` (:func:`rlcore.control.multitask.run_tasks`'
    outcomes): their returns against the optimal (``control_mt_returns``) and each task's learned
    policy over ``max_a Q`` (``control_mt_policy_<j>``)."""
    from ..control.lstd import as_policy_matrix
    from ..control.multitask import task_maze
    from ..maze import cell_kinds
    from ..plots import state_map
    from ..plots_control import task_returns

    out = {"control_mt_returns": task_returns([f"task {o.task.name}" for o in outcomes],
                                              [o.average_return for o in outcomes],
                                              [o.optimal_return for o in outcomes])}
    for j, o in enumerate(outcomes):
        out[f"control_mt_policy_{j}"] = state_map(
            o.mdp, o.q.max(axis=1), f"task {o.task.name}: reward {o.average_return:.1f} "
            f"(optimal {o.optimal_return:.1f})", kinds=cell_kinds(task_maze(layout, o.task)),
            policy=as_policy_matrix(o.policy, o.mdp.n_states, o.mdp.n_actions), height=380)
    return out
