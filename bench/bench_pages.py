"""Every page on every thesis grid preset and a drawn 12x12 maze, in Chromium, as a class uses
the app: one tab per environment (opened on its link, on the About page: its text, its map (a
picture), and plotly.js (the cartesian bundle, ``appkit/chart.py``) loaded after them while the reader
reads (``ui.load_chart_code``: fetched and compiled, ~0.7-1.0 s after the map on this 2-core machine)),
then each page through the sidebar: the time from the click to its figures drawn and the app
idle, the first time (the server computes) and again after a visit elsewhere (the server's caches
answer).  Issue 8's targets: under 3 s the first time, under 1 s cached.

    /work/.venv/bin/python bench/bench_pages.py [--pages maze credit ...] [--envs four-room ...] [--links] [--quick]

Prints one row per page and environment, and the slowest of each kind.  ``--links`` opens each
page's link in a browser that has never seen the app instead (:func:`links`).  ``--quick``: the
two-room-small only, the Credit page only (its switch to the maze included; the Maze page opens first
in every run); the script's check in CI.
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
from appkit.ui import CHART_CODE_KEY  # noqa: E402
from _app_server import app_server, launch_chromium  # noqa: E402

DRAWN_12 = "\n".join(["############"] + ["#..........#"] * 4 + ["#....##....#"] + ["#..........#"] * 4
                     + ["#.........G#", "############"])
ENVS = [n for n, p in rlcore.PRESETS.items() if p.maze is not None] + ["drawn 12x12"]
#: Each page: its title in the sidebar and how many figures it draws.
#: The landing page's title, and a reader's pause on it before the first click.
ABOUT_TITLE, READING_SECONDS = "Data-efficient reinforcement learning, explored", 2.0
PAGES = {"maze": ("Maze & values", 2), "editor": ("Maze editor", 2), "representations": ("Representations", 4),
         "control": ("Control (GRPI)", 1), "credit": ("Credit assignment", 4), "tour": ("Guided tour", 0)}


def env_link(env: str, page: str = "") -> str:
    """The link of ``page`` (a key of PAGES; About by default) on ``env``."""
    where = {"maze": rlcore.pack_maze(DRAWN_12)} if env == "drawn 12x12" else {"env": env}
    return f"/{page}?{urlencode(where)}"


def grid_rows(env: str) -> int:
    return 12 if env == "drawn 12x12" else rlcore.load_env(env).grid_shape[0]


def idle(page, start: float, figures: int, loader: bool = False) -> float:
    """Seconds since ``start`` until ``figures`` plotly charts are drawn and the app is idle; the
    out-of-sight chart that loads plotly.js (``ui.load_chart_code``) counts only with ``loader``."""
    shown = "" if loader else f" && !e.closest('.st-key-{CHART_CODE_KEY}')"
    page.wait_for_function(f"() => [...document.querySelectorAll('.js-plotly-plot')]"
                           f".filter(e => e._fullData{shown}).length >= {figures} || "
                           "document.querySelector('[data-testid=stException], [data-testid=stAlertContentError]')",
                           timeout=180_000)
    time.sleep(0.15)                      # the status widget appears a moment after a click
    while page.locator("[data-testid=stStatusWidget]").count():
        time.sleep(0.03)
    return time.time() - start


def open_page(page, title: str, figures: int) -> float:
    start = time.time()
    page.locator("[data-testid='stSidebarNav'] a", has_text=title).first.click()
    return idle(page, start, figures)


def problems(page) -> str:
    tb = page.locator("[data-testid=stException]").count()
    errors = page.locator("[data-testid=stAlertContentError]").all_inner_texts()
    return f"{tb} tracebacks, {len(errors)} errors: {' | '.join(e[:80] for e in errors)}" if tb or errors else ""


def links(browser, base: str, pages: list[str], envs: list[str]) -> None:
    """Each page's link opened in a browser that has never seen the app (a new context: no
    HTTP or code cache), as a student opens a lecture link: once while the server computes,
    then twice more from its caches.  Until the page's figures are drawn and the app is idle."""
    worst = (0.0, "")
    print(f"{'link':16s} {'environment':16s} {'first':>7s} {'cached':>15s}  problems")
    for name in pages:
        title, figures = PAGES[name]
        for env in envs:
            times = []
            for _ in range(3):
                context = browser.new_context(viewport={"width": 1280, "height": 720})
                page = context.new_page()
                start = time.time()
                page.goto(base + env_link(env, name), timeout=180_000)
                times.append(idle(page, start, figures))
                trouble = problems(page)
                context.close()
            print(f"{name:16s} {env:16s} {times[0]:6.2f}s {times[1]:6.2f} / {times[2]:5.2f}s  {trouble}", flush=True)
            worst = max(worst, (max(times[1:]), f"{name} on {env}"))
    print(f"slowest link from the server's caches {worst[0]:.2f} s ({worst[1]})")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--pages", nargs="*", default=list(PAGES), choices=list(PAGES))
    parser.add_argument("--envs", nargs="*", default=ENVS, choices=ENVS)
    parser.add_argument("--links", action="store_true", help="open each page's link in a new browser instead")
    parser.add_argument("--quick", action="store_true", help="Credit on the two-room-small only (CI)")
    args = parser.parse_args()
    if args.quick:
        args.envs, args.pages = ["two-room-small"], ["credit"]
    from playwright.sync_api import sync_playwright

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if args.links:
        with app_server() as base, sync_playwright() as p:
            browser = launch_chromium(p)
            links(browser, base, args.pages, args.envs)
            browser.close()
        return
    worst = {"first": (0.0, ""), "cached": (0.0, "")}
    with app_server() as base, sync_playwright() as p:
        browser = launch_chromium(p)
        warm = browser.new_page()                                  # the server's imports, once
        warm.goto(f"{base}/", timeout=180_000)
        warm.locator("[data-testid='stSidebarNav'] a").first.wait_for(timeout=180_000)
        warm.close()
        print(f"{'page':16s} {'environment':16s} {'first':>7s} {'cached':>7s}  problems")
        for env in args.envs:
            page = browser.new_page(viewport={"width": 1280, "height": 720})
            start = time.time()
            page.goto(base + env_link(env), timeout=180_000)
            page.get_by_text(ABOUT_TITLE).wait_for(timeout=180_000)
            text = time.time() - start
            page.wait_for_function("() => [...document.querySelectorAll('[data-testid=stImage] img')]"
                                   ".some(i => i.complete && i.naturalWidth > 0)", timeout=180_000)
            about = time.time() - start
            charts = idle(page, start, 1, loader=True)   # the hidden chart (ui.load_chart_code): plotly.js ready
            time.sleep(READING_SECONDS)
            opened = open_page(page, "Maze & values", 2)
            print(f"{'(tab opened)':16s} {env:16s} {about:6.2f}s          (About's text {text:.2f} s, its map "
                  f"{about:.2f} s, plotly.js ready {charts:.2f} s; Maze & values {opened:.2f} s after a click "
                  f"{READING_SECONDS:g} s later)", flush=True)
            for name in args.pages:
                title, figures = PAGES[name]
                first = open_page(page, title, figures)
                if name == "credit":              # opens on the open world: switch to this maze
                    print(f"{'credit (open world)':16s} {env:16s} {first:6.2f}s", flush=True)
                    start = time.time()
                    page.get_by_text("the sidebar's environment").click()
                    # until the animation shows this maze, its rows and its walls (the open world's chart,
                    # wall-less, is there meanwhile)
                    page.wait_for_function("(rows) => [...document.querySelectorAll('.js-plotly-plot')].some(el =>"
                                           " ((el.layout.meta || {}).player) && el._fullData.some(t =>"
                                           " t.name === 'value' && t.z.length === rows) && el._fullData.some(t =>"
                                           " t.name === 'walls' && Array.from(t.z).some(r => Array.from(r)"
                                           ".some(v => v === 1))))", arg=grid_rows(env), timeout=180_000,
                                           polling=100)
                    first = idle(page, start, figures)   # the switch: this maze's first animation
                page.locator("[data-testid='stSidebarNav'] a", has_text="About").first.click()
                time.sleep(1.0)                   # a visit elsewhere (the About page, its map picture)
                cached = open_page(page, title, figures)
                print(f"{name:16s} {env:16s} {first:6.2f}s {cached:6.2f}s  {problems(page)}", flush=True)
                for kind, t in (("first", first), ("cached", cached)):
                    if t > worst[kind][0]:
                        worst[kind] = (t, f"{name} on {env}")
            page.close()
        browser.close()
    print(f"slowest first visit {worst['first'][0]:.2f} s ({worst['first'][1]}); "
          f"slowest cached {worst['cached'][0]:.2f} s ({worst['cached'][1]})")


if __name__ == "__main__":
    main()
