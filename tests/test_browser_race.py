"""A drawn maze opened from a link survives a click that interrupts the session's first run
(in headless Chromium): the sidebar's text box keeps the maze and no page says it is empty.

Before the fix the first run's value for the text box never reached the browser when a sidebar
link was clicked while that run was still going, and the browser's empty box then emptied the
maze on the next page (2 of 3 tries at load ~20 on this machine).  Each try clicks at once, so
the race is open however fast the machine; a quiet machine may not lose it, a loaded one did.
"""

import json
from urllib.parse import urlencode

from playwright.sync_api import sync_playwright

import rlcore
from test_browser import CHROMIUM, FLAGS, server  # noqa: F401  (server is a fixture)

MAZE_12 = "\n".join(["############"] + ["#..........#"] * 4 + ["#....##....#"] + ["#..........#"] * 4
                    + ["#.........G#", "############"])
ERRORS = "[data-testid=stException], [data-testid=stAlertContentError]"


def settle(page, title: str) -> None:
    page.locator("[data-testid='stSidebarNav'] a", has_text=title).first.click()
    page.get_by_role("heading", level=1).filter(has_text=title.split(" ")[0]).first.wait_for(timeout=90_000)
    page.wait_for_timeout(300)
    page.wait_for_function("!document.querySelector('[data-testid=stStatusWidget]')", timeout=90_000)


def test_a_linked_maze_survives_a_click_during_the_first_run(server):  # noqa: F811
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        for _ in range(3):
            page = browser.new_page(viewport={"width": 1280, "height": 720})
            page.goto(f"{server}/?{urlencode({'maze': rlcore.pack_maze(MAZE_12)})}", timeout=90_000)
            nav = page.locator("[data-testid='stSidebarNav'] a", has_text="Maze & values").first
            nav.wait_for(timeout=90_000)
            nav.click()                                          # before the first run has finished
            for title in ("Maze editor", "Representations", "Maze & values"):
                settle(page, title)
                # The sidebar may still be redrawing: wait for its box to hold the maze (it stayed
                # empty, and the pages said "The maze is empty.", when the value was lost).
                page.wait_for_function(f"() => [...document.querySelectorAll('[data-testid=stSidebar] textarea')]"
                                       f".some(t => t.value === {json.dumps(MAZE_12)})", timeout=30_000)
                errors = page.locator(ERRORS).all_inner_texts()
                assert not errors, (title, errors)
            page.close()
        browser.close()
