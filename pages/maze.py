"""Maze & values: the exact value functions of the chosen environment."""

import streamlit as st

from appkit import downloads, tour_banner, ui, widgets
from rlcore.views import maze as maze_view
from rlcore.text import markdown_literal
from rlcore.views import MAZE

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
figures = maze_view.figures(ui.load(choice), settings, data)
left, right = st.columns(2)
for column, policy in ((left, "random"), (right, "optimal")):
    with column:
        v = data[policy][0]
        downloads.chart(figures[f"maze_{policy}"], key=f"maze_{policy}", data={"state": mdp.state_names(), "value": v})
        st.caption(f"min {v.min():.3g}, max {v.max():.3g}, mean {v.mean():.3g}")

if mdp.grid_shape is not None and kinds is not None:
    st.markdown("Walls dark grey · ★ goal (+100, terminal) · ✕ danger (−10) · ○ start · "
                "open squares: difficult access (a move in succeeds w.p. 0.2 instead of 0.9).")
maze = ui.load(choice)[1]
if maze is not None:
    text = st.expander("Maze text", key="_maze_text_open", on_change="rerun")
    if text.open:                      # a code block loads Streamlit's syntax highlighter: only when asked
        with text:
            st.code(maze.text, language=None)
            st.download_button("Download maze file", maze.text + "\n", file_name=f"{maze.name}.txt")
