"""The app behind nginx (``deploy/serve.sh N``): the server's CPU seconds per student.

For 1 and 2 replicas: S Chromium sessions (one cookie jar each, so nginx routes each on its own)
open a Representations link each, every one a different maze, method and dimension, all at once;
then each moves the dimension slider M times (one step, waiting for its new number).  What is
measured is the Streamlit processes' own CPU time (``/proc/PID/stat``, user + system), before and
after: per first visit and per interaction.  Wall times are printed too, but the browsers that play
the students share the machine's two cores with the servers, so they mostly measure the browsers.

From the CPU per interaction ``c``: one replica is one Python process, whose sessions' computations
share one interpreter lock, so it does at most about 1 / c interactions a second; with each student
interacting once a second, that is the number of students one replica holds.  More students: more
replicas (``serve.sh N``, one per core), then more machines behind the same nginx ``upstream``.

Usage: python bench/bench_serve.py [--quick] [--sessions 20] [--interactions 3] [--replicas 1 2]

``--quick``: one replica, two sessions, one interaction each (the check of this script in CI).
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench._app_server import CHROMIUM_FLAGS, free_port_run  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")
PRESETS = ("two-room-small", "two-room", "obstacle-room", "four-room", "difficult-rooms")
METHODS = ("pvf", "random")


def views(n: int) -> list[tuple[str, str, int]]:
    """n different views: every (maze, method) pair in turn, each at its own dimension."""
    pairs = [(p, m) for p in PRESETS for m in METHODS]
    return [(*pairs[k % len(pairs)], 3 + k) for k in range(n)]


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK          # utime + stime (fields 14, 15 of stat)


@contextmanager
def served(n: int):
    """``deploy/serve.sh n`` on free ports; yields the proxy's URL and the replicas' pids."""
    run = Path(tempfile.mkdtemp(prefix="bench-serve-"))
    port = free_port_run(n + 1)
    proc = subprocess.Popen(["bash", str(ROOT / "deploy" / "serve.sh"), str(n)], cwd=ROOT, start_new_session=True,
                            env=dict(os.environ, PORT=str(port), PYTHON=sys.executable, RUN_DIR=str(run)),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        line = proc.stdout.readline()
        if not line.startswith("serving"):
            raise SystemExit(f"serve.sh {n} did not start: {line}{proc.stdout.read() if proc.poll() is not None else ''}")
        yield f"http://127.0.0.1:{port}", [int((run / f"replica-{i}.pid").read_text()) for i in range(1, n + 1)]
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=30)
        shutil.rmtree(run, ignore_errors=True)


def _wait_dim(page, dim: int) -> str:
    page.wait_for_function(f"() => [...document.querySelectorAll('[data-testid=stMetricLabel]')]"
                           f".some(el => el.innerText.includes('d = {dim})'))", timeout=300_000)
    return page.locator("[data-testid=stMetricValue]").first.inner_text()


def bench(n_replicas: int, n_sessions: int, n_interactions: int, browser) -> dict:
    with served(n_replicas) as (url, pids):
        time.sleep(2)                                   # the replicas' start-up settles
        cpu0 = sum(cpu_seconds(p) for p in pids)
        contexts = [browser.new_context(viewport={"width": 1280, "height": 900}) for _ in range(n_sessions)]
        replicas = [c.request.get(f"{url}/_stcore/health").headers["x-rlcore-replica"] for c in contexts]
        cpu_routing = sum(cpu_seconds(p) for p in pids)
        start = time.perf_counter()
        pages = []
        for context, (preset, method, dim) in zip(contexts, views(n_sessions)):
            page = context.new_page()
            page.goto(f"{url}/representations?env={preset}&method={method}&dim={dim}", wait_until="commit",
                      timeout=300_000)
            pages.append(page)
        first = []
        for page, (_, _, dim) in zip(pages, views(n_sessions)):
            _wait_dim(page, dim)
            first.append(time.perf_counter() - start)
        time.sleep(1)
        cpu1 = sum(cpu_seconds(p) for p in pids)
        waits = []
        for step in range(1, n_interactions + 1):
            for page in pages:
                page.get_by_role("slider").first.focus()
                page.keyboard.press("ArrowRight")
            t = time.perf_counter()
            for page, (_, _, dim) in zip(pages, views(n_sessions)):
                _wait_dim(page, dim + step)
            waits.append(time.perf_counter() - t)
        time.sleep(1)
        cpu2 = sum(cpu_seconds(p) for p in pids)
        errors = sum(p.locator("[data-testid=stException]").count() for p in pages)
        for c in contexts:
            c.close()
    return {"replicas": n_replicas, "sessions": n_sessions, "spread": sorted(replicas.count(r) for r in set(replicas)),
            "first_cpu": (cpu1 - cpu_routing) / n_sessions, "interaction_cpu": (cpu2 - cpu1) / (n_sessions * n_interactions),
            "first_p50": statistics.median(first), "first_max": max(first), "round_wall": statistics.median(waits),
            "errors": errors, "routing_cpu": cpu_routing - cpu0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one replica, two sessions, one interaction")
    parser.add_argument("--sessions", type=int, default=20)
    parser.add_argument("--interactions", type=int, default=3)
    parser.add_argument("--replicas", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args()
    if args.quick:
        args.sessions, args.interactions, args.replicas = 2, 1, [1]
    if shutil.which("nginx") is None and not Path("/usr/sbin/nginx").exists():
        print("skipped: nginx is not installed (apt-get install nginx)")
        return
    from playwright.sync_api import sync_playwright
    rows = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=shutil.which("chromium") or "/usr/bin/chromium",
                                    args=CHROMIUM_FLAGS)
        for n in args.replicas:
            rows.append(bench(n, args.sessions, args.interactions, browser))
        browser.close()
    print(f"{args.sessions} sessions, {args.interactions} interactions each (slider one step), load "
          f"{os.getloadavg()[0]:.1f}; server CPU = the Streamlit processes' own:")
    for r in rows:
        print(f"  {r['replicas']} replica(s), sessions per replica {r['spread']}: first visit {r['first_cpu']:.2f} CPU s, "
              f"interaction {r['interaction_cpu']:.3f} CPU s; wall: first visits settled p50 {r['first_p50']:.1f} s, "
              f"last {r['first_max']:.1f} s, a round of interactions {r['round_wall']:.1f} s; errors {r['errors']}")
    worst = max(r["interaction_cpu"] for r in rows)
    print(f"students one replica holds at one interaction a second: about {1 / worst:.0f} "
          f"(1 / {worst:.3f} CPU s per interaction; first visits cost {max(r['first_cpu'] for r in rows):.2f} CPU s each)")


if __name__ == "__main__":
    main()
