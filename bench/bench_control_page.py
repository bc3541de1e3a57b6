"""The Control page's speed: the cost estimate against measured GRPI runs, and the page in Chromium.

Targets (issue 7): GRPI with PVFs on four-room (d = 30, 100 x 100) well under 1 s; the
page's first visit under 3 s and cached interactions under 1 s (four-room, PVF); no
interaction over ~10 s without progress, which the page enforces with
``rlcore.budgets.grpi.grpi_seconds`` (it refuses runs estimated over 10 s), so the
estimate must not be far below the measured time.

    /work/.venv/bin/python bench/bench_control_page.py [--browser] [--repeat 3] [--quick]

Prints, per environment and method, the estimate, the best and median measured time of
``run_grpi`` (GRPI + evaluation, one BLAS thread) and their ratio; with ``--browser``, the
wall time of each interaction of a lecturer's visit in headless Chromium at 1280 x 720.
``--quick`` times a few small cases once (the script's check in CI); the browser visit is the same.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

import rlcore  # noqa: E402
from _app_server import app_server, launch_chromium  # noqa: E402
from appkit.control_cache import run_grpi  # noqa: E402
from rlcore.budgets.grpi import grpi_seconds  # noqa: E402
from rlcore.control import GRPIConfig, grpi, optimal_actions  # noqa: E402

CASES = [("four-room", m, 30, 100, 100) for m in ("pvf", "random", "sr", "graphwave", "node2vec", "state2vec", "vgae")]
CASES += [("four-room", "pvf", 30, 400, 1000), ("four-room", "state2vec", 30, 200, 200),
          ("four-room", "onehot", None, 100, 100), ("two-room", "struc2vec", 30, 100, 100),
          ("difficult-rooms", "pvf", 30, 100, 100)]
# The page's largest: a million samples, and an open grid of 1,600 cells (about its maze limit).
CASES += [("four-room", "pvf", 30, 1000, 1000), ("four-room", "onehot", None, 1000, 1000),
          ("four-room", "random", 100, 1000, 1000), ("difficult-rooms", "pvf", 50, 1000, 1000),
          ("open 40x40", "pvf", 30, 300, 1000), ("open 40x40", "pvf", 100, 1000, 1000),
          ("open 40x40", "random", 200, 1000, 1000)]
#: ``--quick``: the same kinds of case (a method with d, one-hot, a refusal by rlcore) on tiny mazes.
QUICK_CASES = [("two-room-small", m, 4, 10, 20) for m in ("pvf", "random", "node2vec")]
QUICK_CASES += [("two-room-small", "onehot", None, 10, 20), ("two-room-small", "pvf", 40, 2, 5)]
OPEN_40 = "\n".join(["#" * 42] + ["#" + "." * 40 + "#"] * 39 + ["#" + "." * 39 + "G#", "#" * 42])


def load(env: str):
    return rlcore.maze_to_mdp(rlcore.parse_maze(OPEN_40), rlcore.GridDynamics()) if env == "open 40x40" else rlcore.load_env(env)


def estimates(repeat: int, cases: list) -> None:
    # Warm up imports (gensim) outside the timings.
    mdp = rlcore.load_env("two-room-small")
    grpi(mdp, GRPIConfig.of("node2vec", 10, num_walks=5, walk_length=20), np.random.default_rng(9))
    print(f"{'env':11s} {'method':10s} {'d':>4s} {'N x T':>9s} {'estimate':>9s} {'best':>7s} {'median':>7s} ratio")
    for env, method, dim, n, t in cases:
        mdp = load(env)
        config = GRPIConfig.of(method, dim or mdp.n_states, num_walks=n, walk_length=t)
        guess = grpi_seconds(mdp, config)
        best = optimal_actions(mdp)  # cached by the page
        times = []
        for seed in range(repeat):
            start = time.perf_counter()
            try:
                run_grpi(mdp, config, seed, best)
            except rlcore.InputError as err:
                print(f"{env:11s} {method:10s} refused by rlcore: {err}")
                break
            times.append(time.perf_counter() - start)
        if times:
            print(f"{env:11s} {method:10s} {config.dim:4d} {n * t:9,d} {guess:8.2f}s {min(times):6.2f}s "
                  f"{statistics.median(times):6.2f}s {guess / statistics.median(times):5.1f}")


def browser() -> None:
    from playwright.sync_api import sync_playwright

    with app_server() as url:
        with sync_playwright() as p:
            b = launch_chromium(p)
            page = b.new_page(viewport={"width": 1280, "height": 720})

            def idle(start: float) -> float:
                time.sleep(0.15)  # the status widget appears a moment after a click
                while page.locator("[data-testid=stStatusWidget]").count():
                    time.sleep(0.03)
                return time.time() - start

            def arrows(title: str) -> str:
                return ("() => [...document.querySelectorAll('.js-plotly-plot')].some(el => "
                        f"(el.layout.title.text || '').includes('{title}') && "
                        "(el.data || []).some(t => t.name === 'greedy policy'))")

            start = time.time()
            page.goto(f"{url}/control")
            page.wait_for_function(arrows("optimal policy"), timeout=60_000)
            print(f"first visit (optimal policy drawn): {time.time() - start:.2f} s (idle {idle(start):.2f} s)")
            for label in ("Learn (PVF, d = 30, 100 x 100)", "Learn again (cached)"):
                start = time.time()
                page.get_by_role("button", name="Learn", exact=True).click()
                page.wait_for_function(arrows("learned greedy policy"), timeout=60_000)
                print(f"{label}: {idle(start):.2f} s")
            plot = page.locator(".js-plotly-plot").filter(has_text="learned greedy policy").first
            plot.scroll_into_view_if_needed()
            time.sleep(0.5)                       # the export menu redraws the row once
            area = plot.locator(".nsewdrag").first.bounding_box()
            start = time.time()
            page.mouse.click(area["x"] + area["width"] * 0.85, area["y"] + area["height"] * 0.15)
            page.get_by_text("rollout from (1,11)").wait_for(timeout=60_000)
            print(f"click a cell -> new rollout: {idle(start):.2f} s")
            start = time.time()
            page.get_by_role("tab", name="Steps vs d (Fig 4.8)").click()
            page.get_by_role("button", name="Run sweep").click()
            page.get_by_text("(24 of 24 runs)").wait_for(timeout=120_000)
            print(f"Fig 4.8 sweep, PVF + random x 4 d x 3 runs: {idle(start):.2f} s")
            b.close()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--browser", action="store_true", help="also time the page in headless Chromium")
    p.add_argument("--quick", action="store_true", help="a few tiny cases, once each: seconds (CI)")
    args = p.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with threadpool_limits(1, user_api="blas"):
        estimates(1 if args.quick else args.repeat, QUICK_CASES if args.quick else CASES)
    if args.browser:
        browser()


if __name__ == "__main__":
    main()
