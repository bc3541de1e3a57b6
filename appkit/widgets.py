"""A view's declared setting (:class:`rlcore.views.Setting`) drawn as its Streamlit widget.

The one place where a setting's label, bounds, step, choices, default and help become a
widget: a page asks for ``setting(CREDIT, "cr_lam")`` and gets the slider the link reader,
the tour and ``rlcore export`` also know.  The default goes into the session state before
the widget is drawn (not into ``value=``), so that a value a link or the tour wrote there
never conflicts with a widget default.
"""

from __future__ import annotations

from typing import Any, Callable

import streamlit as st

from rlcore.views import MAX_WIDGET_INT, Setting, View

#: Session key of the settings this run drew, in order: ``(label, value as shown)``; the lecture
#: view states them in one line (:func:`settings_line`), since its widgets are hidden.
SHOWN = "_settings_shown"


#: Containers of the captions that belong to controls (hidden with them in a lecture view).
CONTROL_CAPTION = "control_caption"


def start_run() -> None:
    """app.py, before the page runs: this run has shown no settings yet."""
    st.session_state[SHOWN] = []
    st.session_state[CONTROL_CAPTION] = 0


def control_caption(text: str, info: bool = False) -> None:
    """A caption (``info``: a notice) about the controls beside it (what they will cost, why one is
    missing, which button to press): a lecture view, which hides the controls, hides it too (its
    container's class names it)."""
    n = st.session_state.get(CONTROL_CAPTION, 0)
    st.session_state[CONTROL_CAPTION] = n + 1
    with st.container(key=f"{CONTROL_CAPTION}_{n}"):
        (st.info if info else st.caption)(text)


def note(label: str, value: Any) -> None:
    """Record a setting in use that the page drew itself (a method, its dimension)."""
    shown = st.session_state.setdefault(SHOWN, [])
    text = _shown(value)
    if (label, text) not in shown:
        shown.append((label, text))


def _shown(value: Any) -> str:
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(map(str, value)) or "none"
    return str(value)


def settings_line(environment: str) -> str:
    """The settings in use, in one line: the environment (unless the page drew its own "Environment"
    setting, as Credit does), then each setting the run drew."""
    shown = st.session_state.get(SHOWN, [])
    own = any(label == "Environment" for label, _ in shown)
    parts = ([] if own else [environment]) + [f"{label} {text}" for label, text in shown]
    return "Settings: " + " · ".join(parts)


def setting(view: View, name: str, format_func: Callable | None = None, disabled: bool = False,
            label: str | None = None, horizontal: bool = True, **layout) -> Any:
    """Draw the setting ``name`` of ``view`` as its widget and return its value (typed as declared).

    ``label`` replaces the declared label where the page words it for its context; ``horizontal``
    lays a radio's options out in a row (the default) or a column; ``layout`` goes to the widget as it is
    (``label_visibility``, ``width``)."""
    decl = view.setting(name)
    if decl is None:
        raise KeyError(f"{name} is not a setting of the {view.title} view")
    return draw(decl, format_func=format_func, disabled=disabled, label=label, horizontal=horizontal, **layout)


def draw(decl: Setting, format_func: Callable | None = None, disabled: bool = False, label: str | None = None,
         horizontal: bool = True, **layout):
    """The widget of ``decl`` (its ``widget`` kind), keyed by its name; its value is noted for the
    settings line (not a disabled one's: it is not in use)."""
    value = _widget(decl, format_func, disabled, label, horizontal, layout)
    if not disabled:
        note(decl.label if label is None else label, format_func(value) if format_func and decl.widget != "multiselect"
             else [format_func(v) for v in value] if format_func else value)
    return value


def _widget(decl: Setting, format_func, disabled: bool, label: str | None, horizontal: bool, layout: dict):
    default = list(decl.default) if decl.widget == "multiselect" else decl.default
    st.session_state.setdefault(decl.name, default)
    common = dict(key=decl.name, help=decl.help or None, disabled=disabled, **layout)
    text = decl.label if label is None else label
    if format_func is not None:
        common["format_func"] = format_func
    kind = decl.widget
    if kind == "slider":
        return decl.kind(st.slider(text, decl.kind(decl.low), decl.kind(decl.high), step=decl.kind(decl.step or 1),
                                   **common))
    if kind == "select_slider":
        return st.select_slider(text, decl.choices, **common)
    if kind == "radio":
        return st.radio(text, decl.choices, horizontal=horizontal, **common)
    if kind == "selectbox":
        return st.selectbox(text, decl.choices, **common)
    if kind == "multiselect":
        return st.multiselect(text, decl.choices, **common)
    if kind == "checkbox":
        return bool(st.checkbox(text, **common))
    if kind == "toggle":
        return bool(st.toggle(text, **common))
    if kind == "number":
        if decl.kind is int:
            low = None if decl.low is None else int(decl.low) + (1 if decl.low_open else 0)
            high = None if decl.high in (None, MAX_WIDGET_INT) else int(decl.high)
            return int(st.number_input(text, min_value=low, max_value=high, step=int(decl.step or 1), **common))
        low = None if decl.low is None else float(decl.low)      # an open end is checked by the page
        high = None if decl.high is None else float(decl.high)
        return float(st.number_input(text, min_value=low, max_value=high, step=decl.step, format=decl.format,
                                     **common))
    raise ValueError(f"{decl.name}: no widget for kind {kind!r}")


def tabs(view: View, name: str):
    """The view's tab bar (``st.tabs`` that reruns on a change, so that only the open tab runs)."""
    decl = view.setting(name)
    st.session_state.setdefault(decl.name, decl.default)
    note("tab", st.session_state[decl.name])
    return st.tabs(list(decl.choices), key=decl.name, on_change="rerun")
