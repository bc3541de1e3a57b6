"""The plotly templates Streamlit's frontend draws its charts with, in its light and its dark
theme, read from a plain ``st.plotly_chart`` in Chromium.  ``pages/_chart.py`` draws with a copy
of them, ``assets/streamlit_plotly_theme.json``; ``python tests/streamlit_theme.py`` rewrites that
copy (after a Streamlit upgrade), and ``tests/test_browser_chart.py`` checks that it is current."""

import json
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parent.parent
THEME_FILE = ROOT / "assets" / "streamlit_plotly_theme.json"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking"]
#: The server's flags for each theme: light is the default (asked for by name, Streamlit's frontend
#: lists the font family twice).
THEME_FLAGS = {"light": [], "dark": ["--theme.base", "dark"]}
PLAIN_APP = ("import plotly.graph_objects as go\nimport streamlit as st\n\n"
             "st.plotly_chart(go.Figure(go.Scatter(x=[1, 2], y=[3, 4])))\n")


def drawn_themes(chromium: str = "/usr/bin/chromium") -> dict:
    """``{"light": template, "dark": template}``: the templates of Streamlit's two themes."""
    return {base: drawn_theme(base, chromium) for base in ("light", "dark")}


def drawn_theme(base: str, chromium: str = "/usr/bin/chromium") -> dict:
    """``layout.template`` of a plain scatter as Streamlit's frontend drew it in theme ``base``."""
    with tempfile.TemporaryDirectory() as folder, socket.socket() as s:
        (Path(folder) / "app.py").write_text(PLAIN_APP)
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()
        proc = subprocess.Popen([sys.executable, "-m", "streamlit", "run", "app.py", "--server.headless", "true",
                                 "--server.port", str(port), "--server.address", "127.0.0.1",
                                 "--browser.gatherUsageStats", "false", *THEME_FLAGS[base]], cwd=folder,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        url = f"http://127.0.0.1:{port}"
        try:
            for _ in range(120):
                try:
                    urllib.request.urlopen(f"{url}/_stcore/health", timeout=2)
                    break
                except OSError:
                    time.sleep(0.5)
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_FLAGS)
                page = browser.new_page()
                page.goto(url)
                page.wait_for_function("() => { const e = document.querySelector('.js-plotly-plot');"
                                       " return e && e._fullData; }", timeout=60_000)
                template = page.evaluate("() => document.querySelector('.js-plotly-plot').layout.template")
                browser.close()
        finally:
            proc.terminate()
            proc.wait(timeout=20)
    return template


if __name__ == "__main__":
    THEME_FILE.write_text(json.dumps(drawn_themes(), sort_keys=True, separators=(",", ":")) + "\n")
    print(f"wrote {THEME_FILE}")
