"""Credit assignment: TD(0), TD(λ) and ET(λ) spreading reward information, side by side (Ch. 6).

A thin page over its view (:mod:`rlcore.views.credit`): it draws the view's settings, computes the
view's parts through the app's one cache (``ui.view_data``) and draws the view's figures."""

import streamlit as st

from appkit import chart, downloads, tour_banner, ui, widgets
from rlcore.credit import animation, error_curves
from rlcore.credit.figures import value_range
from rlcore import plots
from rlcore.views import credit as credit_view
from rlcore.views import CREDIT, CREDIT_ENVS, CREDIT_SCHEDULES, CREDIT_VIEWS, maze_episodes

ui.require_app()
tour_banner.show("pages/credit.py")

st.title("Credit assignment: TD(λ) versus expected traces")
st.markdown(
    "All three learners see the **same episodes** of the environment's random policy; they differ only in "
    "how a TD error is credited to earlier states. TD(0) updates the current state, TD(λ) the states of "
    "the current episode (its eligibility trace), and ET(λ) every state that *tends* to precede the current "
    "one, also from earlier episodes (its expected trace z(s), Alg. 2)."
)

#: Plotly's toolbar would cover the panels' titles; the animation needs none of it.
NO_TOOLBAR = {"displayModeBar": False}


def schedule_widgets(prefix: str) -> None:
    """A step-size schedule's widgets: its kind, then the value or the exponent it takes."""
    kind = widgets.setting(CREDIT, f"{prefix}_kind")
    if kind == CREDIT_SCHEDULES[1]:
        widgets.setting(CREDIT, f"{prefix}_value")
    elif kind == CREDIT_SCHEDULES[2]:
        widgets.setting(CREDIT, f"{prefix}_d")


def follow_first_reward(key: tuple, first_rewarded, n_episodes: int) -> None:
    """The window follows the first reward whenever the episodes change (a new seed, environment or
    count); a session's first run keeps a valid window it was given (e.g. restored from a link)."""
    given = st.session_state.get("cr_window")
    keep = ("credit_window_for" not in st.session_state and isinstance(given, (tuple, list)) and len(given) == 2
            and 1 <= given[0] <= given[1] <= n_episodes)
    if st.session_state.get("credit_window_for") != key:
        if not keep:
            st.session_state["cr_window"] = animation.default_window(first_rewarded, n_episodes)
        st.session_state["credit_window_for"] = key


def open_world_view() -> None:
    """Fig 6.1-6.2: the three learners animated on the open world or the sidebar's grid, their error
    over paired seeds beside them, and the expected trace of a state."""
    c1, c2, c3 = st.columns(3)
    with c1:
        sidebar = ui.environment_label()
        where = widgets.setting(CREDIT, "cr_env", horizontal=False,
                                format_func=lambda e: f"{e} ({sidebar})" if e == CREDIT_ENVS[1] else e)
        open_world = where == CREDIT_ENVS[0]
        choice = ui.EnvChoice("open-world") if open_world else ui.current_env()[0]
        mdp, maze = ui.load(choice)
        n_episodes = widgets.setting(CREDIT, "cr_n") if open_world else widgets.draw(maze_episodes(mdp.n_states))
        seed = widgets.setting(CREDIT, "cr_seed")
    with c2:
        widgets.setting(CREDIT, "cr_lam")
        widgets.setting(CREDIT, "cr_eta")
    with c3:
        schedule_widgets("cr_alpha" if open_world else "cr_maze_alpha")
        if not widgets.setting(CREDIT, "cr_beta_same"):
            schedule_widgets("cr_beta")
    if mdp.grid_shape is None:
        st.info("Animations draw grid environments; for the multi-chain use the next tab.")
        return

    settings = ui.session_settings(CREDIT)
    with st.spinner("Running the three learners…"):
        data = dict(ui.view_data(CREDIT, choice, credit_view.inputs(settings, "learn")))
    summary = data["summary"]
    rewarded = summary.reward_episodes
    first_rewarded = int(rewarded[0]) if rewarded.size else None
    if first_rewarded is None:
        st.warning(f"No reward occurred in these {n_episodes} episodes ({summary.n_transitions:,} transitions): "
                   "every learner's values are still 0. Add episodes or change the seed.")
    else:
        st.caption(f"Seed {seed}: {summary.n_transitions:,} transitions; {summary.n_rewards} non-zero rewards, the "
                   f"first in episode {first_rewarded + 1}.")

    v1, v2, v3 = st.columns([2, 2, 1])
    with v1:
        steps_view = widgets.setting(CREDIT, "cr_view", horizontal=False) == CREDIT_VIEWS[0]
    with v2:
        follow_first_reward((choice, n_episodes, seed), first_rewarded, n_episodes)
        window = CREDIT.setting("cr_window")      # its bounds are the run's episodes
        if n_episodes > 1:
            lo, hi = st.slider(window.label, 1, n_episodes, key=window.name, disabled=not steps_view, help=window.help)
            if steps_view:
                widgets.note(window.label, f"{lo}–{hi}")
        else:  # a slider needs two ends: with one episode there is nothing to choose
            st.session_state["cr_window"] = (1, 1)
            widgets.control_caption("Episodes shown: the only one, episode 1.")
        widgets.setting(CREDIT, "cr_stride", disabled=not steps_view)
    with v3:
        fps = widgets.setting(CREDIT, "cr_speed")
    settings = ui.session_settings(CREDIT)
    if credit_view.needs_window(settings, data):
        data.update(ui.view_data(CREDIT, choice, credit_view.inputs(settings, "window")))

    cells = credit_view.trace_cells(mdp)
    clicked = chart.selection("cr_trace")["points"]
    clicked = [int(p["customdata"]) for p in clicked if p.get("customdata") in cells]
    if clicked and clicked != st.session_state.get("credit_last_click"):  # a new click on the map picks the state
        st.session_state["cr_state"] = clicked[0]
        st.session_state["credit_last_click"] = clicked
    if st.session_state.get("cr_state") not in cells:
        st.session_state["cr_state"] = cells[-1]
    data.update(ui.view_data(CREDIT, choice, credit_view.inputs(ui.session_settings(CREDIT), "trace")))
    figures = dict(ui.view_figures(CREDIT, choice, (mdp, maze), ui.session_settings(CREDIT), data))

    frames = credit_view.shown_frames(settings, data)
    maps, panel = st.columns([5, 2])
    with maps:
        chart.plotly_chart(figures[credit_view.ANIMATION], key=credit_view.ANIMATION, config=NO_TOOLBAR,
                           player={"fps": fps})
        downloads.animation_exports(frames, mdp, maze, float(fps), key="cr_anim")
        low, high = value_range(frames)
        true = summary.true_values
        learned_top = float(frames.values.max())
        over = (f" Learned values reach {learned_top:.3g} where the true V is at most {true.max():.3g}: the scale "
                "extends to them, so the overshoot shows as colours brighter than any true value."
                if learned_top > true.max() * 1.05 else "")
        st.caption(("Every step of the chosen episodes; the animation opens on the first reward's frame. "
                    "The pink line is the current episode's recent path, ★ a frame where a reward arrived. "
                    if steps_view else "One frame per episode; ★ marks an episode with a reward. ") +
                   "The buttons, the speed and the slider run in the browser. "
                   f"One linear colour scale, {low:.3g} to {high:.3g}, for the three learners and the true V "
                   "(nothing clipped)." + over)
        if frames.stride > 1:
            st.caption(f"One frame every {frames.stride} {'steps' if steps_view else 'episodes'} "
                       f"({len(frames.t)} frames; at most {animation.frame_cap(mdp.grid_shape[0] * mdp.grid_shape[1])} "
                       "here)" + (", plus every reward and episode end." if steps_view else "."))
    with panel:
        with st.spinner(f"The error panel: the three learners on {error_curves.ERROR_SEEDS} seeds…"):
            errors = ui.view_data(CREDIT, choice, credit_view.inputs(settings, "errors"))["errors"]
        figures.update(ui.view_figures(CREDIT, choice, (mdp, maze), settings, {"errors": errors}))
        if isinstance(errors, str):
            st.info(errors)
        else:
            downloads.chart(figures[credit_view.ERRORS], key="cr_errors", config=NO_TOOLBAR)
            st.markdown(error_curves.statement(errors))
            behind = error_curves.verdict(*(x[-1] for x in errors.difference(2, 1))) == "behind"
            if behind and open_world and st.session_state.get("cr_beta_same", True):
                st.caption("The thesis reports ET(λ) ahead here (Fig 6.2). Its text's β = 1/√k starts ET's expected "
                           "traces damped; with β = n(s)^-1 (untick “β follows α”, then n(s)^-d per visit, d = 1) "
                           "z(s) is the mean of the traces seen in s (Prop. 2), and ET(λ) comes out ahead.")
            if len(errors.seeds) < errors.requested_seeds:
                st.caption(f"{len(errors.seeds)} of {errors.requested_seeds} seeds fit this page's time budget here.")

    st.subheader("The expected trace of a state (eq. 6.6)")
    names = mdp.state_names()
    label = "State (or click a cell of the left map)" if plots.clickable_grid(mdp) else "State"
    state = CREDIT.setting("cr_state")            # its options are the environment's states
    widgets.note(state.label, names[st.selectbox(label, cells, format_func=lambda s: names[s], key=state.name,
                                                 help=state.help)])
    left, right = st.columns(2)
    with left:
        if "cr_trace" not in figures:
            st.info(f"ET's learned traces are kept up to {animation.KEEP_TRACES_BYTES // 2**20} MB; these episodes "
                    "visit too many states for that: use fewer episodes to see them.")
        else:
            downloads.chart(figures["cr_trace"], key="cr_trace", on_select="rerun", selection_mode="points",
                            config=NO_TOOLBAR)
    with right:
        if "cr_trace_exact" not in figures:
            st.info(data["exact"])
        else:
            downloads.chart(figures["cr_trace_exact"], key="cr_trace_exact", config=NO_TOOLBAR)


def multichain_view() -> None:
    """Fig 6.3-6.6: TD(λ) and ET(λ) on the multi-chain, values and RMSE over episodes."""
    c1, c2, c3 = st.columns(3)
    with c1:
        widgets.setting(CREDIT, "mc_m")
        widgets.setting(CREDIT, "mc_n")
    with c2:
        widgets.setting(CREDIT, "mc_lam")
        widgets.setting(CREDIT, "mc_eta")
    with c3:
        schedule_widgets("mc_alpha")
        widgets.setting(CREDIT, "mc_k")
        widgets.setting(CREDIT, "mc_seeds")
    with st.spinner("Running TD(λ) and ET(λ) on the multi-chain…"):
        chain = ui.EnvChoice("multichain")
        data = ui.view_data(CREDIT, chain, credit_view.inputs(ui.view_settings(CREDIT), "chain"))
    figures = ui.view_figures(CREDIT, chain, (None, None), ui.view_settings(CREDIT), data)
    left, right = st.columns(2)
    for col, k in ((left, 0), (right, 1)):
        with col:
            downloads.chart(figures[f"mc_graph_{k}"], key=f"mc_graph_{k}")
    downloads.chart(figures["mc_rmse"], key="mc_rmse")
    downloads.chart(figures["mc_chains"], key="mc_chains")


# Only the open tab runs (a tab change reruns): the other tab's learners and figures would
# cost every rerun of this page, on the server and in the browser, for nothing on screen.
open_tab, chain_tab = widgets.tabs(CREDIT, "cr_tab")
with open_tab:
    if open_tab.open:
        open_world_view()
with chain_tab:
    if chain_tab.open:
        multichain_view()
