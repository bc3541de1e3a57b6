"""Entry point: `streamlit run app.py`.

The sidebar environment picker lives here so that it renders on every page and keeps
its state when the user moves between pages.
"""

import streamlit as st

from pages import _ui

st.set_page_config(page_title="Data-efficient RL, explored", page_icon="🧭", layout="wide")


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
        "- **Representations**: pick a representation and a dimension; compare the fitted and the true values, "
        "the error against the dimension, a 2-D PCA of the features and the basis functions themselves.\n"
        "- **Credit assignment**: TD(0), TD(λ) and expected traces ET(λ) learning from the same episodes, "
        "animated side by side, and the multi-chain of Chapter 6.\n"
        "- **Studies**: the thesis's figures and tables recomputed, its claim beside the measured result.\n\n"
        "Pick an environment in the sidebar: a preset of the thesis, a maze you type, or a maze file; "
        "or follow the **Guided tour**, six steps through the thesis for a class."
    )


PAGES = [
    st.Page(home, title="About", icon="🏠", default=True),
    st.Page("pages/tour.py", title="Guided tour", icon="🎓"),
    st.Page("pages/maze.py", title="Maze & values", icon="🗺️"),
    st.Page("pages/representations.py", title="Representations", icon="🧩"),
    st.Page("pages/credit.py", title="Credit assignment", icon="⏳"),
    st.Page("pages/studies.py", title="Studies", icon="📊"),
]

_ui.environment_sidebar()
st.navigation(PAGES).run()
