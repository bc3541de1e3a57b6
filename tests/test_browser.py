"""Once for real: the running app in headless Chromium (Debian's package) shows the heatmap."""

import shutil
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from bench._app_server import app_server

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def open_page(page, title: str) -> None:
    """Click the sidebar's navigation link (the home page's text names the pages too)."""
    link = page.locator("[data-testid='stSidebarNav'] a", has_text=title)
    link.wait_for(timeout=60_000)
    link.click()


@pytest.fixture(scope="module")
def server():
    with app_server() as url:
        yield url


def test_maze_page_shows_the_value_heatmap(server, tmp_path):
    assert Path(CHROMIUM).exists(), "Debian's chromium package is needed (apt-get install chromium)"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(server, timeout=60_000)
        open_page(page, "Maze & values")
        page.wait_for_selector(".js-plotly-plot", timeout=60_000)
        page.wait_for_function(
            "() => [...document.querySelectorAll('.js-plotly-plot')]"
            ".some(el => (el.data || []).some(t => t.type === 'heatmap' && t.name === 'value'))",
            timeout=60_000)
        n_cells = page.evaluate(
            "() => { const el = [...document.querySelectorAll('.js-plotly-plot')][0];"
            " const t = el._fullData.find(t => t.name === 'value');"
            " const rows = Array.from(t.z, r => Array.from(r));"
            " return rows.flat().filter(v => v !== null && !Number.isNaN(v)).length; }")
        assert page.get_by_text("Maze & values — four-room").count() >= 1
        page.screenshot(path=str(tmp_path / "maze.png"))
        browser.close()
    assert n_cells == 104  # the four-room's accessible cells, one heatmap cell each


def test_clicking_a_cell_shows_its_expected_trace(server):
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1500, "height": 2600})
        page.goto(server, timeout=60_000)
        open_page(page, "Credit assignment")
        page.get_by_text("The expected trace of a state").wait_for(timeout=60_000)
        learned = page.locator(".js-plotly-plot", has=page.locator(".gtitle", has_text="learned z("))
        learned.wait_for(timeout=60_000)
        page.wait_for_timeout(1000)
        area = learned.locator(".nsewdrag").first.bounding_box()
        # The open world's top-left cell, state (0,0), where every episode starts.
        page.mouse.click(area["x"] + area["width"] * 0.05, area["y"] + area["height"] * 0.05)
        page.get_by_text("learned z((0,0))").wait_for(timeout=60_000)
        browser.close()


def test_a_new_tab_shows_abouts_map_as_a_picture_and_loads_plotly_out_of_sight(server):
    """About's map is an SVG picture (no plotly.js needed); the hidden chart that loads
    plotly.js for the next page is drawn, but off screen (its container's CSS class is
    Streamlit's ``st-key-<key>``: were it renamed, the chart would show)."""
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1280, "height": 720})
        page.goto(server + "/?env=two-room", timeout=60_000)
        page.wait_for_function("() => [...document.querySelectorAll('[data-testid=stMain] [data-testid=stImage] img')]"
                               ".some(i => i.complete && i.naturalWidth > 0 && i.src.startsWith('data:image/svg+xml'))",
                               timeout=60_000)
        page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot')].some(e => e._fullData)",
                               timeout=60_000)
        charts = page.evaluate("() => [...document.querySelectorAll('.js-plotly-plot')].map(e => {"
                               " const r = e.getBoundingClientRect(); return [r.right, r.bottom]; })")
        image = page.locator("[data-testid=stMain] [data-testid=stImage] img").first.bounding_box()
        caption = page.get_by_text("Bright cells are close to the goal").count()
        browser.close()
    assert len(charts) == 1 and charts[0][0] <= 0      # entirely left of the window
    assert image["width"] > 200 and image["x"] > 0 and caption == 1
