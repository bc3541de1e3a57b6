"""The Credit view's figures from its settings: the animation of the three learners (Fig 6.1-6.2), the
expected-trace maps (eq. 6.6) and the multi-chain figures (Fig 6.3-6.6), learned as the page learns them."""

from __future__ import annotations

from ..environments import load_env
from ..errors import InputError
from . import CREDIT_ENVS, CREDIT_STRIDES, CREDIT_VIEWS, maze_episodes
from .reading import declared, environment, schedule, setting

#: The animation's key in the app; it exports as a GIF or as its frames' values (CSV).
ANIMATION = "cr_anim"


def run_settings(settings: dict, n_states: int, open_world: bool) -> dict:
    """The first tab's learning settings (``cr_...``, the page's defaults), checked by their declarations:
    the keyword arguments of :func:`rlcore.credit.animation_views` (the page's run and export's alike)."""
    n_episodes = declared(settings, "cr_n") if open_world else declared(settings, "cr_n_env", maze_episodes(n_states))
    return dict(n_episodes=n_episodes, seed=declared(settings, "cr_seed"), lam=declared(settings, "cr_lam"),
                eta=declared(settings, "cr_eta"), alpha=schedule(settings, "cr_alpha"),
                beta=None if declared(settings, "cr_beta_same") else schedule(settings, "cr_beta"))


def credit_run(view) -> dict:
    """The Credit page's first tab for these settings: its environment and learners' settings
    (the page's defaults) and :func:`rlcore.credit.animation_views`' learning pass, as the page
    makes it (``ui.credit_views``)."""
    from ..credit import animation

    s = view.settings
    open_world = declared(s, "cr_env") == CREDIT_ENVS[0]
    if open_world:
        mdp, maze = load_env("open-world"), None
    else:
        mdp, maze = environment(view)
    if mdp.grid_shape is None:
        raise InputError("The Credit page's first tab draws grid environments; these settings' environment is a graph.")
    run = run_settings(s, mdp.n_states, open_world)
    summary, opening, opening_window = animation.animation_views(mdp, **run)
    return dict(mdp=mdp, maze=maze, run=run, summary=summary, opening=opening, opening_window=opening_window)


def credit_animation(view):
    """``(mdp, frames, labels, fps, zrange)``: the Credit page's animation (its first tab) for
    these settings, learned as the page learns it (:func:`rlcore.credit.animation_views`, and
    :func:`rlcore.credit.animation_frames` for another window or stride than it opens on)."""
    from ..credit import animation
    from ..figure_files import animation_labels, animation_zrange

    s = view.settings
    steps_view = declared(s, "cr_view") == CREDIT_VIEWS[0]
    stride = s.get("cr_stride", "auto")
    if stride not in CREDIT_STRIDES or isinstance(stride, bool):
        raise InputError(f"cr_stride must be one of {', '.join(map(str, CREDIT_STRIDES))}, not {stride!r:.40}.")
    fps = declared(s, "cr_speed")
    credit = credit_run(view)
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


def trace_figures(view) -> dict:
    """The Credit page's maps of the expected trace of the state ``cr_state`` (default: the
    last non-terminal one, as the page's), :func:`rlcore.plots.expected_trace_maps`: ET's
    learned ``z`` after the run (:func:`credit_run`) and the exact one of eq. 6.6
    (:func:`rlcore.credit.exact_expected_trace`).  A map the page cannot draw is refused with its reason."""
    from .. import plots
    from ..credit import animation, exact_expected_trace
    from ..maze import cell_kinds

    credit = credit_run(view)
    mdp, summary = credit["mdp"], credit["summary"]
    cells = [s for s in range(mdp.n_states) if not mdp.terminal[s]]
    state = setting(view.settings, "cr_state", cells[-1], int)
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


def multichain_figures(view) -> dict:
    """The Credit page's multi-chain figures for these settings: :func:`rlcore.credit.multichain_history`
    (refused over its budget, as on the page) drawn by :func:`multichain_draw`."""
    from ..credit import multichain_history

    run = multichain_settings(view.settings)
    history = multichain_history(**{k: v for k, v in run.items() if k != "n_seeds"}, seeds=range(run["n_seeds"]))
    return multichain_draw(run, history)


def animation_data(view, fmt: str) -> bytes:
    """The Credit page's animation as the app's "Export animation" makes it: a GIF
    (:func:`rlcore.figure_files.animation_gif`) or its frames' values (:func:`rlcore.figure_files.frames_csv`)."""
    from ..figure_files import animation_gif, frames_csv

    if fmt not in ("gif", "csv"):
        raise InputError(f"The credit animation ({ANIMATION}) exports as .gif or .csv, not .{fmt}.")
    mdp, frames, labels, fps, zrange = credit_animation(view)
    if fmt == "csv":
        return frames_csv(frames, mdp.state_names(), labels).encode("utf-8")
    return animation_gif(frames, mdp.grid_shape, mdp.coords, labels=labels, fps=fps, zrange=zrange)


def figure(view, key: str):
    """The Credit view's plotly figure ``key``: an expected-trace map or a multi-chain figure (the
    animation is not a plotly figure here: :func:`animation_data`)."""
    if key == ANIMATION:
        raise InputError(f"The credit animation ({ANIMATION}) exports as .gif or .csv.")
    if key.startswith("cr_trace"):
        return trace_figures(view)[key]
    return multichain_figures(view)[key]
