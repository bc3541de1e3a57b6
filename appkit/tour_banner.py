"""The guided walkthrough on the page a step opens: its text, question, Reveal, Back and Next.

Each page calls :func:`show` once, near its top.  The walkthroughs themselves (steps,
settings, questions and the functions that compute their answers) are data in
:mod:`rlcore.walkthroughs`; this module only draws the current step and moves between
steps.  Session keys (``tour_*``, outside the link's prefixes, so never in a link):
``tour_at`` = (chapter key, step index) of the walkthrough in progress, ``tour_goto``
= the page a button asked for, ``tour_revealed`` = the steps whose answer is shown,
``tour_saved`` = the user's environment and view settings from before the tour, which
ending the tour brings back (a drawn maze included).
"""

from __future__ import annotations

from pathlib import Path

import streamlit as st

from appkit import ui
from rlcore.walkthroughs import CHAPTERS, Chapter, Step

ACTIVE, GOTO, REVEALED, PRESS, SAVED = "tour_at", "tour_goto", "tour_revealed", "tour_press", "tour_saved"
PAGE_TITLES = {"pages/maze.py": "Maze & values", "pages/editor.py": "Maze editor",
               "pages/representations.py": "Representations", "pages/credit.py": "Credit assignment",
               "pages/studies.py": "Studies", "pages/control.py": "Control"}
_ROOT = Path(__file__).resolve().parent.parent


def available(step: Step) -> bool:
    """The step's page is part of this app (the Control page may not be, on older branches)."""
    return (_ROOT / step.page).exists()


def order() -> list[tuple[str, int]]:
    """(chapter key, step index) of every step whose page exists, in walkthrough order."""
    return [(c.key, k) for c in CHAPTERS.values() for k, s in enumerate(c.steps) if available(s)]


def go(chapter: str, k: int) -> None:
    """Button callback: set the step's settings (allowed before the rerun) and ask for its page."""
    step = CHAPTERS[chapter].steps[k]
    ss = st.session_state
    if ACTIVE not in ss:                 # the tour starts: keep what the user had, for its end
        ss[SAVED] = _view_state(ss)
    ss["env_source"] = "Preset"
    ss.update(step.state)
    ss[ACTIVE] = (chapter, k)
    ss[GOTO] = step.page
    if step.press:
        ss[PRESS] = (chapter, k)


def _view_state(ss) -> dict:
    """The session's environment (source, preset, drawn mazes, the choice) and every view's settings."""
    return {k: ss[k] for k in list(ss) if ui.is_settable_view_key(k)}


def end() -> None:
    """Button callback: end the tour and bring back the environment and settings from before it."""
    ss = st.session_state
    ss.pop(ACTIVE, None)
    saved = ss.pop(SAVED, None)
    if saved is None:
        return
    for key in set(_view_state(ss)) - set(saved):      # set by the tour's steps only
        ss.pop(key, None)
    ss.update(saved)


def _reveal(where: tuple) -> None:
    st.session_state.setdefault(REVEALED, set()).add(where)


def _press(step: Step) -> None:
    """Perform the step's page action once on arrival; ``ctl_learn``: the Control page's Learn
    button at the step's settings, by the page's own rule for a view that showed a run
    (``ctl_shown`` with no run yet: it learns, as on a link of such a view)."""
    ss = st.session_state
    if step.press == "ctl_learn":
        ss.pop("control_learned", None)
        ss["ctl_shown"] = True


def show(page: str) -> None:
    """Draw the walkthrough's current step at the top of ``page`` (e.g. ``"pages/maze.py"``)."""
    ss = st.session_state
    target = ss.pop(GOTO, None)
    if target is not None and target != page:
        st.switch_page(target)
    active = ss.get(ACTIVE)
    if active is None or active[0] not in CHAPTERS or not 0 <= active[1] < len(CHAPTERS[active[0]].steps):
        return
    chapter = CHAPTERS[active[0]]
    k = active[1]
    step = chapter.steps[k]
    if step.page != page:
        with st.container(border=True):
            st.caption(f"Guided tour in progress: *{step.title}* ({chapter.title}, step {k + 1}) is on the "
                       f"{PAGE_TITLES.get(step.page, step.page)} page.")
            left, right, _ = st.columns([1, 1, 3])
            left.button("Back to the step", key="tour_return", on_click=go, args=active, icon=":material/school:")
            right.button("End the tour", key="tour_end_away", on_click=end)
        return
    if ss.get(PRESS) == active:
        ss.pop(PRESS)
        _press(step)
    _banner(chapter, k, step)


def _banner(chapter: Chapter, k: int, step: Step) -> None:
    """Compact, so that the page's own figures follow close below: the text and Back / Next on
    the left, the question on the right (a fragment: Reveal reruns only the question, not the page)."""
    where = (chapter.key, k)
    steps = order()
    here = steps.index(where) if where in steps else 0
    with st.expander(f"Guided tour · {chapter.title.split(':')[0]} · step {k + 1} of {len(chapter.steps)}: **{step.title}**",
                     expanded=True, icon=":material/school:"):
        text_col, ask_col = st.columns([3, 2])
        with text_col:
            st.markdown(step.text)
            with st.container(horizontal=True):
                st.button("← Back", key="tour_back", disabled=here == 0, on_click=go, args=steps[max(here - 1, 0)])
                st.button("Next →", key="tour_next", disabled=here == len(steps) - 1, on_click=go,
                          args=steps[min(here + 1, len(steps) - 1)], type="primary")
                st.button("End the tour", key="tour_end", on_click=end,
                          help="Your environment and settings from before the tour come back.")
        with ask_col:
            _question(chapter.key, k)


@st.fragment
def _question(chapter_key: str, k: int) -> None:
    """Predict, then Reveal: the answer is computed by the step's function from rlcore."""
    step = CHAPTERS[chapter_key].steps[k]
    where = (chapter_key, k)
    pick = st.radio(f"**Predict:** {step.question}", step.choices, index=None, key=f"tour_pick_{chapter_key}_{k}")
    if where not in st.session_state.get(REVEALED, set()):
        st.button("Reveal the answer", key=f"tour_reveal_{chapter_key}_{k}", on_click=_reveal, args=(where,),
                  icon=":material/visibility:")
        return
    with st.spinner("Computing the answer…"):
        answer = step.answer()
    right = step.choices[answer.correct]
    verdict = ("" if pick is None else "Your prediction is right: " if pick == right
               else f"You predicted *{pick}*; the answer is ")
    st.success(f"{verdict}**{right}**. {answer.text}", icon=":material/lightbulb:")
    if answer.caveat:
        st.warning(answer.caveat, icon=":material/report:")
