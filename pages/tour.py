"""Guided tour: the thesis's argument in six steps, each opening a page on the right settings."""

import streamlit as st

STEPS = [
    dict(title="1. Values diffuse from the reward",
         text="On the two-room (Fig 4.3), the random policy's value is the reward diffused through the graph "
              "of states: smooth inside a room, with a sharp step at the wall. This geometry is what a good "
              "representation should capture (§4.1).",
         page="pages/maze.py", state={"env_preset": "two-room"}),
    dict(title="2. The Laplacian's eigenvectors",
         text="Proto-value functions are the smoothest eigenvectors of the graph Laplacian (§4.1.2). Open "
              "*Basis functions*: feature 2 splits the rooms, the next ones halve each room (Fig 4.4).",
         page="pages/representations.py",
         state={"env_preset": "two-room-small", "repr_0_method": "pvf", "repr_0_pvf_dim": 8}),
    dict(title="3. How many features does a value function need?",
         text="Move the dimension slider on the four-room: the least-squares error (eq. 4.10) falls as PVFs are "
              "added, and the error map shows where a few smooth features cannot follow the value function.",
         page="pages/representations.py",
         state={"env_preset": "four-room", "repr_0_method": "pvf", "repr_0_pvf_dim": 10}),
    dict(title="4. Learning the representation from walks",
         text="node2vec learns features from biased random walks (§4.1.3.1): compare it with PVFs at the same "
              "dimension, then look at its 2-D PCA coloured by room (Fig 5.2).",
         page="pages/representations.py",
         state={"env_preset": "four-room", "repr_compare": True, "repr_0_method": "pvf", "repr_0_pvf_dim": 20,
                "repr_1_method": "node2vec", "repr_1_node2vec_dim": 20}),
    dict(title="5. Credit assignment with expected traces",
         text="Press play: TD(0) updates one state, TD(λ) the rewarded trajectory, and ET(λ) also states of "
              "earlier episodes that tend to lead there (Fig 6.1). Click a cell to see its expected trace.",
         page="pages/credit.py", state={"cr_env": "open world (Fig 6.1)"}),
    dict(title="6. Check the thesis",
         text="Every figure reproduced here is a function of rlcore with the thesis's claim beside what it "
              "measures, agreement or not (REPRODUCTION.md).",
         page="pages/studies.py", state={"study_id": "fig4.4"}),
]


def go(step: dict) -> None:
    """Button callback: set the step's widgets (allowed before the rerun) and ask for its page."""
    st.session_state["env_source"] = "Preset"
    st.session_state.update(step["state"])
    st.session_state["tour_goto"] = step["page"]


target = st.session_state.pop("tour_goto", None)
if target is not None:
    st.switch_page(target)

st.title("Guided tour")
st.markdown("Six steps through the thesis for a class: each opens a page with the settings that make its "
            "point; come back here for the next one.")
for k, step in enumerate(STEPS):
    with st.container(border=True):
        st.subheader(step["title"])
        st.markdown(step["text"])
        st.button("Show me", key=f"tour_{k}", on_click=go, args=(step,))
