"""Entry point: `streamlit run app.py`.

Every run: restore the view state (and, on a session's first run, read the link), draw
the sidebar environment picker, run the page, then mirror the view in the URL.
"""

import sys

import streamlit as st

from appkit import ui, widgets
from rlcore import InputError, svg_map

# While a session's script runs, the server's event loop (static files, websockets) waits for the
# GIL: at Python's default 5 ms switch interval a new tab's 50-odd JavaScript chunks took 0.2-0.5 s each
# while its own page ran (or another session's); at 0.5 ms about half as long (bench/bench_startup.py --chromium).
sys.setswitchinterval(0.0005)
st.set_page_config(page_title="Data-efficient RL, explored", page_icon=":material/explore:", layout="wide")


def home():
    st.title("Data-efficient reinforcement learning, explored")
    st.markdown(
        "This app lets you explore the ideas of the thesis *Advancing Data-Efficiency in Reinforcement "
        "Learning* (S. Madjiheurem) on mazes you choose or draw. "
        "It shows how representations learned on the graph of states (proto-value functions and their "
        "successors) approximate value functions with few dimensions, and how expected eligibility traces "
        "assign credit to states that were never on the rewarded path. "
        "Every number on screen is computed live by `rlcore`, the tested package underneath."
    )
    st.markdown(
        "- **Maze & values**: the exact value function of the random and the optimal policy, with the greedy policy.\n"
        "- **Maze editor**: draw a maze with the mouse (walls, goal, danger, difficult cells, start) and see how "
        "each change moves the values; every page then uses it.\n"
        "- **Representations**: pick a representation and a dimension; compare the fitted and the true values, "
        "the error against the dimension, a 2-D PCA of the features and the basis functions themselves.\n"
        "- **Control (GRPI)**: learn a policy from a few random walks (Alg. 1: samples, then a representation, "
        "then LSPI), its steps to the goal beside the optimal policy's; Fig 4.8 on a small scale; several tasks "
        "sharing one state2vec representation (§5.4).\n"
        "- **Credit assignment**: TD(0), TD(λ) and expected traces ET(λ) learning from the same episodes, "
        "animated side by side, and the multi-chain of Chapter 6.\n"
        "- **Studies**: the thesis's figures and tables recomputed, its claim beside the measured result.\n"
        "- **Deep traces**: online Q(λ) against QET(λ) on MinAtar games (needs the optional JAX stack).\n\n"
        "Pick an environment in the sidebar: a preset of the thesis, a maze you draw or paste, or a maze file; "
        "or follow the **Guided tour**, one walkthrough per chapter for a class. "
        "*Share this view* in the sidebar gives a link to exactly what you see, also as a lecture view "
        "without controls."
    )
    # The environment at a glance, as a picture: a chart would wait for plotly.js (see
    # ui.load_chart_code), the slowest part of a fresh tab.
    choice = st.session_state.get("env_choice") or ui.EnvChoice("four-room")
    try:
        mdp = ui.load(choice)[0]
    except InputError as err:
        st.caption(f"The sidebar's environment is not usable yet: {err}")
        return
    v = ui.values(choice, "random")      # a problem the solver refuses is shown as on every page
    left, _ = st.columns([3, 2])
    with left:
        st.image(svg_map.state_map_svg(mdp, v, f"{choice.label}: the random policy's values", kinds=ui.kinds(choice),
                                       scale="log"))
        st.caption("Bright cells are close to the goal. *Maze & values* explains this map; the sidebar changes "
                   "the environment.")
    ui.load_chart_code()


PAGES = [
    st.Page(home, title="About", icon=":material/home:", default=True),
    st.Page("pages/tour.py", title="Guided tour", icon=":material/school:"),
    st.Page("pages/maze.py", title="Maze & values", icon=":material/grid_on:"),
    st.Page("pages/editor.py", title="Maze editor", icon=":material/edit_square:"),
    st.Page("pages/representations.py", title="Representations", icon=":material/extension:"),
    st.Page("pages/control.py", title="Control (GRPI)", icon=":material/route:"),
    st.Page("pages/credit.py", title="Credit assignment", icon=":material/hourglass_top:"),
    st.Page("pages/studies.py", title="Studies", icon=":material/bar_chart:"),
    st.Page("pages/deep.py", title="Deep traces", icon=":material/neurology:"),
]

ui.restore_state()
lecture = ui.lecture_mode()
with ui.link_guard():
    ui.mono_style()
    if lecture:
        ui.lecture_style()
    # Off in .streamlit/config.toml until a first run gets here (a process-wide option: on for every
    # session from now on; a lecture view's navigation is hidden by its position instead).
    st.set_option("client.showSidebarNavigation", True)
    page = st.navigation(PAGES, position="hidden" if lecture else "sidebar")
    ui.environment_sidebar()
    ui.show_link_notice()
    with st.sidebar:
        # Drawn only while open: the links are code blocks, and Streamlit's code block brings
        # 1.5 MB of syntax highlighter that a fresh tab would otherwise load and run (~0.7 s here).
        share = st.expander("Share this view", icon=":material/link:", key=ui.SHARE_OPEN_KEY, on_change="rerun")
        share_slot = share.empty()

    def write_share_links():
        if share.open:
            with share_slot.container():
                ui.share_links(page.url_path)

    write_share_links()
    widgets.start_run()
    settings_line = st.empty() if lecture else None
    try:
        with ui.running_page():
            page.run()
    finally:
        ui.check_link_values(page.url_path)
    if settings_line is not None:     # the controls are hidden: say which settings the figures show
        settings_line.caption(widgets.settings_line(ui.environment_label()))
    write_share_links()
    ui.write_link(page.url_path)
