"""How much sooner could a page's link draw in a new browser if the app could start its code
earlier?  An upper bound, measured by rewriting Streamlit's index.html in the browser (Playwright
fulfils the page's request) to ask at once for (b) plotly.js's cartesian bundle (``async``), (c)
every JavaScript chunk the page ends up using (``modulepreload``), or both, against the page as
Streamlit serves it.  The app itself cannot do this (Streamlit serves index.html); if none of the
variants is faster, the time left is Streamlit's and plotly.js's own work in that browser.

    /work/.venv/bin/python bench/bench_preload_bound.py [PATH] [FIGURES] [RUNS] [--quick]

e.g. ``representations?env=four-room 3 6``; ``--quick``: ``maze?env=two-room-small 2 1``, the page as
served and with both changes only (CI).  Prints each run's seconds until FIGURES charts are
drawn and the app is idle, then the medians.  A fulfilled page counts as public for Chromium's
local network access checks, which would block its websocket: they are turned off here.
"""

from __future__ import annotations

import argparse
import re
import shutil
import statistics
import time
import urllib.request

from playwright.sync_api import sync_playwright

from _app_server import CHROMIUM_FLAGS, app_server
from bench_pages import idle

BUNDLE = "/app/static/plotly-cartesian-4.1.1.min.js"
VARIANTS = {"as served": "", "bundle early": "b", "chunks preloaded": "c", "both": "bc"}


def tags(kind: str, chunks: list[str]) -> str:
    preload = "".join(f'<link rel="modulepreload" crossorigin href="./static/js/{c}">' for c in chunks)
    return (preload if "c" in kind else "") + (f'<script async src="{BUNDLE}"></script>' if "b" in kind else "")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path", nargs="?", default="representations?env=four-room", help="the page's link")
    parser.add_argument("figures", nargs="?", type=int, default=3, help="charts the page draws")
    parser.add_argument("runs", nargs="?", type=int, default=6)
    parser.add_argument("--quick", action="store_true", help="the Maze page on two-room-small, one run (CI)")
    args = parser.parse_args()
    path, figures, runs = ("maze?env=two-room-small", 2, 1) if args.quick else (args.path, args.figures, args.runs)
    variants = {name: VARIANTS[name] for name in ("as served", "both")} if args.quick else VARIANTS
    flags = CHROMIUM_FLAGS + ["--disable-features=LocalNetworkAccessChecks,BlockInsecurePrivateNetworkRequests"]
    with app_server() as base, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=flags)
        warm = browser.new_page()                 # the server computes once; the runs are cached
        warm.goto(f"{base}/{path}")
        idle(warm, time.time(), figures)
        chunks = sorted({name.split("/")[-1] for name in warm.evaluate(
            "() => performance.getEntriesByType('resource').map(e => e.name)") if "/static/js/" in name})
        warm.close()
        index = urllib.request.urlopen(f"{base}/{path}").read().decode()
        page_path = re.compile(r".*/" + re.escape(path.split("?")[0]) + r"(\?.*)?$")
        times = {name: [] for name in variants}
        for run in range(runs):
            for name, kind in variants.items():
                context = browser.new_context(viewport={"width": 1280, "height": 720})
                page = context.new_page()
                body = index.replace("</head>", tags(kind, chunks) + "</head>")
                page.route(page_path, lambda route, request, body=body: route.fulfill(
                    status=200, content_type="text/html", body=body))
                start = time.time()
                page.goto(f"{base}/{path}", wait_until="commit")
                times[name].append(idle(page, start, figures))
                context.close()
            print(f"run {run + 1}: " + ", ".join(f"{n} {t[-1]:.2f} s" for n, t in times.items()), flush=True)
        print(f"{path}, {len(chunks)} chunks, medians: "
              + ", ".join(f"{n} {statistics.median(t):.2f} s" for n, t in times.items()))


if __name__ == "__main__":
    main()
