"""``export``: recompute a view of the app from its settings file and write a figure.

A lecturer downloads a view's settings in the app (the export menu under a figure,
"Settings (JSON)"), then makes the slide without the app::

    python -m rlcore export --settings view.json --out values.png            # 1600 x 900
    python -m rlcore export --settings view.json --out values.svg --figure maze_optimal
    python -m rlcore export --settings study.json --out fig4.6.png --scale 2  # 3200 x 1800
    python -m rlcore export --settings view.json --out values.csv             # the figure's data

The figure is recomputed, not copied: the same functions as the page, on the settings' maze.
:data:`FIGURES` is the table of what can be exported, by page (the keys of the app's figures):
the Maze & values page's maps; the Representations page's fit maps, basis functions and PCA
(:func:`representation_figures`); the Credit page's animation (``cr_anim``, as a GIF or its
frames' values in CSV, :func:`credit_animation`), its expected-trace maps
(:func:`credit_trace_figures`) and its multi-chain figures (:func:`multichain_figures`); the
Control page's GRPI run (:func:`control_figures`), its map before a run and its Fig 4.8 sweep
(:func:`control_sweep_figure`, within the page's budget); a study's figure; the Deep traces
page's stored curves.  :data:`REFUSED` lists the app's other figures (they depend on clicks a
settings file does not hold, or on long runs) with the reason, given as the one-line error.
Output format from the file's extension: .png, .svg, .csv, and .gif for the credit animation::

    python -m rlcore export --settings credit.json --out credit.gif
    python -m rlcore export --settings control.json --out steps.svg --figure control_steps_bars
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..environments import PRESETS, load_env
from ..errors import InputError
from ..files import write_atomic
from ..export import FORMATS, MAX_SETTINGS_BYTES, figure_csv, figure_image, image_size, read_settings
from ..budgets import BUDGET_SECONDS
from ..control.cost import grpi_seconds, solve_seconds
from ..plots import MULTICHAIN_FIGURES
from ..plots_control import GRPI_FIGURES
from ..views import (
    CREDIT_ENVS, CREDIT_SCHEDULES, CREDIT_STRIDES, CREDIT_VIEWS, GALLERY, MAX_APP_DIM, SETTINGS,
    maze_episodes,
)
from ._shared import check_budget

NAME = "export"
HELP = ("recompute a view from the app's settings file (JSON) and write its figure as PNG, SVG or CSV "
        "(the credit animation as GIF or CSV)")
#: Every figure the app exports (``pages/downloads.chart``'s keys), by page: the ones the CLI
#: recomputes from a settings file.  ``*`` stands for an index or a name the view fixes
#: (:func:`view_figures`: the Representations page's compare mode, the Studies page's study).
#: tests/test_export.py checks that every key the pages can produce is here or in :data:`REFUSED`.
FIGURES = {"maze": ("maze_random", "maze_optimal"),
           "editor": ("edit_values",),
           "representations": ("repr_chart_fit_*_*", "repr_chart_true", "repr_chart_gallery_*", "repr_pca_pick_*"),
           "credit": ("cr_anim", "cr_trace", "cr_trace_exact") + MULTICHAIN_FIGURES,
           "control": GRPI_FIGURES + ("control_preview", "control_sweep_chart"),
           "studies": ("study_fig_*",),
           "deep": ("deep_curves", "deep_curves_best")}
_NO_SETTINGS = "export it from the figure's Export menu in the app (PNG, SVG, CSV)"
#: Figures the app exports that the CLI does not recompute, and why (one line each).
REFUSED = {
    "repr_chart_curve": "the MSE-against-d curves train a representation per dimension, some only after the "
                        "page's Compute button, within the page's time budget; " + _NO_SETTINGS +
                        ", or fit each d with python -m rlcore fit",
    "repr_chart_pca_map": "its highlighted states are the points selected on the PCA scatter, which a settings "
                          "file does not hold; " + _NO_SETTINGS,
    "ctl_mt_map": "the tasks' goal and danger cells are placed by clicks, which a settings file does not hold; "
                  + _NO_SETTINGS,
    "control_mt_returns": "the tasks' goal and danger cells are placed by clicks, which a settings file does not "
                          "hold; " + _NO_SETTINGS,
    "control_mt_policy_*": "the tasks' goal and danger cells are placed by clicks, which a settings file does "
                           "not hold; " + _NO_SETTINGS,
    "edit_delta": "it compares the maze with the one before the last edit, which a settings file does not hold; "
                  + _NO_SETTINGS,
    "deep_run": "the short run's form is not part of a settings file, and its networks train for minutes; "
                + _NO_SETTINGS + ", or run python -m rlcore deep",
}


def figure_matches(pattern: str, key: str) -> bool:
    """Whether ``key`` is the figure ``pattern`` of :data:`FIGURES` / :data:`REFUSED` (``*``: any index or name)."""
    from fnmatch import fnmatchcase

    return fnmatchcase(key, pattern)




def add_arguments(p):
    p.add_argument("--settings", required=True, help="a settings file downloaded from the app (JSON)")
    p.add_argument("--out", required=True, help="the file to write: .png, .svg or .csv (.gif: the credit animation)")
    p.add_argument("--figure", default=None,
                   help="which figure of the view (its key in the app; default the page's first): e.g. "
                        "maze_optimal, repr_pca_pick_0, cr_trace, mc_rmse, control_steps_bars, "
                        "control_sweep_chart, study_fig_fig4.6, deep_curves; a wrong name lists the view's")
    p.add_argument("--width", type=int, default=None, help="image width in pixels (default 1600)")
    p.add_argument("--height", type=int, default=None, help="image height in pixels (default 900)")
    p.add_argument("--scale", type=float, default=1.0, help="pixels per layout pixel of a PNG (2 for a sharp slide)")


def _setting(settings: dict, key: str, default, kind, allowed=None):
    value = settings.get(key, default)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise InputError(f"{key} must be {kind.__name__}, not {value!r:.40}.")
    if allowed is not None and value not in allowed:
        raise InputError(f"{key} must be one of {', '.join(map(str, allowed))}, not {value!r:.40}.")
    return value


def _declared(settings: dict, key: str, decl=None):
    """The value of the declared setting ``key`` (:data:`rlcore.views.SETTINGS`, or ``decl`` where the
    default depends on the environment: its default when the file leaves it out), checked by its
    declaration, as the link reader checks it."""
    decl = decl or SETTINGS[key]
    value = settings.get(key, decl.default)
    if decl.kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, decl.kind) or (decl.kind is not bool and isinstance(value, bool)):
        raise InputError(f"{key} must be {decl.kind.__name__}, not {value!r:.40}.")
    return decl.check(value)


def _environment(view):
    """``(mdp, maze or None)`` of the settings' environment and discount (the sidebar's)."""
    from .. import maze as maze_module

    gamma = None
    if not _declared(view.settings, "env_own_gamma"):
        gamma = _declared(view.settings, "env_gamma")
        if not 0.0 < gamma <= 1.0:
            raise InputError(f"env_gamma must be in (0, 1], not {gamma}.")
    if view.maze is not None:
        maze = maze_module.parse_maze(view.maze, "maze")
        dyn = maze_module.GridDynamics() if gamma is None else maze_module.GridDynamics(gamma=gamma)
        return maze_module.maze_to_mdp(maze, dyn), maze
    if view.env not in PRESETS:
        raise InputError(f"Unknown environment {view.env[:40]!r}; one of {', '.join(PRESETS)}.")
    preset = PRESETS[view.env]
    return load_env(view.env, gamma), (preset.maze() if preset.maze is not None else None)


def representation_figures(settings: dict) -> tuple[str, ...]:
    """The Representations page's figure keys for these settings (one or two representations)."""
    compare = _declared(settings, "repr_compare")
    keys = ["repr_chart_true"] if compare else []
    for k in range(2 if compare else 1):
        keys += [f"repr_chart_fit_{k}_{j}" for j in range(2 if compare else 3)]
        keys += [f"repr_chart_gallery_{k}", f"repr_pca_pick_{k}"]
    return tuple(keys)


def feature_spec(mdp, settings: dict, k: int):
    """The K-th representation of the Representations page's settings, with the page's defaults
    (PVF first, node2vec second, d = 10 or the method's largest, seed 0, the registry's
    hyperparameters), checked by the registry as the page's widgets are."""
    from ..representations import REGISTRY, FeatureSpec

    name = _setting(settings, f"repr_{k}_method", "pvf" if k == 0 else "node2vec", str, sorted(REGISTRY))
    method = REGISTRY[name]
    params = {p.name: settings.get(f"repr_{k}_{name}_{p.name}", p.default) for p in method.params}
    seed = _setting(settings, f"repr_{k}_{name}_seed", 0, int)
    if name == "onehot":
        return FeatureSpec.of(name, mdp.n_states, seed, **params)
    top = min(method.max_dim(mdp, FeatureSpec.of(name, method.min_dim, seed, **params).kwargs), MAX_APP_DIM)
    dim = _setting(settings, f"repr_{k}_{name}_dim", min(10, top), int)
    if not method.min_dim <= dim <= max(top, method.min_dim):
        raise InputError(f"repr_{k}_{name}_dim must be in {method.min_dim}..{top} here, not {dim}.")
    return FeatureSpec.of(name, dim, seed, **params)


def _representations_figure(view, key: str):
    """The Representations page's figure ``key``, recomputed as the page computes it."""
    from .. import plots
    from ..approximation import least_squares_fit
    from ..maze import cell_kinds, room_labels
    from ..representations import REGISTRY, compute_features
    from ..solvers import state_values

    s = view.settings
    mdp, maze = _environment(view)
    kinds = cell_kinds(maze) if maze is not None else None
    target = _declared(s, "repr_policy")
    scale = _declared(s, "repr_value_scale")
    compare = _declared(s, "repr_compare")
    V = state_values(mdp, target)
    if key == "repr_chart_true":
        return plots.state_map(mdp, V, f"true V ({target} policy)", kinds=kinds, height=330, scale=scale)
    k = int(key.rsplit("_", 2)[-2] if key.startswith("repr_chart_fit_") else key.rsplit("_", 1)[-1])
    spec = feature_spec(mdp, s, k)
    phi = compute_features(mdp, spec)
    label = REGISTRY[spec.method].label
    if key.startswith("repr_chart_fit_"):
        maps = plots.fit_maps(mdp, V, least_squares_fit(phi, V).fitted, scale, kinds=kinds, compare=compare)
        return maps[int(key.rsplit("_", 1)[-1])]
    if key.startswith("repr_chart_gallery_"):
        return plots.basis_gallery(mdp, phi, label, kinds=kinds, n_shown=GALLERY)
    from sklearn.decomposition import PCA

    if phi.shape[1] < 2:
        raise InputError(f"PCA of {label} needs at least two dimensions; this view has d = {spec.dim}.")
    by_room = _setting(s, "repr_pca_colour", "value", str, ("value", "room") if maze is not None else ("value",))
    colour = room_labels(maze) if by_room == "room" else V
    points = PCA(n_components=2).fit_transform(phi)
    return plots.embedding_scatter(np.asarray(points), colour, mdp.state_names(), f"PCA of {label} (d = {spec.dim})",
                                   categorical=by_room == "room", scale=scale, height=400)


# --- The Credit page's animation (its widgets' options: rlcore.widgets) ----------------------
#: The animation's key in the app; it exports as a GIF or as its frames' values (CSV).
ANIMATION = "cr_anim"


def _schedule(settings: dict, prefix: str):
    """A step-size schedule of the Credit page's widgets ``<prefix>_kind``, ``_value``, ``_d``."""
    from ..credit import constant, per_episode, per_visit

    kind = _declared(settings, f"{prefix}_kind")
    if kind == CREDIT_SCHEDULES[1]:
        return constant(_declared(settings, f"{prefix}_value"))
    if kind == CREDIT_SCHEDULES[2]:
        return per_visit(_declared(settings, f"{prefix}_d"))
    return per_episode()


def _credit_run(view) -> dict:
    """The Credit page's first tab for these settings: its environment and learners' settings
    (the page's defaults) and :func:`rlcore.credit.animation_views`' learning pass, as the page
    makes it (``ui.credit_views``)."""
    from ..credit import animation

    s = view.settings
    open_world = _declared(s, "cr_env") == CREDIT_ENVS[0]
    if open_world:
        mdp, maze = load_env("open-world"), None
    else:
        mdp, maze = _environment(view)
    if mdp.grid_shape is None:
        raise InputError("The Credit page's first tab draws grid environments; these settings' environment is a graph.")
    n_episodes = _declared(s, "cr_n") if open_world else _declared(s, "cr_n_env", maze_episodes(mdp.n_states))
    run = dict(n_episodes=n_episodes, seed=_declared(s, "cr_seed"), lam=_declared(s, "cr_lam"),
               eta=_declared(s, "cr_eta"), alpha=_schedule(s, "cr_alpha"),
               beta=None if _declared(s, "cr_beta_same") else _schedule(s, "cr_beta"))
    summary, opening, opening_window = animation.animation_views(mdp, **run)
    return dict(mdp=mdp, maze=maze, run=run, summary=summary, opening=opening, opening_window=opening_window)


def credit_animation(view):
    """``(mdp, frames, labels, fps, zrange)``: the Credit page's animation (its first tab) for
    these settings, learned as the page learns it (:func:`rlcore.credit.animation_views`, and
    :func:`rlcore.credit.animation_frames` for another window or stride than it opens on)."""
    from ..credit import animation
    from ..export import animation_labels, animation_zrange

    s = view.settings
    steps_view = _declared(s, "cr_view") == CREDIT_VIEWS[0]
    stride = s.get("cr_stride", "auto")
    if stride not in CREDIT_STRIDES or isinstance(stride, bool):
        raise InputError(f"cr_stride must be one of {', '.join(map(str, CREDIT_STRIDES))}, not {stride!r:.40}.")
    fps = _declared(s, "cr_speed")
    credit = _credit_run(view)
    mdp, run, n_episodes, opening_window = credit["mdp"], credit["run"], credit["run"]["n_episodes"], \
        credit["opening_window"]
    window = s.get("cr_window", list(opening_window))
    if not (isinstance(window, list) and len(window) == 2 and all(type(w) is int for w in window)
            and 1 <= window[0] <= window[1] <= n_episodes):
        raise InputError(f"cr_window must be two episodes [first, last] in 1..{n_episodes}, not {window!r:.40}.")
    frames = animation.shown_frames(
        (credit["summary"], credit["opening"], opening_window), steps_view, tuple(window),
        None if stride == "auto" else stride,
        lambda w, every: animation.animation_frames(mdp, **run, view="steps", window=w, stride=every))
    return mdp, frames, animation_labels(frames), float(fps), animation_zrange(frames.values)


def credit_trace_figures(view) -> dict:
    """The Credit page's maps of the expected trace of the state ``cr_state`` (default: the
    last non-terminal one, as the page's), :func:`rlcore.plots.expected_trace_maps`: ET's
    learned ``z`` after the run (:func:`_credit_run`) and the exact one of eq. 6.6
    (:func:`rlcore.credit.exact_expected_trace`).  A map the page cannot draw is refused with its reason."""
    from .. import plots
    from ..credit import animation, exact_expected_trace
    from ..maze import cell_kinds

    credit = _credit_run(view)
    mdp, summary = credit["mdp"], credit["summary"]
    cells = [s for s in range(mdp.n_states) if not mdp.terminal[s]]
    state = _setting(view.settings, "cr_state", cells[-1], int)
    if state not in cells:
        raise InputError(f"cr_state must be a non-terminal state of the environment (0..{mdp.n_states - 1}), "
                         f"not {state}.")
    if summary.expected_traces is None:
        raise InputError(f"ET's learned traces are kept up to {animation.KEEP_TRACES_BYTES // 2**20} MB; these "
                         "episodes visit too many states for that: use fewer episodes (cr_n / cr_n_env).")
    exact = exact_expected_trace(mdp, credit["run"]["lam"])(state)
    kinds = cell_kinds(credit["maze"]) if credit["maze"] is not None else None
    return plots.expected_trace_maps(mdp, state, summary.expected_trace(state), exact, credit["run"]["n_episodes"],
                                     kinds=kinds)




def multichain_figures(view) -> dict:
    """The Credit page's multi-chain figures for these settings (``mc_...``, the page's defaults):
    :func:`rlcore.credit.multichain_history` (refused over its budget, as on the page) drawn by
    :func:`rlcore.plots.multichain_figures`."""
    from .. import plots
    from ..credit import multichain_history
    from ..environments import multichain_mdp

    s = view.settings
    m = _declared(s, "mc_m")
    n = _declared(s, "mc_n")
    lam, eta = _declared(s, "mc_lam"), _declared(s, "mc_eta")
    alpha = _schedule(s, "mc_alpha")
    n_episodes, n_seeds = _declared(s, "mc_k"), _declared(s, "mc_seeds")
    history = multichain_history(m=m, n=n, lam=lam, eta=eta, alpha=alpha, n_episodes=n_episodes,
                                 seeds=range(n_seeds))
    return plots.multichain_figures(multichain_mdp(m, n), history, m, n, n_episodes, n_seeds)


def animation_data(view, fmt: str) -> bytes:
    """The Credit page's animation as the app's "Export animation" makes it: a GIF
    (:func:`rlcore.export.animation_gif`) or its frames' values (:func:`rlcore.export.frames_csv`)."""
    from ..export import animation_gif, frames_csv

    if fmt not in ("gif", "csv"):
        raise InputError(f"The credit animation ({ANIMATION}) exports as .gif or .csv, not .{fmt}.")
    mdp, frames, labels, fps, zrange = credit_animation(view)
    if fmt == "csv":
        return frames_csv(frames, mdp.state_names(), labels).encode("utf-8")
    return animation_gif(frames, mdp.grid_shape, mdp.coords, labels=labels, fps=fps, zrange=zrange)


# --- The Control page's GRPI run -----------------------------------------------------------


def grpi_config(mdp, settings: dict):
    """``(config, seed)`` of the Control page's "Learn a policy" widgets (``ctl_...``), with the
    page's defaults (§4.3.1's :class:`rlcore.GRPIConfig`, d = 30 or the method's largest)."""
    from ..control import GRPIConfig
    from ..representations import REGISTRY

    from ..control.grpi import grpi_method

    default = GRPIConfig()
    name = _setting(settings, "ctl_method", default.method, str, sorted(REGISTRY))
    method = grpi_method(name)      # the page's widgets: GRPI's own settings left out, Alg. 1's defaults
    params = {p.name: settings.get(f"ctl_{name}_{p.name}", p.default) for p in method.params}
    if name == "onehot":
        dim = mdp.n_states
    else:
        try:
            top = min(method.max_dim(mdp, params), MAX_APP_DIM)
        except InputError:
            top = MAX_APP_DIM
        top = max(top, method.min_dim)
        dim = _setting(settings, f"ctl_{name}_dim",
                       min(max(default.dim - default.dim % method.dim_step, method.min_dim), top), int)
        if not method.min_dim <= dim <= top:
            raise InputError(f"ctl_{name}_dim must be in {method.min_dim}..{top} here, not {dim}.")
    seed = _declared(settings, "ctl_seed")
    config = GRPIConfig.of(name, dim, params, graph=_declared(settings, "ctl_graph"),
                           num_walks=_declared(settings, "ctl_walks"),
                           walk_length=_declared(settings, "ctl_length"),
                           on_goal=_declared(settings, "ctl_on_goal"),
                           lspi_start=_declared(settings, "ctl_lspi_start"),
                           ties=_declared(settings, "ctl_ties") if name == "pvf" else default.ties)
    # N x T is bounded by GRPIConfig itself; the run is estimated as the page estimates it, and
    # the figures solve the maze twice (the optimal policy and V*), which the page has cached.
    check_budget(f"GRPI with {name} features of d = {dim}", grpi_seconds(mdp, config) + 2 * solve_seconds(mdp), 0,
                 f"reduce d, N x T or the ctl_{name}_... hyperparameters")
    return config, seed


def control_figures(view) -> dict:
    """The Control page's figures of the GRPI run of these settings (its "Learn" button), by key
    (:data:`rlcore.plots_control.GRPI_FIGURES`): :func:`rlcore.control.learned.run_grpi`, the
    rollout from ``ctl_start`` (default: the cell farthest from the goal under the optimal policy)."""
    from ..control import HORIZON, optimal_actions
    from ..control.learned import rollout_path, run_grpi
    from ..maze import cell_kinds
    from ..plots_control import grpi_figures
    from ..solvers import state_values

    mdp, maze = _control_maze(view)
    config, seed = grpi_config(mdp, view.settings)
    learned = run_grpi(mdp, config, seed, optimal_actions(mdp))
    live = np.flatnonzero(~mdp.terminal)
    start = _setting(view.settings, "ctl_start", int(live[np.argmax(learned.optimal_expected[live])]), int)
    if start not in set(live.tolist()):
        raise InputError(f"ctl_start must be a non-goal state of the maze (0..{mdp.n_states - 1}), not {start}.")
    path = rollout_path(mdp, learned.policy, seed, start)
    return grpi_figures(mdp, learned, state_values(mdp, "optimal"), config.dim, start, path,
                        kinds=cell_kinds(maze) if maze is not None else None, horizon=HORIZON)


def _control_maze(view):
    """``(mdp, maze)`` of a Control view, refused where the page shows no figure."""
    mdp, maze = _environment(view)
    if mdp.grid_shape is None or not mdp.action_deltas:
        raise InputError("The Control page draws mazes; these settings' environment is a graph without a grid.")
    if not mdp.terminal.any():
        raise InputError("This environment has no goal cell (G): GRPI's steps to the goal are undefined.")
    return mdp, maze


def control_preview(view):
    """The Control page's map before a run: the optimal policy over V* (:func:`rlcore.plots_control.preview_map`)."""
    from ..maze import cell_kinds
    from ..plots_control import preview_map
    from ..solvers import greedy_policy, state_values

    mdp, maze = _control_maze(view)
    values = state_values(mdp, "optimal")
    return preview_map(mdp, values, greedy_policy(mdp, values), kinds=cell_kinds(maze) if maze is not None else None)


def control_sweep_figure(view):
    """The Control page's Fig 4.8 sweep (its "Steps vs d" tab, ``ctl_fig_...`` with the page's
    defaults): every run of :func:`rlcore.control.steps_sweep.sweep_runs` through
    :func:`rlcore.run_sweep`, drawn by :func:`rlcore.plots_control.sweep_figure`.  Refused, as on
    the page, when a run or the whole sweep is estimated over its budget (each run by the
    page's :func:`rlcore.control.cost.grpi_seconds`, the sweep at most
    :data:`~rlcore.control.steps_sweep.MAX_SWEEP_SECONDS`)."""
    from ..control import HORIZON, GRPIConfig
    from ..control.steps_sweep import FIG_DIMS, MAX_SWEEP_SECONDS, exact_avg_steps, optimal_avg_steps, sweep_runs
    from ..plots_control import sweep_figure
    from ..representations import REGISTRY
    from ..sweep import run_sweep

    s = view.settings
    mdp, _ = _control_maze(view)
    methods = s.get("ctl_fig_methods", ["pvf", "random"])
    dims = s.get("ctl_fig_dims", [10, 20, 30, 50])
    if not (isinstance(methods, list) and methods and all(isinstance(m, str) and m in REGISTRY for m in methods)
            and len(set(methods)) == len(methods)):
        raise InputError(f"ctl_fig_methods must be a list of distinct representations ({', '.join(sorted(REGISTRY))}), "
                         f"not {methods!r:.60}.")
    if not (isinstance(dims, list) and dims and all(type(d) is int and d in FIG_DIMS for d in dims)
            and len(set(dims)) == len(dims)):
        raise InputError(f"ctl_fig_dims must be a list of distinct dimensions of {', '.join(map(str, FIG_DIMS))}, "
                         f"not {dims!r:.60}.")
    default = GRPIConfig()
    runs = _declared(s, "ctl_fig_runs")
    base = GRPIConfig(num_walks=_declared(s, "ctl_fig_walks"),
                      walk_length=_declared(s, "ctl_fig_length"))
    seed = _declared(s, "ctl_fig_seed")
    configs = sweep_runs(list(methods), sorted(dims), runs, base, seed)
    each = [grpi_seconds(mdp, c["config"]) for c in configs]
    if max(each) > BUDGET_SECONDS or sum(each) > MAX_SWEEP_SECONDS:
        raise InputError(f"This sweep would take about {sum(each):.0f} s (its slowest run "
                         f"{max(each):.0f} s), over the Control page's {MAX_SWEEP_SECONDS:.0f} s for a sweep and "
                         f"{BUDGET_SECONDS:.0f} s for a run: fewer runs, dimensions or representations.")
    results = run_sweep(exact_avg_steps, [dict(mdp=mdp, **c) for c in configs])
    values = np.array(results, dtype=float).reshape(len(methods), len(dims), runs)
    return sweep_figure([REGISTRY[m].label for m in methods], sorted(dims), values, len(results),
                        optimal_avg_steps(mdp), HORIZON, view.env or "maze")


def view_figures(view) -> tuple[str, ...]:
    """The keys of the view's figures (:data:`FIGURES`, its ``*`` filled in), its page's first first."""
    keys = FIGURES.get(view.page)
    if keys is None:
        raise InputError(f"The CLI exports views of the {', '.join(FIGURES)} pages; these settings are of "
                         f"the {view.page or 'home'} page (use the export menu in the app).")
    if view.page == "representations":
        return representation_figures(view.settings)
    if view.page == "studies":
        return (f"study_fig_{_study(view.settings)[0]}",)
    return keys


def figure_key(view, figure: str | None = None) -> str:
    """The key of the view's figure ``figure`` (default its page's first), checked; a figure of
    :data:`REFUSED` is refused with its reason."""
    refused = next((why for pattern, why in REFUSED.items() if figure and figure_matches(pattern, figure)), None)
    if refused is not None:
        raise InputError(f"The CLI does not recompute {figure[:40]}: {refused}.")
    keys = view_figures(view)
    key = figure or keys[0]
    if key not in keys:
        raise InputError(f"The {view.page} view has the figures {', '.join(keys)}, not {key!r:.40}.")
    return key


def _study(settings: dict):
    """``(study_id, quick, seed)`` of the Studies page's settings."""
    from ..studies import STUDIES

    study_id = _setting(settings, "study_id", sorted(STUDIES)[0], str, list(STUDIES))
    quick = _setting(settings, "study_quick", True, bool)
    seed = _setting(settings, "study_seed", 0, int)
    if seed < 0:
        raise InputError(f"study_seed must be at least 0, not {seed}.")
    return study_id, quick, seed


def deep_figures() -> dict:
    """The Deep traces page's stored curves (:func:`rlcore.studies.ch6_deep.stored_figures`): every
    game and step size (``deep_curves``) and each game at its best step size (``deep_curves_best``)."""
    from ..studies.ch6_deep import stored_figures

    stored = stored_figures()
    if not stored:
        raise InputError("No stored deep run: python -m rlcore reproduce fig6.7 writes one to your cache.")
    return {key: fig for key, (_, fig, _) in stored.items()}


def view_figure(view, figure: str | None = None):
    """``(key, figure)``: the plotly figure ``figure`` (a key of :data:`FIGURES`) of the view;
    the credit animation is not a plotly figure here (:func:`animation_data`)."""
    from .. import plots

    key = figure_key(view, figure)
    s = view.settings
    if key == ANIMATION:
        raise InputError(f"The credit animation ({ANIMATION}) exports as .gif or .csv.")
    if key.startswith("cr_trace"):
        return key, credit_trace_figures(view)[key]
    if key in MULTICHAIN_FIGURES:
        return key, multichain_figures(view)[key]
    if key == "control_preview":
        return key, control_preview(view)
    if key == "control_sweep_chart":
        return key, control_sweep_figure(view)
    if view.page == "control":
        return key, control_figures(view)[key]
    if view.page == "representations":
        return key, _representations_figure(view, key)
    if view.page == "deep":
        return key, deep_figures()[key]
    if view.page == "studies":
        from ..studies import STUDIES
        from ..studies.costs import check_study_budget

        study_id, quick, seed = _study(s)
        check_study_budget(study_id, quick, seed)      # the Studies page's limit: a full study is run on purpose
        study = STUDIES[study_id]
        return key, study.figure(study.run(quick=quick, seed=seed))
    from ..maze import cell_kinds
    from ..solvers import greedy_policy, state_values

    mdp, maze = _environment(view)
    scale = _declared(s, "maze_value_scale")
    kinds = cell_kinds(maze) if maze is not None else None
    if view.page == "editor":
        policy = _setting(s, "edit_policy", "random", str, ("random", "optimal"))
        return key, plots.editor_value_map(mdp, state_values(mdp, policy), policy, scale, kinds=kinds)
    arrows = _declared(s, "maze_arrows")
    policy = key.removeprefix("maze_")
    v = state_values(mdp, policy)
    return key, plots.value_map(mdp, v, policy, scale, kinds=kinds, greedy=greedy_policy(mdp, v) if arrows else None)


def run(args):
    path = Path(args.settings)
    try:
        with open(path, "rb") as f:         # at most one byte past the limit: /dev/zero never ends
            raw = f.read(MAX_SETTINGS_BYTES + 1)
    except OSError as err:
        raise InputError(f"Cannot read the settings file {args.settings}: {err.strerror}.") from None
    view = read_settings(raw)
    out = Path(args.out)
    fmt = out.suffix.lower().lstrip(".")
    if fmt not in FORMATS + ("csv", "gif"):
        raise InputError(f"--out must end in .png, .svg, .gif or .csv, not {out.name!r}.")
    # The format and the image's size are checked before anything is computed (0 is not "the default").
    key = figure_key(view, args.figure)
    if (key == ANIMATION) != (fmt == "gif") and fmt != "csv":
        raise InputError(f"The credit animation ({ANIMATION}) exports as .gif or .csv, not .{fmt}."
                         if key == ANIMATION else f"Only the credit animation ({ANIMATION}) exports as a GIF; "
                         f"{key} as .png, .svg or .csv.")
    for name in ("width", "height"):
        if getattr(args, name) is not None and getattr(args, name) < 1:
            raise InputError(f"--{name} must be a positive number of pixels, got {getattr(args, name)}.")
    image_size(args.width, args.height, args.scale)
    if key == ANIMATION:
        data = animation_data(view, fmt)
    else:
        key, fig = view_figure(view, key)
        data = (figure_csv(fig).encode("utf-8") if fmt == "csv" else
                figure_image(fig, fmt, width=args.width, height=args.height, scale=args.scale))
    try:
        write_atomic(out, data)              # whole or not at all: a new temporary file, renamed
    except OSError as err:
        raise InputError(f"Cannot write {args.out}: {err.strerror}.") from None
    return {"out": str(out), "page": view.page, "figure": key, "format": fmt, "bytes": len(data)}
