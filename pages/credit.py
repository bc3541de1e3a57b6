"""Credit assignment: TD(0), TD(λ) and ET(λ) spreading reward information, side by side (Ch. 6)."""

import numpy as np
import streamlit as st

from appkit import chart, downloads, tour_banner, ui, widgets
from rlcore import InputError, figure_files, plots
from rlcore.credit import animation, constant, per_episode, per_visit, rmse
from rlcore.views import credit as credit_view
from rlcore.views import CREDIT, CREDIT_ENVS, CREDIT_SCHEDULES, CREDIT_STRIDES, CREDIT_VIEWS, maze_episodes

ui.require_app()
tour_banner.show("pages/credit.py")

st.title("Credit assignment: TD(λ) versus expected traces")
st.markdown(
    "All three learners see the **same episodes** of the environment's random policy; they differ only in "
    "how a TD error is credited to earlier states. TD(0) updates the current state, TD(λ) the states of "
    "the current episode (its eligibility trace), and ET(λ) every state that *tends* to precede the current "
    "one, also from earlier episodes (its expected trace z(s), Alg. 2)."
)


def schedule_controls(prefix: str):
    """A step-size schedule from the widgets; a bad one shows st.error and ends the run."""
    try:
        return _schedule(prefix)
    except InputError as err:
        ui.show_error(err)


def _schedule(prefix: str):
    kind = widgets.setting(CREDIT, f"{prefix}_kind")
    if kind == CREDIT_SCHEDULES[1]:
        return constant(widgets.setting(CREDIT, f"{prefix}_value"))
    if kind == CREDIT_SCHEDULES[2]:
        return per_visit(widgets.setting(CREDIT, f"{prefix}_d"))
    return per_episode()


#: Plotly's toolbar would cover the panels' titles; the animation needs none of it.
NO_TOOLBAR = {"displayModeBar": False}


def open_world_view() -> None:
    """Fig 6.1-6.2: the three learners animated on the open world or the sidebar's grid."""
    c1, c2, c3 = st.columns(3)
    with c1:
        sidebar = ui.environment_label()
        where = widgets.setting(CREDIT, "cr_env", horizontal=False,
                                format_func=lambda e: f"{e} ({sidebar})" if e == CREDIT_ENVS[1] else e)
        open_world = where == CREDIT_ENVS[0]
        choice = ui.EnvChoice("open-world") if open_world else ui.current_env()[0]
        mdp = ui.load(choice)[0]
        # Random-walk episodes in a maze are ~50x longer than in the open world: fewer by default.
        if open_world:
            n_episodes = widgets.setting(CREDIT, "cr_n")
        else:
            n_episodes = widgets.draw(maze_episodes(mdp.n_states))
        seed = widgets.setting(CREDIT, "cr_seed")
    with c2:
        lam = widgets.setting(CREDIT, "cr_lam")
        widgets.setting(CREDIT, "cr_eta")
    with c3:                      # drawn (and a bad schedule shown) here; the run reads them below
        schedule_controls("cr_alpha")
        if not widgets.setting(CREDIT, "cr_beta_same"):
            schedule_controls("cr_beta")

    if mdp.grid_shape is None:
        st.info("Animations draw grid environments; for the multi-chain use the next tab.")
        return
    # The learners' settings as a link or a settings file names them (export reads the same).
    run = credit_view.run_settings(ui.session_settings(CREDIT), mdp.n_states, open_world)
    try:
        with st.spinner("Running the three learners…"):
            summary, opening, opening_window = ui.credit_views(choice, **run)
    except InputError as err:
        ui.show_error(err)

    rewarded = summary.reward_episodes
    first_rewarded = int(rewarded[0]) if rewarded.size else None
    if first_rewarded is None:
        st.warning(f"No reward occurred in these {n_episodes} episodes ({summary.n_transitions:,} transitions): "
                   "every learner's values are still 0. Add episodes or change the seed.")
    else:
        st.caption(f"{summary.n_transitions:,} transitions; {summary.n_rewards} non-zero rewards, the first in "
                   f"episode {first_rewarded + 1}.")

    v1, v2, v3 = st.columns([2, 2, 1])
    with v1:
        view = widgets.setting(CREDIT, "cr_view", horizontal=False)
    steps_view = view == CREDIT_VIEWS[0]
    with v2:
        # The window follows the first reward whenever the episodes change (a new seed, environment or
        # count); a session's first run keeps a valid window it was given (e.g. restored from a link).
        episodes_key = (choice, n_episodes, seed)
        given = st.session_state.get("cr_window")
        keep = ("credit_window_for" not in st.session_state and isinstance(given, (tuple, list)) and len(given) == 2
                and 1 <= given[0] <= given[1] <= n_episodes)
        if st.session_state.get("credit_window_for") != episodes_key:
            if not keep:
                st.session_state["cr_window"] = animation.default_window(first_rewarded, n_episodes)
            st.session_state["credit_window_for"] = episodes_key
        if n_episodes > 1:
            lo, hi = st.slider("episodes shown", 1, n_episodes, key="cr_window", disabled=not steps_view)
        else:  # a slider needs two ends: with one episode there is nothing to choose
            lo = hi = 1
            widgets.control_caption("Episodes shown: the only one, episode 1.")
        stride = st.select_slider("one frame every … steps", CREDIT_STRIDES, value="auto", key="cr_stride",
                                  disabled=not steps_view,
                                  help="Rewards and episode ends always get a frame; 'auto' shows every step "
                                       f"when the window has at most {animation.MAX_FRAMES} of them.")
    with v3:
        fps = widgets.setting(CREDIT, "cr_speed")
    try:
        frames = animation.shown_frames(
            (summary, opening, opening_window), steps_view, (lo, hi), None if stride == "auto" else int(stride),
            lambda w, every: ui.credit_frames(choice, **run, window=w, stride=every))
    except InputError as err:
        ui.show_error(err)
    paths = [frames.trajectory(f) for f in range(len(frames.episode))] if steps_view else None
    labels = figure_files.animation_labels(frames)             # what `rlcore export` labels them
    if frames.stride > 1:
        st.caption(f"One frame every {frames.stride} {'steps' if steps_view else 'episodes'} "
                   f"({len(labels)} frames; at most {animation.frame_cap(int(np.prod(mdp.grid_shape)))} here)"
                   + (", plus every reward and episode end." if steps_view else "."))
    bottom, top = figure_files.animation_zrange(frames.values)
    if first_rewarded is not None and top == bottom == 0.0:
        st.info(f"No reward in these frames yet, so every value is 0: the first reward arrives in episode "
                f"{first_rewarded + 1}.")
    fig = plots.animated_state_maps(mdp, frames.values, frames.labels, labels, paths=paths,
                                    marked=np.flatnonzero(frames.marked), zrange=(bottom, top),
                                    duration_ms=int(1000 / fps), kinds=ui.kinds(choice),
                                    start=int(np.argmax(frames.marked)) if steps_view else len(labels) - 1)
    chart.plotly_chart(fig, key="cr_anim", config=NO_TOOLBAR)
    downloads.animation_exports(frames, mdp, labels, fps, (bottom, top), key="cr_anim")
    st.caption("The animation opens on " + ("the first reward's frame" if steps_view else "the run's last episode")
               + "; |◀ reset goes to the first frame. The "
               "buttons and the slider run in the browser. ★ marks a frame where a reward arrived"
               + ("; the pink line is the current episode's recent path." if steps_view else
                  " (since the previous frame).") + " One colour scale for the three learners.")

    final = rmse(summary.final_values.astype(float), summary.true_values, mdp.terminal)
    err = dict(zip(summary.labels, final))
    st.markdown("**RMSE against the true values after the last episode:** " +
                " · ".join(f"{k} {v:.3g}" for k, v in err.items()))

    st.subheader("The expected trace of a state (eq. 6.6)")
    names = mdp.state_names()
    cells = [s for s in range(mdp.n_states) if not mdp.terminal[s]]
    clicked = chart.selection("cr_trace")["points"]
    clicked = [int(p["customdata"]) for p in clicked if p.get("customdata") in cells]
    if clicked and clicked != st.session_state.get("credit_last_click"):  # a new click on the map picks the state
        st.session_state["cr_state"] = clicked[0]
        st.session_state["credit_last_click"] = clicked
    if st.session_state.get("cr_state") not in cells:
        st.session_state["cr_state"] = cells[-1]
    label = "State (or click a cell of the left map)" if plots.clickable_grid(mdp) else "State"
    state = st.selectbox(label, cells, format_func=lambda s: names[s], key="cr_state",
                         help="z(s): how much credit each state receives when a TD error occurs in s — "
                              "an estimate of the discounted, λ-weighted visits of its predecessors.")
    learned = summary.expected_trace(state) if summary.expected_traces is not None else None
    try:
        exact = ui.exact_expected_traces(choice, lam)(state)
    except InputError as err:
        exact, exact_error = None, str(err)
    figures = plots.expected_trace_maps(mdp, state, learned, exact, n_episodes, kinds=ui.kinds(choice))
    left, right = st.columns(2)
    with left:
        if learned is None:
            st.info(f"ET's learned traces are kept up to {animation.KEEP_TRACES_BYTES // 2**20} MB; these episodes "
                    "visit too many states for that: use fewer episodes to see them.")
        else:
            downloads.chart(figures["cr_trace"], key="cr_trace", on_select="rerun", selection_mode="points",
                          config=NO_TOOLBAR)
    with right:
        if exact is None:
            st.info(exact_error)
        else:
            downloads.chart(figures["cr_trace_exact"], key="cr_trace_exact", config=NO_TOOLBAR)


def multichain_view() -> None:
    """Fig 6.3-6.6: TD(λ) and ET(λ) on the multi-chain, values and RMSE over episodes."""
    c1, c2, c3 = st.columns(3)
    with c1:
        m = widgets.setting(CREDIT, "mc_m")
        n = widgets.setting(CREDIT, "mc_n")
    with c2:
        mc_lam = widgets.setting(CREDIT, "mc_lam")
        mc_eta = widgets.setting(CREDIT, "mc_eta")
    with c3:
        mc_alpha = schedule_controls("mc_alpha")
        mc_episodes = widgets.setting(CREDIT, "mc_k")
        mc_seeds = widgets.setting(CREDIT, "mc_seeds")
    run = credit_view.multichain_settings(ui.view_settings(CREDIT))     # the widgets' values, as export reads them
    try:
        with st.spinner("Running TD(λ) and ET(λ) on the multi-chain…"):
            hist = ui.multichain_history(m, n, mc_lam, mc_eta, mc_alpha, mc_episodes, mc_seeds)
    except InputError as err:
        ui.show_error(err)
    figures = credit_view.multichain_draw(run, hist)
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
