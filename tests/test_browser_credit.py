"""The credit animation in headless Chromium: on a drawn 12x12 maze, played from before the first
reward, it shows non-zero values (more than one colour); the step buttons move one frame and reset goes to the first; at
1280x720 the buttons cover neither the frame label, the slider nor each other."""

from playwright.sync_api import sync_playwright

from test_browser import CHROMIUM, FLAGS, open_page, server  # noqa: F401  (server is a fixture)

MAZE_12 = "\n".join(["############"] + ["#..........#"] * 9 + ["#.........G#", "############"])

ANIMATION = "[...document.querySelectorAll('.js-plotly-plot')].find(el => (el.layout.sliders || []).length)"
#: How many colours the three maps' cells show beyond one (walls left out): 0 while every value
#: is the same (all 0 before the first reward), more once a reward has spread.  The maps draw
#: colour levels (rlcore.plots.colour_levels), not the values themselves.
SPREAD = (f"() => {{ const el = {ANIMATION}; if (!el) return null;"
          " const maps = el._fullData.filter(t => t.name === 'value');"
          " const walls = el._fullData.filter(t => t.name === 'walls');"
          " if (maps.length !== 3 || maps[0].z.length !== 12) return null;"
          " const seen = new Set(); maps.forEach((t, k) => Array.from(t.z, (r, i) => Array.from(r).forEach((v, j) =>"
          " { const w = walls[k].z[i][j]; if (w === null || Number.isNaN(w)) seen.add(v); })));"
          " return seen.size - 1; }")
#: The frame shown, from the title each frame carries ("frame f of n: ..."), whichever control showed it.
ACTIVE = (f"() => {{ const el = {ANIMATION}; const m = (el._fullLayout.title.text || '').match(/frame ([0-9]+) of/);"
          " return m ? Number(m[1]) - 1 : null; }")


def overlap(a, b) -> bool:
    return not (a["x"] + a["width"] <= b["x"] or b["x"] + b["width"] <= a["x"] or
                a["y"] + a["height"] <= b["y"] or b["y"] + b["height"] <= a["y"])


def test_playing_the_credit_animation_on_a_drawn_maze_shows_non_zero_values(server, tmp_path):  # noqa: F811
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1280, "height": 720})
        page.goto(server, timeout=60_000)
        open_page(page, "Credit assignment")
        page.get_by_text("The expected trace of a state").wait_for(timeout=90_000)
        page.locator("[data-testid=stSidebar] label", has_text="Draw / edit").click()
        area = page.locator("[data-testid=stSidebar] textarea")
        area.wait_for(timeout=60_000)
        area.fill(MAZE_12)
        area.press("Control+Enter")
        page.locator("label", has_text="the sidebar's environment").click()
        page.wait_for_function(f"() => ({SPREAD})() !== null", timeout=90_000)   # the 12x12 maps are drawn
        buttons = page.locator(".updatemenu-button")
        opening = page.evaluate(ACTIVE)                      # the animation opens on the first reward's frame
        assert opening > 3 and page.evaluate(SPREAD) > 0
        for k in range(1, 4):
            buttons.filter(has_text="◀ step").first.click()
            page.wait_for_function(f"() => ({ACTIVE})() === {opening - k}", timeout=10_000)
        assert page.evaluate(SPREAD) == 0                 # three frames before the first reward
        buttons.filter(has_text="step ▶").first.click()
        page.wait_for_function(f"() => ({ACTIVE})() === {opening - 2}", timeout=10_000)
        buttons.filter(has_text="play").first.click()
        page.wait_for_function(f"() => ({SPREAD})() > 0", timeout=60_000)       # the reward arrives
        buttons.filter(has_text="pause").first.click()
        assert page.evaluate(ACTIVE) >= opening and page.evaluate(SPREAD) > 0
        buttons.filter(has_text="reset").first.click()
        page.wait_for_function(f"() => ({ACTIVE})() === 0", timeout=10_000)
        label = page.locator(".js-plotly-plot .gtitle").first   # the frame's label
        assert label.text_content().startswith("frame 1 of ")
        page.locator(".slider-rail-rect").first.scroll_into_view_if_needed()
        boxes = [b.bounding_box() for b in buttons.all()]
        for other in (label, page.locator(".slider-rail-rect").first, page.locator(".slider-grip-rect").first):
            assert not any(overlap(b, other.bounding_box()) for b in boxes)
        # the two menus (reset, pause | step, play, step) are placed apart by hand (plots.STILL_MENU_PX)
        assert len(boxes) == 5 and not any(overlap(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1:])
        page.screenshot(path=str(tmp_path / "credit_maze.png"))
        browser.close()
