"""In Chromium: a deep link as a fresh server's first request, drawing a wall by a click,
a link opened in a fresh browser, and a lecture link."""

import time

import pytest
from playwright.sync_api import sync_playwright

from test_browser import CHROMIUM, FLAGS, server  # noqa: F401 - the fixture: a fresh server

VALUES = ("() => { const el = [...document.querySelectorAll('.js-plotly-plot')][1];"
          " const t = el && el._fullData.find(t => t.name === 'value');"
          " return t ? Array.from(t.z, r => Array.from(r, v => v === null || !Number.isFinite(Number(v)) ? null : Number(Number(v).toFixed(6)))) : null; }")


def plots_drawn(page, n: int) -> None:
    """Wait until ``n`` plotly figures are drawn, then for the rerun to end."""
    page.wait_for_function(f"() => [...document.querySelectorAll('.js-plotly-plot')]"
                           f".filter(e => e._fullData).length >= {n}", timeout=60_000)
    page.wait_for_timeout(1000)


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


def test_a_deep_link_as_the_first_request_runs_the_app(server, browser):
    page = browser.new_page(viewport={"width": 1280, "height": 720})
    page.goto(f"{server}/representations?env=two-room", timeout=60_000)
    page.get_by_text("Representations — two-room").wait_for(timeout=60_000)
    nav = page.locator("[data-testid='stSidebarNav']").inner_text()
    assert "Maze editor" in nav and "ui" not in nav.split()
    page.close()


def test_clicking_a_cell_draws_a_wall_and_the_link_reopens_it(server, browser, tmp_path):
    page = browser.new_page(viewport={"width": 1280, "height": 720})
    page.goto(f"{server}/editor?env=two-room-small", timeout=60_000)
    plots_drawn(page, 2)
    before = page.evaluate(VALUES)
    grid = page.locator(".js-plotly-plot").first.locator(".nsewdrag").first.bounding_box()
    h, w, r, c = 7, 8, 2, 2  # cell (2, 2) of the two-room-small: free
    assert before[r][c] is not None
    start = time.time()
    page.mouse.click(grid["x"] + (c + 0.5) / w * grid["width"], grid["y"] + (r + 0.5) / h * grid["height"])
    page.get_by_text("(2,2) .→#").wait_for(timeout=30_000)
    elapsed = time.time() - start
    plots_drawn(page, 3)  # the grid, the values and their change
    after = page.evaluate(VALUES)
    page.screenshot(path=str(tmp_path / "editor.png"))
    print(f"click to redrawn values: {elapsed:.2f} s")
    assert after[r][c] is None  # a wall now: no value
    assert any(a != b for ra, rb in zip(after, before) for a, b in zip(ra, rb) if a is not None and b is not None)
    link = page.url
    assert "maze=" in link
    page.close()

    fresh = browser.new_context(viewport={"width": 1280, "height": 720}).new_page()  # another browser
    fresh.goto(link, timeout=60_000)
    plots_drawn(fresh, 2)
    assert fresh.evaluate(VALUES) == after
    fresh.close()


def test_a_lecture_link_hides_the_controls(server, browser, tmp_path):
    page = browser.new_page(viewport={"width": 1280, "height": 720})
    page.goto(f"{server}/maze?env=two-room&lecture=1", timeout=60_000)
    page.get_by_text("Maze & values — two-room").wait_for(timeout=60_000)
    plots_drawn(page, 2)
    page.screenshot(path=str(tmp_path / "lecture.png"))
    assert not page.locator("[data-testid='stSidebar']").is_visible()
    assert not page.get_by_text("Greedy-policy arrows", exact=True).is_visible()      # the toggle, hidden
    assert page.get_by_text("Settings: two-room · Greedy-policy arrows on · Colour scale log").is_visible()
    assert page.locator(".js-plotly-plot").first.is_visible()
    assert page.get_by_text("Maze text").is_visible()          # an expander of text, not of controls
    # Neither a box of controls (an expander, a popover) nor the tabs: the view the link opened
    for path, box in (("representations", "stExpander"), ("control", "stPopover")):
        page.goto(f"{server}/{path}?env=two-room&lecture=1", timeout=60_000)
        plots_drawn(page, 1)
        boxes = page.locator(f"[data-testid='{box}']")
        assert boxes.count() and not boxes.first.is_visible(), path
        assert not page.get_by_role("tab").first.is_visible(), path
        assert page.locator(".js-plotly-plot").first.is_visible()
    page.close()
