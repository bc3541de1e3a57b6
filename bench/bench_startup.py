"""Where a user waits (issue 27), each figure a ratio against its reference, measured in one run.

1. Start-up: ``python -m rlcore --help``, each command's ``--help`` and ``values`` on the two-room,
   against ``python -c "import numpy"`` (fresh processes, alternating, median).
2. BLAS threads: a dense symmetric eigenproblem (PVF's dense branch) at several sizes on one
   thread and on the pool, medians and bests, beside the threads rlcore.threads gives it.
3. A single credit run (``TraceLearner.single``: the plain per-transition loop) against a lean
   hand-written numpy loop of the same equations on the same episodes (TD(0.9) and ET(0.9),
   two-room, 50 episodes, alpha = beta = n(s)^-0.5), best of alternating runs, and the largest
   difference of their values (they must agree).
4. Each page's first run in AppTest (a fresh process per run: app.py on the page's link, everything
   imported and computed as on a fresh server's first visit) against a bare page with one plotly
   heatmap, and its cached rerun (the second ``at.run()``); median of runs.
5. ``--chromium``: each page's first visit in a fresh Chromium context (no HTTP or code cache),
   opened on its link, until its figures are drawn and the app is idle, against a bare Streamlit
   app's page in a fresh context; the server warm (a first visit before), median of runs.
6. ``--chromium`` also: each page's cached interactions (a declared radio moved and back, from the press
   to the page's last change; target 0.3 s).
7. The deep step against its bound: ``bench/bench_deep_bound.py --rounds RUNS``, run as its own process
   (it pins its cores) at the end; without the optional deep stack it says so.

Ratios, not seconds, are the figures: on this shared 2-core machine absolute times move with the
load (printed at the start).

    /work/venv/bin/python bench/bench_startup.py [--runs 5] [--chromium] [--quick]

``--quick``: two runs of start-up (``--help`` and ``values`` only), the credit comparison on 10
episodes, AppTest of the bare page and the Deep page once, no Chromium; a few seconds (CI).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from rlcore.commands import COMMANDS  # noqa: E402
from _lean_credit import lean_loop  # noqa: E402
from bench_pages import PAGES as SIDEBAR_PAGES, idle, problems  # noqa: E402

PAGES = ("maze", "editor", "representations", "control", "credit", "studies", "deep", "tour")
#: Plotly charts each page draws on its first visit, all of them (Chromium waits for them): bench_pages'
#: counts, and those of the pages it does not open.
FIGURES = {**{name: charts for name, (_, charts) in SIDEBAR_PAGES.items()}, "studies": 0, "deep": 2, "bare": 1}
BARE_PAGE = '''import numpy as np
import plotly.graph_objects as go
import streamlit as st

st.title("Bare page")
st.plotly_chart(go.Figure(go.Heatmap(z=np.arange(100.0).reshape(10, 10))))
'''
APPTEST_PROBE = '''
import json, sys, time
from pathlib import Path
sys.path.insert(0, sys.argv[2])
from streamlit.testing.v1 import AppTest
at = AppTest.from_file(sys.argv[1], default_timeout=600)
if sys.argv[3]:
    at.switch_page(sys.argv[3])       # a link to the page: app.py runs it on the session's first run
start = time.perf_counter()
at.run()
first = time.perf_counter() - start
start = time.perf_counter()
at.run()
print(json.dumps({"first": first, "rerun": time.perf_counter() - start,
                  "problems": [str(e.value)[:120] for e in at.exception] + [e.value[:120] for e in at.error]}))
'''


def seconds(argv: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, *argv], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=True)
    return time.perf_counter() - start


def start_up(runs: int, quick: bool) -> None:
    cases = {"import numpy": ["-c", "import numpy"], "rlcore --help": ["-m", "rlcore", "--help"]}
    for name in (("values",) if quick else COMMANDS):
        cases[f"rlcore {name} --help"] = ["-m", "rlcore", name, "--help"]
    cases["rlcore values --maze two-room"] = ["-m", "rlcore", "values", "--maze", "two-room"]
    times: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(runs):                                   # alternating: the load moves them alike
        for name, argv in cases.items():
            times[name].append(seconds(argv))
    numpy_s = statistics.median(times["import numpy"])
    print(f"start-up (median of {runs} alternating fresh processes):")
    for name, ts in times.items():
        median = statistics.median(ts)
        print(f"  {name:34s} {median:6.3f} s   {median / numpy_s:5.2f}x import numpy")


def blas_threads(runs: int, quick: bool) -> None:
    from threadpoolctl import threadpool_limits

    from rlcore.threads import threads_for

    pool = os.cpu_count() or 1
    rng = np.random.default_rng(0)
    print(f"BLAS threads: a dense symmetric eigenproblem (PVF's dense branch), {runs} alternating runs:")
    for n in (200,) if quick else (100, 300, 600, 1000, 1999, 2500):
        a = rng.standard_normal((n, n))
        a += a.T
        times: dict[int, list[float]] = {1: [], pool: []}
        for _ in range(runs):
            for threads in times:
                with threadpool_limits(limits=threads, user_api="blas"):
                    start = time.perf_counter()
                    np.linalg.eigh(a)
                    times[threads].append(time.perf_counter() - start)
        one, many = (statistics.median(times[k]) for k in (1, pool))
        print(f"  n = {n:5d}: 1 thread {one * 1e3:8.1f} ms, {pool} threads {many * 1e3:8.1f} ms (median; "
              f"pool / 1 thread {many / one:4.2f}x median, {min(times[pool]) / min(times[1]):4.2f}x best); "
              f"rlcore.threads: {threads_for(n)}")


def single_credit_run(runs: int, quick: bool) -> None:
    from rlcore import load_env
    from rlcore.credit import TraceLearner, et, per_visit, sample_streams, td
    from rlcore.credit.engine import run_on_streams, seed_generators

    mdp = load_env("two-room")
    n_episodes = 10 if quick else 50
    streams = sample_streams(mdp, n_episodes, seed_generators([0]))
    print(f"single credit run, two-room ({mdp.n_states} states), {n_episodes} episodes "
          f"({int(streams.active.sum())} transitions), best of {runs} alternating:")
    for make, expected in ((td, False), (et, True)):
        config = make(0.9, per_visit(0.5))
        lean, single, diff = np.inf, np.inf, 0.0
        for _ in range(runs):
            seconds_lean, _, v_lean = lean_loop(mdp.n_states, streams, 0, 0.9, 0.5, expected)
            learner = TraceLearner([config], mdp.n_states)
            assert learner.single
            start = time.perf_counter()
            run_on_streams(learner, streams, np.zeros(1, int))
            single = min(single, time.perf_counter() - start)
            lean = min(lean, seconds_lean)
            diff = max(diff, float(np.abs(learner.values()[0] - v_lean).max()))
        print(f"  {config.label:8s} lean loop {lean * 1e3:7.1f} ms   single run {single * 1e3:7.1f} ms   "
              f"speed vs lean {lean / single:4.2f}x   max |values difference| {diff:.1e}")


def apptest(app: Path, page: str = "") -> dict:
    out = subprocess.run([sys.executable, "-c", APPTEST_PROBE, str(app), str(ROOT), page], cwd=ROOT,
                         capture_output=True, text=True, check=True, timeout=900)
    return json.loads(out.stdout.strip().splitlines()[-1])


def first_runs(runs: int, pages: tuple[str, ...], bare: Path) -> None:
    print(f"first run in AppTest (a fresh process: app.py on the page's link, as a first visit to a fresh server; "
          f"median of {runs}, alternating with the bare page):")
    bare_runs = []
    rows = {}
    for page in pages:
        first, rerun, problems = [], [], []
        for _ in range(runs):
            bare_runs.append(apptest(bare)["first"])
            probe = apptest(ROOT / "app.py", f"pages/{page}.py")
            first.append(probe["first"])
            rerun.append(probe["rerun"])
            problems = probe["problems"]
        rows[page] = statistics.median(first), statistics.median(rerun), problems
    bare_s = statistics.median(bare_runs)
    print(f"  {'bare page (one heatmap)':24s} first {bare_s:6.2f} s")
    for page, (first, rerun, problems) in rows.items():
        print(f"  {page:24s} first {first:6.2f} s   {first / bare_s:5.2f}x bare   cached rerun {rerun:5.2f} s"
              f"{'   problems: ' + '; '.join(problems) if problems else ''}")


def chromium_visits(runs: int, pages: tuple[str, ...], bare_dir: Path) -> None:
    from playwright.sync_api import sync_playwright

    from _app_server import app_server, launch_chromium

    def visit(browser, url: str, figures: int) -> tuple[float, str]:
        context = browser.new_context(viewport={"width": 1280, "height": 720})
        page = context.new_page()
        start = time.time()
        page.goto(url, timeout=180_000)
        took = idle(page, start, figures)
        trouble = problems(page)
        context.close()
        return took, trouble

    with sync_playwright() as pw, app_server() as app_url, app_server(folder=bare_dir) as bare_url:
        browser = launch_chromium(pw)
        visit(browser, bare_url, FIGURES["bare"])                      # the servers' own first runs
        print(f"first visit in a fresh Chromium context, server warm (median of {runs}, alternating with the bare app):")
        bare_times, rows = [], {}
        for page in pages:
            visit(browser, f"{app_url}/{page}", FIGURES[page])         # the server computes once
            times = []
            trouble = ""
            for _ in range(runs):
                bare_times.append(visit(browser, bare_url, FIGURES["bare"])[0])
                took, trouble = visit(browser, f"{app_url}/{page}", FIGURES[page])
                times.append(took)
            rows[page] = statistics.median(times), trouble
            print(f"    ({page}: {', '.join(f'{t:.2f}' for t in times)} s)", file=sys.stderr, flush=True)
        bare_s = statistics.median(bare_times)
        print(f"  {'bare Streamlit page':24s} {bare_s:6.2f} s")
        for page, (took, trouble) in rows.items():
            print(f"  {page:24s} {took:6.2f} s   {took / bare_s:5.2f}x bare{'   ' + trouble if trouble else ''}")
        browser.close()


#: One radio of each page's declared settings (rlcore.views), moved to ``choice`` and back: the first
#: move computes, the return and the next move are cached interactions.  A third entry names the
#: popover the radio is in.
INTERACTIONS = {"maze": ("maze_value_scale", "linear"), "editor": ("edit_policy", "optimal"),
                "representations": ("repr_value_scale", "linear"),
                "control": ("ctl_lspi_start", "zero", "More settings"),
                "credit": ("cr_view", "one frame per episode (its end)")}
#: Installed in each page: the time of the document's last change (a rerun's deltas, a chart's redraw)
#: and of the last press of a pointer (the user's click, after Playwright's own checks before it).
LAST_CHANGE = """window.__lastChange = performance.now();
new MutationObserver(() => { window.__lastChange = performance.now(); })
  .observe(document, {subtree: true, childList: true, attributes: true, characterData: true});
document.addEventListener("pointerdown", () => { window.__lastPress = performance.now(); }, true);"""


def settled(page, quiet: float = 0.4) -> float:
    """``performance.now()`` of the page's last change once nothing has changed for ``quiet`` seconds and
    the app is idle."""
    while True:
        time.sleep(0.05)
        since = page.evaluate("performance.now() - window.__lastChange")
        if since > quiet * 1000 and not page.locator("[data-testid=stStatusWidget]").count():
            return page.evaluate("window.__lastChange")


def chromium_interactions(pages: tuple[str, ...]) -> None:
    """Each page's radio of INTERACTIONS moved and moved back, twice, in one tab: the seconds from the
    press on the option to the page's last change (its rerun's elements and redrawn charts), the first
    move computed, the others answered from the caches."""
    from playwright.sync_api import sync_playwright

    from _app_server import app_server, launch_chromium

    from rlcore import views

    print("interactions in Chromium (a radio moved and back, twice; the press on it to the page's last change):")
    with sync_playwright() as pw, app_server() as app_url:
        browser = launch_chromium(pw)
        for name in pages:
            if name not in INTERACTIONS:
                continue
            key, choice, *popover = INTERACTIONS[name]
            setting = views.VIEWS[name].setting(key)
            context = browser.new_context(viewport={"width": 1280, "height": 900})
            page = context.new_page()
            page.add_init_script(LAST_CHANGE)
            page.goto(f"{app_url}/{name}", timeout=180_000)
            idle(page, time.time(), FIGURES[name])
            settled(page)
            times = []
            for value in (choice, setting.default, choice, setting.default):
                option = page.locator(f".st-key-{key} label").filter(has_text=str(value)).first
                if popover and not option.is_visible():
                    page.get_by_role("button", name=popover[0]).click()
                    option.wait_for()
                    settled(page)
                option.click()
                time.sleep(0.2)                      # the rerun starts
                times.append((settled(page) - page.evaluate("window.__lastPress")) / 1000)
            context.close()
            cached = times[1:]
            shown = ", ".join(f"{t:.2f}" for t in cached)
            print(f"  {name:16s} {key} = {choice!r}: first {times[0]:.2f} s, cached {shown} s"
                  f" (max {max(cached):.2f}; target 0.3)")
        browser.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=5, help="runs per measurement (default 5; quick 2)")
    parser.add_argument("--pages", nargs="*", default=list(PAGES), choices=PAGES, help="pages to time")
    parser.add_argument("--chromium", action="store_true", help="also time first visits in headless Chromium")
    parser.add_argument("--quick", action="store_true", help="a few seconds: the script's check in CI")
    args = parser.parse_args()
    runs = 2 if args.quick else args.runs
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    start_up(runs, args.quick)
    blas_threads(runs, args.quick)
    single_credit_run(runs, args.quick)
    with tempfile.TemporaryDirectory() as folder:
        bare_dir = Path(folder)
        (bare_dir / "app.py").write_text(BARE_PAGE)
        first_runs(1 if args.quick else runs, ("deep",) if args.quick else tuple(args.pages), bare_dir / "app.py")
        if args.chromium and not args.quick:
            chromium_visits(runs, tuple(args.pages), bare_dir)
            chromium_interactions(tuple(args.pages))
    if args.quick:          # its own quick check is a test of its own (tests/test_bench_quick.py)
        print("deep step against its bound: bench/bench_deep_bound.py")
    else:
        print("deep step against its bound (bench/bench_deep_bound.py):", flush=True)
        subprocess.run([sys.executable, str(ROOT / "bench" / "bench_deep_bound.py"), "--rounds", str(runs)], check=True)


if __name__ == "__main__":
    main()
