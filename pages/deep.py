"""Deep traces: online Q(lambda) vs QET(lambda) on MinAtar games (thesis §6.4.4-6.5, Fig 6.7-6.8)."""

import streamlit as st

from appkit import downloads, tour_banner, ui
from rlcore import InputError
from rlcore.deep.config import GAME_NAMES, INSTALL_HINT, jax_installed
from rlcore.deep.frames import RANDOM_ACTIONS, stored_first_frames
from rlcore.deep.render import frame_rgb
from rlcore.studies.ch6_deep import SETTINGS, curves_figure, run_curves, stored_figures, summary
from rlcore.text import markdown_literal

ui.require_app()
tour_banner.show("pages/deep.py")

MAX_FRAMES = 20_000

st.title("Deep traces")
st.markdown(
    "A small DQN-style network (one conv layer, one dense layer, a linear head) learns **online** from a "
    "single stream of experience, no replay. **Q(λ)** keeps accumulating traces for all weights (Alg. 3); "
    "**QET(λ)** learns an *expected* trace z(s, a) = Θₐ x(s) for the head only, the 'predecessor feature "
    "trick' (Alg. 4). Updates are ADAM-ified, λ = 0.95, β = 0.1. The thesis ran Atari for 100M frames on "
    "TPUs; here the games are their 10×10 MinAtar versions on two CPU cores, so runs are far shorter.")

have_jax = jax_installed()
if not have_jax:
    st.info(f"Running the agents needs JAX, which is not installed here: `{INSTALL_HINT}`. "
            "The stored curves below need nothing extra.")
# The page opens on stored data (the curves, the games' frames): JAX is imported, and one game
# compiled, only when a run is asked for.
st.subheader("What the agent sees")
try:
    first_frames = stored_first_frames()
except InputError as err:
    st.error(markdown_literal(str(err)))
    first_frames = {}
for col, (game, (frame, channels)) in zip(st.columns(len(GAME_NAMES)), first_frames.items()):
    col.image(frame_rgb(frame), caption=f"{game.replace('_', ' ')}: 10×10×{frame.shape[2]} frame",
              width="stretch")
    col.caption("Channels (colours in order): " + ", ".join(channels))
if first_frames:
    st.caption(f"Each game after {RANDOM_ACTIONS} random actions from its start (seed 0), stored with the app.")

st.subheader("Stored curves of the last full runs")


def _about(data: dict) -> str:
    return (f"{data['frames_per_run']:,} frames per run, seeds {data['seeds']}, step sizes "
            f"{', '.join(f'{x:g}' for x in data['lrs'])}; mean ± standard error over seeds, return per episode "
            f"in windows of {data['bin_frames'] * data['window']:,} frames. Paired by seed: {summary(data)}")


try:
    stored = stored_figures()
except InputError as err:                 # a damaged file: say which, and go on with the page
    st.error(markdown_literal(str(err)))
    stored = {}
if not stored:
    st.warning("No stored run: `python -m rlcore reproduce fig6.7` writes one to your cache.")
if "deep_curves" in stored:
    data, fig, source = stored["deep_curves"]
    st.markdown(f"**Fig 6.7: {', '.join(g.replace('_', ' ') for g in data['games'])} at each step size**")
    downloads.chart(fig, key="deep_curves", page="deep", width="stretch")
    st.caption(f"{_about(data)} Shown: {markdown_literal(source)}.")
if "deep_curves_best" in stored:
    data, fig, source = stored["deep_curves_best"]
    st.markdown(f"**Fig 6.8: {', '.join(g.replace('_', ' ') for g in data['games'])}, each at the step size with "
                "the best final QET(λ) return**")
    downloads.chart(fig, key="deep_curves_best", page="deep", width="stretch")
    st.caption(f"{_about(data)} Shown: {markdown_literal(source)}.")

st.subheader("Start a short run")
if not have_jax:
    st.caption(f"Needs JAX: `{INSTALL_HINT}`.")
else:
    with st.form("deep_run"):
        c1, c2, c3, c4 = st.columns(4)
        game = c1.selectbox("Game", GAME_NAMES, format_func=lambda g: g.replace("_", " "))
        frames = c2.number_input("Frames per run", 1_000, MAX_FRAMES, SETTINGS[True]["frames"], step=1_000)
        seeds = c3.number_input("Seeds", 1, 4, SETTINGS[True]["seeds"])
        lr = c4.select_slider("ADAM step size", [1e-4, 3e-4, 1e-3, 3e-3], value=1e-3)
        go = st.form_submit_button("Run Q(λ) and QET(λ)")
    if go:
        bin_frames = 500
        if frames % bin_frames:
            st.error(f"Frames per run must be a multiple of {bin_frames}.")
        else:
            bar = st.progress(0.0, text="compiling and running (a game's first run compiles for ~30 s; "
                                        "the compiled program is cached for the next visits)")
            try:
                data = run_curves([game], [lr], range(int(seeds)), int(frames), bin_frames, 2,
                                  progress=lambda f: bar.progress(min(f, 1.0), text=f"{100 * f:.0f}%"))
            except InputError as err:
                bar.empty()
                st.error(str(err))
            else:
                bar.empty()
                downloads.chart(curves_figure(data), key="deep_run", page="deep", width="stretch")
                st.caption(summary(data))

