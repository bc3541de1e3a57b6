"""Benches that drive a page go through its view (rlcore.views), not its widget keys: a page is
opened on a link of the view's settings, checked by their declarations as the app checks a link, and
a declared setting is changed through the widget its declaration names.  A renamed or removed
setting stops the bench at once with its name, not on a missing widget key."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from rlcore import views  # noqa: E402

#: A declared setting's widget kind -> the AppTest accessor of that widget.
_ACCESSORS = {"slider": "slider", "range": "slider", "select_slider": "select_slider", "number": "number_input", "radio": "radio",
              "selectbox": "selectbox", "toggle": "toggle", "checkbox": "checkbox", "multiselect": "multiselect"}


def link(view: views.View, settings: dict, **environment) -> dict:
    """The query parameters of a link to ``view`` at ``settings`` (``env=`` a preset or ``maze=`` a
    packed maze in ``environment``), each checked by its declaration (or, for a method's own, by the
    rule the app reads links with)."""
    from appkit import ui

    params = dict(environment)
    for key, value in settings.items():
        if key.split("_")[0] not in view.prefixes:
            raise KeyError(f"{key} is not a setting of the {view.path} view")
        rule = ui.link_rule(key)
        if rule is None:
            raise KeyError(f"{key} is not declared (rlcore.views) nor a method's setting")
        params[key] = ui.encode_value(rule.check(value))
    return params


def app_test(timeout: float = 600):
    """An AppTest of app.py that runs app.py before a page, as the server does (tests/conftest.py):
    its first run's st.navigation stands for the pages folder."""
    from streamlit.runtime.pages_manager import PagesManager
    from streamlit.testing.v1 import AppTest

    if not getattr(PagesManager, "_bench_patched", False):
        init = PagesManager.__init__

        def __init__(self, *a, **k):
            init(self, *a, **k)
            PagesManager.uses_pages_directory = False

        PagesManager.__init__ = __init__
        PagesManager._bench_patched = True
    return AppTest.from_file(str(ROOT / "app.py"), default_timeout=timeout)


def open_view(view: views.View, settings: dict | None = None, timeout: float = 600, **environment):
    """An AppTest of the app (:func:`app_test`) opened on a link to ``view`` (see :func:`link`), run once."""
    at = app_test(timeout)
    at.query_params.update(link(view, settings or {}, **environment))
    at.run()
    at.switch_page(view.page)
    at.run()
    return at


def widget(at, view: views.View, name: str):
    """The widget of ``view``'s declared setting ``name`` in AppTest ``at``."""
    setting = view.setting(name)
    if setting is None:
        raise KeyError(f"{name} is not a declared setting of the {view.path} view")
    return getattr(at, _ACCESSORS[setting.widget])(key=setting.name)
