"""Studies: the thesis's figures and tables, recomputed, with its claim beside the result."""

import streamlit as st

from appkit import downloads, tour_banner, ui, widgets
from rlcore.budgets import BUDGET_SECONDS
from rlcore.studies import STUDIES
from rlcore.budgets.studies import study_seconds, within_budget
from rlcore.studies.verdicts import describe, study_verdicts
from rlcore.views import STUDIES as STUDIES_VIEW

ui.require_app()
tour_banner.show("pages/studies.py")

st.title("Studies: the thesis's figures, recomputed")
st.markdown("Each study recomputes one of the thesis's figures or tables from scratch and puts the thesis's "
            "claim beside what it measures. *Quick* settings finish in seconds; full settings follow the thesis "
            f"and can take minutes, so the app runs only what it estimates at {BUDGET_SECONDS:.0f} s or less, and "
            "for the rest gives the command that runs it on your own computer.")

study_id = widgets.setting(STUDIES_VIEW, "study_id", format_func=lambda i: f"{i} — {STUDIES[i].title}")
study = STUDIES[study_id]
left, right = st.columns([2, 1])
with right:
    quick = widgets.setting(STUDIES_VIEW, "study_quick")
    seed = widgets.setting(STUDIES_VIEW, "study_seed")
    # Estimated before any work (rlcore.budgets.studies: from this machine's measured seconds).
    estimate = study_seconds(study_id, quick)
    fits = within_budget(estimate)
    run = st.button(f"Run the study ({estimate.describe()})" if fits else "Run the study", type="primary",
                    key="study_run", disabled=not fits)
    if not fits:
        command = f"python -m rlcore reproduce {study_id}{' --quick' if quick else ''} --seed {seed} --out DIR"
        st.info(("This run has not been timed here" if estimate is None else
                 f"This run takes {estimate.describe()}") + f", over the {BUDGET_SECONDS:.0f} s one request may "
                f"hold the server. With the app's package installed, this command runs it on your own computer:\n\n`{command}`", icon=":material/terminal:")
with left:
    st.markdown(f"**The thesis:** {study.claim}")
    verdict = study_verdicts().get(study_id)
    if verdict is not None:
        # Written from full runs (REPRODUCTION.md's table); one line per reading of an unstated setting.
        st.markdown("**Verdict (from the full runs):**\n\n" + describe(verdict))

key = (study_id, quick, seed)
done = st.session_state.setdefault("study_results", {})
# A link (or a lecture view) to a shown study shows it again; only quick settings run
# unasked, since full ones can take minutes.
linked = st.session_state.get("study_shown", False) and quick
if fits and (run or key in done or linked):
    st.session_state["study_shown"] = True
    with st.spinner(f"Running {study_id}…"):
        data = ui.study_data(study_id, quick, seed)
    done[key] = True
    with left:
        st.markdown(f"**Measured here:** {study.summary(data)}")
    downloads.chart(study.figure(data), key=f"study_fig_{study_id}")
    with st.expander("The numbers (JSON)"):
        st.json(data, expanded=False)
elif fits:
    st.info("Press *Run the study* to compute it.")
