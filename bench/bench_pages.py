"""Every page on every thesis grid preset and a drawn 12x12 maze, in Chromium: the time from
opening the page's link to its figures drawn and the app idle, the first time (the server
computes) and again in a new session (the server's caches answer).  Issue 8's targets: under
3 s the first time, under 1 s cached.

    /work/.venv/bin/python bench/bench_pages.py [--pages maze credit ...] [--envs four-room ...]

Prints one row per page and environment, and the slowest of each kind.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from urllib.parse import urlencode

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import rlcore  # noqa: E402
from _app_server import app_server, launch_chromium  # noqa: E402

DRAWN_12 = "\n".join(["############"] + ["#..........#"] * 4 + ["#....##....#"] + ["#..........#"] * 4
                     + ["#.........G#", "############"])
ENVS = [n for n, p in rlcore.PRESETS.items() if p.maze is not None] + ["drawn 12x12"]
#: Each page's link parameters beyond the environment, and how many figures it draws.
PAGES = {"maze": ({}, 2), "editor": ({}, 1), "representations": ({}, 3), "control": ({}, 1),
         "credit": ({"cr_env": "the sidebar's environment"}, 1), "tour": ({}, 1)}


def link(page: str, env: str) -> str:
    extra, _ = PAGES[page]
    where = {"maze": rlcore.pack_maze(DRAWN_12)} if env == "drawn 12x12" else {"env": env}
    return f"/{page}?{urlencode(where | extra)}"


def visit(browser, url: str, figures: int) -> tuple[float, int, int]:
    """Seconds to ``figures`` drawn plotly charts and an idle app; tracebacks and errors shown."""
    page = browser.new_page(viewport={"width": 1280, "height": 720})
    start = time.time()
    page.goto(url, timeout=180_000)
    page.wait_for_function(f"() => [...document.querySelectorAll('.js-plotly-plot')]"
                           f".filter(e => e._fullData).length >= {figures} || "
                           "document.querySelector('[data-testid=stException], [data-testid=stAlertContentError]')",
                           timeout=180_000)
    time.sleep(0.15)
    while page.locator("[data-testid=stStatusWidget]").count():
        time.sleep(0.03)
    seconds = time.time() - start
    errors = page.locator("[data-testid=stException]").count(), page.locator("[data-testid=stAlertContentError]").count()
    page.close()
    return seconds, *errors


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--pages", nargs="*", default=list(PAGES), choices=list(PAGES))
    parser.add_argument("--envs", nargs="*", default=ENVS, choices=ENVS)
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    worst = {"first": (0.0, ""), "cached": (0.0, "")}
    with app_server() as base, sync_playwright() as p:
        browser = launch_chromium(p)
        warm = browser.new_page()                                  # the server's imports, once
        warm.goto(f"{base}/", timeout=180_000)
        warm.locator("[data-testid='stSidebarNav'] a").first.wait_for(timeout=180_000)
        warm.close()
        print(f"{'page':16s} {'environment':16s} {'first':>7s} {'cached':>7s}  problems")
        for page in args.pages:
            for env in args.envs:
                url = base + link(page, env)
                first, tb1, err1 = visit(browser, url, PAGES[page][1])
                cached, tb2, err2 = visit(browser, url, PAGES[page][1])
                problems = f"{tb1 + tb2} tracebacks, {err1 + err2} errors" if tb1 + tb2 + err1 + err2 else ""
                print(f"{page:16s} {env:16s} {first:6.2f}s {cached:6.2f}s  {problems}", flush=True)
                for kind, t in (("first", first), ("cached", cached)):
                    if t > worst[kind][0]:
                        worst[kind] = (t, f"{page} on {env}")
        browser.close()
    print(f"slowest first visit {worst['first'][0]:.2f} s ({worst['first'][1]}); "
          f"slowest cached {worst['cached'][0]:.2f} s ({worst['cached'][1]})")


if __name__ == "__main__":
    main()
