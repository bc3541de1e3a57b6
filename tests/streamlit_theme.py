"""The plotly templates Streamlit's frontend draws its charts with, in its light and its dark
theme, read from a plain ``st.plotly_chart`` in Chromium.  ``appkit/chart.py`` draws with a copy
of them, ``assets/streamlit_plotly_theme.json``; ``python tests/streamlit_theme.py`` rewrites that
copy (after a Streamlit upgrade), and ``tests/test_browser_chart.py`` checks that it is current."""

import json
import sys
import tempfile
from pathlib import Path

from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))            # run as a script too

from bench._app_server import CHROMIUM_FLAGS, app_server  # noqa: E402

THEME_FILE = ROOT / "assets" / "streamlit_plotly_theme.json"
#: The server's flags for each theme: light is the default (asked for by name, Streamlit's frontend
#: lists the font family twice).
THEME_FLAGS = {"light": (), "dark": ("--theme.base", "dark")}
PLAIN_APP = ("import plotly.graph_objects as go\nimport streamlit as st\n\n"
             "st.plotly_chart(go.Figure(go.Scatter(x=[1, 2], y=[3, 4])))\n")


def drawn_themes(chromium: str = "/usr/bin/chromium") -> dict:
    """``{"light": template, "dark": template}``: the templates of Streamlit's two themes."""
    return {base: drawn_theme(base, chromium) for base in ("light", "dark")}


def drawn_theme(base: str, chromium: str = "/usr/bin/chromium") -> dict:
    """``layout.template`` of a plain scatter as Streamlit's frontend drew it in theme ``base``."""
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / "app.py").write_text(PLAIN_APP)
        with app_server(folder=Path(folder), flags=THEME_FLAGS[base]) as url, sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_FLAGS)
            page = browser.new_page()
            page.goto(url)
            page.wait_for_function("() => { const e = document.querySelector('.js-plotly-plot');"
                                   " return e && e._fullData; }", timeout=60_000)
            template = page.evaluate("() => document.querySelector('.js-plotly-plot').layout.template")
            browser.close()
    return template


if __name__ == "__main__":
    THEME_FILE.write_text(json.dumps(drawn_themes(), sort_keys=True, separators=(",", ":")) + "\n")
    print(f"wrote {THEME_FILE}")
