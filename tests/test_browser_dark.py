"""In Debian's Chromium, the app in Streamlit's dark theme: no page draws a chart on white.

Every chart of every page (the Representations page's PCA scatter and MSE curves included, and a
study's figure after its Run button) is read twice: its resolved layout (plotly.js's
``_fullLayout.paper_bgcolor`` / ``plot_bgcolor``: dark or transparent) and its pixels (a
screenshot of the chart, sampled at its corners and at the middle of its plot area's edges,
where no data is drawn: dark, as the page)."""

import io

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import sync_playwright

from bench._app_server import app_server
from test_browser import CHROMIUM, FLAGS

PAGES = {
    "maze": "maze?env=two-room-small",
    "editor": "editor?env=two-room-small",
    "representations": "representations?env=two-room-small",
    "pca": "representations?env=two-room-small&repr_tab=2-D+PCA+of+the+features",
    "curves": "representations?env=two-room-small&repr_tab=MSE+vs+dimension",
    "gallery": "representations?env=two-room-small&repr_tab=Basis+functions",
    "credit": "credit?env=two-room-small&cr_n=10",
    "control": "control?env=two-room-small",
    "studies": "studies?env=two-room-small&study_id=fig4.4&study_quick=true",
}
#: A colour this light (0-255 luma) is white-ish: no chart background may be.
LIGHT = 200


def luma(rgb) -> float:
    r, g, b = rgb[:3]
    return 0.299 * r + 0.587 * g + 0.114 * b


def parse_css_colour(text: str) -> tuple[float, float, float, float]:
    """``rgb(...)``, ``rgba(...)`` or ``#rrggbb`` as (r, g, b, alpha)."""
    text = text.strip()
    if text.startswith("#"):
        return (*(int(text[i:i + 2], 16) for i in (1, 3, 5)), 1.0)
    parts = [float(p) for p in text[text.index("(") + 1:-1].split(",")]
    return (*parts[:3], parts[3] if len(parts) > 3 else 1.0)


@pytest.fixture(scope="module")
def dark_server():
    with app_server(flags=("--theme.base", "dark")) as url:
        yield url


@pytest.mark.parametrize("name", sorted(PAGES))
def test_no_chart_has_a_white_background_in_the_dark_theme(dark_server, name):
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1920, "height": 1080})
        page.goto(f"{dark_server}/{PAGES[name]}", timeout=60_000)
        if name == "studies":
            page.get_by_role("button", name="Run the study").click(timeout=60_000)
        page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot')]"
                               ".filter(e => e._fullLayout && e.getBoundingClientRect().width > 100).length > 0",
                               timeout=90_000)
        page.wait_for_timeout(2500)                  # the page's rerun settles, every chart drawn
        charts = page.locator(".js-plotly-plot").all()
        seen = 0
        for chart in charts:
            box = chart.bounding_box()
            if box is None or box["width"] < 100:   # the hidden chart that loads plotly.js
                continue
            chart.scroll_into_view_if_needed()
            layout = chart.evaluate("e => ({paper: e._fullLayout.paper_bgcolor, plot: e._fullLayout.plot_bgcolor,"
                                    " area: [e._fullLayout._size.l, e._fullLayout._size.t, e._fullLayout._size.w,"
                                    " e._fullLayout._size.h]})")
            for where in ("paper", "plot"):
                *rgb, alpha = parse_css_colour(layout[where])
                assert alpha == 0 or luma(rgb) < LIGHT, (name, where, layout[where])
            shot = np.asarray(Image.open(io.BytesIO(chart.screenshot())).convert("RGB"))
            h, w = shot.shape[:2]
            left, top, width, height = layout["area"]
            samples = [(2, 2), (w - 3, 2), (2, h - 3), (w - 3, h - 3),           # the paper's corners
                       (int(left + 2), int(top + height / 2)), (int(left + width / 2), int(top + 2))]
            for x, y in samples:                                                 # the plot area's edges
                x, y = min(max(x, 0), w - 1), min(max(y, 0), h - 1)
                assert luma(shot[y, x]) < LIGHT, (name, (x, y), shot[y, x].tolist())
            seen += 1
        browser.close()
    assert seen >= 1, name


def test_at_1920_maps_are_wide_their_colour_bars_narrower_and_the_toolbar_clears_the_editor(dark_server):
    """The issue's 1920 x 1080 screen: the Representations page's three maps were ~190 px wide under
    colour bars wider than them, and the toolbar covered the editor's top row on hover."""
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1920, "height": 1080})
        page.goto(f"{dark_server}/representations?env=two-room", timeout=60_000)
        page.wait_for_function("() => document.querySelectorAll('.js-plotly-plot').length >= 3", timeout=90_000)
        page.wait_for_timeout(2500)
        maps = [chart.evaluate("e => ({map: e._fullLayout.xaxis._length, bar: e.querySelector('.colorbar')"
                               " .querySelector('.cbfills').getBoundingClientRect().width})")
                for chart in page.locator(".js-plotly-plot").all()[:3]]
        page.goto(f"{dark_server}/editor?env=two-room-small", timeout=60_000)
        page.wait_for_function("() => document.querySelectorAll('.js-plotly-plot').length >= 1", timeout=90_000)
        page.wait_for_timeout(2000)
        editor = page.locator(".js-plotly-plot").first
        box = editor.bounding_box()
        page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
        page.wait_for_timeout(500)
        toolbar, top_row = editor.evaluate("e => [e.querySelector('.modebar').getBoundingClientRect().bottom"
                                           " - e.getBoundingClientRect().top, e._fullLayout._size.t]")
        browser.close()
    assert len(maps) == 3 and all(m["map"] >= 250 and 0 < m["bar"] <= m["map"] for m in maps), maps
    assert toolbar <= top_row, (toolbar, top_row)
