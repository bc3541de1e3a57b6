"""The app's charts in Chromium: drawn by plotly.js's cartesian bundle (appkit/chart.py), with
Streamlit's theme, and without Streamlit's own plotly bundle."""

import json
import re

import pytest
from playwright.sync_api import sync_playwright

from bench._app_server import app_server
from appkit import chart as chart_element
from streamlit_theme import THEME_FILE, drawn_themes
from test_browser import CHROMIUM, FLAGS, ROOT, server  # noqa: F401 - the fixture: a fresh server

#: A page's first two charts drawn by plotly.js.
TWO_DRAWN = "() => [...document.querySelectorAll('.js-plotly-plot')].filter(e => e._fullData).length >= 2"


def test_the_theme_copy_is_what_streamlit_draws_its_charts_with():
    """Rewrite the copy with `python tests/streamlit_theme.py` when this fails after an upgrade."""
    themes = drawn_themes(CHROMIUM)
    assert themes["light"]["layout"]["paper_bgcolor"] != themes["dark"]["layout"]["paper_bgcolor"]
    assert json.loads(THEME_FILE.read_text()) == themes


@pytest.mark.parametrize("path", ["maze", "representations"])
def test_a_page_draws_its_charts_with_the_cartesian_bundle_and_streamlits_theme(server, path):  # noqa: F811
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_context(viewport={"width": 1280, "height": 900}).new_page()
        scripts = []
        page.on("response", lambda r: scripts.append(r.url.rsplit("/", 1)[-1]) if r.url.endswith(".js") else None)
        page.goto(f"{server}/{path}")
        page.wait_for_function(TWO_DRAWN, timeout=90_000)
        drawn = page.evaluate(
            "() => ({version: window.Plotly.version, traces: Object.keys(window.Plotly.PlotSchema.get().traces),"
            " charts: [...document.querySelectorAll('.js-plotly-plot')].map(e => ({"
            "   font: e._fullLayout.font.family, paper: e._fullLayout.paper_bgcolor, title: e.layout.title.text,"
            "   width: e.getBoundingClientRect().width, types: e._fullData.map(t => t.type)}))})")
        browser.close()
    import plotly.offline

    bundle = re.search(r'const BUNDLE = "[^"]*/([^"/]+)"', (ROOT / "appkit" / "chart.js").read_text()).group(1)
    assert bundle in scripts
    assert not [s for s in scripts if s.startswith("PlotlyChart.")]          # Streamlit's 4.7 MB bundle
    assert drawn["version"] == plotly.offline.get_plotlyjs_version()
    assert set(drawn["traces"]) == chart_element.CARTESIAN_TRACES
    for chart in drawn["charts"]:
        assert "Source Sans" in chart["font"] and chart["paper"] == "#FFFFFF"
        assert chart["title"].startswith("<b>") and chart["title"].endswith("</b>")   # bold, as Streamlit's
        assert chart["width"] > 200 and set(chart["types"]) <= {"heatmap", "scatter", "bar"}


def test_the_toolbars_full_screen_button_fills_the_screen_and_esc_gives_the_page_back(server):  # noqa: F811
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_context(viewport={"width": 1280, "height": 900}).new_page()
        page.goto(f"{server}/maze")
        page.wait_for_function(TWO_DRAWN, timeout=90_000)
        chart = page.locator(".js-plotly-plot").first
        before = chart.evaluate("e => [e._fullLayout.width, e._fullLayout.height]")
        chart.hover()
        chart.locator("[data-title^='Full screen']").click()
        page.wait_for_function("() => document.fullscreenElement && document.fullscreenElement._fullLayout.width"
                               " === window.screen.width", timeout=10_000)
        full = page.evaluate("() => [document.fullscreenElement._fullLayout.width,"
                             " document.fullscreenElement._fullLayout.height, window.screen.height]")
        page.evaluate("() => document.exitFullscreen()")
        page.wait_for_function("() => !document.fullscreenElement", timeout=10_000)
        page.wait_for_timeout(300)
        after = chart.evaluate("e => [e._fullLayout.width, e._fullLayout.height]")
        browser.close()
    assert full[0] > before[0] and full[1] == full[2]
    assert after == before


def test_dragging_a_box_on_the_editor_paints_the_cells_inside_it(server):  # noqa: F811
    """A box selection through the chart element: the cells whose markers the box holds."""
    values = ("() => { const e = [...document.querySelectorAll('.js-plotly-plot')][1];"
              " const t = e && e._fullData && e._fullData.find(t => t.name === 'value');"
              " return t ? Array.from(t.z, r => Array.from(r, v => v === null ||"
              " !Number.isFinite(Number(v)) ? null : Number(v))) : null; }")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_context(viewport={"width": 1280, "height": 900}).new_page()
        page.goto(f"{server}/editor?env=two-room-small")
        page.wait_for_function(TWO_DRAWN, timeout=90_000)
        before = page.evaluate(values)
        page.get_by_role("radiogroup", name="Mouse").get_by_text("drag a box").click()
        page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot')][0]._fullLayout.dragmode"
                               " === 'select'", timeout=30_000)
        grid = page.locator(".js-plotly-plot").first.locator(".nsewdrag").first.bounding_box()
        h, w = 7, 8                               # the two-room-small; cells (1..2, 1..2) are free

        def at(r, c):
            return grid["x"] + (c + 0.5) / w * grid["width"], grid["y"] + (r + 0.5) / h * grid["height"]
        page.mouse.move(*at(0.6, 0.6))
        page.mouse.down()
        page.mouse.move(*at(1.8, 1.8), steps=8)
        page.mouse.move(*at(2.4, 2.4), steps=8)
        page.mouse.up()
        page.wait_for_function(f"() => {{ const z = ({values})(); return z && z[1][1] === null && z[2][2] === null; }}",
                               timeout=30_000)
        after = page.evaluate(values)
        browser.close()
    walls = [{(r, c) for r, row in enumerate(z) for c, v in enumerate(row) if v is None} for z in (before, after)]
    box = {(r, c) for r in (1, 2) for c in (1, 2)}
    assert not box & walls[0] and walls[1] == walls[0] | box      # the four cells, and only they, are walls


def test_without_static_serving_each_chart_says_why_it_is_not_drawn():
    """Started without .streamlit/config.toml's static serving (from another folder, say)."""
    with app_server(flags=("--server.enableStaticServing", "false")) as url, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page()
        page.goto(f"{url}/maze")
        notice = page.locator(".rlcore-chart", has_text="could not be drawn").first
        notice.wait_for(timeout=60_000)
        text = notice.inner_text()
        browser.close()
    assert "plotly.js could not be loaded" in text and "streamlit run app.py" in text


def test_in_streamlits_dark_theme_the_charts_are_dark_too():
    dark = chart_element.THEMES["dark"]["layout"]
    with app_server(flags=("--theme.base", "dark")) as url, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page()
        page.goto(f"{url}/maze")
        page.wait_for_function(TWO_DRAWN, timeout=90_000)
        drawn = page.evaluate("() => [...document.querySelectorAll('.js-plotly-plot')].map(e =>"
                              " [e._fullLayout.paper_bgcolor, e._fullLayout.font.color])")
        browser.close()
    assert drawn == [[dark["paper_bgcolor"], dark["font"]["color"]]] * 2 and dark["paper_bgcolor"] != "#FFFFFF"


def test_points_picked_on_the_pca_stay_with_their_maze(server):  # noqa: F811
    """A PCA point picked on the four-room, then a smaller maze in the sidebar: the pick belonged
    to the four-room's figure, so the new maze's page draws without it (it once kept the
    four-room's state numbers, past the small maze's states)."""
    pca = "[...document.querySelectorAll('.js-plotly-plot')].find(e => (e.layout.title.text || '').includes('PCA of'))"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_context(viewport={"width": 1280, "height": 900}).new_page()
        page.goto(f"{server}/representations?env=four-room&repr_tab=2-D%20PCA%20of%20the%20features")
        page.wait_for_function(f"() => {{ const e = {pca}; return e && e._fullData; }}", timeout=90_000)
        page.evaluate(f"() => {pca}.scrollIntoView()")
        page.wait_for_timeout(500)
        traces = page.evaluate(f"() => {pca}.data.length")
        x, y = page.evaluate(f"""() => {{ const e = {pca}, xa = e._fullLayout.xaxis, ya = e._fullLayout.yaxis;
            const box = e.getBoundingClientRect(), t = e._fullData[0];
            return [box.left + xa._offset + xa.l2p(t.x[0]), box.top + ya._offset + ya.l2p(t.y[0])]; }}""")
        page.mouse.click(x, y)
        page.wait_for_function(f"() => {{ const e = {pca}; return e && e.data.length > {traces}; }}", timeout=30_000)
        page.get_by_role("combobox", name="Preset").click()
        page.get_by_role("option").filter(has_text="two-room-small").first.click()
        page.get_by_text("Representations — two-room-small").wait_for(timeout=60_000)
        page.wait_for_function(f"() => {{ const e = {pca}; return e && e._fullData; }}", timeout=60_000)
        page.wait_for_timeout(1500)
        errors = page.locator("[data-testid=stException]").count()
        after = page.evaluate(f"() => {pca}.data.length")
        browser.close()
    assert errors == 0 and after == traces              # drawn, and with no pick carried over
