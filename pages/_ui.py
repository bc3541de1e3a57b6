"""The app layer shared by every page: the environment picker and cached wrappers.

Pages read widgets, build a spec, call a cached wrapper from here and draw a plotly
figure from :mod:`rlcore.plots`.  Cached wrappers take only hashable arguments (an
:class:`EnvChoice`, a :class:`~rlcore.FeatureSpec`, strings and numbers), so
Streamlit's cache keys are exact and a rerun with the same inputs costs nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import streamlit as st
from threadpoolctl import threadpool_limits

import rlcore
from rlcore import FeatureSpec, InputError
from rlcore.maze import cell_kinds

# The app solves many small dense problems (eigendecompositions, least squares); with
# several sessions on a 2-core server a multi-threaded BLAS spends more time
# synchronising than computing, so each computation runs on one BLAS thread.
threadpool_limits(limits=1, user_api="blas")

#: Upload limit (bytes) for maze files: 10,000 cells and their newlines fit easily.
MAX_UPLOAD_BYTES = 64_000
BLANK_MAZE = "\n".join(["##########"] + ["#........#"] * 7 + ["#.......G#", "##########"])


@dataclass(frozen=True)
class EnvChoice:
    """What the user picked: a preset name, or maze text they drew or uploaded."""

    preset: str | None
    text: str | None = None
    name: str = "maze"
    gamma: float | None = None

    @property
    def label(self) -> str:
        return self.preset or self.name


@st.cache_resource(max_entries=64, show_spinner=False)
def load(choice: EnvChoice):
    """``(mdp, maze or None)``; raises InputError for a bad maze."""
    if choice.preset is not None:
        preset = rlcore.PRESETS[choice.preset]
        maze = preset.maze() if preset.maze is not None else None
        mdp = rlcore.load_env(choice.preset, choice.gamma)
        return mdp, maze
    maze = rlcore.parse_maze(choice.text or "", choice.name)
    dyn = rlcore.GridDynamics() if choice.gamma is None else rlcore.GridDynamics(gamma=choice.gamma)
    return rlcore.maze_to_mdp(maze, dyn), maze


@st.cache_data(max_entries=256, show_spinner=False)
def values(choice: EnvChoice, policy: str) -> np.ndarray:
    return rlcore.state_values(load(choice)[0], policy)


@st.cache_data(max_entries=64, show_spinner=False)
def greedy(choice: EnvChoice, policy: str) -> np.ndarray:
    mdp = load(choice)[0]
    return rlcore.greedy_policy(mdp, values(choice, policy))


@st.cache_data(max_entries=512, show_spinner=False)
def features(choice: EnvChoice, spec: FeatureSpec) -> np.ndarray:
    return rlcore.compute_features(load(choice)[0], spec)


def kinds(choice: EnvChoice) -> np.ndarray | None:
    maze = load(choice)[1]
    if maze is None:
        return None
    return cell_kinds(maze)


def show_error(err: Exception) -> None:
    """Show a user error and end this run; the widgets above stay usable."""
    st.error(str(err))
    st.stop()


def current_env() -> tuple[EnvChoice, rlcore.FiniteMDP]:
    """The environment chosen in the sidebar, loaded; shows st.error on a bad maze."""
    choice = st.session_state.get("env_choice") or EnvChoice("four-room")
    try:
        mdp, _ = load(choice)
    except InputError as err:
        show_error(err)
    return choice, mdp


def environment_sidebar() -> None:
    """The sidebar picker shared by every page (rendered by app.py on each run).

    The preset name goes into the URL (``?env=four-room``) so a link reopens it.
    """
    presets = list(rlcore.PRESETS)
    # Streamlit drops the state of widgets it did not draw in the previous run, which
    # would reset the picker on a page switch; writing each value back keeps it.
    for key in [k for k in st.session_state if str(k).startswith(("env_", "maze_text_"))]:
        st.session_state[key] = st.session_state[key]
    linked = st.query_params.get("env")
    # Defaults live in the session state (not in value=), so that writing the state
    # back above never conflicts with a widget default.
    st.session_state.setdefault("env_preset", linked if linked in presets else "four-room")
    st.session_state.setdefault("env_own_gamma", True)
    st.session_state.setdefault("env_gamma", 0.9)
    with st.sidebar:
        st.header("Environment")
        source = st.radio("Source", ["Preset", "Draw / edit", "Upload"], horizontal=True, key="env_source",
                          help="A preset of the thesis, a maze you type, or a maze file (# . ~ G X S).")
        preset = st.selectbox("Preset", presets, key="env_preset",
                              format_func=lambda n: f"{n} — {rlcore.PRESETS[n].description}")
        own_gamma = st.checkbox("Environment's own discount", key="env_own_gamma",
                                help="0.9 for mazes and graphs (§4.3.1, §5.1); 1 for the open world and multi-chain (§6.4).")
        gamma = None
        if not own_gamma:
            gamma = st.number_input("Discount γ", min_value=0.0, max_value=1.0, step=0.05,
                                    key="env_gamma", help="Must be in (0, 1].")
        choice = EnvChoice(preset, gamma=gamma)
        if source == "Draw / edit":
            start = rlcore.PRESETS[preset].maze().text if rlcore.PRESETS[preset].maze else BLANK_MAZE
            st.session_state.setdefault(f"maze_text_{preset}", start)
            text = st.text_area("Maze (one character per cell)", height=260, key=f"maze_text_{preset}",
                                help="# wall, . free, ~ difficult access (entered w.p. 0.2), G goal (+100, "
                                     "terminal), X danger (-10), S start. Rows of equal length.")
            choice = EnvChoice(None, text=text, name="drawn maze", gamma=gamma)
        elif source == "Upload":
            upload = st.file_uploader("Maze file (.txt)", type=["txt"], key="maze_upload")
            if upload is not None:
                raw = upload.getvalue()
                if len(raw) > MAX_UPLOAD_BYTES:
                    st.error(f"The file is larger than {MAX_UPLOAD_BYTES // 1000} kB; a maze may have at most "
                             f"{rlcore.MAX_CELLS} cells.")
                else:
                    choice = EnvChoice(None, text=raw.decode("utf-8", errors="replace"),
                                       name=upload.name.rsplit(".", 1)[0], gamma=gamma)
        if gamma is not None and gamma <= 0.0:
            st.error("γ must be greater than 0.")
            choice = EnvChoice(preset)
        if choice.preset is None:
            try:
                load(choice)
            except InputError as err:
                st.error(str(err))
        st.caption(f"Mazes up to {rlcore.MAX_CELLS:,} cells.")
    if choice.preset is not None:
        st.query_params["env"] = choice.preset
    st.session_state["env_choice"] = choice


def param_widgets(method: rlcore.Method, key: str) -> dict:
    """One widget per hyperparameter, defaults and help from the registry."""
    out = {}
    for p in method.params:
        wkey = f"{key}_{method.name}_{p.name}"
        if p.choices is not None:
            out[p.name] = st.selectbox(p.name, p.choices, index=p.choices.index(p.default), help=p.help, key=wkey)
        elif p.kind is bool:
            out[p.name] = st.checkbox(p.name, value=bool(p.default), help=p.help, key=wkey)
        elif p.kind is int:
            lo = int(p.low) + (1 if p.low_open else 0) if p.low is not None else None
            hi = int(p.high) if p.high is not None else None
            out[p.name] = int(st.number_input(p.name, min_value=lo, max_value=hi, value=int(p.default), step=1,
                                              help=p.help, key=wkey))
        else:
            lo = float(p.low) if p.low is not None and not p.low_open else None
            hi = float(p.high) if p.high is not None else None
            out[p.name] = float(st.number_input(p.name, min_value=lo, max_value=hi, value=float(p.default),
                                                help=p.help, key=wkey, format="%.4g"))
    return out


@st.cache_data(max_entries=64, show_spinner=False)
def study_data(study_id: str, quick: bool, seed: int) -> dict:
    from rlcore.studies import get_study

    return get_study(study_id).run(quick=quick, seed=seed)


@st.cache_resource(max_entries=12, show_spinner=False)
def credit_frames(choice: EnvChoice, n_episodes: int, seed: int, lam: float, eta: float, alpha, beta,
                  view: str = "episodes", window: tuple[int, int] | None = None, stride: int | None = None):
    """The credit page's frames (:func:`rlcore.credit.animation_frames`), read-only.

    A resource cache (no copy per rerun): an entry is at most 6 MB of frames plus, in the
    episodes view, ET's final traces on the visited states (at most 32 MB), so 12 entries stay
    under 460 MB; each computation is refused up front over its time and memory budget.
    """
    from rlcore.credit import animation_frames

    return animation_frames(load(choice)[0], n_episodes=n_episodes, seed=seed, lam=lam, eta=eta,
                            alpha=alpha, beta=beta, view=view, window=window, stride=stride)


@st.cache_data(max_entries=8, show_spinner=False)
def multichain_history(m: int, n: int, lam: float, eta: float, alpha, n_episodes: int, n_seeds: int) -> dict:
    from rlcore.credit import multichain_history as history

    return history(m=m, n=n, lam=lam, eta=eta, alpha=alpha, n_episodes=n_episodes, seeds=range(n_seeds))


@st.cache_resource(max_entries=8, show_spinner=False)
def exact_expected_traces(choice: EnvChoice, lam: float):
    """``state -> z(state)`` of eq. 6.6 (a sparse LU factor kept per environment and lambda)."""
    from rlcore.credit import exact_expected_trace

    return exact_expected_trace(load(choice)[0], lam)
