"""The credit animation's player in headless Chromium (appkit/chart.js): it opens on the first reward's
frame; the step buttons move one frame and reset goes to the first; playing advances at the speed chosen
in the browser (32 frames/s against 2) without a rerun; changing the page's speed setting reruns the page
but keeps the frame shown and sets the player's speed; the maps show values once the reward has spread;
no page error."""

import re
import time

from playwright.sync_api import sync_playwright

from test_browser import CHROMIUM, FLAGS, server  # noqa: F401  (server is a fixture)

LINK = "credit?env=two-room-small&cr_env=the+sidebar%27s+environment"
PLOT = "[...document.querySelectorAll('.js-plotly-plot')].find(el => el.__rlcorePlayer)"
#: How many colours the three learners' maps show beyond one (walls left out): 0 while every value is
#: the same (0 before the first reward).  The maps draw colour levels (rlcore.plots.colour_levels).
SPREAD = (f"() => {{ const el = {PLOT}; if (!el) return null;"
          " const maps = el._fullData.filter(t => t.name === 'value').slice(0, 3);"
          " const walls = el._fullData.filter(t => t.name === 'walls');"
          " const seen = new Set(); maps.forEach((t, k) => Array.from(t.z, (r, i) => Array.from(r).forEach((v, j) =>"
          " { const w = walls[k].z[i][j]; if (w === null || Number.isNaN(w)) seen.add(v); })));"
          " return seen.size - 1; }")
FRAME = f"() => {{ const el = {PLOT}; return el ? el.__rlcorePlayer.frame : null; }}"
SHOWN = f"() => {{ const el = {PLOT}; return el ? el.__rlcorePlayer.shown : null; }}"


def label_frame(page) -> int:
    text = page.locator(".rlcore-player-label").text_content()
    return int(re.match(r"frame (\d+) of", text)[1]) - 1


#: Frames the player has moved on since play was pressed, and the seconds since, read together.
PLAYED = (f"() => {{ const p = ({PLOT}).__rlcorePlayer;"
          " return [p.frame - p.f0, (performance.now() - p.t0) / 1000, p.playing]; }")


def advance(page, fps: int, seconds: float = 2.0) -> tuple[int, float]:
    """``(frames moved on, seconds)`` after about ``seconds`` of play at ``fps`` from the first frame."""
    page.locator(".rlcore-player-speed").select_option(str(fps))
    page.locator(".rlcore-player button", has_text="reset").click()
    page.locator(".rlcore-player-play").click()
    time.sleep(seconds)
    moved, elapsed, playing = page.evaluate(PLAYED)
    page.locator(".rlcore-player-play").click()            # pause
    assert playing
    return moved, elapsed


def test_the_player_steps_plays_at_its_speed_and_keeps_its_frame_over_a_rerun(server, tmp_path):  # noqa: F811
    errors = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.on("pageerror", lambda err: errors.append(str(err)))
        page.goto(f"{server}/{LINK}", timeout=60_000)
        page.locator(".rlcore-player-label").wait_for(timeout=120_000)
        page.wait_for_function(f"() => ({SPREAD})() !== null", timeout=60_000)
        opening = label_frame(page)
        assert opening > 3 and "★" in page.locator(".rlcore-player-label").text_content()
        assert page.evaluate(SPREAD) > 0                         # the first reward's frame shows it spread
        step_back = page.locator(".rlcore-player button", has_text="◀ step")
        for k in range(1, 4):
            step_back.click()
            page.wait_for_function(f"() => ({SHOWN})() === {opening - k}", timeout=10_000)
        assert label_frame(page) == opening - 3 and page.evaluate(SPREAD) == 0     # before the first reward
        page.locator(".rlcore-player button", has_text="step ▶").click()
        page.wait_for_function(f"() => ({SHOWN})() === {opening - 2}", timeout=10_000)

        for fps in (32, 2):                          # the frame shown is the one due at the speed chosen
            moved, elapsed = advance(page, fps)
            assert abs(moved - fps * elapsed) <= max(1.5, 0.1 * fps * elapsed), (fps, moved, elapsed)

        # The page's speed setting: a rerun that keeps the player's frame and sets its speed.
        page.locator(".rlcore-player button", has_text="◀ step").click()
        kept = page.evaluate(FRAME)
        thumb = page.locator(".st-key-cr_speed input[type=range]")
        thumb.focus()
        thumb.press("ArrowLeft")                                 # 8 -> 4 frames/s
        page.wait_for_function("() => document.querySelector('.rlcore-player-speed').value === '4'",
                               timeout=60_000)
        time.sleep(1.0)
        assert page.evaluate(FRAME) == kept and label_frame(page) == kept
        page.locator(".rlcore-player button", has_text="reset").click()
        page.wait_for_function(f"() => ({SHOWN})() === 0", timeout=10_000)
        page.screenshot(path=str(tmp_path / "credit.png"), full_page=True)
        browser.close()
    assert errors == []
