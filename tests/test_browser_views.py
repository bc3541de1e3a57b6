"""In Chromium, for the one declaration per view: a share link of a drawn maze in a new browser
(its length, its numbers), a lecture link's settings line, and a fresh server's sidebar, which
lists only pages (the Streamlit helpers live in appkit/, not pages/)."""

import re
import time

import rlcore
from bench._app_server import app_server
from test_browser import server  # noqa: F401 - the fixture: a fresh server
from test_browser_editor import browser  # noqa: F401 - the fixture: one Chromium for the module
from test_links import TWELVE

METRICS = "() => [...document.querySelectorAll('[data-testid=stMetricValue]')].map(e => e.innerText)"


def settled_metrics(page) -> list:
    page.wait_for_function(f"() => ({METRICS})().length >= 1", timeout=90_000)
    page.wait_for_function("() => !document.querySelector('[data-testid=stStatusWidget] button')", timeout=90_000)
    page.wait_for_timeout(1500)
    return page.evaluate(METRICS)


def test_a_share_link_of_a_drawn_maze_is_short_and_a_new_browser_finds_the_same_numbers(server, browser):
    token = rlcore.pack_maze(TWELVE)
    # An old-style link that spells out defaults too (repr_policy, repr_value_scale): the app's own
    # link of that view leaves them out.
    page = browser.new_context(viewport={"width": 1400, "height": 1000}).new_page()
    page.goto(f"{server}/representations?maze={token}&repr_0_method=sr&repr_0_sr_dim=6&repr_policy=random"
              "&repr_value_scale=log", timeout=60_000)
    first = settled_metrics(page)
    link = page.url
    assert len(link) <= 400, link
    assert "maze=" in link and "repr_0_sr_dim=6" in link and "repr_policy" not in link, link
    again = browser.new_context(viewport={"width": 1400, "height": 1000}).new_page()    # another browser
    again.goto(link, timeout=60_000)
    assert settled_metrics(again) == first
    mdp = rlcore.maze_to_mdp(rlcore.parse_maze(TWELVE))
    fit = rlcore.least_squares_fit(rlcore.compute_features(mdp, rlcore.FeatureSpec.of("sr", 6)),
                                   rlcore.random_policy_values(mdp))
    assert f"{fit.mse:.4g}" in first
    page.context.close()
    again.context.close()


def test_a_lecture_link_states_its_settings_and_hides_the_controls_captions(server, browser):
    page = browser.new_context(viewport={"width": 1400, "height": 1000}).new_page()
    page.goto(f"{server}/control?env=two-room-small&lecture=1&ctl_walks=50", timeout=60_000)
    line = page.get_by_text(re.compile(r"^Settings: two-room-small"))
    line.wait_for(timeout=60_000)
    text = line.inner_text()
    assert "N walks 50" in text and "representation Proto-value functions" in text, text
    # the widgets' cost caption is drawn, and hidden with them
    page.get_by_text("samples · about").first.wait_for(state="hidden", timeout=30_000)
    assert page.get_by_text("samples · about").count() == 1
    page.context.close()


def test_a_fresh_servers_sidebar_lists_only_pages_at_every_moment(browser):
    """Polled every 0.5 s from the first request on.  Until app.py's first run calls st.navigation,
    Streamlit would list the entry point ("app") and the files of pages/ by their names: the
    navigation is off until then (.streamlit/config.toml), so only the pages' titles ever show."""
    from pathlib import Path

    pages = {p.stem for p in (Path(__file__).resolve().parent.parent / "pages").glob("*.py")}
    assert not [p for p in pages if p.startswith("_")]                 # no helper module among them
    seen = set()
    with app_server() as url:
        page = browser.new_page()
        page.goto(url, wait_until="commit", timeout=60_000)
        end = time.time() + 8
        while time.time() < end:
            seen |= set(page.evaluate("() => [...document.querySelectorAll('[data-testid=stSidebarNav] a')]"
                                      ".map(a => a.innerText.trim())"))
            time.sleep(0.5)
        page.close()
    names = {name.split("\n")[-1] for name in seen}         # an icon's ligature comes first in the text
    titles = {"About", "Guided tour", "Maze & values", "Maze editor", "Representations", "Control (GRPI)",
              "Credit assignment", "Studies", "Deep traces"}
    assert "Maze & values" in names and names <= titles, names - titles
