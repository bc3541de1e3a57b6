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


def setting(view: View, name: str, format_func: Callable | None = None, disabled: bool = False,
            label: str | None = None, horizontal: bool = True) -> Any:
    """Draw the setting ``name`` of ``view`` as its widget and return its value (typed as declared).

    ``label`` replaces the declared label where the page words it for its context; ``horizontal``
    lays a radio's options out in a row (the default) or a column."""
    decl = view.setting(name)
    if decl is None:
        raise KeyError(f"{name} is not a setting of the {view.title} view")
    return draw(decl, format_func=format_func, disabled=disabled, label=label, horizontal=horizontal)


def draw(decl: Setting, format_func: Callable | None = None, disabled: bool = False, label: str | None = None,
         horizontal: bool = True):
    """The widget of ``decl`` (its ``widget`` kind), keyed by its name."""
    default = list(decl.default) if decl.widget == "multiselect" else decl.default
    st.session_state.setdefault(decl.name, default)
    common = dict(key=decl.name, help=decl.help or None, disabled=disabled)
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
    return st.tabs(list(decl.choices), key=decl.name, on_change="rerun")
