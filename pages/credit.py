"""Credit assignment: TD(0), TD(λ) and ET(λ) spreading reward information, side by side (Ch. 6)."""

import numpy as np
import streamlit as st

from pages import _ui
from rlcore import InputError, multichain_mdp, plots
from rlcore.credit import constant, per_episode, per_visit, rmse
from pages import _tour_banner
_tour_banner.show("pages/credit.py")

#: Frames sent to the browser for one animation: keeps the page light and the play smooth.
MAX_FRAMES = 600

st.title("Credit assignment: TD(λ) versus expected traces")
st.markdown(
    "All three learners see the **same episodes** of the environment's random policy; they differ only in "
    "how a TD error is credited to earlier states. TD(0) updates the current state, TD(λ) the states of "
    "the current episode (its eligibility trace), and ET(λ) every state that *tends* to precede the current "
    "one, also from earlier episodes (its expected trace z(s), Alg. 2)."
)


SCHEDULES = ["1/√k per episode (thesis §6.4.1)", "constant", "n(s)^-d per visit (thesis §6.4.2)"]


def schedule_controls(prefix: str, label: str, default: int = 0):
    """A step-size schedule from the widgets; a bad one shows st.error and ends the run."""
    try:
        return _schedule(prefix, label, default)
    except InputError as err:
        _ui.show_error(err)


def _schedule(prefix: str, label: str, default: int):
    kind = st.selectbox(f"{label} schedule", SCHEDULES, index=default, key=f"{prefix}_kind",
                        help="k is the episode number; n(s) counts visits to the state, the current one included.")
    if kind.startswith("constant"):
        return constant(st.number_input(f"{label}", min_value=0.0, max_value=1.0, value=0.1, step=0.01,
                                        key=f"{prefix}_value", format="%.3f"))
    if kind.startswith("n(s)"):
        return per_visit(st.number_input("exponent d", min_value=0.0, max_value=1.0, value=0.8, step=0.05,
                                         key=f"{prefix}_d"))
    return per_episode()


open_tab, chain_tab = st.tabs(["Open world and mazes (Fig 6.1-6.2)", "Multi-chain (Fig 6.3-6.6)"])

with open_tab:
    c1, c2, c3 = st.columns(3)
    with c1:
        where = st.radio("Environment", ["open world (Fig 6.1)", "the sidebar's environment"], key="cr_env",
                         help="The open world: the agent moves right or down at random; the bottom-right cell "
                              "ends the episode with +1 w.p. 0.2.")
        n_episodes = int(st.number_input("episodes", min_value=1, max_value=2000, value=100, step=10, key="cr_n"))
        seed = int(st.number_input("seed", min_value=0, value=0, step=1, key="cr_seed"))
    with c2:
        lam = st.slider("λ", 0.0, 1.0, 0.9, 0.05, key="cr_lam")
        eta = st.slider("η (ET only; η = 1 is TD(λ))", 0.0, 1.0, 0.0, 0.05, key="cr_eta")
    with c3:
        alpha = schedule_controls("cr_alpha", "α")
        beta_same = st.checkbox("β follows α", value=True, key="cr_beta_same")
        beta = None if beta_same else schedule_controls("cr_beta", "β")

    choice = _ui.EnvChoice("open-world") if where.startswith("open") else _ui.current_env()[0]
    mdp = _ui.load(choice)[0]
    if mdp.grid_shape is None:
        st.info("Animations draw grid environments; for the multi-chain use the next tab.")
        st.stop()
    try:
        with st.spinner("Running the three learners…"):
            frames = _ui.credit_frames(choice, n_episodes, seed, lam, eta, alpha, beta)
    except InputError as err:
        _ui.show_error(err)

    rewards = frames.reward_frames
    st.caption(f"{len(frames.state)} transitions; {len(rewards)} non-zero rewards, the first in episode "
               f"{int(frames.episode[rewards[0]]) + 1 if len(rewards) else '—'}.")
    view = st.radio("Frames", ["every step of a window of episodes", "one frame per episode"], horizontal=True,
                    key="cr_view")
    if view.startswith("every"):
        first_rewarded = int(frames.episode[rewards[0]]) if len(rewards) else 0
        lo, hi = st.slider("episodes shown", 1, n_episodes, (1, min(n_episodes, max(first_rewarded + 2, 10))),
                           key="cr_window")
        idx = np.flatnonzero((frames.episode >= lo - 1) & (frames.episode <= hi - 1))
    else:
        idx = np.flatnonzero(np.r_[frames.episode[1:] != frames.episode[:-1], True])
    if len(idx) > MAX_FRAMES:
        st.warning(f"Showing the first {MAX_FRAMES} of {len(idx)} frames: narrow the window to see the rest.")
        idx = idx[:MAX_FRAMES]
    labels = [f"ep {int(frames.episode[f]) + 1} · t {int(frames.step[f])}" for f in idx]
    marked = np.flatnonzero(np.isin(idx, rewards))
    paths = [frames.trajectory(int(f)) for f in idx]
    fig = plots.animated_state_maps(mdp, frames.values[idx], frames.labels, labels, paths=paths, marked=marked,
                                    zrange=(0.0, max(float(np.max(frames.values[idx])), 1e-9)),
                                    kinds=_ui.kinds(choice))
    st.plotly_chart(fig, key="cr_anim")
    st.caption("▶ plays in the browser; drag the slider to step. ★ marks a frame where a reward arrived; "
               "the pink line is the current episode's trajectory.")

    final = rmse(frames.values[-1].astype(float), frames.true_values, mdp.terminal)
    err = dict(zip(frames.labels, final))
    st.markdown("**RMSE against the true values after the last episode:** " +
                " · ".join(f"{k} {v:.3g}" for k, v in err.items()))

    st.subheader("The expected trace of a state (eq. 6.6)")
    names = mdp.state_names()
    cells = [s for s in range(mdp.n_states) if not mdp.terminal[s]]
    clicked = (st.session_state.get("cr_trace") or {}).get("selection", {}).get("points", [])
    clicked = [int(p["customdata"]) for p in clicked if p.get("customdata") in cells]
    if clicked and clicked != st.session_state.get("cr_last_click"):  # a new click on the map picks the state
        st.session_state["cr_state"] = clicked[0]
        st.session_state["cr_last_click"] = clicked
    st.session_state.setdefault("cr_state", cells[-1])
    state = st.selectbox("State (or click a cell of the left map)", cells, format_func=lambda s: names[s],
                         key="cr_state",
                         help="z(s): how much credit each state receives when a TD error occurs in s — "
                              "an estimate of the discounted, λ-weighted visits of its predecessors.")
    learned = frames.expected_trace(state)
    exact = _ui.exact_expected_traces(choice, lam)[state]
    span = (0.0, float(max(np.max(learned), np.max(exact), 1e-9)))
    left, right = st.columns(2)
    with left:
        st.plotly_chart(plots.state_map(mdp, learned, f"learned z({names[state]}) after episode {n_episodes}",
                                        kinds=_ui.kinds(choice), highlight=[state], zrange=span, clickable=True),
                        key="cr_trace", on_select="rerun", selection_mode="points")
    with right:
        st.plotly_chart(plots.state_map(mdp, exact, f"exact z({names[state]}) = E[e_t | S_t = s]",
                                        kinds=_ui.kinds(choice), highlight=[state], zrange=span),
                        key="cr_trace_exact")

with chain_tab:
    c1, c2, c3 = st.columns(3)
    with c1:
        m = st.select_slider("chains m", [1, 2, 4, 8, 16, 32, 64, 128], value=8, key="mc_m")
        n = int(st.number_input("chain length n", min_value=1, max_value=32, value=4, key="mc_n"))
    with c2:
        mc_lam = st.slider("λ", 0.0, 1.0, 0.9, 0.05, key="mc_lam")
        mc_eta = st.slider("η (ET)", 0.0, 1.0, 0.0, 0.05, key="mc_eta")
    with c3:
        mc_alpha = schedule_controls("mc_alpha", "α", default=2)
        mc_episodes = int(st.number_input("episodes", min_value=1, max_value=2048, value=256, key="mc_k"))
        mc_seeds = int(st.number_input("seeds", min_value=1, max_value=20, value=5, key="mc_seeds"))
    try:
        with st.spinner("Running TD(λ) and ET(λ) on the multi-chain…"):
            hist = _ui.multichain_history(m, n, mc_lam, mc_eta, mc_alpha, mc_episodes, mc_seeds)
    except InputError as err:
        _ui.show_error(err)
    chain_mdp = multichain_mdp(m, n)
    left, right = st.columns(2)
    for col, k in ((left, 0), (right, 1)):
        with col:
            st.plotly_chart(plots.state_map(chain_mdp, hist["values"][k][-1],
                                            f"{hist['labels'][k]}: values after {mc_episodes} episodes",
                                            zrange=(float(np.min(hist["true_values"])),
                                                    float(np.max(hist["true_values"])))), key=f"mc_graph_{k}")
    episodes = np.arange(1, mc_episodes + 1)
    st.plotly_chart(plots.curves(episodes, {lab: hist["rmse"][k] for k, lab in enumerate(hist["labels"])},
                                 f"RMSE over non-terminal states (mean of {mc_seeds} seeds)", "episode", "RMSE",
                                 log_y=True, errors={lab: hist["stderr"][k] for k, lab in enumerate(hist["labels"])}),
                    key="mc_rmse")
    first_states = [1 + i * n for i in range(m)]
    shown = first_states[: min(m, 8)]
    series = {f"{hist['labels'][k]} chain {i}": hist["values"][k][:, s]
              for k in range(2) for i, s in enumerate(shown)}
    st.plotly_chart(plots.curves(episodes, series, "Value of the first state of each chain over episodes "
                                 f"(true {hist['true_values'][shown[0]]:.3g})", "episode", "V"), key="mc_chains")
