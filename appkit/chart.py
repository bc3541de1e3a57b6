"""Plotly charts drawn with plotly.js's cartesian bundle: :func:`plotly_chart`.

``st.plotly_chart`` draws with Streamlit's bundle of all of plotly.js (4.7 MB), which a
browser fetches and compiles when a tab's first chart arrives: 1.2-1.5 s on this 2-core
machine, the largest part of a student's first lecture link.  Every trace the app draws is
cartesian (heatmaps, scatters, bars), and plotly.js's cartesian bundle (1.5 MB, the same
version, 4.1.1, as the plotly package's) compiles in 0.4-0.5 s.  So the pages draw their
charts with :func:`plotly_chart`, a Streamlit custom component (``st.components.v2``) that
loads that bundle from the app's static folder (``static/``, served because
``.streamlit/config.toml`` says so) and calls ``Plotly.react`` (``appkit/chart.js``).

It keeps what ``st.plotly_chart`` gives the pages:

* Streamlit's chart theme: the templates Streamlit's frontend resolves its own to, in its
  light and its dark theme (``assets/streamlit_plotly_theme.json``, read from the browser; a
  Chromium test checks that they still are what Streamlit draws), the page's one chosen by its
  background colour;
* the selection: ``on_select`` ("rerun" or a callback) and ``selection_mode`` as in
  ``st.plotly_chart``, and Streamlit's click, drag and toolbar settings for it.  Pages read it
  with :func:`selection` (``points`` with ``curve_number``, ``point_index``, ``x``, ``y``,
  ``customdata``; ``box``; ``lasso``).  As with ``st.plotly_chart``, whose selection belongs to
  one figure, a selection made on a figure the chart no longer shows is empty: a page's state
  never follows points of a maze or an embedding that has since changed;
* animation frames, ``config``, a figure's own height (450 px otherwise) and width.

A figure whose ``layout.meta["player"]`` lists its frames' labels (``rlcore.credit.figures``) gets the
app's player under it (chart.js): reset, step back, play / pause, step forward, a speed choice and a
slider over every frame, all in the browser.  Playing shows the frame that is due at the chosen speed
(frames are skipped when drawing falls behind, so the rate follows the speed even under load).  The
speed (``player={"fps": ...}``) is sent beside the figure, not in it: a rerun that changes only the
speed, or nothing, draws nothing again and the player keeps its frame and goes on playing.

A figure with a trace outside the bundle (a table) goes to ``st.plotly_chart``.
"""

from __future__ import annotations

import copy
import hashlib
import json
from pathlib import Path

import streamlit as st

_HERE = Path(__file__).resolve().parent
#: Trace types in plotly.js's cartesian bundle (the others need Streamlit's full bundle).
CARTESIAN_TRACES = frozenset({"scatter", "bar", "heatmap", "box", "histogram", "histogram2d",
                              "histogram2dcontour", "contour", "image", "pie", "scatterternary", "violin"})
#: Streamlit's chart height when a figure sets none.
DEFAULT_HEIGHT = 450
SELECTION_MODES = ("points", "box", "lasso")
EMPTY_SELECTION = {"points": [], "point_indices": [], "box": [], "lasso": []}
#: ``st.session_state[DRAWN_KEY][key]``: the digest of the figure chart ``key`` last drew.
DRAWN_KEY = "_chart_drawn"
THEMES = json.loads((_HERE.parent / "assets" / "streamlit_plotly_theme.json").read_text())
_THEMES_JSON = json.dumps(THEMES, separators=(",", ":")).encode()
_ELEMENT = st.components.v2.component("rlcore_chart", js=(_HERE / "chart.js").read_text(), isolate_styles=False)


def _trace_types(fig) -> set[str]:
    return {trace.type or "scatter" for trace in fig.data}


def _modes(selection_mode) -> list[str]:
    modes = [selection_mode] if isinstance(selection_mode, str) else list(selection_mode)
    unknown = set(modes) - set(SELECTION_MODES)
    if unknown:
        raise ValueError(f"selection_mode: {sorted(unknown)} are not among {SELECTION_MODES}")
    return modes


def _digest(figure_json: str) -> str:
    return hashlib.blake2b(figure_json.encode(), digest_size=8).hexdigest()


def selection(key: str) -> dict:
    """The selection on chart ``key`` (``points``, ``point_indices``, ``box``, ``lasso``), or
    an empty one when it was made on a figure other than the one the chart shows now.

    A page reads it before it draws the chart: "now" is the figure the last run drew, the one
    the user saw and clicked."""
    chosen = (st.session_state.get(key) or {}).get("selection") or {}
    drawn = st.session_state.get(DRAWN_KEY, {}).get(key)
    if drawn is None or chosen.get("figure") != drawn:
        return copy.deepcopy(EMPTY_SELECTION)
    return {name: chosen.get(name) or [] for name in EMPTY_SELECTION}


def _no_callback() -> None:
    """``on_select="rerun"``: the selection reruns the page, nothing else."""


def _payload(figure_json: str, config: dict, modes: list[str], figure_id: str = "",
             player: dict | None = None) -> bytes:
    """The element's data as JSON bytes, the figure's JSON spliced in as it is.

    Bytes, because Streamlit forwards them untouched: a dict would be searched for data
    frames, which imports pandas in the script's thread, and plotly's serialiser in another
    session's thread then finds pandas half imported (an AttributeError seen under load)."""
    rest = json.dumps({"figure_id": figure_id, "config": config, "select": modes, "height": DEFAULT_HEIGHT,
                       "player": player or {}}, separators=(",", ":"))
    return b'{"figure":' + figure_json.encode() + b',"themes":' + _THEMES_JSON + b"," + rest[1:].encode()


def plotly_chart(fig, key: str, on_select="ignore", selection_mode=SELECTION_MODES, config: dict | None = None,
                 width="stretch", player: dict | None = None):
    """``st.plotly_chart(fig, key=key, ...)`` on the cartesian bundle; returns
    ``{"selection": ...}`` (:func:`selection`, for the figure drawn now) when a selection is
    asked for, ``{}`` otherwise.  ``on_select``: "ignore", "rerun" or a callable; ``player``:
    ``{"fps": frames a second}`` for an animation with a player (see the module docstring)."""
    if not (on_select in ("ignore", "rerun") or callable(on_select)):
        raise ValueError(f'on_select must be "ignore", "rerun" or a callable, not {on_select!r}')
    if not _trace_types(fig) <= CARTESIAN_TRACES:
        kwargs = {} if on_select == "ignore" else dict(on_select=on_select, selection_mode=selection_mode)
        return st.plotly_chart(fig, key=key, config=config, width=width, **kwargs)
    modes = [] if on_select == "ignore" else _modes(selection_mode)
    figure_json = fig.to_json()
    figure_id = _digest(figure_json)
    data = _payload(figure_json, config or {}, modes, figure_id, player)
    if not modes:
        _ELEMENT(key=key, data=data, width=width)
        return {}
    callback = _no_callback if on_select == "rerun" else on_select
    _ELEMENT(key=key, data=data, width=width, default={"selection": EMPTY_SELECTION}, on_selection_change=callback)
    st.session_state.setdefault(DRAWN_KEY, {})[key] = figure_id
    return {"selection": selection(key)}

