"""In Chromium (issue 23): live stepping on Maze & values (a Sweep click redraws V_k with its
values written in the cells; the map's own play steps on in the browser, without the server), and a
goal painted with its own value in the editor, carried by the link to a fresh browser."""

import rlcore
from rlcore.bellman import BellmanArrays, sweeps
from rlcore.plots_live import written
from test_browser import server  # noqa: F401 - the fixture: a fresh server
from test_browser_editor import browser  # noqa: F401 - the fixture: one Chromium for the module

#: The written values of the live map (its "values" text traces), by cell.
WRITTEN = ("() => { const el = [...document.querySelectorAll('.js-plotly-plot')].find("
           "e => e._fullData && e._fullData.some(t => t.name === 'values'));"
           " if (!el) return null; const out = {};"
           " for (const t of el._fullData.filter(t => t.name === 'values'))"
           "   for (let i = 0; i < t.x.length; i++) out[`${Math.round(t.y[i] + 0.3)},${Math.round(t.x[i])}`] = t.text[i];"
           " return out; }")


def expected(k: int) -> dict:
    mdp = rlcore.load_env("two-room-small")
    values = written(sweeps(BellmanArrays.of(mdp), "value iteration", k))
    return {f"{r},{c}": values[s] for s, (r, c) in enumerate(mdp.coords)}


def test_a_sweep_click_and_the_maps_own_play_show_k_sweeps(server, browser):
    page = browser.new_page(viewport={"width": 1400, "height": 1400})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{server}/maze?env=two-room-small&maze_live=true&maze_operator=value+iteration", timeout=60_000)
    page.locator(".gtitle", has_text="after 0 sweeps").first.wait_for(timeout=60_000)
    for k in (1, 2):
        page.get_by_role("button", name="Sweep", exact=True).click()
        page.locator(".gtitle", has_text=f"after {k} sweeps").first.wait_for(timeout=30_000)
    page.wait_for_timeout(500)
    assert page.evaluate(WRITTEN) == expected(2)
    assert "maze_sweeps=2" in page.url                      # the link opens on k = 2
    page.get_by_text("▶ play", exact=True).click()          # in the browser: the server is not asked
    page.locator(".gtitle", has_text="after 5 sweeps").first.wait_for(timeout=30_000)
    page.get_by_text("❚❚ pause", exact=True).click()
    page.wait_for_timeout(800)
    shown = int(page.locator(".gtitle", has_text="sweeps").first.text_content().split("after ")[1].split(" ")[0])
    assert shown >= 5 and page.evaluate(WRITTEN) == expected(shown)
    assert page.get_by_text("k = 2 sweeps").count() == 1      # the server's k is still the link's
    assert not errors, errors                                 # the app's player: no rejected promise on pause

    page.close()


def test_a_goal_painted_with_its_value_travels_in_the_link(server, browser):
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.goto(f"{server}/editor?env=two-room-small&edit_kind=G&edit_goal_reward=40.0", timeout=60_000)
    page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot')]"
                           ".filter(e => e._fullData).length >= 2", timeout=60_000)
    page.wait_for_timeout(1000)
    grid = page.locator(".js-plotly-plot").first.locator(".nsewdrag").first.bounding_box()
    h, w, r, c = 7, 8, 2, 2
    page.mouse.click(grid["x"] + (c + 0.5) / w * grid["width"], grid["y"] + (r + 0.5) / h * grid["height"])
    page.get_by_text("(2,2) .→G=40").wait_for(timeout=30_000)
    page.wait_for_timeout(1000)
    link = page.url.replace("/editor", "/maze")
    page.close()
    fresh = browser.new_context().new_page()
    fresh.goto(link, timeout=60_000)
    fresh.get_by_text("cells with their own reward: (2,2) +40").wait_for(timeout=60_000)
    fresh.close()
