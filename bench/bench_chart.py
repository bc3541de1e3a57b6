"""The app's chart element (``appkit/chart.py``, plotly.js's cartesian bundle) against
``st.plotly_chart`` (Streamlit's full plotly bundle), in Chromium: the Maze page's two value maps
(four-room, log scale, greedy arrows) in a browser context that has never seen the app, as a
student's first lecture link.  Time from the request to both maps drawn, the two kinds
alternated on one server.

    /work/.venv/bin/python bench/bench_chart.py [--runs 6 | --quick]

Prints each kind's times, their medians and the ratio.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from _app_server import app_server, launch_chromium  # noqa: E402

#: Both maps drawn by ``st.plotly_chart`` (``?draw=streamlit``) or by the element (``?draw=element``).
PAIR_APP = f'''
import sys
sys.path.insert(0, {str(ROOT)!r})
import streamlit as st
from appkit import chart, ui
from rlcore import plots

choice = ui.EnvChoice("four-room")
mdp = ui.load(choice)[0]
draw = st.query_params.get("draw", "element")
for column, policy in zip(st.columns(2), ("random", "optimal")):
    fig = plots.value_map(mdp, ui.values(choice, policy), policy, "log", kinds=ui.kinds(choice),
                          greedy=ui.greedy(choice, policy))
    with column:
        (st.plotly_chart if draw == "streamlit" else chart.plotly_chart)(fig, key=f"map_{{policy}}")
'''
DRAWN = "() => [...document.querySelectorAll('.js-plotly-plot')].filter(e => e._fullData).length >= 2"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=6)
    parser.add_argument("--quick", action="store_true", help="one run of each kind (checks the script runs, CI)")
    args = parser.parse_args()
    if args.quick:
        args.runs = 1
    from playwright.sync_api import sync_playwright

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / "app.py").write_text(PAIR_APP)
        (Path(folder) / "static").symlink_to(ROOT / "static")      # the app's static folder, served
        with app_server(folder=Path(folder), flags=("--server.enableStaticServing", "true")) as url, \
                sync_playwright() as p:
            times = {"streamlit": [], "element": []}
            browser = launch_chromium(p)
            for run in range(args.runs + 1):                # run 0 warms the server's caches
                for kind in times:
                    context = browser.new_context(viewport={"width": 1280, "height": 720})
                    page = context.new_page()
                    start = time.time()
                    page.goto(f"{url}/?draw={kind}", timeout=120_000)
                    page.wait_for_function(DRAWN, timeout=120_000, polling=20)
                    if run:
                        times[kind].append(time.time() - start)
                    context.close()
            browser.close()
    for kind, ts in times.items():
        print(f"{kind:10s} " + " ".join(f"{t:.2f}" for t in ts) + f"  median {statistics.median(ts):.2f} s")
    ratio = statistics.median(times["streamlit"]) / statistics.median(times["element"])
    print(f"st.plotly_chart / element: {ratio:.2f}x")


if __name__ == "__main__":
    main()
