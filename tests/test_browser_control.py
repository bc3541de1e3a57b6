"""The Control page in headless Chromium, through app.py (the view-state mechanism included): Learn draws
the policy's arrows and the steps figure."""

from playwright.sync_api import sync_playwright

from tests.test_browser import CHROMIUM, FLAGS, server  # noqa: F401  (the real app.py on a fresh server)

ARROWS = ("() => [...document.querySelectorAll('.js-plotly-plot')]"
          ".some(el => (el._fullData || []).some(t => t.name === 'greedy policy' && t.x && t.x.length > 0)"
          " && (el.layout.title.text || '').includes('learned greedy policy'))")


def test_learn_draws_the_policy_and_the_steps_figure(server, tmp_path):
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1280, "height": 720})
        page.goto(f"{server}/control", timeout=60_000)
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
