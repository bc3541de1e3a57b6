"""The Credit view: TD(0), TD(λ) and ET(λ, η) on the open world or a maze (Fig 6.1-6.2), the error of
each against episodes over paired seeds, the expected trace of a state (eq. 6.6), and the multi-chain
(Fig 6.3-6.6), from the view's settings.

The view has parts, each computed from its own settings (:data:`PART_SETTINGS`), so that a click on a
state or a new window of episodes does not learn the three learners again:

* ``learn``: one learning pass of the animation's seed (:func:`rlcore.credit.animation_views`: the
  per-episode frames, the opening window's steps, ET's final traces);
* ``errors``: the error panel's paired runs over seeds (:func:`rlcore.credit.paired_error_curves`), on
  the same settings (a part of its own, so that the page draws the animation before it waits for them);
* ``window``: the steps of another window or stride than the one the page opens on;
* ``trace``: the exact expected trace of the state ``cr_state``;
* ``chain``: the multi-chain's history.

``compute(env, settings) -> data`` computes the part ``settings["part"]`` (the page keeps ``data`` in
the app's one cache, keyed by :func:`inputs`); ``figures(env, settings, data) -> {key: figure}``
draws them; ``figure(view, key)`` and :func:`animation_data` are the same for a settings document
(``rlcore export``).
"""

from __future__ import annotations

from ..environments import load_env
from ..errors import InputError
from . import CREDIT, CREDIT_ENVS, CREDIT_VIEWS, maze_episodes
from .reading import declared, environment, schedule

#: The animation's key in the app; it exports as a GIF, an MP4 or its frames' values (CSV).
ANIMATION = "cr_anim"
#: The error panel's key.
ERRORS = "cr_errors"
#: Formats the animation exports as.
ANIMATION_FORMATS = ("gif", "mp4", "csv")
_SCHEDULE = ("kind", "value", "d")
#: The settings each part is computed from.
PART_SETTINGS = {
    "learn": ("cr_env", "cr_n", "cr_n_env", "cr_seed", "cr_lam", "cr_eta", "cr_beta_same",
              *(f"{p}_{k}" for p in ("cr_alpha", "cr_maze_alpha", "cr_beta") for k in _SCHEDULE)),
    "trace": ("cr_lam", "cr_state"),
    "chain": tuple(s.name for s in CREDIT.settings if s.name.startswith("mc_")),
}
PART_SETTINGS["window"] = PART_SETTINGS["learn"] + ("cr_window", "cr_stride")
PART_SETTINGS["errors"] = PART_SETTINGS["learn"]


def inputs(settings: dict, part: str) -> dict:
    """The settings part ``part`` is computed from, hashable (a window as a tuple), with ``part`` itself."""
    out = {k: settings[k] for k in PART_SETTINGS[part] if k in settings}
    if isinstance(out.get("cr_window"), list):
        out["cr_window"] = tuple(out["cr_window"])
    return {**out, "part": part}


def is_open_world(settings: dict) -> bool:
    return declared(settings, "cr_env") == CREDIT_ENVS[0]


def run_settings(settings: dict, n_states: int, open_world: bool) -> dict:
    """The first tab's learning settings, checked by their declarations: the keyword arguments of
    :func:`rlcore.credit.animation_views` (and of the error panel's runs).  The open world learns with
    ``cr_n`` episodes and ``cr_alpha`` (the thesis's 1/√k, §6.4.1), a maze with ``cr_n_env`` and
    ``cr_maze_alpha`` (n(s)^-0.8 per visit, §6.4.2)."""
    n_episodes = declared(settings, "cr_n") if open_world else declared(settings, "cr_n_env", maze_episodes(n_states))
    alpha = schedule(settings, "cr_alpha" if open_world else "cr_maze_alpha")
    return dict(n_episodes=n_episodes, seed=declared(settings, "cr_seed"), lam=declared(settings, "cr_lam"),
                eta=declared(settings, "cr_eta"), alpha=alpha,
                beta=None if declared(settings, "cr_beta_same") else schedule(settings, "cr_beta"))


def window_of(settings: dict, n_episodes: int, opening_window: tuple) -> tuple:
    """``cr_window`` (1-based, inclusive), the opening window when not set, within the run's episodes."""
    window = declared(settings, "cr_window")
    if window is None:
        return tuple(opening_window)
    if window[1] > n_episodes:
        raise InputError(f"cr_window must be two episodes [first, last] in 1..{n_episodes}, not {list(window)}.")
    return tuple(window)


def _grid(mdp) -> None:
    if mdp.grid_shape is None:
        raise InputError("The Credit page's first tab draws grid environments; this environment is a graph.")


def _learn(mdp, settings: dict) -> dict:
    from ..credit import animation_views

    _grid(mdp)
    run = run_settings(settings, mdp.n_states, is_open_world(settings))
    summary, opening, opening_window = animation_views(mdp, **run)
    return dict(run=run, summary=summary, opening=opening, opening_window=opening_window)


def _errors(mdp, settings: dict) -> dict:
    from ..credit import paired_error_curves

    _grid(mdp)
    try:
        return dict(errors=paired_error_curves(mdp, **run_settings(settings, mdp.n_states, is_open_world(settings))))
    except InputError as err:       # the panel's own refusal (its budget): the rest of the view stands
        return dict(errors=str(err))


def _window(mdp, settings: dict) -> dict:
    from ..credit import animation_frames

    run = run_settings(settings, mdp.n_states, is_open_world(settings))
    window = declared(settings, "cr_window")
    if window is None or window[1] > run["n_episodes"]:
        raise InputError(f"cr_window must be two episodes [first, last] in 1..{run['n_episodes']}, not {window}.")
    stride = declared(settings, "cr_stride")
    frames = animation_frames(mdp, **run, view="steps", window=(window[0] - 1, window[1] - 1),
                              stride=None if stride == "auto" else stride)
    return dict(frames=frames)


def _trace(mdp, settings: dict) -> dict:
    from ..credit import exact_expected_trace

    state = trace_state(mdp, settings)
    try:
        return dict(state=state, exact=exact_expected_trace(mdp, declared(settings, "cr_lam"))(state))
    except InputError as err:
        return dict(state=state, exact=str(err))


def _chain(settings: dict) -> dict:
    from ..credit import multichain_history

    run = multichain_settings(settings)
    history = multichain_history(**{k: v for k, v in run.items() if k != "n_seeds"}, seeds=range(run["n_seeds"]))
    return dict(chain_run=run, history=history)


def compute(env, settings: dict) -> dict:
    """The data of part ``settings["part"]`` (see the module docstring) on ``env = (mdp, maze)``."""
    part = settings.get("part")
    if part == "learn":
        return _learn(env[0], settings)
    if part == "errors":
        return _errors(env[0], settings)
    if part == "window":
        return _window(env[0], settings)
    if part == "trace":
        return _trace(env[0], settings)
    if part == "chain":
        return _chain(settings)
    raise KeyError(f"The Credit view has no part {part!r}.")


def trace_cells(mdp) -> list:
    """The states whose expected trace the page shows: the non-terminal ones."""
    return [s for s in range(mdp.n_states) if not mdp.terminal[s]]


def trace_state(mdp, settings: dict) -> int:
    """``cr_state``, by default the last non-terminal state; refused when not a non-terminal state."""
    cells = trace_cells(mdp)
    state = declared(settings, "cr_state")
    state = cells[-1] if state is None else state
    if state not in cells:
        raise InputError(f"cr_state must be a non-terminal state of the environment (0..{mdp.n_states - 1}), "
                         f"not {state}.")
    return state


def shown_frames(settings: dict, data: dict):
    """The animation's frames for these settings: the per-episode view, the opening window's steps, or
    the ``window`` part's (``data["frames"]``) for another window or stride."""
    if declared(settings, "cr_view") != CREDIT_VIEWS[0]:
        return data["summary"]
    window = window_of(settings, data["run"]["n_episodes"], data["opening_window"])
    if window == tuple(data["opening_window"]) and declared(settings, "cr_stride") == "auto":
        return data["opening"]
    if "frames" not in data:
        raise KeyError("the window part's frames are needed for this window or stride")
    return data["frames"]


def needs_window(settings: dict, data: dict) -> bool:
    """True when the animation shows another window or stride than the learning pass recorded."""
    if declared(settings, "cr_view") != CREDIT_VIEWS[0]:
        return False
    window = window_of(settings, data["run"]["n_episodes"], data["opening_window"])
    return window != tuple(data["opening_window"]) or declared(settings, "cr_stride") != "auto"


def figures(env, settings: dict, data: dict) -> dict:
    """The figures the data's parts allow: the animation (``cr_anim``, with the true V as a fourth
    map) from ``learn`` (and ``window``), the error panel (``cr_errors``) from ``errors``, the
    expected-trace maps (``cr_trace``, ``cr_trace_exact``) from ``learn`` and ``trace``, the
    multi-chain's from ``chain``."""
    from .. import plots
    from ..credit import figures as credit_figures
    from ..maze import cell_kinds

    mdp, maze = env
    kinds = cell_kinds(maze) if maze is not None else None
    out = {}
    if "summary" in data:
        frames = shown_frames(settings, data)
        out[ANIMATION] = credit_figures.animation_figure(mdp, frames, kinds=kinds)
    if "errors" in data and not isinstance(data["errors"], str):
        out[ERRORS] = credit_figures.error_figure(data["errors"])
    if "exact" in data and "summary" in data:
        summary, state = data["summary"], data["state"]
        learned = summary.expected_trace(state) if summary.expected_traces is not None else None
        exact = None if isinstance(data["exact"], str) else data["exact"]
        out.update(plots.expected_trace_maps(mdp, state, learned, exact, data["run"]["n_episodes"], kinds=kinds))
    if "history" in data:
        out.update(multichain_draw(data["chain_run"], data["history"]))
    return out


def multichain_settings(settings: dict) -> dict:
    """The multi-chain tab's settings (``mc_...``, the page's defaults), checked by their declarations:
    the keyword arguments of :func:`rlcore.credit.multichain_history` (without the seeds' range)."""
    return dict(m=declared(settings, "mc_m"), n=declared(settings, "mc_n"), lam=declared(settings, "mc_lam"),
                eta=declared(settings, "mc_eta"), alpha=schedule(settings, "mc_alpha"),
                n_episodes=declared(settings, "mc_k"), n_seeds=declared(settings, "mc_seeds"))


def multichain_draw(run: dict, history: dict) -> dict:
    """The multi-chain figures (:func:`rlcore.plots.multichain_figures`) of ``run``'s learning ``history``."""
    from .. import plots
    from ..environments import multichain_mdp

    return plots.multichain_figures(multichain_mdp(run["m"], run["n"]), history, run["m"], run["n"],
                                    run["n_episodes"], run["n_seeds"])


def document_env(view):
    """``(mdp, maze or None)`` of a settings document's first tab: the open world or its environment."""
    if is_open_world(view.settings):
        return load_env("open-world"), None
    return environment(view)


def document_data(view, parts: tuple) -> tuple:
    """``(env, data)``: the document's parts computed as the page computes them."""
    env = document_env(view)
    data = {}
    for part in parts:
        data.update(compute(env, inputs(view.settings, part)))
        if part == "learn" and needs_window(view.settings, data):
            data.update(compute(env, inputs(view.settings, "window")))
    return env, data


def credit_animation(view):
    """``(mdp, frames, labels, fps, zrange)``: the Credit page's animation for a settings document, as
    the page learns it (its ``learn`` part, and its ``window`` part for another window or stride)."""
    from ..credit.figures import value_range
    from ..figure_files import animation_labels

    (mdp, _), data = document_data(view, ("learn",))
    frames = shown_frames(view.settings, data)
    return mdp, frames, animation_labels(frames), float(declared(view.settings, "cr_speed")), value_range(frames)


def animation_data(view, fmt: str) -> bytes:
    """The Credit page's animation as its "Export animation" makes it: a GIF or an MP4 with the goal,
    start, agent path and reward marks (:mod:`rlcore.credit.movie`), or its frames' values (CSV)."""
    from ..credit import movie
    from ..figure_files import animation_labels, frames_csv

    if fmt not in ANIMATION_FORMATS:
        raise InputError(f"The credit animation ({ANIMATION}) exports as .gif, .mp4 or .csv, not .{fmt}.")
    (mdp, maze), data = document_data(view, ("learn",))
    frames = shown_frames(view.settings, data)
    if fmt == "csv":
        return frames_csv(frames, mdp.state_names(), animation_labels(frames)).encode("utf-8")
    return movie.animation_movie(mdp, frames, maze, fmt, fps=float(declared(view.settings, "cr_speed")))


def figure(view, key: str):
    """The Credit view's plotly figure ``key`` for a settings document (the animation exports as a
    movie or CSV: :func:`animation_data`)."""
    if key == ANIMATION:
        raise InputError(f"The credit animation ({ANIMATION}) exports as .gif, .mp4 or .csv.")
    if key.startswith("mc_"):
        return figures((None, None), view.settings, compute(None, inputs(view.settings, "chain")))[key]
    if key == ERRORS:
        env, data = document_data(view, ("errors",))
        if isinstance(data["errors"], str):                       # the panel's refusal, with its reason
            raise InputError(data["errors"])
    else:
        env, data = document_data(view, ("learn", "trace"))
    shown = figures(env, view.settings, data)
    if key == "cr_trace_exact" and isinstance(data.get("exact"), str):       # e.g. a policy that never ends
        raise InputError(data["exact"])
    if key == "cr_trace" and key not in shown:
        raise InputError("ET's learned traces are not kept for these episodes (too many states visited): "
                         "use fewer episodes (cr_n / cr_n_env).")
    if key not in shown:
        raise InputError(f"The credit view has no figure {key!r:.40} for these settings.")
    return shown[key]
