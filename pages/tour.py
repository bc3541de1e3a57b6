"""Guided tour: one walkthrough per thesis chapter; each step opens a page on the settings that
make its point, with its text, a question and Back / Next on that page (appkit/tour_banner.py).
The steps and the computations that answer their questions are in rlcore.walkthroughs."""

import streamlit as st

from appkit import tour_banner as banner
from appkit import ui
from rlcore.walkthroughs import CHAPTERS

#: Every step whose page exists, in order, as (chapter key, index); STEPS: their title, page and settings.
ORDER = banner.order()
STEPS = [dict(title=CHAPTERS[c].steps[k].title, text=CHAPTERS[c].steps[k].text, page=CHAPTERS[c].steps[k].page,
              state=CHAPTERS[c].steps[k].state) for c, k in ORDER]

ui.require_app()
banner.show("pages/tour.py")
st.title("Guided tour")
st.markdown("One walkthrough per chapter of the thesis, for a class. Each step opens a page on the settings "
            "that make its point; the step's text and a question are at the top of that page. **Predict** the "
            "answer, then **Reveal** it: it is computed live, on the step's settings, and where the numbers disagree "
            "with the thesis's story the step says so and why. *Back* and *Next* move through the steps.")
flat = {where: i for i, where in enumerate(ORDER)}
for chapter in CHAPTERS.values():
    with st.container(border=True):
        st.subheader(chapter.title)
        for k, step in enumerate(chapter.steps):
            text, button = st.columns([5, 1])
            with text:
                st.markdown(f"**{k + 1}. {step.title}** — {step.question}")
            with button:
                if (chapter.key, k) in flat:
                    st.button("Show me", key=f"tour_{flat[chapter.key, k]}", on_click=banner.go,
                              args=(chapter.key, k), use_container_width=True)
                else:
                    st.caption(f"needs the {banner.PAGE_TITLES.get(step.page, step.page)} page")
ui.load_chart_code()
