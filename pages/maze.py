"""Maze & values: the exact value functions of the chosen environment."""

import streamlit as st

from appkit import downloads, tour_banner, ui, widgets
from rlcore.bellman import MAX_SWEEPS
from rlcore.plots_live import writes_cells
from rlcore.text import markdown_literal
from rlcore.views import MAZE
from rlcore.views import maze as maze_view

ui.require_app()
tour_banner.show("pages/maze.py")

choice, mdp = ui.current_env()
st.title(f"Maze & values — {markdown_literal(choice.label)}")
st.caption(f"{mdp.n_states} states, {mdp.n_actions} actions, γ = {mdp.gamma:g}. "
           "Values are exact (sparse linear solve for the random policy, policy iteration for the optimal one).")

arrows_col, scale_col = st.columns([1, 2])
with arrows_col:
    widgets.setting(MAZE, "maze_arrows")
with scale_col:
    widgets.setting(MAZE, "maze_value_scale")
kinds = ui.kinds(choice)
settings = ui.view_settings(MAZE)
data = ui.view_data(MAZE, choice, settings)
# the exact maps only: the live map is drawn by its panel below, which reruns on its own
figures = ui.view_figures(MAZE, choice, ui.load(choice), settings, {p: data[p] for p in maze_view.POLICIES})
left, right = st.columns(2)
for column, policy in ((left, "random"), (right, "optimal")):
    with column:
        v = data[policy][0]
        downloads.chart(figures[f"maze_{policy}"], key=f"maze_{policy}", data={"state": mdp.state_names(), "value": v})
        st.caption(f"min {v.min():.3g}, max {v.max():.3g}, mean {v.mean():.3g}")


def sweep(step: int | None) -> None:
    """One more sweep (``step`` 1), or back to V = 0 (None)."""
    k = st.session_state.get("maze_sweeps", 0)
    st.session_state["maze_sweeps"] = 0 if step is None else min(k + step, MAX_SWEEPS)


@st.fragment
def live_panel() -> None:
    """V_k of the chosen operator, one sweep per click (a fragment: only this panel reruns); the
    map carries the next sweeps too, which its own slider and play button step through in the browser."""
    op_col, k_col, step_col, reset_col = st.columns([2.2, 1, 0.8, 0.8], vertical_alignment="bottom")
    with op_col:
        widgets.setting(MAZE, "maze_operator")
    with k_col:
        widgets.setting(MAZE, "maze_sweeps")
    step_col.button("Sweep", key="maze_sweep_go", on_click=sweep, args=(1,), icon=":material/skip_next:",
                    width="stretch", help="Apply the operator once more to every cell.")
    reset_col.button("Reset", key="maze_reset_go", on_click=sweep, args=(None,), width="stretch", help="Back to V = 0.")
    live_settings = ui.view_settings(MAZE)
    live = ui.view_data(MAZE, choice, live_settings)["live"]
    fig = maze_view.figures(ui.load(choice), live_settings, {"live": live})["maze_live_map"]
    left, right = st.columns([3, 2])
    with left:
        downloads.chart(fig, key="maze_live_map", data={"state": mdp.state_names(), "value": live["values"]})
    with right:
        st.markdown(f"**k = {live['k']}** sweeps of {live['operator']} from V = 0.")
        bound = (f"at most γ^k × its largest value, γ = {mdp.gamma:g}: the operator is a γ-contraction"
                 if mdp.gamma < 1 else "γ = 1: no contraction, the values settle only because every walk ends")
        st.caption(f"Largest change in the last sweep: {live['last_change']:.3g}. Largest distance to the exact "
                   f"map above: {live['distance']:.3g} ({bound}).")
        if writes_cells(mdp) and len(live["frames"]) > 1:
            ahead, settled = live["frames"][-1][0], len(live["frames"]) <= maze_view.FRAMES_AHEAD
            st.caption(f"▶ play under the map (or its slider) steps on to k = {ahead} in the browser, one sweep "
                       f"every {maze_view.PLAY_MS / 1000:g} s" + (" (there the values have settled)" if settled else "")
                       + "; **Sweep** and the number above set the k a link opens on.")
        st.caption("Arrows: the greedy action of V_k. Under value iteration they settle on an optimal policy "
                   "long before the values stop moving.")
    ui.write_link(MAZE.path)      # a fragment's rerun does not reach app.py, which writes the link after a page


if not ui.lecture_mode():
    widgets.setting(MAZE, "maze_live")
if st.session_state.get("maze_live"):
    live_panel()

maze = ui.load(choice)[1]
if mdp.grid_shape is not None and kinds is not None:
    own = "; cells with their own reward: " + ", ".join(f"({r},{c}) {v:+g}" for (r, c), v in maze.rewards[:12]) + (
        " …" if len(maze.rewards) > 12 else "") if maze.rewards else ""
    st.markdown("Walls dark grey · ★ goal (+100, terminal) · ✕ danger (−10) · ○ start · "
                f"open squares: difficult access (a move in succeeds w.p. 0.2 instead of 0.9){own}.")
if maze is not None:
    text = st.expander("Maze text", key="_maze_text_open", on_change="rerun")
    if text.open:                      # a code block loads Streamlit's syntax highlighter: only when asked
        with text:
            st.code(maze.text, language=None)
            st.download_button("Download maze file", maze.text + "\n", file_name=f"{maze.name}.txt")
