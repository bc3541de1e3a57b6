"""The Control page in headless Chromium: Learn draws the policy's arrows and the steps figure."""

import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from tests.test_browser import CHROMIUM, FLAGS, free_port

ROOT = Path(__file__).resolve().parent.parent
# A two-page app with the sidebar, so the test does not depend on app.py's navigation.
LAUNCHER = f"""
import sys
sys.path.insert(0, {str(ROOT)!r})
import streamlit as st
from pages import _ui
st.set_page_config(layout="wide")
_ui.environment_sidebar()
st.navigation([st.Page({str(ROOT / "pages" / "control.py")!r}, title="Control", default=True)]).run()
"""
ARROWS = ("() => [...document.querySelectorAll('.js-plotly-plot')]"
          ".some(el => (el.data || []).some(t => t.name === 'greedy policy' && t.x.length > 0)"
          " && (el.layout.title.text || '').includes('learned greedy policy'))")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    launcher = tmp_path_factory.mktemp("control") / "control_app.py"
    launcher.write_text(LAUNCHER)
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "streamlit", "run", str(launcher), "--server.headless", "true",
         "--server.port", str(port), "--server.address", "127.0.0.1", "--browser.gatherUsageStats", "false"],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    deadline = time.time() + 60
    while time.time() < deadline:
        try:
            urllib.request.urlopen(f"{url}/_stcore/health", timeout=2)
            break
        except OSError:
            time.sleep(0.5)
    else:
        proc.kill()
        raise RuntimeError("streamlit did not start within 60 s")
    yield url
    proc.terminate()
    proc.wait(timeout=20)


def test_learn_draws_the_policy_and_the_steps_figure(server, tmp_path):
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1280, "height": 720})
        page.goto(server, timeout=60_000)
        page.get_by_role("button", name="Learn", exact=True).click(timeout=60_000)
        page.wait_for_function(ARROWS, timeout=60_000)
        page.get_by_text("Learned policy: exact steps").wait_for(timeout=60_000)
        bars = page.locator(".js-plotly-plot", has_text="Average steps to the goal")
        bars.scroll_into_view_if_needed(timeout=60_000)
        heights = page.evaluate(
            "() => [...document.querySelectorAll('.js-plotly-plot')]"
            ".find(el => (el.layout.title.text || '').includes('Average steps to the goal')).data[0].y")
        assert page.locator("[data-testid=stException]").count() == 0
        page.screenshot(path=str(tmp_path / "control.png"))
        browser.close()
    assert len(heights) == 3 and all(0 < h <= 100 for h in heights)
